// Stage 6, palm side and handedness: y's sign (palmar is where the thumb opposes and the fingers
// curl) and so left or right. Where the frame is the finder's own and palmar comes out +y, the
// frame turns 180 degrees about z, and everything already in the paper frame turns with it.
#pragma once

#include <array>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "compute/landmark_finder.h"
#include "compute/landmark_stages/hand_boundary.h"
#include "compute/landmark_stages/stage_common.h"
#include "core/job_check.h"

namespace handrig::stages {

struct PalmSideJob {
  std::array<uint32_t, 5> tips{};                  // tip vertices, thumb..little
  std::array<std::array<uint32_t, 2>, 5> roots{};  // root vertices, radial side first
  std::optional<Handedness> hand;                  // given: the thumb's side fixes the palm side
  FrameChoice frame = FrameChoice::Auto;           // a user's frame is never turned
  std::span<float> framed;                         // in/out: paper-frame xyz per vertex
  glm::dmat4* to_frame = nullptr;                  // in/out: input -> paper frame
  dvec3* centroid = nullptr;                       // in/out: the hand's centroid, paper frame
  dvec3* origin = nullptr;                         // in/out: Hand-norm origin, paper frame
  std::array<dvec3, 5>* bases = nullptr;           // in/out: the finger lines' bases
  HandBoundaryOutput* boundary = nullptr;          // in/out: the Hand boundary (mirrored with the frame)
  bool* right = nullptr;                           // out: a right hand
  std::vector<std::string>* notes = nullptr;       // out, optional: an uncertain palm side
  unsigned threads = 0;                            // CPU threads (0: all)
  std::array<dvec3, 5>* tip_points = nullptr;      // in/out, optional: the tips as points (turned with the frame)
  std::vector<dvec3>* more_points = nullptr;  // optional, in/out: other points in the frame (a pinch's index line), turned with it

  JobCheck Validate() const;
  void Run() const;
};

}  // namespace handrig::stages
