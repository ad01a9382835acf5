// Zero level set of a distance field on a sparse narrow-band grid: the grid is split into
// blocks of 8^3 cells; empty space is skipped by the field's value at the centre of ever
// smaller boxes, and only blocks near the surface are sampled and polygonised with marching
// cubes. Blocks are then grown along the surface until no crossing leaves the set, so the
// result is one closed 2-manifold per surface component, open only where the grid's bottom
// plane cuts it. Parallel and deterministic: the output is the same for any thread count.
#pragma once

#include <array>
#include <cstddef>
#include <optional>
#include <stdexcept>

#include <glm/glm.hpp>

#include "core/mesh.h"
#include "tools/synth/distance_field.h"

namespace handrig::synth {

inline constexpr int kBlockCells = 8;

struct SurfaceGrid {
  glm::dvec3 origin{0.0};           // position of sample (0, 0, 0), mm
  double spacing = 1.0;             // cell size, mm
  std::array<int, 3> blocks{};      // blocks along x, y, z
  bool open_bottom = false;         // the surface may cross the plane z = origin.z (the cut): leave it open there
};

// A grid of the given spacing around the field's bounds (with a margin); with cut_z its lowest
// sample plane is exactly z = cut_z and everything below is left out.
SurfaceGrid MakeGrid(const DistanceField& field, double spacing, std::optional<double> cut_z);

struct MesherStats {
  size_t blocks_sampled = 0;        // blocks whose 9^3 samples were evaluated
  size_t blocks_with_surface = 0;   // of those, blocks holding triangles
  size_t grown_blocks = 0;          // blocks added by following the surface out of the first guess
};

// Vertices ExtractSurface would produce (the sampling pass only): to choose the spacing.
size_t CountSurfaceVertices(const DistanceField& field, const SurfaceGrid& grid, int threads);

// The triangle mesh of the zero level set, outward (counter-clockwise seen from outside).
// Vertices lie on cell edges, one per crossed edge: no duplicates, no zero-area triangles.
// Throws std::runtime_error if the surface reaches a side of the grid other than the open bottom.
io::Mesh ExtractSurface(const DistanceField& field, const SurfaceGrid& grid, int threads,
                        MesherStats* stats = nullptr);

}  // namespace handrig::synth
