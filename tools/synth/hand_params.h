// What the synthetic scan generator is asked for: the hand's size and pose, the mesh density,
// the scanner noise and how the result is placed in the output file.
#pragma once

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>

#include <glm/glm.hpp>

#include "core/job_check.h"
#include "core/landmarks.h"

namespace handrig::synth {

// Invalid generator parameters: the message names the parameter, its value and the valid range.
class ParamError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class Shape {
  Hand,      // one hand with ground truth
  Sphere,    // a hand-sized sphere (for bad-input tests: no hand in it)
  TwoHands,  // the hand and its mirror image side by side, not touching (bad input: two hands)
};

enum class OrientationMode {
  Paper,   // the canonical paper frame as is
  Random,  // uniform random rotation from the seed plus a random translation of up to 500 mm
  Euler,   // explicit rotation: about x, then y, then z (degrees, fixed axes)
};

struct HandParams {
  Shape shape = Shape::Hand;                  // what to generate
  Handedness hand = Handedness::Right;        // which hand (two-hands: the first of the pair)
  double length_mm = 185.0;                   // wrist joint to middle fingertip with the fingers straight, 120..260
  double breadth_mm = 0.0;                    // surface breadth across the MCP heads (index to little); 0 = 0.46 x length
  double spread_deg = 5.0;                    // index-middle abduction at the MCP, 0..20 (ring and little follow anatomical ratios)
  double flexion_deg = 10.0;                  // base flexion of MCP/PIP/DIP towards palmar, 0..25
  double noise_mm = 0.05;                     // sigma of the Gaussian scanner noise along the normal, 0..1
  size_t target_vertices = 500'000;           // vertex count the grid spacing aims at (+-15 %), 10k..5M
  double forearm_mm = 60.0;                   // forearm kept beyond the wrist joint before the cut, 0..150
  bool capped = false;                        // the cut closed by a flat cap (watertight, as scanners' fusion output) instead of open
  bool smooth = false;                        // no skin details: no creases, knuckle bulges or nails (artist-made or smoothed scans)
  double bone_variation_pct = 0.0;            // each bone's length drawn independently within +-this % of its mean, 0..20
  double web_fraction = 0.0;                  // web margins this fraction of the proximal phalanx distal of the MCPs, 0.33..0.5; 0 = the default pads (~0.4)
  bool web_fraction_or_nearest = false;       // a web_fraction this hand's pads cannot reach gives the nearest they can (else an error)
  double thumb_adduction = 0.0;               // 0 = thumb abducted (relaxed), 1 = adducted along the radial side of the palm
  bool touching = false;                      // adjacent fingers in contact at the PIPs (replaces the fingers' spread)
  size_t low_poly_vertices = 0;               // 0, or mesh this coarse (500..20000) and Loop-subdivide up to target_vertices
  OrientationMode orientation = OrientationMode::Paper;  // placement of the output
  glm::dvec3 euler_deg{0.0};                  // rotation about x, y, z (OrientationMode::Euler only)
  Units units = Units::Millimetres;           // units of the output coordinates
  uint64_t seed = 1;                          // drives the pose variation, the noise and the random orientation
  int threads = 2;                            // worker threads for meshing (the result does not depend on it)

  // Breadth actually asked for: breadth_mm, or 0.46 x length when it is 0.
  double EffectiveBreadthMm() const { return breadth_mm > 0.0 ? breadth_mm : 0.46 * length_mm; }
  // Whether the generator can make these, else why: the first parameter out of range, its value
  // and the range (the generator and the options throw ParamError with it).
  JobCheck Validate() const;
};

// Parsers for the command line spellings; they throw ParamError with the accepted values.
Shape ParseShape(std::string_view text);                      // hand | sphere | two-hands
Handedness ParseHandedness(std::string_view text);            // right | left
Units ParseUnits(std::string_view text);                      // mm | cm | m
// paper | random | RX,RY,RZ (degrees); sets params.orientation and params.euler_deg.
void ParseOrientation(std::string_view text, HandParams& params);

std::string_view ShapeName(Shape s);
std::string OrientationName(const HandParams& params);        // "paper", "random" or "rx,ry,rz"

}  // namespace handrig::synth
