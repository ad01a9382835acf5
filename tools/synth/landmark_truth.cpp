#include "tools/synth/landmark_truth.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

namespace handrig::synth {
namespace {

using glm::dvec3;

double FieldAt(const DistanceField& field, const dvec3& p) { return field.Value(glm::vec3(p)); }

// The web point between two fingers' proximal phalanx axes (point, direction) within a plane
// (normal), walking along the bisector of the two lines.
dvec3 WebPoint(const DistanceField& field, const dvec3& plane_normal, dvec3 mi, dvec3 ai, dvec3 mj, dvec3 aj,
               const char* what) {
  // Everything into the plane through mi.
  auto into_plane = [&](const dvec3& v) { return v - glm::dot(v, plane_normal) * plane_normal; };
  mj = mi + into_plane(mj - mi);
  ai = glm::normalize(into_plane(ai));
  aj = glm::normalize(into_plane(aj));
  // In-plane normals of each line, pointing towards the other finger.
  dvec3 ni = glm::normalize(glm::cross(plane_normal, ai));
  if (glm::dot(ni, mj - mi) < 0.0) ni = -ni;
  dvec3 nj = glm::normalize(glm::cross(plane_normal, aj));
  if (glm::dot(nj, mi - mj) < 0.0) nj = -nj;
  // Bisector: equal signed distance from both lines. Its direction is perpendicular to ni - nj.
  dvec3 dir = glm::normalize(glm::cross(plane_normal, ni - nj));
  if (glm::dot(dir, ai + aj) < 0.0) dir = -dir;
  // It crosses the segment between the two MCPs where the distances balance.
  const dvec3 delta = mj - mi;
  const double alpha = glm::dot(ni, delta), beta = -glm::dot(nj, delta);
  const dvec3 start = mi + (beta / (alpha + beta)) * delta;
  if (FieldAt(field, start) < 0.0) return FirstCrossing(field, start, dir, 150.0, what);
  return FirstCrossing(field, start, -dir, 150.0, what);
}

// From the point of the finger's bone chain level with the web (its closest point to the web),
// perpendicular to that bone within the plane (normal) and away from the web, to the contour.
dvec3 OuterRoot(const DistanceField& field, const std::vector<dvec3>& chain, const dvec3& web,
                const dvec3& plane_normal, const char* what) {
  dvec3 on_axis = chain[0], axis = glm::normalize(chain[1] - chain[0]);
  double best = 1e300;
  for (size_t i = 0; i + 1 < chain.size(); ++i) {
    const dvec3 d = chain[i + 1] - chain[i];
    const double t = std::clamp(glm::dot(web - chain[i], d) / glm::dot(d, d), 0.0, 1.0);
    const dvec3 q = chain[i] + t * d;
    if (glm::distance(q, web) < best) {
      best = glm::distance(q, web);
      on_axis = q;
      axis = glm::normalize(d);
    }
  }
  dvec3 away = glm::normalize(glm::cross(plane_normal, axis));
  if (glm::dot(away, on_axis - web) < 0.0) away = -away;
  if (FieldAt(field, on_axis) >= 0.0) {
    throw std::runtime_error(std::string(what) + ": the finger's bone level with the web is outside the surface");
  }
  return FirstCrossing(field, on_axis, away, 80.0, what);
}

}  // namespace

dvec3 FirstCrossing(const DistanceField& field, const dvec3& start, const dvec3& dir, double max_mm, const char* what) {
  const bool start_inside = FieldAt(field, start) < 0.0;
  const double step = 0.05;
  double t0 = 0.0;
  for (double t = step; t <= max_mm; t += step) {
    if ((FieldAt(field, start + t * dir) < 0.0) != start_inside) {
      double lo = t0, hi = t;
      for (int i = 0; i < 60; ++i) {
        const double mid = 0.5 * (lo + hi);
        ((FieldAt(field, start + mid * dir) < 0.0) == start_inside ? lo : hi) = mid;
      }
      return start + hi * dir;
    }
    t0 = t;
  }
  throw std::runtime_error(std::string(what) + ": no surface within " + std::to_string(max_mm) + " mm");
}

CanonicalRoots FindRoots(const DistanceField& field, const HandSkeleton& sk) {
  const auto& J = sk.joints;
  auto mcp = [](Finger f) { return FingerFirstJoint(f) + 1; };
  const dvec3 palm_normal = {0.0, 1.0, 0.0};
  CanonicalRoots r;
  const int im = mcp(Finger::Index), mm = mcp(Finger::Middle), rm = mcp(Finger::Ring), lm = mcp(Finger::Little);
  // A web lies within the proximal phalanges; farther out the two fingers touch.
  auto check_web = [&](const dvec3& web, int ma, int mb, const char* what) {
    for (int m : {ma, mb}) {
      if (glm::dot(web - J[m], sk.bone_axis[m]) > sk.bone_length[m]) {
        throw std::runtime_error(std::string(what) + ": the fingers touch beyond their proximal phalanges, there is no web");
      }
    }
  };
  r.index_middle_web = WebPoint(field, palm_normal, J[im], sk.bone_axis[im], J[mm], sk.bone_axis[mm], "index-middle web");
  r.middle_ring_web = WebPoint(field, palm_normal, J[mm], sk.bone_axis[mm], J[rm], sk.bone_axis[rm], "middle-ring web");
  r.ring_little_web = WebPoint(field, palm_normal, J[rm], sk.bone_axis[rm], J[lm], sk.bone_axis[lm], "ring-little web");

  check_web(r.index_middle_web, im, mm, "index-middle web");
  check_web(r.middle_ring_web, mm, rm, "middle-ring web");
  check_web(r.ring_little_web, rm, lm, "ring-little web");

  const int tm = mcp(Finger::Thumb);
  const dvec3 mid_distal = 0.5 * (J[tm + 1] + J[im + 1]);
  const dvec3 thumb_plane = glm::normalize(glm::cross(J[im] - J[tm], mid_distal - J[tm]));
  r.thumb_index_web = WebPoint(field, thumb_plane, J[tm], sk.bone_axis[tm], J[im], sk.bone_axis[im], "thumb-index web");

  const dvec3 thumb_outer =
      OuterRoot(field, {J[tm - 1], J[tm], J[tm + 1]}, r.thumb_index_web, thumb_plane, "thumb outer root");
  const dvec3 little_outer =
      OuterRoot(field, {J[lm - 1], J[lm], J[lm + 1]}, r.ring_little_web, palm_normal, "little outer root");

  r.roots[0] = {thumb_outer, r.thumb_index_web};
  r.roots[1] = {r.thumb_index_web, r.index_middle_web};
  r.roots[2] = {r.index_middle_web, r.middle_ring_web};
  r.roots[3] = {r.middle_ring_web, r.ring_little_web};
  r.roots[4] = {r.ring_little_web, little_outer};
  return r;
}

std::array<dvec3, 3> InterFingerWebs(const DistanceField& field, const HandSkeleton& sk) {
  const auto& J = sk.joints;
  const dvec3 palm_normal = {0.0, 1.0, 0.0};
  std::array<dvec3, 3> webs;
  static constexpr const char* kWhat[3] = {"index-middle web", "middle-ring web", "ring-little web"};
  for (int w = 0; w < 3; ++w) {
    const int ma = FingerFirstJoint(static_cast<Finger>(w + 1)) + 1, mb = FingerFirstJoint(static_cast<Finger>(w + 2)) + 1;
    webs[w] = WebPoint(field, palm_normal, J[ma], sk.bone_axis[ma], J[mb], sk.bone_axis[mb], kWhat[w]);
  }
  return webs;
}

double WebFraction(const HandSkeleton& sk, int web, const dvec3& point) {
  double sum = 0.0;
  for (int f : {web + 1, web + 2}) {
    const int m = FingerFirstJoint(static_cast<Finger>(f)) + 1;
    sum += glm::dot(point - sk.joints[m], sk.bone_axis[m]) / sk.bone_length[m];
  }
  return 0.5 * sum;
}

BreadthPoints MeasureBreadth(const DistanceField& field, const HandSkeleton& sk) {
  BreadthPoints b;
  const dvec3 index_mcp = sk.joints[FingerFirstJoint(Finger::Index) + 1];
  const dvec3 little_mcp = sk.joints[FingerFirstJoint(Finger::Little) + 1];
  b.radial = FirstCrossing(field, index_mcp, {1.0, 0.0, 0.0}, 80.0, "breadth (index side)");
  b.ulnar = FirstCrossing(field, little_mcp, {-1.0, 0.0, 0.0}, 80.0, "breadth (little side)");
  b.breadth_mm = b.radial.x - b.ulnar.x;
  return b;
}

}  // namespace handrig::synth
