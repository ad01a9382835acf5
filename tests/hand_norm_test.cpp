#include "compute/hand_norm.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "compute/moments.h"
#include "tests/test_meshes.h"
#include "tests/vulkan_test.h"

namespace handrig {
namespace {

using test::VulkanTest;

HandNormJob MakeJob(const std::vector<float>& pts, EnvelopeKey key, std::vector<float>& norms,
                    std::vector<float>& env, std::vector<uint32_t>& ev) {
  HandNormJob job;
  job.positions = pts;
  job.to_frame = glm::mat4(1.0f);
  job.to_frame[3] = glm::vec4(-120.f, 40.f, -300.f, 1.f);  // translate the blob back to the origin
  job.origin = glm::vec3(0, 0, -40);
  job.envelope_z_min = -30.f;
  job.key = key;
  if (key == EnvelopeKey::X) {
    job.key_min = -60.f;
    job.key_max = 60.f;
  } else {
    job.key_min = -3.14159265f;
    job.key_max = 3.14159265f;
  }
  job.bins = 1024;
  norms.assign(pts.size() / 3, 0.f);
  env.assign(job.bins, 0.f);
  ev.assign(job.bins, 0);
  job.norms = norms;
  job.envelope = env;
  job.envelope_vertex = ev;
  return job;
}

TEST(HandNormJob, CpuReferenceMatchesDirectComputation) {
  const auto pts = test::BlobPoints(20000);
  std::vector<float> norms, env;
  std::vector<uint32_t> ev;
  HandNormJob job = MakeJob(pts, EnvelopeKey::X, norms, env, ev);
  ASSERT_TRUE(job.Validate());
  job.Run(2);
  std::vector<float> best(job.bins, -1.f);
  for (size_t i = 0; i < pts.size() / 3; ++i) {
    const float x = pts[3 * i] - 120.f, y = pts[3 * i + 1] + 40.f, z = pts[3 * i + 2] - 300.f;
    const float n = std::sqrt(x * x + y * y + (z + 40.f) * (z + 40.f));
    ASSERT_NEAR(norms[i], n, 1e-3f);
    if (z >= -30.f) {
      const uint32_t b = EnvelopeBin(x, job.key_min, job.key_max, job.bins);
      best[b] = std::max(best[b], n);
    }
  }
  for (uint32_t b = 0; b < job.bins; ++b) {
    ASSERT_NEAR(env[b], best[b], 1e-3f) << "bin " << b;
    if (env[b] >= 0) {
      ASSERT_NEAR(norms[ev[b]], env[b], 1e-6f);
    }
  }
}

TEST(HandNormJob, InvalidJobsAreRejected) {
  HandNormJob job;
  EXPECT_EQ(job.Validate().why, "positions: 0 floats, not one or more xyz triples");
  const auto pts = test::BlobPoints(100);
  std::vector<float> norms, env;
  std::vector<uint32_t> ev;
  job = MakeJob(pts, EnvelopeKey::X, norms, env, ev);
  job.bins = kMaxEnvelopeBins + 1;
  EXPECT_EQ(job.Validate().why, "bins: 2049, not in 1..2048");
  job = MakeJob(pts, EnvelopeKey::X, norms, env, ev);
  job.key_max = job.key_min;
  EXPECT_EQ(job.Validate().why.rfind("key range: ", 0), 0u) << job.Validate().why;
  job = MakeJob(pts, EnvelopeKey::X, norms, env, ev);
  job.envelope = job.envelope.first(job.bins - 1);
  const std::string b = std::to_string(job.bins), b1 = std::to_string(job.bins - 1);
  EXPECT_EQ(job.Validate().why, "envelope: " + b1 + " and " + b + " entries for " + b + " bins");
}

// GPU and CPU agree: norms to float rounding, envelopes bin by bin (a vertex right on a bin edge
// may land in the neighbouring bin on the other side, so a bin may instead match a neighbour).
void ExpectPassMatchesReference(engine::Context& ctx, EnvelopeKey key, uint32_t max_chunk) {
  const auto pts = test::BlobPoints(150'000, 7);
  std::vector<float> n_cpu, e_cpu, n_gpu, e_gpu;
  std::vector<uint32_t> v_cpu, v_gpu;
  HandNormJob cpu = MakeJob(pts, key, n_cpu, e_cpu, v_cpu);
  HandNormJob gpu = MakeJob(pts, key, n_gpu, e_gpu, v_gpu);
  cpu.Run(2);
  DeviceMesh mesh(ctx, pts, max_chunk);
  if (max_chunk) {
    ASSERT_GT(mesh.chunks().size(), 1u);
  }
  HandNormPass pass(ctx);
  pass.Run(gpu, mesh);
  for (size_t i = 0; i < n_cpu.size(); ++i) ASSERT_NEAR(n_gpu[i], n_cpu[i], 1e-4f * std::max(1.f, n_cpu[i])) << i;
  size_t exact = 0, filled = 0;
  for (uint32_t b = 0; b < cpu.bins; ++b) {
    if (e_cpu[b] < 0 && e_gpu[b] < 0) continue;
    ++filled;
    if (std::abs(e_cpu[b] - e_gpu[b]) < 1e-3f) {
      ++exact;
      continue;
    }
    const float lo = std::max(0u, b) == 0 ? e_cpu[b] : e_cpu[b - 1];
    const float hi = b + 1 < cpu.bins ? e_cpu[b + 1] : e_cpu[b];
    EXPECT_LE(std::abs(e_gpu[b] - e_cpu[b]), std::abs(hi - lo) + std::abs(e_cpu[b] - lo) + 1e-3f) << "bin " << b;
  }
  ASSERT_GT(filled, 100u);
  EXPECT_GE(static_cast<double>(exact), 0.98 * static_cast<double>(filled));
  for (uint32_t b = 0; b < gpu.bins; ++b) {
    if (e_gpu[b] < 0) {
      EXPECT_EQ(v_gpu[b], kNoVertex);
      continue;
    }
    ASSERT_LT(v_gpu[b], n_gpu.size());
    // The device's own norm of that vertex is the bin's maximum; the host's differs by rounding.
    EXPECT_NEAR(n_gpu[v_gpu[b]], e_gpu[b], 1e-4f * e_gpu[b]) << "bin " << b;
  }
}

TEST_F(VulkanTest, HandNormPassMatchesCpuOnX) { ExpectPassMatchesReference(ctx(), EnvelopeKey::X, 0); }
TEST_F(VulkanTest, HandNormPassMatchesCpuOnAngle) { ExpectPassMatchesReference(ctx(), EnvelopeKey::Angle, 0); }
TEST_F(VulkanTest, HandNormPassMatchesCpuAcrossChunks) {
  ExpectPassMatchesReference(ctx(), EnvelopeKey::Angle, 40'000);
}

TEST_F(VulkanTest, MomentsPassMatchesCpu) {
  const auto pts = test::BlobPoints(200'000, 3);
  DeviceMesh mesh(ctx(), pts, 50'000);
  for (float z_min : {-1e30f, 300.f}) {
    Moments cpu, gpu;
    MomentsJob job{pts, glm::mat4(1.0f), z_min, &cpu};
    job.Run(2);
    MomentsPass pass(ctx());
    job.result = &gpu;
    pass.Run(job, mesh);
    ASSERT_EQ(gpu.count, cpu.count);
    ASSERT_GT(cpu.count, 1000u);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(gpu.mean[k], cpu.mean[k], 1e-3);
    // Float partial sums on the device: agreement relative to the covariance's scale.
    const double scale = cpu.covariance[0][0] + cpu.covariance[1][1] + cpu.covariance[2][2];
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) EXPECT_NEAR(gpu.covariance[r][c], cpu.covariance[r][c], 1e-5 * scale);
    }
  }
}

}  // namespace
}  // namespace handrig
