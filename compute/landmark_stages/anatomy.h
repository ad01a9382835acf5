// Published hand proportions the joint stages fall back on where the surface shows no joint.
#pragma once

#include <array>

#include "compute/hand_proportions.h"

namespace handrig::stages {

// Anatomical priors, as fractions of a finger's line length L (tip to the midpoint of its roots),
// measured from the tip: DIP, PIP, MCP for the fingers; IP, MCP, CMC for the thumb. They come from
// published bone proportions (Buryanov & Kotiuk 2010) with the webs ~40 % along the proximal
// phalanx; the profile extrema refine them within a window (docs/method.md).
// Distal (joint to fingertip surface) and middle phalanx lengths of the 185 mm reference hand,
// thumb..little (the thumb has no middle phalanx); scaled to each hand.
inline constexpr std::array<double, 5> kDistalLength = [] {
  std::array<double, 5> a{};
  for (int f = 0; f < 5; ++f) a[f] = kReferenceBoneLengthsMm[f].distal;
  return a;
}();
inline constexpr std::array<double, 5> kMiddleLength = [] {
  std::array<double, 5> a{};
  for (int f = 0; f < 5; ++f) a[f] = kReferenceBoneLengthsMm[f].middle;
  return a;
}();
// Phalanx proportions (Buryanov & Kotiuk 2010, adult means): proximal / middle phalanx for
// index..little, and for the thumb proximal / distal (joint to tip) and metacarpal / proximal.
inline constexpr std::array<double, 5> kProximalToMiddle = [] {
  std::array<double, 5> a{};
  for (int f = 1; f < 5; ++f) a[f] = kReferenceBoneLengthsMm[f].proximal / kReferenceBoneLengthsMm[f].middle;
  return a;
}();
inline constexpr double kThumbProximalToDistal = kReferenceBoneLengthsMm[0].proximal / kReferenceBoneLengthsMm[0].distal;
inline constexpr double kThumbMetacarpalToProximal = kReferenceBoneLengthsMm[0].metacarpal / kReferenceBoneLengthsMm[0].proximal;
// How far each web lies distal of a finger's MCP, in lengths of that finger's proximal phalanx,
// index..little, [0] the web on the radial side, [1] on the ulnar side; 0 where that root is the
// finger's outer side, not a web. The palmar web spaces reach back to the MCP joints, and the
// proximal third to half of each proximal phalanx lies inside the palm's outline; a web looks
// lower from the finger whose MCP lies more distal (the middle's). Measured on the open hands of
// the tuning sets of two sources that share no code (the generator: 0.53, 0.44 / 0.42, 0.56 /
// 0.37, 0.54; IWER's joints: 0.44, 0.40 / 0.44, 0.58 / 0.30, 0.54), the mean of the two (the
// little's: see below).
inline constexpr std::array<std::array<double, 2>, 5> kWebAboveMcp = {{
    {0.0, 0.0},    // thumb: its MCP is placed from the IP
    {0.0, 0.49},   // index: the outer root, the index-middle web
    {0.42, 0.43},  // middle
    {0.57, 0.34},  // ring
    {0.60, 0.0},   // little: the ring-little web, the outer root
}};
// Their spread between hands and sources (one standard deviation, in proximal phalanx lengths):
// 0.04-0.07 within either set and up to 0.09 between them. The ring-little web varies most: 0.54 on
// both sets, yet at 0.54 it put the little MCP 2-5 mm further distal than the phalanx ratio on the
// generator's default webs and on MakeHuman's hands (whose little proximal phalanges then came out
// shorter than published ratios allow), so it counts with 0.60 and twice the spread.
inline constexpr std::array<double, 5> kWebAboveMcpSpread = {0.0, 0.09, 0.09, 0.09, 0.18};

// Metacarpal lengths as shares of the hand length (wrist joint to middle fingertip, 185 mm).
inline constexpr std::array<double, 5> kMetacarpalShare = [] {
  std::array<double, 5> a{};
  for (int f = 0; f < 5; ++f) a[f] = kReferenceBoneLengthsMm[f].metacarpal / kReferenceHandLengthMm;
  return a;
}();
inline constexpr double kThumbMetacarpalShare = kReferenceBoneLengthsMm[0].metacarpal / kReferenceHandLengthMm;
// Wrist joint to middle MCP (carpus + third metacarpal, 26 + 65 mm) per middle finger length
// (MCP to tip, 45 + 27 + 22 mm).
inline constexpr double kWristToMcpPerFinger =
    (kReferenceCarpusMm + kReferenceBoneLengthsMm[2].metacarpal) /
    (kReferenceBoneLengthsMm[2].proximal + kReferenceBoneLengthsMm[2].middle + kReferenceBoneLengthsMm[2].distal);

}  // namespace handrig::stages
