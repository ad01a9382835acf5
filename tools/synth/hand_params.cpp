#include "tools/synth/hand_params.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

namespace handrig::synth {
namespace {

// Empty when value is a finite number in [lo, hi], else the reason naming it.
std::string RangeProblem(const char* name, double value, double lo, double hi, const char* unit) {
  if (std::isfinite(value) && value >= lo && value <= hi) return {};
  char buf[256];
  std::snprintf(buf, sizeof buf, "%s = %g %s is out of range: expected %g to %g %s", name, value, unit, lo, hi, unit);
  return buf;
}

}  // namespace

JobCheck HandParams::Validate() const {
  // Adult breadth/length ratios are about 0.45 +- 0.02: allow three deviations either side.
  for (std::string why : {
           RangeProblem("length", length_mm, 120.0, 260.0, "mm"),
           breadth_mm != 0.0 ? RangeProblem("breadth", breadth_mm, 0.40 * length_mm, 0.52 * length_mm,
                                            "mm (0.40-0.52 x length)")
                             : std::string(),
           RangeProblem("spread", spread_deg, 0.0, 20.0, "deg"),
           RangeProblem("flexion", flexion_deg, 0.0, 25.0, "deg"),
           RangeProblem("noise", noise_mm, 0.0, 1.0, "mm"),
           RangeProblem("forearm", forearm_mm, 0.0, 150.0, "mm"),
           RangeProblem("bone-variation", bone_variation_pct, 0.0, 20.0, "%"),
           web_fraction != 0.0 ? RangeProblem("web", web_fraction, 0.33, 0.5, "of the proximal phalanx") : std::string(),
           RangeProblem("thumb-adduction", thumb_adduction, 0.0, 1.0, "(0 abducted, 1 adducted)"),
       }) {
    if (!why.empty()) return {why};
  }
  if (low_poly_vertices != 0 && (low_poly_vertices < 500 || low_poly_vertices > 20'000 ||
                                 low_poly_vertices > target_vertices)) {
    return {"low-poly = " + std::to_string(low_poly_vertices) +
            " is out of range: expected 0 (off) or 500 to 20000, at most --vertices"};
  }
  if (target_vertices < 10'000 || target_vertices > 5'000'000) {
    return {"vertices = " + std::to_string(target_vertices) + " is out of range: expected 10000 to 5000000"};
  }
  if (orientation == OrientationMode::Euler) {
    for (int i = 0; i < 3; ++i) {
      if (!std::isfinite(euler_deg[i])) return {"orientation: Euler angles must be finite numbers"};
    }
  }
  if (threads < 1 || threads > 256) {
    return {"threads = " + std::to_string(threads) + " is out of range: expected 1 to 256"};
  }
  return {};
}

Shape ParseShape(std::string_view text) {
  if (text == "hand") return Shape::Hand;
  if (text == "sphere") return Shape::Sphere;
  if (text == "two-hands") return Shape::TwoHands;
  throw ParamError("shape '" + std::string(text) + "' is unknown: expected hand, sphere or two-hands");
}

Handedness ParseHandedness(std::string_view text) {
  if (text == "right") return Handedness::Right;
  if (text == "left") return Handedness::Left;
  throw ParamError("hand '" + std::string(text) + "' is unknown: expected right or left");
}

Units ParseUnits(std::string_view text) {
  if (text == "mm") return Units::Millimetres;
  if (text == "cm") return Units::Centimetres;
  if (text == "m") return Units::Metres;
  throw ParamError("units '" + std::string(text) + "' are unknown: expected mm, cm or m");
}

void ParseOrientation(std::string_view text, HandParams& params) {
  if (text == "paper") {
    params.orientation = OrientationMode::Paper;
    return;
  }
  if (text == "random") {
    params.orientation = OrientationMode::Random;
    return;
  }
  std::vector<double> values;
  size_t start = 0;
  while (start <= text.size()) {
    const size_t comma = text.find(',', start);
    const std::string_view part = text.substr(start, comma == std::string_view::npos ? text.npos : comma - start);
    double v = 0.0;
    const auto [end, ec] = std::from_chars(part.data(), part.data() + part.size(), v);
    if (part.empty() || ec != std::errc() || end != part.data() + part.size() || !std::isfinite(v)) {
      throw ParamError("orientation '" + std::string(text) +
                       "' is not understood: expected paper, random or three angles in degrees RX,RY,RZ");
    }
    values.push_back(v);
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  if (values.size() != 3) {
    throw ParamError("orientation '" + std::string(text) + "' has " + std::to_string(values.size()) +
                     " angles: expected three, RX,RY,RZ in degrees");
  }
  params.orientation = OrientationMode::Euler;
  params.euler_deg = {values[0], values[1], values[2]};
}

std::string_view ShapeName(Shape s) {
  return s == Shape::Hand ? "hand" : s == Shape::Sphere ? "sphere" : "two-hands";
}

std::string OrientationName(const HandParams& params) {
  if (params.orientation == OrientationMode::Paper) return "paper";
  if (params.orientation == OrientationMode::Random) return "random";
  char buf[96];
  std::snprintf(buf, sizeof buf, "%g,%g,%g", params.euler_deg.x, params.euler_deg.y, params.euler_deg.z);
  return buf;
}

}  // namespace handrig::synth
