// `handrig batch INPUT -o OUT_DIR`: every scan of a folder or manifest becomes a model, a report
// and its figures, in a three-stage pipeline so the device is busy while the next scan loads
// and the last one is compressed:
//   loader thread  -> hash (skip when up to date) + load
//   main thread    -> landmarks, rig, figures (the Vulkan device's work, one context)
//   --jobs threads -> Draco encoding, model and report files
// Failures are per scan; outputs are atomic and the report is written last, so a re-run after
// a crash or Ctrl-C skips what is complete and current. `--shard I/N` takes a fixed share of
// the inputs (for Slurm arrays, Kubernetes Indexed Jobs, GNU parallel); `--merge` combines the
// shards' summaries.
#include "tools/app/batch.h"

#include <signal.h>
#include <unistd.h>

#include <spdlog/spdlog.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <optional>
#include <thread>

#include <nlohmann/json.hpp>

#include "io/report/report.h"
#include "io/text/utf8.h"
#include "tools/app/batch_inputs.h"
#include "tools/app/rig_pipeline.h"
#include "core/atomic_file.h"

namespace handrig::app {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using Clock = std::chrono::steady_clock;

// Ctrl-C / SIGTERM: finish the scans in flight, start no new one; a second signal exits at once
// (atomic writes leave no partial file; the next run removes the temporaries).
std::atomic<int> g_signals{0};
void OnSignal(int) {
  if (g_signals.fetch_add(1) >= 1) _exit(130);
}

// A bounded queue between two stages (capacity 1 keeps at most one scan waiting per stage).
template <typename T>
class StageQueue {
 public:
  explicit StageQueue(size_t capacity) : capacity_(capacity) {}
  void Push(T item) {
    std::unique_lock lock(mutex_);
    not_full_.wait(lock, [&] { return items_.size() < capacity_; });
    items_.push_back(std::move(item));
    not_empty_.notify_one();
  }
  std::optional<T> Pop() {
    std::unique_lock lock(mutex_);
    not_empty_.wait(lock, [&] { return !items_.empty() || closed_; });
    if (items_.empty()) return std::nullopt;
    T item = std::move(items_.front());
    items_.pop_front();
    not_full_.notify_one();
    return item;
  }
  void Close() {
    std::lock_guard lock(mutex_);
    closed_ = true;
    not_empty_.notify_all();
  }

