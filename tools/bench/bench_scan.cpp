// Scan to model against Draco alone (issue 17's table): `handrig rig` as a user runs it, and
// Debian's `draco_encoder -cl 7 -qp 14` on the same PLY, interleaved in the same run, each a
// process of its own: wall time and CPU time (user + system, all threads; medians) and peak RSS
// (wait4's ru_maxrss and ru_utime + ru_stime), the rig's stage times
// from its report, and the model's size against draco_encoder's for positions + normals.
//   bench_scan [--sizes 1,5] [--repeat 3] [--target-vertices 100000] [--keep DIR] [--baseline-handrig BIN]
// --baseline-handrig adds the landmarks and both `rig -o` rows of another handrig binary (an earlier
// build), its runs interleaved with the others', for a before/after in one run.
// --with-others then runs bench_skin (100k vertices), bench_rig --weights-only (1M) and bench_batch
// (10 x 1M scans), prints their tables, and ends with issue 17's table from this one run: every
// row with its peer and its target.
// Sizes are millions of vertices of `handrig generate` scans (seed 7, paper frame).
#include <fcntl.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <CLI/CLI.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "io/mesh/mesh_io.h"
#include "tools/bench/ply_with_normals.h"
#include "core/vertex_normals.h"

extern char** environ;

namespace fs = std::filesystem;
using nlohmann::json;
using Clock = std::chrono::steady_clock;

