// The WebXR joint-frame rule (palm plane, one flexion axis per chain, thumb pronation).
#include "compute/joint_frames.h"

#include <algorithm>
#include <cmath>
#include <string>

#include <Eigen/Eigenvalues>

namespace handrig {
namespace {

using glm::dmat3;
using glm::dvec3;

constexpr double kPi = 3.14159265358979323846;

std::string Name(int j) { return std::string(kJointNames[j]); }

dvec3 Orthonormal(const dvec3& v, const dvec3& axis) { return glm::normalize(v - glm::dot(v, axis) * axis); }

// Unit normal of the least-squares plane through `points`.
dvec3 PlaneNormal(std::span<const dvec3> points) {
  dvec3 mean(0.0);
  for (const dvec3& p : points) mean += p;
  mean /= static_cast<double>(points.size());
  Eigen::Matrix3d c = Eigen::Matrix3d::Zero();
  for (const dvec3& p : points) {
    const Eigen::Vector3d d(p.x - mean.x, p.y - mean.y, p.z - mean.z);
    c += d * d.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(c);
  const Eigen::Vector3d n = solver.eigenvectors().col(0);  // smallest eigenvalue first
  return glm::normalize(dvec3(n.x(), n.y(), n.z()));
}

// Frame with -Z along `direction`, X = x_ref made perpendicular to it, Y = Z x X.
dmat3 BoneFrame(const dvec3& direction, const dvec3& x_ref) {
  const dvec3 z = -direction;
  const dvec3 x_proj = x_ref - glm::dot(x_ref, z) * z;
  if (glm::length(x_proj) < 1e-6) throw JointFrameError("a bone points along the hand's lateral axis");
  const dvec3 x = glm::normalize(x_proj);
  const dvec3 y = glm::cross(z, x);
  return dmat3(x, y, z);
}

}  // namespace

std::array<dmat3, kJointCount> WebXRJointFrames(std::span<const dvec3, kJointCount> p, Handedness hand,
                                                const JointFrameOptions& options) {
  if (!(options.thumb_pronation_deg >= 0.0 && options.thumb_pronation_deg <= 120.0)) {
    throw JointFrameError("thumb_pronation_deg " + std::to_string(options.thumb_pronation_deg) + " is outside 0..120");
  }
  double extent = 0.0;
  for (int j = 0; j < kJointCount; ++j) {
    if (!std::isfinite(p[j].x) || !std::isfinite(p[j].y) || !std::isfinite(p[j].z)) {
      throw JointFrameError("joint '" + Name(j) + "' is not a finite point");
    }
    extent = std::max(extent, glm::length(p[j] - p[0]));
  }
  // Bones are checked against the hand's size, so the rule holds in any unit.
  auto bone = [&](int joint, int child) {
    const dvec3 d = p[child] - p[joint];
    const double len = glm::length(d);
    if (!(len > 1e-6 * extent)) {
      throw JointFrameError("joints '" + Name(joint) + "' and '" + Name(child) + "' coincide; a bone needs a length");
    }
    return d / len;
  };
  for (int j = 1; j < kJointCount; ++j) bone(kJointParents[j], j);

  // Palm plane and its dorsal side.
  std::array<dvec3, 9> palm_points{};
  palm_points[0] = p[0];
  for (int f = 1; f < kFingerCount; ++f) {
    const int first = FingerFirstJoint(static_cast<Finger>(f));
    palm_points[2 * f - 1] = p[first];
    palm_points[2 * f] = p[first + 1];
  }
  dvec3 dorsal = PlaneNormal(palm_points);
  if (dorsal.y < 0.0) dorsal = -dorsal;  // the frame's +y is the back of the hand
  const dvec3 radial = glm::normalize(p[JointIndex(Joint::IndexPhalanxProximal)] - p[JointIndex(Joint::PinkyPhalanxProximal)]);
  const dvec3 distal = bone(0, JointIndex(Joint::MiddleMetacarpal));
  const double side = glm::dot(glm::cross(distal, radial), dorsal);  // > 0 for a right hand
  const bool right = hand == Handedness::Right;
  if ((side > 0.0) != right) {
    throw JointFrameError(std::string("the hand is marked ") + (right ? "right" : "left") + " but its joints are a " +
                          (right ? "left" : "right") +
                          " hand's (seen from the back of the hand, the frame's +y, the index finger lies on the "
                          "other side of the little finger)");
  }

  std::array<dmat3, kJointCount> r{};
  {
    const dvec3 z = -distal;
    const dvec3 y = Orthonormal(dorsal, z);
    r[0] = dmat3(glm::cross(y, z), y, z);
  }
  // A chain flexes about one lateral axis, perpendicular to the chain's dorsal reference and to
  // its forward direction: the proximal phalanx seen in the dorsal plane (the metacarpal when the
  // proximal phalanx is bent more than ~70 degrees out of it).
  auto chain = [&](Finger finger, const dvec3& chain_dorsal) {
    const int first = FingerFirstJoint(finger), tip = FingerTipJoint(finger);
    dvec3 forward = bone(first + 1, first + 2);
    forward -= glm::dot(forward, chain_dorsal) * chain_dorsal;
    if (glm::length(forward) < 0.35) {
      forward = bone(first, first + 1);
      forward -= glm::dot(forward, chain_dorsal) * chain_dorsal;
    }
    const dvec3 x_ref = glm::normalize(glm::cross(chain_dorsal, -glm::normalize(forward)));
    for (int j = first; j < tip; ++j) r[j] = BoneFrame(bone(j, j + 1), x_ref);
    r[tip] = r[tip - 1];
  };
  for (int f = 1; f < kFingerCount; ++f) chain(static_cast<Finger>(f), dorsal);
  {
    const int cmc = FingerFirstJoint(Finger::Thumb);
    const dvec3 axis = bone(cmc, cmc + 1);
    const dvec3 up = Orthonormal(dorsal, axis);
    dvec3 towards_radial = glm::cross(axis, up);
    if (glm::dot(towards_radial, radial) < 0.0) towards_radial = -towards_radial;
    const double t = options.thumb_pronation_deg * kPi / 180.0;
    chain(Finger::Thumb, std::cos(t) * up + std::sin(t) * towards_radial);
  }
  return r;
}

}  // namespace handrig
