// `handrig serve` as a user runs it: generate -> rig -o -> serve, with a live source from
// `handrig sim`; the streamed joint transforms equal the take `handrig play --record` writes
// from the same sensor frames; usage errors are clear; SIGTERM stops it cleanly.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "tests/cli_run.h"
#include "tests/raw_http.h"

namespace handrig {
namespace {
namespace fs = std::filesystem;
using json = nlohmann::json;
using namespace handrig::test;

struct StreamPose {
  uint64_t seq = 0;
  double t = 0;
  std::vector<double> translations, rotations;
};

// The `data:` payloads of every `event: pose` in an SSE text.
std::vector<StreamPose> PosesOf(const std::string& stream, std::string* hello = nullptr, bool* ended = nullptr) {
  std::vector<StreamPose> out;
  size_t pos = 0;
  if (ended) *ended = stream.find("event: end\n") != std::string::npos;
  while ((pos = stream.find("event: ", pos)) != std::string::npos) {
    const size_t eol = stream.find('\n', pos);
    const std::string type = stream.substr(pos + 7, eol - pos - 7);
    const size_t data = stream.find("data: ", eol);
    const size_t end = stream.find("\n\n", eol);
    if (data == std::string::npos || end == std::string::npos) break;
    const std::string payload = stream.substr(data + 6, stream.find('\n', data) - data - 6);
    if (type == "hello" && hello) *hello = payload;
    if (type == "pose") {
      const json j = json::parse(payload);
      out.push_back({j["seq"], j["t"], j["translations"].get<std::vector<double>>(), j["rotations"].get<std::vector<double>>()});
    }
    pos = end;
  }
  return out;
}

// The rotation and translation keys of a take's animation, per key: 4 (3) floats per joint in
// `joints` order. Reads the glTF JSON and the plain (non-Draco) animation accessors.
struct TakeKeys {
  std::vector<std::vector<float>> rotations, translations;
};
TakeKeys ReadTakeKeys(const fs::path& path, const std::vector<std::string>& joints) {
  std::ifstream in(path, std::ios::binary);
  const std::string glb(std::istreambuf_iterator<char>(in), {});
  uint32_t json_len = 0, bin_len = 0;
  std::memcpy(&json_len, glb.data() + 12, 4);
  const json g = json::parse(glb.substr(20, json_len));
  std::memcpy(&bin_len, glb.data() + 20 + json_len, 4);
  const char* bin = glb.data() + 28 + json_len;
  auto floats = [&](size_t accessor) {
    const json& a = g["accessors"][accessor];
    const json& v = g["bufferViews"][a["bufferView"].get<size_t>()];
    const size_t offset = v.value("byteOffset", 0) + a.value("byteOffset", 0);
    const size_t n = a["count"].get<size_t>() * (a["type"] == "VEC4" ? 4 : a["type"] == "VEC3" ? 3 : 1);
    std::vector<float> out(n);
    EXPECT_LE(offset + 4 * n, bin_len);
    std::memcpy(out.data(), bin + offset, 4 * n);
    return out;
  };
  const json& anim = g["animations"][0];
  TakeKeys keys;
  for (const json& ch : anim["channels"]) {
    const std::string name = g["nodes"][ch["target"]["node"].get<size_t>()]["name"];
    const std::string what = ch["target"]["path"];
    const size_t j = std::find(joints.begin(), joints.end(), name) - joints.begin();
    if (j == joints.size() || (what != "rotation" && what != "translation")) continue;
    const int width = what == "rotation" ? 4 : 3;
    auto& dst = what == "rotation" ? keys.rotations : keys.translations;
    const std::vector<float> values = floats(anim["samplers"][ch["sampler"].get<size_t>()]["output"]);
    const size_t count = values.size() / width;
    if (dst.empty()) dst.assign(count, std::vector<float>(width * joints.size(), 0.0f));
    for (size_t k = 0; k < count && k < dst.size(); ++k)
      for (int c = 0; c < width; ++c) dst[k][width * j + c] = values[width * k + c];
  }
  return keys;
}

class ServeCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fs::temp_directory_path() / ("handrig-serve-cli-" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "models");
    const CommandRun gen = RunHandrig("-q generate -o " + (dir_ / "scan.ply").string() + " --vertices 40000 --seed 3");
    ASSERT_EQ(gen.code, 0) << gen.output;
    const CommandRun rig = RunHandrig("-q rig " + (dir_ / "scan.ply").string() + " -o " + (dir_ / "models" / "alice.glb").string() +
                                      " --target-vertices 15000");
    ASSERT_EQ(rig.code, 0) << rig.output;
    // The sensor frames of 1.5 s of the model's own hand moving, as a candump log.
    const CommandRun sim = RunHandrig("-q sim --model " + (dir_ / "models" / "alice.glb").string() + " --to " +
                                      (dir_ / "frames.log").string() + " --duration 1.5 --motion grasp --fast");
    ASSERT_EQ(sim.code, 0) << sim.output;
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }
  static inline fs::path dir_;
};

