// bench_skin: playback skinning, the GPU pass (pre-recorded, submit + fence wait per frame)
// against a 2-thread CPU skinning loop (the CPU references) on the same mesh in the same run.
//   bench_skin [VERTICES...] [--frames N] [--threads N] [--rates HZ...] [--seconds S] [--positions-only]
// Defaults: 100000 and 1000000 vertices (4 influences, 25 bones), 200 frames, 2 threads, inputs
// at 240 and 960 samples per second for 1 s each. Prints Markdown tables:
// - per frame: median / p99 of the GPU pass and of the CPU loop, their ratios, the GPU's p99 over
//   its median, and the largest GPU - CPU difference of the frame (positions m / normals);
// - where a GPU frame goes (medians): Submit's host part (bone data + vkQueueSubmit), the wait
//   for the fence, the dispatches' device time (timestamps), and an empty submission's round
//   trip on the same queue (the fixed cost of a submission and its fence);
// - paced input: latency from a sample's arrival to its skinned vertices (median / p99), the
//   samples skipped (newest wins), and the highest rate sustainable without skips (1 / p99).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>
#include <glm/gtc/matrix_transform.hpp>

#include "compute/play/skin_pass.h"
#include "engine/context.h"
#include "engine/sequence.h"

using namespace handrig;
using Clock = std::chrono::steady_clock;

namespace {

double Ms(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double, std::milli>(b - a).count(); }

double Pct(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(q * (v.size() - 1) + 0.5))];
}

// A hand-sized cloud skinned to 4 random bones each (weights summing to 1).
struct Mesh {
  std::vector<float> positions, normals, weights;
  std::vector<uint16_t> joints;
};
Mesh MakeMesh(size_t n, uint32_t bones) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-0.1f, 0.1f);
  std::uniform_int_distribution<int> b(0, bones - 1);
  Mesh m;
  m.positions.resize(3 * n);
  m.normals.resize(3 * n);
  m.joints.resize(4 * n);
  m.weights.resize(4 * n);
  for (size_t v = 0; v < n; ++v) {
    glm::vec3 nn(u(rng), u(rng), u(rng) + 0.3f);
    nn = glm::normalize(nn);
    float w[4], s = 0;
    for (int i = 0; i < 4; ++i) {
      m.positions[3 * v + (i % 3)] = u(rng);
      w[i] = 0.05f + std::fabs(u(rng));
      s += w[i];
      m.joints[4 * v + i] = static_cast<uint16_t>(b(rng));
    }
    for (int i = 0; i < 4; ++i) m.weights[4 * v + i] = w[i] / s;
    for (int i = 0; i < 3; ++i) m.normals[3 * v + i] = nn[i];
  }
  return m;
}

// Rigid bone matrices of frame k (a slow turn per bone).
void Pose(uint64_t k, std::vector<glm::mat4>& m) {
  for (size_t j = 0; j < m.size(); ++j) {
    const float a = 0.02f * static_cast<float>(k) + 0.1f * static_cast<float>(j);
    m[j] = glm::translate(glm::mat4(1.0f), glm::vec3(0.001f * j, 0, 0.01f * std::sin(a))) *
           glm::rotate(glm::mat4(1.0f), 0.6f * std::sin(a), glm::normalize(glm::vec3(1, 0.3f * j, 0.2f)));
  }
}

struct Paced {
  double median_ms = 0, p99_ms = 0;
  uint64_t skinned = 0, skipped = 0;
};

