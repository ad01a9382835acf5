// Landmark accuracy, one row group per source of test hands, the held-back part apart:
// - generator: varied generated hands (bench::WideHand: sizes, bones, webs, spreads, touching,
//   thumb, flexion, noise, no/short/long forearm, open/capped, smooth, low-poly, left/right,
//   random orientations) against their exact truth;
// - makehuman: hands cut from MakeHuman's base human (tools/testhands): tips against the
//   surface tips, joints for plausibility;
// - iwer: hands built on IWER's WebXR poses: all 25 joints against them;
// - webxr: the WebXR Input Profiles' generic hand (an outside author's mesh and its skin's
//   joints): tips against the surface tips, the other joints against the skin's, the skin's own
//   tip joints (inside the fingertips) in a row apart.
// Usage: bench_landmarks [--source generator|makehuman|iwer|webxr|all] [--hands N] [--held-back N]
//        [--vertices V] [--iwer-vertices V] [--seed S] [--device cpu|auto] [--mode default|paper]
//        [--stability] [--dump FILE] [--save DIR] [-v|-vv]
// --save DIR writes each generator hand as DIR/seed-N.ply with its truth DIR/seed-N.truth.json
// (a landmarks report), to look into one hand with `handrig -vv rig`.
// -vv also prints every joint's signed error along its bone and its 3-D error, per hand.
// --dump FILE writes, per hand, the finder's full answer (joints with 9 significant digits, the
// joint sources, vertices and notes): a refactoring of the finder must leave it byte-identical.
#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include <spdlog/spdlog.h>

#include "engine/context.h"
#include "io/mesh/mesh_io.h"
#include "io/report/report.h"
#include "tools/testkit/landmark_accuracy.h"
#include "tools/testkit/landmark_external.h"
#include "tools/synth/generate.h"
#include "tools/testhands/test_hand_sets.h"

using namespace handrig;