TEST_F(ServeCli, LiveStreamCarriesThePlayersJointTransforms) {
  // The same frames through `handrig play --record`: its take's keys are the reference.
  const fs::path take = dir_ / "take.glb";
  const CommandRun play = RunHandrig("-q --device cpu play --model " + (dir_ / "models" / "alice.glb").string() + " --source " +
                                     (dir_ / "frames.log").string() + " --record " + take.string());
  ASSERT_EQ(play.code, 0) << play.output;

  BackgroundCommand serve(HandrigCommand() + " serve " + (dir_ / "models").string() +
                              " --listen 127.0.0.1:0 --model alice --source " + (dir_ / "frames.log").string(),
                          (dir_ / "serve-live.log").string());
  ASSERT_TRUE(serve.WaitFor("serving", std::chrono::seconds(20))) << serve.log();
  const uint16_t port = ServedPort(serve.log());
  ASSERT_NE(port, 0) << serve.log();
  // The log replays in real time from the moment serve started: subscribe at once.
  const int fd = Connect(port);
  ASSERT_GE(fd, 0);
  SendAll(fd, "GET /live HTTP/1.1\r\nHost: x\r\n\r\n");
  bool closed = false, ended = false;
  const std::string stream = ReadFor(fd, std::chrono::seconds(15), &closed);
  ::close(fd);
  std::string hello;
  const std::vector<StreamPose> poses = PosesOf(stream, &hello, &ended);
  EXPECT_TRUE(ended) << "a log source ends the stream with event: end";
  EXPECT_TRUE(closed);
  ASSERT_FALSE(hello.empty());
  const json h = json::parse(hello);
  EXPECT_EQ(h["model"], "alice");
  EXPECT_EQ(h["url"], "/models/alice.glb");
  ASSERT_EQ(h["joints"].size(), 25u);
  EXPECT_EQ(h["joints"][0], "wrist");
  ASSERT_GT(poses.size(), 150u) << "1.5 s at 240 Hz, subscribed within the first moments";

  // Every key of the take (each sample `play` skinned; under load it skips some, newest wins)
  // is one of the streamed poses (serve solves every sample): the same solver on the same
  // frames, and the same node-local transforms a client copies into its bones.
  const TakeKeys keys = ReadTakeKeys(take, h["joints"].get<std::vector<std::string>>());
  ASSERT_GT(keys.rotations.size(), 30u);  // play skins what it can: under ASan and load, a fraction
  auto same_pose = [&](const StreamPose& p, size_t k) {
    double worst = 0;
    for (int j = 0; j < 25 && worst < 1e-4; ++j) {
      const double* a = &p.rotations[4 * j];
      const float* b = &keys.rotations[k][4 * j];
      double same = 0, flipped = 0;
      for (int c = 0; c < 4; ++c) {
        same = std::max(same, std::abs(a[c] - b[c]));
        flipped = std::max(flipped, std::abs(a[c] + b[c]));
      }
      worst = std::max(worst, std::min(same, flipped));
      for (int c = 0; c < 3; ++c) worst = std::max(worst, std::abs(p.translations[3 * j + c] - keys.translations[k][3 * j + c]));
    }
    return worst < 1e-5;
  };
  // Each key is looked for from the last match on, never before it: the motion returns to poses
  // it had (a grasp opens again), so a key whose pose the stream lacks (a subscriber under load
  // may miss some) would otherwise match an earlier, identical one. Matches are in order by
  // construction; the count says how many keys the stream carried.
  size_t matched = 0, last = 0, first_key = SIZE_MAX;
  for (size_t k = 0; k < keys.rotations.size(); ++k) {
    for (size_t p = last; p < poses.size(); ++p) {
      if (!same_pose(poses[p], k)) continue;
      if (first_key == SIZE_MAX) first_key = k;
      ++matched;
      last = p;
      break;
    }
  }
  ASSERT_NE(first_key, SIZE_MAX) << "no key of the take was streamed";
  EXPECT_LT(first_key, keys.rotations.size() / 4) << "the subscriber missed the start of the stream";
  const size_t after = keys.rotations.size() - first_key;
  // On an idle machine nearly every key is streamed; under load the fan-out gives a slow
  // subscriber the newest pose and drops the ones between (LiveStreamFansOutNewestFirstAndEnds),
  // and 2 busy cores cost this subscriber a third of them. An exact match of 25 joints cannot
  // happen by chance: a quarter of the keys, in order, shows the same solver on the same frames.
  std::printf("%zu of %zu take keys were streamed, in order\n", matched, after);
  EXPECT_GE(matched, std::max<size_t>(30, after / 4)) << matched << " of " << after << " take keys were streamed, in order";

  double max_angle_deg = 0;
  for (size_t i = 0; i < poses.size(); ++i) {
    ASSERT_EQ(poses[i].translations.size(), 75u);
    ASSERT_EQ(poses[i].rotations.size(), 100u);
    if (i) {
      EXPECT_GT(poses[i].seq, poses[i - 1].seq);
      EXPECT_GT(poses[i].t, poses[i - 1].t);
    }
    for (int j = 0; j < 25; ++j) {
      const double* q = &poses[i].rotations[4 * j];
      EXPECT_NEAR(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3], 1.0, 1e-5);
      const double* q0 = &poses[0].rotations[4 * j];
      const double dot = std::min(1.0, std::abs(q[0] * q0[0] + q[1] * q0[1] + q[2] * q0[2] + q[3] * q0[3]));
      max_angle_deg = std::max(max_angle_deg, 2 * std::acos(dot) * 180 / M_PI);
    }
  }
  EXPECT_GT(max_angle_deg, 20.0) << "a grasp moves the fingers";

  const Response health = Get(port, "/health");
  ASSERT_EQ(health.status, 200);
  const json hj = json::parse(health.body);
  EXPECT_TRUE(hj["live"]["ended"].get<bool>());
  EXPECT_EQ(hj["live"]["samples"], hj["live"]["solved"]);
  EXPECT_GE(hj["live"]["samples"].get<int>(), 300);
  EXPECT_EQ(serve.Stop(SIGTERM), 0) << serve.log();
  EXPECT_NE(serve.log().find("live events"), std::string::npos) << serve.log();
}

