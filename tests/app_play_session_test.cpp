// The live session `play` and `serve --source` share (tools/app/play_session.h), in process: a
// simulated take replayed from its log, every sample it takes solved to the simulator's joint
// angles; calibration on the first complete sample; a source or layout it cannot have is an error.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>

#include <nlohmann/json.hpp>

#include "tests/cli_run.h"
#include "tests/rig_test_model.h"
#include "tools/app/play_session.h"

namespace fs = std::filesystem;

namespace handrig {
namespace {

class AppPlaySession : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fs::temp_directory_path() / ("handrig-app-session-" + std::to_string(::getpid()));
    fs::create_directories(dir_);
    test::WriteTestModel(model_path().string());
    // 0.5 s at 240 Hz: 120 whole-hand samples, and what the simulator moved each joint to.
    const test::CommandRun r = test::RunHandrig("sim --model " + model_path().string() + " --to " + log().string() +
                                                " --truth " + truth().string() + " --duration 0.5 --rate 240 --motion mixed");
    ASSERT_EQ(r.code, 0) << r.output;
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }
  static fs::path model_path() { return dir_ / "model.glb"; }
  static fs::path log() { return dir_ / "take.log"; }
  static fs::path truth() { return dir_ / "truth.jsonl"; }
  static fs::path dir_;
};
fs::path AppPlaySession::dir_;

std::map<uint64_t, nlohmann::json> TruthByCounter(const fs::path& path) {
  std::map<uint64_t, nlohmann::json> out;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    const nlohmann::json t = nlohmann::json::parse(line);
    out[t["counter"].get<uint64_t>()] = t;
  }
  return out;
}

TEST_F(AppPlaySession, ReplaysTheLogAndSolvesEverySampleItTakes) {
  const io::HandModel model = io::ReadHandModelGlb(model_path().string());
  const auto by_counter = TruthByCounter(truth());
  ASSERT_EQ(by_counter.size(), 120u);
  app::PlaySession session(model, {.source = log().string(), .log_name = "test"});
  EXPECT_EQ(session.layout().name, "default");
  app::SessionPose p;
  uint64_t solved = 0;
  double worst = 0;
  for (;;) {
    const app::PlaySession::Step step = session.Next(5, &p);
    if (step == app::PlaySession::Step::Ended) break;
    if (step == app::PlaySession::Step::Idle) continue;
    ++solved;
    const auto it = by_counter.find(p.sample.counter);
    ASSERT_NE(it, by_counter.end()) << "a solved sample the simulator never sent";
    EXPECT_EQ(p.pose.dropouts, 0u);
    // Joints with a sensor or found from one (not the tips, not the sensorless metacarpals).
    for (int j = 1; j < kJointCount; ++j) {
      const Finger f = *JointFinger(j);
      if (j == FingerTipJoint(f) || (j == FingerFirstJoint(f) && f != Finger::Thumb)) continue;
      worst = std::max(worst, std::fabs(p.pose.angles[j].flexion_deg - it->second["joints"][j]["flexion_deg"].get<double>()));
      worst = std::max(worst, std::fabs(p.pose.angles[j].abduction_deg - it->second["joints"][j]["abduction_deg"].get<double>()));
    }
  }
  EXPECT_LT(worst, 0.2);
  EXPECT_EQ(session.source().stats().samples, 120u);
  EXPECT_EQ(session.taken(), solved);
  EXPECT_EQ(session.solved(), solved);
  EXPECT_EQ(solved + session.source().stats().skipped, 120u) << "newest wins: each sample taken or skipped";
  EXPECT_FALSE(session.calibrated());
}

TEST_F(AppPlaySession, CalibratesOnTheFirstCompleteSample) {
  const io::HandModel model = io::ReadHandModelGlb(model_path().string());
  app::PlaySession session(model, {.source = log().string(), .calibrate = true, .log_name = "test"});
  EXPECT_FALSE(session.calibrated());
  app::SessionPose p;
  app::PlaySession::Step step;
  while ((step = session.Next(5, &p)) == app::PlaySession::Step::Idle) {
  }
  ASSERT_EQ(step, app::PlaySession::Step::Solved);
  EXPECT_TRUE(session.calibrated());
  EXPECT_EQ(p.sample.readings, session.layout().sensors.size()) << "the reference needs every sensor";
  // The reference is the pose the scan was in: the first sample solves to the rest pose.
  for (int j = 0; j < kJointCount; ++j) EXPECT_NEAR(p.pose.angles[j].flexion_deg, 0.0, 0.01) << j;
  EXPECT_EQ(session.solved(), session.taken());
}

TEST_F(AppPlaySession, ASourceOrLayoutItCannotHaveIsAnError) {
  const io::HandModel model = io::ReadHandModelGlb(model_path().string());
  EXPECT_ANY_THROW(app::PlaySession(model, {.source = (dir_ / "missing.log").string()}));
  EXPECT_ANY_THROW(app::PlaySession(model, {.source = log().string(), .layout = "no-such-layout"}));
}

}  // namespace
}  // namespace handrig
