// The in-memory triangle mesh every stage shares: flat arrays, explicit counts.
#pragma once

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace handrig::io {

struct Mesh {
  std::vector<float> positions;   // x, y, z per vertex (3 * vertex_count floats)
  std::vector<uint32_t> indices;  // three vertex indices per triangle (3 * triangle_count)

  size_t vertex_count() const { return positions.size() / 3; }
  size_t triangle_count() const { return indices.size() / 3; }
};

// A file that cannot be read as a mesh: the message says which file and why.
class FormatError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace handrig::io
