// Units and frames: how a scan's coordinates relate to the paper's frame (millimetres, x across
// the fingers, y out of the back of the hand, z from the wrist towards the fingertips).
#pragma once

#include <array>
#include <optional>
#include <string>

#include <glm/glm.hpp>

#include "core/landmarks.h"
#include "compute/moments.h"

namespace handrig {

// Units from the length of the scan along its main axis, in file units (a hand is 100-230 mm
// long, with up to ~25 cm of forearm). Empty when the size fits no unit; `why` says what was seen.
std::optional<Units> DetectUnits(double main_extent, std::string* why);

struct PrincipalAxes {
  glm::dvec3 mean{0.0};                          // centroid
  std::array<glm::dvec3, 3> axes{};              // unit axes, decreasing variance, right-handed
  std::array<double, 3> sigma{};                 // standard deviation along each axis
};
PrincipalAxes PrincipalAxesOf(const Moments& m);

// Rigid frame with the given unit axes as rows (x, y, z) and origin; maps points p to
// (dot(x, p - o), dot(y, p - o), dot(z, p - o)).
glm::dmat4 FrameFromAxes(const glm::dvec3& x, const glm::dvec3& y, const glm::dvec3& z, const glm::dvec3& origin);

inline glm::dvec3 Apply(const glm::dmat4& m, const glm::dvec3& p) { return glm::dvec3(m * glm::dvec4(p, 1.0)); }
inline glm::dvec3 ApplyDirection(const glm::dmat4& m, const glm::dvec3& d) { return glm::dvec3(m * glm::dvec4(d, 0.0)); }

}  // namespace handrig
