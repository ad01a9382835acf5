// The pose solver: simulated sensor poses back to the simulated joint angles; dropouts,
// limits, coupling, calibration and layouts it must refuse.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "compute/play/pose_solver.h"
#include "tools/sim/hand_motion.h"

namespace handrig {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

double AngleBetween(const glm::dquat& a, const glm::dquat& b) {
  return 2.0 * std::acos(std::min(1.0, std::fabs(glm::dot(a, b)))) / kDeg;
}

struct Truth {
  RigidTransform root;
  HandAngles angles;
  std::array<glm::dquat, kJointCount> local;
  std::array<RigidTransform, kJointCount> joints;  // world
};

Truth Pose(const HandSkeleton& s, const HandAngles& angles, const RigidTransform& root) {
  Truth t;
  t.root = root;
  t.angles = angles;
  AnglesToLocalRotations(angles, s.hand, t.local);
  ForwardKinematicsJob fk;
  fk.skeleton = &s;
  fk.root = root;
  fk.local_rotations = t.local;
  fk.joints = t.joints;
  fk.Run();
  return t;
}

SensorFrame Sense(const SensorLayout& layout, const Truth& t) {
  std::vector<RigidTransform> poses(layout.sensors.size());
  SensorPoses(layout, t.joints, poses);
  SensorFrame f{};
  for (size_t i = 0; i < poses.size(); ++i) f[layout.sensors[i].id] = {poses[i], true};
  return f;
}

TEST(PoseSolver, RecoversSimulatedMotionWithTheDefaultLayout) {
  for (Handedness hand : {Handedness::Right, Handedness::Left}) {
    const HandSkeleton s = DefaultHandSkeleton(hand);
    const SensorLayout layout = DefaultSensorLayout(s);
    PoseSolver solver(s, layout);
    for (double t = 0; t < 3.0; t += 0.17) {
      const auto m = sim::EvaluateMotion("mixed", t);
      const Truth truth = Pose(s, m.angles, m.root);
      const SolvedPose p = solver.Solve(Sense(layout, truth));
      EXPECT_EQ(p.dropouts, 0u);
      EXPECT_LT(glm::length(p.root.translation - truth.root.translation), 1e-6);
      EXPECT_LT(AngleBetween(p.root.rotation, truth.root.rotation), 1e-5);
      for (const SensorMount& mount : layout.sensors) {
        const int j = mount.joint;
        // Every sensored bone's orientation in the hand frame is the truth's.
        const glm::dquat want = glm::conjugate(truth.root.rotation) * truth.joints[j].rotation;
        EXPECT_LT(AngleBetween(p.joints[j].rotation, want), 1e-4) << kJointNames[j] << " t=" << t;
        EXPECT_NEAR(p.angles[j].flexion_deg, truth.angles[j].flexion_deg, 1e-4) << kJointNames[j] << " t=" << t;
        EXPECT_NEAR(p.angles[j].abduction_deg, truth.angles[j].abduction_deg, 1e-4) << kJointNames[j];
      }
      // The ring and little metacarpals flex without a sensor: the IK finds them from where
      // the proximal phalanges' sensors put the MCPs.
      for (Joint j : {Joint::RingMetacarpal, Joint::PinkyMetacarpal}) {
        EXPECT_NEAR(p.angles[JointIndex(j)].flexion_deg, truth.angles[JointIndex(j)].flexion_deg, 1e-3) << t;
      }
      EXPECT_TRUE(WithinLimits(p.angles));
    }
  }
}

TEST(PoseSolver, DropoutHoldsTheLastGoodPoseAndIsCounted) {
  const HandSkeleton s = DefaultHandSkeleton();
  const SensorLayout layout = DefaultSensorLayout(s);
  PoseSolver solver(s, layout);
  const auto m0 = sim::EvaluateMotion("flex", 0.5);
  const auto m1 = sim::EvaluateMotion("flex", 1.3);
  const Truth t0 = Pose(s, m0.angles, m0.root), t1 = Pose(s, m1.angles, m1.root);
  const int pip = JointIndex(Joint::IndexPhalanxIntermediate);
  ASSERT_GT(std::fabs(t0.angles[pip].flexion_deg - t1.angles[pip].flexion_deg), 5.0);
  solver.Solve(Sense(layout, t0));
  SensorFrame f = Sense(layout, t1);
  const int sensor = 5;  // index intermediate phalanx in the default layout
  ASSERT_EQ(layout.sensors[sensor].joint, pip);
  f[sensor].valid = false;
  const SolvedPose p = solver.Solve(f);
  EXPECT_EQ(p.dropouts, 1u);
  EXPECT_NEAR(p.angles[pip].flexion_deg, t0.angles[pip].flexion_deg, 1e-4);          // held
  // The distal bone still follows its own sensor: relative to the held PIP it bends by what
  // the PIP really moved (the flexions add: all about the same axis), within its limits.
  const int dip = pip + 1;
  const double want = std::clamp(t1.angles[dip].flexion_deg + t1.angles[pip].flexion_deg - t0.angles[pip].flexion_deg, 0.0, 80.0);
  EXPECT_NEAR(p.angles[dip].flexion_deg, want, 1e-4);
}

TEST(PoseSolver, LimitsClampImpossibleReadings) {
  const HandSkeleton s = DefaultHandSkeleton();
  const SensorLayout layout = DefaultSensorLayout(s);
  PoseSolver solver(s, layout);
  HandAngles a{};
  a[JointIndex(Joint::MiddlePhalanxIntermediate)].flexion_deg = -40;  // hyperextended PIP (limit 0..110)
  const Truth t = Pose(s, a, {});
  const SolvedPose p = solver.Solve(Sense(layout, t));
  EXPECT_GE(p.clamped, 1u);
  EXPECT_NEAR(p.angles[JointIndex(Joint::MiddlePhalanxIntermediate)].flexion_deg, 0.0, 1e-6);
  EXPECT_TRUE(WithinLimits(p.angles));
}

TEST(PoseSolver, WristAndTipsSharesTheBendOverTheChain) {
  const HandSkeleton s = DefaultHandSkeleton();
  const SensorLayout layout = WristAndTipsLayout(s);
  PoseSolver solver(s, layout);
  HandAngles a{};
  const int first = FingerFirstJoint(Finger::Index);
  a[first + 1].flexion_deg = 30;
  a[first + 2].flexion_deg = 30;
  a[first + 3].flexion_deg = 20;  // DIP = 2/3 PIP: exactly the solver's coupling
  const Truth t = Pose(s, a, {});
  const SolvedPose p = solver.Solve(Sense(layout, t));
  for (int k = 1; k <= 3; ++k) EXPECT_NEAR(p.angles[first + k].flexion_deg, a[first + k].flexion_deg, 1e-4) << k;
  EXPECT_LT(AngleBetween(p.joints[first + 3].rotation, t.joints[first + 3].rotation), 1e-4);
}

TEST(PoseSolver, WristAndTipsFindsTheChainByInverseKinematics) {
  // Six sensors: the unsensored MCP and PIP angles come from where the distal joint is.
  const HandSkeleton s = DefaultHandSkeleton();
  const SensorLayout layout = WristAndTipsLayout(s);
  PoseSolver solver(s, layout);
  double worst_index_middle = 0, worst_other = 0;
  for (double t = 0.1; t < 3.0; t += 0.23) {
    const auto m = sim::EvaluateMotion("mixed", t);
    const Truth truth = Pose(s, m.angles, m.root);
    const SolvedPose p = solver.Solve(Sense(layout, truth));
    EXPECT_TRUE(WithinLimits(p.angles));
    for (int j = 1; j < kJointCount; ++j) {
      const double d = std::max(std::fabs(p.angles[j].flexion_deg - truth.angles[j].flexion_deg),
                                std::fabs(p.angles[j].abduction_deg - truth.angles[j].abduction_deg));
      const auto f = JointFinger(j);
      (f == Finger::Index || f == Finger::Middle ? worst_index_middle : worst_other) =
          std::max(f == Finger::Index || f == Finger::Middle ? worst_index_middle : worst_other, d);
    }
    // Each distal bone where its sensor says. Index and middle exactly; the thumb's IP only
    // flexes, so its nail turns with whatever CMC/MCP split the IK chose (position exact; up to
    // ~3 degrees about the pronated thumb axes of compute/joint_frames.h);
    // ring and little (metacarpal, MCP and PIP for one DIP position): the IK's split can leave
    // the DIP against a limit, a few degrees off its sensor.
    for (const SensorMount& mount : layout.sensors) {
      const RigidTransform want = Compose(Inverse(truth.root), truth.joints[mount.joint]);
      const auto f = JointFinger(mount.joint);
      const bool exact = !f || f == Finger::Index || f == Finger::Middle;
      const double mm = exact || f == Finger::Thumb ? 0.05 : 2.0;
      const double deg = exact ? 0.05 : f == Finger::Thumb ? 4.0 : 5.0;
      EXPECT_LT(glm::length(p.joints[mount.joint].translation - want.translation), mm) << kJointNames[mount.joint];
      EXPECT_LT(AngleBetween(p.joints[mount.joint].rotation, want.rotation), deg) << kJointNames[mount.joint];
    }
  }
  // Index and middle: three angles for three coordinates, exact. Thumb (four CMC/MCP angles
  // for one IP position) and ring/little (a flexing metacarpal too) are underdetermined.
  EXPECT_LT(worst_index_middle, 0.01);
  EXPECT_LT(worst_other, 15.0);
  std::printf("wrist-and-tips: worst joint angle error index/middle %.4f deg, thumb/ring/little %.2f deg\n",
              worst_index_middle, worst_other);
}

TEST(PoseSolver, UnsensoredDipFollowsPip) {
  const HandSkeleton s = DefaultHandSkeleton();
  SensorLayout layout = DefaultSensorLayout(s);
  const int dip = JointIndex(Joint::MiddlePhalanxDistal);
  std::erase_if(layout.sensors, [&](const SensorMount& m) { return m.joint == dip; });
  PoseSolver solver(s, layout);
  HandAngles a{};
  a[dip - 1].flexion_deg = 60;
  const SolvedPose p = solver.Solve(Sense(layout, Pose(s, a, {})));
  EXPECT_NEAR(p.angles[dip].flexion_deg, 40.0, 1e-4);
}

TEST(PoseSolver, CalibrationInTheReferencePoseFindsTheMounts) {
  const HandSkeleton s = DefaultHandSkeleton();
  const SensorLayout worn = DefaultSensorLayout(s);
  SensorLayout nominal = worn;  // what the solver is told: the index PIP's sensor sits 15 degrees off
  ASSERT_EQ(nominal.sensors[5].joint, JointIndex(Joint::IndexPhalanxIntermediate));
  nominal.sensors[5].offset.rotation = nominal.sensors[5].offset.rotation * glm::angleAxis(15 * kDeg, glm::dvec3(1, 0, 0));
  const RigidTransform root{{100, -50, 300}, glm::angleAxis(0.7, glm::normalize(glm::dvec3(1, -2, 1)))};
  const auto m = sim::EvaluateMotion("grasp", 1.1);
  const Truth posed = Pose(s, m.angles, root);
  const int pip = JointIndex(Joint::IndexPhalanxIntermediate);

  PoseSolver uncalibrated(s, nominal);
  EXPECT_GT(std::fabs(uncalibrated.Solve(Sense(worn, posed)).angles[pip].flexion_deg - m.angles[pip].flexion_deg), 10.0);

  PoseSolver solver(s, nominal);
  solver.Calibrate(Sense(worn, Pose(s, HandAngles{}, root)));
  const SolvedPose p = solver.Solve(Sense(worn, posed));
  EXPECT_NEAR(p.angles[pip].flexion_deg, m.angles[pip].flexion_deg, 1e-4);
  SensorFrame missing = Sense(worn, posed);
  missing[3].valid = false;
  EXPECT_THROW(solver.Calibrate(missing), PoseSolverError);
}

TEST(PoseSolver, RefusesLayoutsItCannotFollow) {
  const HandSkeleton s = DefaultHandSkeleton();
  SensorLayout tip = WristAndTipsLayout(s);
  tip.sensors[1].joint = JointIndex(Joint::ThumbTip);
  try {
    PoseSolver solver(s, tip);
    ADD_FAILURE() << "a sensor on a tip was accepted";
  } catch (const PoseSolverError& e) {
    EXPECT_NE(std::string(e.what()).find("thumb-tip"), std::string::npos) << e.what();
  }
  SensorLayout twice = DefaultSensorLayout(s);
  twice.sensors[2].joint = twice.sensors[1].joint;
  EXPECT_THROW(PoseSolver(s, twice), PoseSolverError);
}

TEST(PoseSolver, AnglesRoundTrip) {
  for (Handedness hand : {Handedness::Right, Handedness::Left}) {
    for (double f : {-20.0, 0.0, 45.0, 100.0}) {
      for (double ab : {-15.0, 0.0, 12.0}) {
        HandAngles a{};
        a[6] = {f, ab};
        std::array<glm::dquat, kJointCount> q;
        AnglesToLocalRotations(a, hand, q);
        const JointAngles back = LocalRotationToAngles(q[6], hand);
        EXPECT_NEAR(back.flexion_deg, f, 1e-9);
        EXPECT_NEAR(back.abduction_deg, ab, 1e-9);
      }
    }
  }
}

}  // namespace
}  // namespace handrig