namespace {

struct ProcessRun {
  double wall_s = 0;    // spawn to exit
  double peak_mb = 0;   // ru_maxrss of the child
  double cpu_s = 0;     // user + system time of the child and its threads
  int status = -1;      // exit status (-1: killed or not started)
};

// argv[0] is the program (looked up on PATH); stdout and stderr go to /dev/null unless verbose,
// stdout to stdout_path where one is given.
ProcessRun Run(const std::vector<std::string>& args, bool verbose, const std::string& stdout_path = {}) {
  std::vector<char*> argv;
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  if (!stdout_path.empty()) {
    posix_spawn_file_actions_addopen(&actions, 1, stdout_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  } else if (!verbose) {
    posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
  }
  if (!verbose) posix_spawn_file_actions_addopen(&actions, 2, "/dev/null", O_WRONLY, 0);
  ProcessRun r;
  const auto t0 = Clock::now();
  pid_t pid = 0;
  const int err = posix_spawnp(&pid, argv[0], &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (err != 0) return r;
  int status = 0;
  rusage usage{};
  if (wait4(pid, &status, 0, &usage) != pid) return r;
  r.wall_s = std::chrono::duration<double>(Clock::now() - t0).count();
  r.peak_mb = static_cast<double>(usage.ru_maxrss) / 1024.0;
  const auto seconds = [](const timeval& t) { return static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_usec); };
  r.cpu_s = seconds(usage.ru_utime) + seconds(usage.ru_stime);
  r.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

double Median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// The scan with per-vertex normals, binary PLY: what draco_encoder compresses for the size row.
void WritePlyWithNormals(const fs::path& path, const handrig::io::Mesh& mesh) {
  std::vector<float> normals(mesh.positions.size());
  handrig::ComputeVertexNormals(mesh.positions, mesh.indices, normals);
  handrig::bench::WritePlyWithNormals(path.string(), mesh.positions, normals, mesh.indices);
}

struct Cell {
  std::vector<double> wall, peak, cpu;
  json report;  // the last run's report (handrig's commands)
  void Add(const ProcessRun& r) {
    wall.push_back(r.wall_s);
    peak.push_back(r.peak_mb);
    cpu.push_back(r.cpu_s);
  }
};

// The cells of a Markdown table's row: split at '|', trimmed, the empty ends dropped.
std::vector<std::string> Cells(const std::string& line) {
  std::vector<std::string> out;
  std::string cell;
  std::istringstream in(line);
  while (std::getline(in, cell, '|')) {
    const size_t a = cell.find_first_not_of(' '), b = cell.find_last_not_of(' ');
    out.push_back(a == std::string::npos ? "" : cell.substr(a, b - a + 1));
  }
  if (!out.empty() && out.front().empty()) out.erase(out.begin());
  return out;
}

// The cell under `column` in the first table of `text` that has that column, in the row whose
// first cells are `key` (e.g. {"100000", "lbs"}; {}: the first row); empty where there is none.
std::string TableCell(const std::string& text, const std::string& column, const std::vector<std::string>& key) {
  std::istringstream in(text);
  std::string line;
  long index = -1;
  while (std::getline(in, line)) {
    if (line.rfind('|', 0) != 0) {
      if (index >= 0) return {};  // that table ended
      continue;
    }
    const std::vector<std::string> cells = Cells(line);
    if (index < 0) {
      const auto it = std::find(cells.begin(), cells.end(), column);
      if (it != cells.end()) index = it - cells.begin();
      continue;
    }
    if (cells.empty() || cells[0].find("---") != std::string::npos) continue;  // the header's rule
    if (cells.size() <= static_cast<size_t>(index) || cells.size() < key.size()) continue;
    if (std::equal(key.begin(), key.end(), cells.begin())) return cells[index];
  }
  return {};
}

// The number after `prefix` on the line that starts with it.
std::string AfterPrefix(const std::string& text, const std::string& prefix) {
  const size_t at = text.find(prefix);
  if (at == std::string::npos) return {};
  const size_t end = text.find_first_of(" \n:", at + prefix.size());
  return text.substr(at + prefix.size(), end == std::string::npos ? std::string::npos : end - at - prefix.size());
}

std::string Slurp(const fs::path& path) {
  std::ifstream in(path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// bench_skin, bench_rig and bench_batch (beside this binary), their tables, then issue 17's.
bool RunOthers(const fs::path& dir, std::map<std::string, std::map<std::string, double>>& summary, int batch_scans,
               bool verbose) {
  struct Other {
    const char* name;
    std::vector<std::string> args;
  };
  const std::vector<Other> others = {
      {"bench_skin", {BENCH_SKIN_PATH, "100000", "--rates", "240", "--seconds", "0.5"}},
      {"bench_rig", {BENCH_RIG_PATH, "--repeat", "3", "--weights-only", "1000000"}},
      {"bench_batch", {BENCH_BATCH_PATH, "--scans", std::to_string(batch_scans), "--vertices", "1000000", "--handrig", HANDRIG_BIN_PATH}},
  };
  std::map<std::string, std::string> out;
  for (const Other& o : others) {
    const fs::path path = dir / (std::string(o.name) + ".txt");
    std::fflush(stdout);
    const ProcessRun run = Run(o.args, verbose, path.string());
    if (run.status != 0) {
      std::fprintf(stderr, "bench_scan: %s exited with %d\n", o.args[0].c_str(), run.status);
      return false;
    }
    out[o.name] = Slurp(path);
    std::printf("\n## %s\n\n%s", o.name, out[o.name].c_str());
  }
  const auto f = [](const std::string& cell) { return cell.empty() ? std::string("?") : cell; };
  std::printf("\n## Issue 17's table, this run\n\n| work | handrig | peer, same run | ratio | target |\n|---|---:|---|---:|---|\n");
  for (const auto& [label, v] : summary) {
    std::printf("| `rig -o --report`, %s | %.2f s | draco_encoder -cl 7 -qp 14: %.2f s | %.2fx | <= 1.0x |\n", label.c_str(),
                v.at("model_s"), v.at("draco_s"), v.at("model"));
    std::printf("| landmarks only (`rig --report`), %s | %.2f s | same | %.2fx | <= 0.20x |\n", label.c_str(), v.at("landmarks_s"),
                v.at("landmarks"));
    std::printf("| `rig -o --target-vertices`, %s | %.2f s, peak %.0f MB | same | %.2fx | <= 1.0x, peak <= 2048 MB |\n", label.c_str(),
                v.at("model_playback_s"), v.at("model_playback_peak_mb"), v.at("model_playback"));
    if (v.count("glb_mb"))
      std::printf("| .glb with skin, %s | %.2f MB | draco_encoder positions + normals: %.2f MB | %.2fx | <= 1.1x |\n", label.c_str(),
                  v.at("glb_mb"), v.at("drc_mb"), v.at("glb_mb") / v.at("drc_mb"));
  }
  const std::string& skin = out["bench_skin"];
  std::printf("| LBS skinning, 100k vertices, per frame | GPU median %s ms, p99/median %s | CPU loop (2 threads): %s ms | %s | <= 1.2x, p99 <= 1.5x median |\n",
              f(TableCell(skin, "GPU median ms", {"100000", "lbs"})).c_str(), f(TableCell(skin, "GPU p99 / median", {"100000", "lbs"})).c_str(),
              f(TableCell(skin, "CPU median ms", {"100000", "lbs"})).c_str(), f(TableCell(skin, "GPU/CPU (median)", {"100000", "lbs"})).c_str());
  const std::string& rig = out["bench_rig"];
  std::printf("| skin-weight shader pass, 1M | %s ms wall | CPU job: %s ms | CPU / GPU %s (CPU time: %s) | >= 0.8x |\n",
              f(TableCell(rig, "weights GPU wall ms", {})).c_str(), f(TableCell(rig, "weights CPU ms", {})).c_str(),
              f(TableCell(rig, "CPU / GPU wall", {})).c_str(), f(TableCell(rig, "CPU job / GPU pass", {})).c_str());
  const std::string& batch = out["bench_batch"];
  std::printf("| `handrig batch`, %d x 1M, pipelined | %s scans/min | sequential: %s scans/min | %s (at most %s here, if the machine was otherwise idle) | >= 1.8x |\n",
              batch_scans, f(TableCell(batch, "scans/min", {"pipelined"})).c_str(), f(TableCell(batch, "scans/min", {"sequential"})).c_str(),
              f(AfterPrefix(batch, "pipelined / sequential throughput: ")).c_str(), f(AfterPrefix(batch, "pipelining can gain at most ")).c_str());
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app("scan to model against draco_encoder alone, same scans, same run");
  std::vector<double> sizes = {1, 5};
  int repeat = 3;
  size_t target_vertices = 100000;
  bool verbose = false;
  std::string keep, handrig = HANDRIG_BIN_PATH, draco = "draco_encoder", baseline;
  bool with_others = false;
  int batch_scans = 10;
  app.add_option("--sizes", sizes, "scan sizes, millions of vertices")->delimiter(',')->check(CLI::Range(0.05, 5.0));
  app.add_option("--repeat", repeat, "runs of each command (the median is shown)")->check(CLI::Range(1, 50));
  app.add_option("--target-vertices", target_vertices, "playback copy of the `rig -o --target-vertices` row");
  app.add_option("--keep", keep, "work folder to keep (default: a temporary one, removed)");
  app.add_option("--handrig", handrig, "the handrig binary");
  app.add_option("--baseline-handrig", baseline, "also time the landmarks and `rig -o` of this handrig binary (an earlier build), interleaved");
  app.add_option("--draco-encoder", draco, "the draco_encoder binary");
  app.add_flag("-v", verbose, "show the commands' output");
  app.add_flag("--with-others", with_others, "also run bench_skin, bench_rig --weights-only and bench_batch, then print issue 17's whole table");
  app.add_option("--batch-scans", batch_scans, "scans of the bench_batch run (--with-others)")->check(CLI::Range(2, 100));
  CLI11_PARSE(app, argc, argv);

  const fs::path dir = keep.empty() ? fs::temp_directory_path() / ("handrig-bench-scan-" + std::to_string(getpid())) : fs::path(keep);
  fs::create_directories(dir);
  std::printf("| scan | work | handrig median s | peak RSS MB | draco_encoder median s | its peak MB | ratio | CPU s (user+sys): handrig / draco_encoder |\n");
  std::printf("|---|---|---:|---:|---:|---:|---:|---:|\n");
  std::ostringstream stages, files;
  std::map<std::string, std::map<std::string, double>> summary;  // per scan label: ratios and figures for the last table
  for (const double millions : sizes) {
    const auto vertices = static_cast<size_t>(millions * 1e6);
    char label[32];
    std::snprintf(label, sizeof label, "%gM", millions);
    const fs::path scan = dir / (std::string("scan") + label + ".ply");
    if (!fs::exists(scan) &&
        Run({handrig, "-q", "generate", "-o", scan.string(), "--vertices", std::to_string(vertices), "--seed", "7"}, verbose)
                .status != 0) {
      std::fprintf(stderr, "bench_scan: handrig generate failed\n");
      return 1;
    }
    const handrig::io::Mesh mesh = handrig::io::LoadMesh(scan.string());
    const fs::path with_normals = dir / (std::string("scan") + label + "-normals.ply");
    WritePlyWithNormals(with_normals, mesh);
    const std::string model = (dir / "model.glb").string(), report = (dir / "report.json").string();
    const std::string target = std::to_string(target_vertices);
    // Each command's runs interleaved with the others', so load on the machine falls on all alike.
    std::map<std::string, Cell> cells;
    std::vector<std::pair<std::string, std::vector<std::string>>> commands = {
        {"draco", {draco, "-i", scan.string(), "-o", (dir / "scan.drc").string(), "-cl", "7", "-qp", "14"}},
        {"draco_normals", {draco, "-i", with_normals.string(), "-o", (dir / "normals.drc").string(), "-cl", "7", "-qp", "14"}},
        {"landmarks", {handrig, "-q", "rig", scan.string(), "--report", report}},
        {"model", {handrig, "-q", "rig", scan.string(), "-o", model, "--report", report}},
        {"model_playback", {handrig, "-q", "rig", scan.string(), "-o", model, "--report", report, "--target-vertices", target}},
    };
    if (!baseline.empty()) {
      commands.insert(commands.begin() + 3, {"landmarks_baseline", {baseline, "-q", "rig", scan.string(), "--report", report}});
      // The baseline's model to its own file: the size row is this build's.
      const std::string baseline_model = (dir / "baseline.glb").string();
      commands.insert(commands.begin() + 5,
                      {"model_baseline", {baseline, "-q", "rig", scan.string(), "-o", baseline_model, "--report", report}});
      commands.push_back({"model_playback_baseline", {baseline, "-q", "rig", scan.string(), "-o", baseline_model, "--report",
                                                      report, "--target-vertices", target}});
    }
    for (int r = 0; r < repeat; ++r) {
      for (const auto& [name, args] : commands) {
        const ProcessRun run = Run(args, verbose);
        if (run.status != 0) {
          std::fprintf(stderr, "bench_scan: %s exited with %d\n", args[0].c_str(), run.status);
          return 1;
        }
        Cell& cell = cells[name];
        ProcessRun counted = run;
        if (args[0] == handrig || args[0] == baseline) {
          // handrig resets the kernel's high-water mark between its stages (its report's
          // peak_rss_mb), which also resets what wait4 sees: the peak is the largest stage's.
          cell.report = json::parse(std::ifstream(report));
          const json peaks = cell.report.value("peak_rss_mb", json::object());
          for (const auto& [stage, mb] : peaks.items()) {
            counted.peak_mb = std::max(counted.peak_mb, mb.get<double>());
          }
        }
        cell.Add(counted);
      }
      if (r == 0) {
        // Sizes from the first round (the files are the same every round): `model` is the
        // playback run's full model, the same bytes as the plain `rig -o` run's.
        const auto glb = fs::file_size(model), drc = fs::file_size(dir / "normals.drc");
        const fs::path playback = dir / "model.playback.glb";
        char line[256];
        std::snprintf(line, sizeof line, "| %s | .glb with skin (full + playback %.2f MB) | %.2f MB | draco_encoder positions + normals | %.2f MB | %.2fx |\n",
                      label, fs::exists(playback) ? fs::file_size(playback) / 1e6 : 0.0, glb / 1e6, drc / 1e6,
                      static_cast<double>(glb) / static_cast<double>(drc));
        files << line;
        summary[label]["glb_mb"] = glb / 1e6;
        summary[label]["drc_mb"] = drc / 1e6;
      }
    }
    const double draco_s = Median(cells["draco"].wall), draco_mb = Median(cells["draco"].peak);
    const auto row = [&](const char* work, const Cell& c) {
      std::printf("| %s | %s | %.2f | %.0f | %.2f | %.0f | %.2fx | %.2f / %.2f |\n", label, work, Median(c.wall), Median(c.peak),
                  draco_s, draco_mb, Median(c.wall) / draco_s, Median(c.cpu), Median(cells["draco"].cpu));
    };
    summary[label].insert({{"landmarks", Median(cells["landmarks"].wall) / draco_s},
                      {"model", Median(cells["model"].wall) / draco_s},
                      {"model_playback", Median(cells["model_playback"].wall) / draco_s},
                      {"draco_s", draco_s},
                      {"model_s", Median(cells["model"].wall)},
                      {"landmarks_s", Median(cells["landmarks"].wall)},
                      {"model_playback_s", Median(cells["model_playback"].wall)},
                      {"model_peak_mb", Median(cells["model"].peak)},
                      {"model_playback_peak_mb", Median(cells["model_playback"].peak)}});
    row("landmarks only (`rig --report`)", cells["landmarks"]);
    if (!baseline.empty()) row("landmarks only, baseline binary", cells["landmarks_baseline"]);
    row("`rig -o --report`", cells["model"]);
    if (!baseline.empty()) row("`rig -o --report`, baseline binary", cells["model_baseline"]);
    row(("`rig -o --report --target-vertices " + target + "`").c_str(), cells["model_playback"]);
    if (!baseline.empty()) row(("`rig -o --report --target-vertices " + target + "`, baseline binary").c_str(), cells["model_playback_baseline"]);
    stages << "| " << label << " | ";
    const json& report_json = cells["model_playback"].report;  // this build's (the baseline's run writes its own cell)
    const json timings = report_json.contains("timings_ms") ? report_json["timings_ms"] : json::object();
    for (const auto& [stage, ms] : timings.items()) {
      char part[96];
      std::snprintf(part, sizeof part, "%s %.2f, ", stage.c_str(), ms.get<double>() / 1000.0);
      stages << part;
    }
    stages << "| ";
    const json peaks = report_json.value("peak_rss_mb", json::object());
    for (const auto& [stage, mb] : peaks.items()) {
      char part[96];
      std::snprintf(part, sizeof part, "%s %.0f, ", stage.c_str(), mb.get<double>());
      stages << part;
    }
    stages << "|\n";
  }
  std::printf("\n| scan | model size | handrig | peer | its size | ratio |\n|---|---|---:|---|---:|---:|\n%s",
              files.str().c_str());
  std::printf("\nstage times of the last `rig -o --target-vertices` run (s, from its report's timings_ms; "
              "encode_full and rig_simplify + encode_playback run side by side; peak resident MB per stage, its peak_rss_mb):\n"
              "| scan | stage s | stage peak MB |\n|---|---|---|\n%s",
              stages.str().c_str());
  if (with_others && !RunOthers(dir, summary, batch_scans, verbose)) return 1;
  if (keep.empty()) fs::remove_all(dir);
  return 0;
}
