// Plain mesh edits for building test hands from other sources than the generator: a planar cut
// (the wrist), the connected part to keep, a flat cap that closes the cut (a scanner's
// watertight fusion output), rigid transforms and vertex renumbering.
#pragma once

#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "core/mesh.h"

namespace handrig::testhands {

// Keeps the part of the mesh on the side dot(p - point, normal) > 0; triangles crossing the
// plane are split exactly on it (new vertices shared per cut edge), so the cut is a planar
// open boundary. Unused vertices are dropped.
io::Mesh ClipAtPlane(const io::Mesh& mesh, const glm::dvec3& point, const glm::dvec3& normal);

// The connected component (by shared vertices) containing the vertex nearest to `near`.
io::Mesh KeepComponentNear(const io::Mesh& mesh, const glm::dvec3& near);

// Closed boundary loops (vertex indices, in the order of their edges in the triangles).
// Throws std::runtime_error if the boundary is not a set of simple loops.
std::vector<std::vector<uint32_t>> BoundaryLoops(const io::Mesh& mesh);

// Closes every boundary loop with a flat cap of concentric rings (spacing about the loop's
// mean edge length) ending in a centre vertex, oriented consistently with the mesh. The loops
// must be planar for the cap to be flat (ClipAtPlane's are).
void CapBoundaries(io::Mesh& mesh);

// p -> m * p for every vertex.
void TransformMesh(io::Mesh& mesh, const glm::dmat4& m);

// The same surface with its vertices renumbered by a random permutation (faces remapped, each
// face's corners rotated by a random amount, face order shuffled): a seed gives one numbering.
io::Mesh RenumberVertices(const io::Mesh& mesh, uint64_t seed);

// Every coordinate moved by a Gaussian of sigma (mesh units), per (seed, coordinate): jitter far below any
// scanner's resolution, for stability checks.
void JitterVertices(io::Mesh& mesh, double sigma, uint64_t seed);

// A uniformly random rotation (Shoemake's quaternion) from a seed.
glm::dmat4 RandomRotation(uint64_t seed);

// Places a test hand built in the paper frame (mm) as a scan arrives: unless `paper_frame`, a
// random rotation and an offset of up to 200 mm from the seed's orientation stream; then scaled to
// `mm_per_unit`. Transforms the mesh and returns the paper frame -> scan units matrix.
glm::dmat4 PlaceInScan(io::Mesh& mesh, bool paper_frame, uint64_t seed, double mm_per_unit);

}  // namespace handrig::testhands
