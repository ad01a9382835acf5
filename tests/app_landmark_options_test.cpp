// The landmark options rig and batch share (tools/app/landmark_options.h): each CLI name maps to
// its option, and a name the CLI does not offer is an error naming the option.
#include <gtest/gtest.h>

#include <stdexcept>

#include "tools/app/landmark_options.h"

using handrig::app::LandmarkOptionNames;
using handrig::app::ToLandmarkOptions;

TEST(AppLandmarkOptions, DefaultsDetectEverything) {
  const handrig::LandmarkOptions l = ToLandmarkOptions({});
  EXPECT_EQ(l.mode, handrig::LandmarkMode::Default);
  EXPECT_EQ(l.frame, handrig::FrameChoice::Auto);
  EXPECT_FALSE(l.units.has_value());
  EXPECT_FALSE(l.hand.has_value());
}

TEST(AppLandmarkOptions, EachNameMapsToItsOption) {
  const handrig::LandmarkOptions l = ToLandmarkOptions({.mode = "paper", .frame = "paper", .units = "cm", .hand = "left"});
  EXPECT_EQ(l.mode, handrig::LandmarkMode::Paper);
  EXPECT_EQ(l.frame, handrig::FrameChoice::Paper);
  EXPECT_EQ(l.units, handrig::Units::Centimetres);
  EXPECT_EQ(l.hand, handrig::Handedness::Left);
  EXPECT_EQ(ToLandmarkOptions({.units = "mm"}).units, handrig::Units::Millimetres);
  EXPECT_EQ(ToLandmarkOptions({.units = "m"}).units, handrig::Units::Metres);
  EXPECT_EQ(ToLandmarkOptions({.hand = "right"}).hand, handrig::Handedness::Right);
}

TEST(AppLandmarkOptions, UnknownNamesAreErrorsNamingTheOption) {
  for (const auto& [names, option] : std::vector<std::pair<LandmarkOptionNames, std::string>>{
           {{.mode = "fast"}, "--mode"}, {{.frame = "upright"}, "--frame"}, {{.units = "in"}, "--units"},
           {{.hand = "both"}, "--hand"}}) {
    try {
      ToLandmarkOptions(names);
      ADD_FAILURE() << option << " accepted a name it does not have";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(option), std::string::npos) << e.what();
    }
  }
}
