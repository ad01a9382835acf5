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
  std::string source;       // "makehuman" or "iwer"
  std::string name;         // unique within the source, e.g. "right-capped-f40-s2-random-7"
  bool held_back = false;   // part of the held-back set that no tuning looks at
  io::Mesh mesh;            // the scan, in `units`
  Units units = Units::Millimetres;
  Handedness hand = Handedness::Right;
  bool capped = false;      // watertight: the forearm cut closed with a flat cap
  // Joint truth in mesh units where the source has it (iwer), indexed by Joint.
  std::optional<std::array<glm::dvec3, kJointCount>> joints;
  // Each finger's surface tip (thumb..little), mesh units: the extreme point of the finger.
  std::array<glm::dvec3, kFingerCount> surface_tips{};
  glm::dmat4 to_paper_frame{1.0};  // mesh units -> the paper frame (mm) the hand was built in
};

}  // namespace handrig::testhands
