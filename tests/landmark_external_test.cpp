// Landmarks on test hands from other sources than the generator (tools/testhands: MakeHuman's
// base human, IWER's WebXR poses, the WebXR Input Profiles' generic hand). The sets themselves are checked always; the issue 11
// targets are asserted as written (stability <= 0.1 mm, no refusals, tips <= 1.5 mm, joints
// within 3/5 mm along the finger). Where the current finder misses a target the test is
// DISABLED_ with the gap in its name and prints what it measures: run them with
// --gtest_also_run_disabled_tests; enable each once the finder meets it.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <ostream>
#include <tuple>
#include <vector>

#include "io/mesh/validate_mesh.h"
#include "tests/vulkan_test.h"
#include "tools/testkit/landmark_external.h"
#include "tools/synth/generate.h"
#include "tools/synth/loop_subdivision.h"
#include "tools/testhands/mesh_edit.h"
#include "tools/testhands/test_hand_sets.h"

namespace handrig {
namespace {

using test::VulkanTest;

// Issue 11's targets.
constexpr double kStabilityTargetMm = 0.1;  // renumbered + 5 um jitter, PLY/OBJ/STL
constexpr double kTipTargetMm = 1.5;        // 3-D, against the surface tip
constexpr double kDistalTargetMm = 3.0;     // DIP/PIP/IP along the finger
constexpr double kMcpTargetMm = 5.0;        // MCP along the finger

// Small hands (70k-150k vertices), each source open and capped, left and right, and IWER's
// point pose.
std::vector<testhands::HandSpec> SmallHands() {
  std::vector<testhands::HandSpec> out;
  testhands::IwerHandOptions a;
  a.pose = "relaxed";
  a.hand = Handedness::Right;
  a.forearm_mm = 40;
  a.target_vertices = 120'000;
  a.seed = 5;
  out.push_back({"iwer", "relaxed-right-open-f40", false, a});
  a.hand = Handedness::Left;
  a.capped = true;
  a.pinch = 0.3;
  a.seed = 6;
  out.push_back({"iwer", "relaxed0.3-left-capped-f40", false, a});
  a.pose = "point";  // three fingers curled into the palm
  a.pinch = 0;
  a.hand = Handedness::Right;
  a.capped = false;
  a.seed = 9;
  out.push_back({"iwer", "point-right-open-f40", false, a});
  testhands::MakeHumanHandOptions m;
  m.hand = Handedness::Right;
  m.forearm_mm = 40;
  m.subdivisions = 3;
  m.seed = 7;
  out.push_back({"makehuman", "right-open-f40-L3", false, m});
  m.hand = Handedness::Left;
  m.capped = true;
  m.paper_frame = true;
  m.seed = 8;
  out.push_back({"makehuman", "left-capped-f40-L3-paper", false, m});
  // The WebXR generic hand at 3 Loop levels (~70k vertices): cut open; capped flat in the paper
  // frame and posed by its own skin (fingers flexed 15 deg per joint, spread 5); its authored
  // closed forearm end in centimetres.
  testhands::WebXRHandOptions w;
  w.hand = Handedness::Right;
  w.forearm_mm = 10;
  w.subdivisions = 3;
  w.seed = 31;
  out.push_back({"webxr", "right-open-f10-L3", false, w});
  w.hand = Handedness::Left;
  w.forearm_mm = 5;
  w.capped = true;
  w.paper_frame = true;
  w.scale = 1.1;
  w.flex_deg = 15;
  w.spread_deg = 5;
  w.seed = 32;
  out.push_back({"webxr", "left-capped-f5-flex15-spread5-L3-paper", false, w});
  w.flex_deg = 0;
  w.spread_deg = 0;
  w.hand = Handedness::Right;
  w.forearm_mm = -1;  // the authored end
  w.capped = false;
  w.paper_frame = false;
  w.scale = 0.9;
  w.units = Units::Centimetres;
  w.seed = 33;
  out.push_back({"webxr", "right-authored-L3-cm", false, w});
  return out;
}

const testhands::TestHand& Hand(int i) {
  static std::vector<std::optional<testhands::TestHand>> cache(SmallHands().size());
  if (!cache[i]) cache[i] = testhands::BuildHand(SmallHands()[i]);
  return *cache[i];
}

std::string HandName(const ::testing::TestParamInfo<int>& info) {
  std::string n = SmallHands()[info.param].source + "_" + SmallHands()[info.param].name;
  for (char& c : n) {
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  }
  return n;
}

class ExternalHand : public VulkanTest, public ::testing::WithParamInterface<int> {
 protected:
  void SetUp() override {
    VulkanTest::SetUp();
    if (SmallHands()[GetParam()].source == "makehuman") {
      if (auto why = testhands::MakeHumanUnavailable()) GTEST_SKIP() << "MakeHuman hands: " << *why;
    }
  }
};

double MinVertexDistance(const io::Mesh& m, const glm::dvec3& p) {
  double best = INFINITY;
  for (size_t i = 0; i < m.vertex_count(); ++i) {
    best = std::min(best, glm::length(glm::dvec3(m.positions[3 * i], m.positions[3 * i + 1], m.positions[3 * i + 2]) - p));
  }
  return best;
}

// The test hand is what it claims to be: a valid mesh of the intended size, closed or cut
// once, tips on the surface, IWER's joints inside it and plausible by the bench's own rules.
TEST_P(ExternalHand, IsWellFormed) {
  const testhands::TestHand& h = Hand(GetParam());
  const double mm = MillimetresPerUnit(h.units);
  EXPECT_NO_THROW(io::ValidateMesh(h.mesh, h.name));
  EXPECT_GE(h.mesh.vertex_count(), h.source == "webxr" ? 60'000u : 80'000u);  // webxr: 1159 x 4^3, cut
  EXPECT_LE(h.mesh.vertex_count(), 250'000u);
  const auto loops = testhands::BoundaryLoops(h.mesh);
  EXPECT_EQ(loops.size(), h.capped ? 0u : 1u) << "capped scans are closed, open ones have one cut";
  for (int f = 0; f < kFingerCount; ++f) {
    EXPECT_LT(MinVertexDistance(h.mesh, h.surface_tips[f]) * mm, 1.0) << kFingerNames[f] << " surface tip off the surface";
  }
  // Hand length (wrist centre to the farthest fingertip in the paper frame; curled fingers
  // are shorter) in the adult range.
  double length = 0;
  for (int f = 1; f < kFingerCount; ++f) length = std::max(length, glm::dvec3(h.to_paper_frame * glm::dvec4(h.surface_tips[f], 1.0)).z);
  EXPECT_GT(length, 140.0);
  EXPECT_LT(length, 240.0);
  if (h.joints) {
    // The source's joints pass the bench's plausibility rules, but for known differences of
    // convention: WebXR's thumb-metacarpal joint sits ~13 mm distal of the anatomical CMC, so the
    // thumb's proximal phalanx is as long as its "metacarpal" (ratio ~1.0, published ~0.7); the
    // generic hand's little-finger metacarpal is short (42 mm: ratio 0.83, published at most
    // 0.81). Its tip joints lie inside the fingertips (distal bones of 12-15 mm, half the
    // published joint-to-fingertip lengths): checked with the surface tips, as handrig's tips are.
    std::array<glm::dvec3, kJointCount> joints = *h.joints;
    if (h.tip_joints_inside) {
      for (int f = 0; f < kFingerCount; ++f) joints[FingerTipJoint(static_cast<Finger>(f))] = h.surface_tips[f];
    }
    const bench::Plausibility p = bench::CheckPlausibility(h.mesh, joints);
    EXPECT_EQ(p.order_violations, 0);
    EXPECT_EQ(p.outside, 0);
    for (const std::string& note : p.notes) {
      const bool known = note.rfind("thumb: bone 2/1", 0) == 0 || (h.source == "webxr" && note.rfind("little: bone 2/1", 0) == 0);
      EXPECT_TRUE(known) << h.source << "'s own joints fail a plausibility rule: " << note;
    }
  }
}

// One stability check per hand and process, shared by the tests below (the first prints it).
const bench::StabilityReport& Stability(int i, engine::Context& ctx) {
  static std::vector<std::optional<bench::StabilityReport>> cache(SmallHands().size());
  if (!cache[i]) {
    const testhands::TestHand& h = Hand(i);
    LandmarkFinder finder(&ctx);
    cache[i] = bench::CheckStability(h.mesh, h.units, finder, {}, 11);
    const bench::StabilityReport& s = *cache[i];
    std::printf("[ measured ] %s/%s: base %s; max move %.3f mm; refusals %d\n", h.source.c_str(), h.name.c_str(),
                s.base_ok ? "accepted" : s.base_error.c_str(), s.max_move_mm, s.refusals);
    for (const auto& v : s.variants) {
      std::printf("[ measured ]   %-18s %s %.3f mm %s\n", v.name.c_str(), v.ok ? "accepted" : v.error.c_str(), v.max_move_mm,
                  v.worst_joint >= 0 ? std::string(kJointNames[v.worst_joint]).c_str() : "");
    }
  }
  return *cache[i];
}

// Measures what issue 11 asks of every test hand, prints it, and checks that the measurement
// itself worked (six variants, finite moves); the targets are asserted below.
TEST_P(ExternalHand, StabilityIsMeasured) {
  const bench::StabilityReport& s = Stability(GetParam(), ctx());
  ASSERT_EQ(s.variants.size(), 6u);
  for (const auto& v : s.variants) EXPECT_TRUE(std::isfinite(v.max_move_mm));
}

// The variants without noise: the same surface renumbered, and written and read back as PLY, OBJ
// and STL (the STL reader welds its corners in an order of its own). No stage may follow the
// vertex order (every helper visits every vertex; ties fall to geometry, not the index), so the
// joints move by float rounding at most: the same answer, accepted or refused alike.
TEST_P(ExternalHand, Issue11_StableUnderRenumberingAndFileFormats) {
  const bench::StabilityReport& s = Stability(GetParam(), ctx());
  int checked = 0;
  for (const auto& v : s.variants) {
    if (v.name != "renumbered" && v.name != "ply" && v.name != "obj" && v.name != "stl") continue;
    ++checked;
    EXPECT_EQ(v.ok, s.base_ok) << v.name << ": " << (v.ok ? s.base_error : v.error);
    EXPECT_LE(v.max_move_mm, kStabilityTargetMm) << v.name << " moved "
                                                 << (v.worst_joint >= 0 ? kJointNames[v.worst_joint] : "");
  }
  EXPECT_EQ(checked, 4);
}

INSTANTIATE_TEST_SUITE_P(Small, ExternalHand, ::testing::Range(0, static_cast<int>(SmallHands().size())), HandName);

// IWER's pinch (thumb and index tip to tip: four tips on the surface, one of them the two fused,
// whose sections split into the two fingers below it; compute/landmark_stages/pinch.cpp) is
// accepted, as the right hand, with the thumb's and index's tips and joints near IWER's (measured
// 3-D: tips 3.9-4.8 mm, thumb IP 1.6-4.1, MCP 3.3-4.7, index DIP 1.8, PIP 3.5-4.3, MCP 1.6-7.8)
// and no implausible joint; the other tips as on open hands. Its point pose (three fingers curled
// into the palm) is still refused: the tuning set's two of each.
class CurledOrPinched : public VulkanTest, public ::testing::WithParamInterface<int> {};

TEST_P(CurledOrPinched, PinchAcceptedPointRefused) {
  const testhands::HandSpec spec = testhands::IwerSet()[GetParam()];
  const bool pinch = spec.name.rfind("pinch0.00", 0) == 0;
  ASSERT_TRUE(spec.name.rfind("point", 0) == 0 || pinch) << spec.name;
  const testhands::TestHand h = testhands::BuildHand(spec);
  LandmarkFinder finder(&ctx());
  LandmarkOptions options;
  options.units = h.units;
  if (!pinch) {
    EXPECT_THROW(finder.Find(h.mesh.positions, h.mesh.indices, options), HandError) << spec.name;
    return;
  }
  const bench::ScoredHand r = bench::ScoreTestHand(h, finder, options);
  ASSERT_TRUE(r.ok) << spec.name << ": " << r.error;
  EXPECT_TRUE(r.hand_right) << spec.name;
  EXPECT_EQ(r.plausibility.order_violations, 0) << spec.name;
  EXPECT_EQ(r.plausibility.outside, 0) << spec.name;
  for (const std::string& n : r.plausibility.notes) std::printf("[ measured ] %s: implausible: %s\n", spec.name.c_str(), n.c_str());
  // Bounds (3-D, mm): the pinched tips 6 (they lie inside the fused pad), the other tips 1.5, the
  // thumb's IP and MCP and the index's DIP and PIP 6, the index's MCP 10.
  for (int f = 0; f < kFingerCount; ++f) {
    const int first = FingerFirstJoint(static_cast<Finger>(f)), tip = FingerTipJoint(static_cast<Finger>(f));
    EXPECT_LE(r.joints[tip].full, f <= 1 ? 6.0 : kTipTargetMm) << spec.name << " " << kJointNames[tip];
    if (f > 1) continue;
    for (int j = first + 1; j < tip; ++j) {
      const double bound = f == 1 && j == first + 1 ? 10.0 : 6.0;
      std::printf("[ measured ] %s: %-36s 3-D %6.2f mm\n", spec.name.c_str(), std::string(kJointNames[j]).c_str(), r.joints[j].full);
      EXPECT_LE(r.joints[j].full, bound) << spec.name << " " << kJointNames[j];
    }
  }
}

INSTANTIATE_TEST_SUITE_P(IwerTuning, CurledOrPinched, ::testing::Values(1, 2, 5, 6));

// Fingers curled 50-60 degrees a joint (the WebXR generic hand posed by its own skin) reach
// furthest from the palm at a knuckle: accepted before with tips 24-25 mm off, at 60 degrees
// mirrored. They are refused by name (curled_fingers.h); at 30 degrees a joint the hand is read.
TEST_F(VulkanTest, CurledFingersAreRefusedByNameNotReadAsTips) {
  LandmarkFinder finder(&ctx());
  for (const double flex : {30.0, 50.0, 60.0}) {
    testhands::WebXRHandOptions o;
    o.flex_deg = flex;
    o.subdivisions = 3;
    o.seed = 7;
    const testhands::TestHand h = testhands::BuildHand({"webxr", "flexed", false, o});
    LandmarkOptions options;
    options.units = h.units;
    if (flex < 40) {
      EXPECT_NO_THROW(finder.Find(h.mesh.positions, h.mesh.indices, options)) << "flex " << flex;
      continue;
    }
    try {
      finder.Find(h.mesh.positions, h.mesh.indices, options);
      ADD_FAILURE() << "flex " << flex << ": accepted";
    } catch (const HandError& e) {
      EXPECT_NE(std::string(e.what()).find("finger is curled"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("scan the hand open"), std::string::npos) << e.what();
    }
  }
}

// The pinch on hands the rule was not tuned on: left hands (the pad at the other end of the row,
// the frame turned), other scales, forearms, caps, frames, units and vertex counts. 501 and 502
// are accepted as the right hand, their thumb's and index's tips within 6 mm of IWER's (measured
// 3.6-4.0), no joint out of order or outside the surface. 503 (right, 0.88, 200k vertices) shows
// the split but the plane between thumb and index no web below their contact: refused, saying so.
// TODO(issue 11): read 503's web (the loop's hole not seen as the slot there).
struct PinchVariant {
  Handedness hand;
  bool capped;
  double forearm_mm, scale, blend;  // blend: 1 the pinch pose, else relaxed blended towards it
  bool paper;
  Units units;
  size_t vertices;
  uint64_t seed;
  bool accepted;  // else refused, naming the pinch's split
};

testhands::TestHand PinchVariantHand(const PinchVariant& v) {
  testhands::IwerHandOptions o;
  o.pose = v.blend >= 1.0 ? "pinch" : "relaxed";
  o.pinch = v.blend >= 1.0 ? 0.0 : v.blend;
  o.hand = v.hand;
  o.capped = v.capped;
  o.forearm_mm = v.forearm_mm;
  o.scale = v.scale;
  o.paper_frame = v.paper;
  o.units = v.units;
  o.target_vertices = v.vertices;
  o.seed = v.seed;
  return testhands::BuildHand({"iwer", "pinch-variant-" + std::to_string(v.seed), false, o});
}

void ExpectPinchedTipsNear(const PinchVariant& v, engine::Context& ctx) {
  const testhands::TestHand h = PinchVariantHand(v);
  LandmarkFinder finder(&ctx);
  LandmarkOptions options;
  options.units = h.units;
  const bench::ScoredHand r = bench::ScoreTestHand(h, finder, options);
  if (!v.accepted) {
    EXPECT_FALSE(r.ok) << v.seed;
    EXPECT_NE(r.error.find("splits into two fingers below its tip"), std::string::npos) << v.seed << ": " << r.error;
    return;
  }
  ASSERT_TRUE(r.ok) << v.seed << ": " << r.error;
  EXPECT_TRUE(r.hand_right) << v.seed;
  EXPECT_EQ(r.plausibility.order_violations, 0) << v.seed;
  EXPECT_EQ(r.plausibility.outside, 0) << v.seed;
  for (int f = 0; f < kFingerCount; ++f) {
    const int tip = FingerTipJoint(static_cast<Finger>(f));
    std::printf("[ measured ] pinch variant %llu: %-24s 3-D %6.2f mm\n", static_cast<unsigned long long>(v.seed),
                std::string(kJointNames[tip]).c_str(), r.joints[tip].full);
    EXPECT_LE(r.joints[tip].full, f <= 1 ? 6.0 : kTipTargetMm) << v.seed << " " << kJointNames[tip];
  }
}

void PrintTo(const PinchVariant& v, std::ostream* os) { *os << "seed " << v.seed; }  // not its padding bytes

std::string PinchVariantName(const ::testing::TestParamInfo<PinchVariant>& info) {
  return "seed" + std::to_string(info.param.seed);
}

class PinchVariants : public VulkanTest, public ::testing::WithParamInterface<PinchVariant> {};

TEST_P(PinchVariants, AcceptedAsTheRightHandOrRefusedSayingWhy) { ExpectPinchedTipsNear(GetParam(), ctx()); }

INSTANTIATE_TEST_SUITE_P(Iwer, PinchVariants,
                         ::testing::Values(PinchVariant{Handedness::Left, false, 40, 1.0, 1.0, false, Units::Millimetres, 150'000, 501, true},
                                           PinchVariant{Handedness::Left, true, 0, 0.9, 1.0, true, Units::Centimetres, 120'000, 502, true},
                                           PinchVariant{Handedness::Right, false, 20, 0.88, 1.0, false, Units::Millimetres, 200'000, 503, false}),
                         PinchVariantName);

// TODO(issue 11): just short of the pinch (pinchValue 0.9: five tips on the surface, the thumb's
// 0.3 mm from IWER's) the index's tip is taken 10-11 mm from IWER's (its curled tip is not its
// farthest point from the wrist). Not the pinch rule's path; as before this change.
class NearPinch : public VulkanTest, public ::testing::WithParamInterface<PinchVariant> {};

TEST_P(NearPinch, DISABLED_Issue11_IndexTipWithin6mm) { ExpectPinchedTipsNear(GetParam(), ctx()); }

INSTANTIATE_TEST_SUITE_P(Iwer, NearPinch,
                         ::testing::Values(PinchVariant{Handedness::Left, true, 60, 1.12, 0.9, false, Units::Millimetres, 150'000, 504, true},
                                           PinchVariant{Handedness::Right, true, 40, 1.0, 0.9, true, Units::Metres, 150'000, 505, true}),
                         PinchVariantName);

// TODO(issue 11): 5 um of jitter still moves joints by 0.07-1.4 mm on these hands (renumbering
// and the file formats move nothing: asserted above). What remains is discrete (bench_landmarks
// --stability -v; the generator's worst): where fingers touch, the web below the contact is the
// highest vertex of a section bin that holds both the palmar and the dorsal side at one height
// (either side by micrometres: the thumb's web 20-30 mm, seeds 1059, 1115) and the first bin
// where the seam's section thickens to the palm (16 mm, seed 90031); the choice between creases
// (a lower maximum's prominence is only its dip until it swaps with the higher: 1-2.5 mm); the
// webs as saddle vertices (0.5 mm steps, 0.1-0.4 mm at the MCPs); the number of profile bins;
// the thumb's refitted axis (points gated by hard bounds); a closed scan's flat cap (its frame
// turned 2.6 degrees on seed 1045).
TEST_P(ExternalHand, DISABLED_Issue11_StableWithinTenthMmUnderJitter) {
  const bench::StabilityReport& s = Stability(GetParam(), ctx());
  EXPECT_TRUE(s.base_ok) << s.base_error;
  EXPECT_EQ(s.refusals, 0);
  for (const auto& v : s.variants) {
    EXPECT_TRUE(v.ok) << v.name << ": " << v.error;
    EXPECT_LE(v.max_move_mm, kStabilityTargetMm) << v.name << " moved "
                                                 << (v.worst_joint >= 0 ? kJointNames[v.worst_joint] : "");
  }
}

// One scoring per hand and process, shared by the target tests below (each prints it).
const bench::ScoredHand& Scored(int i, engine::Context& ctx) {
  static std::vector<std::optional<bench::ScoredHand>> cache(SmallHands().size());
  if (!cache[i]) {
    LandmarkFinder finder(&ctx);
    cache[i] = bench::ScoreTestHand(Hand(i), finder, {});
    const bench::ScoredHand& r = *cache[i];
    std::printf("[ measured ] %s/%s: %s\n", r.source.c_str(), r.name.c_str(), r.ok ? "accepted" : r.error.c_str());
    for (int j = 0; j < kJointCount && r.ok; ++j) {
      if (!r.has_joint_truth && bench::ClassOf(j) != bench::JointClass::Tip) continue;
      std::printf("[ measured ]   %-36s along %7.2f  3-D %6.2f mm\n", std::string(kJointNames[j]).c_str(), r.joints[j].along,
                  r.joints[j].full);
    }
    for (const std::string& n : r.plausibility.notes) std::printf("[ measured ]   implausible: %s\n", n.c_str());
  }
  return *cache[i];
}

// Every well-formed single-hand scan is accepted, as the right hand. Holds today on these five
// but for the point pose (three fingers curled into the palm: "4 finger-like protrusions").
// TODO(issue 11): enable once the finder accepts curled fingers.
TEST_P(ExternalHand, DISABLED_Issue11_AcceptedAsTheRightHand) {
  const bench::ScoredHand& r = Scored(GetParam(), ctx());
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_TRUE(r.hand_right);
}

// TODO(issue 11): thumb tips are 1.9-2.5 mm off on the iwer and MakeHuman hands (other tips
// 0.04-1.0 mm). The WebXR hands' tips, against the surface tip along their skeleton's DIP -> tip
// direction, are within 1 mm (0.6-3.0 mm for the thumb against FindSurfaceTips' axis instead).
TEST_P(ExternalHand, DISABLED_Issue11_TipsWithin1_5mm) {
  const bench::ScoredHand& r = Scored(GetParam(), ctx());
  ASSERT_TRUE(r.ok) << r.error;
  for (int j = 0; j < kJointCount; ++j) {
    if (bench::ClassOf(j) == bench::JointClass::Tip) {
      EXPECT_LE(r.joints[j].full, kTipTargetMm) << kJointNames[j];
    }
  }
}

// TODO(issue 11): MCPs 3-10 mm (and the thumb CMC/MCP more) off along the finger on IWER's hands;
// on the WebXR generic hand the middle PIP 3-4 mm distal of its skin's joint.
TEST_P(ExternalHand, DISABLED_Issue11_JointsOnTargetAlongTheFinger) {
  const bench::ScoredHand& r = Scored(GetParam(), ctx());
  ASSERT_TRUE(r.ok) << r.error;
  if (!r.has_joint_truth) GTEST_SKIP() << r.source << " hands have no joint truth (tips and plausibility only)";
  for (int j = 0; j < kJointCount; ++j) {
    const bench::JointClass c = bench::ClassOf(j);
    const double along = std::abs(r.joints[j].along);
    if (c == bench::JointClass::Dip || c == bench::JointClass::Pip) {
      EXPECT_LE(along, kDistalTargetMm) << kJointNames[j];
    }
    if (c == bench::JointClass::Mcp) {
      EXPECT_LE(along, kMcpTargetMm) << kJointNames[j];
    }
  }
}

// TODO(issue 11): found joints lie outside the surface (thumb and little MCPs) or give bone
// ratios outside the published ranges on the MakeHuman hands.
TEST_P(ExternalHand, DISABLED_Issue11_JointsPlausible) {
  const bench::ScoredHand& r = Scored(GetParam(), ctx());
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_EQ(r.plausibility.order_violations, 0);
  EXPECT_EQ(r.plausibility.outside, 0);
  EXPECT_EQ(r.plausibility.ratio_violations, 0);
  for (const std::string& n : r.plausibility.notes) ADD_FAILURE() << n;
}

// The stability check's own parts: a renumbering is a permutation of the same surface.
TEST(StabilityParts, RenumberingKeepsTheSurface) {
  io::Mesh m;
  m.positions = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1};
  m.indices = {0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3};
  const io::Mesh r = testhands::RenumberVertices(m, 3);
  ASSERT_EQ(r.vertex_count(), 4u);
  ASSERT_EQ(r.triangle_count(), 4u);
  // Same set of triangles by position (corners rotated, winding kept).
  auto key = [](const io::Mesh& mesh, size_t t) {
    std::array<std::array<float, 3>, 3> c;
    for (int k = 0; k < 3; ++k) {
      for (int d = 0; d < 3; ++d) c[k][d] = mesh.positions[3 * mesh.indices[3 * t + k] + d];
    }
    std::rotate(c.begin(), std::min_element(c.begin(), c.end()), c.end());
    return c;
  };
  std::vector<std::array<std::array<float, 3>, 3>> a, b;
  for (size_t t = 0; t < 4; ++t) a.push_back(key(m, t)), b.push_back(key(r, t));
  std::sort(a.begin(), a.end());
  std::sort(b.begin(), b.end());
  EXPECT_EQ(a, b);
  EXPECT_NE(r.indices, m.indices);
}

// The edits the MakeHuman hands are made with: Loop subdivision keeps a closed surface closed,
// the cut is exactly planar and the cap closes it flat, with a consistent winding.
TEST(MeshEdits, SubdivideCutAndCapAnOctahedron) {
  io::Mesh m;
  m.positions = {1, 0, 0, -1, 0, 0, 0, 1, 0, 0, -1, 0, 0, 0, 1, 0, 0, -1};
  m.indices = {0, 2, 4, 2, 1, 4, 1, 3, 4, 3, 0, 4, 2, 0, 5, 1, 2, 5, 3, 1, 5, 0, 3, 5};
  for (int i = 0; i < 3; ++i) m = synth::LoopSubdivide(m);
  EXPECT_EQ(m.triangle_count(), 8u * 64u);
  EXPECT_EQ(m.vertex_count(), 2u + m.triangle_count() / 2);  // Euler: a closed sphere
  EXPECT_TRUE(testhands::BoundaryLoops(m).empty());
  auto volume = [](const io::Mesh& mesh) {
    double v = 0;
    for (size_t t = 0; t < mesh.triangle_count(); ++t) {
      glm::dvec3 p[3];
      for (int k = 0; k < 3; ++k) {
        const uint32_t i = mesh.indices[3 * t + k];
        p[k] = glm::dvec3(mesh.positions[3 * i], mesh.positions[3 * i + 1], mesh.positions[3 * i + 2]);
      }
      v += glm::dot(p[0], glm::cross(p[1], p[2])) / 6.0;
    }
    return v;
  };
  const double whole = volume(m);
  EXPECT_GT(whole, 0.0) << "outward winding";
  io::Mesh cut = testhands::ClipAtPlane(m, glm::dvec3(0, 0, 0.1), glm::dvec3(0, 0, 1));
  const auto loops = testhands::BoundaryLoops(cut);
  ASSERT_EQ(loops.size(), 1u);
  for (uint32_t v : loops[0]) EXPECT_NEAR(cut.positions[3 * v + 2], 0.1f, 1e-6f);
  const size_t before = cut.vertex_count();
  testhands::CapBoundaries(cut);
  EXPECT_TRUE(testhands::BoundaryLoops(cut).empty());
  for (size_t v = before; v < cut.vertex_count(); ++v) EXPECT_NEAR(cut.positions[3 * v + 2], 0.1f, 1e-6f);
  const double capped = volume(cut);
  EXPECT_GT(capped, 0.0);
  EXPECT_LT(capped, 0.5 * whole);  // less than the half above z = 0
}


// A watertight scan closed right at the wrist, with no forearm: the breadth rises from the cap on
// (the palm and the thenar flare), and the breadth's knee, a two-segment fit along that rise,
// fell mid-palm; the forearm cut there took half the palm and the hand was refused ("the
// thumb's tip lies at the wrist's level": webxr 308 of the tuning set, 403 held back). It is
// accepted, its wrist near the skin's.
TEST_F(VulkanTest, CappedAtTheWristWithNoForearmIsAccepted) {
  const testhands::HandSpec spec = testhands::WebXRSet()[7];
  ASSERT_NE(spec.name.find("capped-f0"), std::string::npos) << spec.name;
  ASSERT_FALSE(spec.held_back);
  const testhands::TestHand h = testhands::BuildHand(spec);
  LandmarkFinder finder(&ctx());
  LandmarkOptions options;
  options.units = h.units;
  LandmarkResult r;
  ASSERT_NO_THROW(r = finder.Find(h.mesh.positions, h.mesh.indices, options)) << spec.name;
  const double mm = MillimetresPerUnit(h.units);
  EXPECT_LT(glm::length(r.landmarks.joints[0] - (*h.joints)[0]) * mm, 6.0);
}

// The breadth's knee is read from the sections that are whole, and a first fit that fell
// mid-palm on a flaring stub no longer sets the forearm aside for the refit of the axes (capped
// hands of the bench with 18-36 mm of forearm: wrists 4.3-5.4 mm off before, 0.3-1.3 after). The
// bench's hand of seed 1038 (smooth, low-polygon, bones varied) capped with no forearm, 15 and
// 40 mm of it gives one wrist within a few mm, on the truth. (Cut open with 15 mm of forearm
// its wrist lies 5-7 mm proximal, before and after: there the proportions, which this hand's
// varied bones mislead, take part; JointsJob.)
TEST_F(VulkanTest, WristDoesNotFollowTheCut) {
  LandmarkFinder finder(&ctx());
  std::vector<glm::dvec3> wrists;
  for (const double forearm : {0.0, 15.0, 40.0}) {
    synth::HandParams p = bench::WideHand(5, 80'000, 1000);
    ASSERT_EQ(p.seed, 1038u);
    p.forearm_mm = forearm;
    p.capped = true;
    const auto g = synth::GenerateHand(p);
    const LandmarkResult r = finder.Find(g.mesh.positions, g.mesh.indices, {});
    // In the hand's own frame (the random placement is the same for every forearm).
    const glm::dvec3 w = glm::dvec3(g.truth->to_paper_frame * glm::dvec4(r.landmarks.joints[0], 1.0));
    const glm::dvec3 t = glm::dvec3(g.truth->to_paper_frame * glm::dvec4(g.truth->joints[0], 1.0));
    std::printf("forearm %.0f mm, capped: wrist %.2f mm from the truth (z %+.2f)\n", forearm, glm::length(w - t), w.z - t.z);
    // 4 mm: the wrist weighs the proportions in (12 %), which moved the knee at the end of the
    // stub with no forearm 1.2 mm proximally (3.0 before).
    EXPECT_LT(glm::length(w - t), 4.0) << "forearm " << forearm;
    wrists.push_back(w);
  }
  for (const glm::dvec3& a : wrists) {
    for (const glm::dvec3& b : wrists) EXPECT_LT(glm::length(a - b), 4.5);
  }
}

// The knee and the proportions weigh in by their variances (issue 11). Tuning seed 1010 (a 10 mm
// stub) has a good knee 14 mm from its end and proportions 18 mm off: the proportions' fallback
// put the wrist 18.4 mm off; weighed, the knee keeps most of the say. Seed 1143 (24 mm of
// forearm, the knee read at the scan's end, 25 mm proximal of the wrist) still falls back.
TEST_F(VulkanTest, WristWeighsTheKneeAgainstTheProportions) {
  LandmarkFinder finder(&ctx());
  for (const auto& [index, seed, within, from_proportions] :
       {std::tuple{1, 1010u, 5.0, false}, std::tuple{20, 1143u, 8.0, true}}) {
    const synth::HandParams p = bench::WideHand(index, 200'000, 1000);
    ASSERT_EQ(p.seed, seed);
    const auto g = synth::GenerateHand(p);
    const LandmarkResult r = finder.Find(g.mesh.positions, g.mesh.indices, {});
    const double mm = MillimetresPerUnit(g.truth->units);
    const double e = glm::length(r.landmarks.joints[0] - g.truth->joints[0]) * mm;
    std::printf("seed %u: wrist %.2f mm from the truth%s\n", seed, e, r.diagnostics.wrist_from_proportions ? ", by the proportions" : "");
    EXPECT_LT(e, within) << "seed " << seed;
    EXPECT_EQ(r.diagnostics.wrist_from_proportions, from_proportions) << "seed " << seed;
  }
}

}  // namespace
}  // namespace handrig
