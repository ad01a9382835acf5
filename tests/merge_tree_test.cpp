#include "compute/merge_tree.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace handrig {
namespace {

// A W x H grid of vertices, two triangles per cell, with values from f(x, y).
template <class F>
void Grid(int w, int h, F&& f, std::vector<float>& values, std::vector<uint32_t>& indices) {
  values.clear();
  indices.clear();
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) values.push_back(f(x, y));
  }
  for (int y = 0; y + 1 < h; ++y) {
    for (int x = 0; x + 1 < w; ++x) {
      const uint32_t a = y * w + x, b = a + 1, c = a + w, d = c + 1;
      indices.insert(indices.end(), {a, b, d, a, d, c});
    }
  }
}

TEST(MergeTree, TwoHillsMergeAtTheirSaddle) {
  std::vector<float> values;
  std::vector<uint32_t> indices;
  // Two Gaussian hills at x=10 and x=30 (heights 10 and 8) on a 41 x 21 grid.
  Grid(41, 21, [](int x, int y) {
    const float dy = y - 10.f;
    return 10.f * std::exp(-((x - 10.f) * (x - 10.f) + dy * dy) / 40.f) +
           8.f * std::exp(-((x - 30.f) * (x - 30.f) + dy * dy) / 40.f);
  }, values, indices);
  MergeTree tree;
  MergeTreeJob job{values, indices, -1e30f, {}, &tree};
  ASSERT_TRUE(job.Validate());
  job.Run();
  ASSERT_GE(tree.maxima.size(), 2u);
  EXPECT_EQ(tree.maxima[0], 10u * 41 + 10);  // global maximum first
  // The second hill's maximum dies at the saddle between them, on the ridge line y = 10.
  std::vector<uint32_t> chosen = {10u * 41 + 10, 10u * 41 + 30};
  const auto merges = MergesBetween(tree, chosen);
  ASSERT_EQ(merges.size(), 1u);
  const uint32_t s = merges[0].saddle;
  EXPECT_EQ(s / 41, 10u);
  EXPECT_NEAR(static_cast<int>(s % 41), 21, 2);
  EXPECT_EQ(merges[0].left, 1u);
  EXPECT_EQ(merges[0].right, 2u);
  // Its persistence is its height above the saddle.
  for (size_t i = 0; i < tree.maxima.size(); ++i) {
    if (tree.maxima[i] == chosen[1]) EXPECT_NEAR(tree.persistence[i], values[chosen[1]] - values[s], 1e-5f);
    if (tree.maxima[i] == chosen[0]) EXPECT_TRUE(std::isinf(tree.persistence[i]));
  }
}

TEST(MergeTree, ComponentsThatNeverMergeReportTheirSize) {
  std::vector<float> values;
  std::vector<uint32_t> indices;
  // One hill on a 21 x 21 grid, and a separate triangle (debris) above it.
  Grid(21, 21, [](int x, int y) { return 10.f - 0.01f * ((x - 10.f) * (x - 10.f) + (y - 10.f) * (y - 10.f)); }, values, indices);
  const uint32_t n = static_cast<uint32_t>(values.size());
  values.insert(values.end(), {20.f, 19.f, 18.f});
  indices.insert(indices.end(), {n, n + 1, n + 2});
  MergeTree tree;
  MergeTreeJob job{values, indices, -1e30f, {}, &tree};
  ASSERT_TRUE(job.Validate());
  job.Run();
  EXPECT_EQ(tree.swept, n + 3);
  ASSERT_EQ(tree.maxima.size(), tree.final_size.size());
  bool saw_debris = false, saw_hill = false;
  for (size_t k = 0; k < tree.maxima.size(); ++k) {
    if (tree.maxima[k] == n) {
      EXPECT_EQ(tree.final_size[k], 3u);  // the debris: highest, never merged
      saw_debris = true;
    } else if (tree.maxima[k] == 10u * 21 + 10) {
      EXPECT_EQ(tree.final_size[k], n);
      saw_hill = true;
    } else {
      EXPECT_EQ(tree.final_size[k], 0u);  // merged into another
    }
  }
  EXPECT_TRUE(saw_debris);
  EXPECT_TRUE(saw_hill);
}

TEST(MergeTree, MinValueAndMaskLeaveVerticesOut) {
  std::vector<float> values;
  std::vector<uint32_t> indices;
  Grid(30, 3, [](int x, int) { return std::abs(x - 15.f); }, values, indices);  // a valley: two maxima at the ends
  MergeTree tree;
  MergeTreeJob job{values, indices, 5.0f, {}, &tree};
  job.Run();
  // The valley floor (< 5) is cut away: the two ends never merge.
  EXPECT_EQ(tree.maxima.size(), 2u);
  EXPECT_TRUE(tree.events.empty());
  job.min_value = -1;
  job.Run();
  EXPECT_EQ(tree.events.size(), 1u);
  std::vector<uint8_t> mask(values.size(), 1);
  for (int y = 0; y < 3; ++y) mask[y * 30 + 15] = 0;  // cut the valley's middle column
  job.include = mask;
  job.Run();
  EXPECT_TRUE(tree.events.empty());
}

TEST(MergeTree, InvalidInputIsRejected) {
  std::vector<float> values = {1, 2, 3};
  std::vector<uint32_t> indices = {0, 1, 5};
  MergeTree tree;
  EXPECT_FALSE((MergeTreeJob{values, indices, 0, {}, &tree}.Validate()));
  indices = {0, 1, 2};
  EXPECT_TRUE((MergeTreeJob{values, indices, 0, {}, &tree}.Validate()));
  EXPECT_FALSE((MergeTreeJob{values, indices, 0, {}, nullptr}.Validate()));
}

}  // namespace
}  // namespace handrig
