#include "compute/rig/simplify.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "compute/rig/rig.h"
#include "compute/rig/rig_error.h"
#include "compute/rig/skinning.h"
#include "compute/rig/surface_deviation.h"
#include "tests/rig_deformation.h"
#include "tests/rig_test_hands.h"

namespace handrig {
namespace {

// The full-resolution rigged model of a synthetic hand (CPU reference weights), and its skeleton.
const RiggedHand& FullRig() {
  static const RiggedHand rig = [] {
    const synth::GeneratedHand& hand = test::CachedHand(100'000);
    RigHandOptions o;
    o.threads = 2;
    return RigHand(nullptr, hand.mesh, *hand.truth, o);
  }();
  return rig;
}
const io::HandModel& FullModel() { return FullRig().model; }

SurfaceDeviation Deviation(const io::ModelMesh& full, const io::ModelMesh& copy) {
  SurfaceDeviation d;
  SurfaceDeviationJob job{full.positions, full.indices, copy.positions, copy.indices, &d};
  job.Run(2);
  return d;
}

// Collapsed and inverted triangles over the 14 finger joints each bent 90 degrees
// (tests/rig_deformation.h), as fractions of the moved triangles.
std::pair<double, double> BentJoints(const Skeleton& skeleton, const io::ModelMesh& mesh) {
  size_t collapsed = 0, inverted = 0, affected = 0;
  for (int f = 0; f < kFingerCount; ++f) {
    for (int j = FingerFirstJoint(static_cast<Finger>(f)) + 1; j < FingerTipJoint(static_cast<Finger>(f)); ++j) {
      std::array<glm::dquat, kJointCount> pose;
      pose.fill(glm::dquat(1, 0, 0, 0));
      pose[j] = glm::angleAxis(-3.14159265358979323846 / 2, glm::dvec3(1, 0, 0));
      const auto m = SkinMatrices(skeleton, pose);
      std::vector<float> posed(mesh.positions.size()), posed_n(mesh.positions.size());
      SkinningJob{{mesh.positions, mesh.normals, mesh.joints, mesh.weights, posed, posed_n}, m}.Run(2);
      const DeformationStats s = DeformationJob{mesh.positions, posed, mesh.indices, mesh.joints, mesh.weights, m, 0.1f}.Run(2);
      collapsed += s.collapsed, inverted += s.inverted, affected += s.affected;
    }
  }
  return {static_cast<double>(collapsed) / static_cast<double>(affected),
          static_cast<double>(inverted) / static_cast<double>(affected)};
}

TEST(SimplifySkinnedMesh, LandsNearTheTargetAndCarriesWeightsOver) {
  const io::ModelMesh& full = FullModel().mesh;
  const io::ModelMesh copy = full;
  for (size_t target : {30'000, 10'000}) {
    SimplifyReport rep;
    const io::ModelMesh s = SimplifySkinnedMesh(full, target, &rep);
    std::printf("%zu -> %zu vertices (target %zu), %zu triangles, %d pass(es), error %.3f mm, %zu normals from the "
                "full mesh, %zu back-to-back triangles dropped\n",
                full.vertex_count(), s.vertex_count(), target, s.triangle_count(), rep.passes, rep.error * 1000.0,
                rep.normals_from_full, rep.dropped_triangles);
    EXPECT_LT(rep.normals_from_full, s.vertex_count() / 1000);
    EXPECT_EQ(rep.vertices, s.vertex_count());
    EXPECT_NEAR(static_cast<double>(s.vertex_count()), static_cast<double>(target), 0.05 * target);
    EXPECT_NEAR(static_cast<double>(s.triangle_count()), 2.0 * s.vertex_count(), 0.05 * s.vertex_count());
    EXPECT_LT(rep.error, 1e-3);  // under a millimetre from the full surface
    ASSERT_EQ(rep.source_vertex.size(), s.vertex_count());
    for (uint32_t i : s.indices) ASSERT_LT(i, s.vertex_count());
    for (size_t v = 0; v < s.vertex_count(); ++v) {
      const uint32_t src = rep.source_vertex[v];
      ASSERT_LT(src, full.vertex_count());
      for (int k = 0; k < 3; ++k) ASSERT_EQ(s.positions[3 * v + k], full.positions[3 * size_t{src} + k]);
      for (int k = 0; k < 4; ++k) {
        ASSERT_EQ(s.joints[4 * v + k], full.joints[4 * size_t{src} + k]);
        ASSERT_EQ(s.weights[4 * v + k], full.weights[4 * size_t{src} + k]);
      }
      const float len = std::sqrt(s.normals[3 * v] * s.normals[3 * v] + s.normals[3 * v + 1] * s.normals[3 * v + 1] +
                                  s.normals[3 * v + 2] * s.normals[3 * v + 2]);
      ASSERT_NEAR(len, 1.0f, 1e-4f);
      // Recomputed normals still face the way the full mesh's do there.
      float dot = 0.0f;
      for (int k = 0; k < 3; ++k) dot += s.normals[3 * v + k] * full.normals[3 * size_t{src} + k];
      ASSERT_GT(dot, 0.0f) << "vertex " << v;
    }
  }
  EXPECT_EQ(full.positions, copy.positions);  // the full model is kept as it was
  EXPECT_EQ(full.indices, copy.indices);
}

// The clustering pre-pass very large scans get (forced here on a 100k-vertex hand): the same
// guarantees, and a surface about as close to the full one as the direct path's.
TEST(SimplifySkinnedMesh, ClusteringPrePassKeepsTheGuarantees) {
  const io::ModelMesh& full = FullModel().mesh;
  const size_t target = 5'000;
  SimplifyReport direct, clustered;
  const io::ModelMesh d = SimplifySkinnedMesh(full, target, &direct);
  const io::ModelMesh c = SimplifySkinnedMesh(full, target, &clustered, {.sloppy_above_triangles = 1000, .sloppy_min_triangles = 500});
  EXPECT_EQ(direct.sloppy_triangles, 0u);
  ASSERT_GT(clustered.sloppy_triangles, 0u) << "the pre-pass ran";
  EXPECT_LT(clustered.sloppy_triangles, full.triangle_count() / 2);
  EXPECT_GE(clustered.sloppy_triangles, static_cast<size_t>(SimplifyOptions{}.sloppy_multiple * 2 * target * 0.95));
  std::printf("direct: %zu vertices, error %.3f mm; clustered to %zu triangles first: %zu vertices, error %.3f mm\n",
              d.vertex_count(), direct.error * 1e3, clustered.sloppy_triangles, c.vertex_count(), clustered.error * 1e3);
  EXPECT_NEAR(static_cast<double>(c.vertex_count()), static_cast<double>(target), 0.05 * target);
  EXPECT_LT(clustered.error, 1e-3);
  EXPECT_LT(clustered.error, 3.0 * direct.error + 1e-4);
  EXPECT_LT(clustered.normals_from_full, c.vertex_count() / 100);
  for (uint32_t i : c.indices) ASSERT_LT(i, c.vertex_count());
  for (size_t v = 0; v < c.vertex_count(); ++v) {
    const uint32_t src = clustered.source_vertex[v];
    ASSERT_LT(src, full.vertex_count());
    for (int k = 0; k < 3; ++k) ASSERT_EQ(c.positions[3 * v + k], full.positions[3 * size_t{src} + k]);
    for (int k = 0; k < 4; ++k) ASSERT_EQ(c.weights[4 * v + k], full.weights[4 * size_t{src} + k]);
  }
}

// The playback copy's quality, what a faster simplification must keep: its surface within a
// fraction of a millimetre of the full one both ways (sampled), no triangle facing against the
// full surface or degenerate, and at the bent joints no more collapsed or inverted triangles than
// the full mesh has there. Direct and with the clustering pre-pass (what scans above 1M
// triangles get), at the target's ratio of a 1M-vertex scan to 100k and beyond.
TEST(SimplifySkinnedMesh, PlaybackCopyStaysOnTheSurfaceAndHoldsUpAtTheJoints) {
  const io::ModelMesh& full = FullModel().mesh;
  const auto [full_collapsed, full_inverted] = BentJoints(FullRig().skeleton, full);
  std::printf("full mesh, 14 joints bent: collapsed %.3f%%, inverted %.3f%% of the moved triangles\n", 100 * full_collapsed,
              100 * full_inverted);
  struct Case {
    size_t target, sloppy_above;
    double max_mm, p99_mm, mean_mm;  // bounds on both directions, ~1.3 x what the method gives (issue 17)
  };
  // The forced pre-pass here clusters a 100k hand to twice the target's triangles: cells 3 x
  // coarser than a 1M scan's (whose pre-pass keeps 400k triangles), hence the looser maxima (the
  // pre-pass to four times gave 0.51 / 0.92 mm; bench_simplify on a 1M scan: 0.52 against 0.42).
  for (const Case c : {Case{10'000, kSloppyAboveTriangles, 0.45, 0.2, 0.06}, Case{10'000, 1000, 1.1, 0.24, 0.065}, Case{5'000, 1000, 1.4, 0.33, 0.085}}) {
    SimplifyReport rep;
    const io::ModelMesh s = SimplifySkinnedMesh(full, c.target, &rep, {.sloppy_above_triangles = c.sloppy_above, .sloppy_min_triangles = 500});
    const SurfaceDeviation d = Deviation(full, s);
    const auto [collapsed, inverted] = BentJoints(FullRig().skeleton, s);
    std::printf("%zu -> %zu vertices (target %zu, clustered to %zu triangles first), %d pass(es): copy -> full mean %.3f "
                "p99 %.3f max %.3f mm, full -> copy mean %.3f p99 %.3f max %.3f mm, %zu flipped, %zu degenerate; bent: "
                "collapsed %.3f%%, inverted %.3f%%\n",
                full.vertex_count(), s.vertex_count(), c.target, rep.sloppy_triangles, rep.passes, d.copy_to_full_mean * 1e3,
                d.copy_to_full_p99 * 1e3, d.copy_to_full_max * 1e3, d.full_to_copy_mean * 1e3, d.full_to_copy_p99 * 1e3,
                d.full_to_copy_max * 1e3, d.flipped, d.degenerate, 100 * collapsed, 100 * inverted);
    EXPECT_NEAR(static_cast<double>(s.vertex_count()), static_cast<double>(c.target), 0.05 * c.target);
    EXPECT_LT(d.copy_to_full_max, c.max_mm * 1e-3);
    EXPECT_LT(d.full_to_copy_max, c.max_mm * 1e-3);
    EXPECT_LT(d.copy_to_full_p99, c.p99_mm * 1e-3);
    EXPECT_LT(d.full_to_copy_p99, c.p99_mm * 1e-3);
    EXPECT_LT(d.copy_to_full_mean, c.mean_mm * 1e-3);
    EXPECT_LT(d.full_to_copy_mean, c.mean_mm * 1e-3);
    EXPECT_LT(d.flipped, s.triangle_count() / 100);  // 0.1-0.8 %: folds at creases (the full mesh has 0.03 %)
    EXPECT_EQ(d.degenerate, 0u);
    EXPECT_LE(collapsed, full_collapsed + 0.0002);
    EXPECT_LE(inverted, full_inverted + 0.0025);
  }
}

// The checker itself: a copy that is the full mesh is at distance 0 with its own folds alone; moving
// one vertex out shows as that distance, turning triangles over counts them.
TEST(SurfaceDeviationJob, MeasuresDistanceAndFlips) {
  const io::ModelMesh& full = FullModel().mesh;
  SurfaceDeviation same = Deviation(full, full);
  EXPECT_LT(same.copy_to_full_max, 1e-12);  // midpoints and centroids, rounded
  EXPECT_EQ(same.full_to_copy_max, 0.0);
  EXPECT_LT(same.flipped, full.triangle_count() / 1000);  // the full mesh's own folds
  EXPECT_EQ(same.degenerate, 0u);
  io::ModelMesh moved = full;
  const uint32_t v = moved.indices[0];
  for (int k = 0; k < 3; ++k) moved.positions[3 * v + k] += 0.002f * moved.normals[3 * v + k];  // 2 mm out
  const SurfaceDeviation d = Deviation(full, moved);
  EXPECT_GT(d.full_to_copy_max, 0.0);  // the old vertex lies under the tent its triangles now make
  EXPECT_LT(d.full_to_copy_max, 2.0e-3);
  EXPECT_GT(d.copy_to_full_max, 0.5e-3);
  EXPECT_LT(d.copy_to_full_max, 2.0e-3);
  io::ModelMesh flipped = full;
  for (size_t t = 0; t < 10; ++t) std::swap(flipped.indices[3 * t + 1], flipped.indices[3 * t + 2]);
  EXPECT_EQ(Deviation(full, flipped).flipped, same.flipped + 10);
  io::ModelMesh degenerate = full;
  degenerate.indices[1] = degenerate.indices[0];
  EXPECT_EQ(Deviation(full, degenerate).degenerate, 1u);
  EXPECT_THROW(SurfaceDeviationJob{}.Run(), std::invalid_argument);
  SurfaceDeviation out;
  SurfaceDeviationJob bad{full.positions, full.indices, degenerate.positions, degenerate.indices, &out};
  EXPECT_TRUE(bad.Validate());
  std::vector<uint32_t> past = degenerate.indices;
  past[4] = static_cast<uint32_t>(degenerate.positions.size() / 3);
  bad.copy_indices = past;
  EXPECT_EQ(bad.Validate().why, "copy indices: one past the vertex count");
  bad.result = nullptr;
  EXPECT_EQ(bad.Validate().why, "result: not set");
}

TEST(SimplifySkinnedMesh, PlaybackMeshSkinsLikeTheFullMesh) {
  const io::ModelMesh& full = FullModel().mesh;
  SimplifyReport rep;
  const io::ModelMesh s = SimplifySkinnedMesh(full, 20'000, &rep);
  std::vector<glm::mat4> m(kJointCount, glm::mat4(1.0f));
  m[JointIndex(Joint::IndexPhalanxProximal)] = glm::rotate(glm::mat4(1.0f), 0.5f, glm::vec3(1, 0, 0));
  m[JointIndex(Joint::IndexPhalanxIntermediate)] = m[JointIndex(Joint::IndexPhalanxProximal)];
  auto skin = [&](const io::ModelMesh& mesh) {
    std::vector<float> out(mesh.positions.size());
    SkinningJob j;
    j.joint_matrices = m;
    j.positions = mesh.positions;
    j.joints = mesh.joints;
    j.weights = mesh.weights;
    j.out_positions = out;
    j.Run(2);
    return out;
  };
  const auto pf = skin(full), ps = skin(s);
  for (size_t v = 0; v < s.vertex_count(); ++v) {
    for (int k = 0; k < 3; ++k) ASSERT_EQ(ps[3 * v + k], pf[3 * size_t{rep.source_vertex[v]} + k]);
  }
}

TEST(SimplifySkinnedMesh, SmallTargetsAndBadMeshes) {
  const io::ModelMesh& full = FullModel().mesh;
  SimplifyReport rep;
  const io::ModelMesh same = SimplifySkinnedMesh(full, full.vertex_count() + 1, &rep);
  EXPECT_EQ(same.positions, full.positions);
  EXPECT_EQ(rep.source_vertex.size(), full.vertex_count());
  EXPECT_THROW(SimplifySkinnedMesh(full, 3), RigError);
  io::ModelMesh bad = full;
  bad.weights.pop_back();
  EXPECT_THROW(SimplifySkinnedMesh(bad, 1000), RigError);
  bad = full;
  bad.indices[5] = static_cast<uint32_t>(full.vertex_count());
  EXPECT_THROW(SimplifySkinnedMesh(bad, 1000), RigError);
}

}  // namespace
}  // namespace handrig
