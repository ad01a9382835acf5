// The landmark options by the names the CLI gives them (rig and batch: --mode, --frame, --units,
// --hand), mapped once for both.
#pragma once

#include <string>

#include "compute/landmark_finder.h"

namespace handrig::app {

struct LandmarkOptionNames {
  std::string mode = "default";  // default | paper
  std::string frame = "auto";    // auto | paper
  std::string units = "auto";    // auto | mm | cm | m
  std::string hand = "auto";     // auto | left | right
};

// Throws std::invalid_argument naming the option for a name it does not know.
LandmarkOptions ToLandmarkOptions(const LandmarkOptionNames& names);

}  // namespace handrig::app
