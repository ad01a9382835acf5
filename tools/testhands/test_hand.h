// A test hand from a source other than handrig's generator, with what is known about it.
#pragma once

#include <array>
#include <optional>
#include <string>

#include <glm/glm.hpp>

#include "core/hand_joints.h"
#include "core/landmarks.h"
#include "core/mesh.h"

namespace handrig::testhands {

struct TestHand {
  std::string source;       // "makehuman", "iwer" or "webxr"
  std::string name;         // unique within the source, e.g. "right-capped-f40-s2-random-7"
  bool held_back = false;   // part of the held-back set that no tuning looks at
  io::Mesh mesh;            // the scan, in `units`
  Units units = Units::Millimetres;
  Handedness hand = Handedness::Right;
  bool capped = false;      // watertight: the forearm cut closed with a flat cap
  // Joint truth in mesh units where the source has it (iwer, webxr), indexed by Joint.
  std::optional<std::array<glm::dvec3, kJointCount>> joints;
  // The source's tip joints lie inside the fingertips (webxr: ~6 mm under the surface, 11-15 mm
  // from the DIP), not on the surface as handrig's tips do: tips are scored against
  // surface_tips, the source's tip joints apart.
  bool tip_joints_inside = false;
  // Each finger's surface tip (thumb..little), mesh units: the extreme point of the finger.
  std::array<glm::dvec3, kFingerCount> surface_tips{};
  glm::dmat4 to_paper_frame{1.0};  // mesh units -> the paper frame (mm) the hand was built in
};

}  // namespace handrig::testhands
