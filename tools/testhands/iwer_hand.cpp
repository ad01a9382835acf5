#include "tools/testhands/iwer_hand.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <stdexcept>

#include <glm/gtc/matrix_transform.hpp>
#include <nlohmann/json.hpp>

#include "tools/synth/random.h"
#include "tools/synth/scan_noise.h"
#include "tools/synth/sparse_marching_cubes.h"
#include "tools/testhands/mesh_edit.h"
#include "core/parallel_for.h"

namespace handrig::testhands {
namespace {

using glm::dvec3;
using glm::vec3;

// Round cone (Quilez): spheres of radius ra at a and rb at b and the cone tangent to both.
struct RoundCone {
  vec3 a, b;
  float ra, rb;
  float Value(const vec3& p) const {
    const vec3 ba = b - a;
    const float l2 = glm::dot(ba, ba), rr = ra - rb, a2 = l2 - rr * rr;
    if (a2 <= 1e-6f * l2 || l2 < 1e-12f) return std::min(glm::length(p - a) - ra, glm::length(p - b) - rb);
    const float il2 = 1.0f / l2;
    const vec3 pa = p - a;
    const float y = glm::dot(pa, ba), z = y - l2;
    const vec3 xv = pa * l2 - ba * y;
    const float x2 = glm::dot(xv, xv), y2 = y * y * l2, z2 = z * z * l2;
    const float k = (rr > 0 ? 1.0f : rr < 0 ? -1.0f : 0.0f) * rr * rr * x2;
    if ((z > 0 ? 1.0f : -1.0f) * a2 * z2 > k) return std::sqrt(x2 + z2) * il2 - rb;
    if ((y > 0 ? 1.0f : -1.0f) * a2 * y2 < k) return std::sqrt(x2 + y2) * il2 - ra;
    return (std::sqrt(x2 * a2 * il2) + y * rr) * il2 - ra;
  }
};

// A triangle thickened by a radius interpolated over it (a slab with rounded edges).
struct RoundTriangle {
  vec3 a, b, c;
  float ra, rb, rc;
  float Value(const vec3& p) const {
    // Closest point (Ericson, Real-Time Collision Detection 5.1.5) with its barycentrics.
    const vec3 ab = b - a, ac = c - a, ap = p - a;
    const float d1 = glm::dot(ab, ap), d2 = glm::dot(ac, ap);
    float u, v, w;  // weights of a, b, c
    if (d1 <= 0 && d2 <= 0) {
      u = 1, v = 0, w = 0;
    } else {
      const vec3 bp = p - b;
      const float d3 = glm::dot(ab, bp), d4 = glm::dot(ac, bp);
      const vec3 cp = p - c;
      const float d5 = glm::dot(ab, cp), d6 = glm::dot(ac, cp);
      const float vc = d1 * d4 - d3 * d2, vb = d5 * d2 - d1 * d6, va = d3 * d6 - d5 * d4;
      if (d3 >= 0 && d4 <= d3) {
        u = 0, v = 1, w = 0;
      } else if (d6 >= 0 && d5 <= d6) {
        u = 0, v = 0, w = 1;
      } else if (vc <= 0 && d1 >= 0 && d3 <= 0) {
        v = d1 / (d1 - d3), u = 1 - v, w = 0;
      } else if (vb <= 0 && d2 >= 0 && d6 <= 0) {
        w = d2 / (d2 - d6), u = 1 - w, v = 0;
      } else if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
        w = (d4 - d3) / ((d4 - d3) + (d5 - d6)), v = 1 - w, u = 0;
      } else {
        const float denom = 1.0f / (va + vb + vc);
        v = vb * denom, w = vc * denom, u = 1 - v - w;
      }
    }
    const vec3 q = u * a + v * b + w * c;
    return glm::length(p - q) - (u * ra + v * rb + w * rc);
  }
};

constexpr float kFingerBlendMm = 1.5f;  // between a finger's phalanges
constexpr float kPalmBlendMm = 4.0f;    // carpus, slab and webs
constexpr float kHandBlendMm = 5.0f;    // fingers and thumb into the palm

class IwerHandField final : public synth::DistanceField {
 public:
  std::vector<std::vector<RoundCone>> fingers;  // per finger, its phalanges
  std::vector<RoundCone> palm_cones;
  std::vector<RoundTriangle> palm_sheets;
  std::optional<float> cap_z;                   // closed: the half-space z >= cap_z
  vec3 lo{0.0f}, hi{0.0f};

