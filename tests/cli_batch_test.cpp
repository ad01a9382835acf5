// `handrig batch` end to end: good and bad scans in one batch, a batch killed mid-way and run
// again, and two shards that together cover every input once.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "io/gltf/glb_container.h"
#include "io/gltf/hand_model_glb.h"
#include "io/report/report.h"
#include "tests/cli_run.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

using handrig::test::CommandRun;
std::string Bin() { return handrig::test::HandrigCommand(); }
CommandRun Shell(const std::string& shell) { return handrig::test::RunShell(shell); }
CommandRun Handrig(const std::string& args) { return handrig::test::RunHandrig(args); }

json ReadJson(const fs::path& p) {
  std::ifstream in(p);
  return json::parse(in);
}

std::map<std::string, std::string> Statuses(const json& summary) {
  std::map<std::string, std::string> out;
  for (const json& r : summary["scans"]) out[r["name"]] = r["status"];
  return out;
}

class CliBatch : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fs::temp_directory_path() / ("handrig-cli-batch-" + std::to_string(::getpid()));
    fs::create_directories(dir_ / "good" / "left");
    for (const std::string seed : {"1", "2", "3"}) {
      const fs::path scan = dir_ / "good" / ("s" + seed + ".ply");
      ASSERT_EQ(Handrig("-q generate -o " + scan.string() + " --vertices 30000 --seed " + seed + " --orientation random").code, 0);
    }
    ASSERT_EQ(Handrig("-q generate -o " + (dir_ / "good" / "left" / "s4.ply").string() +
                      " --vertices 30000 --seed 4 --hand left --units cm").code, 0);
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }
  static fs::path dir_;
};
fs::path CliBatch::dir_;

TEST_F(CliBatch, BadScansFailAloneAndTheSummarySaysWhy) {
  const fs::path in = dir_ / "mixed", out = dir_ / "mixed-out";
  fs::create_directories(in);
  fs::copy_file(dir_ / "good" / "s1.ply", in / "hand.ply");
  std::mt19937 rng(7);
  {
    std::ofstream f(in / "noise.ply", std::ios::binary);
    for (int i = 0; i < 5000; ++i) f.put(char(rng()));
  }
  ASSERT_EQ(Handrig("-q generate -o " + (in / "ball.ply").string() + " --shape sphere --vertices 20000").code, 0);
  const CommandRun r = Handrig("batch " + in.string() + " -o " + out.string() + " --target-vertices 8000");
  EXPECT_EQ(r.code, 1) << "a failed scan makes the batch fail\n" << r.output;
  const json summary = ReadJson(out / "summary.json");
  const auto status = Statuses(summary);
  EXPECT_EQ(status.at("hand"), "done");
  EXPECT_EQ(status.at("noise"), "failed");
  EXPECT_EQ(status.at("ball"), "failed");
  for (const json& row : summary["scans"]) {
    if (row["name"] == "ball") {
      EXPECT_NE(row["reason"].get<std::string>().find("hand"), std::string::npos) << row;
    }
    if (row["name"] == "noise") {
      EXPECT_NE(row["reason"].get<std::string>().find("PLY"), std::string::npos) << row;
    }
    if (row["name"] == "hand") {
      EXPECT_EQ(row["hand"], "right");
      EXPECT_GT(row["measurements_mm"]["hand_length"].get<double>(), 150);
    }
  }
  EXPECT_EQ(summary["counts"]["done"], 1);
  EXPECT_EQ(summary["counts"]["failed"], 2);
  for (const char* f : {"hand.glb", "hand.playback.glb", "hand.json", "hand.figures/figure5_joints.png"}) {
    EXPECT_TRUE(fs::exists(out / f)) << f;
  }
  for (const char* f : {"noise.glb", "noise.json", "ball.glb", "ball.json"}) EXPECT_FALSE(fs::exists(out / f)) << f;
  // The CSV has a header and one row per scan.
  std::ifstream csv(out / "summary.csv");
  std::string line;
  int lines = 0;
  while (std::getline(csv, line)) ++lines;
  EXPECT_EQ(lines, 4);
  // Bad arguments: clear errors.
  EXPECT_EQ(Handrig("batch " + (dir_ / "nowhere").string() + " -o " + out.string()).code, 1);
  EXPECT_EQ(Handrig("batch " + in.string() + " -o " + out.string() + " --shard 2/2").code, 1);
  EXPECT_EQ(Handrig("batch " + in.string()).code, 2) << "-o is required";
}

