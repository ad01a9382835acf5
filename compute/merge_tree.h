// The merge tree of a scalar field's superlevel sets on a triangle mesh: sweeping the value
// down, components of {f >= level} are born at maxima and merge at saddles. With f = Hand norm,
// fingertips are the most persistent maxima and finger roots (webs) the saddles where fingers
// join - found on the surface's own connectivity, so a finger leaning over its neighbour's web
// in some projection cannot hide it.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "core/job_check.h"

namespace handrig {

struct MergeEvent {
  uint32_t saddle = 0;     // vertex at which two components meet
  uint32_t survivor = 0;   // maximum of the component that lives on (the higher one)
  uint32_t absorbed = 0;   // maximum of the component that ends here
};

struct MergeTree {
  std::vector<uint32_t> maxima;       // every local maximum (component birth), in sweep order
  std::vector<float> persistence;     // per maximum: birth value - death value (infinity for the global maximum)
  std::vector<MergeEvent> events;     // in sweep order (decreasing saddle value)
  std::vector<uint32_t> final_size;   // per maximum: vertices of its component when the sweep ends (0 if it merged into another)
  uint32_t swept = 0;                 // vertices swept (at or above min_value, included)
};

struct MergeTreeJob {
  std::span<const float> values;      // per vertex
  std::span<const uint32_t> indices;  // three vertex indices per triangle
  float min_value = -1e30f;           // vertices below are left out (the sweep stops there)
  std::span<const uint8_t> include;   // optional per-vertex mask (0 = left out)
  MergeTree* result = nullptr;        // out
  unsigned threads = 0;               // for the sort and the adjacency (0: all); the tree does not depend on it

  JobCheck Validate() const;
  void Run() const;
};

// Replays `tree` for a chosen set of maxima (up to 32): for every event that joins two
// components each holding chosen maxima, reports the saddle and the chosen maxima on each side.
struct ChosenMerge {
  uint32_t saddle = 0;   // vertex
  uint32_t left = 0;     // bitmask of chosen maxima in the surviving component
  uint32_t right = 0;    // bitmask of chosen maxima in the absorbed component
};
std::vector<ChosenMerge> MergesBetween(const MergeTree& tree, std::span<const uint32_t> chosen_maxima);

}  // namespace handrig
