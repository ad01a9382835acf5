// Each landmark stage run alone (CPU references) on a generated hand with exact truth, its inputs
// built by the stages before it; and the stages chained by hand give the finder's answer exactly.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <numeric>
#include <string>
#include <vector>

#include "compute/frame.h"
#include "compute/landmark_finder.h"
#include "compute/landmark_stages/align.h"
#include "compute/landmark_stages/contact_web.h"
#include "compute/landmark_stages/finger_lines.h"
#include "compute/landmark_stages/finger_profiles.h"
#include "compute/landmark_stages/hand_boundary.h"
#include "compute/landmark_stages/joints.h"
#include "compute/landmark_stages/output.h"
#include "compute/landmark_stages/palm_side.h"
#include "compute/landmark_stages/plausibility.h"
#include "compute/landmark_stages/soft_peak.h"
#include "compute/landmark_stages/tips_and_webs.h"
#include "compute/landmark_stages/wrist.h"
#include "tools/synth/generate.h"

namespace handrig {
namespace {

using namespace stages;
using glm::dvec3;

constexpr double kDeg = 3.14159265358979323846 / 180.0;

// One right hand in the paper orientation (input = canonical frame, mm), and every stage's
// output in order, as the finder chains them (CPU).
struct Chain {
  synth::GeneratedHand hand;
  std::span<const float> positions;
  std::span<const uint32_t> indices;
  StagePasses passes;
  std::vector<std::string> notes;
  AlignOutput frame;
  WristOutput wrist;
  double mean_edge = 0;
  HandBoundaryOutput boundary;
  HugeVector<float> framed;
  TipsAndWebsOutput tips;
  FingerLinesOutput lines;
  glm::dmat4 to_frame{1.0};
  dvec3 centroid{0.0}, origin{0.0};
  std::array<dvec3, 5> bases{};
  bool right = false;
  FingerProfilesOutput profiles;
  std::array<FingerProfile, 5> fingers;
  JointsOutput joints;
  HandLandmarks landmarks;
  std::array<double, kJointCount> uncertainty{};