TEST_F(CliBatch, CompressionNoneWritesPlainModelsAndCountsAsASetting) {
  const fs::path in = dir_ / "plain", out = dir_ / "plain-out";
  fs::create_directories(in);
  fs::copy_file(dir_ / "good" / "s1.ply", in / "hand.ply");
  CommandRun r = Handrig("batch " + in.string() + " -o " + out.string() + " --no-figures --compression none");
  ASSERT_EQ(r.code, 0) << r.output;
  std::ifstream model(out / "hand.glb", std::ios::binary);
  const std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(model)), {});
  const json gltf = json::parse(handrig::io::ParseGlbContainer(bytes, "hand.glb").json);
  EXPECT_FALSE(gltf.contains("extensionsUsed")) << gltf["extensionsUsed"].dump();
  EXPECT_NO_THROW(handrig::io::ReadHandModelGlb((out / "hand.glb").string()));
  // Up to date with the same compression; another one redoes the scan.
  r = Handrig("batch " + in.string() + " -o " + out.string() + " --no-figures --compression none");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_EQ(Statuses(ReadJson(out / "summary.json")).at("hand"), "skipped");
  r = Handrig("batch " + in.string() + " -o " + out.string() + " --no-figures");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_EQ(Statuses(ReadJson(out / "summary.json")).at("hand"), "done");
  EXPECT_GT(fs::file_size(out / "hand.glb"), 0u);
  EXPECT_LT(fs::file_size(out / "hand.glb"), bytes.size() / 3) << "Draco again";
  // --keypoints is a setting too: another convention redoes the scan, into report and extras.
  r = Handrig("batch " + in.string() + " -o " + out.string() + " --no-figures --keypoints 21");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_EQ(Statuses(ReadJson(out / "summary.json")).at("hand"), "done");
  EXPECT_EQ(ReadJson(out / "hand.json")["keypoints"]["points"].size(), 21u);
  EXPECT_EQ(json::parse(handrig::io::ReadHandModelGlb((out / "hand.glb").string()).extras_json)["keypoints"]["convention"], "21");
  EXPECT_EQ(Handrig("batch " + in.string() + " -o " + out.string() + " --keypoints 22").code, 2);
}

