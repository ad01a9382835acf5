// End to end: a generated hand rigged into a personal model, `handrig sim` driving `handrig
// play` from a log file and over UDP loopback; the solved joint angles against the simulated
// ones, dropouts, rendered frames, and the errors a user gets for bad input.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdlib>
#include <cstring>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <chrono>
#include <thread>

#include <nlohmann/json.hpp>

#include "compute/rig/rig.h"
#include "io/gltf/glb_container.h"
#include "io/gltf/hand_model_glb.h"
#include "io/gltf/take_glb.h"
#include "tests/bvh_reader.h"
#include "tests/rig_test_hands.h"
#include "tests/rig_test_model.h"

#include <glm/gtc/quaternion.hpp>

#include "tests/cli_run.h"

namespace fs = std::filesystem;

namespace handrig {
namespace {

using test::CommandRun;
// HANDRIG_VALIDATION=1: the layers (synchronization validation included) watch the child too.
CommandRun Handrig(const std::string& args) { return test::RunHandrig(args, /*validation=*/true); }

nlohmann::json ReadJson(const fs::path& p) { return nlohmann::json::parse(std::ifstream(p)); }

std::vector<nlohmann::json> ReadLines(const fs::path& p) {
  std::vector<nlohmann::json> out;
  std::ifstream in(p);
  std::string line;
  while (std::getline(in, line)) out.push_back(nlohmann::json::parse(line));
  return out;
}

class PlayCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fs::temp_directory_path() / ("handrig-play-" + std::to_string(::getpid()));
    fs::create_directories(dir_);
    // `handrig rig -o` is not wired in this branch yet: rig the generated hand directly.
    test::WriteTestModel(model().string());
  }
  // HANDRIG_KEEP_TEST_FILES=1 keeps the model, logs, stats and frames for a look.
  static void TearDownTestSuite() {
    if (!std::getenv("HANDRIG_KEEP_TEST_FILES")) fs::remove_all(dir_);
  }
  static fs::path model() { return dir_ / "model.glb"; }
  static fs::path dir_;
};
fs::path PlayCli::dir_;

// Flexion/abduction of every solved joint against the truth of the same SYNC counter.
void ExpectPosesMatchTruth(const fs::path& poses, const fs::path& truth, size_t* compared) {
  std::map<uint64_t, nlohmann::json> by_counter;
  for (auto& t : ReadLines(truth)) by_counter[t["counter"].get<uint64_t>()] = t;
  // Sensored joints: from two orientations. The ring and little metacarpals have no sensor:
  // the IK finds them from the MCP's position (0.05 mm steps over a ~55 mm bone: ~0.06 deg),
  // and their MCPs are relative to that.
  const std::vector<int> from_position = {JointIndex(Joint::RingMetacarpal), JointIndex(Joint::RingPhalanxProximal),
                                          JointIndex(Joint::PinkyMetacarpal), JointIndex(Joint::PinkyPhalanxProximal)};
  std::vector<int> tight;
  for (int j = 1; j < kJointCount; ++j) {
    const bool metacarpal = j == FingerFirstJoint(*JointFinger(j)) && j != JointIndex(Joint::ThumbMetacarpal);
    if (j != FingerTipJoint(*JointFinger(j)) && !metacarpal &&
        std::find(from_position.begin(), from_position.end(), j) == from_position.end()) {
      tight.push_back(j);
    }
  }
  double worst = 0;
  *compared = 0;
  for (auto& p : ReadLines(poses)) {
    const auto it = by_counter.find(p["counter"].get<uint64_t>());
    ASSERT_NE(it, by_counter.end()) << "a solved sample the simulator never sent";
    for (int j : tight) {
      for (const char* angle : {"flexion_deg", "abduction_deg"}) {
        const double d = std::fabs(p["joints"][j][angle].get<double>() - it->second["joints"][j][angle].get<double>());
        worst = std::max(worst, d);
      }
    }
    for (int j : from_position) {
      for (const char* angle : {"flexion_deg", "abduction_deg"}) {
        EXPECT_NEAR(p["joints"][j][angle].get<double>(), it->second["joints"][j][angle].get<double>(), 0.2);
      }
    }
    ++*compared;
  }
  // The protocol carries orientations to 0.0086 degrees (classic frames); a joint angle comes
  // from two of them.
  EXPECT_LT(worst, 0.05);
}

