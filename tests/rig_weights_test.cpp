#include "compute/rig/skin_weights.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <set>
#include <string>

#include "compute/rig/hand_model.h"
#include "compute/rig/rig_error.h"
#include "compute/rig/skeleton.h"
#include "compute/rig/skin_bones.h"
#include "compute/rig/vertex_graph.h"
#include "tests/rig_test_hands.h"
#include "tests/vulkan_test.h"

namespace handrig {
namespace {

using test::VulkanTest;

// A rigged synthetic hand: model-space positions, graph, bones, a job with outputs attached.
struct Rigged {
  Skeleton skeleton;
  std::vector<float> positions;
  std::vector<uint32_t> indices;
  VertexGraph graph;
  std::vector<SkinBone> bones;
  std::vector<uint16_t> joints, distance;
  std::vector<float> weights;
  SkinWeightsStats stats;
  SkinWeightsJob job;

  size_t n() const { return positions.size() / 3; }
  void Attach() {
    joints.assign(4 * n(), 0);
    weights.assign(4 * n(), 0.0f);
    distance.assign(kMaxSkinGroups * n(), 0);
    job.positions = positions;
    job.graph_offsets = graph.offsets;
    job.graph_edges = graph.neighbours;
    job.bones = bones;
    job.joints = joints;
    job.weights = weights;
    job.group_distance = distance;
    job.stats = &stats;
  }
};

Rigged Rig(const synth::GeneratedHand& hand) {
  Rigged r;
  r.skeleton = BuildSkeleton(*hand.truth);
  r.positions = ToModelSpace(r.skeleton, hand.mesh.positions);
  r.indices = hand.mesh.indices;
  r.graph = BuildVertexGraph(r.positions, r.indices, 1e-5f, 2);
  r.bones = MakeSkinBones(r.skeleton, r.positions);
  ScaleSkinWeightsToHand(r.job, r.skeleton.hand_length_m);
  r.Attach();
  return r;
}

// Dense weight of every joint at vertex v.
std::array<float, kJointCount> Dense(const std::vector<uint16_t>& j, const std::vector<float>& w, size_t v) {
  std::array<float, kJointCount> d{};
  for (int i = 0; i < 4; ++i) d[j[4 * v + i]] += w[4 * v + i];
  return d;
}

// ---------------------------------------------------------------------------------------------
// The vertex graph

TEST(VertexGraph, NeighboursAreSymmetricDistinctAndMeasured) {
  // A square split in two triangles plus a degenerate-index triangle that must add nothing.
  const std::vector<float> p = {0, 0, 0, 1e-3f, 0, 0, 1e-3f, 1e-3f, 0, 0, 1e-3f, 0};
  const std::vector<uint32_t> idx = {0, 1, 2, 0, 2, 3, 1, 1, 2};
  const VertexGraph g = BuildVertexGraph(p, idx, 1e-5f, 1);
  ASSERT_EQ(g.vertex_count(), 4u);
  auto row = [&](uint32_t v) {
    std::vector<std::pair<uint32_t, uint32_t>> r;
    for (uint32_t e = g.offsets[v]; e < g.offsets[v + 1]; ++e) r.push_back({g.neighbour(e), g.length(e)});
    return r;
  };
  EXPECT_EQ(row(0), (std::vector<std::pair<uint32_t, uint32_t>>{{1, 100}, {2, 141}, {3, 100}}));
  EXPECT_EQ(row(1), (std::vector<std::pair<uint32_t, uint32_t>>{{0, 100}, {2, 100}}));
  EXPECT_EQ(row(2), (std::vector<std::pair<uint32_t, uint32_t>>{{0, 141}, {1, 100}, {3, 100}}));
  EXPECT_EQ(row(3), (std::vector<std::pair<uint32_t, uint32_t>>{{0, 100}, {2, 100}}));
  EXPECT_THROW(BuildVertexGraph(p, std::vector<uint32_t>{0, 1, 4}, 1e-5f), RigError);
  EXPECT_THROW(BuildVertexGraph(p, std::vector<uint32_t>{0, 1}, 1e-5f), RigError);
}

// Large enough for several triangle ranges (65536 triangles each at least): the rows do not
// depend on the thread count and equal a plain edge set's; a bad index in a later range is
// still reported as the first one.
TEST(VertexGraph, ParallelRowsEqualAnEdgeSetOnAnyThreadCount) {
  const uint32_t side = 300;  // 90k vertices, 179k triangles
  std::vector<float> p;
  for (uint32_t y = 0; y < side; ++y) {
    for (uint32_t x = 0; x < side; ++x) p.insert(p.end(), {x * 2e-4f, y * 2e-4f, ((x * 7 + y * 3) % 5) * 1e-5f});
  }
  std::vector<uint32_t> idx;
  for (uint32_t y = 0; y + 1 < side; ++y) {
    for (uint32_t x = 0; x + 1 < side; ++x) {
      const uint32_t a = y * side + x, b = a + 1, c = a + side, d = c + 1;
      // Alternate diagonals, and triangles out of vertex order (rows must not depend on it).
      if ((x + y) % 2) {
        idx.insert(idx.end(), {a, b, d, a, d, c});
      } else {
        idx.insert(idx.end(), {c, a, b, b, d, c});
      }
    }
  }
  std::set<std::pair<uint32_t, uint32_t>> edges;
  for (size_t t = 0; t < idx.size(); t += 3) {
    for (int k = 0; k < 3; ++k) {
      const uint32_t u = idx[t + k], v = idx[t + (k + 1) % 3];
      edges.insert({u, v});
      edges.insert({v, u});
    }
  }
  const VertexGraph one = BuildVertexGraph(p, idx, 1e-5f, 1);
  ASSERT_EQ(one.edge_count(), edges.size());
  size_t e = 0;
  for (const auto& [u, v] : edges) {
    ASSERT_GE(e, one.offsets[u]);
    ASSERT_LT(e, one.offsets[u + 1]);
    ASSERT_EQ(one.neighbour(e), v) << "edge " << e;
    const double dx = p[3 * v] - p[3 * u], dy = p[3 * v + 1] - p[3 * u + 1], dz = p[3 * v + 2] - p[3 * u + 2];
    EXPECT_EQ(one.length(e), static_cast<uint32_t>(std::round(std::sqrt(dx * dx + dy * dy + dz * dz) / 1e-5)));
    ++e;
  }
  for (unsigned threads : {2u, 3u, 8u}) {
    const VertexGraph g = BuildVertexGraph(p, idx, 1e-5f, threads);
    EXPECT_EQ(g.offsets, one.offsets) << threads;
    EXPECT_EQ(g.neighbours, one.neighbours) << threads;
  }
  idx[idx.size() - 2] = side * side;  // in the last range
  idx[idx.size() - 4] = side * side + 5;
  try {
    BuildVertexGraph(p, idx, 1e-5f, 2);
    ADD_FAILURE() << "no error";
  } catch (const RigError& err) {
    EXPECT_NE(std::string(err.what()).find("triangle " + std::to_string(idx.size() / 3 - 2) + " uses vertex " +
                                           std::to_string(side * side + 5)),
              std::string::npos)
        << err.what();
  }
}

// ---------------------------------------------------------------------------------------------
// Two touching fingers: the case a Euclidean nearest-bone rule gets wrong.

struct TouchingFingers {
  std::vector<float> positions;
  std::vector<uint32_t> indices;
  std::vector<SkinBone> bones;
};

// Two closed tubes of radius r side by side along z, touching along x = 0 (separate surfaces, as a
// scan of two pressed fingers would be when the scanner keeps them apart), each with its bone on
// its axis (an index and a middle proximal phalanx).
TouchingFingers MakeTouchingFingers() {
  TouchingFingers t;
  const float r = 0.008f, len = 0.05f;
  const int around = 96, along = 120;
  for (int finger = 0; finger < 2; ++finger) {
    const float cx = finger == 0 ? -r : r;
    const uint32_t base = static_cast<uint32_t>(t.positions.size() / 3);
    for (int k = 0; k <= along; ++k) {
      for (int a = 0; a < around; ++a) {
        const float phi = 6.2831853f * a / around;
        t.positions.insert(t.positions.end(), {cx + r * std::cos(phi), r * std::sin(phi), len * k / along});
      }
    }
    for (int k = 0; k < along; ++k) {
      for (int a = 0; a < around; ++a) {
        const uint32_t i0 = base + k * around + a, i1 = base + k * around + (a + 1) % around;
        t.indices.insert(t.indices.end(), {i0, i1, i0 + around, i1, i1 + around, i0 + around});
      }
    }
    SkinBone b;
    b.start = {cx, 0.0f, 0.0f};
    b.end = {cx, 0.0f, len};
    b.joint = finger == 0 ? JointIndex(Joint::IndexPhalanxProximal) : JointIndex(Joint::MiddlePhalanxProximal);
    b.group = finger == 0 ? static_cast<uint32_t>(SkinGroup::Index) : static_cast<uint32_t>(SkinGroup::Middle);
    b.contact_mask = finger == 0 ? 2u : 1u;
    b.radius = r;
    b.blend_width = 0.7f * r;
    t.bones.push_back(b);
  }
  return t;
}

TEST(SkinWeights, TouchingFingersShareNoSkinButEuclideanWeightsDo) {
  const TouchingFingers t = MakeTouchingFingers();
  const VertexGraph g = BuildVertexGraph(t.positions, t.indices, 1e-5f, 2);
  const size_t n = t.positions.size() / 3;
  for (bool connectivity : {true, false}) {
    std::vector<uint16_t> joints(4 * n);
    std::vector<float> weights(4 * n);
    SkinWeightsJob job;
    job.positions = t.positions;
    job.graph_offsets = g.offsets;
    job.graph_edges = g.neighbours;
    job.bones = t.bones;
    job.use_connectivity = connectivity;
    job.joints = joints;
    job.weights = weights;
    job.Run(2);
    size_t shared = 0;
    for (size_t v = 0; v < n; ++v) {
      const uint16_t own = t.bones[v < n / 2 ? 0 : 1].joint;
      const auto d = Dense(joints, weights, v);
      if (d[own] < 1.0f - 1e-6f) ++shared;
    }
    std::printf("%s: %zu of %zu vertices carry weight of the other finger\n",
                connectivity ? "connectivity" : "Euclidean", shared, n);
    if (connectivity) {
      EXPECT_EQ(shared, 0u);
    } else {
      EXPECT_GT(shared, n / 20);  // the contact strips of both tubes
    }
  }
}

// ---------------------------------------------------------------------------------------------
// A synthetic hand

TEST(SkinWeights, EveryVertexHasUpToFourNormalisedInfluencesOnSkinJoints) {
  Rigged r = Rig(test::CachedHand(60'000));
  r.job.Run(2);
  EXPECT_EQ(r.stats.fallback_vertices, 0u);
  for (uint32_t g = 0; g < kSkinGroupCount; ++g) EXPECT_GT(r.stats.seeds[g], 500u) << "group " << g;
  for (size_t v = 0; v < r.n(); ++v) {
    float sum = 0.0f;
    for (int i = 0; i < 4; ++i) {
      const float w = r.weights[4 * v + i];
      const uint16_t j = r.joints[4 * v + i];
      ASSERT_GE(w, 0.0f);
      if (i > 0) {
        ASSERT_LE(w, r.weights[4 * v + i - 1]) << "descending";
      }
      ASSERT_LT(j, kJointCount);
      if (w > 0.0f) {
        ASSERT_FALSE(JointFinger(j) && j == FingerTipJoint(*JointFinger(j))) << "tips carry no skin";
        for (int k = 0; k < i; ++k) ASSERT_NE(r.joints[4 * v + k], j) << "a joint appears once";
      }
      sum += w;
    }
    ASSERT_NEAR(sum, 1.0f, 1e-6f) << "vertex " << v;
  }
}

TEST(SkinWeights, EachFingerSegmentFollowsItsOwnBone) {
  Rigged r = Rig(test::CachedHand(60'000));
  r.job.Run(2);
  // Vertices around the middle of each phalanx (axially) and within 1.3 radii of it: the bone's
  // own weight dominates everywhere and is (nearly) 1 on average; the proximal phalanges' webs
  // are shared with the neighbouring finger, as skin between two fingers should be.
  for (const SkinBone& b : r.bones) {
    if (b.group == static_cast<uint32_t>(SkinGroup::Palm)) continue;
    const glm::vec3 ab = b.end - b.start;
    size_t count = 0, dominant = 0;
    double sum = 0.0, min_w = 1.0;
    for (size_t v = 0; v < r.n(); ++v) {
      const glm::vec3 p(r.positions[3 * v], r.positions[3 * v + 1], r.positions[3 * v + 2]);
      const float t = glm::dot(p - b.start, ab) / glm::dot(ab, ab);
      if (t < 0.4f || t > 0.6f) continue;
      if (std::sqrt(SegmentDistance2(p, b.start, ab, 1.0f / glm::dot(ab, ab))) > 1.3f * b.radius) continue;
      const float w = Dense(r.joints, r.weights, v)[b.joint];
      ++count;
      dominant += w >= 0.5f;
      sum += w;
      min_w = std::min<double>(min_w, w);
    }
    ASSERT_GT(count, 50u) << kJointNames[b.joint];
    std::printf("%-34s mid-segment own weight: mean %.4f, lowest %.3f (%zu vertices)\n",
                std::string(kJointNames[b.joint]).c_str(), sum / count, min_w, count);
    // Measured on this hand: the little finger's short middle phalanx is the weakest (mean 0.968,
    // lowest 0.82: its palmar crease blends with the proximal phalanx), every other segment
    // >= 0.983 mean.
    EXPECT_GE(static_cast<double>(dominant), 0.985 * count) << kJointNames[b.joint];
    EXPECT_GE(sum / count, 0.96) << kJointNames[b.joint];
  }
}

TEST(SkinWeights, CpuDistancesAreExactShortestPaths) {
  // Bellman-Ford over the whole graph from the CPU reference's own seeds, capped at reach.
  Rigged r = Rig(test::CachedHand(20'000));
  r.job.reach = 400;
  r.job.smoothing_iterations = 0;
  r.job.Run(2);
  const size_t n = r.n();
  for (uint32_t g = 0; g < kSkinGroupCount; ++g) {
    std::vector<uint32_t> d(n, 0xffff);
    for (size_t v = 0; v < n; ++v) d[v] = r.distance[kMaxSkinGroups * v + g] == 0 ? 0 : 0xffff;
    for (bool changed = true; changed;) {
      changed = false;
      for (size_t v = 0; v < n; ++v) {
        for (uint32_t e = r.graph.offsets[v]; e < r.graph.offsets[v + 1]; ++e) {
          const uint32_t c = d[r.graph.neighbour(e)] + r.graph.length(e);
          if (c <= r.job.reach && c < d[v]) {
            d[v] = c;
            changed = true;
          }
        }
      }
    }
    for (size_t v = 0; v < n; ++v) ASSERT_EQ(r.distance[kMaxSkinGroups * v + g], d[v]) << "group " << g << " vertex " << v;
  }
}

class SkinWeightsPassTest : public VulkanTest {};

void ExpectSameResults(const Rigged& cpu, const Rigged& gpu) {
  ASSERT_EQ(cpu.distance, gpu.distance) << "graph distances are integers: they must agree exactly";
  size_t differ = 0;
  double worst = 0.0;
  for (size_t v = 0; v < cpu.n(); ++v) {
    const auto a = Dense(cpu.joints, cpu.weights, v), b = Dense(gpu.joints, gpu.weights, v);
    double l1 = 0.0;
    for (int j = 0; j < kJointCount; ++j) l1 += std::abs(a[j] - b[j]);
    worst = std::max(worst, l1);
    differ += l1 > 1e-5;
  }
  // Same arithmetic on both sides; a device with approximate sqrt/division may move weights in
  // the last bits, never more.
  EXPECT_LT(worst, 1e-3);
  EXPECT_LE(differ, cpu.n() / 1000);
  EXPECT_EQ(cpu.stats.seeds, gpu.stats.seeds);
  EXPECT_EQ(cpu.stats.fallback_vertices, gpu.stats.fallback_vertices);
}

TEST_F(SkinWeightsPassTest, GpuMatchesTheCpuReference) {
  Rigged cpu = Rig(test::CachedHand(60'000));
  cpu.job.Run(2);
  Rigged gpu = Rig(test::CachedHand(60'000));
  SkinWeightsPass pass(ctx());
  pass.Run(gpu.job);
  EXPECT_TRUE(gpu.stats.converged);
  EXPECT_GT(gpu.stats.sweeps, 2u);
  ExpectSameResults(cpu, gpu);
  // Run again on the kept buffers: same answer.
  Rigged again = Rig(test::CachedHand(60'000));
  pass.Run(again.job);
  EXPECT_EQ(again.joints, gpu.joints);
  EXPECT_EQ(again.weights, gpu.weights);
}

TEST_F(SkinWeightsPassTest, GpuMatchesAcrossChunksAndWithoutConnectivity) {
  for (bool connectivity : {true, false}) {
    Rigged cpu = Rig(test::CachedHand(20'000));
    cpu.job.use_connectivity = connectivity;
    cpu.job.smoothing_iterations = 3;
    cpu.job.Run(2);
    Rigged gpu = Rig(test::CachedHand(20'000));
    gpu.job.use_connectivity = connectivity;
    gpu.job.smoothing_iterations = 3;
    SkinWeightsPass pass(ctx());
    pass.max_chunk_vertices = 4096;  // five chunks: bindings at offsets, rows crossing chunk ends
    pass.Run(gpu.job);
    ExpectSameResults(cpu, gpu);
  }
}

TEST_F(SkinWeightsPassTest, GpuMatchesAtTheShortestAndALongReach) {
  // Reach 2: the ambiguous vertices next to no seed are reached by no group (the weights'
  // fallback to every bone). Reach 3000 (30 mm) with 2 inner sweeps a block: paths cross many
  // blocks, and blocks stop at the inner-sweep cap and resume from their pending vertices in a
  // later sweep.
  for (uint32_t reach : {2u, 3000u}) {
    SCOPED_TRACE("reach " + std::to_string(reach));
    Rigged cpu = Rig(test::CachedHand(60'000));
    cpu.job.reach = reach;
    cpu.job.Run(2);
    Rigged gpu = Rig(test::CachedHand(60'000));
    gpu.job.reach = reach;
    SkinWeightsPass pass(ctx());
    pass.max_chunk_vertices = 16384;
    if (reach > 2) pass.max_inner_sweeps = 2;
    pass.Run(gpu.job);
    EXPECT_TRUE(gpu.stats.converged);
    ExpectSameResults(cpu, gpu);
    std::printf("reach %u: %u sweeps, %u fallback vertices\n", reach, gpu.stats.sweeps, gpu.stats.fallback_vertices);
    if (reach == 2) {
      EXPECT_GT(cpu.stats.fallback_vertices, 0u);
    }
  }
}

TEST(SkinWeights, InvalidJobsAreRejectedWithTheReason) {
  Rigged r = Rig(test::CachedHand(20'000));
  EXPECT_TRUE(r.job.Validate()) << r.job.Validate().why;
  SkinWeightsJob bad = r.job;
  bad.weights = bad.weights.subspan(4);
  EXPECT_NE(bad.Validate().why.find("4 entries per vertex"), std::string::npos);
  bad = r.job;
  bad.graph_offsets = bad.graph_offsets.subspan(1);
  EXPECT_NE(bad.Validate().why.find("vertex graph"), std::string::npos);
  bad = r.job;
  bad.reach = 70000;
  EXPECT_NE(bad.Validate().why.find("reach"), std::string::npos);
  std::vector<SkinBone> bones = r.bones;
  bones[3].blend_width = 0.0f;
  bad = r.job;
  bad.bones = bones;
  EXPECT_NE(bad.Validate().why.find("bone 3"), std::string::npos);
  EXPECT_THROW(bad.Run(1), RigError);
  std::vector<uint32_t> edges = r.graph.neighbours;
  edges[0] = static_cast<uint32_t>(r.n());
  bad = r.job;
  bad.graph_edges = edges;
  EXPECT_NE(bad.Validate().why.find("leads to vertex"), std::string::npos);
}

TEST(SkinBones, TwentyBonesWithRadiiFromTheMesh) {
  Rigged r = Rig(test::CachedHand(60'000));
  ASSERT_EQ(r.bones.size(), 20u);
  for (const SkinBone& b : r.bones) {
    EXPECT_FALSE(JointFinger(static_cast<int>(b.joint)) && b.joint == static_cast<uint32_t>(FingerTipJoint(*JointFinger(b.joint))));
    EXPECT_GT(b.radius, 0.004f) << kJointNames[b.joint];
    EXPECT_LT(b.radius, 0.04f) << kJointNames[b.joint];
    EXPECT_NEAR(b.blend_width, 0.5f * b.radius, 1e-7f);
  }
  // Finger phalanges taper towards the tip; the forearm is the thickest.
  EXPECT_GT(r.bones[0].radius, r.bones[5].radius);
  const auto joint_bone = [&](Joint j) {
    return *std::find_if(r.bones.begin(), r.bones.end(), [&](const SkinBone& b) { return b.joint == static_cast<uint32_t>(JointIndex(j)); });
  };
  EXPECT_GT(joint_bone(Joint::MiddlePhalanxProximal).radius, joint_bone(Joint::MiddlePhalanxDistal).radius);
  // Contacts: index and middle phalanges touch; a metacarpal touches only the thumb's phalanges.
  const SkinBone index_prox = joint_bone(Joint::IndexPhalanxProximal);
  EXPECT_NE(index_prox.contact_mask, 0u);
  EXPECT_EQ(std::popcount(joint_bone(Joint::MiddleMetacarpal).contact_mask), 2);
}

}  // namespace
}  // namespace handrig
