// GPU skinning (LBS and DQS) against the CPU references, on a rigged generated hand.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include <glm/gtc/matrix_transform.hpp>

#include "compute/play/dq_skinning.h"
#include "compute/play/oct_normal.h"
#include "compute/play/skin_pass.h"
#include "compute/rig/rig.h"
#include "compute/rig/rig_error.h"
#include "tests/rig_test_hands.h"
#include "tests/vulkan_test.h"

namespace handrig {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

const RiggedHand& Hand() {
  static const RiggedHand hand = [] {
    const synth::GeneratedHand& g = test::CachedHand(20'000);
    RigHandOptions o;
    o.threads = 2;
    return RigHand(nullptr, g.mesh, *g.truth, o);
  }();
  return hand;
}

SkinMesh MeshOf(const io::HandModel& m) {
  return {m.mesh.positions, m.mesh.normals, m.mesh.joints, m.mesh.weights, static_cast<uint32_t>(m.joints.size())};
}

// A pose that bends every finger and twists the thumb: exercises blends across moving joints.
std::array<glm::mat4, kJointCount> PoseMatrices(const Skeleton& s, double amount) {
  std::array<glm::dquat, kJointCount> r;
  r.fill(glm::dquat(1, 0, 0, 0));
  for (int f = 1; f < kFingerCount; ++f) {
    const int first = FingerFirstJoint(static_cast<Finger>(f));
    for (int k = 1; k <= 3; ++k) r[first + k] = glm::angleAxis(-amount * (40 + 10 * k) * kDeg, glm::dvec3(1, 0, 0));
  }
  r[JointIndex(Joint::ThumbMetacarpal)] = glm::angleAxis(amount * 30 * kDeg, glm::normalize(glm::dvec3(1, 1, 0)));
  r[JointIndex(Joint::ThumbPhalanxProximal)] = glm::angleAxis(amount * 70 * kDeg, glm::dvec3(0, 0, 1));  // twist
  return SkinMatrices(s, r);
}

double MaxDiff(std::span<const float> a, std::span<const float> b) {
  double d = 0;
  for (size_t i = 0; i < a.size(); ++i) d = std::max(d, double(std::fabs(a[i] - b[i])));
  return d;
}

class SkinPassTest : public test::VulkanTest {};

TEST_F(SkinPassTest, GpuMatchesCpuForLbsAndDqs) {
  const RiggedHand& hand = Hand();
  const SkinMesh mesh = MeshOf(hand.model);
  const size_t n = hand.model.mesh.vertex_count();
  ASSERT_GT(n, 5000u);
  std::vector<float> lbs_p(3 * n), lbs_n(3 * n);
  // Unified memory as mapped here, and through staging copies as on a discrete GPU (the copies'
  // barriers under synchronization validation, across re-submissions).
  for (const bool staged : {false, true}) {
    for (SkinMethod method : {SkinMethod::Linear, SkinMethod::DualQuaternion}) {
      SCOPED_TRACE(staged ? "staged" : "mapped");
      SkinPass pass(ctx(), method, mesh, {.force_staging = staged});
      ASSERT_EQ(pass.vertex_count(), n);
      // Several poses through the one recording: each result must be that pose's, not a stale one.
      for (double amount : {1.0, 0.3, 0.0, 0.8}) {
        const auto m = PoseMatrices(hand.skeleton, amount);
        std::vector<float> cpu_p(3 * n), cpu_n(3 * n);
        SkinOnCpu(method, mesh, m, cpu_p, cpu_n, 2);
        pass.Submit(m);
        pass.Wait();
        EXPECT_LT(MaxDiff(pass.positions(), cpu_p), 2e-6) << SkinMethodName(method) << " " << amount;  // metres
        EXPECT_LT(MaxDiff(pass.normals(), cpu_n), 1e-4) << SkinMethodName(method) << " " << amount;
        const double moved = MaxDiff(cpu_p, hand.model.mesh.positions);
        if (amount > 0) {
          EXPECT_GT(moved, 0.01) << "the pose must move the mesh";
        } else {
          EXPECT_LT(moved, 1e-6) << "the rest pose leaves the mesh alone";
        }
        if (amount == 1.0 && method == SkinMethod::Linear) {
          lbs_p = cpu_p;
        } else if (amount == 1.0) {
          EXPECT_GT(MaxDiff(cpu_p, lbs_p), 1e-4) << "DQS and LBS must differ where joints bend";
        }
      }
    }
  }
}

TEST_F(SkinPassTest, PollReportsCompletion) {
  const RiggedHand& hand = Hand();
  SkinPass pass(ctx(), SkinMethod::Linear, MeshOf(hand.model));
  EXPECT_TRUE(pass.Poll());  // nothing submitted
  pass.Submit(PoseMatrices(hand.skeleton, 0.5));
  EXPECT_TRUE(pass.pending());
  while (!pass.Poll()) {
  }
  EXPECT_FALSE(pass.pending());
  std::vector<float> cpu_p(pass.positions().size()), cpu_n(cpu_p.size());
  SkinOnCpu(SkinMethod::Linear, MeshOf(hand.model), PoseMatrices(hand.skeleton, 0.5), cpu_p, cpu_n, 2);
  EXPECT_LT(MaxDiff(pass.positions(), cpu_p), 2e-6);
}

TEST_F(SkinPassTest, BadInputThrows) {
  std::vector<float> p = {0, 0, 0}, w = {1, 0, 0, 0};
  std::vector<uint16_t> j = {3, 0, 0, 0};
  SkinMesh mesh{p, {}, j, w, 2};  // joint 3 of 2
  EXPECT_NE(mesh.Validate().why.find("joint 3"), std::string::npos);
  std::vector<float> heavy = {2.0f, 0, 0, 0}, negative = {1.0f, -0.1f, 0, 0};
  const std::vector<uint16_t> j0 = {0, 1, 0, 0};
  EXPECT_NE((SkinMesh{p, {}, j0, heavy, 2}).Validate().why.find("outside [0, 2)"), std::string::npos);
  EXPECT_NE((SkinMesh{p, {}, j0, negative, 2}).Validate().why.find("vertex 0 has weight -0.1"), std::string::npos);
  EXPECT_THROW(SkinPass(ctx(), SkinMethod::Linear, SkinMesh{p, {}, j0, heavy, 2}), std::invalid_argument);
  EXPECT_THROW(SkinPass(ctx(), SkinMethod::Linear, mesh), std::invalid_argument);
  mesh.joint_count = 4;
  SkinPass pass(ctx(), SkinMethod::DualQuaternion, mesh);
  std::vector<glm::mat4> too_few(3, glm::mat4(1.0f));
  EXPECT_THROW(pass.Submit(too_few), std::invalid_argument);
  std::vector<glm::mat4> scaled(4, glm::mat4(1.0f));
  scaled[2] = glm::scale(glm::mat4(1.0f), glm::vec3(1.2f));
  EXPECT_THROW(pass.Submit(scaled), std::invalid_argument);
  scaled[2] = glm::scale(glm::mat4(1.0f), glm::vec3(-1, 1, 1));  // a mirror
  EXPECT_THROW(pass.Submit(scaled), std::invalid_argument);
  scaled[2] = glm::mat4(1.0f);
  scaled[2][3].y = INFINITY;
  EXPECT_THROW(pass.Submit(scaled), std::invalid_argument);
  scaled[2] = glm::mat4(1.0f);
  EXPECT_NO_THROW(pass.Submit(scaled));
  pass.Wait();
  EXPECT_THROW(ParseSkinMethod("blend"), std::invalid_argument);
}

// The pass's normals travel as octahedral snorm16 pairs: every direction within the stated
// bound, axis and octant-edge directions included, any length, zero kept as zero.
TEST(OctNormal, PackedDirectionsStayWithinTheBound) {
  std::mt19937 rng(11);
  std::normal_distribution<float> g;
  std::vector<glm::vec3> dirs;
  for (int i = 0; i < 200'000; ++i) dirs.emplace_back(g(rng), g(rng), g(rng));
  for (int a = 0; a < 3; ++a) {
    for (float s : {1.0f, -1.0f}) {
      glm::vec3 v(0.0f);
      v[a] = s;
      dirs.push_back(v);
      dirs.push_back(v * 1e-6f);  // length does not matter
      dirs.push_back(v * 1e6f);
    }
  }
  for (float x : {1.0f, -1.0f}) {
    for (float y : {1.0f, -1.0f}) {
      dirs.emplace_back(x, y, 0.0f);  // the fold's edges
      dirs.emplace_back(x, y, 1e-7f);
      dirs.emplace_back(x, y, -1e-7f);
      dirs.emplace_back(x, y, 1.0f);
      dirs.emplace_back(x, y, -1.0f);
    }
  }
  double worst = 0;
  for (const glm::vec3& d : dirs) {
    const glm::vec3 u = glm::normalize(d);
    const glm::vec3 back = UnpackOctNormal(PackOctNormal(d));
    ASSERT_NEAR(glm::length(back), 1.0f, 1e-6f);
    worst = std::max(worst, double(glm::length(back - u)));
  }
  EXPECT_LT(worst, kOctNormalMaxError);
  EXPECT_GT(worst, 1e-6) << "16-bit codes cannot be exact: the test must measure something";
  EXPECT_EQ(PackOctNormal(glm::vec3(0.0f)), kOctNormalZero);
  EXPECT_EQ(UnpackOctNormal(kOctNormalZero), glm::vec3(0.0f));
  EXPECT_EQ(PackOctNormal(glm::vec3(std::nanf(""), 0, 1)), kOctNormalZero);
}

// Packed inputs on the device (octahedral normals, 24-bit weights with u8 joints) against the CPU
// job on the float mesh, both skinnings, positions fetched as one texel or three: a zero normal
// stays zero, joint 255 of 256 is addressed, and a mesh split into slices (64 quads each here, as a device's texel-view limit splits large meshes:
// 65536 texels on SwiftShader) equals the CPU in every slice, the last one partial.
TEST_F(SkinPassTest, PackedEdgeCasesMatchTheCpu) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(-0.1f, 0.1f);
  const size_t n = 1001;  // not a whole number of quads
  std::vector<float> p(3 * n), nrm(3 * n), w(4 * n);
  std::vector<uint16_t> j(4 * n);
  for (size_t v = 0; v < n; ++v) {
    float s = 0;
    for (int i = 0; i < 4; ++i) {
      w[4 * v + i] = 0.05f + std::fabs(u(rng));
      s += w[4 * v + i];
      j[4 * v + i] = static_cast<uint16_t>(v % 7 == 0 ? 255 : (v * 13 + i * 61) % 256);
    }
    for (int i = 0; i < 4; ++i) w[4 * v + i] /= s;
    for (int i = 0; i < 3; ++i) {
      p[3 * v + i] = u(rng);
      nrm[3 * v + i] = v % 11 == 0 ? 0.0f : u(rng);
    }
  }
  // Rotations up to 44 degrees apart: a blend far from any rotation would magnify every input
  // error through the cofactor, the packing's included.
  std::vector<glm::mat4> m(256);
  for (size_t k = 0; k < m.size(); ++k) {
    m[k] = glm::translate(glm::mat4(1.0f), glm::vec3(0.001f * k, -0.02f, 0.01f * std::sin(0.3f * k))) *
           glm::rotate(glm::mat4(1.0f), 0.003f * k, glm::normalize(glm::vec3(1, 0.1f * k, 0.5f)));
  }
  const SkinMesh mesh{p, nrm, j, w, 256};
  for (const auto& [method, scalar] : {std::pair{SkinMethod::Linear, false}, std::pair{SkinMethod::Linear, true},
                                       std::pair{SkinMethod::DualQuaternion, false},
                                       std::pair{SkinMethod::DualQuaternion, true}}) {
    SCOPED_TRACE(scalar ? "positions as 3 R32_SFLOAT texels" : "positions as the device allows");
    SkinPass pass(ctx(), method, mesh,
                  {.max_slice_quads = 64,
                   .force_staging = (method == SkinMethod::DualQuaternion) != scalar,
                   .scalar_positions = scalar});
    EXPECT_EQ(pass.slices(), 4u);  // 251 quads
    std::vector<float> cpu_p(3 * n), cpu_n(3 * n);
    SkinOnCpu(method, mesh, m, cpu_p, cpu_n, 2);
    pass.Submit(m);
    pass.Wait();
    EXPECT_LT(MaxDiff(pass.positions(), cpu_p), 2e-6) << SkinMethodName(method);
    EXPECT_LT(MaxDiff(pass.normals(), cpu_n), 1e-4) << SkinMethodName(method);
    for (size_t v = 0; v < n; v += 11) {
      EXPECT_EQ(pass.normals()[3 * v], 0.0f) << "a zero normal stays zero";
      EXPECT_EQ(cpu_n[3 * v], 0.0f);
    }
  }
  std::vector<uint16_t> j257(j.size(), 0);
  EXPECT_THROW(SkinPass(ctx(), SkinMethod::Linear, SkinMesh{p, nrm, j257, w, 257}), std::invalid_argument);
}

TEST(DualQuatSkinning, RigidInfluenceEqualsTheMatrix) {
  std::vector<float> p = {0.01f, 0.02f, 0.03f, -0.05f, 0.0f, 0.1f}, nrm = {0, 0, 1, 1, 0, 0};
  std::vector<uint16_t> j = {1, 0, 0, 0, 0, 1, 0, 0};
  std::vector<float> w = {1, 0, 0, 0, 0.5f, 0.5f, 0, 0};
  const glm::mat4 m1 = glm::translate(glm::mat4(1.0f), glm::vec3(0.1f, -0.2f, 0.05f)) *
                       glm::rotate(glm::mat4(1.0f), 1.1f, glm::normalize(glm::vec3(1, 2, 3)));
  std::vector<glm::mat4> m = {glm::mat4(1.0f), m1};
  std::vector<DualQuat> dq(2);
  DualQuatsFromMatrices(m, dq);
  std::vector<float> op(6), on(6);
  DualQuatSkinningJob job{{p, nrm, j, w, op, on}, dq};
  ASSERT_TRUE(job.Validate());
  job.Run(1);
  const glm::vec3 want = glm::vec3(m1 * glm::vec4(0.01f, 0.02f, 0.03f, 1.0f));
  EXPECT_NEAR(op[0], want.x, 1e-6f);
  EXPECT_NEAR(op[1], want.y, 1e-6f);
  EXPECT_NEAR(op[2], want.z, 1e-6f);
  const glm::vec3 wn = glm::mat3(m1) * glm::vec3(0, 0, 1);
  EXPECT_NEAR(on[0], wn.x, 1e-6f);
  EXPECT_NEAR(on[2], wn.z, 1e-6f);
  // A half-half blend keeps the point's distance from the blended rotation's centre (rigid),
  // and differs from the linear blend's (which shrinks towards the axis).
  const glm::vec3 lin = 0.5f * (glm::vec3(-0.05f, 0.0f, 0.1f) + glm::vec3(m1 * glm::vec4(-0.05f, 0.0f, 0.1f, 1.0f)));
  EXPECT_GT(glm::length(glm::vec3(op[3], op[4], op[5]) - lin), 1e-4f);
  EXPECT_NEAR(glm::length(glm::vec3(on[3], on[4], on[5])), 1.0f, 1e-6f);
  // A joint without a transform is refused.
  j[0] = 2;
  EXPECT_EQ(job.Validate().why, "joints: vertex 0 uses joint 2 of 2");
  EXPECT_THROW(job.Run(1), RigError);
}

}  // namespace
}  // namespace handrig