TEST_F(PlayCli, LogReplayFollowsTheSimulatedHand) {
  const fs::path log = dir_ / "take.log", truth = dir_ / "truth.jsonl", stats = dir_ / "stats.json",
                 poses = dir_ / "poses.jsonl", take = dir_ / "take.glb";
  ASSERT_EQ(Handrig("sim --model " + model().string() + " --to " + log.string() + " --truth " + truth.string() +
                    " --duration 1.5 --rate 240 --motion mixed").code, 0);
  const CommandRun r = Handrig("play --model " + model().string() + " --source " + log.string() + " --stats " +
                               stats.string() + " --poses " + poses.string() +
                               " --record " + take.string());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_EQ(r.output.find("vulkan validation"), std::string::npos) << r.output;
  const auto s = ReadJson(stats);
  EXPECT_EQ(s["samples_in"], 360);
  EXPECT_EQ(s["skinned"].get<uint64_t>() + s["skipped"].get<uint64_t>(), 360u);
  EXPECT_GE(s["skinned"].get<uint64_t>(), 36u) << s.dump(2);  // how many depends on the machine's load: newest wins
  EXPECT_EQ(s["sensor_dropouts"], 0);
  EXPECT_EQ(s["skinning"], "lbs");
  EXPECT_GT(s["latency_ms"]["median"].get<double>(), 0.0);
  EXPECT_LE(s["latency_ms"]["median"].get<double>(), s["latency_ms"]["p99"].get<double>());
  EXPECT_LE(s["latency_ms"]["p99"].get<double>(), s["latency_ms"]["max"].get<double>());
  size_t compared = 0;
  ExpectPosesMatchTruth(poses, truth, &compared);
  EXPECT_EQ(compared, s["skinned"].get<size_t>());

  // The take: still the model, plus one animation with a key per skinned sample whose joint
  // rotations are the solved ones (node-local = bind-local x solved local rotation).
  EXPECT_NO_THROW(io::ReadHandModelGlb(take.string()));
  std::ifstream in(take, std::ios::binary);
  const std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)), {});
  const io::GlbChunks c = io::ParseGlbContainer(bytes, "take");
  const auto gltf = nlohmann::json::parse(c.json);
  ASSERT_EQ(gltf["animations"].size(), 1u);
  const auto& anim = gltf["animations"][0];
  EXPECT_EQ(anim["channels"].size(), 50u);
  const auto& times = gltf["accessors"][anim["samplers"][0]["input"].get<int>()];
  EXPECT_EQ(times["count"], s["skinned"]);
  const std::vector<nlohmann::json> lines = ReadLines(poses);
  const int pip = JointIndex(Joint::IndexPhalanxIntermediate);
  for (const auto& ch : anim["channels"]) {
    const auto& node = gltf["nodes"][ch["target"]["node"].get<int>()];
    if (node["name"] != "index-finger-phalanx-intermediate" || ch["target"]["path"] != "rotation") continue;
    const auto& acc = gltf["accessors"][anim["samplers"][ch["sampler"].get<int>()]["output"].get<int>()];
    const auto& view = gltf["bufferViews"][acc["bufferView"].get<int>()];
    const size_t at = view["byteOffset"].get<size_t>() + acc["byteOffset"].get<size_t>();
    const auto r = node.value("rotation", std::vector<double>{0, 0, 0, 1});
    const glm::dquat bind(r[3], r[0], r[1], r[2]);
    for (size_t i : {size_t{0}, lines.size() / 2, lines.size() - 1}) {
      float key[4];
      std::memcpy(key, c.bin.data() + at + 16 * i, 16);
      const auto& q = lines[i]["joints"][pip]["q"];
      const glm::dquat want = bind * glm::dquat(q[3].get<double>(), q[0].get<double>(), q[1].get<double>(), q[2].get<double>());
      EXPECT_GT(std::fabs(glm::dot(want, glm::dquat(key[3], key[0], key[1], key[2]))), 1 - 1e-6) << i;
    }
  }
}

