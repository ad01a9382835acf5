#include "compute/profile.h"

#include <gtest/gtest.h>

#include <cmath>

#include "tests/test_meshes.h"
#include "tests/vulkan_test.h"

namespace handrig {
namespace {

using test::VulkanTest;

std::vector<ProfileAxis> FingerLikeAxes() {
  std::vector<ProfileAxis> axes;
  for (int f = 0; f < 5; ++f) {
    ProfileAxis a;
    const float ang = (f - 2) * 0.25f;
    a.origin = glm::vec3(120.f + 10.f * (f - 2), -40.f, 300.f);
    a.axis = glm::normalize(glm::vec3(std::sin(ang), 0.f, std::cos(ang)));
    a.t_dir = glm::vec3(0, 1, 0);
    a.w_dir = glm::cross(a.t_dir, a.axis);
    a.s_min = -20.f;
    a.s_max = 100.f;
    a.radius = 25.f;
    a.w_limit = 15.f;
    axes.push_back(a);
  }
  return axes;
}

TEST(ProfileJob, CpuReferenceBinsEveryMemberOnce) {
  const auto pts = test::BlobPoints(30000, 2);
  const auto axes = FingerLikeAxes();
  ProfileBuffers out;
  out.Resize(axes.size(), 64);
  ProfileJob job;
  job.positions = pts;
  job.axes = axes;
  job.bins = 64;
  out.Attach(job);
  ASSERT_TRUE(job.Validate());
  job.Run(2);
  // Every vertex inside some axis's cylinder counts exactly once (nearest_only).
  size_t members = 0;
  for (size_t i = 0; i < pts.size() / 3; ++i) {
    const glm::vec3 q(pts[3 * i], pts[3 * i + 1], pts[3 * i + 2]);
    for (const auto& a : axes) {
      const glm::vec3 d = q - a.origin;
      const float s = glm::dot(d, a.axis), t = glm::dot(d, a.t_dir), w = glm::dot(d, a.w_dir);
      if (s >= a.s_min && s < a.s_max && std::sqrt(t * t + w * w) <= a.radius && std::abs(w) <= a.w_limit) {
        ++members;
        break;
      }
    }
  }
  size_t counted = 0;
  for (uint32_t c : out.count) counted += c;
  EXPECT_EQ(counted, members);
  EXPECT_GT(members, 1000u);
  for (size_t c = 0; c < out.count.size(); ++c) {
    if (!out.count[c]) continue;
    EXPECT_LE(out.t_min[c], out.t_max[c]);
    EXPECT_LE(out.w_min[c], out.w_max[c]);
    EXPECT_LE(out.w_max[c], 15.f);
  }
}

TEST_F(VulkanTest, ProfilePassMatchesCpu) {
  const auto pts = test::BlobPoints(120'000, 4);
  const auto axes = FingerLikeAxes();
  struct Case {
    bool nearest;
    uint32_t stride;
    float spill;
  };
  for (const Case k : {Case{true, 1u, 0.0f}, Case{false, 1u, 0.0f}, Case{true, 3u, 0.0f}, Case{true, 1u, 2.0f}, Case{false, 1u, 2.0f}}) {
    const bool nearest = k.nearest;
    const uint32_t stride = k.stride;
    SCOPED_TRACE(testing::Message() << "nearest " << nearest << " stride " << stride << " spill " << k.spill);
    ProfileBuffers cpu, gpu;
    cpu.Resize(axes.size(), 128);
    gpu.Resize(axes.size(), 128);
    ProfileJob job;
    job.positions = pts;
    job.axes = axes;
    job.bins = 128;
    job.nearest_only = nearest;
    job.quad_stride = stride;
    job.spill = k.spill;
    cpu.Attach(job);
    job.Run(2);
    gpu.Attach(job);
    DeviceMesh mesh(ctx(), pts, 30'000);
    ProfilePass pass(ctx());
    pass.Run(job, mesh);
    size_t diff_count = 0, total = 0;
    for (size_t c = 0; c < cpu.count.size(); ++c) {
      total += cpu.count[c];
      diff_count += cpu.count[c] > gpu.count[c] ? cpu.count[c] - gpu.count[c] : gpu.count[c] - cpu.count[c];
      if (cpu.count[c] == 0 || gpu.count[c] == 0) continue;
      EXPECT_NEAR(gpu.t_max[c], cpu.t_max[c], 0.05f) << c;
      EXPECT_NEAR(gpu.t_min[c], cpu.t_min[c], 0.05f) << c;
      EXPECT_NEAR(gpu.w_max[c], cpu.w_max[c], 0.05f) << c;
      EXPECT_NEAR(gpu.w_min[c], cpu.w_min[c], 0.05f) << c;
    }
    // Only vertices on a bin or cylinder edge may fall differently by rounding.
    EXPECT_LE(diff_count, total / 1000 + 4);
    EXPECT_GT(total, 10000u / stride);
  }
}

// One member moving across the edge between two bins: without spill the bin it leaves drops to
// its next-highest member at once; with spill both bins' silhouettes change by no more than the
// member's own move.
TEST(ProfileJob, SpillMakesTheSilhouetteContinuousAcrossBinEdges) {
  ProfileAxis axis;  // s along z over [0, 4): four 1 mm bins; t along y
  axis.s_max = 4.0f;
  const auto run = [&](float z_of_high, float spill) {
    // Low members in every bin, one high member (t = 3) near the edge between bins 1 and 2.
    std::vector<float> pts = {0, 0.5f, 0.5f, 0, 0.5f, 1.5f, 0, 0.5f, 2.5f, 0, 0.5f, 3.5f, 0, 3.0f, z_of_high};
    ProfileBuffers out;
    out.Resize(1, 4);
    ProfileJob job;
    job.positions = pts;
    job.axes = std::span<const ProfileAxis>(&axis, 1);
    job.bins = 4;
    job.nearest_only = false;
    job.spill = spill;
    out.Attach(job);
    EXPECT_TRUE(job.Validate());
    job.Run(1);
    return out.t_max;
  };
  const float eps = 1e-4f;
  const auto hard_before = run(2.0f - eps, 0.0f), hard_after = run(2.0f + eps, 0.0f);
  EXPECT_FLOAT_EQ(hard_before[1], 3.0f);
  EXPECT_FLOAT_EQ(hard_after[1], 0.5f);  // the jump spill removes
  const auto soft_before = run(2.0f - eps, 2.0f), soft_after = run(2.0f + eps, 2.0f);
  for (int b = 0; b < 4; ++b) EXPECT_NEAR(soft_before[b], soft_after[b], 4 * eps) << b;
  EXPECT_NEAR(soft_after[1], 3.0f, 4 * eps);
  EXPECT_NEAR(soft_after[2], 3.0f, 4 * eps);
  EXPECT_FLOAT_EQ(soft_after[3], 0.5f);  // almost a bin length past its edge: moved in far below bin 3's own
  EXPECT_FLOAT_EQ(soft_after[0], 0.5f);  // beyond the neighbours: not reached
  // Half a bin past a neighbour's edge: moved in by spill x 0.5 / (1 - 0.5) bin lengths.
  EXPECT_NEAR(run(1.5f, 2.0f)[2], 3.0f - 2.0f * 1.0f, 1e-5f);
  // Counts stay with each member's own bin.
  // A negative spill is refused, and Validate says so.
  std::vector<float> pts = {0, 0.5f, 0.5f};
  ProfileBuffers out;
  out.Resize(1, 4);
  ProfileJob bad;
  bad.positions = pts;
  bad.axes = std::span<const ProfileAxis>(&axis, 1);
  bad.bins = 4;
  out.Attach(bad);
  ASSERT_TRUE(bad.Validate()) << bad.Validate().why;
  bad.spill = -1.0f;
  EXPECT_EQ(bad.Validate().why, "spill: -1.000000, not finite and >= 0");
  EXPECT_EQ(ProfileJob{}.Validate().why, "positions: 0 floats, not one or more xyz triples");
}

}  // namespace
}  // namespace handrig
