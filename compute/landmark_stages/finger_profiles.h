// Stage 7, finger profiles (paper steps 2.2-2.3): each finger's Finger boundary, its dorsal and
// palmar silhouettes along its line, from one profile pass over all five. Default mode: in the
// plane of the line and the palm normal, the line then refitted to the section centres of the
// finger's free part and profiled again; paper mode: the yz plane.
#pragma once

#include <array>
#include <span>

#include "compute/landmark_finder.h"
#include "compute/landmark_stages/stage_common.h"
#include "compute/landmark_stages/strategy.h"
#include "core/job_check.h"

namespace handrig::stages {

struct FingerProfilesOutput {
  std::array<FingerProfile, 5> fingers;  // per finger its axis, bins and silhouettes (joints not yet placed)
  std::array<dvec3, 5> bases{};          // the lines' bases, moved where a line was refitted
};

struct FingerProfilesJob {
  std::span<const float> positions;                // xyz per vertex, input coordinates (the profile pass reads them)
  std::span<const float> framed;                   // paper-frame xyz per vertex
  glm::dmat4 to_frame{1.0};                        // input -> paper frame (PalmSideJob)
  std::array<uint32_t, 5> tips{};                  // tip vertices, thumb..little
  std::array<std::array<uint32_t, 2>, 5> roots{};  // root vertices (their gap sets the lateral limit)
  std::array<dvec3, 5> bases{};                    // where each line starts (FingerLinesJob, PalmSideJob)
  double mean_edge = 0.5;                          // mean triangle edge (mm): bins ~1.6 spacings wide
  const LandmarkStrategy* strategy = nullptr;      // profile plane and refit
  const StagePasses* passes = nullptr;             // profile pass
  FingerProfilesOutput* output = nullptr;          // out
  const std::array<dvec3, 5>* tip_points = nullptr;  // optional: the tips as points (TipsAndWebsJob), else the tip vertices'

  JobCheck Validate() const;
  // Throws HandError when a finger is implausibly short (< 5 mm).
  void Run() const;
};

}  // namespace handrig::stages