TEST_F(PlayCli, DqsOverUdpLoopbackWithADropoutAndRenderedFrames) {
  const fs::path truth = dir_ / "udp-truth.jsonl", stats = dir_ / "udp-stats.json", poses = dir_ / "udp-poses.jsonl",
                 frames = dir_ / "frames";
  const int port = 21000 + ::getpid() % 4000;
  const std::string where = "udp:127.0.0.1:" + std::to_string(port);
  CommandRun play;
  std::thread player([&] {
    play = Handrig("play --model " + model().string() + " --source " + where + " --skinning dqs --duration 4 --stats " +
                   stats.string() + " --poses " + poses.string() + " --render " + frames.string() +
                   " --render-every 8 --render-size 128");
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));  // the player binds first
  const CommandRun sim = Handrig("sim --model " + model().string() + " --to " + where + " --truth " + truth.string() +
                                 " --duration 1.5 --rate 240 --motion grasp --dropout 5:0.4-1.1");
  player.join();
  ASSERT_EQ(sim.code, 0) << sim.output;
  ASSERT_EQ(play.code, 0) << play.output;
  EXPECT_EQ(play.output.find("vulkan validation"), std::string::npos) << play.output;
  const auto s = ReadJson(stats);
  EXPECT_EQ(s["skinning"], "dqs");
  EXPECT_GT(s["samples_in"].get<uint64_t>(), 300u) << s.dump(2);
  EXPECT_GE(s["skinned"].get<uint64_t>(), 10u) << s.dump(2);  // load-dependent (newest wins; ASan, rendering)
  // Sensor 5 silent for 0.7 s at 240 Hz: up to 168 samples without it, each skinned one held
  // and counted (how many of them are skinned rather than skipped depends on the load).
  EXPECT_GT(s["sensor_dropouts"].get<uint64_t>(), 0u);
  EXPECT_LE(s["sensor_dropouts"].get<uint64_t>(), 169u);
  size_t compared = 0;
  // Held bones differ from the truth during the dropout: compare the samples that had all sensors.
  {
    std::ofstream complete(dir_ / "udp-complete.jsonl");
    for (auto& p : ReadLines(poses)) {
      if (p["dropouts"] == 0) complete << p.dump() << "\n";
    }
  }
  ExpectPosesMatchTruth(dir_ / "udp-complete.jsonl", truth, &compared);
  EXPECT_GE(compared, 5u);
  // Frames: written, and the hand moves between them.
  std::vector<std::string> pngs;
  for (const auto& e : fs::directory_iterator(frames)) pngs.push_back(e.path().string());
  std::sort(pngs.begin(), pngs.end());
  ASSERT_GE(pngs.size(), 2u);
  EXPECT_EQ(s["frames_rendered"].get<size_t>(), pngs.size());
  auto bytes = [](const std::string& p) {
    std::ifstream in(p, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  EXPECT_NE(bytes(pngs.front()), bytes(pngs.back()));
}

TEST_F(PlayCli, GenerateRigSimPlayThroughTheCli) {
  // The whole chain as a user runs it: a scan, the rigged model, a recording, the playback.
  const fs::path scan = dir_ / "cli-scan.ply", model_glb = dir_ / "cli-model.glb", log = dir_ / "cli.log",
                 truth = dir_ / "cli-truth.jsonl", stats = dir_ / "cli-stats.json", poses = dir_ / "cli-poses.jsonl";
  ASSERT_EQ(Handrig("generate -o " + scan.string() + " --vertices 30000 --seed 5").code, 0);
  const CommandRun rig = Handrig("rig " + scan.string() + " -o " + model_glb.string());
  ASSERT_EQ(rig.code, 0) << rig.output;
  ASSERT_EQ(Handrig("sim --model " + model_glb.string() + " --to " + log.string() + " --truth " + truth.string() +
                    " --duration 1 --motion flex").code, 0);
  const CommandRun r = Handrig("play --model " + model_glb.string() + " --source " + log.string() + " --skinning dqs --stats " +
                               stats.string() + " --poses " + poses.string());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_EQ(r.output.find("vulkan validation"), std::string::npos) << r.output;
  const auto s = ReadJson(stats);
  EXPECT_EQ(s["samples_in"], 240);
  EXPECT_GE(s["skinned"].get<uint64_t>(), 24u) << s.dump(2);  // load-dependent (newest wins)
  EXPECT_GT(s["vertices"].get<uint64_t>(), 20000u);
  size_t compared = 0;
  ExpectPosesMatchTruth(poses, truth, &compared);
  EXPECT_EQ(compared, s["skinned"].get<size_t>());
}

TEST_F(PlayCli, RecordsAnUncompressedTake) {
  // --compression none: the same take with plain glTF buffers (importers without Draco).
  const fs::path log = dir_ / "plain.log", take = dir_ / "plain-take.glb";
  ASSERT_EQ(Handrig("sim --model " + model().string() + " --to " + log.string() + " --duration 0.5 --motion flex").code, 0);
  const CommandRun r = Handrig("play --model " + model().string() + " --source " + log.string() + " --record " +
                               take.string() + " --compression none");
  ASSERT_EQ(r.code, 0) << r.output;
  std::ifstream in(take, std::ios::binary);
  const std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)), {});
  const auto gltf = nlohmann::json::parse(io::ParseGlbContainer(bytes, "take").json);
  EXPECT_FALSE(gltf.contains("extensionsUsed")) << gltf["extensionsUsed"].dump();
  EXPECT_FALSE(gltf["meshes"][0]["primitives"][0].contains("extensions"));
  ASSERT_EQ(gltf["animations"].size(), 1u);
  EXPECT_EQ(gltf["animations"][0]["channels"].size(), 50u);
  // Lossless: the take's mesh is the model's, exactly.
  const io::HandModel base = io::ReadHandModelGlb(model().string()), plain = io::ReadHandModelGlb(take.string());
  EXPECT_EQ(plain.mesh.vertex_count(), base.mesh.vertex_count());
  EXPECT_EQ(plain.mesh.indices, base.mesh.indices);
  EXPECT_EQ(plain.mesh.positions, base.mesh.positions);
  // --compression needs --record.
  EXPECT_EQ(Handrig("play --model " + model().string() + " --source " + log.string() + " --compression none").code, 2);
}