 private:
  size_t capacity_;
  std::deque<T> items_;
  bool closed_ = false;
  std::mutex mutex_;
  std::condition_variable not_empty_, not_full_;
};

// One scan's line in the summary.
struct Row {
  std::string name, scan, status = "interrupted", reason, sha256;  // status: done | skipped | failed | interrupted
  json report = nullptr;                                           // the landmarks report (done or skipped)
  std::map<std::string, double> timings_ms;
  double scan_s = 0;                                               // first stage start to last stage end
};

struct Item {
  size_t index = 0;                      // into the rows
  RigRequest request;
  std::optional<LoadedScan> scan;
  std::optional<RigWork> work;
  Clock::time_point started;
};

struct Outputs {
  fs::path model, report, figures;
};

Outputs OutputsOf(const BatchRequest& o, const std::string& name) {
  const fs::path base = fs::path(o.out) / name;
  return {base.string() + ".glb", base.string() + ".json", base.string() + ".figures"};
}

json Settings(const BatchRequest& o) {
  json s = {{"skeleton", o.skeleton}, {"target_vertices", o.target_vertices}, {"figures", o.figures},
            {"mode", o.landmarks.mode}, {"units", o.landmarks.units}};
  // Only when not the default: outputs of earlier versions (Draco, no key) stay up to date.
  if (o.landmarks.frame != "auto") s["frame"] = o.landmarks.frame;
  if (o.landmarks.hand != "auto") s["hand"] = o.landmarks.hand;
  if (o.compression != "draco") s["compression"] = o.compression;
  if (o.keypoints != "webxr") s["keypoints"] = o.keypoints;
  return s;
}

// A scan is up to date when its report (written last) exists, names the same input hash and
// settings, and every other output it implies is there.
bool UpToDate(const BatchRequest& o, const Outputs& out, const std::string& sha256, json* report) {
  std::error_code ec;
  if (!fs::is_regular_file(out.report, ec) || !fs::is_regular_file(out.model, ec)) return false;
  std::ifstream in(out.report);
  json j = json::parse(in, nullptr, false);
  if (j.is_discarded() || !j.is_object() || j.value("input_sha256", "") != sha256 ||
      j.value("batch_settings", json()) != Settings(o)) {
    return false;
  }
  if (o.target_vertices > 0) {
    fs::path playback = out.model;
    playback.replace_extension(".playback.glb");
    if (!fs::is_regular_file(playback, ec)) return false;
  }
  if (o.figures) {
    size_t pngs = 0;
    for (const auto& e : fs::directory_iterator(out.figures, ec)) pngs += e.path().extension() == ".png";
    if (pngs < 4) return false;
  }
  *report = std::move(j);
  return true;
}

std::string Clock2(double seconds) {
  const long s = long(seconds + 0.5);
  char text[32];
  if (s >= 3600) std::snprintf(text, sizeof text, "%ld:%02ld:%02ld", s / 3600, s / 60 % 60, s % 60);
  else std::snprintf(text, sizeof text, "%ld:%02ld", s / 60, s % 60);
  return text;
}

// One JSON object per line on stdout, for schedulers' logs and scripts (docs/batch.md): every
// line starts with {"handrig_batch":1,"event": so `grep '^{"handrig_batch"'` picks them out of
// a log that also holds stderr. Printed whatever -q says (-q quiets the human lines on stderr).
void PrintEvent(const nlohmann::ordered_json& event) {
  const std::string line = event.dump() + "\n";
  std::fwrite(line.data(), 1, line.size(), stdout);
  std::fflush(stdout);
}

nlohmann::ordered_json ScanEvent(const std::string& shard, size_t n, size_t total, const Row& row) {
  return {{"handrig_batch", 1}, {"event", "scan"}, {"shard", shard}, {"n", n}, {"of", total},
          {"name", io::ValidUtf8(row.name)}, {"status", row.status}, {"reason", io::ValidUtf8(row.reason)},
          {"seconds", std::round(row.scan_s * 1000) / 1000}};
}

// Scans done, rate and time left: a bar redrawn in place on a terminal, plain lines otherwise;
// and each scan's JSON line on stdout.
class Progress {
 public:
  Progress(size_t total, bool quiet, std::string shard)
      : total_(total), tty_(isatty(STDERR_FILENO) && !quiet), quiet_(quiet), shard_(std::move(shard)) {}
  void Finished(const Row& row) {
    std::lock_guard lock(mutex_);
    ++finished_;
    // On a terminal the bar's line is cleared first, so the JSON line does not land inside it.
    if (tty_ && isatty(STDOUT_FILENO)) std::fputs("\r\033[K", stderr);
    PrintEvent(ScanEvent(shard_, finished_, total_, row));
    if (row.status == "done" || row.status == "failed") {
      ++processed_;
      busy_s_ = std::chrono::duration<double>(Clock::now() - start_).count();
    }
    const double elapsed = std::chrono::duration<double>(Clock::now() - start_).count();
    const double per_scan = processed_ ? busy_s_ / processed_ : 0;
    const double left = per_scan * double(total_ - finished_);
    const double rate = elapsed > 1.0 ? processed_ * 60.0 / elapsed : 0;  // no rate from the first instants
    char line[512];
    if (tty_) {
      const int width = 30, filled = int(width * finished_ / std::max<size_t>(total_, 1));
      std::snprintf(line, sizeof line, "\r[%s%s] %zu/%zu scans  %.1f/min  %s left  %-40.40s", std::string(filled, '#').c_str(),
                    std::string(width - filled, '.').c_str(), finished_, total_, rate,
                    processed_ ? Clock2(left).c_str() : "?", io::TerminalSafe(row.name + " " + row.status).c_str());
      std::fputs(line, stderr);
      if (finished_ == total_) std::fputc('\n', stderr);
    } else if (!quiet_) {
      std::snprintf(line, sizeof line, "[%zu/%zu] %s %s%s%s (%.1f s; %.1f scans/min, %s left)\n", finished_, total_,
                    io::TerminalSafe(row.name).c_str(), row.status.c_str(), row.reason.empty() ? "" : ": ",
                    io::TerminalSafe(row.reason).c_str(),
                    row.scan_s, rate, processed_ ? Clock2(left).c_str() : "?");
      std::fputs(line, stderr);
    }
    std::fflush(stderr);
  }

