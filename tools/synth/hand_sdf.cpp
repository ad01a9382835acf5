#include "tools/synth/hand_sdf.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace handrig::synth {
namespace {

using glm::dvec3;
using glm::vec3;

// A value no part can reach: smooth minima with it return the other operand exactly.
constexpr float kFar = 1e30f;

float Smoothstep(float e0, float e1, float x) {
  const float t = std::clamp((x - e0) / (e1 - e0), 0.0f, 1.0f);
  return t * t * (3.0f - 2.0f * t);
}

dvec3 Orthonormal(const dvec3& v, const dvec3& axis) { return glm::normalize(v - glm::dot(v, axis) * axis); }

// Half-widths across the finger (mm, 185 mm hand) at the MCP, PIP, DIP and the fingertip's cap
// radius; the thickness (dorsal-palmar) is kFingerThickness of the width. A proximal phalanx is
// 19-20 mm across and about 16.5 mm thick, tapering to a fingertip 11-13 mm across.
constexpr float kFingerRadii[4][4] = {
    {9.6f, 8.8f, 7.6f, 6.3f},  // index
    {9.9f, 9.1f, 7.9f, 6.6f},  // middle
    {9.3f, 8.5f, 7.4f, 6.3f},  // ring
    {8.2f, 7.5f, 6.6f, 5.6f},  // little
};
constexpr float kFingerThickness = 0.84f;
// Thumb: CMC (inside the thenar), MCP, IP, cap; thicker than the fingers.
constexpr float kThumbRadii[4] = {11.5f, 11.0f, 10.0f, 8.3f};
constexpr float kThumbThickness = 0.86f;
// Metacarpal capsules (the palm): thickness over width.
constexpr double kMetacarpalThickness = 1.3;
// Interdigital pads (their reach beyond the MCPs: WebPads): this far palmar; radii along the
// finger, across (half the MCP spacing) and thick; blend into the palm.
constexpr double kPadDepth = 4.0, kPadAxial = 11.0, kPadThickness = 7.0;
constexpr float kPadBlend = 6.0f;

}  // namespace

double FingerHalfWidthMm(Finger finger, int level) {
  return kFingerRadii[static_cast<int>(finger) - 1][std::clamp(level, 0, 3)];
}

EllipticCapsule EllipticCapsule::Make(const dvec3& start, const dvec3& end, const dvec3& dorsal, double r0,
                                      double r1, double thickness_ratio) {
  EllipticCapsule c;
  const dvec3 axis = glm::normalize(end - start);
  const dvec3 d = Orthonormal(dorsal, axis);
  c.start = vec3(start);
  c.axis = vec3(axis);
  c.lateral = vec3(glm::cross(d, axis));
  c.dorsal_scaled = vec3(d / thickness_ratio);
  c.length = static_cast<float>(glm::length(end - start));
  c.r0 = static_cast<float>(r0);
  c.r1 = static_cast<float>(r1);
  c.slope_b = static_cast<float>((r0 - r1) / glm::length(end - start));
  c.slope_a = std::sqrt(std::max(0.0f, 1.0f - c.slope_b * c.slope_b));
  c.value_scale = static_cast<float>(std::min(1.0, thickness_ratio));
  return c;
}

// Quilez's exact "uneven capsule" in the (radial, axial) half-plane, with the dorsal coordinate
// stretched to make the cross-section elliptical.
float EllipticCapsule::Value(const vec3& p) const {
  const vec3 q = p - start;
  const float u = glm::dot(q, axis);
  const float v = glm::dot(q, lateral);
  const float w = glm::dot(q, dorsal_scaled);
  const float r = std::sqrt(v * v + w * w);
  const float k = slope_a * u - slope_b * r;
  float d;
  if (k < 0.0f) {
    d = std::sqrt(r * r + u * u) - r0;
  } else if (k > slope_a * length) {
    const float du = u - length;
    d = std::sqrt(r * r + du * du) - r1;
  } else {
    d = slope_a * r + slope_b * u - r0;
  }
  return d * value_scale;
}

