// Stage 2, the wrist: where the hand narrows to the wrist (the knee of its breadth along z), the
// frame refitted on the hand alone (default mode), the hand's centroid, size and Hand-norm origin.
#pragma once

#include <span>

#include "compute/landmark_finder.h"
#include "compute/landmark_stages/stage_common.h"
#include "compute/landmark_stages/strategy.h"
#include "core/job_check.h"

namespace handrig::stages {

// The breadth along a frame's z and its knee.
struct WristFit {
  double knee_z = 0;      // where the palm begins (the knee of the breadth), paper frame z
  double tip_z = 0;       // the scan's most distal z
  double proximal_z = 0;  // the scan's proximal end (its cut or cap)
  double breadth = 0;     // the largest (smoothed) breadth, mm
  Axial axial;            // the axial profile it was read from
};
// Coming from the broadest section towards the wrist, the breadth falls steeply across the palm
// and then flattens onto the wrist/forearm: the knee is the breakpoint of the best two-segment
// (continuous, piecewise linear) fit between the proximal end and the broadest section.
// Throws HandError when no vertex lies along the frame's z.
// A knee more than 20 mm from the end whose wrist side rises as a palm does (a stub closed at the
// wrist, no forearm) is no narrowing: the knee is then the scan's end. whole_sections: leave out
// the partial sections at the scan's end (the run of those that fall below the fit within 12 mm
// of it, where the knee lies within 60 mm of the end) and fit again.
WristFit FindWrist(std::span<const float> positions, const StagePasses& passes, const glm::dmat4& frame,
                   bool whole_sections = true);

struct WristOutput {
  glm::dmat4 to_frame{1.0};  // input -> paper frame, refitted on the hand alone where the strategy says
  WristFit fit;              // the knee etc. in that frame
  double wrist_z = -1e30;    // the forearm cut-off: fit.knee_z where the strategy removes the forearm, else -1e30
  dvec3 centroid{0.0};       // centroid of the hand (without the forearm where removed), paper frame
  double hand_scale = 1;     // hand length (knee to tip) relative to the 185 mm reference, 0.5..1.6
  dvec3 wrist{0.0};          // the cross-section's centre at the knee, paper frame
  dvec3 origin{0.0};         // Hand-norm origin: the wrist, or the paper's 4 cm from the centroid towards it
};

struct WristJob {
  std::span<const float> positions;       // xyz per vertex, input coordinates
  glm::dmat4 to_frame{1.0};               // input -> paper frame (AlignJob)
  FrameChoice frame = FrameChoice::Auto;  // a user's frame is never refitted
  const LandmarkStrategy* strategy = nullptr;  // forearm removal, refit and origin
  const StagePasses* passes = nullptr;    // moments and profile passes
  WristOutput* output = nullptr;          // out

  JobCheck Validate() const;
  // Throws HandError when too few vertices remain once the forearm is set aside.
  void Run() const;
};

}  // namespace handrig::stages
