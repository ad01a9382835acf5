// Stage 1, the frame: the input's units (from the hand's length) and the paper frame (x across
// the fingers, y the palm normal, z from the wrist to the tips, mm). z comes from the scan's cut
// (the largest open boundary ring), else from a flat cap closing the forearm, else from the
// longest axis pointing to its thinner end. The sign of y (palmar or dorsal) is left to the
// palm-side stage.
#pragma once

#include <optional>
#include <span>
#include <string>
#include <vector>

#include "compute/landmark_finder.h"
#include "compute/landmark_stages/stage_common.h"
#include "core/job_check.h"

namespace handrig::stages {

struct AlignOutput {
  Units units = Units::Millimetres;  // the input's units, given or detected
  double mm_per_unit = 1.0;          // their size
  glm::dmat4 to_frame{1.0};          // input -> paper frame (mm), y's sign not yet decided
  // The triangles' edge lengths summed (MeshBoundaryJob::edge_length_sum, input units) when the
  // boundary pass ran (with `threads`), else -1: MeanEdgeLength then need not read them again.
  double edge_length_sum = -1;
};

struct AlignJob {
  std::span<const float> positions;       // xyz per vertex, input coordinates
  std::span<const uint32_t> indices;      // triangles (empty: a point cloud, no cut or cap to find)
  FrameChoice frame = FrameChoice::Auto;  // Paper: the input is in the paper frame, only scaled
  std::optional<Units> units;             // given units; empty: detected
  const StagePasses* passes = nullptr;    // moments and profile passes
  AlignOutput* output = nullptr;          // out
  std::vector<std::string>* notes = nullptr;  // out, optional: decisions worth telling the user

  JobCheck Validate() const;
  // Throws HandError when the units cannot be told or the mesh has no extent.
  void Run() const;
};

}  // namespace handrig::stages