namespace {

constexpr const char* kUsage =
    "usage: bench_landmarks [--source generator|makehuman|iwer|webxr|all] [--hands N] [--held-back N] [--vertices V] "
    "[--iwer-vertices V] [--seed S] [--device cpu|auto] [--mode default|paper] [--stability] [--dump FILE] [--save DIR] [-v|-vv]\n";
constexpr uint64_t kHeldBackSeed = 90'000;  // generator seeds nobody tunes on

bool g_joint_errors = false;  // -vv

void PrintHand(const bench::ScoredHand& r) {
  double worst_tip = 0, worst_along = 0;
  int worst = -1;
  for (int j = 0; j < kJointCount; ++j) {
    if (bench::ClassOf(j) == bench::JointClass::Tip) {
      worst_tip = std::max(worst_tip, r.joints[j].full);
    } else if (r.has_joint_truth && std::abs(r.joints[j].along) > worst_along) {
      worst_along = std::abs(r.joints[j].along);
      worst = j;
    }
  }
  std::printf("%s %s (%zu vertices%s): %s tip %.2f, along %.2f (%s), %.0f ms\n", r.source.c_str(), r.name.c_str(),
              r.vertices, r.held_back ? ", held back" : "", r.ok ? (r.hand_right ? "ok" : "WRONG HAND") : r.error.c_str(),
              worst_tip, worst_along, worst >= 0 ? std::string(kJointNames[worst]).c_str() : "-", r.landmark_ms);
  for (const std::string& n : r.plausibility.notes) std::printf("      implausible: %s\n", n.c_str());
  if (!g_joint_errors || !r.ok || !r.has_joint_truth) return;
  // -vv: every joint's signed error along its bone, then its 3-D error; wrist first, then per finger CMC..tip.
  std::printf("      along:");
  for (int j = 0; j < kJointCount; ++j) std::printf("%s%+.1f", j == 1 || (j >= 5 && j % 5 == 0) ? " | " : " ", r.joints[j].along);
  std::printf("\n      3-D:  ");
  for (int j = 0; j < kJointCount; ++j) std::printf("%s%.1f", j == 1 || (j >= 5 && j % 5 == 0) ? " | " : " ", r.joints[j].full);
  std::printf("\n      wrist: found - truth x %+.1f y %+.1f z %+.1f (found frame), %.1f / %.1f mm of scan proximal of found / truth%s\n",
              r.wrist.error.x, r.wrist.error.y, r.wrist.error.z, r.wrist.found_from_end, r.wrist.truth_from_end,
              r.wrist.from_proportions ? ", from the proportions" : "");
}

// One hand's landmarks, as exactly as printf("%.9g") tells them, for --dump.
void DumpHand(std::FILE* out, const std::string& source, const std::string& name, bool held_back, LandmarkFinder& finder,
              const io::Mesh& mesh, const LandmarkOptions& options) {
  std::fprintf(out, "== %s %s%s\n", source.c_str(), name.c_str(), held_back ? " (held back)" : "");
  LandmarkResult r;
  try {
    r = finder.Find(mesh.positions, mesh.indices, options);
  } catch (const std::exception& e) {
    std::fprintf(out, "refused: %s\n", e.what());
    return;
  }
  const HandLandmarks& l = r.landmarks;
  const LandmarkDiagnostics& d = r.diagnostics;
  std::fprintf(out, "accepted: %s, units %s\n", l.hand == Handedness::Right ? "right" : "left", UnitsName(l.units));
  for (int j = 0; j < kJointCount; ++j) {
    std::fprintf(out, "%s %.9g %.9g %.9g u %.9g\n", std::string(kJointNames[j]).c_str(), l.joints[j].x, l.joints[j].y,
                 l.joints[j].z, d.uncertainty_mm[j]);
  }
  for (int f = 0; f < kFingerCount; ++f) {
    const auto& fl = l.fingers[f];
    const FingerProfile& fp = d.fingers[f];
    std::fprintf(out, "%s tip %.9g %.9g %.9g roots %.9g %.9g %.9g | %.9g %.9g %.9g v %u %u %u bins %u s %.9g %.9g %.9g %.9g from %d%d%d\n",
                 std::string(kFingerNames[f]).c_str(), fl.tip.x, fl.tip.y, fl.tip.z, fl.roots[0].x, fl.roots[0].y,
                 fl.roots[0].z, fl.roots[1].x, fl.roots[1].y, fl.roots[1].z, d.tip_vertex[f], d.root_vertex[f][0],
                 d.root_vertex[f][1], fp.bins, fp.joint_s[0], fp.joint_s[1], fp.joint_s[2], fp.joint_s[3],
                 int(fp.from_profile[0]), int(fp.from_profile[1]), int(fp.from_profile[2]));
  }
  std::fprintf(out, "frame");
  for (int c = 0; c < 4; ++c) {
    for (int k = 0; k < 4; ++k) std::fprintf(out, " %.9g", l.to_paper_frame[c][k]);
  }
  std::fprintf(out, "\norigin %.9g %.9g %.9g wrist_z %.9g key %d %.9g %.9g bins %zu wrist_from_proportions %d\n", d.origin.x,
               d.origin.y, d.origin.z, d.wrist_z, int(d.key), d.key_min, d.key_max, d.envelope.size(),
               int(d.wrist_from_proportions));
  for (const auto& [k, v] : l.measurements_mm) std::fprintf(out, "measure %s %.9g\n", k.c_str(), v);
  for (const std::string& n : d.notes) std::fprintf(out, "note %s\n", n.c_str());
}

// Stability over one source's hands: per variant the largest joint move of each hand.
struct StabilityTable {
  std::string per_hand = "| hand | renumbered | 5 um jitter | both | PLY | OBJ | STL |\n|---|---|---|---|---|---|---|\n";
  std::vector<std::vector<double>> moves;  // per variant, over the hands accepted both times
  std::vector<int> flips;                  // per variant: refused (or accepted) unlike the original
  std::vector<std::string> names;
  std::string refusals;  // a variant's refusal where the original was accepted, with its message

