// Client acceptance: models handrig writes, checked by the tools its users run (tests/web):
// the Khronos glTF-Validator, Google's draco3d decoder (node), and three.js (GLTFLoader +
// DRACOLoader in headless Chromium, posed the way XRHandMeshModel poses WebXR hands).
// Installed by tools/setup.sh --with-web; without it each test is skipped saying so.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <unistd.h>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <nlohmann/json.hpp>

#include "io/gltf/hand_model_glb.h"
#include "io/gltf/skeleton.h"
#include "io/gltf/skin_slots.h"
#include "io/gltf/skin_weights.h"
#include "tests/cli_run.h"
#include "tests/gltf_test_model.h"

namespace handrig {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

using Output = handrig::test::SplitRun;

class GltfWeb : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(fs::temp_directory_path() / ("handrig-web-" + std::to_string(getpid())));
    fs::create_directories(*dir_);
    for (const auto layout : {io::SkeletonLayout::Nested, io::SkeletonLayout::WebXR}) {
      const std::string name = layout == io::SkeletonLayout::Nested ? "nested" : "webxr";
      const io::HandModel model = test::MakeTestHand({.layout = layout, .name = "hand-" + name});
      io::WriteHandModelGlb((*dir_ / (name + ".glb")).string(), model);
      io::DracoOptions plain;
      plain.compress = false;
      io::WriteHandModelGlb((*dir_ / (name + "-plain.glb")).string(), model, plain);
    }
    // A model above the part size (5M-vertex scans): one mesh of three Draco primitives.
    {
      const io::HandModel model = test::MakeTestHand({.rings_per_bone = 10, .name = "hand-parts"});
      io::DracoOptions parts;
      parts.max_part_vertices = model.mesh.vertex_count() / 3 + 1;
      io::WriteHandModelGlb((*dir_ / "parts.glb").string(), model, parts);
    }
    // And what users get: `handrig rig -o` on a generated scan, both layouts, with the playback copy.
    const std::string scan = (*dir_ / "scan.ply").string();
    const std::string bin = std::string("HANDRIG_PIPELINE_CACHE=") + HANDRIG_TEST_PIPELINE_CACHE + " " + HANDRIG_BIN_PATH;
    ASSERT_EQ(std::system((bin + " -q generate -o " + scan + " --vertices 60000 --seed 3").c_str()), 0);
    for (const std::string layout : {"nested", "webxr"}) {
      const std::string model = (*dir_ / ("rig-" + layout + ".glb")).string();
      ASSERT_EQ(std::system((bin + " -q rig " + scan + " -o " + model + " --skeleton " + layout +
                             " --target-vertices 15000").c_str()),
                0);
    }
    // A take of the rigged model: `handrig sim` -> `handrig play --record`.
    const std::string model = (*dir_ / "rig-nested.glb").string(), log = (*dir_ / "take.log").string();
    ASSERT_EQ(std::system((bin + " -q sim --model " + model + " --to " + log + " --duration 1 --motion flex").c_str()), 0);
    ASSERT_EQ(std::system((bin + " -q play --model " + model + " --source " + log + " --record " +
                           (*dir_ / "rig-take.glb").string()).c_str()),
              0);
    // Without Draco (importers that lack it): `rig --compression none`, `play --record
    // --compression none`, and the Draco take converted by `handrig convert`.
    ASSERT_EQ(std::system((bin + " -q rig " + scan + " -o " + (*dir_ / "rig-none.glb").string() +
                           " --target-vertices 15000 --compression none").c_str()),
              0);
    ASSERT_EQ(std::system((bin + " -q play --model " + model + " --source " + log + " --record " +
                           (*dir_ / "rig-take-none.glb").string() + " --compression none").c_str()),
              0);
    ASSERT_EQ(std::system((bin + " -q convert " + (*dir_ / "rig-take.glb").string() + " -o " +
                           (*dir_ / "rig-take-converted.glb").string() + " --compression none").c_str()),
              0);
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
  }
  void SetUp() override {
    const fs::path web = HANDRIG_WEB_DIR;
    for (const char* package : {"gltf-validator", "three", "draco3d", "playwright-core"}) {
      if (!fs::exists(web / "node_modules" / package)) {
        GTEST_SKIP() << "tests/web/node_modules/" << package << " is missing: run tools/setup.sh --with-web";
      }
    }
    if (std::string(HANDRIG_NODE).empty() || !fs::exists(HANDRIG_NODE))
      GTEST_SKIP() << "node not found at configure time";
  }

  static Output Node(const std::string& script, const std::string& args) {
    const fs::path err_path = *dir_ / "stderr.txt";
    std::string command = "'";
    command += HANDRIG_NODE;
    command += "' '";
    command += (fs::path(HANDRIG_WEB_DIR) / script).string();
    command += "' ";
    command += args;
    return handrig::test::RunShellSplit(command, err_path.string());
  }
  // Shell-quoted path (built by appending: GCC 12 warns falsely on "literal" + std::string).
  static std::string Quote(const std::string& path) {
    std::string quoted(1, '\'');
    quoted += path;
    quoted += '\'';
    return quoted;
  }
  static std::string Model(const std::string& file) { return Quote((*dir_ / file).string()); }

  static fs::path* dir_;
};
fs::path* GltfWeb::dir_ = nullptr;

