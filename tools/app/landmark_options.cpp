#include "tools/app/landmark_options.h"

#include <stdexcept>

namespace handrig::app {

LandmarkOptions ToLandmarkOptions(const LandmarkOptionNames& n) {
  auto unknown = [](const char* option, const std::string& name) {
    return std::invalid_argument(std::string(option) + ": '" + name + "' is not one of its values");
  };
  LandmarkOptions l;
  if (n.mode == "paper") l.mode = LandmarkMode::Paper;
  else if (n.mode != "default") throw unknown("--mode", n.mode);
  if (n.frame == "paper") l.frame = FrameChoice::Paper;
  else if (n.frame != "auto") throw unknown("--frame", n.frame);
  if (n.units == "mm") l.units = Units::Millimetres;
  else if (n.units == "cm") l.units = Units::Centimetres;
  else if (n.units == "m") l.units = Units::Metres;
  else if (n.units != "auto") throw unknown("--units", n.units);
  if (n.hand == "left") l.hand = Handedness::Left;
  else if (n.hand == "right") l.hand = Handedness::Right;
  else if (n.hand != "auto") throw unknown("--hand", n.hand);
  return l;
}

}  // namespace handrig::app
