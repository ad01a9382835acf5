// Hand skeleton conventions, limits, forward kinematics, mirroring and sensor layouts.
#include <gtest/gtest.h>

#include "compute/hand_kinematics.h"
#include "compute/hand_proportions.h"
#include "compute/landmark_stages/anatomy.h"
#include "compute/sensor_layout.h"

namespace handrig {
namespace {

// The one proportions table: the landmark priors derive from it to the same doubles they were
// written as, and the default playback skeleton's bones have its lengths.
static_assert(stages::kProximalToMiddle[1] == 40.0 / 23.0 && stages::kProximalToMiddle[4] == 33.0 / 19.0);
static_assert(stages::kDistalLength[0] == 27.0 && stages::kMiddleLength[2] == 27.0 && stages::kMiddleLength[0] == 0.0);
static_assert(stages::kMetacarpalShare[1] == 68.0 / 185.0 && stages::kThumbMetacarpalShare == 46.0 / 185.0);
static_assert(stages::kThumbProximalToDistal == 32.0 / 27.0 && stages::kThumbMetacarpalToProximal == 46.0 / 32.0);
static_assert(stages::kWristToMcpPerFinger == 91.0 / 94.0 && kReferenceCarpusMm == 26.0);

TEST(HandProportions, TheDefaultSkeletonHasTheReferenceBoneLengths) {
  for (Handedness hand : {Handedness::Right, Handedness::Left}) {
    const HandSkeleton s = DefaultHandSkeleton(hand);
    for (int f = 0; f < kFingerCount; ++f) {
      const FingerBoneLengths& l = kReferenceBoneLengthsMm[f];
      int j = FingerFirstJoint(static_cast<Finger>(f));
      EXPECT_NEAR(BoneLength(s, j++), l.metacarpal, 1e-9) << "finger " << f;
      EXPECT_NEAR(BoneLength(s, j++), l.proximal, 1e-9) << "finger " << f;
      if (l.middle > 0) {
        EXPECT_NEAR(BoneLength(s, j++), l.middle, 1e-9) << "finger " << f;
      }
      EXPECT_NEAR(BoneLength(s, j), l.distal, 1e-9) << "finger " << f;
    }
  }
}

glm::dvec3 Axis(const glm::dquat& q, int i) {
  glm::dvec3 e(0.0);
  e[i] = 1.0;
  return q * e;
}

std::array<RigidTransform, kJointCount> Fk(const HandSkeleton& s, const HandAngles& angles,
                                           const RigidTransform& root = {}) {
  std::array<glm::dquat, kJointCount> local;
  AnglesToLocalRotations(angles, s.hand, local);
  std::array<RigidTransform, kJointCount> world;
  ForwardKinematicsJob job;
  job.skeleton = &s;
  job.root = root;
  job.local_rotations = local;
  job.joints = world;
  job.Run();
  return world;
}

void ExpectConventions(const HandSkeleton& s, const std::array<glm::dvec3, kJointCount>& positions,
                       const std::array<glm::dquat, kJointCount>& rotations, const glm::dvec3& dorsal) {
  for (int j = 0; j < kJointCount; ++j) {
    const glm::dvec3 x = Axis(rotations[j], 0), y = Axis(rotations[j], 1), z = Axis(rotations[j], 2);
    EXPECT_NEAR(glm::length(x), 1, 1e-9) << kJointNames[j];
    EXPECT_NEAR(glm::dot(x, y), 0, 1e-9) << kJointNames[j];
    EXPECT_NEAR(glm::dot(y, z), 0, 1e-9) << kJointNames[j];
    EXPECT_NEAR(glm::length(glm::cross(y, z) - x), 0, 1e-9) << kJointNames[j];  // X = Y x Z
    const int end = BoneEndJoint(j);
    const int bone_start = end < 0 ? kJointParents[j] : j;  // tips: parent's direction
    // The wrist's -Z points at the middle metacarpal joint (compute/joint_frames.h).
    const int bone_end = j == 0 ? JointIndex(Joint::MiddleMetacarpal) : BoneEndJoint(bone_start);
    const glm::dvec3 bone = glm::normalize(positions[bone_end] - positions[bone_start]);
    EXPECT_NEAR(glm::dot(-z, bone), 1, 1e-9) << kJointNames[j] << ": -Z not along the bone";
    EXPECT_GT(glm::dot(y, dorsal), 0.3) << kJointNames[j] << ": +Y not dorsal";
  }
  (void)s;
}

TEST(Kinematics, DefaultSkeletonProportions) {
  const HandSkeleton s = DefaultHandSkeleton();
  const auto& p = s.rest_positions;
  EXPECT_NEAR(glm::length(p[JointIndex(Joint::MiddleTip)] - p[0]), 185, 3);
  const std::array<std::array<double, 4>, 5> published = {{
      {46, 32, 27, 0}, {68, 40, 23, 21}, {65, 45, 27, 22}, {58, 42, 26, 22}, {53, 33, 19, 19}}};
  for (int f = 0; f < kFingerCount; ++f) {
    const int first = FingerFirstJoint(static_cast<Finger>(f));
    for (int k = 0; k < FingerJointCount(static_cast<Finger>(f)) - 1; ++k) {
      EXPECT_NEAR(BoneLength(s, first + k), published[f][k], 1e-9) << kJointNames[first + k];
    }
  }
  // +x is the thumb side of a right hand, +z runs to the fingers.
  EXPECT_GT(p[JointIndex(Joint::ThumbTip)].x, p[JointIndex(Joint::IndexTip)].x);
  EXPECT_GT(p[JointIndex(Joint::IndexPhalanxProximal)].x, p[JointIndex(Joint::PinkyPhalanxProximal)].x);
  EXPECT_GT(p[JointIndex(Joint::MiddleTip)].z, 150);
}

TEST(Kinematics, RestFramesFollowTheWebXrConvention) {
  for (Handedness hand : {Handedness::Right, Handedness::Left}) {
    const HandSkeleton s = DefaultHandSkeleton(hand);
    ExpectConventions(s, s.rest_positions, s.rest_rotations, glm::dvec3(0, 1, 0));
    for (int f = 0; f < kFingerCount; ++f) {
      const int tip = FingerTipJoint(static_cast<Finger>(f));
      EXPECT_NEAR(std::fabs(glm::dot(s.rest_rotations[tip], s.rest_rotations[tip - 1])), 1, 1e-12);
    }
  }
}

TEST(Kinematics, LeftHandIsTheRightMirrored) {
  const HandSkeleton right = DefaultHandSkeleton(Handedness::Right);
  const HandSkeleton left = DefaultHandSkeleton(Handedness::Left);
  EXPECT_EQ(left.hand, Handedness::Left);
  for (int j = 0; j < kJointCount; ++j) {
    const glm::dvec3 m(-right.rest_positions[j].x, right.rest_positions[j].y, right.rest_positions[j].z);
    EXPECT_NEAR(glm::length(left.rest_positions[j] - m), 0, 1e-12);
  }
  EXPECT_LT(left.rest_positions[JointIndex(Joint::ThumbTip)].x, 0);
  // The same anatomical pose gives mirror-image joints.
  HandAngles a{};
  a[JointIndex(Joint::IndexPhalanxProximal)] = {40, 15};
  a[JointIndex(Joint::ThumbMetacarpal)] = {20, 30};
  a[JointIndex(Joint::RingPhalanxIntermediate)] = {70, 0};
  const auto wr = Fk(right, a), wl = Fk(left, a);
  for (int j = 0; j < kJointCount; ++j) {
    const glm::dvec3 m(-wr[j].translation.x, wr[j].translation.y, wr[j].translation.z);
    EXPECT_NEAR(glm::length(wl[j].translation - m), 0, 1e-9) << kJointNames[j];
  }
}

TEST(Kinematics, ZeroPoseReproducesTheRestPose) {
  const HandSkeleton s = DefaultHandSkeleton();
  const auto w = Fk(s, HandAngles{});
  for (int j = 0; j < kJointCount; ++j) {
    EXPECT_NEAR(glm::length(w[j].translation - s.rest_positions[j]), 0, 1e-9);
    EXPECT_NEAR(std::fabs(glm::dot(w[j].rotation, s.rest_rotations[j])), 1, 1e-12);
  }
  RigidTransform root{{10, -20, 300}, glm::angleAxis(0.7, glm::normalize(glm::dvec3(1, 2, 3)))};
  const auto moved = Fk(s, HandAngles{}, root);
  for (int j = 0; j < kJointCount; ++j) {
    EXPECT_NEAR(glm::length(moved[j].translation - TransformPoint(root, s.rest_positions[j])), 0, 1e-9);
  }
}

TEST(Kinematics, FlexionCurlsTowardsThePalmAndAbductionTowardsTheThumb) {
  const HandSkeleton s = DefaultHandSkeleton();
  HandAngles a{};
  a[JointIndex(Joint::IndexPhalanxProximal)].flexion_deg = 90;
  auto w = Fk(s, a);
  const glm::dvec3 mcp = w[JointIndex(Joint::IndexPhalanxProximal)].translation;
  const glm::dvec3 pip = w[JointIndex(Joint::IndexPhalanxIntermediate)].translation;
  EXPECT_LT(pip.y - mcp.y, -39);  // 40 mm proximal phalanx now points palmar (-y)
  EXPECT_NEAR(glm::length(pip - mcp), 40, 1e-9);
  // Joint frames stay on the convention in any pose.
  std::array<glm::dvec3, kJointCount> pos;
  std::array<glm::dquat, kJointCount> rot;
  for (int j = 0; j < kJointCount; ++j) pos[j] = w[j].translation, rot[j] = w[j].rotation;
  for (int j = 0; j < kJointCount; ++j) {
    const int end = BoneEndJoint(j);
    if (end < 0 || j == 0) continue;
    EXPECT_NEAR(glm::dot(-Axis(rot[j], 2), glm::normalize(pos[end] - pos[j])), 1, 1e-9) << kJointNames[j];
  }
  for (Handedness hand : {Handedness::Right, Handedness::Left}) {
    const HandSkeleton h = DefaultHandSkeleton(hand);
    HandAngles b{};
    b[JointIndex(Joint::MiddlePhalanxProximal)].abduction_deg = 20;
    const auto v = Fk(h, b);
    const double dx = v[JointIndex(Joint::MiddleTip)].translation.x - h.rest_positions[JointIndex(Joint::MiddleTip)].x;
    const double thumb_side = hand == Handedness::Right ? 1 : -1;
    EXPECT_GT(dx * thumb_side, 20) << "abduction did not swing towards the thumb";
  }
}

TEST(Kinematics, BonesKeepTheirLengthInAnyPose) {
  const HandSkeleton s = DefaultHandSkeleton();
  HandAngles a{};
  for (int j = 0; j < kJointCount; ++j) a[j] = {37.0 + j, -11.0 + j};
  a = ClampToLimits(a);
  EXPECT_TRUE(WithinLimits(a));
  const auto w = Fk(s, a, {{5, 6, 7}, glm::angleAxis(2.0, glm::dvec3(0, 0, 1))});
  for (int j = 1; j < kJointCount; ++j) {
    const int p = kJointParents[j];
    EXPECT_NEAR(glm::length(w[j].translation - w[p].translation),
                glm::length(s.rest_positions[j] - s.rest_positions[p]), 1e-9);
  }
}

TEST(Kinematics, LimitsClamp) {
  HandAngles a{};
  a[JointIndex(Joint::IndexPhalanxProximal)] = {120, -40};
  a[JointIndex(Joint::IndexPhalanxIntermediate)] = {-10, 5};
  a[JointIndex(Joint::IndexPhalanxDistal)] = {100, 0};
  a[JointIndex(Joint::Wrist)] = {30, 0};
  EXPECT_FALSE(WithinLimits(a));
  const HandAngles c = ClampToLimits(a);
  EXPECT_DOUBLE_EQ(c[JointIndex(Joint::IndexPhalanxProximal)].flexion_deg, 90);
  EXPECT_DOUBLE_EQ(c[JointIndex(Joint::IndexPhalanxProximal)].abduction_deg, -20);
  EXPECT_DOUBLE_EQ(c[JointIndex(Joint::IndexPhalanxIntermediate)].flexion_deg, 0);
  EXPECT_DOUBLE_EQ(c[JointIndex(Joint::IndexPhalanxIntermediate)].abduction_deg, 0);
  EXPECT_DOUBLE_EQ(c[JointIndex(Joint::IndexPhalanxDistal)].flexion_deg, 80);
  EXPECT_DOUBLE_EQ(c[JointIndex(Joint::Wrist)].flexion_deg, 0);
  EXPECT_TRUE(WithinLimits(c));
  const auto& l = HandJointLimits();
  EXPECT_DOUBLE_EQ(l[JointIndex(Joint::RingPhalanxIntermediate)].flexion_max_deg, 110);
  EXPECT_DOUBLE_EQ(l[JointIndex(Joint::PinkyPhalanxProximal)].flexion_min_deg, -20);
}

TEST(Kinematics, JobValidatesItsInputs) {
  const HandSkeleton s = DefaultHandSkeleton();
  std::array<glm::dquat, kJointCount> local;
  local.fill(glm::dquat(1, 0, 0, 0));
  std::array<RigidTransform, kJointCount> out;
  ForwardKinematicsJob job;
  job.local_rotations = local;
  job.joints = out;
  EXPECT_EQ(job.Validate().why, "no skeleton");
  EXPECT_THROW(job.Run(), std::invalid_argument);
  job.skeleton = &s;
  job.local_rotations = std::span<const glm::dquat>(local.data(), 24);
  EXPECT_EQ(job.Validate().why, "24 local rotations, expected 25");
  EXPECT_THROW(job.Run(), std::invalid_argument);
  job.local_rotations = local;
  local[3] = glm::dquat(2, 0, 0, 0);
  try {
    job.Run();
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("thumb-phalanx-distal"), std::string::npos) << e.what();
  }
  std::array<glm::dvec3, kJointCount> p = s.rest_positions;
  p[7] = p[6];
  EXPECT_THROW(BuildRestFrames(p, Handedness::Right), std::invalid_argument);
  // The frame rule checks the handedness: a right hand's joints are not a left hand.
  EXPECT_THROW(BuildRestFrames(s.rest_positions, Handedness::Left), std::invalid_argument);
}

TEST(Kinematics, BuiltInSensorLayouts) {
  const HandSkeleton s = DefaultHandSkeleton();
  const SensorLayout d = DefaultSensorLayout(s);
  ASSERT_EQ(d.sensors.size(), 16u);
  for (int i = 0; i < 16; ++i) EXPECT_EQ(d.sensors[i].id, i);
  EXPECT_EQ(d.sensors[0].joint, JointIndex(Joint::Wrist));
  EXPECT_EQ(d.sensors[1].joint, JointIndex(Joint::ThumbMetacarpal));
  EXPECT_EQ(d.sensors[6].joint, JointIndex(Joint::IndexPhalanxDistal));
  EXPECT_EQ(d.sensors[15].joint, JointIndex(Joint::PinkyPhalanxDistal));
  const SensorLayout t = WristAndTipsLayout(s);
  ASSERT_EQ(t.sensors.size(), 6u);
  EXPECT_EQ(t.sensors[5].joint, JointIndex(Joint::PinkyPhalanxDistal));
  // At rest each phalanx sensor sits over the middle of its bone, on the dorsal side.
  const auto w = Fk(s, HandAngles{});
  std::array<RigidTransform, 16> poses;
  SensorPoses(d, w, poses);
  for (int i = 1; i < 16; ++i) {
    const int j = d.sensors[i].joint;
    const glm::dvec3 mid = 0.5 * (s.rest_positions[j] + s.rest_positions[BoneEndJoint(j)]);
    const glm::dvec3 off = poses[i].translation - mid;
    EXPECT_NEAR(glm::length(off - glm::dot(off, Axis(s.rest_rotations[j], 1)) * Axis(s.rest_rotations[j], 1)), 0,
                1e-9);
    // The thumb's nail side is turned ~50 degrees from the palm's (compute/joint_frames.h).
    const bool thumb = j < FingerFirstJoint(Finger::Index);
    EXPECT_GT(glm::dot(off, glm::dvec3(0, 1, 0)), thumb ? 0.5 * glm::length(off) : 5.0) << kJointNames[j];
  }
  EXPECT_EQ(LoadSensorLayout("wrist-and-tips", s).sensors.size(), 6u);
}

TEST(Kinematics, LayoutJsonRoundTripsAndErrorsSayWhere) {
  const HandSkeleton s = DefaultHandSkeleton();
  const SensorLayout d = DefaultSensorLayout(s);
  const SensorLayout back = ParseSensorLayout(SensorLayoutJson(d), s, "test");
  ASSERT_EQ(back.sensors.size(), d.sensors.size());
  for (size_t i = 0; i < d.sensors.size(); ++i) {
    EXPECT_EQ(back.sensors[i].joint, d.sensors[i].joint);
    EXPECT_NEAR(glm::length(back.sensors[i].offset.translation - d.sensors[i].offset.translation), 0, 1e-12);
  }
  const SensorLayout along = ParseSensorLayout(
      R"({"name": "g", "sensors": [{"id": 3, "joint": "index-finger-phalanx-proximal", "along_bone": 0.5,
          "offset_mm": [0, 9, 0]}]})",
      s, "inline");
  EXPECT_EQ(along.name, "g");
  EXPECT_NEAR(along.sensors[0].offset.translation.z, -20, 1e-12);
  const std::vector<std::pair<std::string, std::string>> bad = {
      {"not json", "not JSON"},
      {R"({"sensors": 3})", "\"sensors\" array"},
      {R"({"sensors": [{"joint": "wrist"}]})", "sensors[0]: \"id\""},
      {R"({"sensors": [{"id": 1, "joint": "wrist"}, {"id": 1, "joint": "wrist"}]})", "sensors[1]: id 1 used twice"},
      {R"({"sensors": [{"id": 32, "joint": "wrist"}]})", "not in 0..31"},
      {R"({"sensors": [{"id": 2, "joint": "elbow"}]})", "unknown joint \"elbow\""},
      {R"({"sensors": [{"id": 2, "joint": "wrist", "offset_mm": [1, 2]}]})", "offset_mm"},
      {R"({"sensors": [{"id": 2, "joint": "wrist", "colour": "red"}]})", "unknown key \"colour\""},
      {R"({"sensors": []})", "no sensors"},
  };
  for (const auto& [text, message] : bad) {
    try {
      ParseSensorLayout(text, s, "glove.json");
      ADD_FAILURE() << "accepted " << text;
    } catch (const SensorLayoutError& e) {
      EXPECT_NE(std::string(e.what()).find(message), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("glove.json"), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW(LoadSensorLayout("/nonexistent/layout.json", s), SensorLayoutError);
}

}  // namespace
}  // namespace handrig
