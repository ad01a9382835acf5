// The connected pieces of a triangle mesh, and which of them are the hand. A handheld scan
// often carries scanner debris (islands of tens to thousands of vertices floating beside the
// hand), which moves the frame and the wrist (8 mm from 0.5 % of the vertices); the landmark
// finder reads the pieces of at least a hundredth of the largest's vertices, so debris is set
// aside before the frame, the wrist and the Hand norm see it. A larger second piece that is flat
// (a support plate scanned with the hand) is set aside as well; one that is not (a second hand,
// an object held) is kept and read as part of the scan, which the finder then refuses by what it
// shows. A union-find pass over the triangles, bound by memory latency: 31-42 ms on 2M triangles
// on this 2-core machine under load, the same on one thread or two.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "core/job_check.h"

namespace handrig {

struct MeshPiecesJob {
  std::span<const uint32_t> indices;     // three per triangle, each < vertex_count
  size_t vertex_count = 0;               // vertices in the mesh
  double keep_fraction = 0.01;           // a piece is kept with at least this share of the largest's vertices
  std::span<const float> positions;      // optional, xyz per vertex: with it, flat pieces are set aside too
  double flat_share = 0.02;              // a piece other than the largest is flat when its RMS thickness is below this share of the largest's RMS length
  std::vector<uint8_t>* keep = nullptr;  // out: 1 per vertex of a kept piece (a vertex in no triangle, or in degenerate ones alone: 0)
  size_t* pieces = nullptr;              // out, optional: pieces with a triangle
  size_t* dropped_pieces = nullptr;      // out, optional: of those, the ones not kept
  size_t* flat_pieces = nullptr;         // out, optional: of the ones not kept, those set aside as flat
  size_t* dropped_vertices = nullptr;    // out, optional: vertices not kept (those in no triangle too)
  size_t* loose_vertices = nullptr;      // out, optional: vertices in no triangle

  JobCheck Validate() const;
  void Run(unsigned threads = 0) const;  // threads: 0 = the hardware's; the answer does not depend on it
};

}  // namespace handrig
