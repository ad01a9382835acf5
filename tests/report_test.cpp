// The landmarks report JSON: round trip, layout, and every validation error.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <sstream>
#include <string>

#include <unistd.h>

#include <nlohmann/json.hpp>

#include "io/report/report.h"

namespace handrig::io {
namespace {

using nlohmann::json;

LandmarksReport Sample() {
  LandmarksReport r;
  HandLandmarks& lm = r.landmarks;
  lm.units = Units::Centimetres;
  lm.hand = Handedness::Left;
  for (int j = 0; j < kJointCount; ++j) lm.joints[j] = {0.1 * j, -1.0 / (j + 3), 1e-7 * j + 12.5};
  for (int f = 0; f < kFingerCount; ++f) {
    lm.fingers[f].tip = {f + 0.25, -f * 3.0, 1.0 / 3.0};
    lm.fingers[f].roots = {glm::dvec3(f, 2.0 * f, -0.5), glm::dvec3(-f, 1e5, 7.0 / 9.0)};
  }
  for (int c = 0; c < 4; ++c) {
    for (int row = 0; row < 4; ++row) lm.to_paper_frame[c][row] = 10.0 * row + c + 0.125;
  }
  for (std::string_view k : kRequiredMeasurements) lm.measurements_mm[std::string(k)] = 10.0 + k.size() / 7.0;
  lm.measurements_mm["extra_measurement"] = 3.5;
  r.frame = "input";
  r.device = "llvmpipe (LLVM 15.0.6, 256 bits)";
  r.timings_ms = {{"align", 1.5}, {"total", 20.25}};
  r.peak_rss_mb = {{"load", 180.5}, {"encode", 1024.0}};
  r.extras_json = R"({"generator":{"seed":9,"nested":[1,2,{"a":null}]},"note":"free text"})";
  return r;
}

std::filesystem::path TempDir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("handrig_report_test_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

size_t FileCount(const std::filesystem::path& dir) {
  return static_cast<size_t>(std::distance(std::filesystem::directory_iterator(dir), std::filesystem::directory_iterator()));
}

TEST(Report, RoundTripKeepsEveryValueExactly) {
  const auto dir = TempDir("roundtrip");
  const std::string path = (dir / "r.json").string();
  const LandmarksReport in = Sample();
  WriteReportJson(path, in);
  EXPECT_EQ(FileCount(dir), 1u);  // no temporary left
  const LandmarksReport out = ReadReportJson(path);
  EXPECT_EQ(out.landmarks.units, in.landmarks.units);
  EXPECT_EQ(out.landmarks.hand, in.landmarks.hand);
  EXPECT_EQ(out.landmarks.joints, in.landmarks.joints);
  for (int f = 0; f < kFingerCount; ++f) {
    EXPECT_EQ(out.landmarks.fingers[f].tip, in.landmarks.fingers[f].tip);
    EXPECT_EQ(out.landmarks.fingers[f].roots, in.landmarks.fingers[f].roots);
  }
  EXPECT_EQ(out.landmarks.to_paper_frame, in.landmarks.to_paper_frame);
  EXPECT_EQ(out.landmarks.measurements_mm, in.landmarks.measurements_mm);
  EXPECT_EQ(out.frame, in.frame);
  EXPECT_EQ(out.device, in.device);
  EXPECT_EQ(out.timings_ms, in.timings_ms);
  EXPECT_EQ(out.peak_rss_mb, in.peak_rss_mb);
  EXPECT_EQ(json::parse(out.extras_json), json::parse(in.extras_json));
  // Writing what was read gives the same bytes.
  EXPECT_EQ(ReportToJson(out), ReportToJson(in));
  std::filesystem::remove_all(dir);
}

TEST(Report, LayoutFollowsTheSchema) {
  const std::string text = ReportToJson(Sample());
  const json j = json::parse(text);
  EXPECT_EQ(j["units"], "cm");
  EXPECT_EQ(j["frame"], "input");
  EXPECT_EQ(j["hand"], "left");
  EXPECT_EQ(j["joints"].size(), 25u);
  EXPECT_EQ(j["joints"]["index-finger-tip"].size(), 3u);
  EXPECT_EQ(j["fingers"]["little"]["roots"].size(), 2u);
  EXPECT_EQ(j["to_paper_frame"].size(), 16u);
  // Row-major: element (row 1, column 2) of the matrix is the file's 7th number.
  EXPECT_EQ(j["to_paper_frame"][1 * 4 + 2].get<double>(), 10.0 * 1 + 2 + 0.125);
  EXPECT_EQ(j["generator"]["seed"], 9);
  EXPECT_EQ(j["note"], "free text");
  // Schema order at the top, WebXR order for the joints, points on one line.
  EXPECT_LT(text.find("\"units\""), text.find("\"frame\""));
  EXPECT_LT(text.find("\"frame\""), text.find("\"hand\""));
  EXPECT_LT(text.find("\"joints\""), text.find("\"fingers\""));
  EXPECT_LT(text.find("\"wrist\""), text.find("\"thumb-metacarpal\""));
  EXPECT_LT(text.find("\"measurements_mm\""), text.find("\"generator\""));
  EXPECT_NE(text.find("\"wrist\": [0.0, "), std::string::npos) << text.substr(0, 400);
}

// Each mutation of a valid report must be rejected with a message naming the member.
struct Broken {
  const char* what;
  std::function<void(json&)> mutate;
  const char* expect;
};

TEST(Report, EveryValidationErrorIsClear) {
  const json good = json::parse(ReportToJson(Sample()));
  const Broken cases[] = {
      {"missing joint", [](json& j) { j["joints"].erase("ring-finger-tip"); }, "ring-finger-tip"},
      {"unknown joint", [](json& j) { j["joints"]["sixth-finger-tip"] = {0, 0, 0}; }, "sixth-finger-tip"},
      {"short point", [](json& j) { j["joints"]["wrist"] = {1, 2}; }, "joints.wrist"},
      {"text in point", [](json& j) { j["joints"]["wrist"][1] = "2"; }, "joints.wrist[1]"},
      {"null in point", [](json& j) { j["joints"]["thumb-tip"][2] = nullptr; }, "joints.thumb-tip[2]"},
      {"no joints", [](json& j) { j.erase("joints"); }, "\"joints\""},
      {"joints not object", [](json& j) { j["joints"] = json::array(); }, "joints"},
      {"unknown units", [](json& j) { j["units"] = "inch"; }, "inch"},
      {"missing units", [](json& j) { j.erase("units"); }, "\"units\""},
      {"units not text", [](json& j) { j["units"] = 1; }, "units"},
      {"unknown hand", [](json& j) { j["hand"] = "both"; }, "both"},
      {"unknown frame", [](json& j) { j["frame"] = "world"; }, "world"},
      {"missing device", [](json& j) { j.erase("device"); }, "\"device\""},
      {"missing finger", [](json& j) { j["fingers"].erase("ring"); }, "\"ring\""},
      {"unknown finger", [](json& j) { j["fingers"]["pinky"] = j["fingers"]["little"]; }, "pinky"},
      {"one root", [](json& j) { j["fingers"]["index"]["roots"].erase(1); }, "fingers.index.roots"},
      {"three roots", [](json& j) { j["fingers"]["index"]["roots"].push_back({1, 2, 3}); }, "fingers.index.roots"},
      {"bad root", [](json& j) { j["fingers"]["thumb"]["roots"][0] = {1, 2, 3, 4}; }, "fingers.thumb.roots[0]"},
      {"missing tip", [](json& j) { j["fingers"]["middle"].erase("tip"); }, "\"tip\""},
      {"15 numbers", [](json& j) { j["to_paper_frame"].erase(15); }, "16 numbers"},
      {"text in matrix", [](json& j) { j["to_paper_frame"][4] = "x"; }, "to_paper_frame[4]"},
      {"matrix not array", [](json& j) { j["to_paper_frame"] = 1.0; }, "to_paper_frame"},
      {"missing matrix", [](json& j) { j.erase("to_paper_frame"); }, "to_paper_frame"},
      {"missing measurement", [](json& j) { j["measurements_mm"].erase("hand_breadth"); }, "hand_breadth"},
      {"measurement not number", [](json& j) { j["measurements_mm"]["hand_length"] = "long"; }, "measurements_mm.hand_length"},
      {"timings not object", [](json& j) { j["timings_ms"] = 3; }, "timings_ms"},
      {"timing not number", [](json& j) { j["timings_ms"]["total"] = true; }, "timings_ms.total"},
      {"peaks not object", [](json& j) { j["peak_rss_mb"] = "much"; }, "peak_rss_mb"},
      {"peak not number", [](json& j) { j["peak_rss_mb"]["load"] = nullptr; }, "peak_rss_mb.load"},
      {"top level array", [](json& j) { j = json::array({1, 2}); }, "top level"},
  };
  for (const Broken& c : cases) {
    json j = good;
    c.mutate(j);
    try {
      ReportFromJson(j.dump(), "case.json");
      ADD_FAILURE() << c.what << ": accepted";
    } catch (const ReportError& e) {
      const std::string msg = e.what();
      EXPECT_EQ(msg.rfind("case.json: ", 0), 0u) << c.what << ": " << msg;
      EXPECT_NE(msg.find(c.expect), std::string::npos) << c.what << ": " << msg;
    }
  }
  // Text that is not JSON, or numbers JSON cannot hold finitely.
  std::string text = good.dump();
  for (const std::string& bad : {text.substr(0, text.size() / 2), std::string("{\"units\": mm}"), std::string()}) {
    try {
      ReportFromJson(bad, "cut.json");
      ADD_FAILURE() << "accepted: " << bad.substr(0, 40);
    } catch (const ReportError& e) {
      EXPECT_NE(std::string(e.what()).find("cut.json: not valid JSON"), std::string::npos) << e.what();
    }
  }
  json huge = good;
  const std::string wrist = huge["joints"]["wrist"].dump();
  std::string huge_text = huge.dump();
  huge_text.replace(huge_text.find(wrist), wrist.size(), "[1e999,0,0]");
  try {
    ReportFromJson(huge_text, "huge.json");
    ADD_FAILURE() << "accepted 1e999";
  } catch (const ReportError& e) {
    EXPECT_NE(std::string(e.what()).find("huge.json: not valid JSON"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("1e999"), std::string::npos) << e.what();
  }
  // And the good one is accepted.
  EXPECT_NO_THROW(ReportFromJson(good.dump(), "good.json"));
}

TEST(Report, FileErrorsNameTheFileAndLeaveNothingBehind) {
  const auto dir = TempDir("files");
  try {
    ReadReportJson((dir / "absent.json").string());
    ADD_FAILURE() << "read a missing file";
  } catch (const ReportError& e) {
    EXPECT_NE(std::string(e.what()).find("absent.json"), std::string::npos) << e.what();
  }
  EXPECT_THROW(WriteReportJson((dir / "no" / "such" / "dir.json").string(), Sample()), ReportError);

  // Non-finite values are refused before anything is written.
  LandmarksReport nan = Sample();
  nan.landmarks.joints[JointIndex(Joint::MiddleTip)].y = std::numeric_limits<double>::quiet_NaN();
  try {
    WriteReportJson((dir / "nan.json").string(), nan);
    ADD_FAILURE() << "wrote a NaN";
  } catch (const ReportError& e) {
    EXPECT_NE(std::string(e.what()).find("joints.middle-finger-tip"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("nan.json"), std::string::npos) << e.what();
  }
  LandmarksReport inf = Sample();
  inf.landmarks.to_paper_frame[3][0] = std::numeric_limits<double>::infinity();
  EXPECT_THROW(WriteReportJson((dir / "inf.json").string(), inf), ReportError);
  LandmarksReport missing = Sample();
  missing.landmarks.measurements_mm.erase("thumb_length");
  EXPECT_THROW(WriteReportJson((dir / "missing.json").string(), missing), ReportError);
  LandmarksReport clash = Sample();
  clash.extras_json = R"({"joints": {}})";
  EXPECT_THROW(WriteReportJson((dir / "clash.json").string(), clash), ReportError);
  LandmarksReport not_object = Sample();
  not_object.extras_json = "[1]";
  EXPECT_THROW(WriteReportJson((dir / "array.json").string(), not_object), ReportError);
  LandmarksReport bad_frame = Sample();
  bad_frame.frame = "world";
  EXPECT_THROW(WriteReportJson((dir / "frame.json").string(), bad_frame), ReportError);
  EXPECT_EQ(FileCount(dir), 0u);

  // Replacing an existing report swaps the whole file.
  const std::string path = (dir / "r.json").string();
  { std::ofstream(path) << "old contents that are not a report"; }
  WriteReportJson(path, Sample());
  EXPECT_EQ(ReadReportJson(path).device, Sample().device);
  EXPECT_EQ(FileCount(dir), 1u);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace handrig::io
