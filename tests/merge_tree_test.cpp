#include "compute/merge_tree.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "tests/test_meshes.h"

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
  test::AppendGridTriangles(w, h, indices);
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
    if (tree.maxima[i] == chosen[1]) {
      EXPECT_NEAR(tree.persistence[i], values[chosen[1]] - values[s], 1e-5f);
    }
    if (tree.maxima[i] == chosen[0]) {
      EXPECT_TRUE(std::isinf(tree.persistence[i]));
    }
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

// A grid big enough for several ranges of vertices and triangles, with many maxima, ties and
// values across the sign (the sort's keys then need all 32 bits).
void RoughGrid(int w, int h, float scale, std::vector<float>& values, std::vector<uint32_t>& indices) {
  uint32_t state = 12345;
  auto next = [&] {
    state = state * 1664525u + 1013904223u;
    return static_cast<float>(state >> 8) / static_cast<float>(1u << 24);
  };
  Grid(w, h, [&](int x, int y) {
    const float smooth = std::sin(0.05f * x) * std::cos(0.07f * y);
    return scale * std::round(100.f * (smooth + 0.2f * next())) / 100.f;  // rounded: many equal values
  }, values, indices);
}

void ExpectSameTree(const MergeTree& a, const MergeTree& b) {
  EXPECT_EQ(a.maxima, b.maxima);
  EXPECT_EQ(a.persistence, b.persistence);
  EXPECT_EQ(a.final_size, b.final_size);
  EXPECT_EQ(a.swept, b.swept);
  ASSERT_EQ(a.events.size(), b.events.size());
  for (size_t i = 0; i < a.events.size(); ++i) {
    EXPECT_EQ(a.events[i].saddle, b.events[i].saddle);
    EXPECT_EQ(a.events[i].survivor, b.events[i].survivor);
    EXPECT_EQ(a.events[i].absorbed, b.events[i].absorbed);
  }
}

TEST(MergeTree, ParallelSortAndAdjacencyGiveTheSerialTree) {
  std::vector<float> values;
  std::vector<uint32_t> indices;
  RoughGrid(600, 600, 1e3f, values, indices);  // 360k vertices: several ranges of 64k
  std::vector<uint8_t> mask(values.size(), 1);
  for (size_t i = 0; i < mask.size(); i += 7) mask[i] = 0;
  for (const float min_value : {-1e30f, 100.f}) {
    MergeTree serial, parallel;
    MergeTreeJob job{values, indices, min_value, mask, &serial, 1};
    job.Run();
    ASSERT_GT(serial.events.size(), 100u);
    for (const unsigned threads : {2u, 3u, 5u}) {
      job.threads = threads;
      job.result = &parallel;
      job.Run();
      ExpectSameTree(serial, parallel);
    }
    // The sweep goes down: saddles in decreasing value, the first maximum the highest vertex.
    for (size_t i = 1; i < serial.events.size(); ++i) {
      EXPECT_GE(values[serial.events[i - 1].saddle], values[serial.events[i].saddle]);
    }
    float top = -1e30f;
    for (size_t v = 0; v < values.size(); ++v) {
      if (mask[v] && values[v] >= min_value) top = std::max(top, values[v]);
    }
    EXPECT_EQ(values[serial.maxima[0]], top);
  }
}

TEST(MergeTree, KeysOfEverySignAndMagnitudeSortInValueOrder) {
  std::vector<float> values;
  std::vector<uint32_t> indices;
  RoughGrid(80, 80, 1.f, values, indices);
  // Spread the values over many binades and both signs.
  for (float& v : values) v = v >= 0 ? std::ldexp(1.f, static_cast<int>(40 * v)) : -std::ldexp(1.f, static_cast<int>(-40 * v));
  MergeTree tree;
  MergeTreeJob job{values, indices, -1e30f, {}, &tree, 3};
  job.Run();
  ASSERT_GT(tree.events.size(), 10u);
  for (size_t i = 1; i < tree.events.size(); ++i) {
    EXPECT_GE(values[tree.events[i - 1].saddle], values[tree.events[i].saddle]);
  }
  EXPECT_EQ(values[tree.maxima[0]], *std::max_element(values.begin(), values.end()));
  MergeTree serial;
  job.threads = 1;
  job.result = &serial;
  job.Run();
  ExpectSameTree(serial, tree);
}

TEST(MergeTree, InvalidInputIsRejected) {
  std::vector<float> values = {1, 2, 3};
  std::vector<uint32_t> indices = {0, 1, 5};
  MergeTree tree;
  EXPECT_EQ((MergeTreeJob{values, indices, 0, {}, &tree}.Validate().why), "indices: triangle 0 uses vertex 5 of 3");
  indices = {0, 1, 2};
  EXPECT_TRUE((MergeTreeJob{values, indices, 0, {}, &tree}.Validate()));
  EXPECT_EQ((MergeTreeJob{values, indices, 0, {}, nullptr}.Validate().why), "result: none");
}

}  // namespace
}  // namespace handrig
