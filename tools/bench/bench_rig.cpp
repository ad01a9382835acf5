// bench_rig: the rig's stages on generated hands, GPU pass against the CPU reference (2 threads)
// on the same data in the same run, alternating run by run. Prints Markdown tables.
//   bench_rig [VERTICES...] [--repeat N] [--threads N] [--playback N] [--weights-only] [--sweeps]
// Defaults: 100000 and 1000000 vertices, median of 3 runs, 2 CPU threads, playback mesh of 100000.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <sys/resource.h>

#include <CLI/CLI.hpp>

#include "compute/rig/hand_model.h"
#include "compute/rig/rig.h"
#include "compute/rig/simplify.h"
#include "compute/rig/skeleton.h"
#include "compute/rig/skin_bones.h"
#include "compute/rig/skin_weights.h"
#include "compute/rig/vertex_graph.h"
#include "engine/context.h"
#include "tools/synth/generate.h"

using namespace handrig;
using Clock = std::chrono::steady_clock;

namespace {

double Ms(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

template <class F>
double MedianMs(int repeat, F&& f) {
  std::vector<double> t;
  for (int r = 0; r < repeat; ++r) {
    const auto t0 = Clock::now();
    f();
    t.push_back(Ms(t0));
  }
  std::sort(t.begin(), t.end());
  return t[t.size() / 2];
}

// CPU time of the whole process (every thread: lavapipe's too), ms.
double ProcessCpuMs() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return (u.ru_utime.tv_sec + u.ru_stime.tv_sec) * 1e3 + (u.ru_utime.tv_usec + u.ru_stime.tv_usec) * 1e-3;
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

struct Row {
  size_t vertices = 0;
  double skeleton_ms = 0, graph_ms = 0, cpu_ms = 0, gpu_wall_ms = 0, gpu_device_ms = 0, simplify_ms = 0;
  SkinWeightsStats cpu, gpu;
  size_t playback_vertices = 0;
  size_t mismatched_vertices = 0;
  double rig_gpu_ms = 0, rig_cpu_ms = 0;  // RigHand end to end (model + playback mesh)
  double gpu_first_ms = 0;                // the pass's first run (fresh buffers)
  double cpu_cpu_ms = 0, gpu_cpu_ms = 0;  // process CPU time (all threads) of the CPU job and the GPU pass
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"bench_rig: skeleton, skin weights (GPU vs CPU reference) and playback simplification on generated hands"};
  std::vector<size_t> sizes;
  int repeat = 3;
  unsigned threads = 2;
  size_t playback = 100'000;
  bool weights_only = false;
  bool sweeps = false;
  app.add_option("vertices", sizes, "vertex counts of the generated hands (default 100000 1000000)");
  app.add_option("--repeat", repeat, "runs per measurement (median)")->check(CLI::Range(1, 50));
  app.add_option("--threads", threads, "CPU reference threads")->check(CLI::Range(1, 64));
  app.add_option("--playback", playback, "playback mesh target vertices");
  app.add_flag("--weights-only", weights_only, "only the skin weights (no RigHand end to end, no simplification)");
  app.add_flag("--sweeps", sweeps, "also print each GPU relaxation sweep's device time and changed blocks");
  CLI11_PARSE(app, argc, argv);
  if (sizes.empty()) sizes = {100'000, 1'000'000};

  engine::Context ctx;
  std::printf("device: %s; CPU reference: %u threads; median of %d runs\n\n", ctx.info().name.c_str(), threads, repeat);
  const auto t_pipelines = Clock::now();
  SkinWeightsPass pass(ctx);  // lavapipe compiles the shaders here (JIT; the pipeline cache may hold them)
  const double pipelines_ms = Ms(t_pipelines);
  std::vector<Row> rows;
  for (size_t target : sizes) {
    synth::HandParams params;
    params.target_vertices = target;
    params.threads = static_cast<int>(threads);
    const synth::GeneratedHand hand = synth::GenerateHand(params);
    Row row;
    row.vertices = hand.mesh.vertex_count();
    const size_t n = row.vertices;

    Skeleton skeleton;
    std::vector<float> positions;
    std::vector<SkinBone> bones;
    row.skeleton_ms = MedianMs(repeat, [&] {
      skeleton = BuildSkeleton(*hand.truth);
      positions = ToModelSpace(skeleton, hand.mesh.positions);
      bones = MakeSkinBones(skeleton, positions);
    });
    VertexGraph graph;
    row.graph_ms = MedianMs(repeat, [&] { graph = BuildVertexGraph(positions, hand.mesh.indices, 1e-5f, threads); });

    std::vector<uint16_t> cpu_joints(4 * n), gpu_joints(4 * n);
    std::vector<float> cpu_weights(4 * n), gpu_weights(4 * n);
    SkinWeightsJob job;
    job.positions = positions;
    job.graph_offsets = graph.offsets;
    job.graph_edges = graph.neighbours;
    job.bones = bones;
    ScaleSkinWeightsToHand(job, skeleton.hand_length_m);

    // The CPU job and the GPU pass alternate, run by run, so both see the same load.
    const auto t_first = Clock::now();
    job.joints = gpu_joints;
    job.weights = gpu_weights;
    job.stats = &row.gpu;
    pass.Run(job);  // warm-up: buffers
    row.gpu_first_ms = Ms(t_first);
    std::vector<double> cpu_wall, cpu_time, gpu_wall, gpu_time, device;
    for (int r = 0; r < repeat; ++r) {
      job.joints = cpu_joints;
      job.weights = cpu_weights;
      job.stats = &row.cpu;
      auto c0 = ProcessCpuMs();
      auto t0 = Clock::now();
      job.Run(threads);
      cpu_wall.push_back(Ms(t0));
      cpu_time.push_back(ProcessCpuMs() - c0);
      job.joints = gpu_joints;
      job.weights = gpu_weights;
      job.stats = &row.gpu;
      c0 = ProcessCpuMs();
      t0 = Clock::now();
      pass.Run(job);
      gpu_wall.push_back(Ms(t0));
      gpu_time.push_back(ProcessCpuMs() - c0);
      device.push_back(pass.last_device_ms());
    }
    row.cpu_ms = Median(cpu_wall);
    row.gpu_wall_ms = Median(gpu_wall);
    row.cpu_cpu_ms = Median(cpu_time);
    row.gpu_cpu_ms = Median(gpu_time);
    row.gpu_device_ms = Median(device);
    for (size_t v = 0; v < n; ++v) {
      bool same = true;
      for (int i = 0; i < 4; ++i) {
        same = same && cpu_joints[4 * v + i] == gpu_joints[4 * v + i] &&
               std::abs(cpu_weights[4 * v + i] - gpu_weights[4 * v + i]) <= 1e-5f;
      }
      row.mismatched_vertices += !same;
    }

    io::HandModel model = MakeHandModel(skeleton, io::SkeletonLayout::WebXR, positions, hand.mesh.indices, cpu_joints,
                                        cpu_weights, "bench");
    RigHandOptions rig;
    rig.layout = io::SkeletonLayout::WebXR;
    rig.threads = threads;
    rig.playback_vertices = playback < n * 9 / 10 ? playback : 0;
    if (weights_only) {
      rows.push_back(row);
      continue;
    }
    row.rig_gpu_ms = MedianMs(repeat, [&] { RigHand(&ctx, hand.mesh, *hand.truth, rig); });
    row.rig_cpu_ms = MedianMs(repeat, [&] { RigHand(nullptr, hand.mesh, *hand.truth, rig); });
    if (playback < n * 9 / 10) {
      SimplifyReport rep;
      row.simplify_ms = MedianMs(repeat, [&] { SimplifySkinnedMesh(model.mesh, playback, &rep); });
      row.playback_vertices = rep.vertices;
    }
    rows.push_back(row);
    std::fprintf(stderr, "%zu vertices done\n", n);
  }

  std::printf("| vertices | skeleton + bones ms | vertex graph ms | weights CPU ms | weights GPU wall ms | GPU device ms | CPU / GPU wall | CPU / GPU device | GPU sweeps | mismatched vertices | simplify to %zu ms (vertices) |\n",
              playback);
  std::printf("|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
  for (const Row& r : rows) {
    std::printf("| %zu | %.1f | %.1f | %.1f | %.1f | %.1f | %.2f | %.2f | %u | %zu | %s |\n", r.vertices, r.skeleton_ms, r.graph_ms,
                r.cpu_ms, r.gpu_wall_ms, r.gpu_device_ms, r.cpu_ms / r.gpu_wall_ms, r.cpu_ms / r.gpu_device_ms, r.gpu.sweeps,
                r.mismatched_vertices,
                r.playback_vertices ? (std::to_string(static_cast<int>(std::lround(r.simplify_ms))) + " (" +
                                       std::to_string(r.playback_vertices) + ")").c_str()
                                    : "-");
  }
  std::printf("\nStages (CPU wall ms with %u threads / GPU device ms):\n\n", threads);
  std::printf("| vertices | seeds | graph distances | weights | smoothing | GPU upload (host) | GPU download (host) |\n");
  std::printf("|---:|---:|---:|---:|---:|---:|---:|\n");
  for (const Row& r : rows) {
    std::printf("| %zu | %.1f / %.1f | %.1f / %.1f | %.1f / %.1f | %.1f / %.1f | %.1f | %.1f |\n", r.vertices, r.cpu.seed_ms,
                r.gpu.seed_ms, r.cpu.distance_ms, r.gpu.distance_ms, r.cpu.weights_ms, r.gpu.weights_ms, r.cpu.smooth_ms,
                r.gpu.smooth_ms, r.gpu.upload_ms, r.gpu.download_ms);
  }
  std::printf("\nProcess CPU time, all threads (lavapipe's too), ms: the work each does, less sensitive to other load than wall time:\n\n");
  std::printf("| vertices | CPU job | GPU pass | CPU job / GPU pass |\n|---:|---:|---:|---:|\n");
  for (const Row& r : rows) std::printf("| %zu | %.1f | %.1f | %.2f |\n", r.vertices, r.cpu_cpu_ms, r.gpu_cpu_ms, r.cpu_cpu_ms / r.gpu_cpu_ms);
  std::printf("\nGPU pass: pipelines created in %.0f ms (lavapipe: JIT compile); first run (fresh buffers) wall ms:", pipelines_ms);
  for (const Row& r : rows) std::printf(" %zu: %.0f;", r.vertices, r.gpu_first_ms);
  std::printf("\n");
  if (sweeps) {
    for (const Row& r : rows) {
      std::printf("\nRelaxation sweeps, %zu vertices (device ms, blocks of 256 vertices changed):", r.vertices);
      for (size_t k = 0; k < r.gpu.sweep_ms.size(); ++k) std::printf(" %.1f (%u)", r.gpu.sweep_ms[k], r.gpu.sweep_blocks[k]);
      std::printf("\n");
    }
  }
  if (weights_only) return 0;
  std::printf("\nRigHand end to end (skeleton, graph, weights, model with normals, playback mesh when smaller), wall ms:\n\n");
  std::printf("| vertices | GPU weights | CPU reference weights |\n|---:|---:|---:|\n");
  for (const Row& r : rows) std::printf("| %zu | %.0f | %.0f |\n", r.vertices, r.rig_gpu_ms, r.rig_cpu_ms);
  return 0;
}