Ellipsoid Ellipsoid::Make(const dvec3& centre, const dvec3& axis0, const dvec3& axis1, double r0, double r1,
                          double r2) {
  Ellipsoid e;
  const dvec3 e0 = glm::normalize(axis0);
  const dvec3 e1 = Orthonormal(axis1, e0);
  const dvec3 e2 = glm::cross(e0, e1);
  e.centre = vec3(centre);
  e.axis_over_radius[0] = vec3(e0 / r0);
  e.axis_over_radius[1] = vec3(e1 / r1);
  e.axis_over_radius[2] = vec3(e2 / r2);
  e.min_radius = static_cast<float>(std::min({r0, r1, r2}));
  return e;
}

float Ellipsoid::Value(const vec3& p) const {
  const vec3 q = p - centre;
  const vec3 s = {glm::dot(q, axis_over_radius[0]), glm::dot(q, axis_over_radius[1]),
                  glm::dot(q, axis_over_radius[2])};
  return (glm::length(s) - 1.0f) * min_radius;
}

float SkinDetail::Apply(const vec3& p, float d) const {
  const vec3 q = p - centre;
  const float u = glm::dot(q, axis);
  if (kind == Kind::NailFlat) {
    if (u <= start || u >= half_length) return d;
  } else if (std::fabs(u) >= half_length) {
    return d;
  }
  const float v = glm::dot(q, lateral);
  const float w = glm::dot(q, dorsal);
  const float rr = std::sqrt(v * v + w * w);
  if (rr >= radius + 5.0f) return d;
  // Fades out beyond the skin so that the detail never reaches another part of the hand.
  const float radial = 1.0f - Smoothstep(radius + 1.5f, radius + 5.0f, rr);
  if (kind == Kind::NailFlat) {
    const float span = half_length - start;
    const float ramp = 0.3f * span;
    const float along = Smoothstep(start, start + ramp, u) * (1.0f - Smoothstep(half_length - ramp, half_length, u));
    const float crown = thickness0 + (thickness1 - thickness0) * (u - start) / span;
    const float plane = w - (crown - amplitude);
    return d + along * radial * (std::fmax(d, plane) - d);
  }
  const float cos_angle = (kind == Kind::PalmarCrease ? -w : w) / std::fmax(rr, 1e-6f);
  const float around = Smoothstep(cos_lo, cos_hi, cos_angle);
  const float x = u / half_length;
  const float along = (1.0f - x * x) * (1.0f - x * x);
  const float offset = amplitude * along * around * radial;
  return kind == Kind::PalmarCrease ? d + offset : d - offset;
}

