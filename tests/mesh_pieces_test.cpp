#include "compute/mesh_pieces.h"

#include <gtest/gtest.h>

#include <vector>

namespace handrig {
namespace {

// Two squares of two triangles each (vertices 0-3 and 4-7), a fan of 20 triangles (vertices 8-29)
// and vertex 30 in no triangle.
std::vector<uint32_t> Triangles() {
  std::vector<uint32_t> t = {0, 1, 2, 2, 1, 3, 4, 5, 6, 6, 5, 7};
  for (uint32_t k = 0; k < 20; ++k) t.insert(t.end(), {8, 9 + k, 10 + k});
  return t;
}

TEST(MeshPieces, KeepsThePiecesAboveTheShareAndNothingInNoTriangle) {
  const auto t = Triangles();
  std::vector<uint8_t> keep;
  size_t pieces = 0, dropped = 0, dropped_v = 0, loose = 0;
  const MeshPiecesJob job{.indices = t,
                          .vertex_count = 31,
                          .keep_fraction = 0.25,  // the fan has 22 vertices: 4 < 5.5 drops the squares
                          .keep = &keep,
                          .pieces = &pieces,
                          .dropped_pieces = &dropped,
                          .dropped_vertices = &dropped_v,
                          .loose_vertices = &loose};
  ASSERT_TRUE(job.Validate()) << job.Validate().why;
  job.Run();
  EXPECT_EQ(pieces, 3u);
  EXPECT_EQ(dropped, 2u);
  EXPECT_EQ(dropped_v, 9u);  // two squares and the loose vertex
  EXPECT_EQ(loose, 1u);
  for (uint32_t v = 0; v < 31; ++v) EXPECT_EQ(keep[v], v >= 8 && v < 30) << v;
}

TEST(MeshPieces, TheAnswerDoesNotDependOnTheTrianglesOrder) {
  auto t = Triangles();
  std::vector<uint8_t> a, b;
  MeshPiecesJob job{.indices = t, .vertex_count = 31, .keep_fraction = 0.1, .keep = &a};
  job.Run();
  std::vector<uint32_t> reversed;
  for (size_t i = t.size(); i >= 3; i -= 3) reversed.insert(reversed.end(), {t[i - 1], t[i - 3], t[i - 2]});
  job.indices = reversed;
  job.keep = &b;
  job.Run(2);
  EXPECT_EQ(a, b);
  EXPECT_EQ(a[0], 1);  // 4 of 22 vertices is above a tenth
}

TEST(MeshPieces, ValidateNamesTheBadInput) {
  std::vector<uint8_t> keep;
  const std::vector<uint32_t> t = {0, 1, 7};
  MeshPiecesJob job{.indices = t, .vertex_count = 3, .keep = &keep};
  EXPECT_EQ(job.Validate().why, "indices: triangle 0 uses vertex 7 of 3");
  job.vertex_count = 8;
  job.keep = nullptr;
  EXPECT_EQ(job.Validate().why, "keep: no output");
  job.keep = &keep;
  job.keep_fraction = 2;
  EXPECT_EQ(job.Validate().why, "keep_fraction: outside 0..1");
  job.keep_fraction = 0.5;
  EXPECT_TRUE(job.Validate());
}

}  // namespace
}  // namespace handrig