TEST_F(PlayCli, BurstsOfBadFramesDoNotStallPlayback) {
  const fs::path log = dir_ / "faulty.log", stats = dir_ / "faulty-stats.json";
  ASSERT_EQ(Handrig("sim --model " + model().string() + " --to " + log.string() +
                    " --duration 1 --loss 0.05 --corrupt 0.05 --duplicate 0.03 --reorder 0.03 --jitter-ms 2 --seed 3")
                .code,
            0);
  const auto t0 = std::chrono::steady_clock::now();
  const CommandRun r = Handrig("play --model " + model().string() + " --source " + log.string() + " --stats " + stats.string());
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_EQ(r.output.find("vulkan validation"), std::string::npos) << r.output;
  const auto s = ReadJson(stats);
  EXPECT_GT(s["link"]["malformed"].get<uint64_t>(), 100u) << s.dump(2);
  EXPECT_GT(s["link"]["lost"].get<uint64_t>(), 100u);
  // Every SYNC period still yields a sample (with some sensors missing), skinned or skipped.
  EXPECT_GE(s["samples_in"].get<uint64_t>(), 235u);
  EXPECT_GT(s["incomplete_samples"].get<uint64_t>(), 50u);
  EXPECT_GT(s["sensor_dropouts"].get<uint64_t>(), 50u);
  EXPECT_GE(s["skinned"].get<uint64_t>(), 24u) << s.dump(2);  // load-dependent (newest wins)
  EXPECT_LT(seconds, 6.0) << "a 1 s take must replay in about 1 s";
}

