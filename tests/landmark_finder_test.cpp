#include "compute/landmark_finder.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <ostream>
#include <utility>

#include "tests/vulkan_test.h"
#include "tools/testkit/landmark_accuracy.h"
#include "tools/synth/generate.h"

namespace handrig {
namespace {

using test::VulkanTest;

constexpr size_t kVertices = 80'000;

// Worst errors of one hand, by joint kind.
struct Worst {
  double tip = 0, distal = 0, mcp = 0, other = 0;
};
Worst WorstOf(const bench::HandResult& r) {
  Worst w;
  for (int j = 0; j < kJointCount; ++j) {
    const std::string name(kJointNames[j]);
    const double along = std::abs(r.joints[j].along);
    if (name.find("tip") != std::string::npos) {
      w.tip = std::max(w.tip, r.joints[j].full);
    } else if (name.find("intermediate") != std::string::npos || name.find("distal") != std::string::npos) {
      w.distal = std::max(w.distal, along);  // PIP, DIP, thumb IP: Finger-boundary extrema
    } else if (name.find("phalanx-proximal") != std::string::npos) {
      w.mcp = std::max(w.mcp, along);  // MCP: from the PIP by phalanx proportions
    } else {
      w.other = std::max(w.other, along);  // wrist and metacarpal bases: proportions only
    }
  }
  return w;
}

class LandmarkAccuracy : public VulkanTest, public ::testing::WithParamInterface<int> {};

TEST_P(LandmarkAccuracy, TipsAndJointsWithinTolerance) {
  LandmarkFinder finder(&ctx());
  const auto params = bench::VariedHand(GetParam(), kVertices, 1000);
  const bench::HandResult r = bench::EvaluateHand(params, finder, {});
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_TRUE(r.hand_right);
  const Worst w = WorstOf(r);
  EXPECT_LE(w.tip, 1.5) << "fingertips (3-D)";
  EXPECT_LE(w.distal, 3.0) << "PIP/DIP/IP along the finger";
  EXPECT_LE(w.mcp, 6.0) << "MCP along the finger";
  EXPECT_LE(w.other, 12.0) << "wrist and metacarpal bases";
}

// Sizes, spreads, flexion, noise, forearm lengths, left and right, random orientations.
INSTANTIATE_TEST_SUITE_P(VariedHands, LandmarkAccuracy, ::testing::Values(1, 4, 7, 10, 13));

// Watertight scans: the forearm closed by a flat cap (as a scanner's fusion leaves it), no open
// boundary to tell the wrist end; in random orientations, both hands.
class ClosedScanAccuracy : public VulkanTest, public ::testing::WithParamInterface<int> {};

TEST_P(ClosedScanAccuracy, TheCapTellsTheWristEnd) {
  LandmarkFinder finder(&ctx());
  auto params = bench::VariedHand(GetParam(), kVertices, 2000);
  params.capped = true;
  params.forearm_mm = std::max(params.forearm_mm, 10.0);
  params.orientation = synth::OrientationMode::Random;
  const bench::HandResult r = bench::EvaluateHand(params, finder, {});
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_TRUE(r.hand_right);
  const Worst w = WorstOf(r);
  // The noisiest of these hands (0.15 mm) puts a tip 1.8 mm off with or without the cap: what is
  // tested here is the frame the cap gives, so 2 mm.
  EXPECT_LE(w.tip, 2.0) << "fingertips (3-D)";
  EXPECT_LE(w.distal, 3.0) << "PIP/DIP/IP along the finger";
  EXPECT_LE(w.mcp, 6.0) << "MCP along the finger";
}

INSTANTIATE_TEST_SUITE_P(CappedHands, ClosedScanAccuracy, ::testing::Values(2, 5, 8, 11));

// Thumbs laid along the palm on hands whose fingers touch (the wide generator set's seeds 1017
// and 1115): the thumb's end of the row told by its wider distal part and lower tip where the gap
// and the web say little, and a thumb's length from its chain, its web lying near its tip. Both
// hands were refused before (the thumb or the index "6-16 mm long"), 1017 with thumb and little
// finger swapped. (The distal-axis rule that also helps here is LandmarkStageDistalAxis's.)
class AdductedThumbOnTouchingFingers : public VulkanTest, public ::testing::WithParamInterface<int> {};

TEST_P(AdductedThumbOnTouchingFingers, IsFoundAsTheThumb) {
  LandmarkFinder finder(&ctx());
  const auto params = bench::WideHand(GetParam(), 200'000, 1000);
  ASSERT_GE(params.thumb_adduction, 1.0) << bench::HandVariantName(params);
  const bench::HandResult r = bench::EvaluateHand(params, finder, {});
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_TRUE(r.hand_right);
  for (int f = 0; f < kFingerCount; ++f) {
    const int tip = FingerTipJoint(static_cast<Finger>(f));
    // Measured 0.2-4.7 mm in 3-D (1017's thumb tip the largest): a swapped thumb is 50 mm off.
    EXPECT_LE(r.joints[tip].full, 6.0) << kJointNames[tip];
  }
}

INSTANTIATE_TEST_SUITE_P(WideSet, AdductedThumbOnTouchingFingers, ::testing::Values(2, 16));

// A thumb laid fully along the index with its tip fused to the index's side (seeds 2024 and 2192
// of the draw from 2000, both --thumb-adduction 1): the tip merges into the index within a
// millimetre of its Hand norm, so the surface showed four tips and the hands were refused.
// The thumb is found where the index's sections about the origin grow by a fifth or more within
// 2 mm (compute/landmark_stages/fused_thumb.cpp). Its profile holds the index's skin on the side
// towards it: the IP and MCP come from the prior and the thumb's own side (joints.cpp).
struct FusedThumbCase {
  int index = 0, seed_base = 0;
  double ip_mm = 0, mcp_mm = 0;  // bounds on the thumb's IP and MCP errors (3-D)
};
void PrintTo(const FusedThumbCase& c, std::ostream* os) { *os << "WideHand(" << c.index << ", " << c.seed_base << ")"; }

class ThumbFusedAlongTheIndex : public VulkanTest, public ::testing::WithParamInterface<FusedThumbCase> {};

TEST_P(ThumbFusedAlongTheIndex, IsFoundWhereTheIndexSectionsGrow) {
  LandmarkFinder finder(&ctx());
  const auto params = bench::WideHand(GetParam().index, 200'000, GetParam().seed_base);
  ASSERT_GE(params.thumb_adduction, 1.0) << bench::HandVariantName(params);
  const bench::HandResult r = bench::EvaluateHand(params, finder, {});
  ASSERT_TRUE(r.ok) << bench::HandVariantName(params) << ": " << r.error;
  EXPECT_TRUE(r.hand_right);
  for (int j = 0; j < kJointCount; ++j) EXPECT_TRUE(std::isfinite(r.joints[j].full)) << kJointNames[j];
  // Measured 3.2 and 1.9 mm in 3-D (2.4 and 1.9 before the IP and MCP moved); the other tips 0.1-0.6.
  EXPECT_LE(r.joints[FingerTipJoint(Finger::Thumb)].full, 3.5) << "thumb tip (3-D)";
  for (int f = 1; f < kFingerCount; ++f) {
    const int tip = FingerTipJoint(static_cast<Finger>(f));
    EXPECT_LE(r.joints[tip].full, 1.5) << kJointNames[tip];
  }
  // The IP measured 3.9 and 6.5 mm (8.4 and 9.7 from the profile's mixed cue and centre), the MCP
  // 5.9 and 8.3 (9.0 and 7.0).
  const int first = FingerFirstJoint(Finger::Thumb);
  EXPECT_LE(r.joints[first + 2].full, GetParam().ip_mm) << "thumb IP (3-D)";
  EXPECT_LE(r.joints[first + 1].full, GetParam().mcp_mm) << "thumb MCP (3-D)";
}

INSTANTIATE_TEST_SUITE_P(WideSets, ThumbFusedAlongTheIndex,
                         ::testing::Values(FusedThumbCase{3, 2000, 5.0, 7.0}, FusedThumbCase{27, 2000, 7.5, 9.5}));

// Fingers pressed together down to a thick palm (seeds 2066 and 2325 of a second wide draw, base
// 2000): the seam between index and middle is a groove whose section thickens to the palm's only
// more than 0.13 of the hand from the seam's centre, so the web below the contact was missed, the
// contact taken for the web and the index read as "7-13 mm long": both were refused.
class FingersPressedTogether : public VulkanTest, public ::testing::WithParamInterface<int> {};

TEST_P(FingersPressedTogether, TheWebIsFoundBelowTheContact) {
  LandmarkFinder finder(&ctx());
  const auto params = bench::WideHand(GetParam(), 200'000, 2000);
  ASSERT_TRUE(params.touching) << bench::HandVariantName(params);
  const bench::HandResult r = bench::EvaluateHand(params, finder, {});
  ASSERT_TRUE(r.ok) << bench::HandVariantName(params) << ": " << r.error;
  EXPECT_TRUE(r.hand_right);
  const Worst w = WorstOf(r);
  // Measured: tips 1.6 and 2.8 mm, PIP/DIP 5.5 and 2.5, MCP 5.1 and 6.0.
  EXPECT_LE(w.tip, 3.5) << "fingertips (3-D)";
  EXPECT_LE(w.distal, 7.0) << "PIP/DIP/IP along the finger";
  EXPECT_LE(w.mcp, 8.0) << "MCP along the finger";
}

INSTANTIATE_TEST_SUITE_P(WideSet, FingersPressedTogether, ::testing::Values(9, 46));

// Thumbs whose IP crease is misread (an adducted thumb's profile picks up its neighbour's side):
// the MCP was continued from the IP by the proximal/distal ratio, so an IP 8-13 mm off put the
// MCP 29-33 mm off (seeds 2003, 2010, 2136, 2157 of the draw from 2000). The IP's window is now
// +-25 % of the distal phalanx the hand's size gives, and the proximal phalanx the IP implies
// stays within 0.8-1.25 of the one the hand's size gives.
class ThumbChain : public VulkanTest, public ::testing::WithParamInterface<int> {};

TEST_P(ThumbChain, AMisreadIpDoesNotCarryTheMcpAway) {
  LandmarkFinder finder(&ctx());
  const auto params = bench::WideHand(GetParam(), 200'000, 2000);
  const bench::HandResult r = bench::EvaluateHand(params, finder, {});
  ASSERT_TRUE(r.ok) << bench::HandVariantName(params) << ": " << r.error;
  EXPECT_TRUE(r.hand_right);
  // Measured 1.7-6.0 mm along the thumb (29-33 before).
  EXPECT_LE(std::abs(r.joints[FingerFirstJoint(Finger::Thumb) + 1].along), 9.0) << bench::HandVariantName(params);
}

INSTANTIATE_TEST_SUITE_P(WideSet, ThumbChain, ::testing::Values(0, 1, 19, 22));

TEST_F(VulkanTest, GpuPassesAndCpuReferencesAgree) {
  synth::HandParams p = bench::VariedHand(2, kVertices, 77);
  const auto g = synth::GenerateHand(p);
  LandmarkFinder gpu(&ctx()), cpu(nullptr);
  LandmarkOptions every_pass_on_the_device;
  every_pass_on_the_device.profiles_on_cpu_device = true;  // lavapipe would run the profiles' CPU reference
  const auto a = gpu.Find(g.mesh.positions, g.mesh.indices, every_pass_on_the_device);
  const auto b = cpu.Find(g.mesh.positions, g.mesh.indices, {});
  EXPECT_EQ(a.diagnostics.device, ctx().info().name);
  bool profiled_on_the_device = false;
  for (const auto& [pass, ms] : a.diagnostics.device_ms) profiled_on_the_device |= pass == "profile";
  EXPECT_TRUE(profiled_on_the_device);
  EXPECT_EQ(b.diagnostics.device, "cpu");
  EXPECT_EQ(a.landmarks.hand, b.landmarks.hand);
  for (int j = 0; j < kJointCount; ++j) {
    EXPECT_LT(glm::length(a.landmarks.joints[j] - b.landmarks.joints[j]), 0.5) << kJointNames[j];
  }
}

TEST_F(VulkanTest, UnitsAreDetectedAndPointsStayInTheInputUnits) {
  for (Units u : {Units::Centimetres, Units::Metres}) {
    synth::HandParams p = bench::VariedHand(3, 50'000, 5);
    p.units = u;
    const auto g = synth::GenerateHand(p);
    LandmarkFinder finder(&ctx());
    const auto r = finder.Find(g.mesh.positions, g.mesh.indices, {});
    EXPECT_EQ(r.landmarks.units, u);
    const double mm = MillimetresPerUnit(u);
    EXPECT_NEAR(r.landmarks.measurements_mm.at("hand_length"), g.truth->measurements_mm.at("hand_length"), 8.0);
    EXPECT_LT(glm::length(r.landmarks.fingers[2].tip - g.truth->fingers[2].tip) * mm, 2.0);
  }
}

TEST_F(VulkanTest, NotAHandIsAClearError) {
  LandmarkFinder finder(&ctx());
  for (synth::Shape shape : {synth::Shape::Sphere, synth::Shape::TwoHands}) {
    synth::HandParams p;
    p.shape = shape;
    p.target_vertices = 40'000;
    const auto g = synth::GenerateHand(p);
    try {
      finder.Find(g.mesh.positions, g.mesh.indices, {});
      FAIL() << "expected a HandError for " << synth::ShapeName(shape);
    } catch (const HandError& e) {
      EXPECT_NE(std::string(e.what()).find("does not look like"), std::string::npos) << e.what();
    }
  }
}

// The paper's method as written, on a scan already in the paper's frame.
LandmarkOptions PaperModeInThePaperFrame() {
  LandmarkOptions options;
  options.mode = LandmarkMode::Paper;
  options.frame = FrameChoice::Paper;
  return options;
}

TEST(LandmarkFinder, BadMeshesAreClearErrors) {
  LandmarkFinder finder(nullptr);
  std::vector<float> few(3 * 100, 1.0f);
  EXPECT_THROW(finder.Find(few, {}, {}), HandError);
  synth::HandParams p = bench::VariedHand(0, 20'000, 1);
  auto g = synth::GenerateHand(p);
  g.mesh.positions[30] = std::nanf("");
  try {
    finder.Find(g.mesh.positions, g.mesh.indices, {});
    FAIL();
  } catch (const HandError& e) {
    EXPECT_NE(std::string(e.what()).find("vertex 10"), std::string::npos) << e.what();
  }
  g = synth::GenerateHand(p);
  g.mesh.indices[5] = static_cast<uint32_t>(g.mesh.positions.size());
  EXPECT_THROW(finder.Find(g.mesh.positions, g.mesh.indices, {}), HandError);
  // Enough vertices, but only one triangle among them: no piece is a hand.
  g = synth::GenerateHand(p);
  g.mesh.indices.resize(3);
  try {
    finder.Find(g.mesh.positions, g.mesh.indices, {});
    FAIL();
  } catch (const HandError& e) {
    EXPECT_NE(std::string(e.what()).find("largest connected piece has only 3 of its"), std::string::npos) << e.what();
  }
}

// The input checks run over ranges in parallel: with a problem in the first range and another in
// the last, the message names the first, as one loop would.
TEST(LandmarkFinder, BadMeshErrorsNameTheFirstProblem) {
  LandmarkFinder finder(nullptr);
  synth::HandParams p = bench::VariedHand(0, 60'000, 1);
  auto g = synth::GenerateHand(p);
  const size_t n = g.mesh.positions.size() / 3;
  ASSERT_GT(g.mesh.positions.size(), size_t{2} << 16);  // more than one range
  g.mesh.positions[31] = std::nanf("");
  g.mesh.positions.back() = std::numeric_limits<float>::infinity();
  try {
    finder.Find(g.mesh.positions, g.mesh.indices, {});
    FAIL();
  } catch (const HandError& e) {
    EXPECT_EQ(std::string(e.what()), "vertex 10 has a non-finite coordinate");
  }
  g = synth::GenerateHand(p);
  g.mesh.indices[5] = static_cast<uint32_t>(n + 7);
  g.mesh.indices.back() = static_cast<uint32_t>(n + 3);
  try {
    finder.Find(g.mesh.positions, g.mesh.indices, {});
    FAIL();
  } catch (const HandError& e) {
    EXPECT_EQ(std::string(e.what()), "a triangle references vertex " + std::to_string(n + 7) + " beyond the mesh");
  }
}

TEST_F(VulkanTest, PaperModeFindsTheFingertipsOfASpreadHandWithoutForearm) {
  synth::HandParams p;
  p.spread_deg = 14;
  p.flexion_deg = 5;
  p.forearm_mm = 0;
  p.target_vertices = kVertices;
  const auto g = synth::GenerateHand(p);
  LandmarkOptions options = PaperModeInThePaperFrame();
  LandmarkFinder finder(&ctx());
  const auto r = finder.Find(g.mesh.positions, g.mesh.indices, options);
  EXPECT_EQ(r.diagnostics.key, EnvelopeKey::X);
  for (int f = 0; f < kFingerCount; ++f) {
    // The paper's tip is the boundary's extremum: the vertex farthest from the origin.
    EXPECT_LT(glm::length(r.landmarks.fingers[f].tip - g.truth->fingers[f].tip), 5.0) << kFingerNames[f];
  }
}

// A handheld scan carries scanner debris: small islands floating beside the hand. The finder
// reads the hand alone, so the landmarks are those of the scan without the islands (before, three
// blobs of 0.3 % of the vertices moved the wrist by 8 mm on a 500k-vertex scan), and the report
// says what was set aside.
TEST_F(VulkanTest, ScannerDebrisBesideTheHandChangesNoLandmark) {
  synth::HandParams p;
  p.target_vertices = kVertices;
  const auto g = synth::GenerateHand(p);
  std::vector<float> positions = g.mesh.positions;
  std::vector<uint32_t> indices = g.mesh.indices;
  glm::vec3 lo(1e30f), hi(-1e30f);
  for (size_t i = 0; i < positions.size(); i += 3) {
    const glm::vec3 q(positions[i], positions[i + 1], positions[i + 2]);
    lo = glm::min(lo, q);
    hi = glm::max(hi, q);
  }
  // Three blobs of 10 x 20 vertices (0.25 % of the hand's each): above the palm, beside the
  // thumb's side and below the forearm's end.
  const glm::vec3 mid = 0.5f * (lo + hi), ext = hi - lo;
  const std::vector<std::pair<glm::vec3, float>> blobs = {
      {mid + glm::vec3(0, 1.5f * ext.y, 0), 4.0f}, {mid + glm::vec3(0.9f * ext.x, 0, -0.2f * ext.z), 2.0f}, {lo - 5.0f, 1.5f}};
  for (const auto& [c, r] : blobs) {
    const uint32_t first = static_cast<uint32_t>(positions.size() / 3);
    const int rings = 10, around = 20;
    for (int i = 0; i < rings; ++i) {
      const float th = 3.14159265f * (i + 0.5f) / rings;
      for (int j = 0; j < around; ++j) {
        const float ph = 6.2831853f * j / around;
        positions.insert(positions.end(), {c.x + r * std::sin(th) * std::cos(ph), c.y + r * std::sin(th) * std::sin(ph), c.z + r * std::cos(th)});
      }
    }
    for (int i = 0; i + 1 < rings; ++i) {
      for (int j = 0; j < around; ++j) {
        const uint32_t a = first + i * around + j, b = first + i * around + (j + 1) % around;
        indices.insert(indices.end(), {a, a + around, b, b, a + around, b + around});
      }
    }
  }
  LandmarkFinder finder(&ctx());
  const auto clean = finder.Find(g.mesh.positions, g.mesh.indices, {});
  const auto debris = finder.Find(positions, indices, {});
  for (int j = 0; j < kJointCount; ++j) {
    EXPECT_EQ(debris.landmarks.joints[j], clean.landmarks.joints[j]) << kJointNames[j];
  }
  EXPECT_EQ(debris.diagnostics.tip_vertex, clean.diagnostics.tip_vertex);  // in the input's numbering
  bool told = false;
  for (const std::string& n : debris.diagnostics.notes) told |= n.find("set aside 3 of the scan's 4 separate pieces") != std::string::npos;
  EXPECT_TRUE(told);
}

// Paper mode refuses only where one of the paper's steps cannot go on, and says which: fingers
// pressed together leave the (x, Hand norm) boundary fewer than five maxima (step 1.4). The
// default mode reads the same hand, and its refusals name no paper step.
TEST_F(VulkanTest, PaperModeRefusalsNameThePapersStep) {
  synth::HandParams p;
  p.touching = true;
  p.forearm_mm = 0;
  p.target_vertices = kVertices;
  const auto g = synth::GenerateHand(p);
  LandmarkOptions options = PaperModeInThePaperFrame();
  LandmarkFinder finder(&ctx());
  try {
    finder.Find(g.mesh.positions, g.mesh.indices, options);
    ADD_FAILURE() << "paper mode read a hand whose fingers touch";
  } catch (const HandError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("paper step 1.4 (fingertips and roots on the Hand boundary): ", 0), 0u)
        << e.what();
  }
  options.mode = LandmarkMode::Default;
  EXPECT_NO_THROW(finder.Find(g.mesh.positions, g.mesh.indices, options));
  // Not a hand at all (a flat square): the default mode's message is its own, without a step.
  std::vector<float> sheet;
  std::vector<uint32_t> tris;
  const int n = 60;
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) sheet.insert(sheet.end(), {float(i), float(j) * 0.5f, 0.1f * float((i * 7 + j * 3) % 5)});
  }
  for (int i = 0; i + 1 < n; ++i) {
    for (int j = 0; j + 1 < n; ++j) {
      const uint32_t a = i * n + j;
      tris.insert(tris.end(), {a, a + n, a + 1, a + 1, a + n, a + n + 1});
    }
  }
  for (const LandmarkMode mode : {LandmarkMode::Default, LandmarkMode::Paper}) {
    options.mode = mode;
    try {
      finder.Find(sheet, tris, options);
      ADD_FAILURE() << "a flat sheet was read as a hand";
    } catch (const HandError& e) {
      const bool names_step = std::string(e.what()).rfind("paper ", 0) == 0;
      EXPECT_EQ(names_step, mode == LandmarkMode::Paper) << e.what();
    }
  }
}

// The paper's Hand boundary is of a scan that held only the hand: behind a long forearm the cut's
// far end lies as far from the origin as the fingertips and would fill the gaps between them.
// Paper mode takes the boundary of what lies distal of its origin, so it reads such a hand: the
// tips are the boundary's maxima, with no step noted as having gone wrong.
TEST_F(VulkanTest, PaperModeReadsAHandBehindALongForearm) {
  synth::HandParams p = bench::VariedHand(2, 50'000, 3);  // 82 mm of forearm
  const auto g = synth::GenerateHand(p);
  LandmarkOptions options;
  options.mode = LandmarkMode::Paper;
  LandmarkFinder finder(&ctx());
  const auto r = finder.Find(g.mesh.positions, g.mesh.indices, options);
  for (const std::string& n : r.diagnostics.notes) EXPECT_EQ(n.find("paper step"), std::string::npos) << n;
  const double mm = MillimetresPerUnit(g.truth->units);
  for (int f = 0; f < kFingerCount; ++f) {
    // The paper's tip is the vertex farthest from the origin: on the thumb, which points away
    // from that direction, a few millimetres beside the tip (5.0 mm here; the fingers 1.5-2.8).
    EXPECT_LT(glm::length(r.landmarks.fingers[f].tip - g.truth->fingers[f].tip) * mm, f == 0 ? 6.0 : 3.5) << kFingerNames[f];
  }
}

}  // namespace
}  // namespace handrig