 private:
  size_t total_, finished_ = 0, processed_ = 0;
  bool tty_, quiet_;
  std::string shard_;
  double busy_s_ = 0;
  Clock::time_point start_ = Clock::now();
  std::mutex mutex_;
};

const char* kCsvMeasurements[] = {"hand_length", "hand_breadth", "thumb_length", "index_length",
                                  "middle_length", "ring_length", "little_length"};
const char* kCsvTimings[] = {"load", "total", "rig", "figures", "encode_model", "write_model"};

std::string CsvField(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) {
    if (c == '"') out += '"';
    out += c == '\n' ? ' ' : c;
  }
  return out + "\"";
}

json RowJson(const Row& r) {
  // Names and messages come from the file system: JSON text must be UTF-8.
  json j = {{"name", io::ValidUtf8(r.name)}, {"scan", io::ValidUtf8(r.scan)}, {"status", r.status}, {"input_sha256", r.sha256}};
  if (!r.reason.empty()) j["reason"] = io::ValidUtf8(r.reason);
  if (r.report.is_object()) {
    j["hand"] = r.report.value("hand", "");
    j["units"] = r.report.value("units", "");
    j["mesh"] = r.report.value("mesh", json::object());
    j["measurements_mm"] = r.report.value("measurements_mm", json::object());
  }
  j["timings_ms"] = r.timings_ms;
  j["scan_s"] = r.scan_s;
  return j;
}

std::string SummaryCsv(const json& rows) {
  std::string csv = "name,status,reason,hand,units,vertices,triangles";
  for (const char* m : kCsvMeasurements) csv += std::string(",") + m + "_mm";
  for (const char* t : kCsvTimings) csv += std::string(",") + (std::string(t) == "total" ? "landmarks" : t) + "_ms";
  csv += ",scan_s,input_sha256\n";
  auto number = [](const json& j, const char* key) {
    if (!j.is_object() || !j.contains(key) || !j[key].is_number()) return std::string();
    char text[32];
    std::snprintf(text, sizeof text, "%.2f", j[key].get<double>());
    return std::string(text);
  };
  // Appended piece by piece (GCC 12 warns falsely on long "," + std::string chains).
  auto field = [&csv](const std::string& text) {
    csv += ',';
    csv += text;
  };
  for (const json& r : rows) {
    csv += CsvField(r.value("name", ""));
    field(r.value("status", ""));
    field(CsvField(r.value("reason", "")));
    field(r.value("hand", ""));
    field(r.value("units", ""));
    const json mesh = r.value("mesh", json::object());
    field(mesh.contains("vertices") ? mesh["vertices"].dump() : "");
    field(mesh.contains("triangles") ? mesh["triangles"].dump() : "");
    const json m = r.value("measurements_mm", json::object());
    for (const char* key : kCsvMeasurements) field(number(m, key));
    const json t = r.value("timings_ms", json::object());
    for (const char* key : kCsvTimings) field(number(t, key));
    field(number(r, "scan_s"));
    field(r.value("input_sha256", ""));
    csv += '\n';
  }
  return csv;
}

void WriteText(const fs::path& path, const std::string& text) {
  util::WriteFileAtomically(path.string(), text);
}

int CountStatus(const json& rows, const std::string& status) {
  int n = 0;
  for (const json& r : rows) n += r.value("status", "") == status;
  return n;
}

