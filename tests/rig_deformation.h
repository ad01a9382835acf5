// How well a skinned mesh holds up in a pose: collapsed and inverted triangles among those the
// pose moves. Test support (tests/rig_deformation_test.cpp): the product does not measure it.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

#include <glm/glm.hpp>

#include "core/job_check.h"

namespace handrig {

struct DeformationStats {
  size_t triangles = 0;  // non-degenerate rest triangles
  size_t affected = 0;   // of those, with a corner weighted on a moving joint
  size_t collapsed = 0;  // affected triangles whose area fell below collapse_ratio x rest area
  size_t inverted = 0;   // affected triangles whose normal opposes the rigid expectation
  double collapsed_fraction() const { return affected ? static_cast<double>(collapsed) / affected : 0.0; }
  double inverted_fraction() const { return affected ? static_cast<double>(inverted) / affected : 0.0; }
};

struct DeformationJob {
  std::span<const float> rest;               // rest positions, xyz per vertex
  std::span<const float> posed;              // skinned positions, xyz per vertex
  std::span<const uint32_t> indices;         // triangles
  std::span<const uint16_t> joints;          // 4 per vertex
  std::span<const float> weights;            // 4 per vertex
  std::span<const glm::mat4> joint_matrices; // the pose's skinning matrices; identity = the joint does not move
  float collapse_ratio = 0.1f;               // "collapsed": posed area below this fraction of the rest area

  JobCheck Validate() const;
  // Rigid expectation of a triangle: its rest normal turned by the rotation of the joint with the
  // largest summed weight over its corners; "inverted": the posed normal points against it.
  DeformationStats Run(unsigned threads = 0) const;
};

}  // namespace handrig
