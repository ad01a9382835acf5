// Issue 11's jitter, taken apart: a test hand and its copy with 5 um of noise (CheckStability's
// "jitter" variant: the same seed), and where the finder's stages first differ: the frame, per
// finger the tip and root vertices, the profile axis (origin, direction, window), the joints'
// positions along the finger and whether a cue placed them; then every joint that moved.
// Usage: jitter_probe generator|iwer|makehuman|webxr INDEX|all [SEEDBASE]
//   INDEX: bench_landmarks' order (generator: WideHand(INDEX), seeds from SEEDBASE, default
//   1000); held-back hands are skipped, so `all` runs the tuning hands only and ends with the
//   median and largest move (one line per hand; PROBE_DETAIL=1 prints the stages too).
//   PROBE_TRACE=1 turns on the finder's trace log; PROBE_FINGER=F prints the bins of finger F's
//   profile that differ; with PROBE_BIN=B also the vertex that gives bin B's dorsal extent.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include <spdlog/spdlog.h>

#include "engine/context.h"
#include "tools/testkit/landmark_accuracy.h"
#include "tools/testkit/landmark_external.h"
#include "tools/synth/generate.h"
#include "tools/testhands/mesh_edit.h"
#include "tools/testhands/test_hand_sets.h"

using namespace handrig;
using glm::dvec3;

static bool g_detail = true;
static double ProbeOne(const std::string& src, int index, uint64_t seed_base, LandmarkFinder& finder, bool* skipped);

int main(int argc, char** argv) {
  if (argc < 3) return 2;
  const std::string src = argv[1];
  spdlog::set_level(spdlog::level::warn);
  engine::Context ctx;
  LandmarkFinder finder(&ctx);
  const uint64_t base = argc > 3 ? std::strtoull(argv[3], nullptr, 10) : 1000;
  std::vector<int> which;
  if (std::string(argv[2]) == "all") {
    g_detail = std::getenv("PROBE_DETAIL") != nullptr;
    const int n = src == "generator" ? 24 : src == "iwer" ? 12 : 12;
    for (int i = 0; i < n; ++i) which.push_back(i);
  } else {
    which.push_back(std::atoi(argv[2]));
  }
  std::vector<double> moves;
  for (int i : which) {
    bool skipped = false;
    const double m = ProbeOne(src, i, base, finder, &skipped);
    if (!skipped && m >= 0) moves.push_back(m);
  }
  std::sort(moves.begin(), moves.end());
  if (!moves.empty()) {
    const size_t n = moves.size();
    std::printf("SUMMARY %s: %zu hands, jitter median %.3f max %.3f\n", src.c_str(), n,
                n % 2 ? moves[n / 2] : 0.5 * (moves[n / 2 - 1] + moves[n / 2]), moves.back());
  }
  return 0;
}