TEST_F(ServeCli, ServesTheRiggedModelAndItsIndex) {
  BackgroundCommand serve(HandrigCommand() + " serve " + (dir_ / "models").string() + " --listen 127.0.0.1:0",
                          (dir_ / "serve-index.log").string());
  ASSERT_TRUE(serve.WaitFor("serving", std::chrono::seconds(20))) << serve.log();
  const uint16_t port = ServedPort(serve.log());
  ASSERT_NE(port, 0) << serve.log();
  EXPECT_NE(serve.log().find("serving 1 model from"), std::string::npos) << serve.log();
  const Response index = Get(port, "/models");
  ASSERT_EQ(index.status, 200);
  const json j = json::parse(index.body);
  ASSERT_EQ(j["models"].size(), 1u);
  const json& alice = j["models"][0];
  EXPECT_EQ(alice["name"], "alice");
  EXPECT_EQ(alice["hand"], "right");
  EXPECT_EQ(alice["source"], "scan.ply");
  EXPECT_GT(alice["measurements_mm"]["hand_length"].get<double>(), 150.0);
  EXPECT_EQ(alice["playback"]["url"], "/models/alice.playback.glb");
  const Response model = Get(port, "/models/alice.glb");
  ASSERT_EQ(model.status, 200);
  std::ifstream in(dir_ / "models" / "alice.glb", std::ios::binary);
  EXPECT_EQ(model.body, std::string(std::istreambuf_iterator<char>(in), {}));
  EXPECT_EQ(Get(port, "/live").status, 404);
  EXPECT_EQ(serve.Stop(SIGINT), 0) << serve.log();
}

TEST_F(ServeCli, UsageErrorsAreClear) {
  const std::string models = (dir_ / "models").string();
  CommandRun r = RunHandrig("serve " + (dir_ / "nowhere").string());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("nowhere"), std::string::npos) << r.output;
  r = RunHandrig("serve " + models + " --model alice");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.output.find("--model needs --source"), std::string::npos) << r.output;
  r = RunHandrig("serve " + models + " --source " + (dir_ / "frames.log").string() + " --model nobody");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.output.find("no such model"), std::string::npos) << r.output;
  r = RunHandrig("serve " + models + " --listen 127.0.0.1:99999");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.output.find("not a port"), std::string::npos) << r.output;
  r = RunHandrig("serve " + models + " --listen 192.0.2.1:0");  // TEST-NET: not an address of this host
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.output.find("cannot listen"), std::string::npos) << r.output;
  r = RunHandrig("serve " + models + " --listen not-an-ip:80");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.output.find("not an IP address"), std::string::npos) << r.output;
  // A port already taken.
  BackgroundCommand first(HandrigCommand() + " serve " + models + " --listen 127.0.0.1:0", (dir_ / "serve-first.log").string());
  ASSERT_TRUE(first.WaitFor("serving", std::chrono::seconds(20))) << first.log();
  const uint16_t port = ServedPort(first.log());
  r = RunHandrig("serve " + models + " --listen 127.0.0.1:" + std::to_string(port));
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.output.find("cannot listen"), std::string::npos) << r.output;
  EXPECT_EQ(first.Stop(SIGTERM), 0);
}

}  // namespace
}  // namespace handrig
