// Open-boundary vertices of a consistently oriented triangle mesh without building edge tables:
// around an interior vertex every neighbour is reached once by an outgoing half-edge and once by
// an incoming one, so a per-vertex sum of hashed neighbour ids over outgoing minus incoming
// half-edges is exactly zero; on an open boundary (or a non-manifold or flipped spot) it is not.
// One parallel pass over the triangles; used to find where a scan was cut.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include <glm/glm.hpp>

#include "core/job_check.h"

namespace handrig {

// A triangle's three edge lengths summed (in the positions' units), in one fixed order.
inline double TriangleEdgeLengths(std::span<const float> p, const uint32_t* tri) {
  const glm::dvec3 p0(p[3 * tri[0]], p[3 * tri[0] + 1], p[3 * tri[0] + 2]);
  const glm::dvec3 p1(p[3 * tri[1]], p[3 * tri[1] + 1], p[3 * tri[1] + 2]);
  const glm::dvec3 p2(p[3 * tri[2]], p[3 * tri[2] + 1], p[3 * tri[2] + 2]);
  return glm::length(p1 - p0) + glm::length(p2 - p1) + glm::length(p0 - p2);
}

struct MeshBoundaryJob {
  std::span<const float> positions;   // xyz per vertex
  std::span<const uint32_t> indices;  // three per triangle
  std::vector<uint8_t>* boundary = nullptr;  // out: 1 per boundary vertex (vertices in no triangle stay 0)
  // Out, optional: TriangleEdgeLengths summed over each range of triangles in order, then over
  // the ranges in order (the ranges of ParallelFor(triangles, threads)): a mean edge length from
  // the same pass over the triangles.
  double* edge_length_sum = nullptr;

  JobCheck Validate() const;
  void Run(unsigned threads = 0) const;
};

// Groups points into clusters of grid cells (cell size `cell`) that touch, largest first;
// returns the indices (into `points`, xyz triples) of the largest cluster.
std::vector<uint32_t> LargestCluster(std::span<const float> points, float cell);

}  // namespace handrig
