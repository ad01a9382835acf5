// The playback mesh: a skinned mesh simplified with meshoptimizer (edge collapses onto existing
// vertices, so every kept vertex keeps its own skin weights), normals recomputed (where the
// recomputed normal is undefined or points against the full surface's, a fold the collapses
// made, the full mesh's normal is kept). Pairs of triangles back to back, which small closed
// pieces (scan floaters) collapse into, are removed. The full mesh is left as it is.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "core/hand_model.h"

namespace handrig {

struct SimplifyReport {
  size_t vertices = 0;                // vertices of the simplified mesh
  size_t triangles = 0;               // its triangles
  double error = 0.0;                 // meshoptimizer's geometric error, in the mesh's units
  int passes = 0;                     // simplification runs needed to land near the target (a trim of the result counts)
  size_t normals_from_full = 0;       // vertices whose normal came from the full mesh (see above)
  size_t dropped_triangles = 0;       // back-to-back pairs (what small closed pieces collapse into), removed
  size_t sloppy_triangles = 0;        // triangles after the clustering pre-pass (0: none ran)
  std::vector<uint32_t> source_vertex;  // per simplified vertex: its index in the full mesh
};

// How a large mesh is thinned before the collapses: a mesh of more than sloppy_above_triangles
// (and sloppy_multiple times the target's) is first clustered down to sloppy_multiple times the
// target's triangles (at least sloppy_min_triangles), then simplified.
inline constexpr size_t kSloppyAboveTriangles = 1'000'000;
struct SimplifyOptions {
  size_t sloppy_above_triangles = kSloppyAboveTriangles;  // larger meshes are clustered first
  double sloppy_multiple = 2.0;                           // to this many times the target's triangles
  size_t sloppy_min_triangles = 400'000;                  // but to no fewer (clusters under ~0.5 mm on a hand)
};

// Aims at target_vertices (within a few percent; fewer when the topology allows no more
// collapses). A target at or above the full count returns the mesh unchanged. Throws RigError on
// inconsistent arrays or a target below 4.
io::ModelMesh SimplifySkinnedMesh(const io::ModelMesh& full, size_t target_vertices, SimplifyReport* report = nullptr,
                                  const SimplifyOptions& options = {});

// SimplifySkinnedMesh in two halves, so that the costly one, which needs only the surface, can
// run before the skin exists (RigHand runs it beside the vertex graph and the skin weights).
// SkinnedCopy(full, SimplifyTriangles(full.positions, full.indices, ...)) is SimplifySkinnedMesh.
struct SimplifiedTriangles {
  std::vector<uint32_t> indices;  // kept triangles, in the full mesh's vertex numbers (back-to-back pairs removed)
  bool all = false;               // the target is at or above the vertex count: the mesh is kept whole
  double error = 0.0;             // as SimplifyReport's
  int passes = 0;
  size_t dropped_triangles = 0, sloppy_triangles = 0;
  double ms = 0.0;                // wall time SimplifyTriangles took
  double sloppy_ms = 0.0;         // of which the clustering pre-pass (with its compaction)
  std::vector<double> pass_ms;    // and each meshopt_simplify run
};
SimplifiedTriangles SimplifyTriangles(std::span<const float> positions, std::span<const uint32_t> indices,
                                      size_t target_vertices, const SimplifyOptions& options = {});
// The simplified skinned mesh of `full`, whose positions and indices `triangles` came from.
io::ModelMesh SkinnedCopy(const io::ModelMesh& full, SimplifiedTriangles triangles, SimplifyReport* report = nullptr);

}  // namespace handrig
