// What landmark detection finds on a hand scan (and what the synthetic generator knows as
// truth): the 25 joint centres, each finger's tip and roots, the frame and the measurements.
// Points are in the input file's own coordinates and units unless a field says otherwise.
#pragma once

#include <array>
#include <map>
#include <optional>
#include <string>

#include <glm/glm.hpp>

#include "core/hand_joints.h"

namespace handrig {

enum class Handedness { Right, Left };

// Units of the input coordinates.
enum class Units { Millimetres, Centimetres, Metres };
inline constexpr double MillimetresPerUnit(Units u) {
  return u == Units::Millimetres ? 1.0 : u == Units::Centimetres ? 10.0 : 1000.0;
}
inline constexpr const char* UnitsName(Units u) {
  return u == Units::Millimetres ? "mm" : u == Units::Centimetres ? "cm" : "m";
}

struct FingerLandmarks {
  glm::dvec3 tip{0.0};                            // fingertip surface point (extreme along the finger)
  std::array<glm::dvec3, 2> roots{glm::dvec3(0.0), glm::dvec3(0.0)};  // the two finger roots (webs / outer roots), radial side first
};

struct HandLandmarks {
  Units units = Units::Millimetres;               // units of every point below
  Handedness hand = Handedness::Right;            // which hand the scan is
  std::array<glm::dvec3, kJointCount> joints{};   // joint centres, indexed by Joint (WebXR order)
  std::array<FingerLandmarks, kFingerCount> fingers{};  // indexed by Finger (thumb..little)
  glm::dmat4 to_paper_frame{1.0};                 // input coordinates -> paper frame (x across fingers, y dorsal, z wrist->tips), mm
  std::map<std::string, double> measurements_mm;  // hand_length, hand_breadth, <finger>_length
};

}  // namespace handrig
