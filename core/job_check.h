// What every job's Validate() returns (the ozz-animation shape, with the reason kept): whether
// the job may run and, when not, why, as one phrase naming the input at fault, so the caller's
// error message says what is wrong instead of "invalid job".
#pragma once

#include <cstdint>
#include <span>
#include <string>

namespace handrig {

struct JobCheck {
  std::string why;  // empty: the job may run; else the first input found wrong ("positions: ...")

  explicit operator bool() const { return why.empty(); }
};

// The check every job over a triangle mesh makes: each index names one of vertex_count vertices.
// The first one that does not is the reason ("indices: triangle 4 uses vertex 9 of 8").
inline JobCheck CheckTriangleIndices(std::span<const uint32_t> indices, size_t vertex_count) {
  for (size_t k = 0; k < indices.size(); ++k) {
    if (indices[k] >= vertex_count) {
      return {"indices: triangle " + std::to_string(k / 3) + " uses vertex " + std::to_string(indices[k]) + " of " +
              std::to_string(vertex_count)};
    }
  }
  return {};
}

}  // namespace handrig