// Samples arrive at `rate` for `seconds`; each turn skins the newest arrived one.
template <class Skin>
Paced RunPaced(double rate, double seconds, Skin&& skin) {
  const auto t0 = Clock::now();
  const uint64_t total = static_cast<uint64_t>(rate * seconds);
  auto arrival = [&](uint64_t i) { return t0 + std::chrono::nanoseconds(static_cast<int64_t>(i * 1e9 / rate)); };
  std::vector<double> lat;
  Paced p;
  uint64_t next = 0;  // first sample not yet taken or skipped
  while (next < total) {
    auto now = Clock::now();
    if (arrival(next) > now) {
      std::this_thread::sleep_until(arrival(next));
      now = Clock::now();
    }
    uint64_t newest = next;
    while (newest + 1 < total && arrival(newest + 1) <= now) ++newest;
    p.skipped += newest - next;
    skin(newest);
    lat.push_back(Ms(arrival(newest), Clock::now()));
    ++p.skinned;
    next = newest + 1;
  }
  p.median_ms = Pct(lat, 0.5);
  p.p99_ms = Pct(lat, 0.99);
  return p;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"bench_skin: GPU skinning pass vs a CPU skinning loop"};
  std::vector<size_t> sizes = {100'000, 1'000'000};
  int frames = 200;
  unsigned threads = 2;
  std::vector<double> rates = {240, 960};
  double seconds = 1.0;
  bool positions_only = false;
  app.add_option("vertices", sizes, "mesh sizes");
  app.add_option("--frames", frames, "frames per timing");
  app.add_option("--threads", threads, "CPU loop threads");
  app.add_option("--rates", rates, "input sample rates (Hz)");
  app.add_option("--seconds", seconds, "seconds of paced input per rate");
  app.add_flag("--positions-only", positions_only, "skin positions without normals");
  CLI11_PARSE(app, argc, argv);

  engine::Context ctx;
  std::printf("device: %s; CPU loop: %u threads; %d frames; 4 influences, 25 bones\n\n", ctx.info().name.c_str(),
              threads, frames);
  std::printf("| vertices | skinning | GPU median ms | GPU p99 ms | CPU median ms | CPU p99 ms | GPU/CPU (median) | GPU/CPU (p99) | GPU/CPU (best) | GPU p99 / median | max GPU-CPU (m / normal) |\n");
  std::printf("|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
  struct Row {
    size_t n;
    SkinMethod method;
    std::vector<Paced> gpu, cpu;
    double gpu_p99 = 0, cpu_p99 = 0;
    double submit_ms = 0, wait_ms = 0, device_ms = 0, total_ms = 0;
    uint32_t slices = 0;
  };
  // An empty submission's round trip: what every frame pays before any skinning.
  std::vector<double> empty_ms;
  {
    engine::Sequence empty(ctx, 1, 0);
    empty.Begin();
    empty.Barrier();
    empty.End();
    for (int k = 0; k < frames; ++k) {
      const auto a = Clock::now();
      empty.Submit();
      empty.Wait();
      empty_ms.push_back(Ms(a, Clock::now()));
    }
  }
  std::vector<Row> rows;
  std::vector<glm::mat4> m(25);
  for (size_t n : sizes) {
    const Mesh mesh = MakeMesh(n, 25);
    const SkinMesh sm{mesh.positions, positions_only ? std::span<const float>() : std::span<const float>(mesh.normals),
                      mesh.joints, mesh.weights, 25};
    std::vector<float> op(3 * n), on(3 * n);
    for (SkinMethod method : {SkinMethod::Linear, SkinMethod::DualQuaternion}) {
      SkinPass pass(ctx, method, sm);
      auto gpu = [&](uint64_t k) {
        Pose(k, m);
        pass.Submit(m);
        pass.Wait();
      };
      auto cpu = [&](uint64_t k) {
        Pose(k, m);
        SkinOnCpu(method, sm, m, op, on, threads);
      };
      for (int w = 0; w < 5; ++w) {
        gpu(w);
        cpu(w);
      }
      // The same frame on both sides: the largest difference (the tests bound it on a rigged hand).
      double diff_p = 0, diff_n = 0;
      {
        gpu(7);
        cpu(7);
        for (size_t i = 0; i < op.size(); ++i) diff_p = std::max(diff_p, double(std::fabs(pass.positions()[i] - op[i])));
        for (size_t i = 0; i < on.size() && !positions_only; ++i) {
          diff_n = std::max(diff_n, double(std::fabs(pass.normals()[i] - on[i])));
        }
      }
      std::vector<double> tg, tc, ts, tw, td;
      for (int k = 0; k < frames; ++k) {
        auto a = Clock::now();
        Pose(k, m);
        pass.Submit(m);
        auto s = Clock::now();
        pass.Wait();
        auto b = Clock::now();
        cpu(k);
        auto c = Clock::now();
        tg.push_back(Ms(a, b));
        tc.push_back(Ms(b, c));
        ts.push_back(Ms(a, s));
        tw.push_back(Ms(s, b));
        td.push_back(pass.device_ms());
      }
      Row row{n, method, {}, {}, Pct(tg, 0.99), Pct(tc, 0.99), Pct(ts, 0.5), Pct(tw, 0.5), Pct(td, 0.5), Pct(tg, 0.5),
              pass.slices()};
      // best = fastest frame of each: what the device can do when the machine is not shared.
      std::printf("| %zu | %s | %.3f | %.3f | %.3f | %.3f | %.2f | %.2f | %.2f (%.3f / %.3f) | %.2f | %.1e / %.1e |\n", n,
                  SkinMethodName(method), Pct(tg, 0.5), Pct(tg, 0.99), Pct(tc, 0.5), Pct(tc, 0.99),
                  Pct(tg, 0.5) / Pct(tc, 0.5), Pct(tg, 0.99) / Pct(tc, 0.99), Pct(tg, 0.0) / Pct(tc, 0.0), Pct(tg, 0.0),
                  Pct(tc, 0.0), Pct(tg, 0.99) / Pct(tg, 0.5), diff_p, diff_n);
      std::fflush(stdout);
      for (double rate : rates) {
        row.gpu.push_back(RunPaced(rate, seconds, gpu));
        row.cpu.push_back(RunPaced(rate, seconds, cpu));
      }
      rows.push_back(std::move(row));
    }
  }
  std::printf("\nWhere a GPU frame goes (medians, ms; empty submission round trip %.3f)\n\n", Pct(empty_ms, 0.5));
  std::printf("| vertices | skinning | frame | Submit (host) | wait for the fence | device (timestamps) | slices |\n|---:|---|---:|---:|---:|---:|---:|\n");
  for (const Row& r : rows) {
    std::printf("| %zu | %s | %.3f | %.3f | %.3f | %.3f | %u |\n", r.n, SkinMethodName(r.method), r.total_ms, r.submit_ms,
                r.wait_ms, r.device_ms, r.slices);
  }
  std::printf("\nPaced input (newest sample wins): latency from arrival to skinned vertices\n\n");
  std::printf("| vertices | skinning | rate Hz | GPU median ms | GPU p99 ms | GPU skipped | CPU median ms | CPU p99 ms | CPU skipped |\n");
  std::printf("|---:|---|---:|---:|---:|---:|---:|---:|---:|\n");
  for (const Row& r : rows) {
    for (size_t i = 0; i < rates.size(); ++i) {
      const Paced& g = r.gpu[i];
      const Paced& c = r.cpu[i];
      std::printf("| %zu | %s | %.0f | %.3f | %.3f | %llu of %llu | %.3f | %.3f | %llu of %llu |\n", r.n,
                  SkinMethodName(r.method), rates[i], g.median_ms, g.p99_ms, (unsigned long long)g.skipped,
                  (unsigned long long)(g.skipped + g.skinned), c.median_ms, c.p99_ms, (unsigned long long)c.skipped,
                  (unsigned long long)(c.skipped + c.skinned));
    }
  }
  std::printf("\nHighest rate sustained without skips (1 / per-frame p99)\n\n| vertices | skinning | GPU Hz | CPU Hz |\n|---:|---|---:|---:|\n");
  for (const Row& r : rows) {
    std::printf("| %zu | %s | %.0f | %.0f |\n", r.n, SkinMethodName(r.method), 1000.0 / r.gpu_p99, 1000.0 / r.cpu_p99);
  }
  return 0;
}
