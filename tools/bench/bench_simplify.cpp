// bench_simplify: the playback copy's simplification on a rigged model (what `rig -o
// --target-vertices` runs, on the model's own mesh), timed stage by stage, and its quality
// against the full mesh (compute/rig/surface_deviation.h); also the quality of given playback
// copies (another build's MODEL.playback.glb, decoded).
//   bench_simplify MODEL.glb [--target 100000] [--repeat 3] [--sloppy-multiple 4,2] [--sloppy-min N]
//                  [--copy OTHER.playback.glb ...]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "compute/rig/simplify.h"
#include "compute/rig/surface_deviation.h"
#include "io/gltf/hand_model_glb.h"

using namespace handrig;

namespace {

void PrintQuality(const char* what, const io::ModelMesh& full, const io::ModelMesh& copy, size_t target) {
  SurfaceDeviation d;
  SurfaceDeviationJob job;
  job.full_positions = full.positions;
  job.full_indices = full.indices;
  job.copy_positions = copy.positions;
  job.copy_indices = copy.indices;
  job.result = &d;
  job.Run();
  std::printf("| %s | %zu (%+.1f %%) | %zu | %.3f / %.3f / %.3f | %.3f / %.3f / %.3f | %zu | %zu |\n", what,
              copy.vertex_count(), 100.0 * (static_cast<double>(copy.vertex_count()) / static_cast<double>(target) - 1.0),
              copy.triangle_count(), d.copy_to_full_mean * 1e3, d.copy_to_full_p99 * 1e3, d.copy_to_full_max * 1e3,
              d.full_to_copy_mean * 1e3, d.full_to_copy_p99 * 1e3, d.full_to_copy_max * 1e3, d.flipped, d.degenerate);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"bench_simplify: the playback simplification of a rigged model, timed by stage, and its quality"};
  std::string model_path;
  size_t target = 100'000;
  int repeat = 3;
  std::vector<std::string> copies;
  std::vector<double> multiples;
  SimplifyOptions options;
  app.add_option("model", model_path, "a rigged model (.glb, e.g. from `handrig rig SCAN -o MODEL.glb`)")->required();
  app.add_option("--target", target, "playback vertices");
  app.add_option("--repeat", repeat, "runs (median shown, each listed)")->check(CLI::PositiveNumber);
  app.add_option("--copy", copies, "playback copies (.glb) to measure as well");
  app.add_option("--sloppy-multiple", multiples, "clustering pre-pass to these multiples of the target's triangles (each a row)")
      ->delimiter(',');
  app.add_option("--sloppy-min", options.sloppy_min_triangles, "the pre-pass keeps at least these triangles");
  CLI11_PARSE(app, argc, argv);

  if (multiples.empty()) multiples.push_back(options.sloppy_multiple);
  const io::HandModel model = io::ReadHandModelGlb(model_path);
  const io::ModelMesh& full = model.mesh;
  std::printf("%s: %zu vertices, %zu triangles; target %zu\n\n", model_path.c_str(), full.vertex_count(),
              full.triangle_count(), target);
  // The multiples' runs interleaved, so the machine's load falls on all alike.
  std::printf("| sloppy multiple | run | total ms | sloppy ms (triangles) | meshopt_simplify passes ms | skin copy ms | vertices |\n");
  std::printf("|---:|---:|---:|---:|---|---:|---:|\n");
  std::vector<std::vector<double>> totals(multiples.size());
  std::vector<io::ModelMesh> made(multiples.size());
  for (int r = 0; r < repeat; ++r) {
    for (size_t k = 0; k < multiples.size(); ++k) {
      SimplifyOptions o = options;
      o.sloppy_multiple = multiples[k];
      const auto t0 = std::chrono::steady_clock::now();
      SimplifiedTriangles tri = SimplifyTriangles(full.positions, full.indices, target, o);
      const double sloppy_ms = tri.sloppy_ms;
      const size_t sloppy_triangles = tri.sloppy_triangles;
      std::string passes;
      for (double ms : tri.pass_ms) passes += (passes.empty() ? "" : " + ") + std::to_string(static_cast<int>(ms));
      const auto c0 = std::chrono::steady_clock::now();
      made[k] = SkinnedCopy(full, std::move(tri));
      const double copy_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - c0).count();
      const double total = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
      totals[k].push_back(total);
      std::printf("| %g | %d | %.0f | %.0f (%zu) | %s | %.0f | %zu |\n", multiples[k], r + 1, total, sloppy_ms, sloppy_triangles,
                  passes.c_str(), copy_ms, made[k].vertex_count());
    }
  }
  std::printf("\n");
  for (size_t k = 0; k < multiples.size(); ++k) {
    std::sort(totals[k].begin(), totals[k].end());
    std::printf("sloppy x%g: median %.0f ms\n", multiples[k], totals[k][totals[k].size() / 2]);
  }
  std::printf("\n| copy | vertices (vs target) | triangles | copy -> full mm mean / p99 / max | full -> copy mm mean / p99 / max | "
              "flipped | degenerate |\n|---|---:|---:|---|---|---:|---:|\n");
  for (size_t k = 0; k < multiples.size(); ++k) {
    char what[64];
    std::snprintf(what, sizeof what, "this build, sloppy x%g", multiples[k]);
    PrintQuality(what, full, made[k], target);
  }
  for (const std::string& path : copies) PrintQuality(path.c_str(), full, io::ReadHandModelGlb(path).mesh, target);
  return 0;
}
