// The viewer `handrig serve` serves, in headless Chromium (Debian's, driven by playwright-core;
// tests/web/serve_check.mjs): a model rigged by `handrig rig -o` loads as a SkinnedMesh with
// the 25 WebXR bones, landmarks on the bones, and poses streamed from `handrig sim` ->
// `handrig serve --source` move the bones to exactly the rotations the stream carried; a take
// recorded by `handrig play --record` plays back to its keys. Screenshots are kept in
// build/test-artifacts/.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "core/hand_joints.h"
#include "tests/cli_run.h"
#include "tests/raw_http.h"

namespace handrig {
namespace {
namespace fs = std::filesystem;
using json = nlohmann::json;
using namespace handrig::test;

class ServeWeb : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fs::temp_directory_path() / ("handrig-serve-web-" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "models");
    artifacts_ = fs::path(HANDRIG_BUILD_DIR) / "test-artifacts";
    fs::create_directories(artifacts_);
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }

  void SetUp() override {
    const fs::path web = HANDRIG_WEB_DIR;
    if (!fs::exists(web / "node_modules" / "playwright-core"))
      GTEST_SKIP() << "tests/web/node_modules/playwright-core is missing: run tools/setup.sh --with-web";
    if (std::string(HANDRIG_NODE).empty() || !fs::exists(HANDRIG_NODE)) GTEST_SKIP() << "node not found at configure time";
    if (!fs::exists("/usr/bin/chromium") && !std::getenv("HANDRIG_CHROMIUM"))
      GTEST_SKIP() << "/usr/bin/chromium is missing: run tools/setup.sh --with-web";
    if (!fs::exists(dir_ / "models" / "alice.glb")) {
      CommandRun r = RunHandrig("-q generate -o " + (dir_ / "scan.ply").string() + " --vertices 60000 --seed 5");
      ASSERT_EQ(r.code, 0) << r.output;
      r = RunHandrig("-q rig " + (dir_ / "scan.ply").string() + " -o " + (dir_ / "models" / "alice.glb").string() +
                     " --target-vertices 20000");
      ASSERT_EQ(r.code, 0) << r.output;
    }
  }

  // Runs serve_check.mjs against BASE_URL with CHECK; returns its OUT.json.
  static json Check(uint16_t port, const json& check, int* exit_code) {
    const fs::path check_path = dir_ / "check.json", out_path = dir_ / "out.json";
    std::ofstream(check_path) << check.dump();
    fs::remove(out_path);
    const CommandRun r = RunShell("'" + std::string(HANDRIG_NODE) + "' '" + (fs::path(HANDRIG_WEB_DIR) / "serve_check.mjs").string() +
                                  "' http://127.0.0.1:" + std::to_string(port) + " '" + check_path.string() + "' '" +
                                  out_path.string() + "'");
    *exit_code = r.code;
    std::ifstream in(out_path);
    json out = json::parse(in, nullptr, false);
    if (out.is_discarded()) ADD_FAILURE() << "serve_check.mjs wrote no OUT.json:\n" << r.output;
    if (r.code != 0) ADD_FAILURE() << "serve_check.mjs exited " << r.code << ":\n" << r.output.substr(0, 4000);
    return out;
  }

  static void ExpectModelOnPage(const json& out) {
    EXPECT_TRUE(out["ready"].get<bool>());
    EXPECT_TRUE(out["skinned_mesh"].get<bool>());
    ASSERT_EQ(out["bone_count"], 25);
    for (int j = 0; j < kJointCount; ++j) EXPECT_EQ(out["bone_names"][j].get<std::string>(), kJointNames[j]);
    EXPECT_GT(out["vertex_count"].get<int>(), 1000);
    EXPECT_GT(out["drawn_fraction"].get<double>(), 0.02) << "the hand must actually be drawn (WebGL through SwiftShader)";
    EXPECT_TRUE(out["console_errors"].empty()) << out["console_errors"].dump();
    EXPECT_TRUE(out["page_errors"].empty()) << out["page_errors"].dump();
  }

  static void ExpectScreenshot(const fs::path& png) {
    ASSERT_TRUE(fs::exists(png)) << png;
    std::ifstream in(png, std::ios::binary);
    char magic[8] = {};
    in.read(magic, 8);
    EXPECT_EQ(std::string(magic + 1, 3), "PNG");
    EXPECT_GT(fs::file_size(png), 5000u);
  }

  static inline fs::path dir_, artifacts_;
};

