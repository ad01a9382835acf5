// Stage 3, the Hand boundary (paper steps 1.1-1.3): every vertex's Hand norm (its distance from
// the origin) and the upper envelope of (key, Hand norm), key = paper-frame x (paper) or the
// polar angle about the origin in the palm plane (default). Runs the Hand-norm pass.
#pragma once

#include <span>
#include <vector>

#include "core/huge_pages.h"
#include "compute/landmark_stages/stage_common.h"
#include "compute/landmark_stages/strategy.h"
#include "core/job_check.h"

namespace handrig::stages {

struct HandBoundaryOutput {
  EnvelopeKey key = EnvelopeKey::X;       // what the envelope is binned over
  float key_min = 0, key_max = 0;         // its range
  std::vector<float> envelope;            // largest Hand norm per bin, -1 where empty
  std::vector<uint32_t> envelope_vertex;  // the vertex holding it
  HugeVector<float> norms;                // Hand norm per vertex where the strategy takes extrema on the surface, else empty
};

struct HandBoundaryJob {
  std::span<const float> positions;   // xyz per vertex, input coordinates
  glm::dmat4 to_frame{1.0};           // input -> paper frame (WristJob)
  dvec3 origin{0.0};                  // Hand-norm origin, paper frame (WristJob)
  double wrist_z = -1e30;             // vertices below are left out of the envelope (WristJob)
  double centroid_x = 0;              // the hand's centroid x: the x key's range is centred on it
  double breadth = 0;                 // the hand's largest breadth (mm): the x key's half range, at least 150
  double knee_z = 0, tip_z = 0;       // the wrist's knee and the most distal z: the angle key's arc length
  double mean_edge = 0.5;             // mean triangle edge (mm): bins ~1.5 spacings wide
  const LandmarkStrategy* strategy = nullptr;  // key, and whether per-vertex norms are needed
  const StagePasses* passes = nullptr;  // Hand-norm pass
  HandBoundaryOutput* output = nullptr;  // out

  JobCheck Validate() const;
  void Run() const;
};

}  // namespace handrig::stages
