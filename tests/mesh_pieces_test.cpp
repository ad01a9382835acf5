#include "compute/mesh_pieces.h"

#include <gtest/gtest.h>

#include <vector>

#include <glm/glm.hpp>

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

// Beside the largest piece (a box 40 x 20 x 10), a flat plate is a support and is set aside; a
// piece as thick as a finger (a smaller box) is kept. Without positions both are kept.
TEST(MeshPieces, AFlatPieceBesideTheLargestIsSetAside) {
  std::vector<float> p;
  std::vector<uint32_t> t;
  // An n x n grid of vertices spanning u and v from o; a box is six of them, each joined to the
  // next by a triangle so that the box is one piece.
  auto grid = [&](glm::vec3 o, glm::vec3 u, glm::vec3 v, int n) {
    const uint32_t first = static_cast<uint32_t>(p.size() / 3);
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < n; ++j) {
        const glm::vec3 q = o + u * (float(i) / (n - 1)) + v * (float(j) / (n - 1));
        p.insert(p.end(), {q.x, q.y, q.z});
      }
    }
    for (int i = 0; i + 1 < n; ++i) {
      for (int j = 0; j + 1 < n; ++j) {
        const uint32_t a = first + i * n + j;
        t.insert(t.end(), {a, a + n, a + 1, a + 1, a + n, a + n + 1});
      }
    }
    return first;
  };
  auto box = [&](glm::vec3 o, glm::vec3 size, int n) {
    const glm::vec3 x(size.x, 0, 0), y(0, size.y, 0), z(0, 0, size.z);
    const uint32_t f[6] = {grid(o, x, y, n), grid(o + z, x, y, n), grid(o, x, z, n), grid(o + y, x, z, n), grid(o, y, z, n), grid(o + x, y, z, n)};
    for (int k = 0; k + 1 < 6; ++k) t.insert(t.end(), {f[k], f[k] + 1, f[k + 1]});  // one piece
    return f[0];
  };
  const uint32_t hand = box({0, 0, 0}, {40, 20, 10}, 20);
  const uint32_t finger = box({60, 0, 0}, {20, 8, 8}, 6);
  const uint32_t plate = grid({-10, -5, -10}, {80, 0, 0}, {0, 0, 40}, 12);
  const size_t n = p.size() / 3;
  std::vector<uint8_t> keep;
  size_t dropped = 0, flat = 0;
  MeshPiecesJob job{.indices = t, .vertex_count = n, .positions = p, .keep = &keep, .dropped_pieces = &dropped, .flat_pieces = &flat};
  ASSERT_TRUE(job.Validate()) << job.Validate().why;
  job.Run();
  EXPECT_EQ(dropped, 1u);
  EXPECT_EQ(flat, 1u);
  EXPECT_EQ(keep[hand], 1);
  EXPECT_EQ(keep[finger], 1);
  EXPECT_EQ(keep[plate], 0);
  job.positions = {};
  job.Run();
  EXPECT_EQ(flat, 0u);
  EXPECT_EQ(keep[plate], 1);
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
  const std::vector<float> two_vertices(6, 0.0f);
  job.positions = two_vertices;
  EXPECT_EQ(job.Validate().why, "positions: 6 floats for 8 vertices");
}

}  // namespace
}  // namespace handrig
