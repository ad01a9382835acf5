// Loop subdivision (Loop 1987): every triangle into four, vertices smoothed with Warren's
// weights; boundary edges follow the cubic B-spline curve rule, so a planar boundary (a cut)
// stays planar. Densifies a low-polygon artist mesh the way a modelling tool does, keeping
// its non-uniform vertex density.
#pragma once

#include "core/mesh.h"

namespace handrig::synth {

// One level; throws std::runtime_error on a non-manifold edge (more than two triangles).
io::Mesh LoopSubdivide(const io::Mesh& mesh);

}  // namespace handrig::synth
