// Acceptance in Blender (Debian's blender 3.4, headless; tools/setup.sh --with-blender): the
// uncompressed model from `handrig rig --compression none` imports with the 25 WebXR bones and
// skin, its take imports as an action, and the same take as BVH (`handrig convert`) imports
// with every joint within 0.1 mm of the glTF take's at the same frames. The same model
// Draco-compressed (the writer's defaults, as `handrig rig -o` writes it) imports through our
// libextern_draco.so (tools/blender_draco, BLENDER_EXTERN_DRACO_LIBRARY_PATH) with the same
// bones, skin and vertices, positions within the Draco quantisation bound. Skips, saying why,
// where Blender is not installed (fails instead under HANDRIG_REQUIRE_BLENDER=1). The rendered
// frame lands in build/test-artifacts/.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include <unistd.h>

#include <glm/gtc/quaternion.hpp>
#include <nlohmann/json.hpp>

#include "compute/hand_kinematics.h"
#include "compute/play/model_pose.h"
#include "io/gltf/hand_model_glb.h"
#include "io/gltf/take_glb.h"
#include "tests/cli_run.h"

namespace fs = std::filesystem;

namespace handrig {
namespace {

using nlohmann::json;

std::string Blender() {
  if (const char* b = std::getenv("HANDRIG_BLENDER"); b && *b) return b;
  const test::CommandRun r = test::RunShell("command -v blender");
  return r.code == 0 ? r.output.substr(0, r.output.find('\n')) : std::string();
}

// Joint positions (metres, glTF frame) down the model's parents for node-local transforms.
json Positions(const io::HandModel& model, const float* t, const float* r) {
  std::array<glm::dmat4, kJointCount> world;
  json out = json::object();
  for (int j = 0; j < kJointCount; ++j) {
    glm::dmat4 local = glm::mat4_cast(glm::normalize(glm::dquat(r[4 * j + 3], r[4 * j], r[4 * j + 1], r[4 * j + 2])));
    local[3] = glm::dvec4(t[3 * j], t[3 * j + 1], t[3 * j + 2], 1.0);
    world[j] = model.joints[j].parent < 0 ? local : world[model.joints[j].parent] * local;
    out[std::string(kJointNames[j])] = {world[j][3].x, world[j][3].y, world[j][3].z};
  }
  return out;
}

// A grasp: every finger closing to 70 % of its flexion range over the take while the hand
// turns and moves, solved through the model's own skeleton (rigid bones) as play does.
io::Take Grasp(const io::HandModel& model, int keys) {
  const HandSkeleton skeleton = SkeletonFromModel(model);
  io::Take take;
  take.name = "grasp";
  for (int k = 0; k < keys; ++k) {
    const double s = double(k) / (keys - 1);
    HandAngles angles{};
    for (int j = 1; j < kJointCount; ++j) {
      const JointLimits& l = HandJointLimits()[j];
      angles[j].flexion_deg = 0.7 * s * l.flexion_max_deg;
      angles[j].abduction_deg = 0.3 * s * l.abduction_min_deg;
    }
    std::array<glm::dquat, kJointCount> local;
    AnglesToLocalRotations(ClampToLimits(angles), skeleton.hand, local);
    std::array<RigidTransform, kJointCount> joints;
    ForwardKinematicsJob{.skeleton = &skeleton, .root = {}, .local_rotations = local, .joints = joints}.Run();
    RigidTransform root;
    root.translation = {20.0 * s, -10.0 * s, 30.0 * s};
    root.rotation = glm::angleAxis(0.6 * s, glm::normalize(glm::dvec3(1, 2, 0.5)));
    const size_t t = take.translations.size(), r = take.rotations.size();
    take.translations.resize(t + 3 * kJointCount);
    take.rotations.resize(r + 4 * kJointCount);
    NodeLocalTransforms(model, root, joints, std::span(take.translations).subspan(t), std::span(take.rotations).subspan(r));
    take.times.push_back(float(k) / 24.0f);
  }
  return take;
}

TEST(Blender, ImportsTheModelItsTakeAndTheBvhTake) {
  const std::string blender = Blender();
  if (blender.empty()) {
    const char* require = std::getenv("HANDRIG_REQUIRE_BLENDER");
    if (require && std::string(require) == "1") FAIL() << "blender is not installed and HANDRIG_REQUIRE_BLENDER=1";
    GTEST_SKIP() << "blender is not installed (tools/setup.sh --with-blender installs Debian's; HANDRIG_BLENDER names another)";
  }
  const fs::path dir = fs::temp_directory_path() / ("handrig-blender-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path artifacts = fs::path(HANDRIG_BUILD_DIR) / "test-artifacts";
  fs::create_directories(artifacts);
  const fs::path scan = dir / "hand.ply", model_path = dir / "hand.glb", draco_path = dir / "hand-draco.glb", take_path = dir / "take.glb",
                 bvh_path = dir / "take.bvh", expected_path = dir / "expected.json", out_path = dir / "blender.json",
                 render = artifacts / "blender-take.png";
  fs::remove(render);
  test::CommandRun r = test::RunHandrig("generate -o " + scan.string() + " --vertices 20000 --seed 3");
  ASSERT_EQ(r.code, 0) << r.output;
  r = test::RunHandrig("rig " + scan.string() + " -o " + model_path.string() + " --compression none");
  ASSERT_EQ(r.code, 0) << r.output;
  const io::HandModel model = io::ReadHandModelGlb(model_path.string());
  // The Draco model from the same writer and defaults `rig -o` uses (no second rig run).
  const io::GlbWriteStats draco_stats = io::WriteHandModelGlb(draco_path.string(), model);
  ASSERT_GT(draco_stats.draco_bytes, 0u);
  // Built with the test (tests/CMakeLists.txt): missing means a broken build, never a skip.
  ASSERT_TRUE(fs::is_regular_file(HANDRIG_EXTERN_DRACO)) << HANDRIG_EXTERN_DRACO << " is missing (target handrig_blender_draco)";
  const io::Take take = Grasp(model, 25);
  io::WriteTakeGlb(take_path.string(), model, take, {.compress = false});
  r = test::RunHandrig("convert " + take_path.string() + " -o " + bvh_path.string());
  ASSERT_EQ(r.code, 0) << r.output;

  json expected;
  std::array<float, 3 * kJointCount> rest_t;
  std::array<float, 4 * kJointCount> rest_r;
  for (int j = 0; j < kJointCount; ++j) {
    std::copy(model.joints[j].translation.begin(), model.joints[j].translation.end(), rest_t.begin() + 3 * j);
    std::copy(model.joints[j].rotation.begin(), model.joints[j].rotation.end(), rest_r.begin() + 4 * j);
  }
  expected["rest"] = Positions(model, rest_t.data(), rest_r.data());
  for (size_t k = 0; k < take.key_count(); k += 3) {
    expected["keys"].push_back({{"frame", k},
                                {"time", take.times[k]},
                                {"joints", Positions(model, &take.translations[k * 3 * kJointCount],
                                                     &take.rotations[k * 4 * kJointCount])}});
  }
  std::ofstream(expected_path) << expected.dump();

  r = test::RunShell("BLENDER_EXTERN_DRACO_LIBRARY_PATH=" + std::string(HANDRIG_EXTERN_DRACO) + " " + blender +
                     " -b --factory-startup --python " + std::string(HANDRIG_SOURCE_DIR) + "/tests/blender/acceptance.py -- " +
                     model_path.string() + " " + draco_path.string() + " " + take_path.string() + " " +
                     bvh_path.string() + " " + expected_path.string() + " " + out_path.string() + " " + render.string());
  ASSERT_EQ(r.code, 0) << r.output;
  // The add-on reports a Draco primitive it could not decode and imports it empty: say so first.
  for (const char* refusal : {"Draco mesh compression is not available", "Draco Decoder: Unable", "Draco Decoder: Could not"}) {
    ASSERT_EQ(r.output.find(refusal), std::string::npos) << "Blender did not decode the Draco model with " << HANDRIG_EXTERN_DRACO
                                                         << ":\n" << r.output;
  }
  ASSERT_TRUE(fs::exists(out_path)) << r.output;
  const json b = json::parse(std::ifstream(out_path));
  SCOPED_TRACE(b.dump(1));

  // The armature: the 25 WebXR bones in the nested hierarchy, heads on the model's joints.
  ASSERT_EQ(b["bones"].size(), size_t(kJointCount));
  for (int j = 0; j < kJointCount; ++j) {
    const std::string name(kJointNames[j]);
    EXPECT_EQ(b["bone_parents"][name], j == 0 ? json(nullptr) : json(std::string(kJointNames[kJointParents[j]]))) << name;
  }
  EXPECT_LT(b["rest_error_mm"].get<double>(), 0.01);
  // The skinned mesh: every vertex, a vertex group per joint, and the extras as scene properties.
  EXPECT_EQ(b["vertices"].get<size_t>(), model.mesh.vertex_count());
  EXPECT_EQ(b["vertex_groups"].size(), size_t(kJointCount));
  EXPECT_EQ(b["extras"]["hand"], "right");
  EXPECT_EQ(b["extras"]["source"], "hand.ply");
  EXPECT_GT(b["extras"]["measurements_mm"]["hand_length"].get<double>(), 100.0);
  // A posed bone moves the vertices it carries, and nothing on the other fingers.
  EXPECT_GT(b["posed"]["carried"].get<int>(), 100);
  EXPECT_GT(b["posed"]["carried_min_mm"].get<double>(), 1.0);
  EXPECT_GT(b["posed"]["others"].get<int>(), 1000);
  EXPECT_LT(b["posed"]["others_max_mm"].get<double>(), 1e-3);
  // The Draco model, decoded by our library: the same armature, skin and extras, every vertex
  // on an uncompressed one within the quantisation bound, a posed bone moving the same way.
  const json& d = b["draco"];
  EXPECT_EQ(d["bones"], b["bones"]);
  EXPECT_EQ(d["bone_parents"], b["bone_parents"]);
  EXPECT_LT(d["rest_error_mm"].get<double>(), 0.01);
  EXPECT_EQ(d["vertices"].get<size_t>(), model.mesh.vertex_count());
  EXPECT_EQ(d["vertex_groups"], b["vertex_groups"]);
  EXPECT_EQ(d["extras"], b["extras"]);
  ASSERT_TRUE(d["position_error_mm"].is_number()) << "the Draco model imported no vertices";
  EXPECT_LE(d["position_error_mm"].get<double>(), 1000.0 * draco_stats.position_error_bound + 1e-4);
  EXPECT_GT(d["posed"]["carried"].get<int>(), 100);
  EXPECT_GT(d["posed"]["carried_min_mm"].get<double>(), 1.0);
  EXPECT_GT(d["posed"]["others"].get<int>(), 1000);
  EXPECT_LT(d["posed"]["others_max_mm"].get<double>(), 1e-3);
  // Blender's export with Draco goes through our encoder, and imports back onto the same surface.
  EXPECT_EQ(d["export_extensions"], json::array({"KHR_draco_mesh_compression"})) << "no Draco in Blender's export";
  EXPECT_EQ(d["export_bones"].get<int>(), kJointCount);
  ASSERT_TRUE(d["export_position_error_mm"].is_number()) << "Blender's Draco export imported no vertices";
  EXPECT_GE(d["export_vertices"].get<size_t>(), model.mesh.vertex_count());
  EXPECT_LT(d["export_position_error_mm"].get<double>(), 0.1);
  // The glTF take: one action over the take's duration, every joint where the take puts it.
  EXPECT_EQ(b["gltf_take"]["fcurves"].get<int>(), kJointCount * (3 + 4));
  EXPECT_EQ(b["gltf_take"]["keyframes"].get<size_t>(), take.key_count());
  EXPECT_NEAR(b["gltf_take"]["duration_s"].get<double>(), take.times.back() - take.times.front(), 1e-3);
  EXPECT_LT(b["gltf_take"]["max_error_mm"].get<double>(), 0.1);
  // The BVH take: the same bones, one frame per key, within 0.1 mm of the glTF take.
  EXPECT_EQ(b["bvh"]["bones"], b["bones"]);
  EXPECT_EQ(b["bvh"]["frame_range"][1].get<double>() - b["bvh"]["frame_range"][0].get<double>(), double(take.key_count() - 1));
  EXPECT_LT(b["bvh"]["max_error_mm"].get<double>(), 0.1);
  EXPECT_GT(fs::file_size(render), 10000u);
  std::printf("blender: Draco model (%d position bits, %zu of %zu bytes) imported through %s: vertices within %.4f mm "
              "of the uncompressed import (bound %.4f mm); Blender's own Draco export (our encoder) re-imports %zu vertices "
              "within %.4f mm\n",
              draco_stats.position_bits, draco_stats.draco_bytes, draco_stats.raw_bytes, HANDRIG_EXTERN_DRACO,
              d["position_error_mm"].get<double>(), 1000.0 * draco_stats.position_error_bound,
              d["export_vertices"].get<size_t>(), d["export_position_error_mm"].get<double>());
  std::printf("blender: joints vs the take, glTF import %.5f mm, BVH import %.5f mm (%zu keys compared); a posed bone "
              "moved its %d vertices >= %.2f mm and %d others <= %.2g mm; rendered %s\n",
              b["gltf_take"]["max_error_mm"].get<double>(), b["bvh"]["max_error_mm"].get<double>(),
              expected["keys"].size(), b["posed"]["carried"].get<int>(), b["posed"]["carried_min_mm"].get<double>(),
              b["posed"]["others"].get<int>(), b["posed"]["others_max_mm"].get<double>(), render.c_str());
  fs::remove_all(dir);
}

}  // namespace
}  // namespace handrig
