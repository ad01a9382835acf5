#include "tools/testhands/makehuman_hand.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>

#include <Eigen/Eigenvalues>
#include <glm/gtc/matrix_transform.hpp>

#include "io/mesh/mesh_io.h"
#include "tools/synth/random.h"
#include "tools/synth/scan_noise.h"
#include "tools/synth/loop_subdivision.h"
#include "tools/testhands/mesh_edit.h"
#include "tools/testhands/surface_tips.h"

namespace handrig::testhands {
namespace {

glm::dvec3 P(const io::Mesh& m, size_t i) { return {m.positions[3 * i], m.positions[3 * i + 1], m.positions[3 * i + 2]}; }

// Principal axes of a point set, largest variance first (columns).
std::array<glm::dvec3, 3> PrincipalAxes(const std::vector<glm::dvec3>& pts, glm::dvec3* mean_out = nullptr) {
  glm::dvec3 mean(0.0);
  for (const auto& p : pts) mean += p;
  mean /= static_cast<double>(pts.size());
  Eigen::Matrix3d c = Eigen::Matrix3d::Zero();
  for (const auto& p : pts) {
    const Eigen::Vector3d d(p.x - mean.x, p.y - mean.y, p.z - mean.z);
    c += d * d.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(c);  // ascending eigenvalues
  std::array<glm::dvec3, 3> axes;
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector3d v = es.eigenvectors().col(2 - k);
    axes[k] = glm::dvec3(v.x(), v.y(), v.z());
  }
  if (mean_out) *mean_out = mean;
  return axes;
}

struct Section {
  double perimeter = 0;
  glm::dvec3 centroid{0.0};
};

// The plane section {dot(p - point, n) = 0} of the mesh, segments within radius of `near` only.
Section PlaneSection(const io::Mesh& m, const glm::dvec3& point, const glm::dvec3& n, const glm::dvec3& near,
                     double radius) {
  Section s;
  for (size_t t = 0; t < m.triangle_count(); ++t) {
    glm::dvec3 q[3];
    double d[3];
    for (int k = 0; k < 3; ++k) {
      q[k] = P(m, m.indices[3 * t + k]);
      d[k] = glm::dot(q[k] - point, n);
    }
    glm::dvec3 ends[2];
    int found = 0;
    for (int k = 0; k < 3 && found < 2; ++k) {
      const int j = (k + 1) % 3;
      if ((d[k] > 0) != (d[j] > 0)) ends[found++] = q[k] + (d[k] / (d[k] - d[j])) * (q[j] - q[k]);
    }
    if (found < 2) continue;
    const glm::dvec3 mid = 0.5 * (ends[0] + ends[1]);
    if (glm::length(mid - near) > radius) continue;
    const double len = glm::length(ends[1] - ends[0]);
    s.perimeter += len;
    s.centroid += len * mid;
  }
  if (s.perimeter > 0) s.centroid /= s.perimeter;
  return s;
}

}  // namespace

io::Mesh LoadMakeHumanBody(const std::string& obj_path) {
  io::Mesh body = io::ReadObj(obj_path);
  for (float& v : body.positions) v *= 1000.0f;  // metres -> mm
  return body;
}

WristSection FindWrist(const io::Mesh& body, Handedness hand) {
  const double side = hand == Handedness::Right ? -1.0 : 1.0;
  size_t tip = 0;
  for (size_t i = 0; i < body.vertex_count(); ++i) {
    if (side * P(body, i).x > side * P(body, tip).x) tip = i;
  }
  std::vector<glm::dvec3> region;
  for (size_t i = 0; i < body.vertex_count(); ++i) {
    if (glm::length(P(body, i) - P(body, tip)) < 300.0) region.push_back(P(body, i));
  }
  glm::dvec3 mean;
  glm::dvec3 axis = PrincipalAxes(region, &mean)[0];
  if (glm::dot(P(body, tip) - mean, axis) < 0) axis = -axis;
  double end = -INFINITY;
  for (const auto& p : region) end = std::max(end, glm::dot(p, axis));
  WristSection best;
  best.perimeter_mm = INFINITY;
  for (double u = 120.0; u <= 250.0; u += 2.0) {
    // The section's centre lies near the axis line through the region's mean.
    const glm::dvec3 on_axis = mean + (end - u - glm::dot(mean, axis)) * axis;
    const Section s = PlaneSection(body, on_axis, axis, on_axis, 70.0);
    if (std::getenv("HANDRIG_TESTHANDS_DEBUG")) std::fprintf(stderr, "wrist scan: %.0f mm from the end: perimeter %.1f mm\n", u, s.perimeter);
    if (s.perimeter > 0 && s.perimeter < best.perimeter_mm) {
      best.perimeter_mm = s.perimeter;
      best.centre = s.centroid;
      best.axis = axis;
      best.tip_distance_mm = u;
    }
  }
  if (!std::isfinite(best.perimeter_mm)) throw std::runtime_error("MakeHuman hand: no section found near the wrist");
  // The section's own centroid, re-sectioned there.
  best.centre = PlaneSection(body, best.centre, axis, best.centre, 70.0).centroid;
  return best;
}

TestHand MakeHumanHand(const io::Mesh& body, const MakeHumanHandOptions& o) {
  const WristSection w = FindWrist(body, o.hand);
  io::Mesh mesh = ClipAtPlane(body, w.centre - o.forearm_mm * w.axis, w.axis);
  mesh = KeepComponentNear(mesh, w.centre + 0.5 * w.tip_distance_mm * w.axis);
  for (int i = 0; i < o.subdivisions; ++i) mesh = synth::LoopSubdivide(mesh);

  // Canonical paper frame: wrist centre at the origin, z along the hand, x across the fingers
  // (towards the thumb on a right hand), y dorsal.
  glm::dvec3 z = w.axis, x0 = glm::normalize(glm::cross(z, std::abs(z.x) < 0.9 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0)));
  glm::dmat4 to_canon(1.0);
  {
    const glm::dvec3 y0 = glm::cross(z, x0);
    glm::dmat4 r(1.0);
    r[0] = glm::dvec4(x0.x, y0.x, z.x, 0);
    r[1] = glm::dvec4(x0.y, y0.y, z.y, 0);
    r[2] = glm::dvec4(x0.z, y0.z, z.z, 0);
    to_canon = r * glm::translate(glm::dmat4(1.0), -w.centre);
  }
  TransformMesh(mesh, to_canon);
  const auto tips0 = FindSurfaceTips(mesh);
  std::vector<glm::dvec3> palm;
  for (size_t i = 0; i < mesh.vertex_count(); ++i) {
    const glm::dvec3 p = P(mesh, i);
    if (p.z > 10.0 && p.z < 0.45 * w.tip_distance_mm) palm.push_back(p);
  }
  const glm::dvec3 n = PrincipalAxes(palm)[2];
  glm::dvec3 x = glm::normalize(glm::cross(n, glm::dvec3(0, 0, 1)));
  glm::dvec3 others(0.0);
  for (int f = 1; f < kFingerCount; ++f) others += tips0[f] / 4.0;
  if (glm::dot(x, tips0[0] - others) < 0) x = -x;
  if (o.hand == Handedness::Left) x = -x;
  const glm::dvec3 y = glm::cross(glm::dvec3(0, 0, 1), x);
  glm::dmat4 spin(1.0);
  spin[0] = glm::dvec4(x.x, y.x, 0, 0);
  spin[1] = glm::dvec4(x.y, y.y, 0, 0);
  spin[2] = glm::dvec4(0, 0, 1, 0);
  // The middle ray on the z axis (as in the generator's frame): the forearm's axis runs a few
  // degrees off the hand's.
  const glm::dvec3 middle = glm::dvec3(spin * glm::dvec4(tips0[2], 1.0));
  spin = glm::rotate(glm::dmat4(1.0), std::atan2(-middle.x, middle.z), glm::dvec3(0, 1, 0)) * spin;
  const glm::dmat4 canon = glm::scale(glm::dmat4(1.0), glm::dvec3(o.scale)) * spin;
  TransformMesh(mesh, canon);
  if (o.capped) CapBoundaries(mesh);
  synth::AddNormalNoise(mesh, o.noise_mm, synth::StreamSeed(o.seed, synth::Stream::Noise));

  TestHand h;
  h.source = "makehuman";
  h.hand = o.hand;
  h.capped = o.capped;
  h.units = o.units;
  const glm::dmat4 to_units = PlaceInScan(mesh, o.paper_frame, o.seed, MillimetresPerUnit(o.units));
  h.mesh = std::move(mesh);
  for (int f = 0; f < kFingerCount; ++f) h.surface_tips[f] = glm::dvec3(to_units * canon * glm::dvec4(tips0[f], 1.0));
  h.to_paper_frame = glm::inverse(to_units);
  return h;
}

}  // namespace handrig::testhands
