// Linear blend skinning (the CPU reference) and how the automatic weights hold up when each
// finger joint bends to 90 degrees.
#include "tests/rig_deformation.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "compute/rig/hand_model.h"
#include "compute/rig/rig_error.h"
#include "compute/rig/skeleton.h"
#include "compute/rig/skin_bones.h"
#include "compute/rig/skin_weights.h"
#include "compute/rig/skinning.h"
#include "compute/rig/vertex_graph.h"
#include "tests/rig_test_hands.h"
#include "core/vertex_normals.h"

namespace handrig {
namespace {

constexpr double kPi = 3.14159265358979323846;

// ---------------------------------------------------------------------------------------------
// SkinningJob

struct Cloud {
  std::vector<float> positions = {0.01f, 0.02f, 0.03f, -0.02f, 0.05f, 0.0f, 0.0f, 0.0f, 0.1f};
  std::vector<float> normals = {1, 0, 0, 0, 0.6f, 0.8f, 0, 1, 0};
  std::vector<uint16_t> joints = {5, 0, 0, 0, 5, 6, 0, 0, 6, 0, 0, 0};
  std::vector<float> weights = {1, 0, 0, 0, 0.5f, 0.5f, 0, 0, 1, 0, 0, 0};
  std::vector<float> out_p = std::vector<float>(9), out_n = std::vector<float>(9);
};

SkinningJob Job(Cloud& c, std::span<const glm::mat4> m) {
  return SkinningJob{{c.positions, c.normals, c.joints, c.weights, c.out_p, c.out_n}, m};
}

TEST(SkinningJob, RestPoseLeavesTheMeshAlone) {
  Cloud c;
  std::vector<glm::mat4> m(kJointCount, glm::mat4(1.0f));
  Job(c, m).Run(1);
  EXPECT_EQ(c.out_p, c.positions);
  for (size_t i = 0; i < 9; ++i) EXPECT_NEAR(c.out_n[i], c.normals[i], 1e-6f);
}

TEST(SkinningJob, RigidAndBlendedTransforms) {
  Cloud c;
  std::vector<glm::mat4> m(kJointCount, glm::mat4(1.0f));
  const glm::mat4 turn = glm::translate(glm::mat4(1.0f), glm::vec3(0.1f, 0, 0)) *
                         glm::rotate(glm::mat4(1.0f), static_cast<float>(kPi / 2), glm::vec3(0, 0, 1));
  m[5] = turn;  // joint 6 stays
  Job(c, m).Run(1);
  // Vertex 0 fully on joint 5: rigidly turned (x -> y), then moved 0.1 along x.
  EXPECT_NEAR(c.out_p[0], 0.1f - 0.02f, 1e-6f);
  EXPECT_NEAR(c.out_p[1], 0.01f, 1e-6f);
  EXPECT_NEAR(c.out_p[2], 0.03f, 1e-6f);
  EXPECT_NEAR(c.out_n[0], 0.0f, 1e-6f);
  EXPECT_NEAR(c.out_n[1], 1.0f, 1e-6f);
  // Vertex 1 half on each: the average of the two transformed points; unit normal.
  const glm::vec3 p1(-0.02f, 0.05f, 0.0f);
  const glm::vec3 avg = 0.5f * (glm::vec3(turn * glm::vec4(p1, 1.0f)) + p1);
  EXPECT_NEAR(c.out_p[3], avg.x, 1e-6f);
  EXPECT_NEAR(c.out_p[4], avg.y, 1e-6f);
  EXPECT_NEAR(glm::length(glm::vec3(c.out_n[3], c.out_n[4], c.out_n[5])), 1.0f, 1e-6f);
  // Vertex 2 on the unmoved joint.
  EXPECT_EQ(c.out_p[8], 0.1f);
}

TEST(SkinningJob, InvalidJobsThrow) {
  Cloud c;
  std::vector<glm::mat4> m(6, glm::mat4(1.0f));  // joint 6 has no matrix
  const std::string why = Job(c, m).Validate().why;
  EXPECT_NE(why.find("uses joint 6 of 6"), std::string::npos) << why;
  try {
    Job(c, m).Run(1);
    FAIL() << "a joint without a matrix was accepted";
  } catch (const RigError& e) {
    EXPECT_EQ(std::string(e.what()), "skinning: " + why);
  }
  c.out_p.pop_back();
  EXPECT_EQ(Job(c, m).Validate().why.rfind("out_positions: ", 0), 0u) << Job(c, m).Validate().why;
}

// ---------------------------------------------------------------------------------------------
// DeformationJob

TEST(DeformationJob, CountsCollapsedAndInvertedTrianglesAmongTheMovedOnes) {
  // Three separate triangles: one on a joint that does not move, one squashed, one flipped.
  const std::vector<float> rest = {0, 0, 0, 1, 0, 0, 0, 1, 0,  0, 0, 1, 1, 0, 1, 0, 1, 1,  0, 0, 2, 1, 0, 2, 0, 1, 2};
  std::vector<float> posed = rest;
  posed[13] = 0.05f;                 // triangle 2's second corner almost on its first edge: area / 20
  posed[16] = 0.05f;
  posed[21] = -1.0f;                 // triangle 3 mirrored in x: same area, normal flipped
  const std::vector<uint32_t> idx = {0, 1, 2, 3, 4, 5, 6, 7, 8};
  std::vector<uint16_t> joints(36, 0);
  std::vector<float> weights(36, 0.0f);
  for (int v = 0; v < 9; ++v) {
    joints[4 * v] = v < 3 ? 0 : 7;
    weights[4 * v] = 1.0f;
  }
  std::vector<glm::mat4> m(kJointCount, glm::mat4(1.0f));
  m[7] = glm::translate(glm::mat4(1.0f), glm::vec3(0, 0, 1e-3f));  // joint 7 "moves" (no rotation)
  DeformationJob job{rest, posed, idx, joints, weights, m, 0.1f};
  ASSERT_TRUE(job.Validate()) << job.Validate().why;
  EXPECT_EQ((DeformationJob{rest, posed, idx, joints, weights, std::span(m).first(7), 0.1f}.Validate().why),
            "joints: vertex 3 uses joint 7 of 7");
  const DeformationStats s = job.Run(1);
  EXPECT_EQ(s.triangles, 3u);
  EXPECT_EQ(s.affected, 2u);
  EXPECT_EQ(s.collapsed, 1u);
  EXPECT_EQ(s.inverted, 1u);
  EXPECT_DOUBLE_EQ(s.collapsed_fraction(), 0.5);
}

// ---------------------------------------------------------------------------------------------
// Bending every finger joint of a synthetic hand to 90 degrees

struct Bendable {
  const synth::GeneratedHand* hand = nullptr;
  Skeleton skeleton;
  std::vector<float> positions, normals;
  std::vector<SkinBone> bones;
  std::vector<uint16_t> joints;
  std::vector<float> weights;
  std::vector<int> finger;  // per vertex: the finger it unambiguously belongs to, -1 elsewhere

