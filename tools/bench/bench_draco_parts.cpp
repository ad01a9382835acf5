// What storing a rigged model's mesh in parts costs and gives (issue 17: Draco alone is the time
// and the memory of `rig -o`; its encoder is single-threaded and holds ~500 bytes per vertex
// while it runs). Reads a handrig .glb and writes it again with EncodeHandModelGlb as 1, 2, 4 and
// 8 parts (DracoOptions::max_part_vertices), one thread and --threads threads: wall time, the
// process's peak resident memory during each encode (VmHWM, reset before it), vertices after
// decoding (seam copies) and bytes against one part.
//   bench_draco_parts MODEL.glb [--threads 2] [--repeat 2]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "io/gltf/hand_model_glb.h"
#include "tools/app/peak_memory.h"

using namespace handrig;
using Clock = std::chrono::steady_clock;

int main(int argc, char** argv) {
  CLI::App app("a rigged model written by handrig in 1-8 parts: time, memory, bytes");
  std::string path;
  unsigned threads = 2;
  int repeat = 2;
  app.add_option("model", path, "a handrig .glb")->required();
  app.add_option("--threads", threads, "encoding threads of the parallel rows")->check(CLI::Range(1u, 64u));
  app.add_option("--repeat", repeat, "runs per row (the fastest is shown)")->check(CLI::Range(1, 20));
  CLI11_PARSE(app, argc, argv);

  try {
    const io::HandModel model = io::ReadHandModelGlb(path);
    const size_t n = model.mesh.vertex_count();
    const double arrays_mb = (model.mesh.positions.size() * 4 + model.mesh.normals.size() * 4 +
                              model.mesh.weights.size() * 4 + model.mesh.joints.size() * 2 + model.mesh.indices.size() * 4) /
                             1e6;
    std::printf("%s: %zu vertices, %zu triangles\n", path.c_str(), n, model.mesh.triangle_count());
    std::printf("| parts | vertices decoded (seams) | threads | encode s | peak MB during | bytes | vs 1 part |\n"
                "|---:|---:|---:|---:|---:|---:|---:|\n");
    size_t one = 0;
    for (const size_t parts : {size_t{1}, size_t{2}, size_t{4}, size_t{8}}) {
      for (const unsigned t : {1u, threads}) {
        if (parts == 1 && t > 1) continue;
        io::DracoOptions options;
        options.max_part_vertices = parts == 1 ? 0 : (n + parts - 1) / parts;
        options.encode_threads = t;
        double best = 1e30, peak = 0;
        std::vector<uint8_t> glb;
        for (int r = 0; r < repeat; ++r) {
          app::TakePeakRssMb();
          const auto t0 = Clock::now();
          glb = io::EncodeHandModelGlb(model, options);
          best = std::min(best, std::chrono::duration<double>(Clock::now() - t0).count());
          peak = std::max(peak, app::TakePeakRssMb());
        }
        const size_t decoded = io::DecodeHandModelGlb(glb, path).mesh.vertex_count();
        if (parts == 1) one = glb.size();
        std::printf("| %zu | %zu (+%.2f %%) | %u | %.2f | %.0f | %zu | %.3fx |\n", parts, decoded,
                    100.0 * (double(decoded) / double(n) - 1.0), t, best, peak, glb.size(),
                    double(glb.size()) / double(one));
      }
    }
    std::printf("(peak: the whole process, the model read in included: %.0f MB of its arrays)\n", arrays_mb);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_draco_parts: %s\n", e.what());
    return 1;
  }
  return 0;
}
