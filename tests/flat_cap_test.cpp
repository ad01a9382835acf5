#include "compute/flat_cap.h"

#include <gtest/gtest.h>

#include <cmath>

#include "tools/synth/generate.h"

namespace handrig {
namespace {

synth::GeneratedHand Hand(bool capped) {
  synth::HandParams p;
  p.target_vertices = 40'000;
  p.forearm_mm = 50;
  p.capped = capped;
  return synth::GenerateHand(p);
}

TEST(FlatCap, FindsTheCapOfAWatertightScanAcrossTheForearm) {
  const auto g = Hand(true);
  std::vector<FlatCap> caps;
  FlatCapJob job{g.mesh.positions, g.mesh.indices, 1.0, 12.0, glm::dvec3(0, 1, 0), 6, 0.0, &caps};
  ASSERT_TRUE(job.Validate());
  job.Run(2);
  ASSERT_FALSE(caps.empty());
  const FlatCap& cap = caps[0];
  // Paper frame: the forearm runs along -z and is cut at z = -forearm.
  EXPECT_GT(-cap.normal.z, std::cos(3.0 * 3.14159265358979 / 180.0)) << cap.normal.x << " " << cap.normal.y << " " << cap.normal.z;
  EXPECT_NEAR(cap.centre.z, -50.0, 1.0);
  EXPECT_LT(cap.beyond, 1e-3);
  // A forearm's section: about 56 x 38 mm across at the wrist, widening a little.
  EXPECT_GT(cap.area, 1000.0);
  EXPECT_LT(cap.area, 4000.0);
  EXPECT_GT(cap.extent[0], 10.0);
  EXPECT_LT(cap.extent[0], 25.0);
}

TEST(FlatCap, AnOpenScanHasNoCapWithTheMeshOnOneSide) {
  const auto g = Hand(false);
  std::vector<FlatCap> caps;
  FlatCapJob job{g.mesh.positions, g.mesh.indices, 1.0, 12.0, glm::dvec3(0, 1, 0), 6, 0.0, &caps};
  job.Run(2);
  for (const FlatCap& cap : caps) {
    EXPECT_FALSE(cap.area > 250.0 && cap.beyond < 0.002) << "a plane of " << cap.area << " mm2 with "
                                                         << cap.beyond << " of the mesh beyond it";
  }
}

TEST(FlatCap, BadJobsAreRefused) {
  std::vector<FlatCap> caps;
  const float p[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  const uint32_t bad[3] = {0, 1, 3};
  EXPECT_EQ((FlatCapJob{p, bad, 1.0, 12.0, {}, 6, 0.0, &caps}.Validate().why), "indices: triangle 0 uses vertex 3 of 3");
  const uint32_t ok[3] = {0, 1, 2};
  EXPECT_EQ((FlatCapJob{p, ok, 1.0, 12.0, {}, 6, 0.0, nullptr}.Validate().why), "out: none");
  EXPECT_EQ((FlatCapJob{p, ok, 0.0, 12.0, {}, 6, 0.0, &caps}.Validate().why), "tolerance: 0.000000, not > 0");
  EXPECT_EQ((FlatCapJob{p, ok, 1.0, 45.0, {}, 6, 0.0, &caps}.Validate().why), "max_angle_deg: 45.000000, not in (0, 45)");
  FlatCapJob one{p, ok, 1.0, 12.0, {}, 6, 0.0, &caps};
  ASSERT_TRUE(one.Validate());
  one.Run(1);
  ASSERT_EQ(caps.size(), 1u);
  EXPECT_NEAR(caps[0].area, 0.5, 1e-9);
}

}  // namespace
}  // namespace handrig