  float Value(const vec3& p) const override {
    float palm = 1e9f;
    for (const RoundCone& c : palm_cones) palm = synth::SmoothMin(palm, c.Value(p), kPalmBlendMm);
    for (const RoundTriangle& t : palm_sheets) palm = synth::SmoothMin(palm, t.Value(p), kPalmBlendMm);
    float d = palm;
    for (const auto& f : fingers) {
      float fd = 1e9f;
      for (const RoundCone& c : f) fd = synth::SmoothMin(fd, c.Value(p), kFingerBlendMm);
      d = synth::SmoothMin(d, fd, kHandBlendMm);
    }
    if (cap_z) d = std::max(d, *cap_z - p.z);
    return d;
  }
  // Interpolated radii tilt the slabs' slope a little above 1.
  float Lipschitz() const override { return 1.5f; }
  void Bounds(vec3& l, vec3& h) const override {
    l = lo;
    h = hi;
  }
};

double ChooseSpacing(const synth::DistanceField& field, std::optional<double> cut_z, size_t target, int threads) {
  double h = 1.0;
  double n = static_cast<double>(synth::CountSurfaceVertices(field, synth::MakeGrid(field, h, cut_z), threads));
  const double pilot = std::clamp(static_cast<double>(target) / 4.0, 5'000.0, 100'000.0);
  h *= std::sqrt(n / pilot);
  n = static_cast<double>(synth::CountSurfaceVertices(field, synth::MakeGrid(field, h, cut_z), threads));
  return h * std::sqrt(n / static_cast<double>(target));
}

const IwerPose& PoseNamed(const std::vector<IwerPose>& poses, const std::string& name) {
  for (const IwerPose& p : poses) {
    if (p.name == name) return p;
  }
  throw std::runtime_error("iwer hand: no pose named '" + name + "'");
}

}  // namespace

std::vector<IwerPose> LoadIwerPoses(const std::string& json_path) {
  std::ifstream in(json_path);
  if (!in) throw std::runtime_error("iwer poses: cannot open " + json_path + " (run tools/testhands/iwer/export_poses.mjs)");
  std::vector<IwerPose> out;
  try {
    const nlohmann::json j = nlohmann::json::parse(in);
    if (j.at("units") != "mm" || j.at("handedness") != "left") throw std::runtime_error("expected left hands in mm");
    for (const auto& [name, joints] : j.at("poses").items()) {
      IwerPose p;
      p.name = name;
      if (joints.size() != kJointCount) throw std::runtime_error("pose " + name + " does not have 25 joints");
      for (int k = 0; k < kJointCount; ++k) {
        if (joints[k].at("joint") != kJointNames[k]) throw std::runtime_error("pose " + name + ": joint " + std::to_string(k) + " is not " + std::string(kJointNames[k]));
        const auto& pos = joints[k].at("position_mm");
        p.position_mm[k] = dvec3(pos.at(0).get<double>(), pos.at(1).get<double>(), pos.at(2).get<double>());
        p.radius_mm[k] = joints[k].at("radius_mm").get<double>();
      }
      out.push_back(std::move(p));
    }
  } catch (const std::exception& e) {
    throw std::runtime_error("iwer poses: " + json_path + ": " + e.what());
  }
  return out;
}

