// A signed distance-like field for the mesher: negative inside, positive outside, with a bounded
// slope (|f(p) - f(q)| <= Lipschitz() * |p - q|), so empty space can be skipped by its value
// alone. Where the bound is a little optimistic the mesher's growth along the surface still
// finds every crossing; a far too optimistic one can miss whole components.
#pragma once

#include <cmath>
#include <cstddef>

#include <glm/glm.hpp>

namespace handrig::synth {

class DistanceField {
 public:
  virtual ~DistanceField() = default;
  // The field at p (mm).
  virtual float Value(const glm::vec3& p) const = 0;
  // out[i] = Value(points[i]) bit for bit, for points that all lie within radius of centre: a
  // field may skip its parts that cannot matter there. Samples shared by neighbouring blocks
  // must agree exactly, or the surface would tear.
  virtual void Values(const glm::vec3* points, size_t count, const glm::vec3& centre, float radius,
                      float* out) const {
    for (size_t i = 0; i < count; ++i) out[i] = Value(points[i]);
  }
  // Bound on the field's slope, used to skip empty space (see the top of this file).
  virtual float Lipschitz() const = 0;
  // A box that contains the whole surface (mm).
  virtual void Bounds(glm::vec3& lo, glm::vec3& hi) const = 0;
};

// A sphere: the bad-input shape with no hand in it.
class SphereField final : public DistanceField {
 public:
  SphereField(const glm::vec3& centre, float radius) : centre_(centre), radius_(radius) {}
  float Value(const glm::vec3& p) const override { return glm::length(p - centre_) - radius_; }
  float Lipschitz() const override { return 1.0f; }
  void Bounds(glm::vec3& lo, glm::vec3& hi) const override {
    lo = centre_ - glm::vec3(radius_);
    hi = centre_ + glm::vec3(radius_);
  }

 private:
  glm::vec3 centre_;
  float radius_;
};

// A field cut off below the plane z = cut_z by a flat cap: max(inner, cut_z - z), closed and
// watertight (the shape a scanner's fusion gives a forearm that left the scanned volume).
class CappedField final : public DistanceField {
 public:
  CappedField(const DistanceField& inner, double cut_z) : inner_(inner), cut_z_(static_cast<float>(cut_z)) {}
  float Value(const glm::vec3& p) const override { return std::fmax(inner_.Value(p), cut_z_ - p.z); }
  void Values(const glm::vec3* points, size_t count, const glm::vec3& centre, float radius, float* out) const override {
    inner_.Values(points, count, centre, radius, out);
    for (size_t i = 0; i < count; ++i) out[i] = std::fmax(out[i], cut_z_ - points[i].z);
  }
  float Lipschitz() const override { return std::fmax(1.0f, inner_.Lipschitz()); }
  void Bounds(glm::vec3& lo, glm::vec3& hi) const override {
    inner_.Bounds(lo, hi);
    lo.z = std::fmax(lo.z, cut_z_);
  }

 private:
  const DistanceField& inner_;
  float cut_z_;
};

// A field offset inwards by inset (mm): its zero set is the inner one's surface moved inside.
class InsetField final : public DistanceField {
 public:
  InsetField(const DistanceField& inner, double inset) : inner_(inner), inset_(static_cast<float>(inset)) {}
  float Value(const glm::vec3& p) const override { return inner_.Value(p) + inset_; }
  float Lipschitz() const override { return inner_.Lipschitz(); }
  void Bounds(glm::vec3& lo, glm::vec3& hi) const override { inner_.Bounds(lo, hi); }

 private:
  const DistanceField& inner_;
  float inset_;
};

// Polynomial smooth minimum (Quilez): a fillet of width k where a and b are within k of each
// other, exactly min(a, b) elsewhere (which is what lets far parts be skipped without changing
// a single bit).
inline float SmoothMin(float a, float b, float k) {
  const float h = std::fmax(k - std::fabs(a - b), 0.0f);
  return std::fmin(a, b) - h * h * (0.25f / k);
}

}  // namespace handrig::synth
