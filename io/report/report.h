// The landmarks report: HandLandmarks as JSON, written by `handrig rig --report` and, as ground
// truth, by `handrig generate --truth` (same schema, so tools compare them directly):
// {"units":"mm","frame":"input","hand":"right","device":"<Vulkan device name or cpu>",
//  "joints":{"wrist":[x,y,z], ... all 25 WebXR names ...},
//  "keypoints":{"convention":"openxr"|"21","names":[..],"points":[[x,y,z],..]} (only when not webxr),
//  "fingers":{"thumb":{"tip":[x,y,z],"roots":[[x,y,z],[x,y,z]]}, ... index, middle, ring, little},
//  "to_paper_frame":[16 numbers, row-major 4x4],
//  "measurements_mm":{"hand_length":..,"hand_breadth":..,"thumb_length":.., ... "little_length":..},
//  "timings_ms":{...}, "peak_rss_mb":{...} (only where measured)}
// plus any further top-level members (e.g. "generator":{...}), passed through untouched.
#pragma once

#include <map>
#include <stdexcept>
#include <string>
#include <string_view>

#include "core/keypoints.h"
#include "core/landmarks.h"

namespace handrig::io {

// A report that cannot be read or written: the message names the file, the member and why.
class ReportError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct LandmarksReport {
  HandLandmarks landmarks;                   // points in landmarks.units, in the frame below
  std::string frame = "input";               // "input": the scan file's own coordinates; "paper": the canonical frame
  std::string device = "cpu";                // Vulkan device that ran the detection, or "cpu"
  std::map<std::string, double> timings_ms;  // stage name -> milliseconds
  std::map<std::string, double> peak_rss_mb;  // stage name -> the process's peak resident memory during it (MB); empty: not measured
  std::string extras_json = "{}";            // a JSON object whose members are written at top level (e.g. "generator")
  // The joints also in another convention's order and names ("keypoints"); WebXR: "joints" alone.
  KeypointConvention keypoints = KeypointConvention::WebXR;
};

// Measurements every report carries.
inline constexpr std::string_view kRequiredMeasurements[] = {
    "hand_length", "hand_breadth", "thumb_length", "index_length", "middle_length", "ring_length", "little_length"};

// Serialise / parse. `source` names the text in error messages (a path, usually).
std::string ReportToJson(const LandmarksReport& report);
LandmarksReport ReportFromJson(std::string_view text, const std::string& source);

// Atomic write: a temporary file in the same folder, renamed over path once complete.
void WriteReportJson(const std::string& path, const LandmarksReport& report);
// Reads and validates everything (all 25 joints, 5 fingers with a tip and two roots, finite
// numbers, known units/frame/hand, 16 numbers in to_paper_frame, the required measurements,
// and "keypoints" where present: a known convention with its names in its order, one finite
// point each).
LandmarksReport ReadReportJson(const std::string& path);

}  // namespace handrig::io
