// Synthetic hands for the rig tests: landmarks straight from the generator's skeleton (exact
// truth), and generated meshes cached per binary (generation takes a while).
#pragma once

#include <map>
#include <tuple>

#include <glm/glm.hpp>

#include "core/landmarks.h"
#include "tools/synth/generate.h"
#include "tools/synth/skeleton.h"

namespace handrig::test {

// The truth landmarks the generator would write for `params` (joints only; no mesh needed).
inline HandLandmarks SkeletonLandmarks(const synth::HandParams& params, synth::HandSkeleton* canonical = nullptr) {
  const synth::HandSkeleton sk = synth::BuildSkeleton(params, 1.0);
  if (canonical) *canonical = sk;
  const glm::dmat4 paper_to_output = synth::PaperToOutput(params);
  const bool left = params.hand == Handedness::Left;
  const glm::dmat4 mirror = left ? glm::dmat4(glm::dvec4(-1, 0, 0, 0), glm::dvec4(0, 1, 0, 0), glm::dvec4(0, 0, 1, 0),
                                              glm::dvec4(0, 0, 0, 1))
                                 : glm::dmat4(1.0);
  HandLandmarks l;
  l.units = params.units;
  l.hand = params.hand;
  for (int j = 0; j < kJointCount; ++j) l.joints[j] = glm::dvec3(paper_to_output * mirror * glm::dvec4(sk.joints[j], 1.0));
  l.to_paper_frame = glm::inverse(paper_to_output);
  return l;
}

inline synth::HandParams HandParamsFor(size_t vertices, double spread_deg = 5.0, Handedness hand = Handedness::Right,
                                       uint64_t seed = 1) {
  synth::HandParams p;
  p.target_vertices = vertices;
  p.spread_deg = spread_deg;
  p.hand = hand;
  p.seed = seed;
  return p;
}

// One generated hand per parameter set, kept for the binary's lifetime.
inline const synth::GeneratedHand& CachedHand(size_t vertices, double spread_deg = 5.0,
                                              Handedness hand = Handedness::Right, uint64_t seed = 1) {
  static std::map<std::tuple<size_t, double, int, uint64_t>, synth::GeneratedHand> cache;
  const auto key = std::make_tuple(vertices, spread_deg, static_cast<int>(hand), seed);
  auto it = cache.find(key);
  if (it == cache.end()) it = cache.emplace(key, synth::GenerateHand(HandParamsFor(vertices, spread_deg, hand, seed))).first;
  return it->second;
}

}  // namespace handrig::test