static double ProbeOne(const std::string& src, int index, uint64_t seed_base, LandmarkFinder& finder, bool* skipped) {
  io::Mesh mesh;
  Units units = Units::Millimetres;
  std::string name;
  if (src == "generator") {
    const auto params = bench::WideHand(index, 200'000, seed_base);
    auto g = synth::GenerateHand(params);
    mesh = g.mesh;
    units = g.truth->units;
    name = bench::HandVariantName(params);
  } else {
    if (src != "makehuman" && src != "iwer" && src != "webxr") {
      std::printf("unknown source %s (generator, iwer, makehuman or webxr)\n", src.c_str());
      *skipped = true;
      return -1;
    }
    if (src == "makehuman" && testhands::MakeHumanUnavailable()) {
      std::printf("makehuman: not measured: %s\n", testhands::MakeHumanUnavailable()->c_str());
      *skipped = true;
      return -1;
    }
    const auto specs = src == "makehuman" ? testhands::MakeHumanSet() : src == "webxr" ? testhands::WebXRSet() : testhands::IwerSet(150'000);
    if (specs.at(index).held_back) {
      *skipped = true;
      return -1;
    }
    const auto h = testhands::BuildHand(specs.at(index));
    mesh = h.mesh;
    units = h.units;
    name = h.name;
  }
  LandmarkOptions options;
  if (std::getenv("PROBE_TRACE")) spdlog::set_level(spdlog::level::trace);
  const double scale = MillimetresPerUnit(units);
  io::Mesh jm = mesh;
  testhands::JitterVertices(jm, 0.005 / scale, 7 + 1000);
  LandmarkResult a, b;
  try {
    a = finder.Find(mesh.positions, mesh.indices, options);
    if (std::getenv("PROBE_TRACE")) std::fprintf(stderr, "---- jitter\n");
    b = finder.Find(jm.positions, jm.indices, options);
  } catch (const std::exception& e) {
    std::printf("%s refused: %s\n", name.c_str(), e.what());
    return -1;
  }
  const auto& da = a.diagnostics;
  const auto& db = b.diagnostics;
  if (const char* pf = std::getenv("PROBE_FINGER")) {
    const int f = std::atoi(pf);
    const auto& fa = a.diagnostics.fingers[f];
    const auto& fb = b.diagnostics.fingers[f];
    const double ds = (fa.axis.s_max - fa.axis.s_min) / fa.bins;
    for (uint32_t k = 0; k < fa.bins && k < fb.bins; ++k) {
      const double dt = fb.t_max[k] - fa.t_max[k], dp = fb.t_min[k] - fa.t_min[k];
      if (std::abs(dt) > 0.005 || std::abs(dp) > 0.005 || fa.count[k] != fb.count[k])
        std::printf("  bin %u s %.2f count %u/%u t_max %.4f %+.4f t_min %.4f %+.4f\n", k, fa.axis.s_min + (k + 0.5) * ds, fa.count[k], fb.count[k],
                    fa.t_max[k], dt, fa.t_min[k], dp);
    }
  }
  if (const char* pb = std::getenv("PROBE_BIN")) {
    const int f = std::atoi(std::getenv("PROBE_FINGER"));
    const uint32_t bin = std::atoi(pb);
    for (int which = 0; which < 2; ++which) {
      const auto& d = which ? b.diagnostics : a.diagnostics;
      const auto& m = which ? jm : mesh;
      const glm::mat4 tf(d.to_frame);
      struct Best { float t = -1e30f; size_t v = 0; float w = 0, r = 0, r2 = 0; int a2 = -1; };
      Best best;
      for (size_t i = 0; i < m.positions.size() / 3; ++i) {
        const glm::vec3 q = glm::vec3(tf * glm::vec4(m.positions[3 * i], m.positions[3 * i + 1], m.positions[3 * i + 2], 1.0f));
        float rb = 3e38f, r2 = 3e38f; int ab = -1, a2 = -1; float tb = 0, wb = 0, xb = 0;
        for (int g = 0; g < 5; ++g) {
          const ProfileAxis& ax = d.fingers[g].axis;
          const glm::vec3 dd = q - ax.origin;
          const float s = glm::dot(dd, ax.axis);
          if (s < ax.s_min || s >= ax.s_max) continue;
          const float w = glm::dot(dd, ax.w_dir);
          const float t = glm::dot(dd, ax.t_dir);
          const float r = std::sqrt(t * t + w * w);
          if (std::abs(w) > ax.w_limit + 1.0f || r > ax.radius) continue;
          const bool in = std::abs(w) <= ax.w_limit;
          if (in && r < rb) { r2 = rb; a2 = ab; rb = r; ab = g; tb = t; wb = w; xb = (s - ax.s_min) * d.fingers[g].bins / (ax.s_max - ax.s_min); }
          else if (r < r2) { r2 = r; a2 = g; }
        }
        if (ab == f && uint32_t(xb) == bin && tb > best.t) best = {tb, i, wb, rb, r2, a2};
      }
      std::printf("  %s bin %u: t_max %.4f vertex %zu w %.3f (limit %.3f) r %.3f next axis %d r %.3f\n", which ? "jitter" : "base", bin, best.t, best.v,
                  best.w, d.fingers[f].axis.w_limit, best.r, best.a2, best.r2);
    }
  }
  double worst = 0;
  int worst_k = 0;
  auto to_frame = [&](const dvec3& p) { return dvec3(da.to_frame * glm::dvec4(p, 1.0)); };
  for (int k = 0; k < kJointCount; ++k) {
    const double d = glm::length(to_frame(a.landmarks.joints[k]) - to_frame(b.landmarks.joints[k]));
    if (d > worst) worst = d, worst_k = k;
  }
  std::printf("HAND %s %d: worst %.3f mm (%s)  %s\n", src.c_str(), index, worst, std::string(kJointNames[worst_k]).c_str(), name.c_str());
  if (!g_detail) return worst;
  double fr = 0;
  for (int c = 0; c < 4; ++c)
    for (int k = 0; k < 4; ++k) fr = std::max(fr, std::abs(da.to_frame[c][k] - db.to_frame[c][k]));
  std::printf("frame max diff %.2e origin %.4f wrist_z %.4f\n", fr, glm::length(da.origin - db.origin), db.wrist_z - da.wrist_z);
  for (int f = 0; f < 5; ++f) {
    const auto& fa = da.fingers[f];
    const auto& fb = db.fingers[f];
    const double ang = std::acos(std::min(1.0, double(glm::dot(fa.axis.axis, fb.axis.axis)))) * 1000.0;
    std::printf("f%d tipv %s roots %s%s axis.origin %.3f axis %.2f mrad wlim %.3f js %.3f %.3f %.3f %.3f fp %d%d%d/%d%d%d webs %.3f/%.3f\n", f,
                da.tip_vertex[f] == db.tip_vertex[f] ? "=" : "!", da.root_vertex[f][0] == db.root_vertex[f][0] ? "=" : "!",
                da.root_vertex[f][1] == db.root_vertex[f][1] ? "=" : "!", glm::length(glm::dvec3(fa.axis.origin - fb.axis.origin)), ang,
                fb.axis.w_limit - fa.axis.w_limit, fb.joint_s[0] - fa.joint_s[0], fb.joint_s[1] - fa.joint_s[1], fb.joint_s[2] - fa.joint_s[2],
                fb.joint_s[3] - fa.joint_s[3], fa.from_profile[0], fa.from_profile[1], fa.from_profile[2], fb.from_profile[0],
                fb.from_profile[1], fb.from_profile[2], fa.mcp_from_webs, fb.mcp_from_webs);
  }
  for (int k = 0; k < kJointCount; ++k) {
    const dvec3 pa = to_frame(a.landmarks.joints[k]), pb = to_frame(b.landmarks.joints[k]);
    const double d = glm::length(pa - pb);
    if (d > 0.05) std::printf("  %-22s %.3f mm  (frame d %.3f %.3f %.3f)\n", std::string(kJointNames[k]).c_str(), d, pb.x - pa.x, pb.y - pa.y, pb.z - pa.z);
  }
  for (size_t i = 0; i < std::max(da.notes.size(), db.notes.size()); ++i) {
    const std::string na = i < da.notes.size() ? da.notes[i] : "-", nb = i < db.notes.size() ? db.notes[i] : "-";
    if (na != nb) std::printf("note differs: [%s] vs [%s]\n", na.c_str(), nb.c_str());
  }
  return worst;
}
