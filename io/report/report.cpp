#include "io/report/report.h"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <optional>
#include <set>
#include <sstream>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/atomic_file.h"

namespace handrig::io {
namespace {

using nlohmann::json;
using nlohmann::ordered_json;

constexpr std::string_view kReserved[] = {"units",          "frame",           "hand",      "device",
                                          "joints",         "keypoints",       "fingers",   "to_paper_frame",
                                          "measurements_mm", "timings_ms",      "peak_rss_mb"};

bool IsReserved(const std::string& key) {
  for (std::string_view r : kReserved) {
    if (r == key) return true;
  }
  return false;
}

// --- writing ---

void CheckFinite(double v, const std::string& where) {
  if (!std::isfinite(v)) throw ReportError("report: " + where + " is not a finite number");
}

ordered_json Point(const glm::dvec3& p, const std::string& where) {
  for (int i = 0; i < 3; ++i) CheckFinite(p[i], where);
  return ordered_json::array({p.x + 0.0, p.y + 0.0, p.z + 0.0});
}

// Pretty JSON with number arrays (points, roots, the matrix) kept on one line.
bool IsNumberArray(const ordered_json& v) {
  if (!v.is_array() || v.empty()) return false;
  for (const auto& e : v) {
    if (!e.is_number() && !(e.is_array() && IsNumberArray(e))) return false;
  }
  return true;
}

void Format(const ordered_json& v, int indent, std::string& out) {
  if (v.is_object() && !v.empty()) {
    out += "{\n";
    size_t i = 0;
    for (auto it = v.begin(); it != v.end(); ++it, ++i) {
      out.append(indent + 2, ' ');
      out += ordered_json(it.key()).dump() + ": ";
      Format(it.value(), indent + 2, out);
      out += i + 1 < v.size() ? ",\n" : "\n";
    }
    out.append(indent, ' ');
    out += "}";
  } else if (v.is_array() && !v.empty() && !IsNumberArray(v)) {
    out += "[\n";
    for (size_t i = 0; i < v.size(); ++i) {
      out.append(indent + 2, ' ');
      Format(v[i], indent + 2, out);
      out += i + 1 < v.size() ? ",\n" : "\n";
    }
    out.append(indent, ' ');
    out += "]";
  } else if (v.is_array() && !v.empty()) {
    out += "[";
    for (size_t i = 0; i < v.size(); ++i) {
      if (i) out += ", ";
      Format(v[i], indent, out);
    }
    out += "]";
  } else {
    out += v.dump();
  }
}

// --- reading ---

class Reader {
 public:
  explicit Reader(std::string source) : source_(std::move(source)) {}

  [[noreturn]] void Fail(const std::string& where, const std::string& what) const {
    throw ReportError(source_ + ": " + (where.empty() ? "" : where + ": ") + what);
  }

  static std::string Describe(const ordered_json& v) {
    std::string s = v.dump();
    if (s.size() > 40) s = s.substr(0, 37) + "...";
    return std::string(v.type_name()) + " " + s;
  }

  const ordered_json& Member(const ordered_json& obj, const std::string& key, const std::string& where) const {
    const auto it = obj.find(key);
    if (it == obj.end()) Fail(where, "missing member \"" + key + "\"");
    return *it;
  }

  const ordered_json& Object(const ordered_json& v, const std::string& where) const {
    if (!v.is_object()) Fail(where, "expected an object, got " + Describe(v));
    return v;
  }

  std::string String(const ordered_json& v, const std::string& where) const {
    if (!v.is_string()) Fail(where, "expected a string, got " + Describe(v));
    return v.get<std::string>();
  }

  double Number(const ordered_json& v, const std::string& where) const {
    if (!v.is_number()) Fail(where, "expected a finite number, got " + Describe(v));
    const double d = v.get<double>();
    if (!std::isfinite(d)) Fail(where, "expected a finite number, got " + Describe(v));
    return d;
  }

