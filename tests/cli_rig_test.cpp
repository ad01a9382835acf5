// End-to-end: the handrig binary as a user runs it (exit codes, messages, files).
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <map>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>

#include <nlohmann/json.hpp>

#include "io/gltf/hand_model_glb.h"
#include "tests/cli_run.h"
#include "core/keypoints.h"
#include "io/report/report.h"

namespace fs = std::filesystem;

namespace {

using handrig::test::CommandRun;
CommandRun Handrig(const std::string& args) { return handrig::test::RunHandrig(args); }

class CliRig : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fs::temp_directory_path() / ("handrig-cli-rig-" + std::to_string(::getpid()));
    fs::create_directories(dir_);
    // One right hand, one left hand in centimetres, in random poses.
    ASSERT_EQ(Handrig("generate -o " + (dir_ / "right.ply").string() + " --truth " + (dir_ / "right.json").string() +
                      " --vertices 60000 --seed 4 --orientation random").code, 0);
    ASSERT_EQ(Handrig("generate -o " + (dir_ / "left.ply").string() + " --truth " + (dir_ / "left.json").string() +
                      " --vertices 60000 --seed 9 --hand left --units cm --orientation random").code, 0);
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }
  static fs::path dir_;
};
fs::path CliRig::dir_;

TEST_F(CliRig, WritesAReportMatchingTheTruth) {
  for (const char* hand : {"right", "left"}) {
    const fs::path report = dir_ / (std::string(hand) + "-report.json");
    const CommandRun r = Handrig("rig " + (dir_ / (std::string(hand) + ".ply")).string() + " --report " + report.string());
    ASSERT_EQ(r.code, 0) << r.output;
    const auto found = handrig::io::ReadReportJson(report.string());
    const auto truth = handrig::io::ReadReportJson((dir_ / (std::string(hand) + ".json")).string());
    EXPECT_EQ(found.landmarks.hand, truth.landmarks.hand);
    EXPECT_EQ(found.landmarks.units, truth.landmarks.units);
    EXPECT_EQ(found.frame, "input");
    EXPECT_NE(found.device, "cpu");
    const double mm = handrig::MillimetresPerUnit(truth.landmarks.units);
    for (int f = 0; f < handrig::kFingerCount; ++f) {
      EXPECT_LT(glm::length(found.landmarks.fingers[f].tip - truth.landmarks.fingers[f].tip) * mm, 2.0) << hand << f;
    }
    for (const char* stage : {"load", "align", "hand_norm", "finger_profiles", "joints"}) {
      EXPECT_TRUE(found.timings_ms.count(stage)) << stage;
    }
    const auto json = nlohmann::json::parse(std::ifstream(report));
    EXPECT_EQ(json["source"], std::string(hand) + ".ply");
    EXPECT_EQ(json["joint_sources"].size(), 25u);
    // An uncertainty per joint, larger where proportions placed it than at the surface.
    ASSERT_EQ(json["joint_uncertainty_mm"].size(), 25u);
    for (const auto& [name, u] : json["joint_uncertainty_mm"].items()) {
      EXPECT_GT(u.get<double>(), 0.0) << name;
      EXPECT_LT(u.get<double>(), 30.0) << name;
      if (json["joint_sources"][name] == "proportions") {
        EXPECT_GT(u.get<double>(), json["joint_uncertainty_mm"]["middle-finger-tip"].get<double>()) << name;
      }
    }
    // These hands' fingers are apart: the index, middle and ring MCPs come mostly from their webs
    // (the little's ring-little web counts less), and every finger MCP is surer than the phalanx
    // ratio alone would make it (1 mm + 17 % of the proximal phalanx).
    for (const char* finger : {"index", "middle", "ring", "pinky"}) {
      const std::string mcp = std::string(finger) + "-finger-phalanx-proximal", pip = std::string(finger) + "-finger-phalanx-intermediate";
      if (std::string(finger) != "pinky") {
        EXPECT_EQ(json["joint_sources"][mcp], "webs") << mcp;
      }
      const auto a = json["joints"][mcp].get<std::vector<double>>(), b = json["joints"][pip].get<std::vector<double>>();
      const double phalanx = std::hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]) * mm;
      EXPECT_LT(json["joint_uncertainty_mm"][mcp].get<double>(), 1.0 + 0.17 * phalanx) << mcp;
    }
  }
}

