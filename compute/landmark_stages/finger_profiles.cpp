#include "compute/landmark_stages/finger_profiles.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace handrig::stages {

JobCheck FingerProfilesJob::Validate() const {
  const size_t n = framed.size() / 3;
  if (JobCheck c = CheckPositions("framed", framed); !c) return c;
  if (positions.size() != framed.size()) {
    return {"positions: " + std::to_string(positions.size()) + " floats, framed " + std::to_string(framed.size())};
  }
  if (!(mean_edge > 0)) return {"mean_edge: " + std::to_string(mean_edge) + ", not > 0"};
  if (!strategy) return {"strategy: none"};
  if (!passes) return {"passes: none"};
  if (!output) return {"output: none"};
  if (JobCheck c = CheckFingerVertices("tips", tips, n); !c) return c;
  return CheckFingerVertices("roots", roots, n);
}

void FingerProfilesJob::Run() const {
  FingerProfilesOutput& result = *output;
  result.bases = bases;
  auto P = [&](uint32_t v) { return Framed(framed, v); };
  std::array<dvec3, 5> tip_at;
  for (int f = 0; f < 5; ++f) tip_at[f] = tip_points ? (*tip_points)[f] : P(tips[f]);
  // Bins no narrower than ~1.6 vertex spacings, else some bins catch only part of a section's
  // ring of vertices. Every vertex counts (no stride): a silhouette's extreme over a subset
  // chosen by vertex index would change with the file's vertex order and jump with noise.
  const double bin_width = std::max(0.45, 1.6 * mean_edge);
  std::array<ProfileAxis, 5> axes;
  std::array<double, 5> length{};
  auto make_axis = [&](int f, const dvec3& base, dvec3 a) {
    const dvec3 tip = tip_at[f];
    ProfileAxis ax;
    if (strategy->finger_plane_profiles) {
      // The plane of the finger's line and the palm normal: spread fingers keep their profile.
      dvec3 t = dvec3(0, 1, 0) - a.y * a;
      if (glm::length(t) < 0.3) t = dvec3(0, 0, 1) - a.z * a;  // a finger along the palm normal
      t = glm::normalize(t);
      ax.axis = glm::vec3(a);
      ax.t_dir = glm::vec3(t);
      ax.w_dir = glm::vec3(glm::cross(a, t));
    } else {
      // Paper step 2.2: the yz plane; s runs along the line's projection onto it.
      dvec3 ap(0, a.y, a.z);
      if (glm::length(ap) < 1e-6) ap = dvec3(0, 0, 1);
      ap = glm::normalize(ap);
      ax.axis = glm::vec3(ap);
      ax.t_dir = glm::vec3(0, -ap.z, ap.y);
      ax.w_dir = glm::vec3(1, 0, 0);
    }
    ax.origin = glm::vec3(base);
    const double st = glm::dot(tip - base, dvec3(ax.axis));
    const double proximal = (f == 0 ? 2.0 : 1.45) * std::max(st, 1.0);
    ax.s_min = static_cast<float>(st - proximal);
    ax.s_max = static_cast<float>(st + 8.0);
    ax.radius = static_cast<float>(0.6 * length[f] + 20.0);
    // Laterally the whole finger; neighbours are kept apart by the nearest-axis rule.
    const double root_gap = glm::length(P(roots[f][0]) - P(roots[f][1]));
    ax.w_limit = static_cast<float>(std::clamp(0.65 * root_gap, 9.0, 20.0));
    return ax;
  };
  for (int f = 0; f < 5; ++f) {
    const dvec3 a = tip_at[f] - result.bases[f];
    length[f] = glm::length(a);
    if (length[f] < 5.0) {
      throw HandError("the landmarks are not a hand's: " + FingerPhrase(f) + "'s line (tip to the middle of its roots) is " +
                      std::to_string(int(std::lround(length[f]))) + " mm long");
    }
    axes[f] = make_axis(f, result.bases[f], a / length[f]);
  }
  double longest = 0;
  for (const ProfileAxis& ax : axes) longest = std::max<double>(longest, ax.s_max - ax.s_min);
  // 320 bins x 5 fingers fit 32 KiB of shared memory.
  const uint32_t bins = static_cast<uint32_t>(std::clamp(std::ceil(longest / bin_width), 64.0, 320.0));
  ProfileBuffers out;
  out.Resize(5, bins);
  auto run = [&] {
    ProfileJob job;
    job.positions = positions;
    job.to_frame = ToFloat(to_frame);
    job.axes = axes;
    job.bins = bins;
    job.nearest_only = true;
    job.spill = kProfileSpill;
    out.Attach(job);
    passes->RunProfile(job);
  };
  run();
  if (strategy->refit_finger_lines) {
    // The line through the tip and the roots' midpoint depends on where the roots are taken;
    // the finger's own centre line (section centres along its free part) does not. Refit the
    // axis to it and profile again.
    for (int f = 0; f < 5; ++f) {
      const ProfileAxis& ax = axes[f];
      const double ds = (ax.s_max - ax.s_min) / bins;
      const dvec3 o(ax.origin), a(ax.axis), t(ax.t_dir), w(ax.w_dir);
      const double st = glm::dot(tip_at[f] - o, a);
      std::vector<dvec3> pts;
      for (uint32_t b = 0; b < bins; ++b) {
        const size_t c = f * bins + b;
        const double sb = ax.s_min + (b + 0.5) * ds, u = (st - sb) / std::max(st, 1.0);
        if (u < 0.08 || u > 0.6 || out.count[c] < 3) continue;  // the free part: no palm, no neighbour
        // A section that reaches the lateral limit has no centre, unless the limit is what cut it:
        // a finger thicker than the limit is wide (a thumb wider than its roots' gap gives), seen
        // from a root line that runs along its edge, still shows its other side, and a finger's
        // section is about as wide as it is thick, so its centre lies half its thickness in from
        // that side. There a side reaches the limit within about a vertex spacing (the last vertex
        // inside lies up to an edge short of it). Where the limit is wider than the finger is
        // thick, a section that reaches it is the finger and something beside it (a thumb laid
        // along the palm): no centre, as on both sides.
        const double half_thickness = 0.5 * double(out.t_max[c] - out.t_min[c]);
        const float reach = half_thickness > ax.w_limit ? static_cast<float>(std::max(0.3, 1.5 * mean_edge)) : 0.3f;
        const bool clipped_hi = out.w_max[c] > ax.w_limit - reach, clipped_lo = out.w_min[c] < -ax.w_limit + reach;
        if ((clipped_hi || clipped_lo) && (clipped_hi == clipped_lo || half_thickness <= ax.w_limit)) continue;
        const double w_centre = clipped_lo   ? double(out.w_max[c]) - half_thickness
                                : clipped_hi ? double(out.w_min[c]) + half_thickness
                                             : 0.5 * double(out.w_max[c] + out.w_min[c]);
        pts.push_back(o + sb * a + 0.5 * double(out.t_max[c] + out.t_min[c]) * t + w_centre * w);
      }
      if (pts.size() < 10) continue;
      dvec3 mean(0.0);
      for (const dvec3& q : pts) mean += q;
      mean /= static_cast<double>(pts.size());
      dvec3 dir = a;  // power iteration on the scatter, from the current axis
      for (int it = 0; it < 20; ++it) {
        dvec3 next(0.0);
        for (const dvec3& q : pts) next += glm::dot(q - mean, dir) * (q - mean);
        if (glm::length(next) < 1e-12) break;
        dir = glm::normalize(next);
      }
      if (glm::dot(dir, a) < 0) dir = -dir;
      if (glm::dot(dir, a) < std::cos(25.0 * kPi / 180.0)) continue;  // implausible turn: keep the root line
      // New base: the fitted line's point level with the old base.
      const dvec3 base = mean + glm::dot(o - mean, dir) * dir;
      result.bases[f] = base;
      axes[f] = make_axis(f, base, dir);
    }
    run();
  }
  for (int f = 0; f < 5; ++f) {
    FingerProfile& fp = result.fingers[f];
    fp.axis = axes[f];
    fp.bins = bins;
    auto slice = [&](const std::vector<float>& v) { return std::vector<float>(v.begin() + f * bins, v.begin() + (f + 1) * bins); };
    fp.t_max = slice(out.t_max);
    fp.t_min = slice(out.t_min);
    fp.w_max = slice(out.w_max);
    fp.w_min = slice(out.w_min);
    fp.count.assign(out.count.begin() + f * bins, out.count.begin() + (f + 1) * bins);
  }
}

}  // namespace handrig::stages
