// The playback mesh: a skinned mesh simplified with meshoptimizer (edge collapses onto existing
// vertices, so every kept vertex keeps its own skin weights), normals recomputed (where the
// recomputed normal is undefined or points against the full surface's, a fold the collapses
// made, the full mesh's normal is kept). Pairs of triangles back to back, which small closed
// pieces (scan floaters) collapse into, are removed. The full mesh is left as it is.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "core/hand_model.h"

namespace handrig {

struct SimplifyReport {
  size_t vertices = 0;                // vertices of the simplified mesh
  size_t triangles = 0;               // its triangles
  double error = 0.0;                 // meshoptimizer's geometric error, in the mesh's units
  int passes = 0;                     // simplification runs needed to land near the target
  size_t normals_from_full = 0;       // vertices whose normal came from the full mesh (see above)
  size_t dropped_triangles = 0;       // back-to-back pairs (what small closed pieces collapse into), removed
  size_t sloppy_triangles = 0;        // triangles after the clustering pre-pass (0: none ran)
  std::vector<uint32_t> source_vertex;  // per simplified vertex: its index in the full mesh
};

// Aims at target_vertices (within a few percent; fewer when the topology allows no more
// collapses). A target at or above the full count returns the mesh unchanged. A mesh of more than
// sloppy_above_triangles (and four times the target's) is first clustered down to four times the
// target's (at least half of sloppy_above_triangles), then simplified. Throws RigError on
// inconsistent arrays or a target below 4.
inline constexpr size_t kSloppyAboveTriangles = 1'000'000;
io::ModelMesh SimplifySkinnedMesh(const io::ModelMesh& full, size_t target_vertices, SimplifyReport* report = nullptr,
                                  size_t sloppy_above_triangles = kSloppyAboveTriangles);

}  // namespace handrig
