#include "compute/landmark_stages/fused_thumb.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <spdlog/spdlog.h>

#include "compute/landmark_stages/contact_web.h"

namespace handrig::stages {

FusedThumb FindFusedThumb(std::span<const float> framed, std::span<const uint32_t> indices, std::span<const float> norms,
                          const FusedThumbQuery& q) {
  FusedThumb none;
  const size_t n = framed.size() / 3;
  if (q.end_tip >= n || norms.size() != n) return none;
  auto P = [&](uint32_t v) { return Framed(framed, v); };
  const double scale = std::max(50.0, q.hand_scale_mm);
  const float top = norms[q.end_tip];
  if (!(top > q.floor + 10)) return none;
  // The end finger's part above the floor (with a thumb fused to it, the thumb's too).
  const std::vector<uint32_t> part = FreePartAbove(framed, indices, norms, q.end_tip, q.floor, 0.6 * scale, q.other_tips);
  if (part.size() < 100) return none;
  std::vector<uint8_t> in(n, 0);
  for (uint32_t v : part) in[v] = 1;
  // The level sets, 1 mm apart: per level the length of the iso-line and its centre.
  constexpr double kStepMm = 1.0;
  const size_t levels = static_cast<size_t>((top - q.floor) / kStepMm) + 1;
  std::vector<double> length(levels, 0.0);
  std::vector<dvec3> centre(levels, dvec3(0.0));
  for (size_t t = 0; t + 2 < indices.size(); t += 3) {
    uint32_t v[3] = {indices[t], indices[t + 1], indices[t + 2]};
    if (v[0] >= n || v[1] >= n || v[2] >= n || !in[v[0]] || !in[v[1]] || !in[v[2]]) continue;
    std::sort(v, v + 3, [&](uint32_t a, uint32_t b) { return norms[a] < norms[b]; });
    const double a = norms[v[0]], b = norms[v[1]], c = norms[v[2]];
    if (!(c > a)) continue;
    const dvec3 pa = P(v[0]), pb = P(v[1]), pc = P(v[2]);
    const long k0 = std::max(0L, static_cast<long>(std::ceil((a - q.floor) / kStepMm)));
    const long k1 = std::min(static_cast<long>(levels) - 1, static_cast<long>(std::floor((c - q.floor) / kStepMm)));
    for (long k = k0; k <= k1; ++k) {
      const double h = q.floor + k * kStepMm;
      if (h <= a || h >= c) continue;
      const dvec3 e1 = pa + (pc - pa) * ((h - a) / (c - a));
      const dvec3 e2 = h < b ? pa + (pb - pa) * ((h - a) / std::max(1e-12, b - a)) : pb + (pc - pb) * ((h - b) / std::max(1e-12, c - b));
      const double l = glm::length(e2 - e1);
      length[k] += l;
      centre[k] += 0.5 * l * (e1 + e2);
    }
  }
  for (size_t k = 0; k < levels; ++k) {
    if (length[k] > 0) centre[k] /= length[k];
  }
  if (spdlog::should_log(spdlog::level::debug)) {
    std::string row;
    for (long k = static_cast<long>(levels) - 1; k >= 0; --k) row += fmt::format(" {:.0f}", length[k]);
    spdlog::debug("fused thumb: sections of the finger at tip norm {:.1f}, floor {:.1f} (top down, 1 mm):{}", top, q.floor, row);
  }
  // Down from the tip: the finger's own section only, then, where a thumb's tip lies against it,
  // one a fifth or more longer within 2 mm, and staying so. The finger's tip cap (its sections
  // grow from nothing) is not looked at.
  const long cap = static_cast<long>(std::ceil(0.08 * scale / kStepMm));
  constexpr long kAbove = 8;  // levels above the jump that show the finger alone (its centre line)
  long jump = -1;
  double ref = 0;
  for (long k = static_cast<long>(levels) - 1 - cap; k >= 2; --k) {
    if (k + kAbove >= static_cast<long>(levels)) continue;
    const double r = std::max({length[k + 2], length[k + 3], length[k + 4]});
    if (r <= 0 || length[k] < 1.2 * r || length[k] - r < 8.0) continue;
    if (length[k - 1] < 1.15 * r) continue;
    jump = k;
    ref = r;
    break;
  }
  if (jump < 0) return none;
  const double level = q.floor + jump * kStepMm;
  // The finger's centre line from its sections above the jump (least squares in the level).
  dvec3 mean_c(0.0);
  double mean_k = 0;
  int count = 0;
  for (long k = jump + 2; k <= jump + kAbove; ++k) {
    if (length[k] <= 0) continue;
    mean_c += centre[k];
    mean_k += k;
    ++count;
  }
  if (count < 4) return none;
  mean_c /= count;
  mean_k /= count;
  dvec3 slope(0.0);
  double kk = 0;
  for (long k = jump + 2; k <= jump + kAbove; ++k) {
    if (length[k] <= 0) continue;
    slope += (centre[k] - mean_c) * (k - mean_k);
    kk += (k - mean_k) * (k - mean_k);
  }
  if (kk <= 0 || glm::length(slope) <= 0) return none;
  const dvec3 axis = glm::normalize(slope);
  const double radius = ref / (2 * kPi);
  auto from_axis = [&](const dvec3& p) {
    const dvec3 d = p - mean_c;
    return glm::length(d - glm::dot(d, axis) * axis);
  };
  // The thumb's tip: the highest vertex about the jump's level clear of the finger's section (its
  // mean radius from the centre line, 1.1 of it: the tip lies against the finger, 1.05-1.5 radii
  // from its axis on the six hands looked at; 1.4 took it 4-5 mm away from the index).
  constexpr double kClear = 1.1;
  FusedThumb out;
  float best = -1;
  for (uint32_t v : part) {
    if (norms[v] < level - 15 || norms[v] > level + 5) continue;
    if (from_axis(P(v)) < kClear * radius) continue;
    if (norms[v] > best) {
      best = norms[v];
      out.tip = v;
    }
  }
  if (out.tip == UINT32_MAX) return none;
  const dvec3 tip = P(out.tip);
  const dvec3 centre_there = mean_c + axis * glm::dot(tip - mean_c, axis);
  const dvec3 mid = 0.5 * (tip + centre_there);
  double nearest = 1e300;
  for (uint32_t v : part) {
    if (std::abs(norms[v] - norms[out.tip]) > 3) continue;
    const double d = glm::length(P(v) - mid);
    if (d < nearest) {
      nearest = d;
      out.contact = v;
    }
  }
  out.finger_centre = centre_there;
  out.level = level;
  spdlog::debug("fused thumb: sections jump from {:.0f} to {:.0f} mm at norm {:.1f}; finger radius {:.1f}; thumb tip norm {:.1f} at {:.1f} mm from the finger's axis",
                ref, length[jump], level, radius, norms[out.tip], from_axis(tip));
  return out;
}

}  // namespace handrig::stages