// --frame and --hand reach the landmarks as rig's do (one mapping for both) and are settings:
// changing one redoes the scan, the default ones leave earlier outputs current.
TEST_F(CliBatch, FrameAndHandPassThroughAsInRig) {
  const fs::path hand_in = dir_ / "hand-option", hand_out = dir_ / "hand-option-out";
  fs::create_directories(hand_in);
  fs::copy_file(dir_ / "good" / "s1.ply", hand_in / "right.ply");  // a right hand, detected as one
  CommandRun r = Handrig("batch " + hand_in.string() + " -o " + hand_out.string() + " --no-figures");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_EQ(ReadJson(hand_out / "right.json")["hand"], "right");
  EXPECT_FALSE(ReadJson(hand_out / "right.json")["batch_settings"].contains("hand"));
  r = Handrig("batch " + hand_in.string() + " -o " + hand_out.string() + " --no-figures --hand left");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_EQ(Statuses(ReadJson(hand_out / "summary.json")).at("right"), "done") << "a new --hand redoes the scan";
  const json right = ReadJson(hand_out / "right.json");
  EXPECT_EQ(right["hand"], "left") << "--hand left is given, not detected";
  EXPECT_EQ(right["batch_settings"]["hand"], "left");
  r = Handrig("batch " + hand_in.string() + " -o " + hand_out.string() + " --no-figures --hand left");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_EQ(Statuses(ReadJson(hand_out / "summary.json")).at("right"), "skipped");

  const fs::path frame_in = dir_ / "frame-option", frame_out = dir_ / "frame-option-out";
  fs::create_directories(frame_in);
  fs::copy_file(dir_ / "good" / "left" / "s4.ply", frame_in / "paper.ply");  // generated in the paper's frame
  r = Handrig("batch " + frame_in.string() + " -o " + frame_out.string() + " --no-figures --frame paper");
  ASSERT_EQ(r.code, 0) << r.output;
  const json paper = ReadJson(frame_out / "paper.json");
  EXPECT_EQ(paper["frame_choice"], "paper");
  EXPECT_EQ(paper["batch_settings"]["frame"], "paper");
  EXPECT_EQ(json::parse(handrig::io::ReadHandModelGlb((frame_out / "paper.glb").string()).extras_json)["frame_choice"], "paper");

  EXPECT_EQ(Handrig("batch " + hand_in.string() + " -o " + hand_out.string() + " --hand both").code, 2);
  EXPECT_EQ(Handrig("batch " + frame_in.string() + " -o " + frame_out.string() + " --frame upright").code, 2);
}

// Killed (SIGKILL) once the first scan is complete, then run again: every scan ends up done
// exactly once (the complete ones are skipped), with the same results as an uninterrupted run.
TEST_F(CliBatch, AKilledBatchResumesWithoutRedoingScans) {
  const fs::path good = dir_ / "good", killed = dir_ / "killed", clean = dir_ / "clean";
  const std::string batch = Bin() + " -q batch " + good.string() + " --no-figures -o ";
  ASSERT_EQ(Handrig("-q batch " + good.string() + " --no-figures -o " + clean.string()).code, 0);
  // Start, wait for the first report (written last for its scan), kill at once.
  const CommandRun k = Shell("(" + batch + killed.string() + " & pid=$!; for i in $(seq 1 2400); do " +
                           "ls " + killed.string() + "/*.json >/dev/null 2>&1 && break; sleep 0.05; done; " +
                           "kill -9 $pid; wait $pid; echo killed)");
  ASSERT_NE(k.output.find("killed"), std::string::npos) << k.output;
  std::set<std::string> complete;
  for (const auto& e : fs::recursive_directory_iterator(killed)) {
    if (e.path().extension() == ".json" && e.path().filename() != "summary.json") {
      complete.insert(fs::relative(e.path(), killed).replace_extension().generic_string());
    }
  }
  ASSERT_FALSE(complete.empty());
  EXPECT_FALSE(fs::exists(killed / "summary.json")) << "the first run did not get to its summary";

  const CommandRun again = Handrig("-q batch " + good.string() + " --no-figures -o " + killed.string());
  ASSERT_EQ(again.code, 0) << again.output;
  const auto status = Statuses(ReadJson(killed / "summary.json"));
  ASSERT_EQ(status.size(), 4u);
  for (const auto& [name, s] : status) {
    EXPECT_EQ(s, complete.count(name) ? "skipped" : "done") << name;
  }
  for (const auto& e : fs::recursive_directory_iterator(killed)) {
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << "left over: " << e.path();
  }
  // Same models and landmarks as the uninterrupted run.
  for (const auto& [name, s] : status) {
    const auto a = handrig::io::ReadHandModelGlb((killed / (name + ".glb")).string());
    const auto b = handrig::io::ReadHandModelGlb((clean / (name + ".glb")).string());
    EXPECT_EQ(a.mesh.positions, b.mesh.positions) << name;
    EXPECT_EQ(a.mesh.joints, b.mesh.joints) << name;
    EXPECT_EQ(a.mesh.weights, b.mesh.weights) << name;
    const auto ra = handrig::io::ReadReportJson((killed / (name + ".json")).string());
    const auto rb = handrig::io::ReadReportJson((clean / (name + ".json")).string());
    for (int j = 0; j < handrig::kJointCount; ++j) {
      EXPECT_EQ(ra.landmarks.joints[j], rb.landmarks.joints[j]) << name << " joint " << j;
    }
  }
  // A changed input is redone, not skipped.
  fs::copy_file(good / "s2.ply", dir_ / "s2-copy.ply");
  fs::copy_file(good / "s3.ply", good / "s2.ply", fs::copy_options::overwrite_existing);
  const CommandRun changed = Handrig("-q batch " + good.string() + " --no-figures -o " + killed.string());
  fs::copy_file(dir_ / "s2-copy.ply", good / "s2.ply", fs::copy_options::overwrite_existing);
  ASSERT_EQ(changed.code, 0) << changed.output;
  EXPECT_EQ(Statuses(ReadJson(killed / "summary.json")).at("s2"), "done");
  EXPECT_EQ(Statuses(ReadJson(killed / "summary.json")).at("s1"), "skipped");
}

