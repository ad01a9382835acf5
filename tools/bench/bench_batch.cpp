// handrig batch throughput: N generated scans rigged one stage after another (--sequential) and
// pipelined (load / device / encode overlapping), in the same run, with where the time goes.
//   bench_batch [--scans 20] [--vertices 1000000] [--jobs 0] [--figures] [--keep DIR]
#include <sys/wait.h>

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
  for (const std::string mode : {"sequential", "pipelined"}) {
    const fs::path out = dir / ("out-" + mode);
    fs::remove_all(out);
    std::string cmd = handrig + " -q batch " + (dir / "scans").string() + " -o " + out.string() + " --jobs " +
                      std::to_string(jobs) + (figures ? "" : " --no-figures") + (mode == "sequential" ? " --sequential" : "") +
                      " >/dev/null";  // its JSON lines; the summaries say it all
    if (Shell(cmd) != 0) {
      std::fprintf(stderr, "bench_batch: %s failed\n", cmd.c_str());
      return 1;
    }
    std::ifstream in(out / "summary.json");
    summaries[mode] = json::parse(in);
  }
  const double seq = summaries["sequential"]["scans_per_minute"], pipe = summaries["pipelined"]["scans_per_minute"];
  std::printf("\n%d scans x %zu vertices, device %s%s\n", scans, vertices,
              summaries["pipelined"]["device"].get<std::string>().c_str(), figures ? ", with figures" : "");
  std::printf("%-11s %9s %12s %8s\n", "mode", "wall s", "scans/min", "ratio");
  for (const std::string mode : {"sequential", "pipelined"}) {
    const double rate = summaries[mode]["scans_per_minute"];
    std::printf("%-11s %9.1f %12.2f %7.2fx\n", mode.c_str(), summaries[mode]["wall_s"].get<double>(), rate, rate / seq);
  }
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