TestHand IwerHand(const std::vector<IwerPose>& poses, const IwerHandOptions& o) {
  const IwerPose& base = PoseNamed(poses, o.pose);
  const IwerPose& pinch = PoseNamed(poses, "pinch");
  std::array<dvec3, kJointCount> j;
  std::array<double, kJointCount> r;
  for (int k = 0; k < kJointCount; ++k) {
    j[k] = glm::mix(base.position_mm[k], pinch.position_mm[k], o.pinch);
    r[k] = o.scale * glm::mix(base.radius_mm[k], pinch.radius_mm[k], o.pinch);
    if (o.hand == Handedness::Right) j[k].x = -j[k].x;
  }
  // The paper frame: wrist joint at the origin, z to the middle MCP, x across (thumb side on a
  // right hand), y dorsal.
  const dvec3 z = glm::normalize(j[11] - j[0]);
  dvec3 x = j[6] - j[21];
  x = glm::normalize(x - glm::dot(x, z) * z);
  if (o.hand == Handedness::Left) x = -x;
  const dvec3 y = glm::cross(z, x);
  glm::dmat4 to_local(1.0);
  for (int c = 0; c < 3; ++c) to_local[c] = glm::dvec4(x[c], y[c], z[c], 0.0);
  to_local = glm::scale(glm::dmat4(1.0), dvec3(o.scale)) * to_local * glm::translate(glm::dmat4(1.0), -j[0]);
  for (dvec3& p : j) p = dvec3(to_local * glm::dvec4(p, 1.0));

  IwerHandField field;
  auto V = [](const dvec3& p) { return vec3(p); };
  auto cone = [&](int a, int b, const dvec3* b_at = nullptr) {
    return RoundCone{V(j[a]), V(b_at ? *b_at : j[b]), static_cast<float>(r[a]), static_cast<float>(r[b])};
  };
  for (int f = 0; f < kFingerCount; ++f) {
    const int first = FingerFirstJoint(static_cast<Finger>(f)), tip = FingerTipJoint(static_cast<Finger>(f));
    std::vector<RoundCone> chain;
    // Thumb: metacarpal, proximal, distal; fingers: proximal, intermediate, distal phalanges
    // (their metacarpals belong to the palm).
    for (int k = f == 0 ? first : first + 1; k < tip; ++k) {
      if (k + 1 == tip) {
        const dvec3 end = j[tip] - r[tip] * glm::normalize(j[tip] - j[k]);  // the surface ends at the tip joint
        chain.push_back(cone(k, tip, &end));
      } else {
        chain.push_back(cone(k, k + 1));
      }
    }
    field.fingers.push_back(std::move(chain));
  }
  for (int f = 0; f < kFingerCount; ++f) {
    const int meta = FingerFirstJoint(static_cast<Finger>(f));
    field.palm_cones.push_back(cone(0, meta));                  // carpus
    if (f > 0) field.palm_cones.push_back(cone(meta, meta + 1));  // metacarpal
  }
  auto sheet = [&](const dvec3& a, const dvec3& b, const dvec3& c, double ra, double rb, double rc) {
    field.palm_sheets.push_back({V(a), V(b), V(c), static_cast<float>(ra), static_cast<float>(rb), static_cast<float>(rc)});
  };
  for (int f = 1; f + 1 < kFingerCount; ++f) {
    const int ma = FingerFirstJoint(static_cast<Finger>(f)), mb = FingerFirstJoint(static_cast<Finger>(f + 1));
    const int pa = ma + 1, pb = mb + 1;
    sheet(j[ma], j[pa], j[pb], r[ma], r[pa], r[pb]);
    sheet(j[ma], j[pb], j[mb], r[ma], r[pb], r[mb]);
    // The web: part-way up both proximal phalanges, thinner than the fingers.
    const dvec3 wa = glm::mix(j[pa], j[pa + 1], o.web_fraction), wb = glm::mix(j[pb], j[pb + 1], o.web_fraction);
    sheet(j[pa], wa, wb, 0.55 * r[pa], 0.45 * r[pa], 0.45 * r[pb]);
    sheet(j[pa], wb, j[pb], 0.55 * r[pa], 0.45 * r[pb], 0.55 * r[pb]);
  }
  sheet(j[1], j[2], j[6], 0.45 * r[1], 0.45 * r[2], 0.45 * r[6]);  // the thumb web
  const double wrist_r = r[0];
  if (o.forearm_mm > 0) {
    field.palm_cones.push_back(RoundCone{vec3(0.0f), vec3(0.0f, 0.0f, static_cast<float>(-(o.forearm_mm + 40.0))),
                                         static_cast<float>(wrist_r), static_cast<float>(1.1 * wrist_r)});
  }
  // Bounds: every primitive's box.
  field.lo = vec3(1e9f);
  field.hi = vec3(-1e9f);
  auto grow = [&](const vec3& p, float rad) {
    field.lo = glm::min(field.lo, p - vec3(rad));
    field.hi = glm::max(field.hi, p + vec3(rad));
  };
  for (const auto& f : field.fingers) {
    for (const RoundCone& c : f) grow(c.a, c.ra), grow(c.b, c.rb);
  }
  for (const RoundCone& c : field.palm_cones) grow(c.a, c.ra), grow(c.b, c.rb);
  for (const RoundTriangle& t : field.palm_sheets) grow(t.a, t.ra), grow(t.b, t.rb), grow(t.c, t.rc);
  // Each smooth union can swell the surface by up to a quarter of its blend width, and unions
  // nest: a wide pad (empty space costs the sparse mesher next to nothing).
  field.lo -= vec3(10.0f);
  field.hi += vec3(10.0f);
  const double cut = -o.forearm_mm;
  field.lo.z = std::max(field.lo.z, static_cast<float>(cut) - 2.0f);
  std::optional<double> cut_z;
  if (o.capped) {
    field.cap_z = static_cast<float>(cut);
  } else {
    cut_z = cut;
  }
  const int threads = o.threads > 0 ? o.threads : static_cast<int>(ResolveThreads(0));
  const double spacing = ChooseSpacing(field, cut_z, o.target_vertices, threads);
  io::Mesh mesh = synth::ExtractSurface(field, synth::MakeGrid(field, spacing, cut_z), threads);
  synth::AddNormalNoise(mesh, o.noise_mm, synth::StreamSeed(o.seed, synth::Stream::Noise));

  TestHand h;
  h.source = "iwer";
  h.hand = o.hand;
  h.capped = o.capped;
  h.units = o.units;
  const glm::dmat4 to_units = PlaceInScan(mesh, o.paper_frame, o.seed, MillimetresPerUnit(o.units));
  h.mesh = std::move(mesh);
  std::array<dvec3, kJointCount> truth;
  for (int k = 0; k < kJointCount; ++k) truth[k] = dvec3(to_units * glm::dvec4(j[k], 1.0));
  h.joints = truth;
  for (int f = 0; f < kFingerCount; ++f) h.surface_tips[f] = truth[FingerTipJoint(static_cast<Finger>(f))];
  h.to_paper_frame = glm::inverse(to_units);
  return h;
}

}  // namespace handrig::testhands
