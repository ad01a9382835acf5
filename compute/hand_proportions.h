// The reference hand's bone lengths: one table for the landmark stages' priors
// (compute/landmark_stages/anatomy.h), the default playback skeleton (compute/hand_kinematics.cpp)
// and the scan generator (tools/synth/skeleton.cpp).
#pragma once

#include <array>

#include "core/hand_joints.h"

namespace handrig {

// Hand length of the reference hand: wrist joint to the middle fingertip, fingers straight, mm.
inline constexpr double kReferenceHandLengthMm = 185.0;

// One finger's bones, mm. distal = joint to the fingertip surface; middle = 0 for the thumb,
// which has none (its "metacarpal" is the first metacarpal, CMC to MCP).
struct FingerBoneLengths {
  double metacarpal, proximal, middle, distal;
};

// Adult means, consistent with the segment proportions of Buryanov A., Kotiuk V., "Proportions
// of hand segments", Int. J. Morphol. 28(3):755-758, 2010 (doi:10.4067/S0717-95022010000300015),
// thumb..little.
inline constexpr std::array<FingerBoneLengths, kFingerCount> kReferenceBoneLengthsMm = {{
    {46.0, 32.0, 0.0, 27.0},   // thumb
    {68.0, 40.0, 23.0, 21.0},  // index
    {65.0, 45.0, 27.0, 22.0},  // middle
    {58.0, 42.0, 26.0, 22.0},  // ring
    {53.0, 33.0, 19.0, 19.0},  // little
}};

// Wrist joint to the middle finger's CMC (the carpus): what the hand length leaves once the
// middle ray's bones are placed (185 - 159 = 26 mm).
inline constexpr double kReferenceCarpusMm =
    kReferenceHandLengthMm - (kReferenceBoneLengthsMm[2].metacarpal + kReferenceBoneLengthsMm[2].proximal +
                              kReferenceBoneLengthsMm[2].middle + kReferenceBoneLengthsMm[2].distal);

}  // namespace handrig
