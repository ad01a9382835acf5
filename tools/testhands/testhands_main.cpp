// Writes the external test hands (tools/testhands/README.md) as scans with their truth.
// Usage: testhands [--source makehuman|iwer|webxr|all] [--out DIR] [--formats ply,obj,stl]
//                  [--vertices N] [--part all|tune|held-back] [--list]
#include <cstdio>
#include <filesystem>
#include <sstream>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "io/mesh/mesh_io.h"
#include "tools/testhands/mesh_edit.h"
#include "tools/testhands/test_hand_sets.h"
#include "core/atomic_file.h"

using namespace handrig;
using namespace handrig::testhands;

namespace {

nlohmann::json Point(const glm::dvec3& p) { return {p.x, p.y, p.z}; }

void WriteTruth(const std::string& path, const TestHand& h) {
  nlohmann::json j;
  j["source"] = h.source;
  j["name"] = h.name;
  j["held_back"] = h.held_back;
  j["units"] = UnitsName(h.units);
  j["hand"] = h.hand == Handedness::Right ? "right" : "left";
  j["capped"] = h.capped;
  if (h.tip_joints_inside) j["tip_joints_inside"] = true;  // joints' tips lie inside: tips scored against surface_tips
  j["vertices"] = h.mesh.vertex_count();
  for (int f = 0; f < kFingerCount; ++f) j["surface_tips"][std::string(kFingerNames[f])] = Point(h.surface_tips[f]);
  if (h.joints) {
    for (int k = 0; k < kJointCount; ++k) j["joints"][std::string(kJointNames[k])] = Point((*h.joints)[k]);
  }
  nlohmann::json m = nlohmann::json::array();
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) m.push_back(h.to_paper_frame[c][r]);
  }
  j["to_paper_frame_row_major"] = m;
  util::WriteFileAtomically(path, j.dump(1) + "\n");
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Writes the external test hands (MakeHuman-, iwer- and WebXR-generic-hand-derived) with their truth"};
  std::string source = "all", out_dir = "testhands-out", formats = "ply", part = "all";
  size_t vertices = 150'000;
  bool list = false;
  app.add_option("--source", source, "makehuman, iwer, webxr or all")->check(CLI::IsMember({"makehuman", "iwer", "webxr", "all"}));
  app.add_option("--out", out_dir, "output folder (one subfolder per source)");
  app.add_option("--formats", formats, "comma-separated: ply, obj, stl");
  app.add_option("--vertices", vertices, "iwer hands: vertices per hand");
  app.add_option("--part", part, "all, tune or held-back")->check(CLI::IsMember({"all", "tune", "held-back"}));
  app.add_flag("--list", list, "list the hands only");
  CLI11_PARSE(app, argc, argv);

  std::vector<HandSpec> specs;
  if (source == "makehuman" || source == "all") {
    const auto m = MakeHumanSet();
    specs.insert(specs.end(), m.begin(), m.end());
  }
  if (source == "iwer" || source == "all") {
    const auto i = IwerSet(vertices);
    specs.insert(specs.end(), i.begin(), i.end());
  }
  if (source == "webxr" || source == "all") {
    const auto w = WebXRSet();
    specs.insert(specs.end(), w.begin(), w.end());
  }
  std::vector<std::string> fmts;
  {
    std::stringstream ss(formats);
    for (std::string f; std::getline(ss, f, ',');) {
      if (f != "ply" && f != "obj" && f != "stl") {
        std::fprintf(stderr, "testhands: unknown format '%s' (ply, obj, stl)\n", f.c_str());
        return 2;
      }
      fmts.push_back(f);
    }
  }
  try {
    for (const HandSpec& s : specs) {
      if ((part == "tune" && s.held_back) || (part == "held-back" && !s.held_back)) continue;
      if (list) {
        std::printf("%s/%s%s\n", s.source.c_str(), s.name.c_str(), s.held_back ? " (held back)" : "");
        continue;
      }
      const TestHand h = BuildHand(s);
      const std::filesystem::path dir = std::filesystem::path(out_dir) / (s.source + (s.held_back ? "-held-back" : ""));
      std::filesystem::create_directories(dir);
      const std::string base = (dir / s.name).string();
      for (const std::string& f : fmts) {
        if (f == "ply") io::WritePly(base + ".ply", h.mesh);
        if (f == "obj") io::WriteObj(base + ".obj", h.mesh);
        if (f == "stl") io::WriteStl(base + ".stl", h.mesh);
      }
      WriteTruth(base + ".truth.json", h);
      std::printf("%s: %zu vertices, %s, %s\n", base.c_str(), h.mesh.vertex_count(), h.capped ? "capped" : "open",
                  h.held_back ? "held back" : "tuning");
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "testhands: %s\n", e.what());
    return 1;
  }
  return 0;
}
