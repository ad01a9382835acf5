#include "compute/landmark_stages/finger_lines.h"

#include "compute/frame.h"
#include "compute/landmark_stages/soft_peak.h"
#include "compute/moments.h"

#include <spdlog/spdlog.h>

namespace handrig::stages {

namespace {
const double kMaxDistalAxisTurnCos = std::cos(45.0 * kPi / 180.0);
constexpr double kMinDistalElongation = 1.25;  // largest / second standard deviation of a part with an axis
}  // namespace

dvec3 DistalAxis(std::span<const float> framed, const std::array<dvec3, 5>& tips, int f, const dvec3& towards,
                 double radius, dvec3* centre, std::span<const uint32_t> only) {
  auto P = [&](uint32_t v) { return Framed(framed, v); };
  // Vertices within `radius` of this tip, nearer to it than to any other tip, and within a
  // finger's radius of the current axis; the axis refitted to them (principal axis) a few times,
  // starting from the line towards `towards` (a web beside the finger's base).
  // Candidates once: within the sphere and in this tip's Voronoi cell.
  const std::vector<uint32_t> near = only.empty() ? TipCell(framed, tips, f, radius) : std::vector<uint32_t>(only.begin(), only.end());
  const dvec3 start = glm::normalize(tips[f] - towards);
  dvec3 axis = start, through = tips[f];
  *centre = tips[f];
  for (int iteration = 0; iteration < 4; ++iteration) {
    double s[10] = {};
    for (uint32_t v : near) {
      const dvec3 q = P(v);
      const dvec3 rel = q - through;
      if (glm::length(rel - glm::dot(rel, axis) * axis) > 12.0) continue;
      AddToMomentSums(s, q);
    }
    if (s[0] < 20) break;
    const PrincipalAxes pa = PrincipalAxesOf(MomentsFromSums(s));
    dvec3 next = pa.axes[0];
    if (glm::dot(tips[f] - pa.mean, next) < 0) next = -next;
    // A short free part (a finger touching its neighbour up to near its tip) is about as wide as
    // it is long: its principal axis is then ill-defined and may lie across the finger. A refit
    // that turns far from the line towards the web on such a part is not the finger's.
    if (glm::dot(next, start) < kMaxDistalAxisTurnCos && pa.sigma[0] < kMinDistalElongation * pa.sigma[1]) break;
    axis = next;
    through = pa.mean;
    *centre = pa.mean;
  }
  return axis;
}

JobCheck FingerLinesJob::Validate() const {
  const size_t n = framed.size() / 3;
  if (JobCheck c = CheckPositions("framed", framed); !c) return c;
  if (!strategy) return {"strategy: none"};
  if (!output) return {"output: none"};
  if (JobCheck c = CheckFingerVertices("tips", tips, n); !c) return c;
  return CheckFingerVertices("roots", roots, n);
}

void FingerLinesJob::Run() const {
  FingerLinesOutput& out = *output;
  out.roots = roots;
  auto P = [&](uint32_t v) { return Framed(framed, v); };
  auto note = [&](const std::string& s) {
    if (notes) notes->push_back(s);
  };
  for (int f = 0; f < 5; ++f) out.bases[f] = 0.5 * (P(out.roots[f][0]) + P(out.roots[f][1]));
  std::array<dvec3, 5> tip_at;
  for (int f = 0; f < 5; ++f) tip_at[f] = tip_points ? (*tip_points)[f] : P(tips[f]);
  if (strategy->mirrored_outer_roots) {
    // The roots without a web (thumb radial, little ulnar), and the index's base on its radial
    // side: across the finger from its one web, as far from the finger's axis as the web is (its
    // mirror image through the axis, on the surface). The axis comes from the finger's own
    // distal part (the vertex-count rule above is the paper's; it drifts on real hands).
    auto mirrored = [&](int f, int web_vertex, uint32_t* vertex) {
      const dvec3 tip = tip_at[f], web = P(web_vertex);
      dvec3 centre;
      const std::span<const uint32_t> free_part = free_parts ? std::span<const uint32_t>((*free_parts)[f]) : std::span<const uint32_t>();
      const dvec3 axis = DistalAxis(framed, tip_at, f, web, 0.6 * glm::length(tip - web), &centre, free_part);
      const dvec3 level = centre + glm::dot(web - centre, axis) * axis;
      const dvec3 target = 2.0 * level - web;
      *vertex = NearestVertex(framed, target, 15.0);
      spdlog::trace("finger {}: distal axis {:.2f} {:.2f} {:.2f} through {:.1f} {:.1f} {:.1f}; web {:.1f} {:.1f} {:.1f} mirrored to {:.1f} {:.1f} {:.1f}",
                    f, axis.x, axis.y, axis.z, centre.x, centre.y, centre.z, web.x, web.y, web.z, target.x, target.y, target.z);
      return level;
    };
    uint32_t v = UINT32_MAX;
    out.bases[0] = mirrored(0, out.roots[0][1], &v);
    if (v != UINT32_MAX) out.roots[0][0] = v; else note("the thumb's outer root kept the paper's vertex-count rule");
    out.bases[4] = mirrored(4, out.roots[4][0], &v);
    if (v != UINT32_MAX) out.roots[4][1] = v; else note("the little finger's outer root kept the paper's vertex-count rule");
    out.bases[1] = mirrored(1, out.roots[1][1], &v);
  }
}

}  // namespace handrig::stages