TEST_F(GltfWeb, KhronosValidatorReportsNoErrors) {
  const Output run = Node("validate.mjs", Model("nested.glb") + " " + Model("webxr.glb") + " " +
                                              Model("nested-plain.glb") + " " + Model("webxr-plain.glb") + " " +
                                              Model("rig-nested.glb") + " " + Model("rig-webxr.glb") + " " +
                                              Model("rig-nested.playback.glb") + " " + Model("rig-webxr.playback.glb") +
                                              " " + Model("rig-take.glb") + " " + Model("parts.glb") + " " +
                                              Model("rig-none.glb") + " " + Model("rig-none.playback.glb") + " " +
                                              Model("rig-take-none.glb") + " " + Model("rig-take-converted.glb"));
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const json reports = json::parse(run.out);
  ASSERT_EQ(reports.size(), 14u);
  for (const json& r : reports) {
    EXPECT_EQ(r["errors"], 0) << r.dump(1);
    std::string codes;
    for (const json& m : r["messages"]) {
      codes += ' ';
      codes += m["code"].get<std::string>();
    }
    std::printf("%s: %d errors, %d warnings, %d infos:%s\n", fs::path(r["file"].get<std::string>()).filename().c_str(),
                r["errors"].get<int>(), r["warnings"].get<int>(), r["infos"].get<int>(), codes.c_str());
    // The plain files let the validator check the data itself (weights, joints, bind matrices, bounds).
    for (const json& m : r["messages"]) EXPECT_NE(m["code"].get<std::string>().rfind("ACCESSOR_", 0), 0u) << m.dump();
  }
}

