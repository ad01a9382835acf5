// The synthetic hand's surface as a signed distance field in the canonical paper frame (right
// hand, mm): tapered elliptical capsules along the bones, a palm of blended metacarpal
// capsules with thenar, hypothenar and interdigital pads, an elliptical forearm, all joined by smooth
// minima (so the finger webs and the thumb web are real fillets), plus small skin details at
// the joints (palmar creases, dorsal knuckles, nail flats).
#pragma once

#include <array>
#include <vector>

#include <glm/glm.hpp>

#include "tools/synth/distance_field.h"
#include "tools/synth/skeleton.h"

namespace handrig::synth {

// A round cone (capsule with different end radii) with an elliptical cross-section: radius r0
// at start, r1 at start + length * axis (across, in the lateral direction), thickness = radius *
// thickness_ratio in the dorsal direction. 1-Lipschitz; its end caps reach exactly r0 / r1
// beyond the ends along the axis.
struct EllipticCapsule {
  glm::vec3 start{0.0f};                      // centre of the start cap (a joint), mm
  glm::vec3 axis{0.0f, 0.0f, 1.0f};           // unit, start -> end
  glm::vec3 lateral{1.0f, 0.0f, 0.0f};        // unit, across the bone (dorsal x axis)
  glm::vec3 dorsal_scaled{0.0f, 1.0f, 0.0f};  // dorsal / thickness_ratio
  float length = 1.0f, r0 = 1.0f, r1 = 1.0f;  // start -> end distance and the radii across at each end, mm
  float slope_b = 0.0f, slope_a = 1.0f;       // (r0 - r1) / length and sqrt(1 - b^2)
  float value_scale = 1.0f;                   // min(1, thickness_ratio): keeps the slope <= 1

  static EllipticCapsule Make(const glm::dvec3& start, const glm::dvec3& end, const glm::dvec3& dorsal, double r0,
                              double r1, double thickness_ratio);
  float Value(const glm::vec3& p) const;
};

// An ellipsoid, scaled so that its slope is at most 1 (exact zero set, distance underestimated).
struct Ellipsoid {
  glm::vec3 centre{0.0f};
  glm::vec3 axis_over_radius[3];              // unit axes divided by their radii
  float min_radius = 1.0f;

  static Ellipsoid Make(const glm::dvec3& centre, const glm::dvec3& axis0, const glm::dvec3& axis1, double r0,
                        double r1, double r2);
  float Value(const glm::vec3& p) const;
};

// A skin detail: a compact offset around a joint, zero outside its support.
struct SkinDetail {
  enum class Kind { PalmarCrease, DorsalBump, NailFlat };
  Kind kind = Kind::PalmarCrease;
  glm::vec3 centre{0.0f};                     // on the bone axis, at the detail's axial position
  glm::vec3 axis{0.0f, 0.0f, 1.0f};           // along the bone (at a joint: the bisector of its two bones)
  glm::vec3 lateral{1.0f, 0.0f, 0.0f};        // across the bone (dorsal x axis)
  glm::vec3 dorsal{0.0f, 1.0f, 0.0f};         // towards the nail side, perpendicular to axis
  float amplitude = 0.0f;                     // crease depth, bump height or nail flat depth (mm)
  float half_length = 1.0f;                   // axial half-width of the kernel (crease, bump) or nail end (mm)
  float start = 0.0f;                         // nail: axial start of the flat (mm from centre)
  float radius = 1.0f;                        // skin distance from the axis there (mm): limits the reach
  float thickness0 = 0.0f, thickness1 = 0.0f; // nail: the crown height at start / end (mm)
  float cos_lo = 0.3f, cos_hi = 0.8f;         // angular window around the palmar / dorsal direction
  float support = 1.0f;                       // radius of a sphere around centre outside which it is zero

  // The field after this detail, given the field d before it.
  float Apply(const glm::vec3& p, float d) const;
};

// Half-width across a finger (index..little) of a nominal hand, mm: level 0 MCP, 1 PIP, 2 DIP,
// 3 the fingertip cap's radius. Scale by HandSkeleton::lateral_scale.
double FingerHalfWidthMm(Finger finger, int level);

// Blend widths (mm) of the smooth minima for a hand of nominal breadth; they scale with the
// cross-sections (HandSkeleton::lateral_scale), so a narrow hand gets proportionally narrow webs.
inline constexpr float kJointBlendMm = 1.5f;   // between phalanges of one finger
inline constexpr float kThumbBlendMm = 6.0f;   // thumb phalanges into the palm
inline constexpr float kWebBlendMm = 9.0f;     // fingers into the palm: the webs

// The interdigital pads that carry the webs (index-middle, middle-ring, ring-little) distally:
// each centred `reach` of the mean proximal phalanx beyond its two MCPs. GenerateHand solves the
// reaches for a requested web margin (--web); the defaults put the margins ~0.4 along.
struct WebPads {
  std::array<double, 3> reach{0.05, 0.05, 0.05};
  // Instead: each pad spans from a little proximal of the MCPs to `reach` (GenerateHand's --web).
  bool span = false;
  double crease_fraction = 0.4;  // the palmar digital crease, this far along the proximal phalanx
  double web_blend_scale = 1.0;  // scales kWebBlendMm: a narrower fillet lets a web margin lie nearer the MCPs
};

class HandSdf final : public DistanceField {
 public:
  // forearm_mm: forearm kept below the wrist (the mesher cuts there; the field runs on past it).
  HandSdf(const HandSkeleton& skeleton, double forearm_mm, bool skin_details = true, const WebPads& pads = {});

  float Value(const glm::vec3& p) const override;
  void Values(const glm::vec3* points, size_t count, const glm::vec3& centre, float radius,
              float* out) const override;
  // The shapes are 1-Lipschitz; the details add a little slope of their own, which the mesher's
  // growth along the surface absorbs.
  float Lipschitz() const override { return 1.0f; }
  void Bounds(glm::vec3& lo, glm::vec3& hi) const override;

 private:
  // One part of a chain of smooth minima.
  struct Part {
    bool is_ellipsoid = false;
    EllipticCapsule capsule;
    Ellipsoid ellipsoid;
    float blend = 0.0f;  // smooth-min width joining it to the parts before it
    float Value(const glm::vec3& p) const { return is_ellipsoid ? ellipsoid.Value(p) : capsule.Value(p); }
  };
  // Chains: kPalm (forearm, carpus, metacarpals, hypothenar, thenar, thumb metacarpal), kThumb
  // (phalanges), then index..little (phalanges). The hand is
  //   SmoothMin(SmoothMin(palm, thumb, thumb_blend_), min(fingers), web_blend_) + details.
  static constexpr int kPalm = 0, kThumb = 1, kFirstFinger = 2, kChains = 6;
  // The parts of each chain (empty: the chain is left out) and the details that can change the
  // value within one block.
  struct Active {
    std::array<std::vector<uint8_t>, kChains> parts;
    std::vector<int> details;
  };

  float ChainValue(int chain, const std::vector<uint8_t>& parts, const glm::vec3& p) const;
  float Evaluate(const glm::vec3& p, const Active& active) const;
  Active ActiveNear(const glm::vec3& centre, float radius) const;

  std::array<std::vector<Part>, kChains> chains_;
  float thumb_blend_ = kThumbBlendMm, web_blend_ = kWebBlendMm;  // scaled to this hand
  std::vector<SkinDetail> details_;
  Active all_;  // everything: what Value() evaluates
  glm::vec3 lo_{0.0f}, hi_{0.0f};
};


}  // namespace handrig::synth
