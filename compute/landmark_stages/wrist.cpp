#include "compute/landmark_stages/wrist.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include <spdlog/spdlog.h>

#include "compute/frame.h"
#include "compute/peaks.h"

namespace handrig::stages {

WristFit FindWrist(std::span<const float> positions, const StagePasses& passes, const glm::dmat4& frame, bool whole_sections) {
  WristFit fit;
  // The occupied range along z, from the subsample.
  const auto [lo, hi] = RangeAlong(positions, dvec3(frame[0][2], frame[1][2], frame[2][2]), frame[3][2], passes.threads);
  if (!(hi > lo)) throw HandError("no vertices along the hand's axis");
  fit.axial = AxialProfile(positions, passes, frame, lo - 2.0, hi + 2.0, 512);
  const Axial& a = fit.axial;
  if (a.first < 0) throw HandError("no vertices along the hand's axis");
  std::vector<uint8_t> ok(a.count.size());
  for (size_t b = 0; b < ok.size(); ++b) ok[b] = a.count[b] > 0;
  std::vector<uint8_t> sok;
  const auto br = SmoothMissing(a.breadth, ok, static_cast<float>(2.0 / a.dz), false, &sok);
  int bmax = -1;
  for (int b = a.first; b <= a.last; ++b) {
    if (sok[b] && (bmax < 0 || br[b] > br[bmax])) bmax = b;
  }
  // Two-segment fit over [first, bmax]: for each breakpoint k, least squares of a line on each
  // side through the common value at k (solved as a linear model with a hinge).
  struct Hinge {
    int knee = -1;
    double c[3] = {0, 0, 0};  // value at the knee, slope before it, change of slope after it (per bin)
  };
  auto fit_hinge = [&](const std::vector<int>& idx) {
    Hinge h;
    double best = 1e300;
    for (size_t kk = 2; kk + 2 < idx.size(); ++kk) {
      const double zk = idx[kk];
      // Model: B = c0 + c1 (z - zk) + c2 max(0, z - zk).
      double A[3][3] = {}, r[3] = {};
      for (int b : idx) {
        const double u = b - zk, hu = std::max(0.0, u);
        const double f[3] = {1, u, hu};
        for (int i = 0; i < 3; ++i) {
          r[i] += f[i] * br[b];
          for (int j = 0; j < 3; ++j) A[i][j] += f[i] * f[j];
        }
      }
      // Solve the 3x3 system (Cramer).
      auto det3 = [](double m[3][3]) {
        return m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
               m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
      };
      const double d = det3(A);
      if (std::abs(d) < 1e-12) continue;
      double c[3];
      for (int i = 0; i < 3; ++i) {
        double m[3][3];
        for (int x = 0; x < 3; ++x) {
          for (int y = 0; y < 3; ++y) m[x][y] = y == i ? r[x] : A[x][y];
        }
        c[i] = det3(m) / d;
      }
      double err = 0;
      for (int b : idx) {
        const double u = b - zk;
        const double e = c[0] + c[1] * u + c[2] * std::max(0.0, u) - br[b];
        err += e * e;
      }
      // The palm side must rise faster than the wrist side.
      if (c[2] > 0 && err < best) {
        best = err;
        h.knee = idx[kk];
        for (int i = 0; i < 3; ++i) h.c[i] = c[i];
      }
    }
    return h;
  };
  std::vector<int> idx;
  for (int b = a.first; b <= bmax; ++b) {
    if (sok[b]) idx.push_back(b);
  }
  Hinge h = idx.size() >= 6 ? fit_hinge(idx) : Hinge{};
  if (h.knee >= 0) {
    // The first sections at a cut or a cap are partial where the cut is oblique to z or the
    // end rounded: they read narrow and pulled the wrist-side line up, so the knee moved
    // distally with the forearm kept (issue 11). The run of sections from the end, within
    // kPartialEndMm of it, that lie below the fit by more than kPartialBelowMm is left out and
    // the fit run again; only where the knee lies within kPartialReachMm of the end: before a
    // long forearm the end's few sections weigh little, and leaving them out only moved the
    // hinge between fits nearly as good (2 mm on a 143 mm forearm, whose thumb then read out of
    // order).
    constexpr double kPartialEndMm = 12.0, kPartialBelowMm = 2.0, kPartialReachMm = 60.0;
    size_t skip = 0;
    for (; skip < idx.size(); ++skip) {
      const int b = idx[skip];
      const double u = b - h.knee;
      const double model = h.c[0] + h.c[1] * u + h.c[2] * std::max(0.0, u);
      if (!((b - a.first) * a.dz < kPartialEndMm && br[b] < model - kPartialBelowMm)) break;
    }
    const std::vector<int> kept(idx.begin() + static_cast<std::ptrdiff_t>(skip), idx.end());
    if (whole_sections && (h.knee - idx.front()) * a.dz < kPartialReachMm && kept.size() < idx.size() &&
        kept.size() >= 6) {
      const Hinge h2 = fit_hinge(kept);
      if (h2.knee >= 0) {
        h = h2;
        idx = kept;
      }
    }
    // A knee where the breadth rises nearly as fast before it as after it is no narrowing: a
    // scan cut or capped at the wrist with no forearm flares from its end on (the palm and the
    // thenar), and a hinge on that rise lands mid-palm (a capped scan with no forearm was
    // refused: its thumb's tip then lay at the wrist's level). The wrist is then the scan's end.
    // (A knee within kNearEndMm of the end is left as it is: JointsJob weighs it against the
    // proportions.)
    // A forearm's breadth changes slowly along it (kForearmSlope: less than 0.4 mm per mm; a
    // flat wrist-side line at half the palm's rise was still a forearm on a generated hand).
    constexpr double kNearEndMm = 20.0, kForearmSlope = 0.4;
    const double before = h.c[1], after = h.c[1] + h.c[2];
    if (before > 0.5 * after && before > kForearmSlope * a.dz && (h.knee - idx.front()) * a.dz > kNearEndMm) {
      spdlog::debug("wrist: no flat part before the knee (slopes {:.2f}, {:.2f} mm/mm): the scan ends at the wrist",
                    before / a.dz, after / a.dz);
      h.knee = idx.front();
    }
  }
  const int knee = h.knee >= 0 ? h.knee : a.first;
  if (spdlog::should_log(spdlog::level::trace)) {
    for (int b = a.first; b <= a.last; b += 8) spdlog::trace("breadth z {:.1f}: {:.1f} (raw {:.1f})", a.z0 + (b + 0.5) * a.dz, br[b], a.breadth[b]);
  }
  fit.knee_z = a.z0 + (knee + 0.5) * a.dz;
  fit.tip_z = a.z0 + (a.last + 1) * a.dz;
  fit.proximal_z = a.z0 + a.first * a.dz;
  fit.breadth = br[bmax];
  return fit;
}

JobCheck WristJob::Validate() const {
  if (JobCheck c = CheckPositions("positions", positions); !c) return c;
  if (!strategy) return {"strategy: none"};
  if (!passes) return {"passes: none"};
  if (!output) return {"output: none"};
  return {};
}

void WristJob::Run() const {
  // The wrist and, in the default mode, the hand without the forearm.
  WristOutput& out = *output;
  glm::dmat4& f = out.to_frame;
  f = to_frame;
  const bool refine = strategy->refine_axes_on_hand && frame == FrameChoice::Auto;
  // The first fit only tells the hand from the forearm for the refit: it keeps the sections at
  // the scan's end (leaving them out moved the refit's cut, and with it the axes, on some long
  // forearms: one hand came out mirrored); the fit that places the wrist leaves them out.
  out.fit = FindWrist(positions, *passes, f, !refine);
  const double first_knee_z = out.fit.knee_z;
  if (refine) {
    // Refine the axes on the hand alone (a long forearm or a bent wrist would tilt them).
    // The palm normal from the hand alone; z stays the searched direction, made perpendicular.
    const Moments mh = passes->RunMoments(positions, f, first_knee_z);
    const PrincipalAxes ph = PrincipalAxesOf(mh);
    dvec3 y = ph.axes[2];
    if (y.y < 0) y = -y;
    const dvec3 z = glm::normalize(dvec3(0, 0, 1) - y.z * y);
    const dvec3 x = glm::cross(y, z);
    f = FrameFromAxes(x, y, z, ph.mean) * f;
    out.fit = FindWrist(positions, *passes, f, true);
  }
  const double knee_z = out.fit.knee_z, tip_z = out.fit.tip_z, breadth = out.fit.breadth;
  const Moments mc = passes->RunMoments(positions, f, strategy->remove_forearm ? knee_z : -1e30);
  if (mc.count < 1000) throw HandError("too few vertices remain once the forearm is set aside");
  out.centroid = mc.mean;
  out.hand_scale = std::clamp((tip_z - knee_z) / 185.0, 0.5, 1.6);
  out.wrist_z = strategy->remove_forearm ? knee_z : -1e30;
  // Paper step 1.1: the origin 4.0 cm from the centroid towards the wrist. The default mode puts
  // it at the wrist's centre instead: the thumb's web lies about level with the palm's middle, so
  // seen from the paper's origin the thumb joins the hand through the thenar at a higher Hand norm
  // than its web, and the web is no extremum; seen from the wrist, every finger (thumb included)
  // radiates outwards and every web is a saddle of the Hand norm.
  out.wrist = WristCentre({}, out.fit.axial, knee_z);
  out.origin = strategy->origin_at_wrist ? out.wrist : out.centroid - dvec3(0, 0, 40.0);
  // The paper's Hand boundary is of the whole scan, which held only the hand: the end of a longer
  // forearm lies as far from the origin as the fingertips, on the other side, and its cut would
  // join the upper boundary between the fingers. Only what lies distal of the origin counts.
  if (!strategy->remove_forearm) out.wrist_z = out.origin.z;
  spdlog::debug("align: wrist knee z {:.1f}, tip z {:.1f}, breadth {:.1f}, centroid ({:.1f} {:.1f} {:.1f}), scale {:.2f}",
                knee_z, tip_z, breadth, out.centroid.x, out.centroid.y, out.centroid.z, out.hand_scale);
}

}  // namespace handrig::stages