TEST_F(ServeWeb, StreamedPosesFromSimMoveTheViewersBones) {
  const int udp = 22000 + ::getpid() % 4000;
  BackgroundCommand serve(HandrigCommand() + " serve " + (dir_ / "models").string() +
                              " --listen 127.0.0.1:0 --model alice --source udp:127.0.0.1:" + std::to_string(udp),
                          (dir_ / "serve.log").string());
  ASSERT_TRUE(serve.WaitFor("serving", std::chrono::seconds(20))) << serve.log();
  const uint16_t port = ServedPort(serve.log());
  ASSERT_NE(port, 0) << serve.log();
  BackgroundCommand sim(HandrigCommand() + " -q sim --model " + (dir_ / "models" / "alice.glb").string() +
                            " --to udp:127.0.0.1:" + std::to_string(udp) + " --duration 120 --motion mixed",
                        (dir_ / "sim.log").string());
  const fs::path png = artifacts_ / "serve-viewer-live.png";
  fs::remove(png);
  int code = 0;
  const json out = Check(port, {{"query", "?model=alice&landmarks=1"}, {"live", true}, {"poses", 30}, {"timeout_s", 90},
                                {"landmarks", true}, {"screenshot", png.string()}},
                         &code);
  sim.Stop(SIGKILL);
  ASSERT_FALSE(out.is_discarded());
  EXPECT_TRUE(out["ok"].get<bool>()) << out["error"];
  ExpectModelOnPage(out);
  EXPECT_EQ(out["model"], "alice");
  // Landmarks drawn: 25 joints, 5 tips, the finger roots.
  EXPECT_GE(out["landmark_count"].get<int>(), 30);
  // The page's bones, read back after each pose, are the rotations the server streamed (as a
  // separate subscriber saw them), and they move.
  EXPECT_GE(out["poses_applied"].get<int>(), 30);
  EXPECT_GE(out["matched"].get<int>(), 20) << out["unmatched_seqs"].dump();
  ASSERT_TRUE(out["max_abs_diff"].is_number());
  EXPECT_LT(out["max_abs_diff"].get<double>(), 1e-5);
  EXPECT_GT(out["max_angle_deg"].get<double>(), 10.0);
  ExpectScreenshot(png);
  EXPECT_EQ(serve.Stop(SIGTERM), 0) << serve.log();
}

TEST_F(ServeWeb, ARecordedTakePlaysBackToItsKeys) {
  const fs::path log = dir_ / "grasp.log";
  CommandRun r = RunHandrig("-q sim --model " + (dir_ / "models" / "alice.glb").string() + " --to " + log.string() +
                            " --duration 2 --motion grasp --fast");
  ASSERT_EQ(r.code, 0) << r.output;
  r = RunHandrig("-q --device cpu play --model " + (dir_ / "models" / "alice.glb").string() + " --source " + log.string() +
                 " --record " + (dir_ / "models" / "alice-grasp.glb").string());
  ASSERT_EQ(r.code, 0) << r.output;
  BackgroundCommand serve(HandrigCommand() + " serve " + (dir_ / "models").string() + " --listen 127.0.0.1:0",
                          (dir_ / "serve-take.log").string());
  ASSERT_TRUE(serve.WaitFor("serving", std::chrono::seconds(20))) << serve.log();
  const uint16_t port = ServedPort(serve.log());
  const fs::path png = artifacts_ / "serve-viewer-take.png";
  fs::remove(png);
  int code = 0;
  const json out = Check(port, {{"query", "?take=alice-grasp"}, {"take", true}, {"timeout_s", 90}, {"screenshot", png.string()}}, &code);
  ASSERT_FALSE(out.is_discarded());
  EXPECT_TRUE(out["ok"].get<bool>()) << out["error"];
  ExpectModelOnPage(out);
  EXPECT_EQ(out["kind"], "take");
  const json& take = out["take"];
  ASSERT_TRUE(take.is_object()) << out.dump();
  // The clip three.js made is as long as the take the server's index describes.
  const Response index = Get(port, "/models");
  ASSERT_EQ(index.status, 200);
  double indexed = -1;
  const json listing = json::parse(index.body);
  for (const json& m : listing["models"])
    if (m["name"] == "alice-grasp") indexed = m["animation"]["duration_s"];
  EXPECT_GT(indexed, 1.5);
  EXPECT_NEAR(take["duration"].get<double>(), indexed, 1e-3);
  EXPECT_TRUE(take["advanced"].get<bool>()) << "the clip plays";
  EXPECT_GT(take["keys_checked"].get<int>(), 0);
  EXPECT_GE(take["tracks_checked"].get<int>(), 25);
  EXPECT_LT(take["max_abs_diff"].get<double>(), 1e-4) << "bones at a key time equal the take's keys";
  ExpectScreenshot(png);
  EXPECT_EQ(serve.Stop(SIGTERM), 0) << serve.log();
}

}  // namespace
}  // namespace handrig
