// Stage 9, plausibility: landmarks no hand could have mean that the method failed. The default
// mode refuses them; the paper mode refuses only a hand length or tips it cannot have come from
// and otherwise reports what it found with a note naming the step that went wrong.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "compute/landmark_finder.h"
#include "compute/landmark_stages/stage_common.h"
#include "compute/landmark_stages/strategy.h"
#include "core/job_check.h"

namespace handrig::stages {

struct PlausibilityJob {
  const std::array<std::array<dvec3, 4>, 5>* joints = nullptr;  // paper frame, per finger proximal..distal and the tip (JointsJob)
  dvec3 wrist{0.0};                                             // the wrist joint, paper frame (JointsJob)
  std::array<dvec3, 5> bases{};                                 // where each finger's line starts (FingerProfilesJob)
  const std::array<FingerProfile, 5>* fingers = nullptr;        // the profiles with their joints' s (JointsJob)
  const LandmarkStrategy* strategy = nullptr;                   // refuse, or note
  std::vector<std::string>* notes = nullptr;                    // out, optional: the paper mode's failed steps

  JobCheck Validate() const;
  // Throws HandError naming what was measured when the landmarks are anatomically impossible.
  void Run() const;
};

}  // namespace handrig::stages