TEST_F(GltfWeb, GoogleDracoDecoderStaysWithinTheBounds) {
  for (const auto layout : {io::SkeletonLayout::Nested, io::SkeletonLayout::WebXR}) {
    const std::string name = layout == io::SkeletonLayout::Nested ? "nested" : "webxr";
    SCOPED_TRACE(name);
    const io::HandModel model = test::MakeTestHand({.layout = layout, .name = "hand-" + name});
    const fs::path out = *dir_ / (name + "-draco3d.bin");
    const Output run = Node("draco_decode.mjs", Model(name + ".glb") + ' ' + Quote(out.string()));
    ASSERT_EQ(run.exit_code, 0) << run.err;
    const json summary = json::parse(run.out);
    const size_t points = summary["points"], faces = summary["faces"];
    ASSERT_EQ(points, model.mesh.vertex_count());
    ASSERT_EQ(faces, model.mesh.triangle_count());
    std::ifstream file(out, std::ios::binary);
    std::vector<float> positions(points * 3), weights(points * 4);
    std::vector<uint32_t> joints(points * 4), indices(faces * 3);
    file.read(reinterpret_cast<char*>(positions.data()), positions.size() * 4);
    file.read(reinterpret_cast<char*>(weights.data()), weights.size() * 4);
    file.read(reinterpret_cast<char*>(joints.data()), joints.size() * 4);
    file.read(reinterpret_cast<char*>(indices.data()), indices.size() * 4);
    ASSERT_TRUE(file) << "short output from draco_decode.mjs";

    double max_error = 0;
    const auto match = test::MatchVertices(model.mesh.positions, positions, 2e-4, &max_error);
    ASSERT_EQ(match.size(), points) << "draco3d's vertices do not pair up with the originals";
    EXPECT_LT(max_error, 5e-5) << "largest position error, draco3d vs uncompressed";
    std::printf("%s: draco3d max position error %.2f um, max |weight sum - 1| %.2e\n", name.c_str(), max_error * 1e6,
                summary["max_weight_sum_error"].get<double>());
    EXPECT_LT(summary["max_weight_sum_error"].get<double>(), 1e-3);
    std::vector<uint16_t> j = model.mesh.joints;
    std::vector<float> w = model.mesh.weights;
    io::CanonicalizeSkinWeights(
        j, w, model.mesh.vertex_count(), kJointCount,
        io::PreferredSkinSlots(model.mesh.joints, model.mesh.weights, model.mesh.vertex_count(), kJointCount));
    for (size_t v = 0; v < points; ++v) {
      for (int k = 0; k < 4; ++k) {
        if (w[match[v] * 4 + k] > 0) {
          ASSERT_EQ(joints[v * 4 + k], j[match[v] * 4 + k]) << "vertex " << v;
        }
      }
    }
    // Google's decoder and handrig's reader decode the same thing, in the same order.
    const io::HandModel ours = io::ReadHandModelGlb((*dir_ / (name + ".glb")).string());
    EXPECT_EQ(ours.mesh.positions, positions);
    EXPECT_EQ(ours.mesh.weights, weights);
    EXPECT_EQ(std::vector<uint32_t>(ours.mesh.indices.begin(), ours.mesh.indices.end()), indices);
  }
}

// Hand-space pose of every joint: the bind pose moved by a whole-hand rigid motion, with the
// index finger flexed 50 degrees at its MCP (index-finger-phalanx-proximal) joint.
glm::dmat4 HandMotion() {
  return glm::rotate(glm::translate(glm::dmat4(1.0), glm::dvec3(0.05, 0.02, -0.03)), glm::radians(20.0),
                     glm::dvec3(0, 1, 0));
}

std::vector<glm::dmat4> PosedHand(const io::HandModel& model) {
  const auto bind = io::HandSpaceJointMatrices(model.joints);
  const glm::dmat4 hand = HandMotion();
  const int mcp = JointIndex(Joint::IndexPhalanxProximal);
  const glm::dvec3 pivot(bind[mcp][3]);
  const glm::dvec3 axis = glm::normalize(glm::dvec3(bind[mcp][0]));  // the joint's x axis: flexion
  const glm::dmat4 flex = glm::translate(glm::dmat4(1.0), pivot) *
                          glm::rotate(glm::dmat4(1.0), glm::radians(50.0), axis) *
                          glm::translate(glm::dmat4(1.0), -pivot);
  std::vector<glm::dmat4> posed(bind.size());
  for (int j = 0; j < kJointCount; ++j) {
    const bool flexed = j >= mcp && j <= JointIndex(Joint::IndexTip);
    posed[j] = hand * (flexed ? flex : glm::dmat4(1.0)) * bind[j];
  }
  return posed;
}

