// Takes as BVH: the hierarchy and offsets, the frames, and forward kinematics of the file (read
// back by the tests' own reader) against the glTF take's joint positions; hostile takes.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <string>

#include <unistd.h>

#include <glm/gtc/quaternion.hpp>

#include "io/bvh/take_bvh.h"
#include "io/gltf/hand_model_glb.h"
#include "io/gltf/model_error.h"
#include "tests/bvh_reader.h"
#include "tests/gltf_test_model.h"

namespace handrig {
namespace {

namespace fs = std::filesystem;

struct Rigid {
  glm::dvec3 t{0.0};
  glm::dquat r{1, 0, 0, 0};
};
Rigid operator*(const Rigid& a, const Rigid& b) { return {a.t + a.r * b.t, a.r * b.r}; }
Rigid Inverse(const Rigid& a) {
  const glm::dquat q = glm::inverse(a.r);
  return {-(q * a.t), q};
}
Rigid Local(const io::ModelJoint& j) {
  return {{j.translation[0], j.translation[1], j.translation[2]},
          glm::dquat(j.rotation[3], j.rotation[0], j.rotation[1], j.rotation[2])};
}

// A take whose bones stay rigid, as the solver's are: each key turns every joint of the nested
// hierarchy by its own rotation (up to +-70 degrees about each axis, key 0 the rest pose) and
// moves the hand; keys stored node-local for the model's own parents (nested or flat).
io::Take MakeRigidTake(const io::HandModel& model, const io::HandModel& nested, size_t keys, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> angle(-1.2, 1.2), move(-0.05, 0.05);
  io::Take take;
  for (size_t k = 0; k < keys; ++k) {
    take.times.push_back(float(k) / 60.0f);
    std::array<Rigid, kJointCount> world;
    for (int j = 0; j < kJointCount; ++j) {
      Rigid delta;
      if (k > 0) {
        delta.r = glm::angleAxis(angle(rng), glm::dvec3(0, 0, 1)) * glm::angleAxis(angle(rng), glm::dvec3(1, 0, 0)) *
                  glm::angleAxis(angle(rng), glm::dvec3(0, 1, 0));
        if (j == 0) delta.t = {move(rng), move(rng), move(rng)};
      }
      const Rigid rest = Local(nested.joints[j]);
      world[j] = j == 0 ? Rigid{rest.t + delta.t, delta.r * rest.r} : world[kJointParents[j]] * rest * Rigid{{}, delta.r};
    }
    for (int j = 0; j < kJointCount; ++j) {
      const int p = model.joints[j].parent;
      const Rigid local = p < 0 ? world[j] : Inverse(world[p]) * world[j];
      take.translations.insert(take.translations.end(), {float(local.t.x), float(local.t.y), float(local.t.z)});
      const glm::dquat q = glm::normalize(local.r);
      take.rotations.insert(take.rotations.end(), {float(q.x), float(q.y), float(q.z), float(q.w)});
    }
  }
  return take;
}

// The glTF take's joint positions (mm) at a key: its node transforms down the model's parents.
std::array<glm::dvec3, kJointCount> GltfPositions(const io::HandModel& model, const io::Take& take, size_t key) {
  std::array<Rigid, kJointCount> world;
  std::array<glm::dvec3, kJointCount> out;
  for (int j = 0; j < kJointCount; ++j) {
    const float* t = &take.translations[(key * kJointCount + j) * 3];
    const float* r = &take.rotations[(key * kJointCount + j) * 4];
    const Rigid local{{t[0], t[1], t[2]}, glm::normalize(glm::dquat(r[3], r[0], r[1], r[2]))};
    const int p = model.joints[j].parent;
    world[j] = p < 0 ? local : world[p] * local;
    out[j] = world[j].t * 1000.0;
  }
  return out;
}

// Largest distance (mm) between the BVH's joints and the glTF take's, over every frame.
double WorstDistanceMm(const test::Bvh& bvh, const io::HandModel& model, const io::Take& take) {
  double worst = 0;
  for (size_t k = 0; k < take.key_count(); ++k) {
    const auto bvh_p = bvh.Positions(k);
    const auto gltf_p = GltfPositions(model, take, k);
    for (int j = 0; j < kJointCount; ++j) {
      const int b = bvh.Find(std::string(kJointNames[j]));
      worst = std::max(worst, glm::length(bvh_p.at(b) - gltf_p[j]));
    }
  }
  return worst;
}

io::HandModel Decoded(const io::HandModel& model, io::SkeletonLayout layout) {
  io::HandModel m = model;
  m.layout = layout;
  return io::DecodeHandModelGlb(io::EncodeHandModelGlb(m, {.compress = false}), "test");
}

TEST(BvhTake, HierarchyIsTheWebXRSkeletonWithRestOffsetsInMillimetres) {
  const io::HandModel model = Decoded(test::MakeTestHand(), io::SkeletonLayout::Nested);
  const io::Take take = MakeRigidTake(model, model, 3, 1);
  io::BvhStats stats;
  const std::string text = io::EncodeTakeBvh(model, take, &stats);
  const test::Bvh bvh = test::ParseBvh(text);
  ASSERT_EQ(bvh.joints.size(), size_t(kJointCount));
  const auto rest = test::TestJointPositions();  // metres
  for (int j = 0; j < kJointCount; ++j) {
    const test::BvhJoint& b = bvh.joints[j];
    EXPECT_EQ(b.name, kJointNames[j]);
    EXPECT_EQ(b.parent < 0, j == 0);
    if (j > 0) {
      EXPECT_EQ(bvh.joints[b.parent].name, kJointNames[kJointParents[j]]) << b.name;
    }
    const glm::dvec3 offset = j == 0 ? glm::dvec3(0.0) : (rest[j] - rest[kJointParents[j]]) * 1000.0;
    EXPECT_LT(glm::length(b.offset - offset), 1e-3) << b.name;
    const std::vector<std::string> rot = {"Zrotation", "Xrotation", "Yrotation"};
    if (j == 0) {
      EXPECT_EQ(b.channels, (std::vector<std::string>{"Xposition", "Yposition", "Zposition", "Zrotation", "Xrotation", "Yrotation"}));
    } else {
      EXPECT_EQ(b.channels, rot) << b.name;
    }
    const bool tip = j == FingerTipJoint(Finger::Thumb) || j == FingerTipJoint(Finger::Index) ||
                     j == FingerTipJoint(Finger::Middle) || j == FingerTipJoint(Finger::Ring) ||
                     j == FingerTipJoint(Finger::Little);
    EXPECT_EQ(b.has_end_site, tip) << b.name;
    if (tip) {
      EXPECT_GT(glm::length(b.end_site), 5.0) << "an End Site along the last bone";
    }
  }
  EXPECT_EQ(bvh.frames.size(), 3u);
  EXPECT_EQ(stats.frames, 3u);
  EXPECT_NEAR(bvh.frame_time, 1.0 / 60.0, 1e-7);
  // Key 0 is the rest pose: every channel zero but the wrist's position, which is the wrist's.
  for (size_t c = 3; c < bvh.channel_count; ++c) EXPECT_NEAR(bvh.frames[0][c], 0.0, 1e-4) << c;
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(bvh.frames[0][c], rest[0][c] * 1000.0, 1e-4);
}

TEST(BvhTake, ForwardKinematicsMatchesTheGltfTakeInBothLayouts) {
  const io::HandModel nested = Decoded(test::MakeTestHand(), io::SkeletonLayout::Nested);
  for (io::SkeletonLayout layout : {io::SkeletonLayout::Nested, io::SkeletonLayout::WebXR}) {
    const io::HandModel model = Decoded(test::MakeTestHand(), layout);
    ASSERT_EQ(model.joints[5].parent, layout == io::SkeletonLayout::Nested ? 0 : -1);
    const io::Take take = MakeRigidTake(model, nested, 200, 7);
    io::BvhStats stats;
    const test::Bvh bvh = test::ParseBvh(io::EncodeTakeBvh(model, take, &stats));
    ASSERT_EQ(bvh.frames.size(), take.key_count());
    const double worst = WorstDistanceMm(bvh, model, take);
    EXPECT_LT(worst, 0.1) << "the issue's bound";
    EXPECT_LT(worst, 1e-3) << "what 6 decimals of mm and degrees give";
    EXPECT_LT(stats.max_bone_stretch_mm, 1e-3);
    EXPECT_LT(stats.max_time_offset_s, 1e-5);
  }
}

// Euler angles lose a degree of freedom at Xrotation = +-90: the positions must not.
TEST(BvhTake, GimbalLockedJointsStillLandInPlace) {
  const io::HandModel model = Decoded(test::MakeTestHand(), io::SkeletonLayout::Nested);
  io::Take take = MakeRigidTake(model, model, 1, 3);
  // Each joint's BVH rotation Rz(0.3 j) * Rx(90 degrees): the rest-aligned frames turned, then
  // the glTF frames (rest frames times those) and positions (rest offsets turned) from them.
  std::array<Rigid, kJointCount> rest, world;
  std::array<glm::dquat, kJointCount> bvh_world;
  for (int j = 0; j < kJointCount; ++j) {
    const int p = kJointParents[j];
    rest[j] = p < 0 ? Local(model.joints[j]) : rest[p] * Local(model.joints[j]);
    const glm::dquat l = glm::angleAxis(0.3 * j, glm::dvec3(0, 0, 1)) * glm::angleAxis(M_PI / 2, glm::dvec3(1, 0, 0));
    bvh_world[j] = p < 0 ? l : bvh_world[p] * l;
    world[j].r = bvh_world[j] * rest[j].r;
    world[j].t = p < 0 ? rest[j].t : world[p].t + bvh_world[p] * (rest[j].t - rest[p].t);
  }
  for (int j = 0; j < kJointCount; ++j) {
    const int p = model.joints[j].parent;
    const Rigid local = p < 0 ? world[j] : Inverse(world[p]) * world[j];
    const glm::dquat q = glm::normalize(local.r);
    for (int c = 0; c < 3; ++c) take.translations[3 * j + c] = float(local.t[c]);
    const float qv[4] = {float(q.x), float(q.y), float(q.z), float(q.w)};
    for (int c = 0; c < 4; ++c) take.rotations[4 * j + c] = qv[c];
  }
  const test::Bvh bvh = test::ParseBvh(io::EncodeTakeBvh(model, take));
  for (int j = 0; j < kJointCount; ++j) {
    EXPECT_NEAR(bvh.frames[0][bvh.joints[j].first_channel + bvh.joints[j].channels.size() - 2], 90.0, 1e-2)
        << kJointNames[j] << ": Xrotation at the lock";
  }
  EXPECT_LT(WorstDistanceMm(bvh, model, take), 1e-3);
}

void ExpectError(const io::HandModel& model, const io::Take& take, const std::string& words) {
  try {
    io::EncodeTakeBvh(model, take);
    ADD_FAILURE() << "accepted; expected an error with: " << words;
  } catch (const io::ModelError& e) {
    EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
  }
}

TEST(BvhTake, HostileTakesAreClearErrors) {
  const io::HandModel model = Decoded(test::MakeTestHand(), io::SkeletonLayout::Nested);
  const io::Take good = MakeRigidTake(model, model, 4, 5);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  {
    io::Take t = good;
    t.rotations[4 * (2 * kJointCount + 7) + 1] = nan;
    ExpectError(model, t, "key 2: joint 'index-finger-phalanx-intermediate' rotation is not finite");
  }
  {
    io::Take t = good;
    t.translations[3 * (1 * kJointCount + 0) + 2] = std::numeric_limits<float>::infinity();
    ExpectError(model, t, "key 1: joint 'wrist' translation is not finite");
  }
  {
    io::Take t = good;
    t.times[3] = nan;
    ExpectError(model, t, "key 3: time is not finite");
  }
  ExpectError(model, io::Take{}, "zero frames");
  {
    io::Take t = good;
    t.rotations.resize(t.rotations.size() - 4);
    ExpectError(model, t, "different count");
  }
  {
    io::Take t = good;
    t.times[2] = t.times[1];
    ExpectError(model, t, "increase (key 2)");
  }
  {
    io::Take t = good;
    for (int c = 0; c < 4; ++c) t.rotations[4 * (kJointCount + 3) + c] = 0.0f;
    ExpectError(model, t, "zero quaternion");
  }
  {
    io::Take t = good;  // the middle finger's proximal phalanx grows by 0.5 mm
    t.translations[3 * (kJointCount + JointIndex(Joint::MiddlePhalanxIntermediate)) + 2] -= 0.0005f;
    ExpectError(model, t, "key 1: joint 'middle-finger-phalanx-intermediate' is 0.5");
  }
  {
    io::HandModel m = model;
    m.joints.pop_back();
    ExpectError(m, good, "24 joints");
    m = model;
    m.joints[3].name = "thumb-ip";
    ExpectError(m, good, "'thumb-ip', expected 'thumb-phalanx-distal'");
  }
}

TEST(BvhTake, WritesAtomicallyOrNotAtAll) {
  const fs::path dir = fs::temp_directory_path() / ("handrig-bvh-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const io::HandModel model = Decoded(test::MakeTestHand(), io::SkeletonLayout::Nested);
  const io::Take take = MakeRigidTake(model, model, 5, 9);
  const fs::path path = dir / "take.bvh";
  const io::BvhStats stats = io::WriteTakeBvh(path.string(), model, take);
  EXPECT_EQ(stats.frames, 5u);
  std::ifstream in(path);
  const std::string text((std::istreambuf_iterator<char>(in)), {});
  EXPECT_EQ(text, io::EncodeTakeBvh(model, take));
  // A bad take leaves the old file as it was, and no temporary beside it.
  io::Take bad = take;
  bad.rotations[0] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_THROW(io::WriteTakeBvh(path.string(), model, bad), io::ModelError);
  std::ifstream again(path);
  EXPECT_EQ(std::string((std::istreambuf_iterator<char>(again)), {}), text);
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 1);
  EXPECT_THROW(io::WriteTakeBvh((dir / "no" / "such" / "take.bvh").string(), model, take), io::ModelError);
  EXPECT_TRUE(io::IsBvhPath("a/b.BVH"));
  EXPECT_TRUE(io::IsBvhPath("take.bvh"));
  EXPECT_FALSE(io::IsBvhPath("take.glb"));
  EXPECT_FALSE(io::IsBvhPath("bvh"));
  EXPECT_FALSE(io::IsBvhPath("take.bvhx"));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace handrig