  // Truth in the paper frame the stages found (after the palm side where `turned`).
  dvec3 Truth(int joint, bool turned = true) const {
    return Apply(turned ? to_frame : wrist.to_frame, hand.truth->joints[joint]);
  }
  // A found joint's error along its bone (truth parent -> joint), as the README's table gives it.
  double Along(int joint, const dvec3& found) const {
    const int parent = kJointParents[joint];
    const dvec3 t = Truth(joint);
    if (parent < 0) return glm::length(found - t);
    return std::abs(glm::dot(found - t, glm::normalize(t - Truth(parent))));
  }
};

const LandmarkStrategy& kDefault = kDefaultStrategy;

std::unique_ptr<Chain> BuildChain() {
  auto c = std::make_unique<Chain>();
  synth::HandParams p;
  p.target_vertices = 80'000;
  p.spread_deg = 8;
  p.seed = 5;
  c->hand = synth::GenerateHand(p);
  c->positions = c->hand.mesh.positions;
  c->indices = c->hand.mesh.indices;
  c->passes.device_ms = nullptr;
  AlignJob{c->positions, c->indices, FrameChoice::Auto, std::nullopt, &c->passes, &c->frame, &c->notes}.Run();
  WristJob{c->positions, c->frame.to_frame, FrameChoice::Auto, &kDefault, &c->passes, &c->wrist}.Run();
  c->mean_edge = MeanEdgeLength(c->positions, c->indices, c->frame.mm_per_unit, 0);
  HandBoundaryJob{c->positions,         c->wrist.to_frame,   c->wrist.origin,    c->wrist.wrist_z, c->wrist.centroid.x,
                  c->wrist.fit.breadth, c->wrist.fit.knee_z, c->wrist.fit.tip_z, c->mean_edge,     &kDefault,
                  &c->passes,           &c->boundary}
      .Run();
  c->framed.resize(c->positions.size());
  FramePositions(c->positions, c->wrist.to_frame, 0, c->framed);
  TipsAndWebsJob{c->framed,
                 c->indices,
                 c->boundary.norms,
                 c->boundary.envelope,
                 c->boundary.envelope_vertex,
                 c->boundary.key,
                 c->boundary.key_min,
                 c->boundary.key_max,
                 c->wrist.origin,
                 c->wrist.wrist_z,
                 &kDefault,
                 &c->tips,
                 &c->notes}
      .Run();
  FingerLinesJob{c->framed, c->tips.tips, c->tips.roots, &kDefault, &c->lines, &c->notes, &c->tips.free_parts, &c->tips.tip_points}.Run();
  c->to_frame = c->wrist.to_frame;
  c->centroid = c->wrist.centroid;
  c->origin = c->wrist.origin;
  c->bases = c->lines.bases;
  PalmSideJob{c->tips.tips, c->lines.roots, std::nullopt, FrameChoice::Auto, c->framed, &c->to_frame,
              &c->centroid, &c->origin,     &c->bases,    &c->boundary,      &c->right, &c->notes, 0, &c->tips.tip_points}
      .Run();
  FingerProfilesJob{c->positions, c->framed,    c->to_frame, c->tips.tips, c->lines.roots,
                    c->bases,     c->mean_edge, &kDefault,   &c->passes,   &c->profiles, &c->tips.tip_points}
      .Run();
  c->fingers = c->profiles.fingers;
  JointsJob{c->framed,
            c->indices,
            &c->fingers,
            c->tips.tips,
            c->wrist.hand_scale,
            c->wrist.fit.knee_z,
            c->wrist.fit.proximal_z,
            &c->wrist.fit.axial,
            &kDefault,
            &c->joints,
            &c->notes,
            &c->tips.tip_points,
            &c->lines.roots,
            &c->tips.free_parts}
      .Run();
  PlausibilityJob{&c->joints.joints, c->joints.wrist, c->profiles.bases, &c->fingers, &kDefault, &c->notes}.Run();
  OutputJob{c->framed,
            c->frame.units,
            c->right,
            c->to_frame,
            &c->joints.joints,
            c->joints.wrist,
            c->joints.wrist_from_proportions,
            c->lines.roots,
            c->profiles.bases,
            &c->fingers,
            &c->landmarks,
            &c->uncertainty}
      .Run();
  return c;
}

class LandmarkStages : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { chain_ = BuildChain().release(); }
  static void TearDownTestSuite() {
    delete chain_;
    chain_ = nullptr;
  }
  static const Chain& C() { return *chain_; }
  static Chain* chain_;
};
Chain* LandmarkStages::chain_ = nullptr;

TEST_F(LandmarkStages, AlignPointsZFromTheWristToTheTips) {
  const Chain& c = C();
  AlignOutput out;
  std::vector<std::string> notes;
  const AlignJob job{c.positions, c.indices, FrameChoice::Auto, std::nullopt, &c.passes, &out, &notes};
  ASSERT_TRUE(job.Validate());
  job.Run();
  EXPECT_EQ(out.units, Units::Millimetres);
  EXPECT_EQ(out.mm_per_unit, 1.0);
  // The frame's z in input coordinates against the truth's wrist -> middle tip direction.
  const dvec3 z = glm::normalize(dvec3(out.to_frame[0][2], out.to_frame[1][2], out.to_frame[2][2]));
  const dvec3 truth = glm::normalize(c.hand.truth->joints[FingerTipJoint(Finger::Middle)] - c.hand.truth->joints[0]);
  EXPECT_LT(std::acos(std::clamp(glm::dot(z, truth), -1.0, 1.0)), 15.0 * kDeg);
}

TEST_F(LandmarkStages, WristKneeLiesNearTheTruthsWrist) {
  const Chain& c = C();
  WristOutput out;
  const WristJob job{c.positions, c.frame.to_frame, FrameChoice::Auto, &kDefault, &c.passes, &out};
  ASSERT_TRUE(job.Validate());
  job.Run();
  const dvec3 truth = Apply(out.to_frame, c.hand.truth->joints[0]);
  EXPECT_LT(std::abs(out.fit.knee_z - truth.z), 10.0);
  EXPECT_LT(glm::length(out.wrist - truth), 15.0);
  EXPECT_EQ(out.wrist_z, out.fit.knee_z);               // the default strategy removes the forearm
  EXPECT_EQ(glm::length(out.origin - out.wrist), 0.0);  // and puts the origin at the wrist
  EXPECT_GT(out.fit.tip_z, out.fit.knee_z + 120.0);
  EXPECT_NEAR(out.hand_scale, (out.fit.tip_z - out.fit.knee_z) / 185.0, 1e-12);
  // The paper strategy keeps the forearm in the centroid, puts its origin 4 cm from it, and takes
  // the Hand boundary of what lies distal of that origin.
  WristOutput paper;
  WristJob{c.positions, c.frame.to_frame, FrameChoice::Auto, &kPaperStrategy, &c.passes, &paper}.Run();
  EXPECT_EQ(paper.wrist_z, paper.origin.z);
  EXPECT_NEAR(glm::length(paper.origin - (paper.centroid - dvec3(0, 0, 40))), 0.0, 1e-12);
}

TEST_F(LandmarkStages, HandBoundaryHoldsTheLargestNormPerBin) {
  const Chain& c = C();
  HandBoundaryOutput out;
  const HandBoundaryJob job{c.positions,        c.wrist.to_frame,    c.wrist.origin,     c.wrist.wrist_z,
                            c.wrist.centroid.x, c.wrist.fit.breadth, c.wrist.fit.knee_z, c.wrist.fit.tip_z,
                            c.mean_edge,        &kDefault,           &c.passes,          &out};
  ASSERT_TRUE(job.Validate());
  job.Run();
  EXPECT_EQ(out.key, EnvelopeKey::Angle);
  ASSERT_EQ(out.norms.size(), c.positions.size() / 3);
  ASSERT_GE(out.envelope.size(), 256u);
  size_t filled = 0;
  for (size_t b = 0; b < out.envelope.size(); ++b) {
    if (out.envelope[b] < 0) continue;
    ++filled;
    ASSERT_LT(out.envelope_vertex[b], out.norms.size());
    EXPECT_EQ(out.envelope[b], out.norms[out.envelope_vertex[b]]) << "bin " << b;
  }
  EXPECT_GT(filled, out.envelope.size() / 4);
}

TEST_F(LandmarkStages, TipsAndWebsFindFiveTipsNearTheTruth) {
  const Chain& c = C();
  HandBoundaryOutput boundary = c.boundary;  // the job fills the envelope's dips in place
  TipsAndWebsOutput out;
  std::vector<std::string> notes;
  const TipsAndWebsJob job{c.framed,
                           c.indices,
                           boundary.norms,
                           boundary.envelope,
                           boundary.envelope_vertex,
                           boundary.key,
                           boundary.key_min,
                           boundary.key_max,
                           c.wrist.origin,
                           c.wrist.wrist_z,
                           &kDefault,
                           &out,
                           &notes};
  ASSERT_TRUE(job.Validate());
  job.Run();
  EXPECT_GE(out.surface_extrema_ms, 0.0);  // the surface's merge tree gave them
  for (int f = 0; f < 5; ++f) {
    const dvec3 tip = Framed(c.framed, out.tips[f]);
    const dvec3 truth = c.Truth(FingerTipJoint(static_cast<Finger>(f)), false);
    // The farthest point from the wrist; the joints stage moves it along the distal phalanx.
    EXPECT_LT(glm::length(tip - truth), 4.0) << kFingerNames[f];
    EXPECT_NE(out.roots[f][0], out.roots[f][1]) << kFingerNames[f];
  }
  for (int f = 0; f < 4; ++f)
    EXPECT_EQ(out.roots[f][1], out.roots[f + 1][0]) << "the web between fingers " << f << ", " << f + 1;
}

TEST_F(LandmarkStages, FingerLinesStartBetweenTheRootsBelowTheTips) {
  const Chain& c = C();
  FingerLinesOutput out;
  const FingerLinesJob job{c.framed, c.tips.tips, c.tips.roots, &kDefault, &out, nullptr};
  ASSERT_TRUE(job.Validate());
  job.Run();
  const double hand_length = c.wrist.fit.tip_z - c.wrist.fit.knee_z;
  for (int f = 0; f < 5; ++f) {
    const double line = glm::length(Framed(c.framed, c.tips.tips[f]) - out.bases[f]);
    EXPECT_GT(line, 0.15 * hand_length) << kFingerNames[f];
    EXPECT_LT(line, 0.6 * hand_length) << kFingerNames[f];
  }
  // The paper strategy keeps the roots' midpoints and the vertex-count roots.
  FingerLinesOutput paper;
  FingerLinesJob{c.framed, c.tips.tips, c.tips.roots, &kPaperStrategy, &paper, nullptr}.Run();
  for (int f = 0; f < 5; ++f) {
    EXPECT_EQ(paper.roots[f], c.tips.roots[f]);
    const dvec3 mid = 0.5 * (Framed(c.framed, c.tips.roots[f][0]) + Framed(c.framed, c.tips.roots[f][1]));
    EXPECT_EQ(glm::length(paper.bases[f] - mid), 0.0);
  }
}

TEST_F(LandmarkStages, PalmSideTellsARightHandAndTurnsEverythingWithTheFrame) {
  const Chain& c = C();
  EXPECT_TRUE(c.right);
  // A right hand in the paper frame has its thumb at +x and its palm at -y.
  EXPECT_GT(Framed(c.framed, c.tips.tips[0]).x, Framed(c.framed, c.tips.tips[2]).x);
  // The fingers flex towards the palm: the middle tip lies palmar (-y) of its MCP.
  EXPECT_LT(c.Truth(FingerTipJoint(Finger::Middle)).y, c.Truth(FingerFirstJoint(Finger::Middle) + 1).y);
  // Its paper-frame positions follow the (possibly turned) frame.
  for (uint32_t v : {0u, 1000u, 20000u}) {
    EXPECT_LT(glm::length(Framed(c.framed, v) - Apply(c.to_frame, Vertex(c.positions, v))), 1e-3) << v;
  }
  // The user's hand wins over the cues.
  HugeVector<float> framed(c.framed.begin(), c.framed.end());
  glm::dmat4 to_frame = c.to_frame;
  dvec3 centroid = c.centroid, origin = c.origin;
  std::array<dvec3, 5> bases = c.bases;
  HandBoundaryOutput boundary = c.boundary;
  bool right = true;
  const PalmSideJob job{c.tips.tips, c.lines.roots, Handedness::Left, FrameChoice::Auto, framed, &to_frame,
                        &centroid,   &origin,       &bases,           &boundary,         &right, nullptr};
  ASSERT_TRUE(job.Validate());
  job.Run();
  EXPECT_FALSE(right);
}

TEST_F(LandmarkStages, FingerProfilesGiveFiveProfilesWithBins) {
  const Chain& c = C();
  FingerProfilesOutput out;
  const FingerProfilesJob job{c.positions, c.framed,    c.to_frame, c.tips.tips, c.lines.roots,
                              c.bases,     c.mean_edge, &kDefault,  &c.passes,   &out};
  ASSERT_TRUE(job.Validate());
  job.Run();
  for (int f = 0; f < 5; ++f) {
    const FingerProfile& fp = out.fingers[f];
    ASSERT_GE(fp.bins, 64u) << kFingerNames[f];
    ASSERT_EQ(fp.count.size(), fp.bins);
    ASSERT_EQ(fp.t_max.size(), fp.bins);
    uint32_t occupied = 0;
    for (uint32_t b = 0; b < fp.bins; ++b) {
      if (fp.count[b]) {
        ++occupied;
        EXPECT_GE(fp.t_max[b], fp.t_min[b]);
      }
    }
    EXPECT_GT(occupied, fp.bins / 3) << kFingerNames[f];
    EXPECT_NEAR(glm::length(glm::dvec3(fp.axis.axis)), 1.0, 1e-5);
    // The axis runs from the base towards the tip.
    EXPECT_GT(glm::dot(Framed(c.framed, c.tips.tips[f]) - dvec3(fp.axis.origin), dvec3(fp.axis.axis)), 20.0)
        << kFingerNames[f];
  }
}

// Five capped tubes along z; the thumb (finger 0) 11 mm in radius, wider than the lateral limit
// its roots' 10 mm gap gives (9 mm), and its line started 6 mm beside its axis: every section of
// its free part reaches the limit on that side. The refit still finds the tube's centre line
// from the sections' other side (before: no section had a centre, and the line stayed off).
TEST(LandmarkStageFingerProfiles, RefitFindsTheCentreOfAFingerWiderThanItsLateralLimit) {
  std::vector<float> v;
  std::array<uint32_t, 5> tips{};
  std::array<std::array<uint32_t, 2>, 5> roots{};
  std::array<dvec3, 5> bases{};
  constexpr double kLength = 60.0, kOffset = 12.0;
  auto add = [&](double x, double y, double z) {
    v.insert(v.end(), {float(x), float(y), float(z)});
    return static_cast<uint32_t>(v.size() / 3 - 1);
  };
  for (int f = 0; f < 5; ++f) {
    const double cx = 40.0 * f, r = f == 0 ? 10.0 : 8.0;
    for (double z = 0; z <= kLength + 1e-9; z += 0.5) {
      for (int k = 0; k < 96; ++k) add(cx + r * std::cos(k * 3.75 * kDeg), r * std::sin(k * 3.75 * kDeg), z);
    }
    for (double el = 5; el < 90; el += 5) {  // the cap
      const double ring = r * std::cos(el * kDeg), h = r * std::sin(el * kDeg);
      for (int k = 0; k < 96; ++k) add(cx + ring * std::cos(k * 3.75 * kDeg), ring * std::sin(k * 3.75 * kDeg), kLength + h);
    }
    tips[f] = add(cx, 0, kLength + r);
    const double bx = f == 0 ? cx + kOffset : cx;
    roots[f] = {add(bx - 5, 0, 0), add(bx + 5, 0, 0)};
    bases[f] = dvec3(bx, 0, 0);
  }
  StagePasses passes;
  FingerProfilesOutput out;
  const FingerProfilesJob job{v, v, glm::dmat4(1.0), tips, roots, bases, 0.6, &kDefault, &passes, &out};
  ASSERT_TRUE(job.Validate());
  job.Run();
  for (int f = 0; f < 5; ++f) {
    const ProfileAxis& ax = out.fingers[f].axis;
    EXPECT_GT(ax.axis.z, 0.9995) << kFingerNames[f] << ": " << ax.axis.x << " " << ax.axis.y;
    EXPECT_NEAR(out.bases[f].x, 40.0 * f, 1.0) << kFingerNames[f];
    EXPECT_NEAR(out.bases[f].y, 0.0, 1.0) << kFingerNames[f];
  }
}

TEST_F(LandmarkStages, JointsLieWithinTheTolerancesOfTheirSources) {
  const Chain& c = C();
  std::array<FingerProfile, 5> fingers = c.profiles.fingers;
  JointsOutput out;
  const JointsJob job{c.framed,
                      c.indices,
                      &fingers,
                      c.tips.tips,
                      c.wrist.hand_scale,
                      c.wrist.fit.knee_z,
                      c.wrist.fit.proximal_z,
                      &c.wrist.fit.axial,
                      &kDefault,
                      &out,
                      nullptr};
  ASSERT_TRUE(job.Validate());
  job.Run();
  // The README's targets (issue 11): tips 1.5 mm in 3-D, DIP/PIP/IP 3 mm and MCPs 5 mm along
  // the finger; the wrist (from the knee) within the generator rows' worst, 4 mm, with margin.
  for (int f = 0; f < 5; ++f) {
    const Finger finger = static_cast<Finger>(f);
    const int first = FingerFirstJoint(finger);
    const int tip = FingerTipJoint(finger);
    EXPECT_LT(glm::length(out.joints[f][3] - c.Truth(tip)), 1.5) << kFingerNames[f] << " tip";
    EXPECT_LT(c.Along(f == 0 ? first + 2 : first + 3, out.joints[f][2]), 3.0) << kFingerNames[f] << " DIP/IP";
    if (f == 0) {
      EXPECT_LT(c.Along(first + 1, out.joints[f][1]), 5.0) << "thumb MCP";
    } else {
      EXPECT_LT(c.Along(first + 2, out.joints[f][1]), 3.0) << kFingerNames[f] << " PIP";
      EXPECT_LT(c.Along(first + 1, out.joints[f][0]), 5.0) << kFingerNames[f] << " MCP";
    }
    EXPECT_LT(fingers[f].joint_s[0], fingers[f].joint_s[1]);
    EXPECT_LT(fingers[f].joint_s[2], fingers[f].joint_s[3]);
  }
  EXPECT_LT(glm::length(out.wrist - c.Truth(0)), 6.0);
}

TEST_F(LandmarkStages, PlausibilityRefusesATipAtTheWristAndNotesAPaperModeStep) {
  const Chain& c = C();
  const PlausibilityJob ok{&c.joints.joints, c.joints.wrist, c.profiles.bases, &c.fingers, &kDefault, nullptr};
  ASSERT_TRUE(ok.Validate());
  EXPECT_NO_THROW(ok.Run());
  auto joints = c.joints.joints;
  joints[3][3] = c.joints.wrist + dvec3(0, 0, 5);
  const PlausibilityJob bad{&joints, c.joints.wrist, c.profiles.bases, &c.fingers, &kDefault, nullptr};
  try {
    bad.Run();
    FAIL() << "a ring tip at the wrist's level was accepted";
  } catch (const HandError& e) {
    EXPECT_NE(std::string(e.what()).find("the ring finger's tip lies at the wrist's level"), std::string::npos) << e.what();
  }
  // A finger too long for the hand: refused by default, a note naming the step in paper mode.
  std::array<dvec3, 5> bases = c.profiles.bases;
  bases[1] = bases[1] - dvec3(0, 0, 120);
  EXPECT_THROW((PlausibilityJob{&c.joints.joints, c.joints.wrist, bases, &c.fingers, &kDefault, nullptr}.Run()),
               HandError);
  std::vector<std::string> notes;
  EXPECT_NO_THROW(
      (PlausibilityJob{&c.joints.joints, c.joints.wrist, bases, &c.fingers, &kPaperStrategy, &notes}.Run()));
  ASSERT_FALSE(notes.empty());
  EXPECT_NE(notes[0].find("paper step 1.4"), std::string::npos) << notes[0];
  // The middle finger's line much shorter than another's (its "tip" a curled finger's knuckle, as
  // on a fist with the index pointing): refused by default, noted in paper mode.
  std::array<dvec3, 5> knuckle = c.profiles.bases;
  knuckle[2] = c.joints.joints[2][3] - 0.4 * (c.joints.joints[2][3] - knuckle[2]);
  try {
    PlausibilityJob{&c.joints.joints, c.joints.wrist, knuckle, &c.fingers, &kDefault, nullptr}.Run();
    FAIL() << "a middle finger 0.4 times its length was accepted";
  } catch (const HandError& e) {
    EXPECT_NE(std::string(e.what()).find("times as long as the middle finger"), std::string::npos) << e.what();
  }
  std::vector<std::string> knuckle_notes;
  EXPECT_NO_THROW(
      (PlausibilityJob{&c.joints.joints, c.joints.wrist, knuckle, &c.fingers, &kPaperStrategy, &knuckle_notes}.Run()));
  ASSERT_FALSE(knuckle_notes.empty());
  EXPECT_NE(knuckle_notes.back().find("times as long as the middle finger"), std::string::npos) << knuckle_notes.back();
  // Two joints closer than a bone can be (the paper's Finger boundary with fewer extrema than
  // joints): refused by name in either mode, not left to fail in the rig.
  auto close = c.joints.joints;
  close[4][2] = close[4][1] + dvec3(0, 0, 0.3);
  for (const LandmarkStrategy* strategy : {&kDefault, &kPaperStrategy}) {
    try {
      PlausibilityJob{&close, c.joints.wrist, c.profiles.bases, &c.fingers, strategy, nullptr}.Run();
      FAIL() << "a little finger with its PIP on its DIP was accepted";
    } catch (const HandError& e) {
      EXPECT_NE(std::string(e.what()).find("the little finger's PIP and DIP lie 0.30 mm apart"), std::string::npos) << e.what();
      if (strategy == &kPaperStrategy) {
        EXPECT_NE(std::string(e.what()).find("paper step 2.4"), std::string::npos) << e.what();
      }
    }
  }
}

// A finger's distal part as wide as it is long (a finger touching its neighbour up to near its
// tip): its principal axis lies across the finger, and the refit keeps the line towards the web
// instead; a part longer than wide is refitted, turning from that line to its own axis.
TEST(LandmarkStageDistalAxis, KeepsTheLineOnAPartAsWideAsLong) {
  auto box = [](double hx, double hy, double hz) {
    std::vector<float> v;
    for (double x = -hx; x <= hx + 1e-9; x += 0.5) {
      for (double y = -hy; y <= hy + 1e-9; y += 0.5) {
        for (double z = 0; z <= hz + 1e-9; z += 0.5) v.insert(v.end(), {float(x), float(y), float(z)});
      }
    }
    return v;
  };
  auto all = [](const std::vector<float>& v) {
    std::vector<uint32_t> idx(v.size() / 3);
    for (uint32_t i = 0; i < idx.size(); ++i) idx[i] = i;
    return idx;
  };
  std::array<dvec3, 5> tips;
  for (int f = 0; f < 5; ++f) tips[f] = dvec3(100.0 * (f + 1), 0, 0);
  dvec3 centre;
  // 14 x 12 x 8 mm: widest across (x), but barely (sd 4.0 against 3.5).
  const std::vector<float> stub = box(7, 6, 8);
  tips[0] = dvec3(0, 0, 8);
  const dvec3 kept = DistalAxis(stub, tips, 0, dvec3(0, 0, -30), 20.0, &centre, all(stub));
  EXPECT_GT(kept.z, 0.99) << kept.x << " " << kept.y << " " << kept.z;
  // 10 x 8 x 30 mm along z, the line towards the web 31 degrees off: refitted to z.
  const std::vector<float> finger = box(5, 4, 30);
  tips[0] = dvec3(0, 0, 30);
  const dvec3 refit = DistalAxis(finger, tips, 0, dvec3(-30, 0, -20), 40.0, &centre, all(finger));
  EXPECT_GT(refit.z, 0.999) << refit.x << " " << refit.y << " " << refit.z;
}

TEST_F(LandmarkStages, ChainedByHandTheStagesGiveTheFindersAnswer) {
  const Chain& c = C();
  LandmarkFinder finder(nullptr);
  const LandmarkResult r = finder.Find(c.positions, c.indices, {});
  for (int j = 0; j < kJointCount; ++j) {
    EXPECT_EQ(r.landmarks.joints[j], c.landmarks.joints[j]) << kJointNames[j];
    EXPECT_EQ(r.diagnostics.uncertainty_mm[j], c.uncertainty[j]) << kJointNames[j];
  }
  EXPECT_EQ(r.landmarks.hand, Handedness::Right);
  EXPECT_EQ(r.diagnostics.notes, c.notes);
  EXPECT_EQ(r.landmarks.measurements_mm, c.landmarks.measurements_mm);
}

TEST(LandmarkStageJobs, ValidateNamesTheInputAtFault) {
  const std::vector<float> three(9, 1.0f), two_and_a_bit(7, 1.0f);
  StagePasses passes;
  AlignOutput align_out;
  EXPECT_EQ((AlignJob{{}, {}, FrameChoice::Auto, std::nullopt, &passes, &align_out}.Validate().why),
            "positions: 0 floats, not one or more xyz triples");
  EXPECT_EQ((AlignJob{two_and_a_bit, {}, FrameChoice::Auto, std::nullopt, &passes, &align_out}.Validate().why),
            "positions: 7 floats, not one or more xyz triples");
  EXPECT_EQ((AlignJob{three, {}, FrameChoice::Auto, std::nullopt, &passes, nullptr}.Validate().why), "output: none");
  EXPECT_TRUE((AlignJob{three, {}, FrameChoice::Auto, std::nullopt, &passes, &align_out}.Validate()));
  const std::vector<uint32_t> half_triangle = {0, 1};
  EXPECT_EQ((AlignJob{three, half_triangle, FrameChoice::Auto, std::nullopt, &passes, &align_out}.Validate().why),
            "indices: 2, not whole triangles");

  WristOutput wrist_out;
  EXPECT_EQ((WristJob{three, glm::dmat4(1.0), FrameChoice::Auto, nullptr, &passes, &wrist_out}.Validate().why), "strategy: none");
  EXPECT_TRUE((WristJob{three, glm::dmat4(1.0), FrameChoice::Auto, &kDefault, &passes, &wrist_out}.Validate()));

  HandBoundaryOutput boundary;
  HandBoundaryJob hb{three, glm::dmat4(1.0)};
  hb.strategy = &kDefault;
  hb.passes = &passes;
  hb.output = &boundary;
  EXPECT_TRUE(hb.Validate());
  hb.mean_edge = 0;
  EXPECT_EQ(hb.Validate().why, "mean_edge: 0.000000, not > 0");

  std::vector<float> envelope(8, 1.0f);
  const std::vector<uint32_t> envelope_vertex(7, 0);
  TipsAndWebsOutput tips;
  TipsAndWebsJob tw{three, {}, {}, envelope, envelope_vertex};
  tw.strategy = &kDefault;
  tw.output = &tips;
  EXPECT_EQ(tw.Validate().why, "envelope_vertex: 7 for 8 bins");  // envelope and its vertices differ in length
  const std::vector<uint32_t> envelope_vertex8(8, 0);
  tw.envelope_vertex = envelope_vertex8;
  EXPECT_TRUE(tw.Validate());
  const std::vector<float> norms(2, 0.0f);
  tw.norms = norms;
  EXPECT_EQ(tw.Validate().why, "norms: 2 for 3 vertices");  // norms for another mesh

  FingerLinesOutput lines;
  FingerLinesJob fl{three};
  fl.strategy = &kDefault;
  fl.output = &lines;
  EXPECT_TRUE(fl.Validate());
  fl.tips[2] = 3;  // beyond the 3 vertices
  EXPECT_EQ(fl.Validate().why, "tips: finger 2's is vertex 3 of 3");

  FingerProfilesOutput profiles;
  FingerProfilesJob fp{two_and_a_bit, three};
  fp.strategy = &kDefault;
  fp.passes = &passes;
  fp.output = &profiles;
  EXPECT_EQ(fp.Validate().why, "positions: 7 floats, framed 9");  // positions and paper-frame positions differ
  fp.positions = three;
  EXPECT_TRUE(fp.Validate());

  std::array<FingerProfile, 5> fingers;
  Axial axial;
  JointsOutput joints;
  JointsJob jj{three, {}, &fingers};
  jj.axial = &axial;
  jj.strategy = &kDefault;
  jj.output = &joints;
  EXPECT_EQ(jj.Validate().why, "fingers: finger 0's profile has 0 bins, not >= 3");  // profiles without bins
  for (FingerProfile& f : fingers) {
    f.bins = 64;
    f.t_max = f.t_min = f.w_max = f.w_min = std::vector<float>(64, 0.0f);
    f.count = std::vector<uint32_t>(64, 0);
  }
  EXPECT_TRUE(jj.Validate());
  fingers[4].count.pop_back();
  EXPECT_EQ(jj.Validate().why, "fingers: finger 4's profile arrays are not one per bin (64)");

  EXPECT_EQ((PlausibilityJob{}.Validate().why), "joints: none");
  EXPECT_EQ((PalmSideJob{}.Validate().why), "framed: 0 floats, not one or more xyz triples");
  EXPECT_EQ((OutputJob{}.Validate().why), "framed: 0 floats, not one or more xyz triples");
}


// Two fingers pressed together (tubes of radius 8 mm, 15 mm apart: fused along a seam) on a
// palm (a slab 28 mm thick that ends at z = 60): sampled surfaces, in the paper frame. The web
// below their contact is where the seam's section thickens to the palm's: at the palm's top.
std::vector<float> FusedFingersOnAPalm(double gap_mm = 0.0) {
  std::vector<float> p;
  auto add = [&](double x, double y, double z) {
    p.push_back(static_cast<float>(x));
    p.push_back(static_cast<float>(y));
    p.push_back(static_cast<float>(z));
  };
  const double r = 8.0, cx = 7.5 + 0.5 * gap_mm;  // centres at +-cx: 1 mm of overlap without a gap
  auto inside_tube = [&](double x, double y, double z, double c) {
    return z >= 60 && z <= 140 && (x - c) * (x - c) + y * y < r * r - 1e-9;
  };
  for (double z = 60.0; z <= 140.0; z += 0.4) {
    for (int k = 0; k < 160; ++k) {
      const double a = 2 * 3.14159265358979 * k / 160;
      for (double c : {-cx, cx}) {
        const double x = c + r * std::cos(a), y = r * std::sin(a);
        if (!inside_tube(x, y, z, -c)) add(x, y, z);
      }
    }
  }
  for (double c : {-cx, cx}) {  // caps
    for (double t = 0.05; t < 1.0; t += 0.05) {
      for (int k = 0; k < 80; ++k) {
        const double a = 2 * 3.14159265358979 * k / 80, rr = r * std::sqrt(1 - t * t);
        add(c + rr * std::cos(a), rr * std::sin(a), 140 + r * t);
      }
    }
  }
  for (double z = 0.0; z <= 60.0; z += 0.4) {  // the palm's faces and sides
    for (double x = -40.0; x <= 40.0; x += 0.4) {
      add(x, -14.0, z);
      add(x, 14.0, z);
    }
    for (double y = -14.0; y <= 14.0; y += 0.4) {
      add(-40.0, y, z);
      add(40.0, y, z);
    }
  }
  for (double x = -40.0; x <= 40.0; x += 0.4) {  // the palm's top, outside the fingers
    for (double y = -14.0; y <= 14.0; y += 0.4) {
      if (!inside_tube(x, y, 60.0, -cx) && !inside_tube(x, y, 60.0, cx)) add(x, y, 60.0);
    }
  }
  return p;
}

// The vertex of `framed` nearest q.
uint32_t NearestPoint(std::span<const float> framed, const dvec3& q) {
  uint32_t best = 0;
  for (uint32_t i = 0; i < framed.size() / 3; ++i) {
    if (glm::length(Framed(framed, i) - q) < glm::length(Framed(framed, best) - q)) best = i;
  }
  return best;
}

// The contact query for FusedFingersOnAPalm's two fingers (positions 1 and 2 of the row).
ContactWebQuery FusedFingersQuery(std::span<const float> framed) {
  auto nearest = [&](const dvec3& q) { return NearestPoint(framed, q); };
  ContactWebQuery q;
  q.tips = {nearest({-30, 0, 100}), nearest({-7.5, 0, 148}), nearest({7.5, 0, 148}), nearest({30, 0, 100}),
            nearest({40, 0, 50})};
  q.a = 1;
  q.b = 2;
  q.contact = nearest({0, 0, 139.5});  // the seam's distal end: where the two caps meet
  q.origin = dvec3(0, 0, -60);
  q.hand_scale_mm = 200;
  q.band_mm = 0.5;
  return q;
}

TEST(ContactWeb, FusedFingersHaveTheirWebWhereTheSeamMeetsThePalm) {
  const std::vector<float> framed = FusedFingersOnAPalm(0.0);
  const size_t n = framed.size() / 3;
  const ContactWebQuery q = FusedFingersQuery(framed);
  const uint32_t web = WebBelowContact(framed, q);
  ASSERT_NE(web, UINT32_MAX);
  const dvec3 w = Framed(framed, web);
  EXPECT_NEAR(w.z, 60.0, 3.0) << w.x << " " << w.y;
  EXPECT_LT(std::abs(w.x), 1.0);

  // The same fingers not reaching a palm within the search's reach: no web below the contact.
  std::vector<float> no_palm;
  for (size_t i = 0; i < n; ++i) {
    if (framed[3 * i + 2] > 60.5f) no_palm.insert(no_palm.end(), framed.begin() + 3 * i, framed.begin() + 3 * i + 3);
  }
  ContactWebQuery q2 = q;
  auto nearest2 = [&](const dvec3& t) { return NearestPoint(no_palm, t); };
  q2.tips = {nearest2({-7.5, 0, 70}), nearest2({-7.5, 0, 148}), nearest2({7.5, 0, 148}), nearest2({7.5, 0, 70}),
             nearest2({0, 0, 100})};
  q2.contact = nearest2({0, 0, 139.5});
  EXPECT_EQ(WebBelowContact(no_palm, q2), UINT32_MAX);
  q2.a = q2.b = 1;
  EXPECT_EQ(WebBelowContact(no_palm, q2), UINT32_MAX);  // one finger is not a pair
}

// The web below a contact is the highest vertex of the section's bin where the seam meets the
// palm; on a flat top many lie at one height (here mirrored about y = 0), and which of them is
// the web must not follow the file's vertex order (it took the lowest index among equals: 7 mm
// apart here, reversed).
TEST(ContactWeb, TheWebDoesNotFollowTheVertexOrder) {
  const std::vector<float> framed = FusedFingersOnAPalm(0.0);
  const size_t n = framed.size() / 3;
  // The same points in reverse order, and in a stride order (a permutation: the stride is
  // bumped until it is prime to n).
  std::vector<uint32_t> reversed(n), strided(n);
  for (size_t i = 0; i < n; ++i) reversed[i] = static_cast<uint32_t>(n - 1 - i);
  size_t stride = 7919;
  while (std::gcd(stride, n) != 1) ++stride;
  for (size_t i = 0; i < n; ++i) strided[i] = static_cast<uint32_t>((i * stride) % n);
  for (const auto* order : {&reversed, &strided}) {
    std::vector<float> permuted(framed.size());
    std::vector<uint32_t> new_index(n);
    for (size_t i = 0; i < n; ++i) {
      const uint32_t from = (*order)[i];
      std::copy_n(framed.begin() + 3 * from, 3, permuted.begin() + 3 * i);
      new_index[from] = static_cast<uint32_t>(i);
    }
    const ContactWebQuery q = FusedFingersQuery(framed);
    ContactWebQuery qp = q;
    for (int g = 0; g < 5; ++g) qp.tips[g] = new_index[q.tips[g]];
    qp.contact = new_index[q.contact];
    const uint32_t web = WebBelowContact(framed, q), web_p = WebBelowContact(permuted, qp);
    ASSERT_NE(web, UINT32_MAX);
    ASSERT_NE(web_p, UINT32_MAX);
    const dvec3 a = Framed(framed, web), b = Framed(permuted, web_p);
    // Within the points' spacing (0.4 mm): equals may remain, but side by side.
    EXPECT_LT(glm::length(a - b), 0.5) << a.x << " " << a.y << " " << a.z << " vs " << b.x << " " << b.y << " " << b.z;
  }
}

// How many of the finder's notes say `what`.
int NotesSaying(const LandmarkResult& r, const std::string& what) {
  int n = 0;
  for (const std::string& note : r.diagnostics.notes) n += note.find(what) != std::string::npos;
  return n;
}

// Fingers pressed together (the generator's --touching: fused in the scan from the webs to the
// tips): the finder accepts the hand, takes each web where the seam meets the palm, and the
// tips and proximal phalanges' bases land near the truth.
TEST(TouchingFingers, AreAcceptedWithTheirWebsWhereTheSeamMeetsThePalm) {
  synth::HandParams p;
  p.touching = true;
  p.spread_deg = 0.0;
  p.length_mm = 200;
  p.smooth = true;
  p.forearm_mm = 10;
  p.seed = 1010;
  p.target_vertices = 150'000;
  const synth::GeneratedHand g = synth::GenerateHand(p);
  LandmarkFinder finder(nullptr);
  const LandmarkResult r = finder.Find(g.mesh.positions, g.mesh.indices, {});
  EXPECT_EQ(r.landmarks.hand, Handedness::Right);
  EXPECT_GE(NotesSaying(r, "two fingers touch"), 3);  // index-middle, middle-ring, ring-little
  for (int f = 0; f < 5; ++f) {
    const int tip = FingerTipJoint(static_cast<Finger>(f));
    EXPECT_LT(glm::length(r.landmarks.joints[tip] - g.truth->joints[tip]), 9.0) << kFingerNames[f];
  }
  for (int f = 1; f < 5; ++f) {  // the MCPs (proximal phalanx bases), along the finger
    const int mcp = FingerTipJoint(static_cast<Finger>(f)) - 3;
    const dvec3 t = g.truth->joints[mcp], bone = glm::normalize(g.truth->joints[mcp + 1] - t);
    EXPECT_LT(std::abs(glm::dot(r.landmarks.joints[mcp] - t, bone)), 15.0) << kFingerNames[f];
  }
}

// A bubble inside a finger (scanners' fusion leaves such closed shells where surfaces touch): a
// separate component whose maximum never merges, so its "persistence" is large. It is debris:
// the landmarks are those of the hand without it.
TEST(Debris, ASmallClosedShellInsideAFingerIsLeftOut) {
  synth::HandParams p;
  p.length_mm = 190;
  p.seed = 5;
  p.target_vertices = 60'000;
  const synth::GeneratedHand g = synth::GenerateHand(p);
  LandmarkFinder finder(nullptr);
  const LandmarkResult clean = finder.Find(g.mesh.positions, g.mesh.indices, {});
  std::vector<float> positions = g.mesh.positions;
  std::vector<uint32_t> indices = g.mesh.indices;
  const uint32_t base = static_cast<uint32_t>(positions.size() / 3);
  const dvec3 c = g.truth->joints[static_cast<int>(Joint::MiddlePhalanxIntermediate)];
  for (const dvec3& d : {dvec3(1, 1, 1), dvec3(1, -1, -1), dvec3(-1, 1, -1), dvec3(-1, -1, 1)}) {
    const dvec3 q = c + 1.5 * d;
    positions.insert(positions.end(), {float(q.x), float(q.y), float(q.z)});
  }
  indices.insert(indices.end(), {base, base + 1, base + 2, base, base + 3, base + 1, base, base + 2, base + 3,
                                 base + 1, base + 3, base + 2});
  const LandmarkResult r = finder.Find(positions, indices, {});
  EXPECT_EQ(NotesSaying(r, "debris"), 1);
  for (int f = 0; f < 5; ++f) {
    const int tip = FingerTipJoint(static_cast<Finger>(f));
    EXPECT_LT(glm::length(r.landmarks.joints[tip] - clean.landmarks.joints[tip]), 0.5) << kFingerNames[f];
  }
}

// A fingertip-like cap: vertices on a sphere of radius 8 mm over a 0.5 mm grid, the value of each
// its height. Two grid vertices nearest the apex are nudged so that they hold nearly equal
// heights, the first a few micrometres higher than the second.
struct Cap {
  std::vector<float> xyz;
  std::vector<uint32_t> all;
  std::vector<double> values;
  void Build(double nudge_mm) {
    xyz.clear();
    for (int i = -14; i <= 14; ++i) {
      for (int j = -14; j <= 14; ++j) {
        const double x = 0.5 * i + 0.25, y = 0.5 * j;  // the apex (0, 0) lies midway between two vertices
        if (x * x + y * y > 49.0) continue;
        xyz.insert(xyz.end(), {float(x), float(y), float(std::sqrt(64.0 - x * x - y * y))});
      }
    }
    const size_t n = xyz.size() / 3;
    // The two vertices at x = -0.25 and x = +0.25 (y = 0) are equally high; raise one by `nudge_mm`.
    for (size_t v = 0; v < n; ++v) {
      if (std::abs(xyz[3 * v + 1]) < 1e-6 && std::abs(xyz[3 * v] - 0.25f) < 1e-6) xyz[3 * v + 2] += float(nudge_mm);
    }
    all.resize(n);
    values.resize(n);
    for (size_t v = 0; v < n; ++v) all[v] = uint32_t(v), values[v] = xyz[3 * v + 2];
  }
  uint32_t Highest() const { return uint32_t(std::max_element(values.begin(), values.end()) - values.begin()); }
};

TEST(SoftPeak, LiesAtTheCapsApexAndMovesContinuouslyWhereTheHighestVertexJumps) {
  Cap a, b;
  a.Build(+0.002);  // the vertex at x = +0.25 is the highest
  b.Build(-0.002);  // the one at x = -0.25 is
  const dvec3 va = Vertex(a.xyz, a.Highest()), vb = Vertex(b.xyz, b.Highest());
  EXPECT_NEAR(glm::length(va - vb), 0.5, 1e-3);  // the arg-max jumps by the grid spacing
  const SoftPeak pa = SoftPeakOf(a.xyz, a.all, a.values, va, 5.0, 0.3);
  const SoftPeak pb = SoftPeakOf(b.xyz, b.all, b.values, vb, 5.0, 0.3);
  ASSERT_GT(pa.weight, 0);
  // At the apex (0, 0) laterally, just inside the cap; the peak is the largest height.
  EXPECT_LT(std::hypot(pa.mean.x, pa.mean.y), 0.05);
  EXPECT_LT(pa.mean.z, 8.0);
  EXPECT_GT(pa.mean.z, 7.5);
  EXPECT_NEAR(pa.peak, a.values[a.Highest()], 1e-12);
  // 4 um of change in one vertex moves the soft peak by about that, not by the spacing.
  EXPECT_LT(glm::length(pa.mean - pb.mean), 0.01);
  // Started from a vertex 2 mm off the apex, the recentring window still finds the apex.
  const SoftPeak off = SoftPeakOf(a.xyz, a.all, a.values, dvec3(2.0, 0.0, std::sqrt(60.0)), 5.0, 0.3, 4);
  EXPECT_LT(std::hypot(off.mean.x, off.mean.y), 0.05);
}

TEST(SoftPeak, VerticesNearAndWindowsBoundWhatCounts) {
  const std::vector<float> xyz = {0, 0, 0, 1, 0, 0, 3, 0, 0};
  const std::vector<dvec3> centres = {dvec3(0.0), dvec3(3.0, 0.0, 0.0)};
  const auto near = VerticesNear(xyz, centres, 1.5);
  ASSERT_EQ(near.size(), 2u);
  EXPECT_EQ(near[0], (std::vector<uint32_t>{0, 1}));
  EXPECT_EQ(near[1], (std::vector<uint32_t>{2}));
  EXPECT_DOUBLE_EQ(SmoothWindow(0.0), 1.0);
  EXPECT_DOUBLE_EQ(SmoothWindow(1.0), 0.0);
  EXPECT_DOUBLE_EQ(FlatWindow(2.0, 3.0, 4.0), 1.0);
  EXPECT_DOUBLE_EQ(FlatWindow(4.0, 3.0, 4.0), 0.0);
  EXPECT_NEAR(FlatWindow(3.5, 3.0, 4.0), 0.5, 1e-12);
  // No candidate inside the window: nothing (weight 0), the centre returned.
  const std::vector<uint32_t> far = {2};
  const std::vector<double> value = {1.0};
  const SoftPeak none = SoftPeakOf(xyz, far, value, dvec3(0.0), 1.0, 0.3);
  EXPECT_EQ(none.weight, 0.0);
  EXPECT_EQ(none.mean, dvec3(0.0));
}

}  // namespace
}  // namespace handrig
