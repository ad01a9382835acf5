// Landmark accuracy against generated hands with exact truth: shared by the accuracy benchmark
// (README table) and the accuracy test.
#pragma once

#include <array>
#include <span>
#include <string>
#include <vector>

#include "compute/landmark_finder.h"
#include "tools/synth/generate.h"
#include "tools/synth/hand_params.h"

namespace handrig::bench {

// The varied hands: size, spread, flexion, noise, forearm, hand and orientation from the index.
synth::HandParams VariedHand(int index, size_t vertices, uint64_t seed_base);
// The generator test set of bench_landmarks: VariedHand, 150-230 mm, with every bone varied
// +-12 %, and the variants drawn at random from the seed: web margins 0.33-0.48 along the
// proximal phalanx (touching fingers: where their slot opens), smooth, capped, no / short / long forearm, thumb abducted / half / adducted,
// fingers touching, low-polygon Loop-subdivided.
synth::HandParams WideHand(int index, size_t vertices, uint64_t seed_base);
// What WideHand (or VariedHand) drew, short: "seed 1003 L187 bones12 web0.42 smooth ...".
std::string HandVariantName(const synth::HandParams& params);

struct JointError {
  double along = 0;   // signed error along the joint's bone (truth parent -> joint), mm
  double full = 0;    // 3-D distance, mm
  double sigma = 0;   // the uncertainty the finder reported for it (one standard deviation), mm
};

// Where the found wrist lies against the truth's, in the found paper frame (x across the hand, y
// dorsal, z distal), and how much scan lies proximal of each: tells a source's convention (a
// constant offset) from the finder's error (one that grows with the forearm kept, or the cap).
struct WristProbe {
  glm::dvec3 error{0.0};    // found - truth, paper frame, mm
  double found_from_end = 0;  // found wrist z - the scan's proximal end z, mm
  double truth_from_end = 0;  // the truth's
  bool from_proportions = false;
};
// The probe of one found hand; truth_wrist in the mesh's units.
WristProbe ProbeWrist(std::span<const float> positions, const LandmarkResult& found, const glm::dvec3& truth_wrist);

struct HandResult {
  synth::HandParams params;                     // what was generated
  bool ok = false;                              // detection succeeded
  std::string error;                            // its message otherwise
  bool hand_right = false;                      // detected handedness matches the truth
  std::array<JointError, kJointCount> joints{}; // per joint
  WristProbe wrist;                             // the wrist in the found frame
  double landmark_ms = 0;                       // detection time
};

// Generates hand `index` and runs the finder on it.
HandResult EvaluateHand(const synth::HandParams& params, LandmarkFinder& finder, const LandmarkOptions& options);
// The same on a hand already generated from `params` (a caller that also keeps the mesh).
HandResult EvaluateHand(const synth::HandParams& params, const synth::GeneratedHand& hand, LandmarkFinder& finder,
                        const LandmarkOptions& options);

// A Markdown table: per joint group, max |along| and max 3-D error over the hands, and tips.
std::string AccuracyTable(const std::vector<HandResult>& results);

}  // namespace handrig::bench
