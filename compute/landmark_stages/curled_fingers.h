// Curled fingers. The Hand norm's maximum on a finger is its tip only while the finger is
// straight enough: a finger flexed 40-60 degrees at each joint reaches furthest from the origin
// at a knuckle, and its pad lies beyond that along the surface, so the tip, the finger's line and
// every joint along it are wrong (on the WebXR generic hand flexed 50 degrees per joint: tips 25
// mm off; at 60 the hand came out mirrored). The distance along the surface from where a finger
// leaves the palm does not change as it bends (skin barely stretches), so a finger whose surface
// runs well beyond its Hand-norm tip is curled, and the scan is refused by name: the finder's
// joints assume straight fingers.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "compute/landmark_stages/stage_common.h"
#include "core/job_check.h"

namespace handrig::stages {

struct FingerGeodesic {
  bool read = false;                 // the finger's part above its roots was cut off on its own
  uint32_t far_vertex = UINT32_MAX;  // the part's vertex furthest along the surface from the cut
  double far_mm = 0;                 // that distance
  double tip_mm = 0;                 // the tip vertex's distance along the surface from the cut
};

// Where finger f's part is cut off: the plane through its two roots, its normal from their
// midpoint towards the tip, square to the roots' line; the part is above it and within 0.6 x the
// roots' gap of the finger's line across (flexion bends a finger square to its roots' line; the
// neighbours' sides begin at the webs, half the gap out, where the saddle between two fingers is
// crossed above the plane).
struct FingerCut {
  bool valid = false;   // the tip stands off its roots' line
  dvec3 m{0.0};         // the roots' midpoint
  dvec3 normal{0.0};    // the plane's normal, towards the tip
  dvec3 side{0.0};      // across the finger, square to the normal
  double gap = 0;       // the roots' distance
  double ball = 0;      // the part lies within this of m: 2 x the tip's distance + the gap
};
FingerCut CutFinger(std::span<const float> framed, uint32_t tip, const std::array<uint32_t, 2>& roots);

// The part the tip reaches over the open vertices (open_mask & bit) of `triangles` (those that
// touch one), read by Dijkstra over the mesh edges from the cut, where that part reaches no
// other tip (fingers that touch: not read). `local`: scratch of the vertex count, all
// UINT32_MAX on entry and on return.
FingerGeodesic ReadFingerGeodesic(std::span<const float> framed, std::span<const uint32_t> triangles,
                                  std::span<const uint8_t> open_mask, uint8_t bit, const FingerCut& cut,
                                  const std::array<uint32_t, 5>& tips, int finger, std::vector<uint32_t>& local);

struct CurledFingersJob {
  std::span<const float> framed;                   // paper-frame xyz per vertex, mm
  std::span<const uint32_t> indices;               // triangles
  std::array<uint32_t, 5> tips{};                  // tip vertices, thumb..little (TipsAndWebsJob)
  std::array<std::array<uint32_t, 2>, 5> roots{};  // each finger's two roots (FingerLinesJob's)
  double hand_length_mm = 185;                     // the hand's length (WristJob's scale)
  std::array<FingerGeodesic, 5>* output = nullptr;  // out, optional: what was read per finger
  unsigned threads = 0;                            // worker threads (0: the machine's)

  JobCheck Validate() const;
  // Throws HandError naming the first finger (of the index, middle and ring: the thumb's and
  // little finger's outer roots are mirrored, not found, and cut them unevenly) whose surface
  // runs more than 6 % of the hand's length beyond its tip.
  void Run() const;
};

}  // namespace handrig::stages
