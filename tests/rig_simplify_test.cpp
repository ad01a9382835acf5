#include "compute/rig/simplify.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "compute/rig/rig.h"
#include "compute/rig/rig_error.h"
#include "compute/rig/skinning.h"
#include "tests/rig_test_hands.h"

namespace handrig {
namespace {

// The full-resolution rigged model of a synthetic hand (CPU reference weights).
const io::HandModel& FullModel() {
  static const io::HandModel model = [] {
    const synth::GeneratedHand& hand = test::CachedHand(100'000);
    RigHandOptions o;
    o.threads = 2;
    return RigHand(nullptr, hand.mesh, *hand.truth, o).model;
  }();
  return model;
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
  const io::ModelMesh c = SimplifySkinnedMesh(full, target, &clustered, /*sloppy_above_triangles=*/1000);
  EXPECT_EQ(direct.sloppy_triangles, 0u);
  ASSERT_GT(clustered.sloppy_triangles, 0u) << "the pre-pass ran";
  EXPECT_LT(clustered.sloppy_triangles, full.triangle_count() / 2);
  EXPECT_GE(clustered.sloppy_triangles, 4 * 2 * target * 95 / 100);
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