  size_t n() const { return positions.size() / 3; }
};

// "Vertices of a finger": nearest to one of its phalanges, every other finger's phalanges at
// least 1.5 x farther, and beyond the finger's web level (its roots) along its proximal phalanx.
std::vector<int> FingerMembership(const Bendable& b) {
  std::vector<int> out(b.n(), -1);
  std::array<float, kFingerCount> web_level{};
  for (int f = 0; f < kFingerCount; ++f) {
    const int mcp = FingerFirstJoint(static_cast<Finger>(f)) + 1;
    const glm::dvec3 a = b.skeleton.position(mcp), d = glm::normalize(b.skeleton.position(mcp + 1) - a);
    double level = 0.0;
    for (const glm::dvec3& root : b.hand->truth->fingers[f].roots) {
      level = std::max(level, glm::dot(glm::dvec3(b.skeleton.input_to_model * glm::dvec4(root, 1.0)) - a, d));
    }
    web_level[f] = static_cast<float>(level);
  }
  for (size_t v = 0; v < b.n(); ++v) {
    const glm::vec3 p(b.positions[3 * v], b.positions[3 * v + 1], b.positions[3 * v + 2]);
    std::array<float, kFingerCount> best;
    best.fill(3e38f);
    float nearest_any = 3e38f;
    for (const SkinBone& bone : b.bones) {
      const glm::vec3 ab = bone.end - bone.start;
      const float d = std::sqrt(SegmentDistance2(p, bone.start, ab, 1.0f / glm::dot(ab, ab)));
      nearest_any = std::min(nearest_any, d);
      if (bone.group != static_cast<uint32_t>(SkinGroup::Palm)) {
        float& f = best[bone.group - 1];
        f = std::min(f, d);
      }
    }
    const int f = static_cast<int>(std::min_element(best.begin(), best.end()) - best.begin());
    if (best[f] > nearest_any) continue;  // nearest to the palm
    bool clear = true;
    for (int g = 0; g < kFingerCount; ++g) clear = clear && (g == f || best[g] >= 1.5f * best[f]);
    const int mcp = FingerFirstJoint(static_cast<Finger>(f)) + 1;
    const glm::vec3 a(b.skeleton.position(mcp)), d(glm::normalize(b.skeleton.position(mcp + 1) - b.skeleton.position(mcp)));
    if (clear && glm::dot(p - a, d) > web_level[f]) out[v] = f;
  }
  return out;
}

Bendable MakeBendable(const synth::GeneratedHand& hand, bool connectivity) {
  Bendable b;
  b.hand = &hand;
  b.skeleton = BuildSkeleton(*hand.truth);
  b.positions = ToModelSpace(b.skeleton, hand.mesh.positions);
  b.normals.resize(b.positions.size());
  ComputeVertexNormals(b.positions, hand.mesh.indices, b.normals);
  b.bones = MakeSkinBones(b.skeleton, b.positions);
  const VertexGraph g = BuildVertexGraph(b.positions, hand.mesh.indices, 1e-5f, 2);
  b.joints.resize(4 * b.n());
  b.weights.resize(4 * b.n());
  SkinWeightsJob job;
  job.positions = b.positions;
  job.graph_offsets = g.offsets;
  job.graph_edges = g.neighbours;
  job.bones = b.bones;
  job.use_connectivity = connectivity;
  job.joints = b.joints;
  job.weights = b.weights;
  ScaleSkinWeightsToHand(job, b.skeleton.hand_length_m);
  job.Run(2);
  b.finger = FingerMembership(b);
  return b;
}

struct BendResult {
  DeformationStats stats;
  size_t other_vertices = 0;    // vertices of the other fingers
  size_t other_weighted = 0;    // of those, with weight on a joint the bend moves
  double other_max_move = 0.0;  // their largest displacement (m)
};

BendResult Bend(const Bendable& b, int joint) {
  std::array<glm::dquat, kJointCount> pose;
  pose.fill(glm::dquat(1, 0, 0, 0));
  pose[joint] = glm::angleAxis(-kPi / 2, glm::dvec3(1, 0, 0));  // flexion: -Z turns towards -Y (palmar)
  const auto m = SkinMatrices(b.skeleton, pose);
  std::vector<float> posed(b.positions.size()), posed_n(b.positions.size());
  SkinningJob{{b.positions, b.normals, b.joints, b.weights, posed, posed_n}, m}.Run(2);
  BendResult r;
  r.stats = DeformationJob{b.positions, posed, b.hand->mesh.indices, b.joints, b.weights, m, 0.1f}.Run(2);
  const int bent_finger = static_cast<int>(*JointFinger(joint));
  for (size_t v = 0; v < b.n(); ++v) {
    if (b.finger[v] < 0 || b.finger[v] == bent_finger) continue;
    ++r.other_vertices;
    bool weighted = false;
    for (int i = 0; i < 4; ++i) weighted = weighted || (b.weights[4 * v + i] > 0.0f && m[b.joints[4 * v + i]] != glm::mat4(1.0f));
    r.other_weighted += weighted;
    const glm::vec3 d(posed[3 * v] - b.positions[3 * v], posed[3 * v + 1] - b.positions[3 * v + 1],
                      posed[3 * v + 2] - b.positions[3 * v + 2]);
    r.other_max_move = std::max<double>(r.other_max_move, glm::length(d));
  }
  return r;
}

// The finger joints: MCP, PIP, DIP of each finger; MCP and IP of the thumb (its CMC does not
// flex 90 degrees).
std::vector<int> FingerJoints() {
  std::vector<int> j;
  for (int f = 0; f < kFingerCount; ++f) {
    for (int k = FingerFirstJoint(static_cast<Finger>(f)) + 1; k < FingerTipJoint(static_cast<Finger>(f)); ++k) j.push_back(k);
  }
  return j;
}

TEST(Deformation, EveryFingerJointBentTo90DegreesHoldsUp) {
  const Bendable b = MakeBendable(test::CachedHand(100'000), true);
  std::printf("%-34s %9s %10s %10s %14s\n", "joint bent 90 deg", "affected", "collapsed", "inverted", "other fingers");
  size_t total_collapsed = 0, total_inverted = 0, total_affected = 0;
  for (int j : FingerJoints()) {
    const BendResult r = Bend(b, j);
    std::printf("%-34s %9zu %9.3f%% %9.3f%% %6zu weighted of %zu, moved %.1g m\n", std::string(kJointNames[j]).c_str(),
                r.stats.affected, 100.0 * r.stats.collapsed_fraction(), 100.0 * r.stats.inverted_fraction(),
                r.other_weighted, r.other_vertices, r.other_max_move);
    ASSERT_GT(r.stats.affected, 2000u);
    ASSERT_GT(r.other_vertices, 20'000u);
    EXPECT_LT(r.stats.collapsed_fraction(), 0.005) << kJointNames[j];
    EXPECT_LT(r.stats.inverted_fraction(), 0.05) << kJointNames[j];
    EXPECT_EQ(r.other_weighted, 0u) << kJointNames[j] << ": skin of another finger follows this bend";
    EXPECT_LT(r.other_max_move, 1e-6) << kJointNames[j];
    total_collapsed += r.stats.collapsed;
    total_inverted += r.stats.inverted;
    total_affected += r.stats.affected;
  }
  const size_t all = b.hand->mesh.triangle_count();
  std::printf("all 14 bends: collapsed %.3f%%, inverted %.3f%% of the moved triangles (%.3f%% / %.3f%% of all)\n",
              100.0 * total_collapsed / total_affected, 100.0 * total_inverted / total_affected,
              100.0 * total_collapsed / (14.0 * all), 100.0 * total_inverted / (14.0 * all));
  EXPECT_LT(static_cast<double>(total_inverted) / total_affected, 0.03);
}

TEST(Deformation, NearlyTouchingFingersKeepTheirSkinWhereEuclideanWeightsDoNot) {
  // No spread: neighbouring fingers diverge by only 2 degrees and their bases blend together.
  const synth::GeneratedHand& hand = test::CachedHand(100'000, 0.0);
  size_t leaks[2] = {0, 0};
  for (bool connectivity : {true, false}) {
    const Bendable b = MakeBendable(hand, connectivity);
    for (int j : FingerJoints()) leaks[connectivity] += Bend(b, j).other_weighted;
  }
  std::printf("other-finger vertices following a bend, summed over the 14 bends: connectivity %zu, Euclidean %zu\n",
              leaks[1], leaks[0]);
  EXPECT_EQ(leaks[1], 0u);
  EXPECT_GT(leaks[0], 100u);
}

}  // namespace
}  // namespace handrig
