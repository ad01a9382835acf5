// Published hand proportions the joint stages fall back on where the surface shows no joint.
#pragma once

#include <array>

namespace handrig::stages {

// Anatomical priors, as fractions of a finger's line length L (tip to the midpoint of its roots),
// measured from the tip: DIP, PIP, MCP for the fingers; IP, MCP, CMC for the thumb. They come from
// published bone proportions (Buryanov & Kotiuk 2010) with the webs ~40 % along the proximal
// phalanx; the profile extrema refine them within a window (docs/method.md).
// Distal (joint to fingertip surface) and middle phalanx lengths of the 185 mm reference hand,
// thumb..little (the thumb has no middle phalanx); scaled to each hand.
inline constexpr std::array<double, 5> kDistalLength = {27.0, 21.0, 22.0, 22.0, 19.0};
inline constexpr std::array<double, 5> kMiddleLength = {0.0, 23.0, 27.0, 26.0, 19.0};
// Phalanx proportions (Buryanov & Kotiuk 2010, adult means): proximal / middle phalanx for
// index..little, and for the thumb proximal / distal (joint to tip) and metacarpal / proximal.
inline constexpr std::array<double, 5> kProximalToMiddle = {0.0, 40.0 / 23.0, 45.0 / 27.0, 42.0 / 26.0, 33.0 / 19.0};
inline constexpr double kThumbProximalToDistal = 32.0 / 27.0;
inline constexpr double kThumbMetacarpalToProximal = 46.0 / 32.0;
// Metacarpal lengths as shares of the hand length (wrist joint to middle fingertip, 185 mm).
inline constexpr std::array<double, 5> kMetacarpalShare = {46.0 / 185.0, 68.0 / 185.0, 65.0 / 185.0, 58.0 / 185.0, 53.0 / 185.0};
inline constexpr double kThumbMetacarpalShare = 46.0 / 185.0;
// Wrist joint to middle MCP (carpus + third metacarpal, 26 + 65 mm) per middle finger length
// (MCP to tip, 45 + 27 + 22 mm).
inline constexpr double kWristToMcpPerFinger = 91.0 / 94.0;

}  // namespace handrig::stages
