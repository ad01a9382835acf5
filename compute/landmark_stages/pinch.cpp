#include "compute/landmark_stages/pinch.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>
#include <string>
#include <vector>

#include <spdlog/spdlog.h>

#include "compute/frame.h"
#include "compute/landmark_stages/contact_web.h"
#include "compute/moments.h"

namespace handrig::stages {

namespace {

struct Segment {
  uint64_t e1 = 0, e2 = 0;  // the mesh edges its ends lie on (min << 32 | max)
  dvec3 p1{0.0}, p2{0.0};
};

// One closed piece of a level's iso-line: its length, centre and the radius of its narrower
// extent (a finger's section cut obliquely is an ellipse as wide as the finger).
struct Loop {
  double length = 0;
  dvec3 centre{0.0};
  double radius = 0;
};

uint64_t EdgeKey(uint32_t a, uint32_t b) { return a < b ? (uint64_t(a) << 32 | b) : (uint64_t(b) << 32 | a); }

std::vector<Loop> LoopsOf(const std::vector<Segment>& segs) {
  std::vector<uint32_t> parent(segs.size());
  std::iota(parent.begin(), parent.end(), 0u);
  auto find = [&](uint32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  std::vector<std::pair<uint64_t, uint32_t>> ends;
  ends.reserve(2 * segs.size());
  for (uint32_t i = 0; i < segs.size(); ++i) ends.emplace_back(segs[i].e1, i), ends.emplace_back(segs[i].e2, i);
  std::sort(ends.begin(), ends.end());
  for (size_t i = 1; i < ends.size(); ++i) {
    if (ends[i].first == ends[i - 1].first) parent[find(ends[i].second)] = find(ends[i - 1].second);
  }
  std::vector<int> slot(segs.size(), -1);
  std::vector<Loop> loops;
  std::vector<std::array<double, 10>> sums;
  for (uint32_t i = 0; i < segs.size(); ++i) {
    const uint32_t r = find(i);
    if (slot[r] < 0) {
      slot[r] = static_cast<int>(loops.size());
      loops.emplace_back();
      sums.emplace_back();
      sums.back().fill(0.0);
    }
    Loop& l = loops[slot[r]];
    const double len = glm::length(segs[i].p2 - segs[i].p1);
    l.length += len;
    l.centre += 0.5 * len * (segs[i].p1 + segs[i].p2);
    AddToMomentSums(sums[slot[r]].data(), 0.5 * (segs[i].p1 + segs[i].p2));
  }
  for (size_t k = 0; k < loops.size(); ++k) {
    if (loops[k].length > 0) loops[k].centre /= loops[k].length;
    if (sums[k][0] >= 6) {
      const PrincipalAxes pa = PrincipalAxesOf(MomentsFromSums(sums[k].data()));
      loops[k].radius = std::sqrt(2.0) * pa.sigma[1];  // points around a circle of radius r: r^2/2 per axis
    }
  }
  return loops;
}

// The line through a branch's section centres (least squares in the level), pointing up the
// levels (towards the pad).
bool FitLine(const std::vector<std::pair<double, dvec3>>& pts, dvec3* mean, dvec3* dir) {
  if (pts.size() < 4) return false;
  dvec3 m(0.0);
  double mk = 0;
  for (const auto& [k, c] : pts) m += c, mk += k;
  m /= double(pts.size());
  mk /= double(pts.size());
  dvec3 slope(0.0);
  for (const auto& [k, c] : pts) slope += (c - m) * (k - mk);
  if (glm::length(slope) <= 0) return false;
  *mean = m;
  *dir = glm::normalize(slope);
  return true;
}

}  // namespace

Pinch FindPinch(std::span<const float> framed, std::span<const uint32_t> indices, std::span<const float> norms,
                const PinchQuery& q) {
  Pinch out;
  const size_t n = framed.size() / 3;
  if (q.end_tip >= n || q.neighbour_tip >= n || norms.size() != n) return out;
  auto P = [&](uint32_t v) { return Framed(framed, v); };
  const double scale = std::max(50.0, q.hand_scale_mm);
  const float top = norms[q.end_tip];
  if (!(top > q.floor + 10)) return out;
  const std::vector<uint32_t> part = FreePartAbove(framed, indices, norms, q.end_tip, q.floor, 0.6 * scale, q.other_tips);
  if (part.size() < 100) return out;
  std::vector<uint8_t> in(n, 0);
  for (uint32_t v : part) in[v] = 1;
  // The level sets, 1 mm apart from 1 mm above the floor (the part's lowest triangles reach it).
  constexpr double kStepMm = 1.0;
  const double base = q.floor + 1.0;
  const long levels = static_cast<long>((top - base) / kStepMm) + 1;
  if (levels < 12) return out;
  std::vector<std::vector<Segment>> segs(levels);
  for (size_t t = 0; t + 2 < indices.size(); t += 3) {
    uint32_t v[3] = {indices[t], indices[t + 1], indices[t + 2]};
    if (v[0] >= n || v[1] >= n || v[2] >= n || !in[v[0]] || !in[v[1]] || !in[v[2]]) continue;
    std::sort(v, v + 3, [&](uint32_t a, uint32_t b) { return norms[a] < norms[b] || (norms[a] == norms[b] && a < b); });
    const double f0 = norms[v[0]], f1 = norms[v[1]], f2 = norms[v[2]];
    // Level h: a vertex at or above it is above (so every edge is cut the same way from both of
    // its triangles); the cut edges join the one or two vertices below to those above.
    const long k0 = std::max(0L, static_cast<long>(std::floor((f0 - base) / kStepMm)) + 1);
    const long k1 = std::min(levels - 1, static_cast<long>(std::floor((f2 - base) / kStepMm)));
    auto cut = [&](int a, int b, double h) {
      const double fa = norms[v[a]], fb = norms[v[b]];
      const double s = std::clamp((h - fa) / std::max(1e-12, fb - fa), 0.0, 1.0);
      return P(v[a]) + (P(v[b]) - P(v[a])) * s;
    };
    for (long k = k0; k <= k1; ++k) {
      const double h = base + k * kStepMm;
      if (!(f0 < h && h <= f2)) continue;
      Segment s;
      if (h <= f1) {  // v0 below
        s = {EdgeKey(v[0], v[1]), EdgeKey(v[0], v[2]), cut(0, 1, h), cut(0, 2, h)};
      } else {  // v0, v1 below
        s = {EdgeKey(v[0], v[2]), EdgeKey(v[1], v[2]), cut(0, 2, h), cut(1, 2, h)};
      }
      segs[k].push_back(s);
    }
  }
  // Per level the loops long enough to be a finger's section (a finger's radius is at least 4 %
  // of the hand's size: 2 pi r >= 0.25 of it; the pad's cap and skin relief make short ones).
  const double min_loop = 0.12 * scale;
  std::vector<std::vector<Loop>> big(levels);
  for (long k = 0; k < levels; ++k) {
    for (const Loop& l : LoopsOf(segs[k])) {
      if (l.length >= min_loop) big[k].push_back(l);
    }
  }
  if (spdlog::should_log(spdlog::level::debug)) {
    std::string row;
    for (long k = levels - 1; k >= 0; --k) row += std::to_string(big[k].size());
    spdlog::debug("pinch: finger-sized sections per level of the pad at norm {:.1f}, floor {:.1f} (top down, 1 mm): {}", top,
                  q.floor, row);
  }
  // Down from the pad's top: one section (at least 3 levels), then two for at least 5 levels.
  constexpr long kOne = 3, kTwo = 5;
  constexpr long kBranch = 10;  // levels below the split that give each finger's centre line
  long k = levels - 1;
  while (k >= 0 && big[k].empty()) --k;  // the pad's cap
  long ones = 0;
  while (k >= 0 && big[k].size() == 1) --k, ++ones;
  if (ones < kOne || k < kTwo - 1 || big[k].size() != 2) return out;
  for (long j = k; j > k - kTwo; --j) {
    if (big[j].size() != 2) return out;
  }
  const long split = k;
  // The two branches below the split, followed by their centres.
  std::array<std::vector<std::pair<double, dvec3>>, 2> branch, whole;  // the first kBranch levels; all down to the floor
  std::array<double, 2> radius_sum{}, length_sum{};
  for (k = split; k >= 0 && big[k].size() == 2; --k) {
    const Loop *a = &big[k][0], *b = &big[k][1];
    if (!whole[0].empty()) {
      const dvec3 c0 = whole[0].back().second, c1 = whole[1].back().second;
      if (glm::length(a->centre - c0) + glm::length(b->centre - c1) > glm::length(a->centre - c1) + glm::length(b->centre - c0)) {
        std::swap(a, b);
      }
    }
    whole[0].emplace_back(double(k), a->centre);
    whole[1].emplace_back(double(k), b->centre);
    if (k <= split - kBranch) continue;
    branch[0].emplace_back(double(k), a->centre);
    branch[1].emplace_back(double(k), b->centre);
    radius_sum[0] += a->radius, radius_sum[1] += b->radius;
    length_sum[0] += a->length, length_sum[1] += b->length;
  }
  std::array<dvec3, 2> mean, dir;
  if (!FitLine(branch[0], &mean[0], &dir[0]) || !FitLine(branch[1], &mean[1], &dir[1])) return out;
  const double count = double(branch[0].size());
  const std::array<double, 2> radius = {radius_sum[0] / count, radius_sum[1] / count};
  // Which branch is the thumb: the one across from the neighbouring finger (the index lies
  // beside the middle finger, the thumb opposes it from the side), by a clear margin (1.3 times
  // as far from the neighbour's line from the origin), and not clearly the narrower (a thumb's
  // distal phalanx is the widest of the hand's: 0.9 of the other allows for the index's oblique,
  // blended sections just below the pad). A finger taken for another is worse than a refusal.
  const dvec3 nb = P(q.neighbour_tip);
  const dvec3 nb_dir = glm::normalize(nb - q.origin);
  auto from_neighbour = [&](const dvec3& p) {
    const dvec3 d = p - q.origin;
    return glm::length(d - glm::dot(d, nb_dir) * nb_dir);
  };
  const std::array<double, 2> apart = {from_neighbour(mean[0]), from_neighbour(mean[1])};
  const int farther = apart[0] >= apart[1] ? 0 : 1;
  spdlog::debug("pinch: sections split in two at norm {:.1f} (pad top {:.1f}); branches: radius {:.1f} / {:.1f} mm, "
                "section length {:.0f} / {:.0f} mm, {:.1f} / {:.1f} mm from the neighbour's line",
                base + split * kStepMm, top, radius[0], radius[1], length_sum[0] / count, length_sum[1] / count, apart[0], apart[1]);
  if (apart[farther] < 1.3 * apart[1 - farther] || radius[farther] < 0.9 * radius[1 - farther]) {
    out.why_not = fmt::format("a pinch's two fingers below the fingertips' pad could not be told apart ({:.0f} and {:.0f} mm from the "
                              "neighbouring finger's line, {:.1f} and {:.1f} mm in radius)",
                              apart[farther], apart[1 - farther], radius[farther], radius[1 - farther]);
    return out;
  }
  const int th = farther, ix = 1 - farther;
  // The two fingers' centre lines must converge into the pad: they come closest up both fingers
  // and within a fingertip's reach of the pad's top (two fingers side by side, or a loop through
  // something else, do not). Lines nearly parallel meet nowhere.
  const dvec3 u = dir[th], w = dir[ix], r = mean[th] - mean[ix];
  const double b = glm::dot(u, w), d = glm::dot(u, r), e = glm::dot(w, r), den = 1.0 - b * b;
  if (den < std::pow(std::sin(20.0 * kPi / 180.0), 2)) {
    out.why_not = fmt::format("a pinch's two fingers run within {:.0f} degrees of each other below the fingertips' pad, so "
                              "their tips are nowhere in particular",
                              std::acos(std::min(1.0, std::abs(b))) * 180.0 / kPi);
    return out;
  }
  const double s_th = (b * e - d) / den, s_ix = (e - b * d) / den;
  const dvec3 p_th = mean[th] + s_th * u, p_ix = mean[ix] + s_ix * w;
  const dvec3 pad = P(q.end_tip);
  const double reach = 0.15 * scale;
  if (s_th <= 0 || s_ix <= 0 || glm::length(p_th - pad) > reach || glm::length(p_ix - pad) > reach) {
    out.why_not = fmt::format("a pinch's two fingers' lines meet {:.0f} and {:.0f} mm from the fingertips' pad, not in it",
                              glm::length(p_th - pad), glm::length(p_ix - pad));
    return out;
  }
  // The thumb's tip, pressed into the index's, lies where its own centre line leaves the pad: the
  // farthest point along the line among the pad's vertices within a third of its radius of it
  // (the index's surface closes over the tip within a few millimetres; the pad's top, the
  // highest point, lay 5-9 mm from both tips on IWER's pinch, the lines' meeting 12-15).
  const double out_split_level = base + split * kStepMm;
  auto exit_of = [&](int br, const dvec3& fallback) {
    const double near = std::max(1.5, radius[br] / 3.0);
    double best_s = -1e300;
    for (uint32_t v : part) {
      if (norms[v] < out_split_level) continue;
      const dvec3 dv = P(v) - mean[br];
      const double sv = glm::dot(dv, dir[br]);
      if (glm::length(dv - sv * dir[br]) > near) continue;
      best_s = std::max(best_s, sv);
    }
    return best_s > -1e299 ? mean[br] + best_s * dir[br] : fallback;
  };
  // The index reaches the pad curled: its sections below the split cut its middle phalanx, whose
  // line leaves the pad 8-12 mm from its tip (IWER's pinch), while the thumb's distal phalanx
  // runs into the pad along the level sets' normal. The tips touch: the index's is the thumb's.
  const dvec3 t_th = exit_of(th, p_th);
  const dvec3 t_ix = t_th;
  const dvec3 mid = 0.5 * (t_th + t_ix);
  double best[3] = {1e300, 1e300, 1e300};
  for (uint32_t v : part) {
    const dvec3 pv = P(v);
    const double dd[3] = {glm::length(pv - t_th), glm::length(pv - t_ix), glm::length(pv - mid)};
    if (dd[0] < best[0]) best[0] = dd[0], out.thumb_tip_vertex = v;
    if (dd[1] < best[1]) best[1] = dd[1], out.index_tip_vertex = v;
    if (dd[2] < best[2]) best[2] = dd[2], out.contact = v;
  }
  out.index_line.push_back(t_ix);
  for (const auto& c : whole[ix]) out.index_line.push_back(c.second);
  if (spdlog::should_log(spdlog::level::trace)) {
    for (size_t i = 0; i < whole[0].size(); ++i) {
      const dvec3 a = whole[ix][i].second, b = whole[th][i].second;
      spdlog::trace("pinch: level {:.0f}: index centre {:.1f} {:.1f} {:.1f}, thumb centre {:.1f} {:.1f} {:.1f}", base + whole[0][i].first, a.x, a.y, a.z, b.x, b.y, b.z);
    }
  }
  out.found = true;
  out.thumb_tip = t_th;
  out.index_tip = t_ix;
  out.thumb_centre = branch[th].front().second;
  out.index_centre = branch[ix].front().second;
  out.split_level = base + split * kStepMm;
  spdlog::debug("pinch: thumb tip {:.1f} {:.1f} {:.1f}, index tip {:.1f} {:.1f} {:.1f} ({:.1f} mm apart), {:.1f} / {:.1f} mm from the pad's top, "
                "{:.1f} / {:.1f} from where the lines meet",
                t_th.x, t_th.y, t_th.z, t_ix.x, t_ix.y, t_ix.z, glm::length(t_th - t_ix), glm::length(t_th - pad), glm::length(t_ix - pad),
                glm::length(t_th - p_th), glm::length(t_ix - p_ix));
  return out;
}

}  // namespace handrig::stages
