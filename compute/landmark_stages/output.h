// Stage 10, output: the landmarks back in the input's coordinates and units, the finger
// metacarpal bases (no surface cue: on the distal carpal row), each joint's uncertainty from
// where it came, and the hand's measurements.
#pragma once

#include <array>
#include <span>

#include "compute/landmark_finder.h"
#include "compute/landmark_stages/stage_common.h"
#include "core/job_check.h"

namespace handrig::stages {

struct OutputJob {
  std::span<const float> framed;                                // paper-frame xyz per vertex (the breadth is measured on them)
  Units units = Units::Millimetres;                             // the input's units (AlignJob)
  bool right = true;                                            // a right hand (PalmSideJob)
  glm::dmat4 to_frame{1.0};                                     // input -> paper frame (PalmSideJob)
  const std::array<std::array<dvec3, 4>, 5>* joints = nullptr;  // paper frame (JointsJob)
  dvec3 wrist{0.0};                                             // paper frame (JointsJob)
  bool wrist_from_proportions = false;                          // (JointsJob)
  std::array<std::array<uint32_t, 2>, 5> roots{};               // root vertices, radial side first
  std::array<dvec3, 5> bases{};                                 // where each finger's line starts
  const std::array<FingerProfile, 5>* fingers = nullptr;        // which joints came from a profile extremum
  HandLandmarks* landmarks = nullptr;                           // out
  std::array<double, kJointCount>* uncertainty_mm = nullptr;    // out: one standard deviation per joint

  JobCheck Validate() const;
  void Run() const;
};

}  // namespace handrig::stages