HandSdf::HandSdf(const HandSkeleton& sk, double forearm_mm, bool skin_details, const WebPads& pads) {
  const double s = sk.length_scale, w = sk.lateral_scale;
  const auto& J = sk.joints;
  const dvec3 up = {0.0, 1.0, 0.0};
  thumb_blend_ = kThumbBlendMm * static_cast<float>(w);
  web_blend_ = kWebBlendMm * static_cast<float>(w * pads.web_blend_scale);

  // Palm and forearm, in blending order.
  auto add_capsule = [&](int chain, const EllipticCapsule& c, float blend) {
    Part part;
    part.capsule = c;
    part.blend = blend * static_cast<float>(w);
    chains_[chain].push_back(part);
  };
  auto add_ellipsoid = [&](const Ellipsoid& e, float blend) {
    Part part;
    part.is_ellipsoid = true;
    part.ellipsoid = e;
    part.blend = blend * static_cast<float>(w);
    chains_[kPalm].push_back(part);
  };
  // Forearm: ~56 x 38 mm at the wrist, widening proximally; it runs 25 mm past the cut so the
  // cut crosses a plain tube. Its rounded distal end shapes the wrist.
  add_capsule(kPalm, EllipticCapsule::Make({0.0, 0.0, -forearm_mm - 25.0}, {0.0, 0.0, -3.0}, up, 31.0 * w, 28.0 * w, 0.68),
              0.0f);
  // Carpus between the wrist and the metacarpal bases.
  add_capsule(kPalm, EllipticCapsule::Make({0.0, 0.0, 2.0 * s}, {-3.0 * w, 0.0, 20.0 * s}, up, 25.0 * w, 27.0 * w, 0.62),
              12.0f);
  // One fat capsule per metacarpal, a little palmar of the bone (the palmar pads are thicker than
  // the dorsal skin); blended they make a rounded slab ~85 mm broad at the MCPs, ~60 at the wrist,
  // 25-30 mm thick. Each ends a little past its MCP so its cap covers the metacarpal head.
  const dvec3 palmar_offset = {0.0, -1.5 * w, 0.0};
  for (int f = 1; f < kFingerCount; ++f) {
    const int first = FingerFirstJoint(static_cast<Finger>(f));
    const dvec3 a = sk.bone_axis[first];
    add_capsule(kPalm, EllipticCapsule::Make(J[first] + palmar_offset, J[first + 1] + palmar_offset + 3.0 * s * a,
                                      sk.bone_dorsal[first], 9.5 * w, 10.5 * w, kMetacarpalThickness),
                10.0f);
  }
  // Interdigital pads: the palmar fat pads between the finger bases, which carry the palmar
  // side of the palm distally so the webs' palmar margin lies ~40 % along the proximal phalanx.
  for (int f = 1; f + 1 < kFingerCount; ++f) {
    const int ma = FingerFirstJoint(static_cast<Finger>(f)) + 1, mb = FingerFirstJoint(static_cast<Finger>(f + 1)) + 1;
    dvec3 axis = glm::normalize(sk.bone_axis[ma] + sk.bone_axis[mb]);
    // A spanning pad stays in the palm plane, where the web is measured: following flexed
    // fingers palmar its far end would leave that plane and stop carrying the web.
    if (pads.span) axis = glm::normalize(dvec3(axis.x, 0.0, axis.z));
    const double reach = 0.5 * (sk.bone_length[ma] + sk.bone_length[mb]) * pads.reach[f - 1];
    const double start = -0.5 * kPadAxial * s;  // spanning pads: from here to the reach
    const double centre_u = pads.span ? 0.5 * (start + reach) : reach;
    const double axial = pads.span ? std::max(0.5 * (reach - start), 0.25 * kPadAxial * s) : kPadAxial * s;
    const dvec3 centre = 0.5 * (J[ma] + J[mb]) + centre_u * axis + dvec3(0.0, -kPadDepth * w, 0.0);
    add_ellipsoid(Ellipsoid::Make(centre, axis, glm::normalize(J[ma] - J[mb]), axial,
                                  0.5 * glm::distance(J[ma], J[mb]), kPadThickness * w),
                  kPadBlend);
  }
  // Hypothenar: the muscle mass along the ulnar palmar edge.
  {
    const int little = FingerFirstJoint(Finger::Little);
    add_ellipsoid(Ellipsoid::Make({-30.0 * w, -5.0 * w, 40.0 * s}, sk.bone_axis[little], {1.0, 0.0, 0.0}, 28.0 * s,
                                  10.0 * w, 10.0 * w),
                  8.0f);
  }
  // Thenar: the mass on the palmar-ulnar side of the thumb metacarpal, towards the palm centre.
  const int thumb = FingerFirstJoint(Finger::Thumb);
  {
    const dvec3 axis = sk.bone_axis[thumb];
    const dvec3 mid = 0.5 * (J[thumb] + J[thumb + 1]);
    const dvec3 palm_centre = {-5.0 * w, -8.0 * w, 45.0 * s};
    const dvec3 towards_palm = Orthonormal(palm_centre - mid, axis);
    add_ellipsoid(Ellipsoid::Make(mid + 7.0 * w * towards_palm, axis, towards_palm, 24.0 * s, 14.0 * w, 11.0 * w),
                  9.0f);
  }
  add_capsule(kPalm, EllipticCapsule::Make(J[thumb], J[thumb + 1], sk.bone_dorsal[thumb], kThumbRadii[0] * w,
                                    kThumbRadii[1] * w, kThumbThickness),
              7.0f);

  // Thumb phalanges: the tip cap ends exactly at the tip joint.
  {
    const dvec3 cap_end = J[thumb + 3] - kThumbRadii[3] * w * sk.bone_axis[thumb + 2];
    add_capsule(kThumb, EllipticCapsule::Make(J[thumb + 1], J[thumb + 2], sk.bone_dorsal[thumb + 1],
                                              kThumbRadii[1] * w, kThumbRadii[2] * w, kThumbThickness),
                0.0f);
    add_capsule(kThumb, EllipticCapsule::Make(J[thumb + 2], cap_end, sk.bone_dorsal[thumb + 2], kThumbRadii[2] * w,
                                              kThumbRadii[3] * w, kThumbThickness),
                kJointBlendMm);
  }
  // Fingers: equal radii where two phalanges meet, so a straight joint is smooth and the creases
  // alone make the palmar dips.
  for (int f = 1; f < kFingerCount; ++f) {
    const int first = FingerFirstJoint(static_cast<Finger>(f));
    const float* r = kFingerRadii[f - 1];
    for (int b = 0; b < 3; ++b) {
      const int j = first + 1 + b;
      const dvec3 end = b < 2 ? J[j + 1] : J[j + 1] - r[3] * w * sk.bone_axis[j];
      add_capsule(kFirstFinger + f - 1,
                  EllipticCapsule::Make(J[j], end, sk.bone_dorsal[j], r[b] * w, r[b + 1] * w, kFingerThickness),
                  b == 0 ? 0.0f : kJointBlendMm);
    }
  }

  if (skin_details) {
    using Kind = SkinDetail::Kind;
    auto make = [&](Kind kind, const dvec3& centre, const dvec3& axis, const dvec3& dorsal, double amplitude,
                    double half_length, double radius, float cos_lo, float cos_hi) {
      SkinDetail d;
      const dvec3 a = glm::normalize(axis);
      const dvec3 dd = Orthonormal(dorsal, a);
      d.kind = kind;
      d.centre = vec3(centre);
      d.axis = vec3(a);
      d.dorsal = vec3(dd);
      d.lateral = vec3(glm::cross(dd, a));
      d.amplitude = static_cast<float>(amplitude);
      d.half_length = static_cast<float>(half_length);
      d.radius = static_cast<float>(radius);
      d.cos_lo = cos_lo;
      d.cos_hi = cos_hi;
      d.support = static_cast<float>(std::sqrt(half_length * half_length + (radius + 5.0) * (radius + 5.0)));
      details_.push_back(d);
    };
    // At a joint: the plane through it halfway between its two bones.
    auto joint_axis = [&](int j) { return glm::normalize(sk.bone_axis[j - 1] + sk.bone_axis[j]); };
    auto joint_dorsal = [&](int j) { return glm::normalize(sk.bone_dorsal[j - 1] + sk.bone_dorsal[j]); };
    auto nail = [&](int dip, double r_dip, double r_cap, double ratio) {
      // A slight flat on the dorsal distal phalanx, ending well before the fingertip's extreme.
      const double len = glm::distance(J[dip], J[dip + 1]);
      const double cap_len = len - r_cap;
      auto crown = [&](double u) { return (r_dip + (r_cap - r_dip) * std::clamp(u / cap_len, 0.0, 1.0)) * ratio; };
      SkinDetail d;
      const dvec3 a = sk.bone_axis[dip];
      const dvec3 dd = sk.bone_dorsal[dip];
      d.kind = Kind::NailFlat;
      d.centre = vec3(J[dip]);
      d.axis = vec3(a);
      d.dorsal = vec3(dd);
      d.lateral = vec3(glm::cross(dd, a));
      d.amplitude = static_cast<float>(0.5 * s);
      d.start = static_cast<float>(0.3 * len);
      d.half_length = static_cast<float>(0.8 * len);
      d.thickness0 = static_cast<float>(crown(0.3 * len));
      d.thickness1 = static_cast<float>(crown(0.8 * len));
      d.radius = static_cast<float>(r_dip * ratio);
      d.support = static_cast<float>(std::sqrt(0.8 * len * 0.8 * len + (r_dip + 5.0) * (r_dip + 5.0)));
      details_.push_back(d);
    };
    for (int f = 1; f < kFingerCount; ++f) {
      const int first = FingerFirstJoint(static_cast<Finger>(f));
      const int mcp = first + 1, pip = first + 2, dip = first + 3;
      const float* r = kFingerRadii[f - 1];
      const double t = kFingerThickness * w;
      // Palmar flexion creases exactly at the PIP and DIP, and the palmar digital crease at the
      // finger base (the web level, ~40 % of the proximal phalanx).
      make(Kind::PalmarCrease, J[pip], joint_axis(pip), joint_dorsal(pip), 0.8, 2.5 * s, r[1] * t, 0.35f, 0.8f);
      make(Kind::PalmarCrease, J[dip], joint_axis(dip), joint_dorsal(dip), 0.7, 2.2 * s, r[2] * t, 0.35f, 0.8f);
      const double base = pads.crease_fraction * sk.bone_length[mcp];
      const double r_base = (r[0] + (r[1] - r[0]) * pads.crease_fraction) * t;
      make(Kind::PalmarCrease, J[mcp] + base * sk.bone_axis[mcp], sk.bone_axis[mcp], sk.bone_dorsal[mcp], 0.6,
           2.5 * s, r_base, 0.35f, 0.8f);
      // Dorsal knuckles: small over the PIP and DIP, the metacarpal head over the MCP.
      make(Kind::DorsalBump, J[pip], joint_axis(pip), joint_dorsal(pip), 0.8, 5.0 * s, r[1] * t, 0.4f, 0.9f);
      make(Kind::DorsalBump, J[dip], joint_axis(dip), joint_dorsal(dip), 0.6, 4.0 * s, r[2] * t, 0.4f, 0.9f);
      make(Kind::DorsalBump, J[mcp], sk.bone_axis[first], sk.bone_dorsal[first], 2.0, 9.0 * s, 10.6 * w, 0.5f,
           0.9f);
      nail(dip, r[2] * w, r[3] * w, kFingerThickness);
    }
    {
      const int mcp = thumb + 1, ip = thumb + 2;
      const double t = kThumbThickness * w;
      make(Kind::PalmarCrease, J[ip], joint_axis(ip), joint_dorsal(ip), 0.8, 2.5 * s, kThumbRadii[2] * t, 0.35f,
           0.8f);
      make(Kind::PalmarCrease, J[mcp], joint_axis(mcp), joint_dorsal(mcp), 0.6, 2.5 * s, kThumbRadii[1] * t, 0.35f,
           0.8f);
      make(Kind::DorsalBump, J[ip], joint_axis(ip), joint_dorsal(ip), 0.6, 4.5 * s, kThumbRadii[2] * t, 0.4f, 0.9f);
      make(Kind::DorsalBump, J[mcp], joint_axis(mcp), joint_dorsal(mcp), 1.2, 7.0 * s, kThumbRadii[1] * t, 0.4f,
           0.9f);
      nail(ip, kThumbRadii[2] * w, kThumbRadii[3] * w, kThumbThickness);
    }
  }

  for (int c = 0; c < kChains; ++c) {
    for (size_t i = 0; i < chains_[c].size(); ++i) all_.parts[c].push_back(static_cast<uint8_t>(i));
  }
  for (size_t i = 0; i < details_.size(); ++i) all_.details.push_back(static_cast<int>(i));

  // Bounds: every part's ends padded by its largest radius, plus the details' reach.
  lo_ = vec3(std::numeric_limits<float>::max());
  hi_ = vec3(-std::numeric_limits<float>::max());
  auto grow_capsule = [&](const EllipticCapsule& c) {
    const float reach = std::max(c.r0, c.r1) * std::max(1.0f, 1.0f / glm::length(c.dorsal_scaled));
    for (const vec3& e : {c.start, c.start + c.length * c.axis}) {
      lo_ = glm::min(lo_, e - vec3(reach));
      hi_ = glm::max(hi_, e + vec3(reach));
    }
  };
  for (const auto& chain : chains_) {
    for (const Part& part : chain) {
      if (part.is_ellipsoid) {
        float reach = 0.0f;
        for (const vec3& a : part.ellipsoid.axis_over_radius) reach = std::max(reach, 1.0f / glm::length(a));
        lo_ = glm::min(lo_, part.ellipsoid.centre - vec3(reach));
        hi_ = glm::max(hi_, part.ellipsoid.centre + vec3(reach));
      } else {
        grow_capsule(part.capsule);
      }
    }
  }
  lo_ -= vec3(3.0f);
  hi_ += vec3(3.0f);
}