TEST_F(CliRig, DeviceCpuRunsTheCpuReferences) {
  const fs::path report = dir_ / "cpu-report.json";
  const CommandRun r = Handrig("--device cpu rig " + (dir_ / "right.ply").string() + " --report " + report.string());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_EQ(handrig::io::ReadReportJson(report.string()).device, "cpu");
}

TEST_F(CliRig, UnknownDeviceIsAClearError) {
  const CommandRun r = Handrig("--device no-such-gpu rig " + (dir_ / "right.ply").string() + " --report " +
                        (dir_ / "x.json").string());
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.output.find("no-such-gpu"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir_ / "x.json"));
}

TEST_F(CliRig, BadInputsFailCleanlyWithoutOutput) {
  // Random bytes, a truncated PLY, a header that lies, a sphere, two hands.
  std::mt19937 rng(1);
  {
    std::ofstream f(dir_ / "random.ply", std::ios::binary);
    for (int i = 0; i < 4096; ++i) f.put(static_cast<char>(rng()));
  }
  {
    std::ifstream in(dir_ / "right.ply", std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), {});
    std::ofstream(dir_ / "truncated.ply", std::ios::binary) << bytes.substr(0, bytes.size() / 2);
    const auto at = bytes.find("element vertex ");
    std::string lying = bytes;
    lying.replace(at, bytes.find('\n', at) - at, "element vertex 2147483648");
    std::ofstream(dir_ / "lying.ply", std::ios::binary) << lying;
  }
  ASSERT_EQ(Handrig("generate -o " + (dir_ / "sphere.ply").string() + " --shape sphere --vertices 30000").code, 0);
  ASSERT_EQ(Handrig("generate -o " + (dir_ / "two.ply").string() + " --shape two-hands --vertices 60000").code, 0);
  const std::pair<const char*, const char*> cases[] = {
      {"random.ply", "random"},  {"truncated.ply", "truncated"}, {"lying.ply", "2147483648"},
      {"sphere.ply", "not look like a hand"}, {"two.ply", "one hand"}, {"missing.ply", "missing.ply"}};
  for (const auto& [file, words] : cases) {
    const fs::path report = dir_ / (std::string(file) + ".json");
    const CommandRun r = Handrig("rig " + (dir_ / file).string() + " --report " + report.string());
    EXPECT_NE(r.code, 0) << file;
    EXPECT_NE(r.code, 139) << file << " crashed";
    EXPECT_NE(r.output.find(words), std::string::npos) << file << ": " << r.output;
    EXPECT_FALSE(fs::exists(report)) << file;
  }
  // No temporary files left in the output folder either.
  for (const auto& e : fs::directory_iterator(dir_)) {
    EXPECT_EQ(e.path().string().find(".tmp"), std::string::npos) << e.path();
  }
}

TEST_F(CliRig, UsageErrorsExitWithTwo) {
  EXPECT_EQ(Handrig("rig").code, 2);
  EXPECT_EQ(Handrig("rig " + (dir_ / "right.ply").string() + " --mode nonsense").code, 2);
  EXPECT_EQ(Handrig("rig " + (dir_ / "right.ply").string() + " --target-vertices 5000").code, 2) << "needs -o";
  EXPECT_EQ(Handrig("rig " + (dir_ / "right.ply").string() + " -o x.glb --skeleton flat").code, 2);
}

// The skin weights' shader pass and the CPU job give the same model through the CLI.
TEST_F(CliRig, WeightsOnTheGpuAndTheCpuAgree) {
  for (const char* where : {"gpu", "cpu"}) {
    const CommandRun r = Handrig("rig " + (dir_ / "right.ply").string() + " -o " + (dir_ / where).string() +
                                 ".glb --weights " + where);
    ASSERT_EQ(r.code, 0) << r.output;
  }
  const auto gpu = handrig::io::ReadHandModelGlb((dir_ / "gpu.glb").string());
  const auto cpu = handrig::io::ReadHandModelGlb((dir_ / "cpu.glb").string());
  ASSERT_EQ(gpu.mesh.positions, cpu.mesh.positions);
  ASSERT_EQ(gpu.mesh.weights.size(), cpu.mesh.weights.size());
  size_t differ = 0;
  for (size_t v = 0; v < gpu.mesh.vertex_count(); ++v) {
    std::map<int, double> a, b;
    for (int k = 0; k < 4; ++k) {
      a[gpu.mesh.joints[v * 4 + k]] += gpu.mesh.weights[v * 4 + k];
      b[cpu.mesh.joints[v * 4 + k]] += cpu.mesh.weights[v * 4 + k];
    }
    double l1 = 0;
    for (int j = 0; j < handrig::kJointCount; ++j) l1 += std::abs(a[j] - b[j]);
    differ += l1 > 2e-3;  // beyond the 12-bit quantisation of both
  }
  EXPECT_LE(differ, gpu.mesh.vertex_count() / 1000);
}

