// compute/mesh_boundary: the open boundary of a grid, and the edge lengths its pass sums for the
// mean edge length (exactly MeanEdgeLength's sum, whatever the thread count).
#include "compute/mesh_boundary.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "compute/landmark_stages/stage_common.h"
#include "tests/test_meshes.h"

namespace handrig {
namespace {

// A W x H grid of vertices on a wavy sheet, two triangles per cell, consistently oriented.
void Sheet(int w, int h, std::vector<float>& positions, std::vector<uint32_t>& indices) {
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) positions.insert(positions.end(), {0.3f * x, 0.2f * y, std::sin(0.1f * x) * std::cos(0.13f * y)});
  }
  test::AppendGridTriangles(w, h, indices);
}

TEST(MeshBoundary, AGridsBorderIsItsBoundary) {
  std::vector<float> positions;
  std::vector<uint32_t> indices;
  const int w = 40, h = 30;
  Sheet(w, h, positions, indices);
  std::vector<uint8_t> boundary;
  MeshBoundaryJob job{positions, indices, &boundary};
  ASSERT_TRUE(job.Validate());
  EXPECT_EQ((MeshBoundaryJob{positions, indices, nullptr}.Validate().why), "boundary: none");
  EXPECT_EQ((MeshBoundaryJob{std::span<const float>(positions).first(4), indices, &boundary}.Validate().why),
            "positions: 4 floats, not xyz triples");
  job.Run(3);
  ASSERT_EQ(boundary.size(), size_t{w} * h);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const bool border = x == 0 || y == 0 || x == w - 1 || y == h - 1;
      EXPECT_EQ(boundary[y * w + x], border ? 1 : 0) << x << ", " << y;
    }
  }
}

TEST(MeshBoundary, ItsEdgeLengthSumGivesMeanEdgeLengthExactly) {
  std::vector<float> positions;
  std::vector<uint32_t> indices;
  Sheet(700, 300, positions, indices);  // 418k triangles: several ranges
  for (const unsigned threads : {1u, 2u, 3u, 7u}) {
    std::vector<uint8_t> boundary;
    double sum = -1;
    MeshBoundaryJob{positions, indices, &boundary, &sum}.Run(threads);
    const double from_pass = stages::MeanEdgeFromSum(sum, indices.size() / 3, 2.5);
    const double direct = stages::MeanEdgeLength(positions, indices, 2.5, threads);
    EXPECT_EQ(from_pass, direct) << threads << " threads";
    EXPECT_GT(direct, 0.5);  // the cells are 0.3 x 0.2 (x 2.5 mm) with diagonals: not the fallback
  }
}

}  // namespace
}  // namespace handrig
