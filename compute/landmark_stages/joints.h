// Stage 8, joints (paper step 2.4): per finger the joints along its Finger boundary, where the
// palmar skin dips and the dorsal skin bulges (Finger norm extrema), weighed against the
// published proportions; centres inside the finger; the MCPs held inside the palm; the wrist
// (the knee, or the proportions where the scan ends there); the thumb's CMC; in the default mode
// the tips moved to the extreme point along the distal phalanx.
#pragma once

#include <array>
#include <span>
#include <string>
#include <vector>

#include "compute/landmark_finder.h"
#include "compute/landmark_stages/stage_common.h"
#include "compute/landmark_stages/strategy.h"
#include "core/job_check.h"

namespace handrig::stages {

struct JointsOutput {
  std::array<std::array<dvec3, 4>, 5> joints{};  // paper frame: per finger MCP/PIP/DIP (thumb CMC/MCP/IP) centres and the tip
  dvec3 wrist{0.0};                              // the wrist joint, paper frame
  std::array<uint32_t, 5> tips{};                // tip vertices, moved along the distal phalanx where the strategy says
  bool wrist_from_proportions = false;           // the wrist came from the proportions, not the knee
};

struct JointsJob {
  std::span<const float> framed;                  // paper-frame xyz per vertex
  std::span<const uint32_t> indices;              // triangles (empty: the MCPs are not held inside)
  std::array<FingerProfile, 5>* fingers = nullptr;  // in/out: the profiles (FingerProfilesJob); joint_s and from_profile written
  std::array<uint32_t, 5> tips{};                 // tip vertices, thumb..little
  double hand_scale = 1;                          // hand size relative to the 185 mm reference (WristJob)
  double knee_z = 0;                              // the wrist's knee, paper frame z (WristJob)
  double proximal_z = 0;                          // the scan's proximal end, paper frame z (WristJob)
  const Axial* axial = nullptr;                   // the axial profile the knee was read from (WristJob): the wrist's
                                                  // centre where no vertex lies near its z
  const LandmarkStrategy* strategy = nullptr;     // whether tips move along the distal phalanx
  JointsOutput* output = nullptr;                 // out
  std::vector<std::string>* notes = nullptr;      // out, optional: MCPs moved in, the wrist from proportions
  const std::array<dvec3, 5>* tip_points = nullptr;  // optional: the tips as points (TipsAndWebsJob), else the tip vertices'
  const std::array<std::array<uint32_t, 2>, 5>* webs = nullptr;  // optional: the roots (FingerLinesJob), radial side first;
                                                                 // the webs among them place the finger MCPs along the finger
  const std::array<std::vector<uint32_t>, 5>* free_parts = nullptr;  // optional (TipsAndWebsJob): a finger with a free part touches
                                                                      // a neighbour, so its webs are only where the contact ends
  uint32_t fused_thumb_contact = UINT32_MAX;      // optional (TipsAndWebsJob): the seam where a thumb fused along the index
                                                  // touches it; its profile then holds the index's skin on that side
  uint32_t pinch_contact = UINT32_MAX;            // optional (TipsAndWebsJob): thumb and index tip to tip (a pinch); their
                                                  // tips lie inside the fused pad and are not moved along the distal phalanx
  const std::vector<dvec3>* pinch_index_line = nullptr;  // optional (TipsAndWebsJob): a pinch's curled index's centre line, tip first

  JobCheck Validate() const;
  void Run() const;
};

// Each MCP (joints[f][0], the thumb's joints[0][1]) put inside the stretch of the hand that
// holds it (or the nearest) along the palm normal, keeping x and z: a finger's at 55 % of the
// stretch's depth from the palmar skin, the thumb's at least 30 % of it from either skin. One
// pass over the triangles for all five; nothing for a point cloud.
void MoveMcpsInside(std::span<const float> framed, std::span<const uint32_t> indices, std::array<std::array<dvec3, 4>, 5>& joints,
                    std::vector<std::string>* notes);

}  // namespace handrig::stages