// The whole job: model (both files), report and figures from one run, and the model reads back
// with the landmarks in its extras.
TEST_F(CliRig, WritesTheModelThePlaybackCopyAndTheFigures) {
  const fs::path model = dir_ / "left.glb", report = dir_ / "left-model-report.json", figures = dir_ / "figures";
  const CommandRun r = Handrig("rig " + (dir_ / "left.ply").string() + " -o " + model.string() + " --report " +
                               report.string() + " --figures " + figures.string() + " --target-vertices 20000");
  ASSERT_EQ(r.code, 0) << r.output;
  ASSERT_TRUE(fs::exists(model));
  ASSERT_TRUE(fs::exists(dir_ / "left.playback.glb"));
  for (const char* png : {"figure1_hand_boundary.png", "figure2_finger_boundaries.png", "figure4_tips_and_roots.png", "figure5_joints.png"}) {
    EXPECT_GT(fs::file_size(figures / png), 10000u) << png;
  }
  const auto json = nlohmann::json::parse(std::ifstream(report));
  for (const char* stage :
       {"rig", "rig_weights", "encode_model", "encode_full", "rig_simplify", "encode_playback", "write_model", "figures"}) {
    EXPECT_TRUE(json["timings_ms"].contains(stage)) << stage;
  }
  // Peak resident memory per stage (Linux tells it through /proc/self/status).
  ASSERT_TRUE(json.contains("peak_rss_mb")) << json.dump();
  for (const char* stage : {"start", "landmarks", "rig", "figures", "encode"}) {
    ASSERT_TRUE(json["peak_rss_mb"].contains(stage)) << stage;
    EXPECT_GT(json["peak_rss_mb"][stage].get<double>(), 1.0) << stage;
    EXPECT_LT(json["peak_rss_mb"][stage].get<double>(), 8192.0) << stage;
  }
  const CommandRun inspect = Handrig("inspect " + model.string() + " --json");
  ASSERT_EQ(inspect.code, 0) << inspect.output;
  const auto info = nlohmann::json::parse(inspect.output.substr(inspect.output.find('{')));
  EXPECT_EQ(info["vertices"], json["mesh"]["vertices"]) << "the full-resolution scan is the model";
  EXPECT_EQ(info["extras"]["hand"], "left");
  EXPECT_EQ(info["extras"]["source"], "left.ply");
  EXPECT_EQ(info["extras"]["units"], "cm");
  const CommandRun playback = Handrig("inspect " + (dir_ / "left.playback.glb").string() + " --json");
  ASSERT_EQ(playback.code, 0) << playback.output;
  const auto pinfo = nlohmann::json::parse(playback.output.substr(playback.output.find('{')));
  EXPECT_NEAR(pinfo["vertices"].get<double>(), 20000, 2000);
  EXPECT_EQ(pinfo["layout"], "nested");
}