json Counts(const json& rows) {
  return {{"done", CountStatus(rows, "done")}, {"skipped", CountStatus(rows, "skipped")},
          {"failed", CountStatus(rows, "failed")}, {"interrupted", CountStatus(rows, "interrupted")}};
}

// The exit status of a summary: 1 when any scan failed, 130 when interrupted, else 0.
int ExitStatus(const json& rows) {
  if (CountStatus(rows, "failed") > 0) return 1;
  if (CountStatus(rows, "interrupted") > 0) return 130;
  return 0;
}

void WriteSummary(const fs::path& out, const std::string& stem, json summary) {
  WriteText(out / (stem + ".csv"), SummaryCsv(summary["scans"]));
  WriteText(out / (stem + ".json"), summary.dump(1) + "\n");
}

// The last line of a run (event "end") or of --merge (event "merge"): counts and exit status.
nlohmann::ordered_json EndEvent(const char* event, const std::string& shard, const json& counts, double wall_s, int exit_status,
                                const fs::path& summary) {
  return {{"handrig_batch", 1}, {"event", event}, {"shard", shard},
          {"done", counts["done"]}, {"skipped", counts["skipped"]}, {"failed", counts["failed"]},
          {"interrupted", counts["interrupted"]}, {"wall_s", std::round(wall_s * 1000) / 1000},
          {"exit_status", exit_status}, {"summary", io::ValidUtf8(summary.string())}};
}

int Merge(const BatchRequest& o) {
  std::map<uint32_t, json> shards;
  uint32_t count = 0;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(o.out, ec)) {
    // summary-shard-I-of-N.json
    const std::string name = e.path().filename().string();
    unsigned i = 0, n = 0;
    int used = 0;
    if (std::sscanf(name.c_str(), "summary-shard-%u-of-%u.json%n", &i, &n, &used) != 2 || size_t(used) != name.size() ||
        n == 0 || i >= n) {
      continue;
    }
    if (count && n != count) throw BatchError(o.out + ": summaries from different shard counts (" + std::to_string(count) +
                                              " and " + std::to_string(n) + "): remove the stale ones");
    count = n;
    std::ifstream in(e.path());
    json j = json::parse(in, nullptr, false);
    if (j.is_discarded() || !j.contains("scans")) throw BatchError(e.path().string() + ": not a batch summary");
    shards[i] = std::move(j);
  }
  if (ec) throw BatchError(o.out + ": cannot list the folder: " + ec.message());
  if (!count) throw BatchError(o.out + ": no shard summaries (summary-shard-I-of-N.json) to merge");
  std::string missing;
  for (uint32_t i = 0; i < count; ++i) {
    if (!shards.count(i)) missing += (missing.empty() ? "" : ", ") + std::to_string(i);
  }
  if (!missing.empty()) throw BatchError(o.out + ": shard(s) " + missing + " of " + std::to_string(count) + " have no summary yet");
  json rows = json::array();
  double wall = 0;
  for (auto& [i, s] : shards) {
    for (auto& r : s["scans"]) rows.push_back(r);
    wall = std::max(wall, s.value("wall_s", 0.0));
  }
  std::sort(rows.begin(), rows.end(), [](const json& a, const json& b) { return a["name"] < b["name"]; });
  json summary = {{"handrig_batch", 1}, {"merged_shards", count}, {"wall_s", wall}, {"counts", Counts(rows)}, {"scans", rows}};
  WriteSummary(o.out, "summary", summary);
  spdlog::info("merged {} shards: {} scans ({} done, {} skipped, {} failed, {} interrupted) -> {}", count, rows.size(),
               summary["counts"]["done"].get<int>(), summary["counts"]["skipped"].get<int>(),
               summary["counts"]["failed"].get<int>(), summary["counts"]["interrupted"].get<int>(),
               (fs::path(o.out) / "summary.json").string());
  const int status = ExitStatus(rows);
  PrintEvent(EndEvent("merge", "all/" + std::to_string(count), summary["counts"], wall, status, fs::path(o.out) / "summary.json"));
  return status;
}