  glm::dvec3 Point(const ordered_json& v, const std::string& where) const {
    if (!v.is_array() || v.size() != 3) Fail(where, "expected [x, y, z] (3 numbers), got " + Describe(v));
    return {Number(v[0], where + "[0]"), Number(v[1], where + "[1]"), Number(v[2], where + "[2]")};
  }

 private:
  std::string source_;
};

}  // namespace

std::string ReportToJson(const LandmarksReport& report) {
  const HandLandmarks& lm = report.landmarks;
  if (report.frame != "input" && report.frame != "paper") {
    throw ReportError("report: frame \"" + report.frame + "\" is unknown: expected input or paper");
  }
  ordered_json j = ordered_json::object();
  j["units"] = UnitsName(lm.units);
  j["frame"] = report.frame;
  j["hand"] = lm.hand == Handedness::Right ? "right" : "left";
  j["device"] = report.device;
  ordered_json joints = ordered_json::object();
  for (int i = 0; i < kJointCount; ++i) {
    joints[std::string(kJointNames[i])] = Point(lm.joints[i], "joints." + std::string(kJointNames[i]));
  }
  j["joints"] = std::move(joints);
  if (report.keypoints != KeypointConvention::WebXR) {
    // Arrays in the convention's order: how the datasets and tools store them.
    const std::vector<std::string_view> names = KeypointNames(report.keypoints);
    const std::vector<glm::dvec3> points = KeypointPositions(report.keypoints, lm.joints);
    ordered_json k = ordered_json::object();
    k["convention"] = KeypointConventionName(report.keypoints);
    k["names"] = names;
    ordered_json p = ordered_json::array();
    for (size_t i = 0; i < points.size(); ++i) p.push_back(Point(points[i], "keypoints." + std::string(names[i])));
    k["points"] = std::move(p);
    j["keypoints"] = std::move(k);
  }
  ordered_json fingers = ordered_json::object();
  for (int f = 0; f < kFingerCount; ++f) {
    const std::string name(kFingerNames[f]);
    ordered_json finger = ordered_json::object();
    finger["tip"] = Point(lm.fingers[f].tip, "fingers." + name + ".tip");
    finger["roots"] = ordered_json::array({Point(lm.fingers[f].roots[0], "fingers." + name + ".roots[0]"),
                                           Point(lm.fingers[f].roots[1], "fingers." + name + ".roots[1]")});
    fingers[name] = std::move(finger);
  }
  j["fingers"] = std::move(fingers);
  ordered_json m = ordered_json::array();
  for (int row = 0; row < 4; ++row) {
    for (int col = 0; col < 4; ++col) {
      const double v = lm.to_paper_frame[col][row];  // glm is column-major; the file is row-major
      CheckFinite(v, "to_paper_frame");
      m.push_back(v + 0.0);  // no "-0.0" in the file
    }
  }
  j["to_paper_frame"] = std::move(m);
  for (std::string_view key : kRequiredMeasurements) {
    if (!lm.measurements_mm.count(std::string(key))) {
      throw ReportError("report: measurements_mm lacks \"" + std::string(key) + "\"");
    }
  }
  ordered_json meas = ordered_json::object();
  for (const auto& [k, v] : lm.measurements_mm) {
    CheckFinite(v, "measurements_mm." + k);
    meas[k] = v;
  }
  j["measurements_mm"] = std::move(meas);
  ordered_json timings = ordered_json::object();
  for (const auto& [k, v] : report.timings_ms) {
    CheckFinite(v, "timings_ms." + k);
    timings[k] = v;
  }
  j["timings_ms"] = std::move(timings);
  if (!report.peak_rss_mb.empty()) {
    ordered_json peaks = ordered_json::object();
    for (const auto& [k, v] : report.peak_rss_mb) {
      CheckFinite(v, "peak_rss_mb." + k);
      peaks[k] = v;
    }
    j["peak_rss_mb"] = std::move(peaks);
  }

  ordered_json extras;
  try {
    extras = ordered_json::parse(report.extras_json.empty() ? std::string("{}") : report.extras_json);
  } catch (const ordered_json::parse_error& e) {
    throw ReportError(std::string("report: extras are not valid JSON: ") + e.what());
  }
  if (!extras.is_object()) throw ReportError("report: extras must be a JSON object");
  for (auto it = extras.begin(); it != extras.end(); ++it) {
    if (IsReserved(it.key())) throw ReportError("report: extra member \"" + it.key() + "\" would replace a report field");
    j[it.key()] = it.value();
  }
  std::string out;
  Format(j, 0, out);
  return out + "\n";
}

LandmarksReport ReportFromJson(std::string_view text, const std::string& source) {
  Reader r(source);
  ordered_json j;
  try {
    j = ordered_json::parse(text.begin(), text.end());
  } catch (const ordered_json::exception& e) {  // parse errors, and numbers too large for a double
    r.Fail("", std::string("not valid JSON (") + e.what() + ")");
  }
  r.Object(j, "top level");
  LandmarksReport out;
  HandLandmarks& lm = out.landmarks;

  const std::string units = r.String(r.Member(j, "units", ""), "units");
  if (units == "mm") {
    lm.units = Units::Millimetres;
  } else if (units == "cm") {
    lm.units = Units::Centimetres;
  } else if (units == "m") {
    lm.units = Units::Metres;
  } else {
    r.Fail("units", "\"" + units + "\" is unknown: expected mm, cm or m");
  }
  out.frame = r.String(r.Member(j, "frame", ""), "frame");
  if (out.frame != "input" && out.frame != "paper") r.Fail("frame", "\"" + out.frame + "\" is unknown: expected input or paper");
  const std::string hand = r.String(r.Member(j, "hand", ""), "hand");
  if (hand == "right") {
    lm.hand = Handedness::Right;
  } else if (hand == "left") {
    lm.hand = Handedness::Left;
  } else {
    r.Fail("hand", "\"" + hand + "\" is unknown: expected right or left");
  }
  out.device = r.String(r.Member(j, "device", ""), "device");

  const ordered_json& joints = r.Object(r.Member(j, "joints", ""), "joints");
  for (auto it = joints.begin(); it != joints.end(); ++it) {
    if (!JointByName(it.key())) r.Fail("joints", "unknown joint \"" + it.key() + "\" (expected the 25 WebXR names)");
  }
  for (int i = 0; i < kJointCount; ++i) {
    const std::string name(kJointNames[i]);
    lm.joints[i] = r.Point(r.Member(joints, name, "joints"), "joints." + name);
  }

  if (const auto it = j.find("keypoints"); it != j.end()) {
    const ordered_json& k = r.Object(*it, "keypoints");
    const std::string convention = r.String(r.Member(k, "convention", "keypoints"), "keypoints.convention");
    const std::optional<KeypointConvention> c = KeypointConventionByName(convention);
    if (!c || *c == KeypointConvention::WebXR) {
      r.Fail("keypoints.convention", "\"" + convention + "\" is unknown: expected openxr or 21 (webxr is \"joints\")");
    }
    const std::vector<std::string_view> names = KeypointNames(*c);
    const ordered_json& n = r.Member(k, "names", "keypoints");
    const ordered_json& p = r.Member(k, "points", "keypoints");
    if (!n.is_array() || n.size() != names.size()) {
      r.Fail("keypoints.names", "expected the " + std::to_string(names.size()) + " " + convention + " names, got " + Reader::Describe(n));
    }
    if (!p.is_array() || p.size() != names.size()) {
      r.Fail("keypoints.points", "expected " + std::to_string(names.size()) + " points, got " + Reader::Describe(p));
    }
    for (size_t i = 0; i < names.size(); ++i) {
      const std::string where = "keypoints.names[" + std::to_string(i) + "]";
      if (r.String(n[i], where) != names[i]) r.Fail(where, "expected \"" + std::string(names[i]) + "\", got " + Reader::Describe(n[i]));
      r.Point(p[i], "keypoints.points[" + std::to_string(i) + "]");
    }
    out.keypoints = *c;
  }

  const ordered_json& fingers = r.Object(r.Member(j, "fingers", ""), "fingers");
  for (auto it = fingers.begin(); it != fingers.end(); ++it) {
    bool known = false;
    for (std::string_view f : kFingerNames) known |= f == it.key();
    if (!known) r.Fail("fingers", "unknown finger \"" + it.key() + "\" (expected thumb, index, middle, ring, little)");
  }
  for (int f = 0; f < kFingerCount; ++f) {
    const std::string name(kFingerNames[f]);
    const std::string where = "fingers." + name;
    const ordered_json& finger = r.Object(r.Member(fingers, name, "fingers"), where);
    lm.fingers[f].tip = r.Point(r.Member(finger, "tip", where), where + ".tip");
    const ordered_json& roots = r.Member(finger, "roots", where);
    if (!roots.is_array() || roots.size() != 2) {
      r.Fail(where + ".roots", "expected two roots [[x, y, z], [x, y, z]], got " + Reader::Describe(roots));
    }
    for (int k = 0; k < 2; ++k) lm.fingers[f].roots[k] = r.Point(roots[k], where + ".roots[" + std::to_string(k) + "]");
  }

  const ordered_json& m = r.Member(j, "to_paper_frame", "");
  if (!m.is_array() || m.size() != 16) {
    r.Fail("to_paper_frame", "expected 16 numbers (a row-major 4x4 matrix), got " + Reader::Describe(m));
  }
  for (int row = 0; row < 4; ++row) {
    for (int col = 0; col < 4; ++col) {
      lm.to_paper_frame[col][row] = r.Number(m[4 * row + col], "to_paper_frame[" + std::to_string(4 * row + col) + "]");
    }
  }

  const ordered_json& meas = r.Object(r.Member(j, "measurements_mm", ""), "measurements_mm");
  for (auto it = meas.begin(); it != meas.end(); ++it) {
    lm.measurements_mm[it.key()] = r.Number(it.value(), "measurements_mm." + it.key());
  }
  for (std::string_view key : kRequiredMeasurements) {
    r.Member(meas, std::string(key), "measurements_mm");
  }

  if (const auto it = j.find("timings_ms"); it != j.end()) {
    r.Object(*it, "timings_ms");
    for (auto t = it->begin(); t != it->end(); ++t) out.timings_ms[t.key()] = r.Number(t.value(), "timings_ms." + t.key());
  }
  if (const auto it = j.find("peak_rss_mb"); it != j.end()) {
    r.Object(*it, "peak_rss_mb");
    for (auto t = it->begin(); t != it->end(); ++t) out.peak_rss_mb[t.key()] = r.Number(t.value(), "peak_rss_mb." + t.key());
  }

  ordered_json extras = ordered_json::object();
  for (auto it = j.begin(); it != j.end(); ++it) {
    if (!IsReserved(it.key())) extras[it.key()] = it.value();
  }
  out.extras_json = extras.dump();
  return out;
}

void WriteReportJson(const std::string& path, const LandmarksReport& report) {
  std::string text;
  try {
    text = ReportToJson(report);
  } catch (const ReportError& e) {
    // Name the file that was not written.
    throw ReportError(path + ": not written: " + e.what());
  }
  try {
    util::WriteFileAtomically(path, text);
  } catch (const util::AtomicWriteError& e) {
    throw ReportError(e.what());
  }
}

LandmarksReport ReadReportJson(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ReportError(path + ": cannot open: " + std::strerror(errno));
  std::ostringstream buf;
  buf << in.rdbuf();
  if (in.bad()) throw ReportError(path + ": read failed");
  return ReportFromJson(buf.str(), path);
}

}  // namespace handrig::io
