// handrig batch throughput: N generated scans rigged one stage after another (--sequential) and
// pipelined (load / device / encode overlapping), in the same run, with where the time goes.
//   bench_batch [--scans 20] [--vertices 1000000] [--jobs 0] [--figures] [--keep DIR]
// Each run's CPU time (user + sys of the batch process and its threads) over its wall time is the
// cores it kept busy; the machine's cores over the sequential run's busy cores is the most any
// pipelining could gain on this machine, printed beside the measured gain.
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <CLI/CLI.hpp>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>

#include <nlohmann/json.hpp>

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

int Shell(const std::string& cmd) {
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// CPU seconds (user + sys) of every child process waited for so far.
double ChildrenCpuSeconds() {
  rusage u{};
  getrusage(RUSAGE_CHILDREN, &u);
  const auto s = [](const timeval& t) { return static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_usec); };
  return s(u.ru_utime) + s(u.ru_stime);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app("handrig batch: pipelined against sequential, same scans, same run");
  int scans = 20, jobs = 0;
  size_t vertices = 1000000;
  bool figures = false;
  std::string keep, handrig = HANDRIG_BIN_PATH;
  app.add_option("--scans", scans, "generated scans")->check(CLI::Range(1, 1000));
  app.add_option("--vertices", vertices, "vertices per scan")->check(CLI::Range(size_t(20000), size_t(6000000)));
  app.add_option("--jobs", jobs, "encoding threads of the pipelined run (0: batch's default, one per core)")->check(CLI::Range(0, 64));
  app.add_flag("--figures", figures, "draw the figures too");
  app.add_option("--keep", keep, "work folder to keep (default: a temporary one, removed)");
  app.add_option("--handrig", handrig, "the handrig binary");
  CLI11_PARSE(app, argc, argv);

  const fs::path dir = keep.empty() ? fs::temp_directory_path() / ("handrig-bench-batch-" + std::to_string(getpid())) : fs::path(keep);
  fs::create_directories(dir / "scans");
  std::printf("generating %d scans of %zu vertices in %s\n", scans, vertices, dir.c_str());
  for (int i = 0; i < scans; ++i) {
    char name[64];
    std::snprintf(name, sizeof name, "scan%03d.ply", i);
    const fs::path scan = dir / "scans" / name;
    if (fs::exists(scan)) continue;
    const std::string hand = i % 3 == 2 ? " --hand left" : "";
    if (Shell(handrig + " -q generate -o " + scan.string() + " --vertices " + std::to_string(vertices) + " --seed " +
              std::to_string(100 + i) + " --orientation random" + hand) != 0) {
      std::fprintf(stderr, "bench_batch: handrig generate failed\n");
      return 1;
    }
  }
  const char* stages[] = {"load", "total", "rig", "figures", "encode_model", "write_model"};
  std::map<std::string, json> summaries;
  std::map<std::string, double> cpu_s, wall_s;  // per mode: the batch process's CPU and wall seconds
  for (const std::string mode : {"sequential", "pipelined"}) {
    const fs::path out = dir / ("out-" + mode);
    fs::remove_all(out);
    std::string cmd = handrig + " -q batch " + (dir / "scans").string() + " -o " + out.string() + " --jobs " +
                      std::to_string(jobs) + (figures ? "" : " --no-figures") + (mode == "sequential" ? " --sequential" : "") +
                      " >/dev/null";  // its JSON lines; the summaries say it all
    const double cpu0 = ChildrenCpuSeconds();
    const auto t0 = std::chrono::steady_clock::now();
    if (Shell(cmd) != 0) {
      std::fprintf(stderr, "bench_batch: %s failed\n", cmd.c_str());
      return 1;
    }
    wall_s[mode] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    cpu_s[mode] = ChildrenCpuSeconds() - cpu0;
    std::ifstream in(out / "summary.json");
    summaries[mode] = json::parse(in);
  }
  const double seq = summaries["sequential"]["scans_per_minute"], pipe = summaries["pipelined"]["scans_per_minute"];
  std::printf("\n%d scans x %zu vertices, device %s%s\n", scans, vertices,
              summaries["pipelined"]["device"].get<std::string>().c_str(), figures ? ", with figures" : "");
  std::printf("\n| mode | wall s | scans/min | ratio | CPU s | busy cores |\n|---|---:|---:|---:|---:|---:|\n");
  for (const std::string mode : {"sequential", "pipelined"}) {
    const double rate = summaries[mode]["scans_per_minute"];
    std::printf("| %s | %.1f | %.2f | %.2fx | %.1f | %.2f |\n", mode.c_str(), summaries[mode]["wall_s"].get<double>(), rate,
                rate / seq, cpu_s[mode], cpu_s[mode] / wall_s[mode]);
  }
  const long cores = sysconf(_SC_NPROCESSORS_ONLN);
  const double busy = cpu_s["sequential"] / wall_s["sequential"];
  std::printf("\nthe sequential run kept %.2f of %ld cores busy: pipelining can gain at most %.2fx here (a bound only on an "
              "otherwise idle machine: other load lowers the busy cores)\n",
              busy, cores, static_cast<double>(cores) / busy);
  std::printf("\nwhere the time goes (sum over scans, s; sequential run)\n");
  for (const char* stage : stages) {
    double sum = 0;
    for (const json& row : summaries["sequential"]["scans"]) sum += row["timings_ms"].value(stage, 0.0) / 1000.0;
    std::printf("  %-14s %8.1f\n", std::string(stage) == "total" ? "landmarks" : stage, sum);
  }
  std::printf("\npipelined / sequential throughput: %.2fx\n", pipe / seq);
  if (keep.empty()) fs::remove_all(dir);
  return 0;
}