TEST_F(PlayCli, CalibrationMakesTheFirstSampleTheRestPose) {
  const fs::path log = dir_ / "calib.log", truth = dir_ / "calib-truth.jsonl", stats = dir_ / "calib-stats.json",
                 poses = dir_ / "calib-poses.jsonl";
  // Grasp starts open with the fingers spread (abducted): not the rest pose.
  ASSERT_EQ(Handrig("sim --model " + model().string() + " --to " + log.string() + " --truth " + truth.string() +
                    " --duration 0.5 --motion grasp").code, 0);
  const CommandRun r = Handrig("play --calibrate --model " + model().string() + " --source " + log.string() +
                               " --stats " + stats.string() + " --poses " + poses.string());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_EQ(r.output.find("vulkan validation"), std::string::npos) << r.output;
  EXPECT_EQ(ReadJson(stats)["calibrated"], true);
  const auto lines = ReadLines(poses);
  const auto truths = ReadLines(truth);
  ASSERT_FALSE(lines.empty());
  const int mcp = JointIndex(Joint::IndexPhalanxProximal);
  ASSERT_GT(std::fabs(truths[0]["joints"][mcp]["abduction_deg"].get<double>()), 5.0);
  for (int j = 0; j < kJointCount; ++j) {
    EXPECT_NEAR(lines[0]["joints"][j]["flexion_deg"].get<double>(), 0.0, 0.05) << kJointNames[j];
    EXPECT_NEAR(lines[0]["joints"][j]["abduction_deg"].get<double>(), 0.0, 0.05) << kJointNames[j];
  }
}

// Joint positions (mm) of a glTF take at a key: its node transforms down the model's parents.
std::array<glm::dvec3, kJointCount> TakePositionsMm(const io::HandModel& model, const io::Take& take, size_t key) {
  std::array<glm::dmat4, kJointCount> world;
  std::array<glm::dvec3, kJointCount> out;
  for (int j = 0; j < kJointCount; ++j) {
    const float* t = &take.translations[(key * kJointCount + j) * 3];
    const float* r = &take.rotations[(key * kJointCount + j) * 4];
    glm::dmat4 local = glm::mat4_cast(glm::normalize(glm::dquat(r[3], r[0], r[1], r[2])));
    local[3] = glm::dvec4(t[0], t[1], t[2], 1.0);
    world[j] = model.joints[j].parent < 0 ? local : world[model.joints[j].parent] * local;
    out[j] = glm::dvec3(world[j][3]) * 1000.0;
  }
  return out;
}

double WorstBvhDistanceMm(const test::Bvh& bvh, size_t frame, const std::array<glm::dvec3, kJointCount>& gltf) {
  const auto p = bvh.Positions(frame);
  double worst = 0;
  for (int j = 0; j < kJointCount; ++j) worst = std::max(worst, glm::length(p.at(bvh.Find(std::string(kJointNames[j]))) - gltf[j]));
  return worst;
}

std::string ReadText(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), {});
}