float HandSdf::ChainValue(int chain, const std::vector<uint8_t>& parts, const vec3& p) const {
  const std::vector<Part>& c = chains_[chain];
  float acc = c[parts[0]].Value(p);
  for (size_t i = 1; i < parts.size(); ++i) acc = SmoothMin(acc, c[parts[i]].Value(p), c[parts[i]].blend);
  return acc;
}

float HandSdf::Evaluate(const vec3& p, const Active& active) const {
  const float palm = active.parts[kPalm].empty() ? kFar : ChainValue(kPalm, active.parts[kPalm], p);
  const float thumb = active.parts[kThumb].empty() ? kFar : ChainValue(kThumb, active.parts[kThumb], p);
  float fingers = kFar;
  for (int c = kFirstFinger; c < kChains; ++c) {
    if (!active.parts[c].empty()) fingers = std::fmin(fingers, ChainValue(c, active.parts[c], p));
  }
  float d = SmoothMin(SmoothMin(palm, thumb, thumb_blend_), fingers, web_blend_);
  for (int i : active.details) d = details_[i].Apply(p, d);
  return d;
}

float HandSdf::Value(const vec3& p) const { return Evaluate(p, all_); }

// What can matter within radius of centre. Every part is 1-Lipschitz, so over the block a part's
// (or a chain's) value lies within radius of its value at the centre. Something is left out only
// where the operation joining it provably returns the other operand exactly: a smooth minimum
// SmoothMin(a, b, k) is exactly b wherever a >= b + k, and min(a, b) is b wherever a >= b. The
// sampled values are therefore bit for bit those of Value(), whatever block they belong to.
HandSdf::Active HandSdf::ActiveNear(const vec3& centre, float radius) const {
  auto margin = [&](float v) { return radius + 2e-3f + 1e-5f * std::fabs(v); };
  auto lower = [&](float v) { return v - margin(v); };
  auto upper = [&](float v) { return v + margin(v); };
  Active a;
  std::array<float, kChains> value{};
  for (int c = 0; c < kChains; ++c) value[c] = ChainValue(c, all_.parts[c], centre);
  std::array<bool, kChains> on{};
  // Fingers: an exact minimum, so only those that can be the nearest matter.
  float fingers_upper = kFar, fingers_lower = kFar;
  for (int c = kFirstFinger; c < kChains; ++c) {
    fingers_upper = std::fmin(fingers_upper, upper(value[c]));
    fingers_lower = std::fmin(fingers_lower, lower(value[c]));
  }
  for (int c = kFirstFinger; c < kChains; ++c) on[c] = lower(value[c]) < fingers_upper;
  on[kThumb] = lower(value[kThumb]) < upper(value[kPalm]) + thumb_blend_;
  on[kPalm] = lower(value[kPalm]) < upper(value[kThumb]) + thumb_blend_;
  const float palm_thumb_upper = std::fmin(upper(value[kPalm]), upper(value[kThumb]));
  const float palm_thumb_lower = std::fmin(lower(value[kPalm]), lower(value[kThumb])) - 0.25f * thumb_blend_;
  if (fingers_lower >= palm_thumb_upper + web_blend_) {
    for (int c = kFirstFinger; c < kChains; ++c) on[c] = false;
  }
  if (palm_thumb_lower >= fingers_upper + web_blend_) on[kPalm] = on[kThumb] = false;

  // Within a chain acc_i = SmoothMin(acc_{i-1}, part_i): part i is skipped where it stays k above
  // everything before it (acc_{i-1} <= min of those parts), and everything before it is dropped
  // where it stays k above part i (acc_{i-1} >= min of those parts - sum of k / 4).
  for (int c = 0; c < kChains; ++c) {
    if (!on[c]) continue;
    const std::vector<Part>& chain = chains_[c];
    std::vector<uint8_t>& parts = a.parts[c];
    float acc_lower = 0.0f, acc_upper = 0.0f;
    for (size_t i = 0; i < chain.size(); ++i) {
      const float v = chain[i].Value(centre);
      if (parts.empty()) {
        parts.push_back(static_cast<uint8_t>(i));
        acc_lower = lower(v);
        acc_upper = upper(v);
      } else if (lower(v) >= acc_upper + chain[i].blend) {
        continue;
      } else if (acc_lower >= upper(v) + chain[i].blend) {
        parts.assign(1, static_cast<uint8_t>(i));
        acc_lower = lower(v);
        acc_upper = upper(v);
      } else {
        parts.push_back(static_cast<uint8_t>(i));
        acc_lower = std::fmin(acc_lower, lower(v)) - 0.25f * chain[i].blend;
        acc_upper = std::fmin(acc_upper, upper(v));
      }
    }
  }
  for (size_t i = 0; i < details_.size(); ++i) {
    if (glm::distance(details_[i].centre, centre) < details_[i].support + radius) a.details.push_back(static_cast<int>(i));
  }
  return a;
}

void HandSdf::Values(const vec3* points, size_t count, const vec3& centre, float radius, float* out) const {
  const Active active = ActiveNear(centre, radius);
  for (size_t i = 0; i < count; ++i) out[i] = Evaluate(points[i], active);
}

void HandSdf::Bounds(vec3& lo, vec3& hi) const {
  lo = lo_;
  hi = hi_;
}

}  // namespace handrig::synth
