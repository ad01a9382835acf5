#include "compute/landmark_stages/contact_web.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <spdlog/spdlog.h>


namespace handrig::stages {

uint32_t WebBelowContact(std::span<const float> framed, const ContactWebQuery& q) {
  auto P = [&](uint32_t v) { return Framed(framed, v); };
  const size_t n = framed.size() / 3;
  if (n == 0 || q.a == q.b || q.a < 0 || q.b < 0 || q.a > 4 || q.b > 4 || q.contact >= n) return UINT32_MAX;
  const double scale = std::max(50.0, q.hand_scale_mm);
  // The plane between the two fingers: through the contact (it lies on their seam), along the
  // line from the Hand-norm origin to it (fingers radiate from the wrist), across the line
  // between the tips. Per-finger axes would be fitted to the tips' regions, which fingers that
  // touch with staggered tips make too short to give an axis.
  const dvec3 contact = P(q.contact);
  dvec3 along = contact - q.origin;
  if (glm::length(along) < 1e-6) return UINT32_MAX;
  along = glm::normalize(along);
  const dvec3 ta = q.across_points ? q.across_from : P(q.tips[q.a]), tb = q.across_points ? q.across_to : P(q.tips[q.b]);
  dvec3 across = (tb - ta) - glm::dot(tb - ta, along) * along;
  if (glm::length(across) < 1e-6) return UINT32_MAX;
  across = glm::normalize(across);
  const dvec3 depth = glm::cross(along, across);
  const dvec3 mid = contact;

  // The band about the bisecting plane, from just above the contact to well into the palm,
  // within a palm's thickness of the fingers' centres; occupancy per bin along the fingers.
  const double contact_h = glm::dot(P(q.contact) - mid, along);
  const double bin = std::max(1.0, 2.0 * q.band_mm);
  const double top = contact_h + bin, bottom = contact_h - 0.45 * scale;
  const double half_depth = 0.13 * scale;
  // The section's thickness (the fused-fingers test below) looks farther: a thick palm's palmar
  // side lies more than 0.13 of the hand from the fingers' centres (seeds 2066, 2325).
  const double thick_depth = 0.2 * scale;
  const size_t bins = static_cast<size_t>(std::ceil((top - bottom) / bin));
  std::vector<uint32_t> count(bins, 0);
  // Per bin its highest vertex; among equals (a flat top, a section symmetric about the frame's
  // xz plane) the one farthest towards the frame's +y, not the lowest index: which vertex of a
  // row of equals is the web must not follow the file's vertex order.
  std::vector<uint32_t> highest(bins, UINT32_MAX);
  std::vector<double> highest_h(bins, -1e300), highest_y(bins, -1e300);
  const double side = depth.y >= 0 ? 1.0 : -1.0;
  std::vector<double> depth_lo(bins, 1e300), depth_hi(bins, -1e300);
  for (size_t i = 0; i < n; ++i) {
    const dvec3 rel = P(static_cast<uint32_t>(i)) - mid;
    const double y = glm::dot(rel, depth);
    if (std::abs(glm::dot(rel, across)) > q.band_mm || std::abs(y) > thick_depth) continue;
    const double h = glm::dot(rel, along);
    if (h < bottom || h >= top) continue;
    const size_t k = std::min(bins - 1, static_cast<size_t>((h - bottom) / bin));
    depth_lo[k] = std::min(depth_lo[k], y);
    depth_hi[k] = std::max(depth_hi[k], y);
    if (std::abs(y) > half_depth) continue;
    ++count[k];
    if (h > highest_h[k] || (h == highest_h[k] && side * y > highest_y[k])) {
      highest_h[k] = h;
      highest_y[k] = side * y;
      highest[k] = static_cast<uint32_t>(i);
    }
  }
  if (spdlog::should_log(spdlog::level::trace)) {
    std::string row;
    for (long k = static_cast<long>(bins) - 1; k >= 0; --k) row += count[k] == 0 ? '.' : count[k] < 10 ? char('0' + count[k]) : '#';
    std::string th;
    for (long k = static_cast<long>(bins) - 1; k >= 0; --k) th += fmt::format(" {:.0f}", count[k] ? depth_hi[k] - depth_lo[k] : 0.0);
    spdlog::trace("thickness: {}", th);
    spdlog::trace("section between fingers {} and {} (band {:.2f} mm, {:.1f} mm bins, contact down): {}", q.a, q.b, q.band_mm, bin, row);
  }
  // Down from the contact: its own section, then the slot (at least 2 mm of air), then the palm:
  // an occupied run at least 0.06 of the hand long (a shorter one is a second point of contact).
  const long min_gap = static_cast<long>(std::ceil(2.0 / bin));
  const long min_run = static_cast<long>(std::ceil(0.06 * scale / bin));
  long first = static_cast<long>(bins) - 1;
  while (first >= 0 && count[first] == 0) --first;  // above the contact
  if (first < 0) return UINT32_MAX;
  long k = first;
  while (k >= 0 && count[k] > 0) --k;  // the contact's section
  while (k >= 0) {
    long gap = 0;
    while (k >= 0 && count[k] == 0) --k, ++gap;
    if (k < 0) break;  // air down to the window's end: not a slot
    long run = 0;
    const long run_top = k;
    while (k >= 0 && count[k] > 0) --k, ++run;
    if (gap >= min_gap && (run >= min_run || k < 0)) return highest[run_top];
  }
  // No slot: the fingers are fused down to the palm (pressed together), and the seam between
  // them is a groove, dorsal and palmar. Its section is thin (a seam through two fingers' sides)
  // and thickens to the palm's thickness at the web: the web is where the section's thickness
  // first passes half-way from the seam's to the palm's and stays there.
  auto thickness = [&](long b) { return count[b] ? depth_hi[b] - depth_lo[b] : 0.0; };
  const long seam_bins = std::max<long>(3, static_cast<long>(std::ceil(0.08 * scale / bin)));
  std::vector<double> seam_values;
  for (long b = first; b >= 0 && b > first - seam_bins; --b) seam_values.push_back(thickness(b));
  std::nth_element(seam_values.begin(), seam_values.begin() + seam_values.size() / 2, seam_values.end());
  const double seam = seam_values[seam_values.size() / 2];
  double palm = 0;
  for (long b = first; b >= 0; --b) palm = std::max(palm, thickness(b));
  if (palm < 1.4 * seam || palm < 0.05 * scale) return UINT32_MAX;  // no groove that ends
  const double threshold = 0.5 * (seam + palm);
  // A web's own crest thickens into the palm within a few mm; a seam between fused fingers stays
  // thin for a phalanx or more before it does.
  const long min_seam = static_cast<long>(std::ceil(0.06 * scale / bin));
  for (long b = first - seam_bins; b >= 0; --b) {
    if (thickness(b) < threshold) continue;
    if (first - b < min_seam) return UINT32_MAX;
    long stays = 0;
    while (b - stays >= 0 && thickness(b - stays) >= threshold && stays < min_run) ++stays;
    if (stays >= min_run || b - stays < 0) return highest[b];
  }
  return UINT32_MAX;
}


std::vector<uint32_t> FreePartAbove(std::span<const float> framed, std::span<const uint32_t> indices,
                                    std::span<const float> norms, uint32_t tip, float level, double radius_mm,
                                    std::span<const uint32_t> other_tips) {
  const size_t n = framed.size() / 3;
  if (tip >= n || norms.size() != n || norms[tip] <= level) return {};
  const dvec3 t = Framed(framed, tip);
  const double r2 = radius_mm * radius_mm;
  auto near = [&](uint32_t v) {
    const dvec3 d = Framed(framed, v) - t;
    return glm::dot(d, d) <= r2;
  };
  // The triangles wholly above the level and within reach, then a flood from the tip over them.
  std::vector<std::pair<uint32_t, uint32_t>> edges;  // both directions
  for (size_t k = 0; k + 2 < indices.size(); k += 3) {
    const uint32_t a = indices[k], b = indices[k + 1], c = indices[k + 2];
    if (a >= n || b >= n || c >= n) continue;
    if (norms[a] <= level || norms[b] <= level || norms[c] <= level) continue;
    if (!near(a) || !near(b) || !near(c)) continue;
    for (auto [u, v] : {std::pair{a, b}, std::pair{b, c}, std::pair{c, a}}) {
      edges.emplace_back(u, v);
      edges.emplace_back(v, u);
    }
  }
  std::sort(edges.begin(), edges.end());
  edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
  std::vector<uint32_t> local;  // the vertices of those triangles, sorted
  for (const auto& e : edges) {
    if (local.empty() || local.back() != e.first) local.push_back(e.first);
  }
  auto slot = [&](uint32_t v) { return static_cast<size_t>(std::lower_bound(local.begin(), local.end(), v) - local.begin()); };
  const size_t tip_slot = slot(tip);
  if (tip_slot >= local.size() || local[tip_slot] != tip) return {tip};  // no triangle above the level
  std::vector<uint8_t> reached(local.size(), 0);
  std::vector<uint32_t> frontier{tip};
  reached[tip_slot] = 1;
  while (!frontier.empty()) {
    std::vector<uint32_t> next;
    for (uint32_t u : frontier) {
      for (auto it = std::lower_bound(edges.begin(), edges.end(), std::pair<uint32_t, uint32_t>{u, 0});
           it != edges.end() && it->first == u; ++it) {
        uint8_t& r = reached[slot(it->second)];
        if (!r) {
          r = 1;
          next.push_back(it->second);
        }
      }
    }
    frontier.swap(next);
  }
  std::vector<uint32_t> seen;
  for (size_t i = 0; i < local.size(); ++i) {
    if (reached[i]) seen.push_back(local[i]);
  }
  for (uint32_t o : other_tips) {
    if (o != tip && std::binary_search(seen.begin(), seen.end(), o)) return {};
  }
  return seen;
}

}  // namespace handrig::stages