// BVH takes: `play --record TAKE.bvh` and `convert TAKE.glb -o TAKE.bvh`; the BVH's forward
// kinematics (the tests' own reader) lands every joint within 0.1 mm of the glTF take's.
TEST_F(PlayCli, RecordsAndConvertsBvhTakes) {
  const fs::path log = dir_ / "bvh.log", glb = dir_ / "bvh-take.glb", converted = dir_ / "bvh-converted.bvh",
                 recorded = dir_ / "bvh-recorded.bvh", stats = dir_ / "bvh-stats.json";
  ASSERT_EQ(Handrig("sim --model " + model().string() + " --to " + log.string() + " --duration 0.5 --motion grasp").code, 0);
  CommandRun r = Handrig("play --model " + model().string() + " --source " + log.string() + " --record " + glb.string() +
                         " --compression none");
  ASSERT_EQ(r.code, 0) << r.output;
  r = Handrig("convert " + glb.string() + " -o " + converted.string());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("BVH"), std::string::npos) << r.output;
  const std::vector<uint8_t> bytes = [&] {
    const std::string t = ReadText(glb);
    return std::vector<uint8_t>(t.begin(), t.end());
  }();
  const io::HandModel take_model = io::DecodeHandModelGlb(bytes, glb.string());
  const io::Take take = *io::DecodeTakeGlb(bytes, take_model, glb.string());
  const test::Bvh bvh = test::ParseBvh(ReadText(converted));
  ASSERT_EQ(bvh.joints.size(), size_t(kJointCount));
  ASSERT_EQ(bvh.frames.size(), take.key_count());
  ASSERT_GT(take.key_count(), 10u);
  double worst = 0;
  for (size_t k = 0; k < take.key_count(); ++k) worst = std::max(worst, WorstBvhDistanceMm(bvh, k, TakePositionsMm(take_model, take, k)));
  EXPECT_LT(worst, 0.1) << "mm";
  EXPECT_NEAR(bvh.frame_time, (take.times.back() - take.times.front()) / (take.key_count() - 1), 1e-6);

  // Recorded straight from play: one frame per skinned sample, the same skeleton.
  r = Handrig("play --model " + model().string() + " --source " + log.string() + " --record " + recorded.string() +
              " --stats " + stats.string());
  ASSERT_EQ(r.code, 0) << r.output;
  const test::Bvh live = test::ParseBvh(ReadText(recorded));
  const auto s = nlohmann::json::parse(std::ifstream(stats));
  EXPECT_EQ(live.frames.size(), s["skinned"].get<size_t>());
  ASSERT_EQ(live.joints.size(), bvh.joints.size());
  for (size_t j = 0; j < bvh.joints.size(); ++j) {
    EXPECT_EQ(live.joints[j].name, bvh.joints[j].name);
    EXPECT_LT(glm::length(live.joints[j].offset - bvh.joints[j].offset), 1e-6) << live.joints[j].name;
  }

  // Usage and input errors: no output either way.
  const fs::path none = dir_ / "bvh-none.bvh";
  r = Handrig("convert " + model().string() + " -o " + none.string());
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_NE(r.output.find("no take"), std::string::npos) << r.output;
  r = Handrig("convert " + glb.string() + " -o " + none.string() + " --compression none");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("no mesh to compress"), std::string::npos) << r.output;
  r = Handrig("convert " + glb.string() + " -o " + (dir_ / "x.glb").string());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("--compression"), std::string::npos) << r.output;
  r = Handrig("play --model " + model().string() + " --source " + log.string() + " --record " + none.string() +
              " --compression none");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_FALSE(fs::exists(none));
  EXPECT_FALSE(fs::exists(dir_ / "x.glb"));
}

TEST_F(PlayCli, BadInputGetsAClearError) {
  const fs::path log = dir_ / "short.log";
  ASSERT_EQ(Handrig("sim --to " + log.string() + " --duration 0.1").code, 0);
  // A model without a skin.
  {
    std::ifstream in(model(), std::ios::binary);
    const std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)), {});
    const io::GlbChunks c = io::ParseGlbContainer(bytes, "model");
    auto gltf = nlohmann::json::parse(c.json);
    for (auto& node : gltf["nodes"]) node.erase("skin");
    const auto out = io::BuildGlbContainer(gltf.dump(), c.bin);
    std::ofstream(dir_ / "unskinned.glb", std::ios::binary).write(reinterpret_cast<const char*>(out.data()), out.size());
  }
  CommandRun r = Handrig("play --model " + (dir_ / "unskinned.glb").string() + " --source " + log.string());
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.output.find("no skinned mesh"), std::string::npos) << r.output;
  // A layout naming a bone the hand does not have, and one on a tip (no bone to follow).
  std::ofstream(dir_ / "bad-layout.json") << R"({"sensors": [{"id": 0, "joint": "index-finger-phalanx-middle"}]})";
  r = Handrig("play --model " + model().string() + " --source " + log.string() + " --layout " +
              (dir_ / "bad-layout.json").string());
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.output.find("unknown joint \"index-finger-phalanx-middle\""), std::string::npos) << r.output;
  std::ofstream(dir_ / "tip-layout.json") << R"({"sensors": [{"id": 0, "joint": "index-finger-tip"}]})";
  r = Handrig("play --model " + model().string() + " --source " + log.string() + " --layout " +
              (dir_ / "tip-layout.json").string());
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.output.find("index-finger-tip, which has no bone"), std::string::npos) << r.output;
  // A source that is not there.
  r = Handrig("play --model " + model().string() + " --source " + (dir_ / "missing.log").string());
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.output.find("missing.log"), std::string::npos) << r.output;
  r = Handrig("play --model " + model().string() + " --source " + log.string() + " --skinning blend");
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.output.find("expected lbs or dqs"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace handrig