// Linear blend skinning as glTF defines it: sum of weight * jointWorld * inverseBind * vertex,
// with the weights divided by their sum as three.js's GLTFLoader does (normalizeSkinWeights).
glm::dvec3 Skin(const io::HandModel& model, const std::vector<glm::dmat4>& posed, size_t v) {
  const glm::dvec4 p(model.mesh.positions[v * 3], model.mesh.positions[v * 3 + 1], model.mesh.positions[v * 3 + 2],
                     1.0);
  const float* weights = &model.mesh.weights[v * 4];
  const double sum = double(weights[0]) + weights[1] + weights[2] + weights[3];
  glm::dvec3 out(0.0);
  for (int k = 0; k < 4; ++k) {
    const double w = weights[k] / sum;
    if (w == 0) continue;
    const int j = model.mesh.joints[v * 4 + k];
    glm::dmat4 ibm;
    for (int c = 0; c < 4; ++c) {
      for (int r = 0; r < 4; ++r) ibm[c][r] = model.joints[j].inverse_bind[c * 4 + r];
    }
    out += w * glm::dvec3(posed[j] * ibm * p);
  }
  return out;
}

TEST_F(GltfWeb, ThreeJsLoadsSkinnedHandsAndPosesThemLikeXRHandMeshModel) {
  if (!fs::exists("/usr/bin/chromium") && !std::getenv("HANDRIG_CHROMIUM")) {
    GTEST_SKIP() << "/usr/bin/chromium is missing: run tools/setup.sh --with-web";
  }
  json checks = json::array();
  std::map<std::string, io::HandModel> decoded;
  std::map<std::string, std::vector<size_t>> probes;
  const std::vector<std::string> names = {"webxr",    "nested", "rig-webxr",     "rig-nested",         "rig-webxr.playback",
                                          "rig-take", "parts",  "rig-none",      "rig-take-none",      "rig-take-converted"};
  for (const std::string& name : names) {
    const io::HandModel model = io::ReadHandModelGlb((*dir_ / (name + ".glb")).string());
    const std::vector<glm::dmat4> posed = PosedHand(model);
    json poses = json::object();
    for (int j = 0; j < kJointCount; ++j) {
      // WebXR layout: bone local = hand-space pose (XRHandMeshModel copies it as is).
      // Nested: relative to the parent joint's pose.
      const int parent = model.joints[j].parent;
      const glm::dmat4 local = parent < 0 ? posed[j] : glm::inverse(posed[parent]) * posed[j];
      std::array<float, 3> t;
      std::array<float, 4> r;
      io::DecomposeRigid(local, t, r, "pose");
      poses[model.joints[j].name] = {{"position", t}, {"quaternion", r}};
    }
    std::vector<size_t>& vertices = probes[name];
    for (size_t v = 0; v < model.mesh.vertex_count(); v += model.mesh.vertex_count() / 40) vertices.push_back(v);
    // And the vertex most bound to the index finger's distal phalanx (it moves the most).
    size_t best = 0;
    float best_weight = 0;
    for (size_t v = 0; v < model.mesh.vertex_count(); ++v) {
      for (int k = 0; k < 4; ++k) {
        if (model.mesh.joints[v * 4 + k] == JointIndex(Joint::IndexPhalanxDistal) &&
            model.mesh.weights[v * 4 + k] > best_weight) {
          best_weight = model.mesh.weights[v * 4 + k];
          best = v;
        }
      }
    }
    vertices.push_back(best);
    json names = json::array();
    for (auto n : kJointNames) names.push_back(std::string(n));
    checks.push_back({{"model", name + ".glb"}, {"joints", names}, {"poses", poses}, {"vertices", vertices}});
    decoded[name] = model;
  }
  const fs::path checks_file = *dir_ / "three-checks.json";
  std::ofstream(checks_file) << checks.dump();
  const Output run = Node("three_check.mjs", Quote(dir_->string()) + ' ' + Quote(checks_file.string()));
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const json results = json::parse(run.out);
  ASSERT_EQ(results.size(), names.size() + 1) << run.out;
  std::printf("three.js in Chromium %s\n", results.back()["browser"].dump().c_str());

  for (size_t i = 0; i < names.size(); ++i) {
    const json& r = results[i];
    const std::string& name = names[i];
    const bool webxr = name.find("webxr") != std::string::npos;
    SCOPED_TRACE(name);
    const io::HandModel& model = decoded[name];
    ASSERT_TRUE(r["skinnedMesh"].get<bool>()) << r.dump();
    EXPECT_EQ(r["skinnedMeshes"], name == "parts" ? 3 : 1) << "one SkinnedMesh per primitive";
    EXPECT_TRUE(r["sharedSkeleton"].get<bool>()) << "every part bound to the one skeleton";
    EXPECT_EQ(r["sceneChildren"], 1);
    EXPECT_EQ(r["vertexCount"], model.mesh.vertex_count());
    ASSERT_EQ(r["skeletonBones"].size(), 25u);
    for (int j = 0; j < kJointCount; ++j) {
      EXPECT_EQ(r["skeletonBones"][j], std::string(kJointNames[j]));
      EXPECT_EQ(r["boneTypes"][j], "Bone");
      EXPECT_TRUE(r["boneIsSkeletonBone"][j].get<bool>());
      const std::string parent = r["boneParents"][j];
      if (webxr) {
        EXPECT_EQ(parent, r["objectName"].get<std::string>()) << "WebXR bones are siblings under scene.children[0]";
      } else if (j > 0) {
        EXPECT_EQ(parent, std::string(kJointNames[kJointParents[j]]));
      }
    }
    EXPECT_TRUE(r["missingBones"].empty());
    if (name.rfind("rig-take", 0) == 0) {
      // The recorded take: one clip of about the simulated second, animating the hand's bones.
      ASSERT_EQ(r["animations"].size(), 1u) << r["animations"].dump();
      EXPECT_GT(r["animations"][0]["duration"].get<double>(), 0.8);
      EXPECT_GE(r["animations"][0]["targets"].size(), 20u) << r["animations"].dump();
    } else {
      EXPECT_TRUE(r["animations"].empty());
    }
    for (int k = 0; k < 16; ++k) EXPECT_EQ(r["objectMatrixWorld"][k].get<double>(), k % 5 == 0 ? 1.0 : 0.0);

    const std::vector<glm::dmat4> posed = PosedHand(model);
    const std::vector<size_t>& vertices = probes[name];
    double worst_bind = 0, worst_posed = 0, flexion_motion = 0;
    for (size_t k = 0; k < vertices.size(); ++k) {
      const size_t v = vertices[k];
      const glm::dvec3 ours(model.mesh.positions[v * 3], model.mesh.positions[v * 3 + 1],
                            model.mesh.positions[v * 3 + 2]);
      const glm::dvec3 geometry(r["bindGeometry"][k][0], r["bindGeometry"][k][1], r["bindGeometry"][k][2]);
      ASSERT_LT(glm::distance(ours, geometry), 1e-7) << "three.js decodes vertex " << v << " elsewhere";
      const glm::dvec3 bind(r["bind"][k][0], r["bind"][k][1], r["bind"][k][2]);
      worst_bind = std::max(worst_bind, glm::distance(bind, ours));
      const glm::dvec3 three(r["posed"][k][0], r["posed"][k][1], r["posed"][k][2]);
      worst_posed = std::max(worst_posed, glm::distance(three, Skin(model, posed, v)));
      // The last probe: how far the flexion took it from where the whole-hand motion alone would.
      if (k + 1 == vertices.size())
        flexion_motion = glm::distance(three, glm::dvec3(HandMotion() * glm::dvec4(ours, 1.0)));
    }
    std::printf("%s: bind pose off by %.2e m, posed off by %.2e m, flexion moved the index-distal vertex %.1f mm\n",
                name.c_str(), worst_bind, worst_posed, flexion_motion * 1e3);
    EXPECT_LT(worst_bind, 1e-5) << "the bind pose reproduces the mesh";
    EXPECT_LT(worst_posed, 1e-5) << "three.js skins as glTF defines";
    EXPECT_GT(flexion_motion, 0.02) << "the flexed finger really moved";
  }
}

}  // namespace
}  // namespace handrig