  void Add(const std::string& hand, const bench::StabilityReport& s) {
    moves.resize(s.variants.size());
    flips.resize(s.variants.size());
    names.resize(s.variants.size());
    per_hand += "| " + hand + (s.base_ok ? "" : " (refused)") + " |";
    for (size_t v = 0; v < s.variants.size(); ++v) {
      const auto& var = s.variants[v];
      names[v] = var.name;
      if (var.ok && s.base_ok) moves[v].push_back(var.max_move_mm);
      if (var.ok != s.base_ok) ++flips[v];
      if (!var.ok && s.base_ok) refusals += "- " + hand + ", " + var.name + ": refused: " + var.error + "\n";
      char buf[160];
      if (var.ok && s.base_ok) {
        std::snprintf(buf, sizeof(buf), " %.3f mm (%s) |", var.max_move_mm,
                      var.worst_joint >= 0 ? std::string(kJointNames[var.worst_joint]).c_str() : "-");
      } else {
        std::snprintf(buf, sizeof(buf), " %s |", var.ok ? "accepted" : "refused");
      }
      per_hand += buf;
    }
    per_hand += "\n";
  }

  std::string Markdown(const std::string& source, bool verbose) const {
    std::string out = "**" + source + " stability** (target: every move <= 0.1 mm, no flips)\n\n"
                      "| variant | largest joint move per hand: median / max (mm) | hands | acceptance flipped |\n|---|---|---|---|\n";
    for (size_t v = 0; v < moves.size(); ++v) {
      auto m = moves[v];
      std::sort(m.begin(), m.end());
      const double median = m.empty() ? 0.0 : m.size() % 2 ? m[m.size() / 2] : 0.5 * (m[m.size() / 2 - 1] + m[m.size() / 2]);
      char buf[200];
      std::snprintf(buf, sizeof(buf), "| %s | %.3f / %.3f | %zu | %d |\n", names[v].c_str(), median, m.empty() ? 0.0 : m.back(),
                    m.size(), flips[v]);
      out += buf;
    }
    return out + "\n" + (verbose ? per_hand + "\n" + (refusals.empty() ? "" : refusals + "\n") : "");
  }
};

}  // namespace

