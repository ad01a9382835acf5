// End to end: `handrig inspect MODEL.glb [--json]` on models written by the library.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "io/gltf/hand_model_glb.h"
#include "tests/cli_run.h"
#include "tests/gltf_test_model.h"

namespace handrig {
namespace {

using CommandResult = handrig::test::SplitRun;

class GltfInspect : public ::testing::Test {
 protected:
  void SetUp() override {
    // HANDRIG_BIN from the test environment, else the path CMake compiled in.
    const char* bin = std::getenv("HANDRIG_BIN");
    bin_ = bin ? bin : HANDRIG_BIN_PATH;
    ASSERT_TRUE(std::filesystem::exists(bin_)) << bin_;
    dir_ = std::filesystem::temp_directory_path() / ("handrig-inspect-" + std::to_string(getpid()));
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  CommandResult Handrig(const std::string& args) {
    return handrig::test::RunShellSplit("'" + bin_ + "' " + args, (dir_ / "stderr.txt").string());
  }

  std::string bin_;
  std::filesystem::path dir_;
};

TEST_F(GltfInspect, PrintsMeshSkeletonSizesAndLandmarks) {
  const io::HandModel model = test::MakeTestHand();
  const std::string path = (dir_ / "hand.glb").string();
  io::WriteHandModelGlb(path, model);
  const CommandResult run = Handrig("inspect '" + path + "'");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_NE(run.out.find(std::to_string(model.mesh.vertex_count()) + " vertices"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find(std::to_string(model.mesh.triangle_count()) + " triangles"), std::string::npos);
  EXPECT_NE(run.out.find("edgebreaker"), std::string::npos);
  for (auto name : kJointNames) EXPECT_NE(run.out.find(std::string(name)), std::string::npos) << name;
  // Middle finger tip in hand space, millimetres, and its bone length (22.09 mm).
  EXPECT_NE(run.out.find("middle-finger-tip"), std::string::npos);
  EXPECT_NE(run.out.find("-187.00"), std::string::npos);
  EXPECT_NE(run.out.find("22.09"), std::string::npos);
  EXPECT_NE(run.out.find("WEIGHTS_0"), std::string::npos);
  EXPECT_NE(run.out.find("synthetic-tubes.ply"), std::string::npos);
  EXPECT_NE(run.out.find("hand_length"), std::string::npos);
  EXPECT_NE(run.out.find("185.00"), std::string::npos);
}

TEST_F(GltfInspect, JsonOutputCarriesTheSameFacts) {
  const io::HandModel model = test::MakeTestHand({.layout = io::SkeletonLayout::WebXR});
  const std::string path = (dir_ / "hand.glb").string();
  const io::GlbWriteStats stats = io::WriteHandModelGlb(path, model);
  const CommandResult run = Handrig("inspect --json '" + path + "'");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const nlohmann::json j = nlohmann::json::parse(run.out);
  EXPECT_EQ(j["vertices"], model.mesh.vertex_count());
  EXPECT_EQ(j["triangles"], model.mesh.triangle_count());
  EXPECT_EQ(j["layout"], "webxr");
  EXPECT_EQ(j["file_bytes"], stats.file_bytes);
  EXPECT_EQ(j["draco"]["bytes"], stats.draco_bytes);
  ASSERT_EQ(j["joints"].size(), 25u);
  EXPECT_EQ(j["joints"][14]["name"], "middle-finger-tip");
  EXPECT_NEAR(j["joints"][14]["position_m"][2].get<double>(), -0.187, 1e-6);
  EXPECT_TRUE(j["joints"][14]["parent"].is_null());  // WebXR: siblings
  EXPECT_NEAR(j["joints"][14]["bone_length_m"].get<double>(), 0.02209, 1e-5);
  EXPECT_EQ(j["extras"], nlohmann::json::parse(model.extras_json));
  size_t raw = 0;
  for (const auto& a : j["attributes"]) raw += a["raw_bytes"].get<size_t>();
  EXPECT_EQ(j["raw_bytes"], raw);
  EXPECT_EQ(raw, stats.raw_bytes);
}

TEST_F(GltfInspect, BadFilesFailWithTheReason) {
  const std::string path = (dir_ / "broken.glb").string();
  std::ofstream(path) << "glTF but not really";
  const CommandResult run = Handrig("inspect '" + path + "'");
  EXPECT_NE(run.exit_code, 0);
  EXPECT_NE(run.err.find("broken.glb"), std::string::npos) << run.err;
  EXPECT_NE(run.err.find("glb"), std::string::npos) << run.err;
  EXPECT_TRUE(run.out.empty()) << run.out;
  const CommandResult missing = Handrig("inspect '" + (dir_ / "missing.glb").string() + "'");
  EXPECT_NE(missing.exit_code, 0);
  EXPECT_NE(missing.err.find("cannot open"), std::string::npos) << missing.err;
}

}  // namespace
}  // namespace handrig
