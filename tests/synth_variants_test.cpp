// The generator's wide variants (issue 11): bones varied one by one, web margins where asked,
// the thumb adducted, fingers touching, low-polygon Loop-subdivided meshes, no / long forearm.
// Each test asserts that the variant does what its option says and that the truth follows.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "tools/testkit/landmark_accuracy.h"
#include "tools/synth/generate.h"
#include "tools/synth/landmark_truth.h"

namespace handrig::synth {
namespace {

using glm::dvec3;

HandParams Quick(size_t vertices = 60'000) {
  HandParams p;
  p.target_vertices = vertices;
  return p;
}

int Mcp(Finger f) { return FingerFirstJoint(f) + 1; }

dvec3 Apply(const glm::dmat4& m, const dvec3& p) { return dvec3(m * glm::dvec4(p, 1.0)); }

// Boundary edges (used by one triangle) and edges used by more than two.
struct EdgeCounts {
  size_t boundary = 0, non_manifold = 0;
};
EdgeCounts CountEdges(const io::Mesh& m) {
  std::map<std::pair<uint32_t, uint32_t>, int> uses;
  for (size_t t = 0; t < m.triangle_count(); ++t) {
    for (int k = 0; k < 3; ++k) {
      const uint32_t a = m.indices[3 * t + k], b = m.indices[3 * t + (k + 1) % 3];
      ++uses[{std::min(a, b), std::max(a, b)}];
    }
  }
  EdgeCounts c;
  for (const auto& [e, n] : uses) {
    c.boundary += n == 1;
    c.non_manifold += n > 2;
  }
  return c;
}

// Vertex density's spread: each vertex's mean edge length, the 95th over the 5th percentile
// (marching cubes mixes short and long edges at every vertex; a subdivided coarse triangle
// gives all of its vertices short or long ones).
double EdgeLengthSpread(const io::Mesh& m) {
  std::vector<double> sum(m.vertex_count(), 0.0);
  std::vector<int> count(m.vertex_count(), 0);
  for (size_t t = 0; t < m.triangle_count(); ++t) {
    for (int k = 0; k < 3; ++k) {
      const uint32_t a = m.indices[3 * t + k], b = m.indices[3 * t + (k + 1) % 3];
      const double l = glm::distance(dvec3(m.positions[3 * a], m.positions[3 * a + 1], m.positions[3 * a + 2]),
                                     dvec3(m.positions[3 * b], m.positions[3 * b + 1], m.positions[3 * b + 2]));
      for (uint32_t v : {a, b}) {
        sum[v] += l;
        ++count[v];
      }
    }
  }
  std::vector<double> mean;
  for (size_t v = 0; v < sum.size(); ++v) {
    if (count[v]) mean.push_back(sum[v] / count[v]);
  }
  std::sort(mean.begin(), mean.end());
  return mean[mean.size() * 95 / 100] / std::max(mean[mean.size() * 5 / 100], 1e-9);
}

TEST(GeneratorVariants, EveryBoneVariesOnItsOwnWithinTheRequestedPercentAndTheTruthFollows) {
  HandParams p = Quick();
  p.bone_variation_pct = 12.0;
  p.seed = 5;
  const GeneratedHand hand = GenerateHand(p);
  ASSERT_TRUE(hand.truth);
  const auto nominal = NominalBoneLengthsMm();
  const HandSkeleton& sk = hand.skeleton;
  std::vector<double> factors;
  for (int j = 0; j < kJointCount; ++j) {
    if (nominal[j] == 0.0) continue;
    const double factor = sk.bone_length[j] / (nominal[j] * sk.length_scale);
    EXPECT_LE(std::fabs(factor - 1.0), 0.12 + 1e-12) << kJointNames[j];
    factors.push_back(factor);
    // The joints are where the bones say: the truth (paper frame) follows each bone's own length.
    const int child = j + 1;
    const dvec3 a = Apply(hand.truth->to_paper_frame, hand.truth->joints[j]);
    const dvec3 b = Apply(hand.truth->to_paper_frame, hand.truth->joints[child]);
    if (child != FingerTipJoint(*JointFinger(j))) {
      EXPECT_NEAR(glm::distance(a, b), sk.bone_length[j], 1e-6) << kJointNames[j];
    }
  }
  ASSERT_EQ(factors.size(), 19u);
  // Independent: no two bones share a factor, and they spread over most of the range.
  std::sort(factors.begin(), factors.end());
  for (size_t i = 1; i < factors.size(); ++i) EXPECT_GT(factors[i] - factors[i - 1], 1e-9);
  EXPECT_GT(factors.back() - factors.front(), 0.12);
  // The tips are still on the surface (the distal caps end at the tip joints).
  const HandShape shape = BuildHandShape(p);
  for (int f = 0; f < kFingerCount; ++f) {
    EXPECT_NEAR(shape.field.Value(glm::vec3(sk.joints[FingerTipJoint(static_cast<Finger>(f))])), 0.0f, 0.3f);
  }
  // Another seed, other proportions; none asked, the published means.
  p.seed = 6;
  const HandSkeleton other = BuildHandShape(p).skeleton;
  EXPECT_NE(other.bone_length[Mcp(Finger::Index)], sk.bone_length[Mcp(Finger::Index)]);
  p.bone_variation_pct = 0.0;
  const HandSkeleton plain = BuildHandShape(p).skeleton;
  for (int j = 0; j < kJointCount; ++j) EXPECT_DOUBLE_EQ(plain.bone_length[j], nominal[j] * plain.length_scale);
}

TEST(GeneratorVariants, WebMarginsLieTheRequestedFractionOfTheProximalPhalanxDistalOfTheMcps) {
  for (const double fraction : {0.34, 0.42, 0.49}) {
    HandParams p = Quick();
    p.web_fraction = fraction;
    p.bone_variation_pct = 10.0;
    p.seed = 3;
    const GeneratedHand hand = GenerateHand(p);
    ASSERT_TRUE(hand.truth);
    const HandSkeleton& sk = hand.skeleton;
    // The truth's webs (inner roots), back in the paper frame: each MCP lies proximal of the web
    // by the requested share of its proximal phalanx (the mean over the two fingers).
    const std::array<std::pair<Finger, Finger>, 3> pairs = {
        {{Finger::Index, Finger::Middle}, {Finger::Middle, Finger::Ring}, {Finger::Ring, Finger::Little}}};
    for (int w = 0; w < 3; ++w) {
      const int f = static_cast<int>(pairs[w].first);
      const dvec3 web = Apply(hand.truth->to_paper_frame, hand.truth->fingers[f].roots[1]);
      double along = 0.0;
      for (Finger g : {pairs[w].first, pairs[w].second}) {
        along += 0.5 * glm::dot(web - sk.joints[Mcp(g)], sk.bone_axis[Mcp(g)]) / sk.bone_length[Mcp(g)];
      }
      EXPECT_NEAR(along, fraction, 0.01) << "web " << w << " asked " << fraction;
      EXPECT_NEAR(WebFraction(sk, w, web), along, 1e-9);
    }
  }
  // Without --web: the default pads, the margins about 0.4 along.
  const GeneratedHand plain = GenerateHand(Quick());
  for (int w = 0; w < 3; ++w) {
    const int f = w + 1;
    const double along = WebFraction(plain.skeleton, w, Apply(plain.truth->to_paper_frame, plain.truth->fingers[f].roots[1]));
    EXPECT_GT(along, 0.3) << w;
    EXPECT_LT(along, 0.45) << w;
  }
}

TEST(GeneratorVariants, AdductedThumbLiesAlongTheIndexSideOfThePalm) {
  auto thumb_tip_from_index = [](double adduction, dvec3* tip_out, const HandSkeleton** sk_out, GeneratedHand* keep) {
    HandParams p = Quick();
    p.thumb_adduction = adduction;
    *keep = GenerateHand(p);
    *sk_out = &keep->skeleton;
    const HandSkeleton& sk = keep->skeleton;
    const dvec3 tip = sk.joints[FingerTipJoint(Finger::Thumb)];
    *tip_out = tip;
    // Distance of the tip from the index ray (metacarpal + proximal phalanx).
    const dvec3 a = sk.joints[FingerFirstJoint(Finger::Index)], b = sk.joints[Mcp(Finger::Index) + 1];
    const double t = std::clamp(glm::dot(tip - a, b - a) / glm::dot(b - a, b - a), 0.0, 1.0);
    return glm::distance(tip, a + t * (b - a));
  };
  GeneratedHand abducted_hand, adducted_hand;
  dvec3 abducted_tip, adducted_tip;
  const HandSkeleton *abducted_sk = nullptr, *adducted_sk = nullptr;
  const double abducted = thumb_tip_from_index(0.0, &abducted_tip, &abducted_sk, &abducted_hand);
  const double adducted = thumb_tip_from_index(1.0, &adducted_tip, &adducted_sk, &adducted_hand);
  const HandSkeleton& sk = *adducted_sk;
  const dvec3 index_mcp = sk.joints[Mcp(Finger::Index)], index_pip = sk.joints[Mcp(Finger::Index) + 1];
  // Adducted: the tip beside the index's metacarpal head / proximal phalanx, radial of it, within
  // a thumb's and a finger's thickness of its axis; abducted it stands well away.
  EXPECT_LT(adducted, 26.0 * sk.lateral_scale);
  EXPECT_GT(abducted, adducted + 15.0);
  EXPECT_GT(adducted_tip.x, index_mcp.x);
  EXPECT_GT(adducted_tip.z, index_mcp.z - 10.0);
  EXPECT_LT(adducted_tip.z, index_pip.z + 5.0);
  // Nearly in the palm plane: not hanging palmar like the relaxed thumb.
  EXPECT_GT(adducted_tip.y, abducted_tip.y);
  EXPECT_GT(adducted_tip.y, -22.0 * sk.lateral_scale);
  // The thumb stays a thumb: its joints inside the surface, the tip on it.
  HandParams p = Quick();
  p.thumb_adduction = 1.0;
  const HandShape shape = BuildHandShape(p);
  for (int j = FingerFirstJoint(Finger::Thumb); j < FingerTipJoint(Finger::Thumb); ++j) {
    EXPECT_LT(shape.field.Value(glm::vec3(sk.joints[j])), -2.0f) << kJointNames[j];
  }
  EXPECT_NEAR(shape.field.Value(glm::vec3(adducted_tip)), 0.0f, 0.3f);
}

TEST(GeneratorVariants, TouchingFingersMeetAndOpenFingersDoNot) {
  for (const bool touching : {false, true}) {
    HandParams p = Quick();
    p.touching = touching;
    p.spread_deg = touching ? 8.0 : 0.0;  // touching replaces the spread; spread 0 alone keeps them apart
    p.seed = 11;
    const HandShape shape = BuildHandShape(p);
    const HandSkeleton& sk = shape.skeleton;
    // The middle of each finger's middle phalanx against its neighbour's (from the middle out)
    // proximal + middle phalanx.
    for (const auto& [f, n] : std::array<std::pair<int, int>, 3>{{{1, 2}, {3, 2}, {4, 3}}}) {
      const int fm = Mcp(static_cast<Finger>(f));
      const dvec3 pip = 0.5 * (sk.joints[fm + 1] + sk.joints[fm + 2]);
      const int nm = Mcp(static_cast<Finger>(n));
      dvec3 closest = sk.joints[nm];
      for (int k = 0; k < 2; ++k) {
        const dvec3 a = sk.joints[nm + k], b = sk.joints[nm + k + 1];
        const double t = std::clamp(glm::dot(pip - a, b - a) / glm::dot(b - a, b - a), 0.0, 1.0);
        if (glm::distance(pip, a + t * (b - a)) < glm::distance(pip, closest)) closest = a + t * (b - a);
      }
      const float mid = shape.field.Value(glm::vec3(0.5 * (pip + closest)));
      if (touching) {
        // The surfaces meet: the point halfway between the finger and its neighbour is inside.
        EXPECT_LT(mid, 0.0f) << kFingerNames[f] << "-" << kFingerNames[n];
      } else {
        EXPECT_GT(mid, 0.5f) << kFingerNames[f] << "-" << kFingerNames[n];
      }
    }
  }
  // The webs between touching fingers are still open within the proximal phalanges (the
  // generator finds them, or throws), whatever the proportions.
  for (uint64_t seed = 1; seed <= 8; ++seed) {
    HandParams p = Quick(20'000);
    p.touching = true;
    p.bone_variation_pct = 12.0;
    p.length_mm = 150.0 + 10.0 * seed;
    p.seed = seed;
    const GeneratedHand hand = GenerateHand(p);
    ASSERT_TRUE(hand.truth);
    EXPECT_EQ(CountEdges(hand.mesh).non_manifold, 0u);
  }
}

TEST(GeneratorVariants, LowPolygonLoopSubdividedMeshIsOnTheSurfaceWithAnUnevenDensity) {
  HandParams p = Quick(120'000);
  p.smooth = true;
  p.noise_mm = 0.0;
  p.capped = true;
  p.low_poly_vertices = 2000;
  const GeneratedHand low = GenerateHand(p);
  p.low_poly_vertices = 0;
  const GeneratedHand plain = GenerateHand(p);
  // Three Loop levels over a coarse mesh of 2k-8k vertices land near the target.
  EXPECT_NEAR(double(low.mesh.vertex_count()) / 120'000.0, 1.0, 0.35);
  const EdgeCounts edges = CountEdges(low.mesh);
  EXPECT_EQ(edges.boundary, 0u);  // capped: closed
  EXPECT_EQ(edges.non_manifold, 0u);
  // Put back on the surface: within a few hundredths of a mm of the field's zero set.
  const HandShape shape = BuildHandShape(p);
  const CappedField capped(shape.field, low.cut_z_mm);
  double worst = 0.0;
  for (size_t v = 0; v < low.mesh.vertex_count(); v += 7) {
    const glm::vec3 q(low.mesh.positions[3 * v], low.mesh.positions[3 * v + 1], low.mesh.positions[3 * v + 2]);
    worst = std::max(worst, double(std::fabs(capped.Value(q))));
  }
  EXPECT_LT(worst, 0.05);
  // Less uniform than marching cubes: each coarse triangle, sliver or not, sets the size of its
  // 4^levels children (an artist mesh's unevenness is larger still).
  const double low_spread = EdgeLengthSpread(low.mesh), plain_spread = EdgeLengthSpread(plain.mesh);
  std::printf("edge length p95/p5: low-poly %.2f, marching cubes %.2f\n", low_spread, plain_spread);
  EXPECT_GT(low_spread, 1.1 * plain_spread);
  // An open cut stays flat and open.
  p.capped = false;
  p.low_poly_vertices = 2000;
  const GeneratedHand open = GenerateHand(p);
  EXPECT_GT(CountEdges(open.mesh).boundary, 10u);
  EXPECT_EQ(CountEdges(open.mesh).non_manifold, 0u);
}

TEST(GeneratorVariants, NoShortAndLongForearmCutWhereAsked) {
  for (const double forearm : {0.0, 20.0, 150.0}) {
    for (const bool capped : {false, true}) {
      HandParams p = Quick(40'000);
      p.forearm_mm = forearm;
      p.capped = capped;
      p.length_mm = forearm == 0.0 ? 150.0 : 230.0;
      const GeneratedHand hand = GenerateHand(p);
      ASSERT_TRUE(hand.truth);
      double lowest = 1e9;
      for (size_t v = 0; v < hand.mesh.vertex_count(); ++v) lowest = std::min(lowest, double(hand.mesh.positions[3 * v + 2]));
      EXPECT_NEAR(lowest, -forearm, 0.5) << forearm << (capped ? " capped" : " open");
      EXPECT_EQ(CountEdges(hand.mesh).boundary == 0, capped) << forearm;
    }
  }
}

TEST(GeneratorVariants, OutOfRangeVariantOptionsAreClearErrors) {
  auto message = [](auto change) {
    HandParams p;
    change(p);
    return p.Validate().why;
  };
  EXPECT_NE(message([](HandParams& p) { p.bone_variation_pct = 25; }).find("bone-variation"), std::string::npos);
  EXPECT_NE(message([](HandParams& p) { p.web_fraction = 0.55; }).find("web"), std::string::npos);
  EXPECT_NE(message([](HandParams& p) { p.web_fraction = 0.3; }).find("web"), std::string::npos);
  EXPECT_NE(message([](HandParams& p) { p.thumb_adduction = 1.5; }).find("thumb-adduction"), std::string::npos);
  EXPECT_NE(message([](HandParams& p) { p.low_poly_vertices = 100; }).find("low-poly"), std::string::npos);
  EXPECT_NE(message([](HandParams& p) { p.low_poly_vertices = 20'000; p.target_vertices = 15'000; }).find("low-poly"),
            std::string::npos);
  EXPECT_EQ(message([](HandParams& p) { p.web_fraction = 0.0; p.low_poly_vertices = 3000; }), "");
}

// Whatever the variant, the truth is the hand's: every joint well inside the surface, every
// tip on it (the distal caps end at the tip joints and nothing else reaches there).
TEST(GeneratorVariants, JointsInsideAndTipsOnTheSurfaceForEveryVariant) {
  std::vector<std::pair<std::string, HandParams>> cases;
  auto add = [&](const std::string& name, auto change) {
    HandParams p = Quick();
    p.seed = 21;
    change(p);
    cases.emplace_back(name, p);
  };
  add("bones", [](HandParams& p) { p.bone_variation_pct = 12; });
  add("web", [](HandParams& p) { p.web_fraction = 0.48; p.spread_deg = 15; });
  add("adducted", [](HandParams& p) { p.thumb_adduction = 1.0; p.flexion_deg = 10; });
  add("touching", [](HandParams& p) { p.touching = true; p.bone_variation_pct = 12; p.length_mm = 150; });
  add("everything", [](HandParams& p) {
    p.touching = true;
    p.thumb_adduction = 1.0;
    p.bone_variation_pct = 12;
    p.length_mm = 230;
    p.smooth = true;
  });
  for (const auto& [name, p] : cases) {
    const HandShape shape = BuildHandShape(p);
    const HandSkeleton& sk = shape.skeleton;
    for (int j = 0; j < kJointCount; ++j) {
      const float v = shape.field.Value(glm::vec3(sk.joints[j]));
      const bool tip = j != 0 && j == FingerTipJoint(*JointFinger(j));
      if (tip) {
        EXPECT_NEAR(v, 0.0f, 0.3f) << name << " " << kJointNames[j];
      } else {
        EXPECT_LT(v, -1.5f) << name << " " << kJointNames[j];
      }
    }
  }
}

// bench_landmarks' generator set: every variant drawn in the tuned part and in the held-back
// part, which has seeds of its own; the draws are fixed by the seeds and all valid.
TEST(GeneratorVariants, TheBenchSetDrawsEveryVariantInBothParts) {
  for (const uint64_t base : {uint64_t{1000}, uint64_t{90'000}}) {
    const int count = base == 1000 ? 24 : 8;
    int touching = 0, adducted = 0, half = 0, low_poly = 0, capped = 0, smooth = 0, no_forearm = 0, long_forearm = 0,
        web = 0, left = 0;
    std::set<uint64_t> seeds;
    for (int i = 0; i < count; ++i) {
      const HandParams p = bench::WideHand(i, 200'000, base);
      EXPECT_TRUE(p.Validate()) << p.Validate().why;
      EXPECT_EQ(bench::HandVariantName(p), bench::HandVariantName(bench::WideHand(i, 200'000, base)));
      EXPECT_GE(p.length_mm, 150.0);
      EXPECT_LE(p.length_mm, 230.0);
      EXPECT_EQ(p.bone_variation_pct, 12.0);
      seeds.insert(p.seed);
      EXPECT_EQ(p.seed >= 90'000, base == 90'000) << p.seed;
      touching += p.touching;
      adducted += p.thumb_adduction == 1.0;
      half += p.thumb_adduction == 0.5;
      low_poly += p.low_poly_vertices > 0;
      capped += p.capped;
      smooth += p.smooth;
      no_forearm += p.forearm_mm == 0.0;
      long_forearm += p.forearm_mm >= 100.0;
      web += p.web_fraction > 0.0;
      left += p.hand == Handedness::Left;
    }
    EXPECT_EQ(seeds.size(), size_t(count));
    for (const int n : {touching, adducted, half, low_poly, capped, smooth, no_forearm, long_forearm, web, left}) {
      EXPECT_GT(n, 0) << "base " << base;
    }
  }
}

TEST(GeneratorVariants, HelpListsTheVariantOptions) {
  FILE* pipe = popen((std::string("'") + HANDRIG_BIN_PATH + "' generate --help 2>&1").c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  std::string out;
  char buf[4096];
  while (size_t n = fread(buf, 1, sizeof buf, pipe)) out.append(buf, n);
  ASSERT_EQ(pclose(pipe), 0) << out;
  for (const char* option : {"--bone-variation", "--web", "--thumb-adduction", "--touching", "--low-poly", "--capped",
                             "--smooth", "--forearm"}) {
    EXPECT_NE(out.find(option), std::string::npos) << option << " missing from:\n" << out;
  }
}

}  // namespace
}  // namespace handrig::synth
