// Where a peak of a function on the surface lies, as a point that moves continuously with the
// surface. The vertex with the largest value jumps from one vertex to its neighbour when a few
// micrometres of noise swap their order (by the vertex spacing, 0.3-1 mm on a scan); a weighted
// mean of the vertices near it, each weighted by how close its value comes to the peak's, does
// not. Used for the fingertips (the Hand norm's maxima, and the extreme along the distal phalanx).
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include <glm/glm.hpp>

namespace handrig::stages {

// Per centre, the vertices within `radius` of it (one pass over the vertices).
std::vector<std::vector<uint32_t>> VerticesNear(std::span<const float> framed, std::span<const glm::dvec3> centres,
                                                double radius);

// The vertices within `radius` of tips[f] that are no nearer to any other of the tips: finger f's
// distal part (its cell about the tip), in index order.
std::vector<uint32_t> TipCell(std::span<const float> framed, std::span<const glm::dvec3> tips, size_t f, double radius);

struct SoftPeak {
  glm::dvec3 mean{0.0};  // the weighted mean of the vertices near the peak (inside a convex peak, by about `tau`)
  double peak = 0;       // the largest value among them (continuous: a maximum of continuous values)
  double weight = 0;     // the weights' sum (0: no vertex within the window)
};

// The peak of `values` (one per candidate) over `candidates`, within a smooth window of
// `radius` about `centre`: mean = sum w_i p_i / sum w_i with w_i = exp((v_i - peak) / tau)
// (1 - d_i^2 / radius^2)^2, d_i the distance from `centre`. `extra` (optional, per candidate,
// 0..1) multiplies the weights: further smooth windows of the caller's. The window recentres on
// the mean `iterations` times, so that its first centre (a vertex) leaves no trace; candidates
// must cover `radius` about every centre it visits.
SoftPeak SoftPeakOf(std::span<const float> framed, std::span<const uint32_t> candidates, std::span<const double> values,
                    glm::dvec3 centre, double radius, double tau, int iterations = 4, std::span<const double> extra = {});

// (1 - x^2)^2 for |x| < 1, else 0: a window with no edge (zero and flat where it ends).
inline double SmoothWindow(double x) {
  const double u = 1.0 - x * x;
  return u > 0 ? u * u : 0.0;
}

// 1 up to `inner`, 0 from `outer`, a smoothstep between: a bound that keeps what lies well inside
// it as it is and lets what crosses it fade in or out.
inline double FlatWindow(double d, double inner, double outer) {
  if (d <= inner) return 1.0;
  if (d >= outer) return 0.0;
  const double u = (outer - d) / (outer - inner);
  return u * u * (3.0 - 2.0 * u);
}

}  // namespace handrig::stages
