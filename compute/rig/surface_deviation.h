// How far a simplified copy of a surface strays from the full one, the measure of the playback
// mesh's quality (tests/rig_simplify_test.cpp bounds it; tools/bench/bench_simplify.cpp prints it
// for a scan): distances sampled both ways (copy -> full from each copy triangle's centroid and
// edge midpoints, its corners being full vertices; full -> copy from every full vertex), copy
// triangles that face against the full surface around their centroid, and degenerate ones.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

#include "core/job_check.h"

namespace handrig {

struct SurfaceDeviation {
  double copy_to_full_max = 0, copy_to_full_mean = 0, copy_to_full_p99 = 0;  // mesh units
  double full_to_copy_max = 0, full_to_copy_mean = 0, full_to_copy_p99 = 0;  // mesh units
  size_t flipped = 0;     // copy triangles facing against the full surface within their size of their centroid
  size_t degenerate = 0;  // copy triangles with a repeated corner or an area under 1e-6 of the mean
  size_t copy_triangles = 0;
};

struct SurfaceDeviationJob {
  std::span<const float> full_positions;   // the full mesh: xyz per vertex
  std::span<const uint32_t> full_indices;  // its triangles, three indices each
  std::span<const float> copy_positions;   // the simplified copy: xyz per vertex
  std::span<const uint32_t> copy_indices;  // its triangles
  SurfaceDeviation* result = nullptr;      // out

  JobCheck Validate() const;  // whole vertices and triangles, indices in range, both meshes non-empty, result set
  void Run(unsigned threads = 0) const;  // throws std::invalid_argument where Validate fails
};

}  // namespace handrig
