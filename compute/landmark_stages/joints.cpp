#include "compute/landmark_stages/joints.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include "compute/landmark_stages/anatomy.h"
#include "compute/landmark_stages/soft_peak.h"
#include "core/parallel_for.h"
#include "compute/peaks.h"

namespace handrig::stages {

namespace {
constexpr double kWholeSectionMm = 10.0;  // distance from a scan's end to its first section not cut obliquely
constexpr double kRatioMcpSpread = 0.17;  // sd of the MCP from the phalanx ratio alone, in proximal phalanx lengths
// A fused thumb's radius at its IP, in lengths of its distal phalanx as the hand's size gives it
// (seed 2024 of the second wide draw: 9.8 mm of 26.1; 0.3-0.45 changed its IP by 0.6 mm).
constexpr double kFusedThumbRadius = 0.375;
}  // namespace

JobCheck JointsJob::Validate() const {
  const size_t n = framed.size() / 3;
  if (JobCheck c = CheckPositions("framed", framed); !c) return c;
  if (indices.size() % 3 != 0) return {"indices: " + std::to_string(indices.size()) + ", not whole triangles"};
  if (!fingers) return {"fingers: none"};
  if (!axial) return {"axial: none"};
  if (!strategy) return {"strategy: none"};
  if (!output) return {"output: none"};
  if (JobCheck c = CheckFingerVertices("tips", tips, n); !c) return c;
  for (int f = 0; f < 5; ++f) {
    const FingerProfile& fp = (*fingers)[f];
    if (fp.bins < 3) {
      return {"fingers: finger " + std::to_string(f) + "'s profile has " + std::to_string(fp.bins) + " bins, not >= 3"};
    }
    if (fp.t_max.size() != fp.bins || fp.t_min.size() != fp.bins || fp.w_max.size() != fp.bins || fp.w_min.size() != fp.bins ||
        fp.count.size() != fp.bins) {
      return {"fingers: finger " + std::to_string(f) + "'s profile arrays are not one per bin (" + std::to_string(fp.bins) + ")"};
    }
  }
  if (fused_thumb_contact != UINT32_MAX && fused_thumb_contact >= n) {
    return {"fused_thumb_contact: vertex " + std::to_string(fused_thumb_contact) + " of " + std::to_string(n)};
  }
  if (pinch_contact != UINT32_MAX && pinch_contact >= n) {
    return {"pinch_contact: vertex " + std::to_string(pinch_contact) + " of " + std::to_string(n)};
  }
  return webs ? CheckFingerVertices("webs", *webs, n) : JobCheck{};
}

// Where the line through q along y meets triangle p0 p1 p2: barycentric in the xz plane, with
// half-open edges so that a line through an edge meets one of its two triangles.
static bool CrossingY(const dvec3& q, const dvec3& p0, const dvec3& p1, const dvec3& p2, double* y) {
  const double d = (p1.x - p0.x) * (p2.z - p0.z) - (p2.x - p0.x) * (p1.z - p0.z);
  if (d == 0) return false;
  const double u = ((q.x - p0.x) * (p2.z - p0.z) - (p2.x - p0.x) * (q.z - p0.z)) / d;
  const double v = ((p1.x - p0.x) * (q.z - p0.z) - (q.x - p0.x) * (p1.z - p0.z)) / d;
  if (u < 0 || v < 0 || u + v >= 1) return false;
  *y = p0.y + u * (p1.y - p0.y) + v * (p2.y - p0.y);
  return true;
}

void MoveMcpsInside(std::span<const float> framed, std::span<const uint32_t> indices,
                    std::array<std::array<dvec3, 4>, 5>& joints, std::vector<std::string>* notes) {
  if (indices.empty()) return;
  auto P = [&](uint32_t v) { return Framed(framed, v); };
  // The MCPs: joints[f][0] for the fingers, joints[0][1] for the thumb.
  std::array<dvec3*, 5> joint{};
  for (int f = 0; f < 5; ++f) joint[f] = f == 0 ? &joints[0][1] : &joints[f][0];
  // Where the line through each point along y (across the flat hand, so it does not leave through
  // the scan's cut at the forearm) crosses the surface: sorted, consecutive pairs bound the
  // stretches of the hand's inside along it.
  const size_t tris = indices.size() / 3;
  const unsigned threads = ResolveThreads(0);
  std::vector<std::array<std::vector<double>, 5>> found(threads);  // per thread (sorted below: no order dependence)
  // The box around the five points: a triangle whose x or z range misses it misses every one of
  // them, and most do (the MCPs lie in a band across the hand: 18 % of a generated 1M scan's
  // triangles pass). Tested in float on the stored coordinates: a float's conversion to double is
  // exact, so the same triangles pass.
  double qx_lo = 1e300, qx_hi = -1e300, qz_lo = 1e300, qz_hi = -1e300;
  for (const dvec3* q : joint) {
    qx_lo = std::min(qx_lo, q->x), qx_hi = std::max(qx_hi, q->x);
    qz_lo = std::min(qz_lo, q->z), qz_hi = std::max(qz_hi, q->z);
    if (!std::isfinite(q->x) || !std::isfinite(q->z)) qx_lo = qz_lo = -1e300, qx_hi = qz_hi = 1e300;  // no box: test all
  }
  const float* const fp = framed.data();
  ParallelFor(tris, threads, [&](size_t tb, size_t te, unsigned ti) {
    for (size_t t = tb; t < te; ++t) {
      const uint32_t i0 = indices[3 * t], i1 = indices[3 * t + 1], i2 = indices[3 * t + 2];
      const float fz0 = fp[3 * i0 + 2], fz1 = fp[3 * i1 + 2], fz2 = fp[3 * i2 + 2];
      if (std::max({fz0, fz1, fz2}) < qz_lo || std::min({fz0, fz1, fz2}) > qz_hi) continue;
      const float fx0 = fp[3 * i0], fx1 = fp[3 * i1], fx2 = fp[3 * i2];
      if (std::max({fx0, fx1, fx2}) < qx_lo || std::min({fx0, fx1, fx2}) > qx_hi) continue;
      const dvec3 p0 = P(i0), p1 = P(i1), p2 = P(i2);
      const double xlo = std::min({p0.x, p1.x, p2.x}), xhi = std::max({p0.x, p1.x, p2.x});
      const double zlo = std::min({p0.z, p1.z, p2.z}), zhi = std::max({p0.z, p1.z, p2.z});
      for (int f = 0; f < 5; ++f) {
        const dvec3 q = *joint[f];
        double y;
        if (q.x < xlo || q.x > xhi || q.z < zlo || q.z > zhi || !CrossingY(q, p0, p1, p2, &y)) continue;
        found[ti][f].push_back(y);
      }
    }
  });
  for (int f = 0; f < 5; ++f) {
    std::vector<double> c;
    for (const auto& per_thread : found) c.insert(c.end(), per_thread[f].begin(), per_thread[f].end());
    if (c.size() < 2 || c.size() % 2) continue;  // no closed stretch to hold it in
    std::sort(c.begin(), c.end());
    dvec3& q = *joint[f];
    // The stretch that holds the point, or the nearest one.
    size_t best = 0;
    double best_d = 1e300;
    for (size_t k = 0; k + 1 < c.size(); k += 2) {
      const double d = q.y < c[k] ? c[k] - q.y : q.y > c[k + 1] ? q.y - c[k + 1] : 0.0;
      if (d < best_d) best_d = d, best = k;
    }
    // A finger's MCP centre sits at 55 % of the hand's depth there from the palmar skin (-y): the
    // metacarpal head lies under a thin dorsal cover and above the palmar pad and flexor tendons
    // (the generator's and IWER's joints both sit at 0.50-0.56; continued from the finger's line
    // the MCP came out at 0.67-0.75, the dorsal silhouette rising towards the knuckle). The thumb
    // is held at least 30 % of the depth in from either skin: a clamp, so that a point near the
    // skin moves continuously with it instead of jumping in once it crosses it.
    const double lo = c[best], hi = c[best + 1], margin = 0.3 * (hi - lo);
    const double y = f == 0 ? std::clamp(q.y, lo + margin, hi - margin) : lo + 0.55 * (hi - lo);
    if (best_d > 0) {
      if (notes) notes->push_back(FingerPhrase(f) + "'s MCP continued from the finger's line lay outside the surface and was moved in");
    }
    q.y = y;
  }
}

void JointsJob::Run() const {
  JointsOutput& out = *output;
  auto P = [&](uint32_t v) { return Framed(framed, v); };
  auto note = [&](const std::string& s) {
    if (notes) notes->push_back(s);
  };
  auto& joints = out.joints;
  // Where the tips' refinement along the distal phalanx starts (the DIP, the thumb's IP centre).
  std::array<dvec3, 5> tip_from{};
  dvec3& wrist = out.wrist;
  out.tips = tips;
  out.wrist_from_proportions = false;
  // The wrist's centre is that of the hand's section there. Within a few mm of the scan's end
  // the section is cut obliquely (the cut is not square to the hand's axis) and lacks part of its
  // ring, which shifts its centre by up to 8 mm: the centre then comes from the first whole
  // section, 10 mm distal of the end, the wrist staying at its own z.
  auto wrist_at = [&](double z) {
    dvec3 c = WristCentre(framed, *axial, std::max(z, proximal_z + kWholeSectionMm));
    c.z = z;
    return c;
  };
  wrist = wrist_at(knee_z);
  auto touching = [&](int f) { return free_parts && !(*free_parts)[f].empty(); };
  // The thumb last: where it is fused along the index, the index's joints tell which side of the
  // thumb's profile is the index's skin.
  for (const int f : {1, 2, 3, 4, 0}) {
    FingerProfile& fp = (*fingers)[f];
    const ProfileAxis& ax = fp.axis;
    const uint32_t bins = fp.bins;
    const double ds = (ax.s_max - ax.s_min) / bins;
    const dvec3 tip = tip_points ? (*tip_points)[f] : P(out.tips[f]);
    const dvec3 o(ax.origin), a(ax.axis), t(ax.t_dir), w(ax.w_dir);
    const double s_tip = glm::dot(tip - o, a);
    const double line = std::max(1.0, s_tip);
    auto s_of = [&](int b) { return ax.s_min + (b + 0.5) * ds; };
    // A thumb fused along the index lies against the index's side with its tip at about the
    // index's PIP: the index's skin fills its profile on the side towards it (from the tip
    // across to the index's centre line, perpendicular to the thumb's line), so neither that
    // silhouette nor a crease between the two sides is the thumb's.
    const bool fused = f == 0 && fused_thumb_contact != UINT32_MAX;
    double away_t = 0, away_w = 0;  // from the index towards the thumb, in the profile's (t, w)
    if (fused) {
      // The index's centre line nearest the thumb's tip: its proximal phalanx, MCP to PIP.
      const dvec3 m = joints[1][0], pip = joints[1][2];
      const double u = std::clamp(glm::dot(tip - m, pip - m) / std::max(1e-9, glm::dot(pip - m, pip - m)), 0.0, 1.0);
      const dvec3 d = tip - (m + u * (pip - m));
      away_t = glm::dot(d, t);
      away_w = glm::dot(d, w);
    }
    const bool away_in_t = std::abs(away_t) >= std::abs(away_w);
    auto bin_of = [&](double s) { return std::clamp(static_cast<int>((s - ax.s_min) / ds), 0, static_cast<int>(bins) - 1); };

    // Finger norm along the Finger boundary: dorsal D(s) = t_max and palmar P(s) = -t_min, the
    // distances of the two silhouettes from the finger's line. Joints are where the palmar skin
    // dips (flexion creases) and the dorsal skin bulges (knuckles): local extrema of the Finger
    // norm, made robust by comparing each side with its own trend (5 mm) after light smoothing.
    // A bin is usable when it holds a fair share of a section's vertices (as the finger's free
    // part has them: the palm's sections hold many more).
    std::vector<uint32_t> nonzero;
    for (uint32_t b = 0; b < bins; ++b) {
      const double sb = ax.s_min + (b + 0.5) * ds;
      if (fp.count[b] && sb > s_tip - 0.8 * line && sb < s_tip - 0.1 * line) nonzero.push_back(fp.count[b]);
    }
    uint32_t median = 0;
    if (!nonzero.empty()) {
      std::nth_element(nonzero.begin(), nonzero.begin() + nonzero.size() / 2, nonzero.end());
      median = nonzero[nonzero.size() / 2];
    }
    const uint32_t min_count = std::max<uint32_t>(6, median / 4);
    std::vector<uint8_t> ok(bins);
    std::vector<float> dors(bins), palm(bins);
    for (uint32_t b = 0; b < bins; ++b) {
      ok[b] = fp.count[b] >= min_count;
      dors[b] = ok[b] ? fp.t_max[b] : 0;
      palm[b] = ok[b] ? -fp.t_min[b] : 0;
    }
    std::vector<uint8_t> ok1, ok2;
    const auto d_fine = SmoothMissing(dors, ok, static_cast<float>(0.6 / ds), false, &ok1);
    const auto p_fine = SmoothMissing(palm, ok, static_cast<float>(0.6 / ds), false, &ok1);
    const auto d_trend = SmoothMissing(dors, ok, static_cast<float>(5.0 / ds), false, &ok2);
    const auto p_trend = SmoothMissing(palm, ok, static_cast<float>(5.0 / ds), false, &ok2);
    std::vector<float> cue(bins, 0.0f);
    std::vector<uint8_t> cue_ok(bins, 0);
    for (uint32_t b = 0; b < bins; ++b) {
      cue_ok[b] = ok1[b] && ok2[b];
      if (cue_ok[b]) cue[b] = (d_fine[b] - d_trend[b]) - (p_fine[b] - p_trend[b]);  // knuckle height + crease depth
    }
    // Where an extremum of the cue lies, between bins: the vertex of the parabola through it and
    // its neighbours, so that a peak shared by two bins moves continuously with the surface.
    auto cue_s = [&](int b) {
      const double l = cue[b - 1], c = cue[b], r = cue[b + 1], den = l - 2.0 * c + r;
      const double off = den < -1e-12 ? std::clamp(0.5 * (l - r) / den, -0.5, 0.5) : 0.0;
      return s_of(b) + off * ds;
    };
    // The cue's extrema in [lo, hi] above the 0.15 mm noise floor: their strength (the largest;
    // < 0 when there is none) and their position, a soft arg-max (extrema within ~0.05 mm of the
    // strongest share the position), so that two nearly equal creases do not make the joint jump
    // from one to the other when a few micrometres of noise swap their order. The strength is the
    // extremum's height above the trend or its prominence, whichever is less, faded to the floor
    // across the window's edges (5 % of its width either side), so that an extremum crossing an
    // edge moves the joint continuously.
    struct Cue {
      double s = 0, strength = -1;
    };
    // How far a maximum of the cue rises above the higher of the two lowest points that separate
    // it from higher cue (or the profile's usable end) on either side: a ripple on a slope rises
    // little and fades out as it flattens, so it counts for little and never jumps away.
    auto prominence = [&](int b) {
      double side_min[2] = {cue[b], cue[b]};
      for (int d = 0; d < 2; ++d) {
        const int step = d ? 1 : -1;
        for (int k = b + step; k >= 0 && k < static_cast<int>(bins) && cue_ok[k] && cue[k] <= cue[b]; k += step) {
          side_min[d] = std::min<double>(side_min[d], cue[k]);
        }
      }
      return cue[b] - std::max(side_min[0], side_min[1]);
    };
    auto best_cue = [&](double lo, double hi) {
      std::vector<std::pair<double, double>> peaks;  // (strength, position)
      const double fade = 0.05 * (hi - lo);
      for (int b = 1; b + 1 < static_cast<int>(bins); ++b) {
        const double sb = s_of(b);
        if (sb < lo - fade || sb > hi + fade || !cue_ok[b] || !cue_ok[b - 1] || !cue_ok[b + 1]) continue;
        if (cue[b] >= cue[b - 1] && cue[b] > cue[b + 1] && cue[b] > 0.15f) {
          const double sp = cue_s(b);
          const double edge = FlatWindow(std::max(lo - sp, sp - hi), -fade, fade);
          const double strength = 0.15 + (std::min<double>(cue[b], prominence(b)) - 0.15) * edge;
          if (strength > 0.15) peaks.emplace_back(strength, sp);
        }
      }
      Cue out;
      if (peaks.empty()) return out;
      for (const auto& p : peaks) out.strength = std::max(out.strength, p.first);
      double sum = 0, ws = 0;
      for (const auto& [v, sp] : peaks) {
        const double wgt = std::exp((v - out.strength) / 0.05);
        sum += wgt * sp;
        ws += wgt;
      }
      out.s = sum / ws;
      return out;
    };
    // A joint from its cue, weighted by the cue's strength against the prior: a cue just above
    // the noise floor moves the joint only a little from the prior, so that noise which lifts a
    // cue over the floor or drops it moves the joint continuously. `weight` (0..1) says how much
    // the cue decided.
    auto placed = [&](const Cue& c, double prior, double* weight) {
      *weight = c.strength > 0 ? std::clamp((c.strength - 0.15) / 0.25, 0.0, 1.0) : 0.0;
      return prior + *weight * (c.s - prior);
    };
    // Where the webs put a finger's MCP along its line, for a proximal phalanx `pp` long: each web
    // lies kWebAboveMcp of it distal of the MCP (nothing for the thumb, or without webs).
    auto mcp_by_webs = [&](double pp) -> std::optional<double> {
      if (!webs || f == 0) return std::nullopt;
      double sum = 0;
      int n = 0;
      for (int k = 0; k < 2; ++k) {
        if (kWebAboveMcp[f][k] <= 0) continue;
        sum += glm::dot(P((*webs)[f][k]) - o, a) - kWebAboveMcp[f][k] * pp;
        ++n;
      }
      return n ? std::optional<double>(sum / n) : std::nullopt;
    };
    std::array<double, 3> weight{};
    // Joint positions along the finger (s), proximal first: [0] MCP (thumb CMC), [1] PIP (thumb
    // MCP), [2] DIP (thumb IP).
    std::array<double, 3> sj{};
    double s_ip_cue = 0;  // the thumb's IP by its profile's cue
    if (f > 0) {
      // DIP and PIP: creases/knuckles within windows around the anatomical priors, measured
      // from the tip by the phalanges' lengths for this hand's size (not as fractions of the
      // line to the roots, whose height varies with the spread: adducted fingers raise the webs).
      const double dp = kDistalLength[f] * hand_scale, mp = kMiddleLength[f] * hand_scale;
      const double s_dip_prior = s_tip - dp;
      sj[2] = placed(best_cue(s_tip - 1.5 * dp, s_tip - 0.6 * dp), s_dip_prior, &weight[2]);
      // The PIP's window also lies within reach of the MCP the webs place (see below): a proximal
      // phalanx of 0.7-1.3 times this hand's (0.5-1.5 where the finger touches a neighbour and its
      // webs are only where the contact ends), so that a strong crease far out of place is not
      // taken for the PIP where the DIP alone would allow it.
      double pip_lo = std::min(sj[2], s_dip_prior) - 1.45 * mp, pip_hi = std::max(sj[2], s_dip_prior) - 0.55 * mp;
      double pip_prior = sj[2] - mp;
      if (const auto s_webs = mcp_by_webs(kProximalToMiddle[f] * mp)) {
        const double pp_prior = kProximalToMiddle[f] * mp, reach = touching(f) ? 0.5 : 0.3;
        // Its prior too: a middle phalanx from the DIP (its spread between hands and the DIP's own
        // error, ~3 mm) and a proximal phalanx from the webs' MCP (the webs' spread and the
        // phalanx's, ~0.15 of it; 0.2 touching), weighed by their variances.
        const double var_dip = 9.0, sd_webs = (touching(f) ? 0.2 : 0.15) * pp_prior, var_webs = sd_webs * sd_webs;
        pip_prior += var_dip / (var_dip + var_webs) * (*s_webs + pp_prior - pip_prior);
        const double lo = std::max(pip_lo, *s_webs + (1.0 - reach) * pp_prior), hi = std::min(pip_hi, *s_webs + (1.0 + reach) * pp_prior);
        // Where the two disagree the window keeps 0.3 middle phalanges about the middle of their
        // overlap (or gap), so that it narrows and moves continuously as the webs move.
        const double mid = 0.5 * (lo + hi), half = std::max(0.5 * (hi - lo), 0.15 * mp);
        pip_lo = mid - half;
        pip_hi = mid + half;
        pip_prior = std::clamp(pip_prior, pip_lo, pip_hi);
      }
      spdlog::trace("finger {} PIP window {:.2f} .. {:.2f}, prior {:.2f} (DIP {:.2f}, middle phalanx {:.2f})", f, pip_lo, pip_hi,
                    pip_prior, sj[2], mp);
      sj[1] = placed(best_cue(pip_lo, pip_hi), pip_prior, &weight[1]);
      // MCP: under the palm the skin shows it poorly (the knuckle is broad, the palmar side is
      // the palm's); its distance from the PIP follows the middle phalanx by the published
      // proximal/middle phalanx ratio.
      sj[0] = sj[1] - kProximalToMiddle[f] * (sj[2] - sj[1]);
    } else {
      // Thumb: IP crease near its prior; MCP from the IP by the proximal/distal ratio, refined
      // by the MCP crease nearby; CMC from the MCP by the metacarpal/proximal ratio.
      const double dp = kDistalLength[0] * hand_scale;
      const double s_ip_prior = s_tip - dp;
      // Fused along the index, the profile's cue mixes the index's skin with the thumb's (the
      // index's dorsal silhouette ending read as a crease 5 mm from the IP): the prior.
      double cue_weight = 0;
      s_ip_cue = placed(best_cue(s_tip - 1.25 * dp, s_tip - 0.75 * dp), s_ip_prior, &cue_weight);
      sj[2] = fused ? s_ip_prior : s_ip_cue;
      if (!fused) weight[2] = cue_weight;
      const double pp_prior = kThumbProximalToDistal * dp;
      const double pp = std::clamp(kThumbProximalToDistal * (s_tip - sj[2]), 0.8 * pp_prior, 1.25 * pp_prior);
      const double s_mcp_ratio = sj[2] - pp;
      sj[1] = fused ? s_mcp_ratio : placed(best_cue(s_mcp_ratio - 0.15 * pp, s_mcp_ratio + 0.15 * pp), s_mcp_ratio, &weight[1]);
      sj[0] = sj[1] - kThumbMetacarpalToProximal * (sj[2] - sj[1]);
    }

    // Centres inside the finger (bones pivot there, not on the skin).
    // Free part of the finger: midway between the silhouettes, averaged over +-2 bins.
    auto section_centre = [&](double s, double* tc, double* wc) {
      const int b0 = bin_of(s);
      double st = 0, sw = 0;
      int n = 0;
      for (int k = -2; k <= 2; ++k) {
        const int bb = b0 + k;
        if (bb < 0 || bb >= static_cast<int>(bins) || !ok[bb]) continue;
        st += 0.5 * (fp.t_max[bb] + fp.t_min[bb]);
        sw += 0.5 * (fp.w_max[bb] + fp.w_min[bb]);
        ++n;
      }
      *tc = n ? st / n : 0;
      *wc = n ? sw / n : 0;
    };
    // A fused thumb's centre: its radius in from its own side's silhouette, the side away from
    // the index (across the other way the section's middle, as for any finger).
    const double fused_radius = kFusedThumbRadius * kDistalLength[0] * hand_scale;
    auto centre_at = [&](double s) {
      double tc = 0, wc = 0;
      section_centre(s, &tc, &wc);
      if (fused) {
        const std::vector<float>& side = away_in_t ? (away_t < 0 ? fp.t_min : fp.t_max) : (away_w < 0 ? fp.w_min : fp.w_max);
        const double inward = (away_in_t ? away_t : away_w) < 0 ? fused_radius : -fused_radius;
        const int b0 = bin_of(s);
        double sum = 0;
        int n = 0;
        for (int k = -2; k <= 2; ++k) {
          const int bb = b0 + k;
          if (bb < 0 || bb >= static_cast<int>(bins) || !ok[bb]) continue;
          sum += side[bb];
          ++n;
        }
        if (n) (away_in_t ? tc : wc) = sum / n + inward;
      }
      return o + s * a + tc * t + wc * w;
    };
    // The direction of the back of the finger over [s_lo, s_hi], in the finger's (axis, t) plane:
    // the dorsal silhouette is the finger's own skin right up to the knuckle, while the palmar
    // one turns into the web and the palm.
    auto dorsal_direction = [&](double s_lo, double s_hi, const std::vector<float>& silhouette) {
      double n = 0, ms = 0, mt = 0;
      for (uint32_t bb = 0; bb < bins; ++bb) {
        const double sb = s_of(bb);
        if (sb < s_lo || sb > s_hi || !ok[bb]) continue;
        n += 1;
        ms += sb;
        mt += silhouette[bb];
      }
      if (n < 4) return a;
      ms /= n;
      mt /= n;
      double sxx = 0, sxt = 0;
      for (uint32_t bb = 0; bb < bins; ++bb) {
        const double sb = s_of(bb);
        if (sb < s_lo || sb > s_hi || !ok[bb]) continue;
        sxx += (sb - ms) * (sb - ms);
        sxt += (sb - ms) * (silhouette[bb] - mt);
      }
      return glm::normalize(a + (sxx > 1e-9 ? sxt / sxx : 0.0) * t);
    };
    if (f > 0) {
      const dvec3 pip = centre_at(sj[1]), dip = centre_at(sj[2]);
      // MCP under the palm: from the PIP back along the proximal phalanx, by the phalanx ratio
      // times the middle phalanx's length. Flexion tilts the phalanx within the finger's (axis,
      // t) plane; that tilt comes from the dorsal/palmar silhouettes' centre line, which
      // neighbours cannot disturb (they lie beside the finger, not above or below it).
      auto in_plane = [&](const dvec3& v) { return v - glm::dot(v, w) * w; };
      // The ratio multiplies any error of the middle phalanx by 1.6-1.7: keep the result within
      // 12 % of the proximal phalanx this hand's size predicts.
      const double pp_prior = kProximalToMiddle[f] * kMiddleLength[f] * hand_scale;
      const double pp = std::clamp(kProximalToMiddle[f] * glm::length(in_plane(dip - pip)), 0.88 * pp_prior, 1.12 * pp_prior);
      const double s_lo = sj[1] - 0.75 * pp, s_hi = sj[1] - 0.15 * pp;
      dvec3 dir = dorsal_direction(s_lo, s_hi, fp.t_max);
      if (glm::dot(dir, a) < std::cos(45.0 * kPi / 180.0)) dir = a;
      // The webs say where the MCP lies independently of the PIP and DIP: each lies a share of the
      // proximal phalanx distal of it (kWebAboveMcp, spread kWebAboveMcpSpread, 0.09-0.18),
      // while the ratio above carries the spread of the phalanx ratio and any error of the middle
      // phalanx (kRatioMcpSpread of the phalanx). The two weigh in by their variances; where fingers touch,
      // their webs are only where the contact ends (~0.15).
      double length = pp;
      fp.mcp_from_webs = 0;
      fp.mcp_sd = kRatioMcpSpread;
      if (const auto s_webs_opt = mcp_by_webs(pp)) {
        const double along = glm::dot(dir, a);
        if (along > 0.5) {
          const double s_ratio = glm::dot(pip - pp * dir - o, a), s_webs = *s_webs_opt;
          const double sd_webs = touching(f) ? std::max(0.15, kWebAboveMcpSpread[f]) : kWebAboveMcpSpread[f];
          const double var_ratio = kRatioMcpSpread * kRatioMcpSpread, var_webs = sd_webs * sd_webs;
          fp.mcp_from_webs = var_ratio / (var_ratio + var_webs);
          fp.mcp_sd = std::sqrt(var_ratio * var_webs / (var_ratio + var_webs));
          const double s_mcp = s_ratio + fp.mcp_from_webs * (s_webs - s_ratio);
          length = std::clamp((glm::dot(pip - o, a) - s_mcp) / along, 0.75 * pp_prior, 1.25 * pp_prior);
          spdlog::trace("finger {} MCP along its line: {:.2f} by the phalanx ratio, {:.2f} by the webs{}", f, s_ratio, s_webs,
                        touching(f) ? " (touching)" : "");
        }
      }
      joints[f][0] = pip - length * dir;
      joints[f][1] = pip;
      joints[f][2] = dip;
      sj[0] = glm::dot(joints[f][0] - o, a);
    } else {
      const dvec3 ip = centre_at(sj[2]);
      // A fused thumb's tip is refined from its section's middle, as before the IP was placed on
      // its own side: from there the tips came out 0.9-3.2 mm off on the six such hands looked at,
      // from the IP 1.7-4.6.
      if (fused) {
        double tc = 0, wc = 0;
        section_centre(s_ip_cue, &tc, &wc);
        tip_from[f] = o + s_ip_cue * a + tc * t + wc * w;
      } else {
        tip_from[f] = ip;
      }
      auto in_plane = [&](const dvec3& v) { return v - glm::dot(v, w) * w; };
      const double pp = kThumbProximalToDistal * glm::length(in_plane(tip - ip));
      const double s_lo = sj[2] - 0.75 * pp, s_hi = sj[2] - 0.15 * pp;
      // A fused thumb's back may be the index's: the silhouette on its own side, or the line.
      dvec3 dir = !fused ? dorsal_direction(s_lo, s_hi, fp.t_max)
                  : away_in_t ? dorsal_direction(s_lo, s_hi, away_t < 0 ? fp.t_min : fp.t_max) : a;
      if (glm::dot(dir, a) < std::cos(45.0 * kPi / 180.0)) dir = a;  // an implausible bend: trust the axis
      dvec3 mcp = ip - pp * dir;
      const double shift = sj[1] - glm::dot(mcp - o, a);
      // Onto the MCP crease, as far as it is one and lies near (fading out from 15 to 25 % of the phalanx).
      mcp += weight[1] * FlatWindow(std::abs(shift), 0.15 * pp, 0.25 * pp) * shift * a;
      joints[f][1] = mcp;
      joints[f][2] = ip;
      joints[f][0] = mcp;  // placeholder: the CMC needs the wrist, placed below
      sj[1] = glm::dot(mcp - o, a);
    }
    spdlog::trace("finger {} joints along its line: tip {:.2f}, {:.2f} {:.2f} {:.2f} (cue weights {:.2f} {:.2f} {:.2f})", f, s_tip, sj[2], sj[1],
                  sj[0], weight[2], weight[1], weight[0]);
    for (int j = 0; j < 3; ++j) {
      fp.joint_s[j] = static_cast<float>(sj[j]);
      fp.from_profile[j] = weight[j] >= 0.5;  // the cue decided more than the prior
    }
    fp.joint_s[3] = static_cast<float>(s_tip);
    joints[f][3] = tip;
  }

  // A pinch's index is curled onto the thumb: its profile along a straight line from the tip
  // shows no phalanges. Its joints lie along its own centre line (the tip, then the centres of its
  // sections by the Hand norm's level sets, down to its web) at the phalanges' lengths for this
  // hand's size, continued past the last section along the centre line's last 5 mm.
  if (pinch_index_line && pinch_index_line->size() >= 6) {
    const std::vector<dvec3>& line = *pinch_index_line;
    const double dp = kDistalLength[1] * hand_scale, mp = kMiddleLength[1] * hand_scale, pp = kProximalToMiddle[1] * mp;
    const double at[3] = {dp + mp + pp, dp + mp, dp};  // MCP, PIP, DIP from the tip
    double walked = 0;
    size_t seg = 0;
    std::array<dvec3, 3> placed;
    std::array<bool, 3> done{};
    for (; seg + 1 < line.size(); ++seg) {
      const double l = glm::length(line[seg + 1] - line[seg]);
      for (int j = 0; j < 3; ++j) {
        if (!done[j] && walked + l >= at[j]) {
          placed[j] = line[seg] + (line[seg + 1] - line[seg]) * ((at[j] - walked) / std::max(1e-9, l));
          done[j] = true;
        }
      }
      walked += l;
    }
    // Past the last section: along the direction of its last 5 mm.
    const dvec3 end = line.back();
    size_t back = line.size() - 1;
    while (back > 0 && glm::length(end - line[back]) < 5.0) --back;
    const dvec3 last_dir = glm::length(end - line[back]) > 1e-6 ? glm::normalize(end - line[back]) : dvec3(0.0);
    for (int j = 0; j < 3; ++j) {
      if (!done[j]) placed[j] = end + (at[j] - walked) * last_dir;
      joints[1][j] = placed[j];
      (*fingers)[1].from_profile[j] = false;
      // Along its centre line, not its straight line (a curled finger's joints project out of order).
      (*fingers)[1].joint_s[j] = static_cast<float>((*fingers)[1].joint_s[3] - at[j]);
    }
    spdlog::debug("pinch: the index's centre line {} points, {:.1f} mm; MCP PIP DIP at {:.1f} {:.1f} {:.1f} mm from the tip; line end {:.1f} {:.1f} {:.1f}",
                  line.size(), walked, at[0], at[1], at[2], end.x, end.y, end.z);
    note("a pinch's index: its joints were placed along its centre line by the hand's proportions");
  }
  MoveMcpsInside(framed, indices, joints, notes);

  // The wrist: two estimates, weighed by their variances. The knee of the breadth, where the hand
  // narrows, is measured (within kKneeSd on generated hands with forearm beyond it); the hand's
  // proportions (the wrist about 0.97 middle-finger lengths, MCP to tip, proximal of the middle
  // MCP) multiply the phalanges' errors and the proportions' spread (kProportionsSd: the
  // generator's tuning hands with every bone +-12 %; the IWER and WebXR skeletons' wrists 3-8 mm
  // from it). Either/or let a good knee 14 mm from a short stub's end be overridden by a
  // proportions estimate 18 mm off (seed 1010); weighed, the knee keeps 88 % of the say.
  // A knee among the partial sections at the scan's end (within kPartialEndMm: a scan cut or
  // closed at the knee) may be no narrowing but the end itself: where it then disagrees with the
  // proportions by more than their spreads allow (8-16 mm, fading) the proportions take over.
  // Every weight fades rather than switches, so that a few micrometres of noise move the wrist,
  // and the thumb's CMC placed from it, continuously.
  {
    constexpr double kKneeSd = 3.0, kProportionsSd = 8.0, kPartialEndMm = 12.0;
    const dvec3 mcp = joints[2][0], tip = joints[2][3];
    const dvec3 dir = glm::normalize(mcp - wrist);
    const dvec3 anatomical = mcp - kWristToMcpPerFinger * glm::length(tip - mcp) * dir;
    const double mismatch = std::abs(anatomical.z - knee_z);
    const double var_knee = kKneeSd * kKneeSd, var_proportions = kProportionsSd * kProportionsSd;
    const double by_variances = var_knee / (var_knee + var_proportions);
    const double at_end = (1.0 - FlatWindow(mismatch, 8.0, 16.0)) * FlatWindow(knee_z - proximal_z, 0.5 * kPartialEndMm, kPartialEndMm);
    const double proportions = by_variances + at_end * (1.0 - by_variances);
    if (at_end >= 0.5) {
      char buf[160];
      std::snprintf(buf, sizeof(buf), "the wrist was placed by the hand's proportions: the narrowing of the scan "
                    "(%.0f mm away) is not where a wrist would be", mismatch);
      note(buf);
      out.wrist_from_proportions = true;
    }
    wrist = wrist_at(knee_z + proportions * (anatomical.z - knee_z));
  }

  // Thumb CMC: the metacarpal runs from the MCP towards the trapezium, which sits radial and
  // palmar of the wrist's centre near the carpus (anatomical position scaled to the hand); its
  // length is the metacarpal's share of the hand length.
  {
    const dvec3 mcp = joints[0][1];
    const double hand_length = glm::length(joints[2][3] - wrist);
    const double radial = (mcp.x - wrist.x) >= 0 ? 1.0 : -1.0;
    const dvec3 trapezium = wrist + hand_length * dvec3(0.10 * radial, -0.054, 0.076);
    joints[0][0] = mcp + kThumbMetacarpalShare * hand_length * glm::normalize(trapezium - mcp);
    const ProfileAxis& ax = (*fingers)[0].axis;
    (*fingers)[0].joint_s[0] = glm::dot(joints[0][0] - dvec3(ax.origin), dvec3(ax.axis));
  }

  // Default mode: the tip is the extreme point along the distal phalanx, not the point farthest
  // from the origin (they differ by up to a few mm on spread fingers). A vertex counts for the
  // finger whose distal axis it is nearest to, so a longer neighbour lying alongside never lends
  // its tip.
  if (strategy->tips_along_distal_phalanx) {
    std::array<dvec3, 5> dip{}, dir{};
    std::array<double, 5> reach{};
    for (int f = 0; f < 5; ++f) {
      dip[f] = f == 0 ? tip_from[0] : joints[f][2];
      // The distal phalanx's axis: from the DIP (IP) centre to the section centre near the tip.
      const FingerProfile& fp = (*fingers)[f];
      const ProfileAxis& ax = fp.axis;
      const double ds = (ax.s_max - ax.s_min) / fp.bins;
      const double s_near = fp.joint_s[3] - 0.35 * (fp.joint_s[3] - fp.joint_s[2]);
      const int bn = std::clamp(static_cast<int>((s_near - ax.s_min) / ds), 0, static_cast<int>(fp.bins) - 1);
      dir[f] = glm::normalize(joints[f][3] - dip[f]);
      // The middle phalanx's line (the thumb's proximal) continued: the distal phalanx bends
      // little from it, and it does not lean towards a neighbour the tip region is fused with.
      const dvec3 along_middle = glm::normalize(dip[f] - joints[f][1]);
      if (fp.count[bn] >= 3) {
        const dvec3 near_centre = dvec3(ax.origin) + s_near * dvec3(ax.axis) +
                                  0.5 * double(fp.t_max[bn] + fp.t_min[bn]) * dvec3(ax.t_dir) +
                                  0.5 * double(fp.w_max[bn] + fp.w_min[bn]) * dvec3(ax.w_dir);
        // Unless the section leans (a fused neighbour's side in it): then the line to the tip.
        if (glm::length(near_centre - dip[f]) > 2.0 &&
            glm::dot(glm::normalize(near_centre - dip[f]), dir[f]) > std::cos(12.0 * kPi / 180.0)) {
          dir[f] = glm::normalize(near_centre - dip[f]);
        } else {
          dir[f] = along_middle;
        }
      }
      reach[f] = glm::length(joints[f][3] - dip[f]) + 10.0;
    }
    constexpr double kTipReachMm = 4.0;  // from the Hand-norm tip
    constexpr double kTipAxisMm = 5.0;   // from the distal axis: the apex, not a seam rising beside it
    std::array<dvec3, 5> norm_tip;
    for (int f = 0; f < 5; ++f) norm_tip[f] = tip_points ? (*tip_points)[f] : P(out.tips[f]);
    std::array<double, 5> best;
    best.fill(-1e30);
    std::array<uint32_t, 5> best_v = out.tips;
    const size_t n = framed.size() / 3;
    // Soft tips: per finger the vertices it owns near its tip, their extent along the axis, and
    // a smooth window for the distance from the axis.
    std::array<std::vector<uint32_t>, 5> cand;
    std::array<std::vector<double>, 5> cand_s, cand_axis;
    for (size_t i = 0; i < n; ++i) {
      const dvec3 q = P(static_cast<uint32_t>(i));
      int owner = -1;
      double owner_r = 12.0, owner_s = 0;
      for (int f = 0; f < 5; ++f) {
        const dvec3 d = q - dip[f];
        const double sd = glm::dot(d, dir[f]);
        if (sd <= -5.0 || sd > reach[f]) continue;
        const double r = glm::length(d - sd * dir[f]);
        if (r < owner_r) {
          owner_r = r;
          owner = f;
          owner_s = sd;
        }
      }
      // Within a fingertip's size of the Hand-norm tip: where a neighbour is fused alongside, the
      // sections' centres lean towards it and so would the axis's extreme.
      if (owner >= 0 && owner_s > 0 && owner_r <= kTipAxisMm && glm::length(q - norm_tip[owner]) <= kTipReachMm) {
        if (owner_s > best[owner]) {
          best[owner] = owner_s;
          best_v[owner] = static_cast<uint32_t>(i);
        }
        if (strategy->soft_tips) {
          cand[owner].push_back(static_cast<uint32_t>(i));
          cand_s[owner].push_back(owner_s);
          cand_axis[owner].push_back(FlatWindow(owner_r, kTipAxisMm - 1.0, kTipAxisMm) *
                                     FlatWindow(glm::length(q - norm_tip[owner]), kTipReachMm - 1.0, kTipReachMm));
        }
      }
    }
    for (int f = 0; f < 5; ++f) {
      // A pinch's tips press on each other inside their fused pad: no extreme of the surface.
      if (f <= 1 && pinch_contact != UINT32_MAX) {
        joints[f][3] = norm_tip[f];
        continue;
      }
      dvec3 q = P(best_v[f]);
      if (strategy->soft_tips) {
        // The soft peak of the extent along the axis (soft_peak.h), within the bounds above
        // (their last mm fading), moved onto the plane of the largest extent.
        const SoftPeak peak = SoftPeakOf(framed, cand[f], cand_s[f], norm_tip[f], 1e3, 0.15, 0, cand_axis[f]);
        if (peak.weight > 0) q = peak.mean + (peak.peak - glm::dot(peak.mean - dip[f], dir[f])) * dir[f];
      }
      spdlog::trace("tip {}: Hand-norm tip {:.1f} {:.1f} {:.1f} -> {:.1f} {:.1f} {:.1f} along the distal phalanx (dip {:.1f} {:.1f} {:.1f})", f,
                    norm_tip[f].x, norm_tip[f].y, norm_tip[f].z, q.x, q.y, q.z, dip[f].x, dip[f].y, dip[f].z);
      out.tips[f] = best_v[f];
      joints[f][3] = q;
    }
  }
}

}  // namespace handrig::stages
