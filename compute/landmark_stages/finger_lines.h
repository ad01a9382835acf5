// Stage 5, finger lines (paper step 2.1): where each finger's line starts, the midpoint of its
// roots. Default mode: the roots without a web (thumb radial, little ulnar) and the index's
// radial base are mirrored across the finger's own distal axis from its one web.
#pragma once

#include <array>
#include <span>
#include <string>
#include <vector>

#include "compute/landmark_stages/stage_common.h"
#include "compute/landmark_stages/strategy.h"
#include "core/job_check.h"

namespace handrig::stages {

struct FingerLinesOutput {
  std::array<dvec3, 5> bases{};                    // per finger: where its line starts, paper frame
  std::array<std::array<uint32_t, 2>, 5> roots{};  // the roots, outer ones replaced where mirrored
};

struct FingerLinesJob {
  std::span<const float> framed;                           // paper-frame xyz per vertex
  std::array<uint32_t, 5> tips{};                          // tip vertices, thumb..little (TipsAndWebsJob)
  std::array<std::array<uint32_t, 2>, 5> roots{};          // root vertices, radial side first (TipsAndWebsJob)
  const LandmarkStrategy* strategy = nullptr;              // whether outer roots are mirrored
  FingerLinesOutput* output = nullptr;                     // out
  std::vector<std::string>* notes = nullptr;               // out, optional: where the vertex-count rule was kept
  const std::array<std::vector<uint32_t>, 5>* free_parts = nullptr;  // optional (TipsAndWebsJob): the distal axes of fingers that touch
  const std::array<dvec3, 5>* tip_points = nullptr;        // optional (TipsAndWebsJob): the tips as points, else the tip vertices'

  JobCheck Validate() const;
  void Run() const;
};

// Principal axis (towards the tip) and centroid of finger f's distal part: the vertices within
// `radius` of its tip point that are nearer to it than to any other tip, refitted from the line
// towards `towards` a few times. With `only` (the finger's free part above a contact), those
// vertices instead of the sphere's.
dvec3 DistalAxis(std::span<const float> framed, const std::array<dvec3, 5>& tips, int f, const dvec3& towards,
                 double radius, dvec3* centre, std::span<const uint32_t> only = {});

}  // namespace handrig::stages