TEST_F(CliRig, CompressionNoneWritesPlainBuffersForTheModelAndThePlaybackCopy) {
  const fs::path draco = dir_ / "right-draco.glb", none = dir_ / "right-none.glb";
  CommandRun r = Handrig("rig " + (dir_ / "right.ply").string() + " -o " + draco.string() + " --target-vertices 15000");
  ASSERT_EQ(r.code, 0) << r.output;
  r = Handrig("rig " + (dir_ / "right.ply").string() + " -o " + none.string() + " --target-vertices 15000 --compression none");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("plain glTF buffers (no Draco)"), std::string::npos) << r.output;
  for (const fs::path& file : {none, dir_ / "right-none.playback.glb"}) {
    const CommandRun inspect = Handrig("inspect " + file.string() + " --json");
    ASSERT_EQ(inspect.code, 0) << inspect.output;
    const auto info = nlohmann::json::parse(inspect.output.substr(inspect.output.find('{')));
    EXPECT_TRUE(info["draco"].is_null()) << file << ": " << info["draco"];
  }
  // The same rig, only coded differently: same vertices (Draco's within its bound), skeleton, extras.
  const auto a = handrig::io::ReadHandModelGlb(draco.string()), b = handrig::io::ReadHandModelGlb(none.string());
  ASSERT_EQ(a.mesh.vertex_count(), b.mesh.vertex_count());
  const auto ea = nlohmann::json::parse(a.extras_json), eb = nlohmann::json::parse(b.extras_json);
  for (const char* key : {"source", "hand", "units", "joints", "fingers", "measurements_mm"}) EXPECT_EQ(ea[key], eb[key]) << key;
  for (size_t j = 0; j < a.joints.size(); ++j) {
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(a.joints[j].translation[k], b.joints[j].translation[k], 1e-6);
  }
  const auto pa = handrig::io::ReadHandModelGlb((dir_ / "right-draco.playback.glb").string());
  const auto pb = handrig::io::ReadHandModelGlb((dir_ / "right-none.playback.glb").string());
  EXPECT_EQ(pa.mesh.vertex_count(), pb.mesh.vertex_count());
  EXPECT_GT(fs::file_size(none), 3 * fs::file_size(draco));
  // Without -o there is nothing to compress.
  EXPECT_EQ(Handrig("rig " + (dir_ / "right.ply").string() + " --compression none").code, 2);
  EXPECT_EQ(Handrig("rig " + (dir_ / "right.ply").string() + " -o " + none.string() + " --compression zip").code, 2);
}

// --keypoints: the report and the model's extras also carry the joints in another convention's
// order; an unknown convention is a usage error that writes nothing.
TEST_F(CliRig, KeypointsGoIntoTheReportAndTheModelsExtras) {
  const fs::path report = dir_ / "kp21.json", model = dir_ / "kp21.glb";
  const CommandRun r = Handrig("rig " + (dir_ / "right.ply").string() + " --report " + report.string() + " -o " +
                               model.string() + " --compression none --keypoints 21");
  ASSERT_EQ(r.code, 0) << r.output;
  const auto j = nlohmann::json::parse(std::ifstream(report));
  ASSERT_EQ(j["keypoints"]["convention"], "21");
  ASSERT_EQ(j["keypoints"]["points"].size(), 21u);
  EXPECT_EQ(j["keypoints"]["names"][9], "MIDDLE_FINGER_MCP");
  EXPECT_EQ(j["keypoints"]["points"][9], j["joints"]["middle-finger-phalanx-proximal"]);
  EXPECT_EQ(j["keypoints"]["points"][20], j["joints"]["pinky-finger-tip"]);
  EXPECT_EQ(handrig::io::ReadReportJson(report.string()).keypoints, handrig::KeypointConvention::Keypoints21);
  const auto extras = nlohmann::json::parse(handrig::io::ReadHandModelGlb(model.string()).extras_json);
  EXPECT_EQ(extras["keypoints"], j["keypoints"]);

  const fs::path openxr = dir_ / "kp-openxr.json";
  ASSERT_EQ(Handrig("rig " + (dir_ / "right.ply").string() + " --report " + openxr.string() + " --keypoints openxr").code, 0);
  const auto o = nlohmann::json::parse(std::ifstream(openxr));
  ASSERT_EQ(o["keypoints"]["points"].size(), 26u);
  EXPECT_EQ(o["keypoints"]["names"][0], "XR_HAND_JOINT_PALM_EXT");
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(o["keypoints"]["points"][0][k].get<double>(),
                0.5 * (o["joints"]["middle-finger-metacarpal"][k].get<double>() +
                       o["joints"]["middle-finger-phalanx-proximal"][k].get<double>()), 1e-9);
  }

  for (const char* bad : {"26", "mediapipe", "''", "OPENXR"}) {
    const fs::path none = dir_ / "kp-bad.json";
    const CommandRun b = Handrig("rig " + (dir_ / "right.ply").string() + " --report " + none.string() + " --keypoints " + bad);
    EXPECT_EQ(b.code, 2) << bad << ": " << b.output;
    EXPECT_NE(b.output.find("--keypoints"), std::string::npos) << b.output;
    EXPECT_NE(b.output.find("openxr"), std::string::npos) << "names the choices: " << b.output;
    EXPECT_FALSE(fs::exists(none)) << bad;
  }
}

}  // namespace