// stdout holds one JSON object per line (docs/batch.md), -q or not: a line per scan as it
// finishes, then the run's "end" line with the counts and the exit status.
std::vector<json> JsonLines(const std::string& stdout_text) {
  std::vector<json> lines;
  size_t at = 0;
  while (at < stdout_text.size()) {
    const size_t end = stdout_text.find('\n', at);
    const std::string line = stdout_text.substr(at, end == std::string::npos ? std::string::npos : end - at);
    EXPECT_EQ(line.rfind("{\"handrig_batch\":1,\"event\":", 0), 0u) << "not an event line: " << line;
    lines.push_back(json::parse(line, nullptr, false));
    EXPECT_FALSE(lines.back().is_discarded()) << line;
    if (end == std::string::npos) break;
    at = end + 1;
  }
  return lines;
}

TEST_F(CliBatch, StdoutHasAJsonLinePerScanAndAnEndLine) {
  const fs::path in = dir_ / "lines", out = dir_ / "lines-out";
  fs::create_directories(in);
  fs::copy_file(dir_ / "good" / "s1.ply", in / "hand.ply");
  { std::ofstream(in / "noise.ply") << "ply\nformat ascii 1.0\nelement vertex 99\n"; }
  const std::string batch = "(" + Bin() + " -q batch " + in.string() + " --no-figures -o " + out.string() + " 2>/dev/null)";
  for (const char* pass : {"first", "again"}) {
    const CommandRun r = Shell(batch);
    EXPECT_EQ(r.code, 1) << pass << "\n" << r.output;
    const std::vector<json> lines = JsonLines(r.output);
    ASSERT_EQ(lines.size(), 3u) << pass << "\n" << r.output;
    std::map<std::string, json> scans;
    for (size_t i = 0; i < 2; ++i) {
      EXPECT_EQ(lines[i]["event"], "scan") << lines[i];
      EXPECT_EQ(lines[i]["shard"], "0/1");
      EXPECT_EQ(lines[i]["of"], 2);
      EXPECT_TRUE(lines[i]["seconds"].is_number()) << lines[i];
      scans[lines[i]["name"]] = lines[i];
    }
    ASSERT_EQ(scans.size(), 2u);
    EXPECT_EQ(scans["hand"]["status"], std::string(pass) == "first" ? "done" : "skipped") << pass;
    EXPECT_EQ(scans["hand"]["reason"], std::string(pass) == "first" ? "" : "up to date") << pass;
    EXPECT_EQ(scans["noise"]["status"], "failed");
    EXPECT_NE(scans["noise"]["reason"].get<std::string>().find("PLY"), std::string::npos) << scans["noise"];
    const json& end = lines[2];
    EXPECT_EQ(end["event"], "end");
    EXPECT_EQ(end["failed"], 1);
    EXPECT_EQ(end[std::string(pass) == "first" ? "done" : "skipped"], 1) << end;
    EXPECT_EQ(end["exit_status"], 1);
    EXPECT_EQ(end["summary"], (out / "summary.json").string());
  }
}

