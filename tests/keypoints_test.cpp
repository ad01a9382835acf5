// The keypoint conventions: names and order as each convention publishes them, where each
// keypoint comes from, and the report's "keypoints" member (written, read back, validated).
#include <gtest/gtest.h>

#include <functional>
#include <set>
#include <string>

#include <nlohmann/json.hpp>

#include "core/keypoints.h"
#include "io/report/report.h"

namespace handrig {
namespace {

using nlohmann::json;

// Joints at distinct, unrelated points, so that any mix-up of indices shows.
std::array<glm::dvec3, kJointCount> DistinctJoints() {
  std::array<glm::dvec3, kJointCount> j{};
  for (int i = 0; i < kJointCount; ++i) j[i] = {1.5 * i + 0.25, -0.75 * i * i, 100.0 / (i + 1)};
  return j;
}

TEST(Keypoints, ConventionNamesParseAndUnknownOnesDoNot) {
  EXPECT_EQ(KeypointConventionByName("webxr"), KeypointConvention::WebXR);
  EXPECT_EQ(KeypointConventionByName("openxr"), KeypointConvention::OpenXR);
  EXPECT_EQ(KeypointConventionByName("21"), KeypointConvention::Keypoints21);
  for (const char* bad : {"", "WebXR", "26", "mediapipe", "21 ", "openxr\n"}) EXPECT_FALSE(KeypointConventionByName(bad)) << bad;
  for (auto c : {KeypointConvention::WebXR, KeypointConvention::OpenXR, KeypointConvention::Keypoints21}) {
    EXPECT_EQ(KeypointConventionByName(KeypointConventionName(c)), c);
    EXPECT_EQ(KeypointNames(c).size(), KeypointSources(c).size());
    const auto names = KeypointNames(c);
    EXPECT_EQ(std::set<std::string_view>(names.begin(), names.end()).size(), names.size()) << "duplicate names";
  }
}

// MediaPipe's HandLandmark enum (0 WRIST .. 20 PINKY_TIP), the order OpenPose and FreiHAND share.
TEST(Keypoints, TwentyOneFollowMediaPipesOrder) {
  const auto names = KeypointNames(KeypointConvention::Keypoints21);
  ASSERT_EQ(names.size(), 21u);
  EXPECT_EQ(names[0], "WRIST");
  EXPECT_EQ(names[1], "THUMB_CMC");
  EXPECT_EQ(names[3], "THUMB_IP");
  EXPECT_EQ(names[4], "THUMB_TIP");
  EXPECT_EQ(names[5], "INDEX_FINGER_MCP");
  EXPECT_EQ(names[8], "INDEX_FINGER_TIP");
  EXPECT_EQ(names[9], "MIDDLE_FINGER_MCP");
  EXPECT_EQ(names[12], "MIDDLE_FINGER_TIP");
  EXPECT_EQ(names[13], "RING_FINGER_MCP");
  EXPECT_EQ(names[17], "PINKY_MCP");
  EXPECT_EQ(names[20], "PINKY_TIP");
  const auto joints = DistinctJoints();
  const auto p = KeypointPositions(KeypointConvention::Keypoints21, joints);
  ASSERT_EQ(p.size(), 21u);
  // WebXR: metacarpal = CMC, phalanx-proximal = MCP, -intermediate = PIP, -distal = DIP (thumb: IP).
  const std::pair<int, Joint> expected[] = {
      {0, Joint::Wrist},
      {1, Joint::ThumbMetacarpal}, {2, Joint::ThumbPhalanxProximal}, {3, Joint::ThumbPhalanxDistal}, {4, Joint::ThumbTip},
      {5, Joint::IndexPhalanxProximal}, {6, Joint::IndexPhalanxIntermediate}, {7, Joint::IndexPhalanxDistal},
      {8, Joint::IndexTip},
      {9, Joint::MiddlePhalanxProximal}, {10, Joint::MiddlePhalanxIntermediate}, {11, Joint::MiddlePhalanxDistal},
      {12, Joint::MiddleTip},
      {13, Joint::RingPhalanxProximal}, {14, Joint::RingPhalanxIntermediate}, {15, Joint::RingPhalanxDistal},
      {16, Joint::RingTip},
      {17, Joint::PinkyPhalanxProximal}, {18, Joint::PinkyPhalanxIntermediate}, {19, Joint::PinkyPhalanxDistal},
      {20, Joint::PinkyTip},
  };
  for (const auto& [k, j] : expected) EXPECT_EQ(p[k], joints[JointIndex(j)]) << names[k];
}

// XrHandJointEXT: PALM = 0, WRIST = 1, THUMB_METACARPAL = 2 .. LITTLE_TIP = 25; after the palm
// the joints are WebXR's, in WebXR's order.
TEST(Keypoints, OpenXRIsThePalmThenTheWebXRJoints) {
  const auto names = KeypointNames(KeypointConvention::OpenXR);
  ASSERT_EQ(names.size(), 26u);
  EXPECT_EQ(names[0], "XR_HAND_JOINT_PALM_EXT");
  EXPECT_EQ(names[1], "XR_HAND_JOINT_WRIST_EXT");
  EXPECT_EQ(names[2], "XR_HAND_JOINT_THUMB_METACARPAL_EXT");
  EXPECT_EQ(names[4], "XR_HAND_JOINT_THUMB_DISTAL_EXT");
  EXPECT_EQ(names[10], "XR_HAND_JOINT_INDEX_TIP_EXT");
  EXPECT_EQ(names[11], "XR_HAND_JOINT_MIDDLE_METACARPAL_EXT");
  EXPECT_EQ(names[16], "XR_HAND_JOINT_RING_METACARPAL_EXT");
  EXPECT_EQ(names[21], "XR_HAND_JOINT_LITTLE_METACARPAL_EXT");
  EXPECT_EQ(names[25], "XR_HAND_JOINT_LITTLE_TIP_EXT");
  const auto joints = DistinctJoints();
  const auto p = KeypointPositions(KeypointConvention::OpenXR, joints);
  ASSERT_EQ(p.size(), 26u);
  for (int j = 0; j < kJointCount; ++j) EXPECT_EQ(p[j + 1], joints[j]) << names[j + 1] << " / " << kJointNames[j];
  // Same words, different spelling: OpenXR's LITTLE is WebXR's pinky, PROXIMAL its phalanx-proximal.
  EXPECT_EQ(names[1 + JointIndex(Joint::PinkyPhalanxProximal)], "XR_HAND_JOINT_LITTLE_PROXIMAL_EXT");
  EXPECT_EQ(names[1 + JointIndex(Joint::ThumbPhalanxProximal)], "XR_HAND_JOINT_THUMB_PROXIMAL_EXT");
}

// "The palm joint is located at the center of the middle finger's metacarpal bone" (OpenXR,
// XR_EXT_hand_tracking): halfway between the middle finger's CMC and its MCP, not the wrist.
TEST(Keypoints, OpenXRsPalmIsTheMiddleOfTheMiddleMetacarpal) {
  std::array<glm::dvec3, kJointCount> joints{};
  joints[JointIndex(Joint::Wrist)] = {0, 0, 0};
  joints[JointIndex(Joint::MiddleMetacarpal)] = {1, 2, 20};
  joints[JointIndex(Joint::MiddlePhalanxProximal)] = {3, -2, 90};
  const glm::dvec3 palm = KeypointPositions(KeypointConvention::OpenXR, joints)[0];
  EXPECT_EQ(palm, glm::dvec3(2, 0, 55));
  // It moves with the middle metacarpal's ends and with nothing else.
  auto moved = DistinctJoints();
  moved[JointIndex(Joint::MiddleMetacarpal)] = joints[JointIndex(Joint::MiddleMetacarpal)];
  moved[JointIndex(Joint::MiddlePhalanxProximal)] = joints[JointIndex(Joint::MiddlePhalanxProximal)];
  EXPECT_EQ(KeypointPositions(KeypointConvention::OpenXR, moved)[0], palm);
}

TEST(Keypoints, WebXRIsTheJointsThemselves) {
  const auto joints = DistinctJoints();
  const auto p = KeypointPositions(KeypointConvention::WebXR, joints);
  ASSERT_EQ(p.size(), 25u);
  for (int j = 0; j < kJointCount; ++j) {
    EXPECT_EQ(p[j], joints[j]);
    EXPECT_EQ(KeypointNames(KeypointConvention::WebXR)[j], kJointNames[j]);
  }
}

io::LandmarksReport SampleReport(KeypointConvention c) {
  io::LandmarksReport r;
  r.landmarks.joints = DistinctJoints();
  for (int f = 0; f < kFingerCount; ++f) {
    r.landmarks.fingers[f].tip = {f, 1, 2};
    r.landmarks.fingers[f].roots = {glm::dvec3(f, 0, 0), glm::dvec3(0, f, 0)};
  }
  for (std::string_view k : io::kRequiredMeasurements) r.landmarks.measurements_mm[std::string(k)] = 50.0;
  r.keypoints = c;
  return r;
}

TEST(Keypoints, TheReportCarriesThemInOrderAndReadsThemBack) {
  for (auto c : {KeypointConvention::OpenXR, KeypointConvention::Keypoints21}) {
    const std::string text = io::ReportToJson(SampleReport(c));
    const json j = json::parse(text);
    ASSERT_TRUE(j.contains("keypoints")) << text.substr(0, 300);
    EXPECT_EQ(j["keypoints"]["convention"], std::string(KeypointConventionName(c)));
    const auto names = KeypointNames(c);
    const auto points = KeypointPositions(c, DistinctJoints());
    ASSERT_EQ(j["keypoints"]["names"].size(), names.size());
    ASSERT_EQ(j["keypoints"]["points"].size(), names.size());
    for (size_t i = 0; i < names.size(); ++i) {
      EXPECT_EQ(j["keypoints"]["names"][i], std::string(names[i]));
      for (int k = 0; k < 3; ++k) EXPECT_EQ(j["keypoints"]["points"][i][k].get<double>(), points[i][k]);
    }
    EXPECT_EQ(j["joints"].size(), 25u) << "the WebXR joints stay";
    EXPECT_LT(text.find("\"joints\""), text.find("\"keypoints\""));
    const io::LandmarksReport back = io::ReportFromJson(text, "r.json");
    EXPECT_EQ(back.keypoints, c);
    EXPECT_EQ(io::ReportToJson(back), text);
    EXPECT_FALSE(json::parse(back.extras_json).contains("keypoints")) << "a report field, not an extra";
  }
  // WebXR: the report as it always was.
  EXPECT_FALSE(json::parse(io::ReportToJson(SampleReport(KeypointConvention::WebXR))).contains("keypoints"));
}

TEST(Keypoints, ABrokenKeypointsMemberIsAClearError) {
  const json good = json::parse(io::ReportToJson(SampleReport(KeypointConvention::Keypoints21)));
  const std::pair<std::function<void(json&)>, const char*> cases[] = {
      {[](json& j) { j["keypoints"]["convention"] = "mano"; }, "\"mano\" is unknown"},
      {[](json& j) { j["keypoints"]["convention"] = "webxr"; }, "\"webxr\" is unknown"},
      {[](json& j) { j["keypoints"]["convention"] = 21; }, "keypoints.convention"},
      {[](json& j) { j["keypoints"].erase("names"); }, "\"names\""},
      {[](json& j) { j["keypoints"]["names"].erase(20); }, "keypoints.names"},
      {[](json& j) { std::swap(j["keypoints"]["names"][5], j["keypoints"]["names"][9]); }, "keypoints.names[5]"},
      {[](json& j) { j["keypoints"]["points"].erase(0); }, "keypoints.points"},
      {[](json& j) { j["keypoints"]["points"][3] = {1, 2}; }, "keypoints.points[3]"},
      {[](json& j) { j["keypoints"]["points"][7][1] = "x"; }, "keypoints.points[7][1]"},
      {[](json& j) { j["keypoints"] = json::array(); }, "keypoints"},
      {[](json& j) { j["keypoints"]["convention"] = "openxr"; }, "26"},
  };
  for (const auto& [mutate, expect] : cases) {
    json j = good;
    mutate(j);
    try {
      io::ReportFromJson(j.dump(), "bad.json");
      ADD_FAILURE() << "accepted: " << expect;
    } catch (const io::ReportError& e) {
      EXPECT_NE(std::string(e.what()).find(expect), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("bad.json"), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace handrig
