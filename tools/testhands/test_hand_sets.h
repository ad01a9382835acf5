// The external test sets: which hands each source contributes, the tuning part and the
// held-back part (its own seeds and variants; report it apart and tune nothing on it).
#pragma once

#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "tools/testhands/iwer_hand.h"
#include "tools/testhands/makehuman_hand.h"
#include "tools/testhands/webxr_hand.h"

namespace handrig::testhands {

struct HandSpec {
  std::string source;  // "makehuman", "iwer" or "webxr"
  std::string name;
  bool held_back = false;
  std::variant<MakeHumanHandOptions, IwerHandOptions, WebXRHandOptions> options;
};

// Both hands, open and capped, forearm 0-100 mm, 0.85-1.15 scale, paper frame and random poses,
// mm/cm/m, 1-3 Loop levels over the ~1.6k-vertex hand (~100k or ~400k vertices).
std::vector<HandSpec> MakeHumanSet();
// Poses relaxed, point, pinch and blends, both hands, open and capped, forearm 0-80 mm, webs
// 25-40 % up the proximal phalanges, 0.85-1.15 scale; `vertices` per hand.
std::vector<HandSpec> IwerSet(size_t vertices = 150'000);
// The WebXR generic hand: both files, flat cut open or capped at 0-20 mm or the authored closed
// end, 3 or 4 Loop levels (~74k for a third, else ~296k vertices), 0.85-1.15 scale, paper frame and random
// poses, mm/cm/m; half of them posed by its own skin (fingers flexed 10-30 deg per joint, spread).
std::vector<HandSpec> WebXRSet();

// The compiled-in inputs (build/test-data/makehuman/human.obj, tools/testhands/iwer/iwer_hand_poses.json,
// tools/testhands/webxr_generic_hand/{left,right}.glb).
std::string DefaultMakeHumanObj();
std::string DefaultIwerPoses();
std::string DefaultWebXRHand(Handedness hand);
// Empty if the MakeHuman body can be read, else why not (and what to install).
std::optional<std::string> MakeHumanUnavailable();

// Builds the hand (loading the body, the poses or the WebXR files once per process).
TestHand BuildHand(const HandSpec& spec);

}  // namespace handrig::testhands