static int Run(int argc, char** argv) {
  int hands = 24, held_back = 8;
  size_t vertices = 200'000, iwer_vertices = 150'000;
  uint64_t seed = 1000;
  bool cpu = false, verbose = false, stability = false;
  std::string source = "generator", dump_path, save_dir;
  LandmarkOptions options;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&] { return i + 1 < argc ? std::string(argv[++i]) : std::string(); };
    if (a == "--hands") hands = std::atoi(next().c_str());
    else if (a == "--held-back") held_back = std::atoi(next().c_str());
    else if (a == "--vertices") vertices = std::strtoull(next().c_str(), nullptr, 10);
    else if (a == "--iwer-vertices") iwer_vertices = std::strtoull(next().c_str(), nullptr, 10);
    else if (a == "--seed") seed = std::strtoull(next().c_str(), nullptr, 10);
    else if (a == "--device") cpu = next() == "cpu";
    else if (a == "--mode") options.mode = next() == "paper" ? LandmarkMode::Paper : LandmarkMode::Default;
    else if (a == "--source") source = next();
    else if (a == "--stability") stability = true;
    else if (a == "--dump") dump_path = next();
    else if (a == "--save") save_dir = next();
    else if (a == "-v") verbose = true;
    else if (a == "-vv") verbose = g_joint_errors = true;
    else {
      std::fputs(kUsage, stderr);
      return 2;
    }
  }
  if (source != "generator" && source != "makehuman" && source != "iwer" && source != "webxr" && source != "all") {
    std::fputs(kUsage, stderr);
    return 2;
  }
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> dump(nullptr, &std::fclose);
  if (!dump_path.empty()) {
    dump.reset(std::fopen(dump_path.c_str(), "w"));
    if (!dump) {
      std::fprintf(stderr, "bench_landmarks: cannot write %s: %s\n", dump_path.c_str(), std::strerror(errno));
      return 1;
    }
  }
  if (!save_dir.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(save_dir, ec);
    if (ec) {
      std::fprintf(stderr, "bench_landmarks: cannot create %s: %s\n", save_dir.c_str(), ec.message().c_str());
      return 1;
    }
  }
  spdlog::set_level(spdlog::level::warn);
  std::unique_ptr<engine::Context> ctx;
  if (!cpu) ctx = std::make_unique<engine::Context>();
  LandmarkFinder finder(ctx.get());
  std::string tables;
  auto print_group = [&](const std::string& title, const std::vector<bench::ScoredHand>& group) {
    if (!group.empty()) tables += bench::ClassTable(title, group) + "\n";
  };

  if (source == "generator" || source == "all") {
    std::vector<bench::ScoredHand> tune, held;
    StabilityTable stab;
    for (int i = 0; i < hands + held_back; ++i) {
      const bool is_held = i >= hands;
      const auto params = bench::WideHand(is_held ? i - hands : i, vertices, is_held ? kHeldBackSeed : seed);
      // Generated once: scored, then saved, dumped or copied for stability from the same mesh. A
      // draw the generator cannot build is a row with its error and nothing else.
      std::optional<synth::GeneratedHand> g;
      bench::HandResult evaluated;
      try {
        g = synth::GenerateHand(params);
      } catch (const std::exception& e) {
        evaluated.params = params;
        evaluated.error = std::string("the generator failed: ") + e.what();
      }
      if (g) evaluated = bench::EvaluateHand(params, *g, finder, options);
      bench::ScoredHand r = bench::ScoreGenerated(evaluated, vertices);
      r.held_back = is_held;
      if (verbose || !r.ok) PrintHand(r);
      (is_held ? held : tune).push_back(r);
      if (g) {
        if (!save_dir.empty()) {
          const std::string base = save_dir + "/seed-" + std::to_string(params.seed);
          io::WritePly(base + ".ply", g->mesh, io::PlyEncoding::kBinaryLittleEndian, bench::HandVariantName(params));
          io::LandmarksReport truth;
          truth.landmarks = *g->truth;
          truth.frame = "input";
          truth.device = "cpu";
          io::WriteReportJson(base + ".truth.json", truth);
        }
        if (dump) DumpHand(dump.get(), "generator", r.name, is_held, finder, g->mesh, options);
        if (stability) stab.Add(r.name, bench::CheckStability(g->mesh, g->truth->units, finder, options, 7));
      }
    }
    print_group("generator: " + std::to_string(tune.size()) + " varied hands of ~" + std::to_string(vertices) + " vertices", tune);
    print_group("generator, held back (seeds from " + std::to_string(kHeldBackSeed) + ")", held);
    if (stability) tables += stab.Markdown("generator", verbose);
  }
  for (const std::string src : {"makehuman", "iwer", "webxr"}) {
    if (source != src && source != "all") continue;
    if (src == "makehuman" && testhands::MakeHumanUnavailable()) {
      std::printf("makehuman: not measured: %s\n", testhands::MakeHumanUnavailable()->c_str());
      continue;
    }
    const auto specs = src == "makehuman" ? testhands::MakeHumanSet()
                       : src == "iwer"    ? testhands::IwerSet(iwer_vertices)
                                          : testhands::WebXRSet();
    std::vector<bench::ScoredHand> tune, held;
    StabilityTable stab;
    for (const auto& spec : specs) {
      const testhands::TestHand h = testhands::BuildHand(spec);
      bench::ScoredHand r = bench::ScoreTestHand(h, finder, options);
      if (verbose || !r.ok || !r.hand_right) PrintHand(r);
      (spec.held_back ? held : tune).push_back(r);
      if (dump) DumpHand(dump.get(), src, h.name, spec.held_back, finder, h.mesh, options);
      if (stability) stab.Add(h.name, bench::CheckStability(h.mesh, h.units, finder, options, 7));
    }
    const std::string what = src == "makehuman" ? "MakeHuman-derived (tips vs surface tips; joints: plausibility)"
                             : src == "iwer"    ? "iwer-derived (all 25 joints vs IWER's)"
                                                : "WebXR generic hand (tips vs surface tips; 20 joints vs its skin's)";
    print_group(what + ": " + std::to_string(tune.size()) + " hands", tune);
    print_group(what + ", held back: " + std::to_string(held.size()) + " hands", held);
    if (stability) tables += stab.Markdown(src, verbose);
  }
  std::printf("\nLandmark accuracy (%s, %s mode):\n\n%s", ctx ? ctx->info().name.c_str() : "cpu",
              options.mode == LandmarkMode::Paper ? "paper" : "default", tables.c_str());
  return 0;
}

int main(int argc, char** argv) {
  try {
    return Run(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_landmarks: %s\n", e.what());
    return 1;
  }
}