void RecordDone(Row& row, const RigResult& result, const fs::path& report_path) {
  row.status = "done";
  row.timings_ms = result.timings_ms;
  std::ifstream in(report_path);
  row.report = json::parse(in, nullptr, false);
}

}  // namespace

int Batch(const BatchRequest& o, const DeviceChoice& device, bool quiet) {
  if (o.merge) return Merge(o);
  if (o.input.empty()) throw BatchError("batch needs INPUT (a folder of scans or a manifest) unless --merge");
  const auto [shard, shard_count] = ParseShard(o.shard);
  std::vector<BatchScan> scans;
  for (auto& s : ListBatchScans(o.input)) {
    if (ShardOf(s.name, shard_count) == shard) scans.push_back(std::move(s));
  }
  fs::create_directories(o.out);
  if (const size_t n = RemoveStaleTemporaries(o.out)) spdlog::info("removed {} temporary files of an interrupted run", n);
  spdlog::info("batch: {} scans{} -> {}", scans.size(),
               shard_count > 1 ? " (shard " + o.shard + ")" : std::string(), o.out);

  auto ctx = OpenDevice(device);
  LandmarkFinder finder(ctx.get());
  std::vector<Row> rows(scans.size());
  for (size_t i = 0; i < scans.size(); ++i) {
    rows[i].name = scans[i].name;
    rows[i].scan = scans[i].path.string();
  }
  const std::string shard_text = std::to_string(shard) + "/" + std::to_string(shard_count);
  Progress progress(scans.size(), quiet, shard_text);
  std::mutex rows_mutex;
  auto finish = [&](size_t i, const Item* item) {
    std::lock_guard lock(rows_mutex);
    if (item) rows[i].scan_s = std::chrono::duration<double>(Clock::now() - item->started).count();
    progress.Finished(rows[i]);
  };
  auto fail = [&](size_t i, const std::string& why) {
    rows[i].status = "failed";
    rows[i].reason = why;
  };
  const json settings = Settings(o);

  // Stage 1: hash, skip when up to date, load.
  auto load = [&](size_t i) -> std::optional<Item> {
    Item item;
    item.index = i;
    item.started = Clock::now();
    Row& row = rows[i];
    const Outputs out = OutputsOf(o, scans[i].name);
    try {
      row.sha256 = Sha256OfFile(scans[i].path);
      json report;
      if (!o.force && UpToDate(o, out, row.sha256, &report)) {
        row.status = "skipped";
        row.reason = "up to date";
        row.report = std::move(report);
        row.timings_ms = row.report.value("timings_ms", std::map<std::string, double>{});
        finish(i, &item);
        return std::nullopt;
      }
      fs::create_directories(out.report.parent_path());
      item.request.scan = scans[i].path.string();
      item.request.model = out.model.string();
      item.request.report = out.report.string();
      if (o.figures) item.request.figures = out.figures.string();
      item.request.landmarks = ToLandmarkOptions(o.landmarks);
      item.request.skeleton = o.skeleton;
      item.request.target_vertices = o.target_vertices;
      item.request.weights = o.weights;
      item.request.compress = o.compression == "draco";
      item.request.keypoints = *KeypointConventionByName(o.keypoints);  // checked by the option
      item.request.report_extras["input_sha256"] = json(row.sha256).dump();
      item.request.report_extras["batch_settings"] = settings.dump();
      item.scan = LoadScan(scans[i].path.string());
      return item;
    } catch (const std::exception& e) {
      fail(i, e.what());
      finish(i, &item);
      return std::nullopt;
    }
  };
  // Stage 2: the device's work.
  auto analyse = [&](Item& item) -> bool {
    try {
      item.work = AnalyseScan(*item.scan, item.request, ctx.get(), finder);
      return true;
    } catch (const std::exception& e) {
      fail(item.index, e.what());
      finish(item.index, &item);
      return false;
    }
  };
  // Stage 3: encode and write.
  auto complete = [&](Item& item) {
    try {
      const RigResult result = FinishScan(*item.scan, item.request, std::move(*item.work));
      RecordDone(rows[item.index], result, item.request.report);
    } catch (const std::exception& e) {
      fail(item.index, e.what());
    }
    item.scan.reset();
    finish(item.index, &item);
  };

  struct sigaction action {};
  action.sa_handler = OnSignal;
  sigemptyset(&action.sa_mask);
  struct sigaction old_int {}, old_term {};
  sigaction(SIGINT, &action, &old_int);
  sigaction(SIGTERM, &action, &old_term);
  g_signals = 0;
  // Draco's encoder is single-threaded and most of a scan's time: one encoder per core keeps the
  // cores busy while the device stage works on the next scan.
  const unsigned jobs = o.jobs > 0 ? o.jobs : std::max(1u, std::thread::hardware_concurrency());
  const auto t0 = Clock::now();
  if (o.sequential) {
    for (size_t i = 0; i < scans.size() && g_signals == 0; ++i) {
      if (auto item = load(i); item && analyse(*item)) complete(*item);
    }
  } else {
    StageQueue<Item> loaded(1), analysed(jobs);
    std::thread loader([&] {
      for (size_t i = 0; i < scans.size() && g_signals == 0; ++i) {
        if (auto item = load(i)) loaded.Push(std::move(*item));
      }
      loaded.Close();
    });
    std::vector<std::thread> finishers;
    for (unsigned j = 0; j < jobs; ++j) {
      finishers.emplace_back([&] {
        while (auto item = analysed.Pop()) complete(*item);
      });
    }
    while (auto item = loaded.Pop()) {
      if (analyse(*item)) analysed.Push(std::move(*item));
    }
    analysed.Close();
    loader.join();
    for (auto& t : finishers) t.join();
  }
  const double wall = std::chrono::duration<double>(Clock::now() - t0).count();
  sigaction(SIGINT, &old_int, nullptr);
  sigaction(SIGTERM, &old_term, nullptr);

  json row_json = json::array();
  for (const Row& r : rows) row_json.push_back(RowJson(r));
  const json counts = Counts(row_json);
  const int processed = counts["done"].get<int>() + counts["failed"].get<int>();
  json summary = {{"handrig_batch", 1},
                  {"input", o.input},
                  {"shard", {shard, shard_count}},
                  {"settings", settings},
                  {"pipeline", o.sequential ? "sequential" : "pipelined"},
                  {"jobs", o.sequential ? 1u : jobs},
                  {"device", ctx ? ctx->info().name : std::string("cpu")},
                  {"wall_s", wall},
                  {"scans_per_minute", wall > 0 ? processed * 60.0 / wall : 0.0},
                  {"counts", counts},
                  {"scans", row_json}};
  const std::string stem = shard_count > 1 ? "summary-shard-" + std::to_string(shard) + "-of-" + std::to_string(shard_count)
                                           : "summary";
  WriteSummary(o.out, stem, summary);
  spdlog::info("{} scans: {} done, {} skipped (up to date), {} failed, {} interrupted in {:.1f} s ({:.1f} scans/min) -> {}",
               rows.size(), counts["done"].get<int>(), counts["skipped"].get<int>(), counts["failed"].get<int>(),
               counts["interrupted"].get<int>(), wall, summary["scans_per_minute"].get<double>(),
               (fs::path(o.out) / (stem + ".json")).string());
  for (const Row& r : rows) {
    if (r.status == "failed") spdlog::error("{}: {}", io::TerminalSafe(r.name), io::TerminalSafe(r.reason));
  }
  // Scans a signal kept from starting get their line too: every scan of the shard has one.
  size_t n = 0;
  for (const Row& r : rows) n += r.status != "interrupted";
  for (const Row& r : rows) {
    if (r.status == "interrupted") PrintEvent(ScanEvent(shard_text, ++n, rows.size(), r));
  }
  const int status = ExitStatus(row_json);
  PrintEvent(EndEvent("end", shard_text, counts, wall, status, fs::path(o.out) / (stem + ".json")));
  return status;
}

}  // namespace handrig::app
