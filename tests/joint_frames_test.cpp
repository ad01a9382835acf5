// One skeleton, one frame rule: the generator's hand, the rig's bind pose, the model's skeleton
// as play reads it back and the simulator's hand are the same joints with the same frames, so
// the simulated sensors of the generator's hand, solved against the model, give its pose back.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "compute/hand_kinematics.h"
#include "compute/joint_frames.h"
#include "compute/play/model_pose.h"
#include "compute/play/pose_solver.h"
#include "compute/rig/hand_model.h"
#include "compute/rig/skeleton.h"
#include "compute/sensor_layout.h"
#include "tests/rig_test_hands.h"
#include "tools/sim/simulator.h"
#include "tools/synth/skeleton.h"

namespace handrig {
namespace {

constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;

// The angle of the rotation between a and b (atan2: exact near zero, where acos is not).
double AngleDeg(const glm::dquat& a, const glm::dquat& b) {
  const glm::dquat d = glm::conjugate(glm::normalize(a)) * glm::normalize(b);
  return 2.0 * std::atan2(glm::length(glm::dvec3(d.x, d.y, d.z)), std::fabs(d.w)) * kRadToDeg;
}

struct Case {
  const char* name;
  synth::HandParams params;
};

std::vector<Case> Cases() {
  std::vector<Case> c;
  c.push_back({"right", test::HandParamsFor(0)});
  c.push_back({"left", test::HandParamsFor(0, 5.0, Handedness::Left)});
  synth::HandParams spread = test::HandParamsFor(0, 20.0);
  spread.flexion_deg = 25.0;
  spread.length_mm = 150.0;
  spread.bone_variation_pct = 10.0;
  spread.seed = 7;
  c.push_back({"spread, flexed, small, varied", spread});
  synth::HandParams adducted = test::HandParamsFor(0, 0.0, Handedness::Left);
  adducted.thumb_adduction = 1.0;
  c.push_back({"left, thumb adducted", adducted});
  return c;
}

// The model play would read: the rig's joints as the .glb writer stores them (float).
io::HandModel ModelOf(const Skeleton& rig, io::SkeletonLayout layout) {
  io::HandModel m;
  m.name = "joint-frames-test";
  m.joints = MakeModelJoints(rig, layout);
  m.extras_json = rig.hand == Handedness::Left ? R"({"hand":"left"})" : R"({"hand":"right"})";
  return m;
}

TEST(JointFrames, GeneratorRigAndPlaybackShareOneSkeleton) {
  for (const Case& c : Cases()) {
    SCOPED_TRACE(c.name);
    synth::HandSkeleton canonical;
    const HandLandmarks truth = test::SkeletonLandmarks(c.params, &canonical);
    const HandSkeleton generator = synth::JointSkeleton(canonical, c.params.hand);
    const Skeleton rig = BuildSkeleton(truth);
    ASSERT_EQ(rig.rest.hand, c.params.hand);
    ASSERT_EQ(generator.hand, c.params.hand);
    for (io::SkeletonLayout layout : {io::SkeletonLayout::Nested, io::SkeletonLayout::WebXR}) {
      const HandSkeleton play = SkeletonFromModel(ModelOf(rig, layout));
      EXPECT_EQ(play.hand, c.params.hand);
      double position_mm = 0, rotation_deg = 0, rig_mm = 0, rig_deg = 0;
      for (int j = 0; j < kJointCount; ++j) {
        // The rig binds the generator's joints and frames (double precision) ...
        rig_mm = std::max(rig_mm, glm::length(rig.rest.rest_positions[j] - generator.rest_positions[j]));
        rig_deg = std::max(rig_deg, AngleDeg(rig.rest.rest_rotations[j], generator.rest_rotations[j]));
        // ... and play reads them back from the model (float).
        position_mm = std::max(position_mm, glm::length(play.rest_positions[j] - generator.rest_positions[j]));
        rotation_deg = std::max(rotation_deg, AngleDeg(play.rest_rotations[j], generator.rest_rotations[j]));
      }
      EXPECT_LT(rig_mm, 1e-9);
      EXPECT_LT(rig_deg, 1e-6);
      EXPECT_LT(position_mm, 1e-3);
      EXPECT_LT(rotation_deg, 1e-3);
    }
    // The frames are the rule's, whoever builds them.
    const auto frames = WebXRJointFrames(generator.rest_positions, c.params.hand);
    for (int j = 0; j < kJointCount; ++j) {
      EXPECT_LT(AngleDeg(glm::quat_cast(frames[j]), generator.rest_rotations[j]), 1e-9) << kJointNames[j];
    }
  }
}

TEST(JointFrames, SimulatedSensorsOfTheGeneratorsHandSolveToItsPoseThroughTheModel) {
  for (const Case& c : Cases()) {
    SCOPED_TRACE(c.name);
    synth::HandSkeleton canonical;
    const HandLandmarks truth = test::SkeletonLandmarks(c.params, &canonical);
    // Play: the rigged model's skeleton and its default layout, as `handrig play` sets them up.
    const HandSkeleton play = SkeletonFromModel(ModelOf(BuildSkeleton(truth), io::SkeletonLayout::Nested));
    const SensorLayout play_layout = DefaultSensorLayout(play);
    PoseSolver solver(play, play_layout);
    // Sim: the generator's hand, as `handrig sim` without --model would wear it for this hand.
    sim::SimulatorOptions o;
    o.skeleton = synth::JointSkeleton(canonical, c.params.hand);
    o.motion = "mixed";
    o.rate_hz = 30;
    o.duration_s = 3;
    sim::SensorNetworkSimulator simulator(o);
    ASSERT_EQ(simulator.options().layout.sensors.size(), play_layout.sensors.size());
    double position_mm = 0, rotation_deg = 0;
    int samples = 0;
    sim::SimPeriod period;
    while (simulator.Next(period)) {
      SensorFrame frame{};
      for (const sim::SensorTruth& s : period.sensors) frame[s.id] = {s.pose, s.sent};
      const SolvedPose solved = solver.Solve(frame);
      ASSERT_EQ(solved.dropouts, 0u);
      const RigidTransform to_hand = Inverse(period.state.root);
      for (int j = 0; j < kJointCount; ++j) {
        const RigidTransform want = Compose(to_hand, period.joints[j]);
        position_mm = std::max(position_mm, glm::length(solved.joints[j].translation - want.translation));
        rotation_deg = std::max(rotation_deg, AngleDeg(solved.joints[j].rotation, want.rotation));
      }
      ++samples;
    }
    EXPECT_EQ(samples, 90);
    std::printf("%s: %d samples, worst joint %.2g mm, %.2g deg\n", c.name, samples, position_mm, rotation_deg);
    EXPECT_LT(position_mm, 1e-3);
    EXPECT_LT(rotation_deg, 1e-3);
  }
}

}  // namespace
}  // namespace handrig