// SIGTERM (what scancel sends) once the first scan is complete: the scan in flight finishes,
// no new one starts, every scan still gets its line ("interrupted" for those not started) and
// the end line says 130, the exit status.
TEST_F(CliBatch, ATerminatedBatchSaysWhichScansItDidNotStart) {
  const fs::path good = dir_ / "good", out = dir_ / "terminated";
  fs::remove_all(out);
  const CommandRun r = Shell("(" + Bin() + " -q batch " + good.string() + " --no-figures --sequential -o " + out.string() +
                             " >" + (dir_ / "terminated.log").string() + " 2>/dev/null & pid=$!; for i in $(seq 1 2400); do " +
                             "ls " + out.string() + "/*.json >/dev/null 2>&1 && break; sleep 0.02; done; " +
                             "kill -TERM $pid; wait $pid; echo status=$?)");
  ASSERT_NE(r.output.find("status=130"), std::string::npos) << r.output;
  std::ifstream log(dir_ / "terminated.log");
  const std::vector<json> lines = JsonLines(std::string(std::istreambuf_iterator<char>(log), {}));
  ASSERT_EQ(lines.size(), 5u);
  std::map<std::string, int> statuses;
  for (size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(lines[i]["event"], "scan");
    EXPECT_EQ(lines[i]["n"], i + 1);
    ++statuses[lines[i]["status"]];
  }
  EXPECT_GE(statuses["done"], 1);
  EXPECT_GE(statuses["interrupted"], 1) << "the test needs the signal before the last scan starts";
  EXPECT_EQ(statuses["done"] + statuses["interrupted"], 4);
  EXPECT_EQ(lines[4]["event"], "end");
  EXPECT_EQ(lines[4]["exit_status"], 130);
  EXPECT_EQ(lines[4]["interrupted"], statuses["interrupted"]);
  EXPECT_EQ(Statuses(ReadJson(out / "summary.json")).size(), 4u);
}

TEST_F(CliBatch, TwoShardsCoverEveryScanOnceAndMerge) {
  const fs::path good = dir_ / "good", out = dir_ / "sharded";
  std::map<std::string, int> seen;
  for (const char* shard : {"0/2", "1/2"}) {
    const CommandRun r = Handrig("-q batch " + good.string() + " --no-figures --sequential -o " + out.string() +
                                 " --shard " + shard);
    ASSERT_EQ(r.code, 0) << r.output;
    const std::string file = std::string("summary-shard-") + shard[0] + "-of-2.json";
    for (const auto& [name, s] : Statuses(ReadJson(out / file))) {
      EXPECT_EQ(s, "done") << name;
      ++seen[name];
    }
  }
  EXPECT_EQ(seen.size(), 4u);
  for (const auto& [name, n] : seen) EXPECT_EQ(n, 1) << name;
  const CommandRun merged = Handrig("-q batch --merge -o " + out.string());
  ASSERT_EQ(merged.code, 0) << merged.output;
  const json summary = ReadJson(out / "summary.json");
  EXPECT_EQ(summary["scans"].size(), 4u);
  EXPECT_EQ(summary["counts"]["done"], 4);
  EXPECT_NE(merged.output.find("{\"handrig_batch\":1,\"event\":\"merge\",\"shard\":\"all/2\",\"done\":4,"), std::string::npos)
      << merged.output;
  // A missing shard is a clear error.
  fs::remove(out / "summary-shard-1-of-2.json");
  const CommandRun incomplete = Handrig("-q batch --merge -o " + out.string());
  EXPECT_EQ(incomplete.code, 1);
  EXPECT_NE(incomplete.output.find("shard(s) 1 of 2"), std::string::npos) << incomplete.output;
}

}  // namespace
