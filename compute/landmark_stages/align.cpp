#include "compute/landmark_stages/align.h"

#include <algorithm>
#include <cmath>

#include <glm/gtc/matrix_transform.hpp>
#include <spdlog/spdlog.h>

#include "compute/flat_cap.h"
#include "compute/frame.h"
#include "compute/mesh_boundary.h"

namespace handrig::stages {

JobCheck AlignJob::Validate() const {
  if (JobCheck c = CheckPositions("positions", positions); !c) return c;
  if (indices.size() % 3 != 0) return {"indices: " + std::to_string(indices.size()) + ", not whole triangles"};
  if (!passes) return {"passes: none"};
  if (!output) return {"output: none"};
  return {};
}

void AlignJob::Run() const {
  AlignOutput& out = *output;
  out.edge_length_sum = -1;
  auto note = [&](const std::string& s) {
    if (notes) notes->push_back(s);
  };
  const dvec3 p0 = Vertex(positions, 0);
  const glm::dmat4 shift = glm::translate(glm::dmat4(1.0), -p0);
  const Moments m0 = passes->RunMoments(positions, shift, -1e30);
  const PrincipalAxes pa = PrincipalAxesOf(m0);
  const dvec3 mean = p0 + pa.mean;

  // Units from the length along the main axis.
  {
    const auto [lo, hi] = RangeAlong(positions, pa.axes[0], -glm::dot(mean, pa.axes[0]), passes->threads);
    const double extent = hi - lo;
    if (!(extent > 0)) throw HandError("the mesh is degenerate (no extent)");
    if (units) {
      out.units = *units;
    } else {
      std::string why;
      auto u = DetectUnits(extent, &why);
      if (!u) {
        throw HandError("cannot tell the units: " + why +
                        ", which fits no hand in mm, cm or m; pass --units mm|cm|m");
      }
      out.units = *u;
      note(std::string("units detected: ") + UnitsName(out.units) + " (" + why + ")");
    }
  }
  out.mm_per_unit = MillimetresPerUnit(out.units);
  const double mm = out.mm_per_unit;
  const glm::dmat4 scale = glm::scale(glm::dmat4(1.0), dvec3(mm));

  if (frame == FrameChoice::Paper) {
    out.to_frame = scale;
  } else {
    // y: the palm normal, the thinnest principal axis (a hand is flat, whatever its pose). z: the
    // in-plane direction from the wrist to the fingers. With spread fingers and an abducted thumb
    // the hand is a fan and its longest principal axis may run across it; what tells the wrist
    // end for sure is where the scan was cut: the largest open boundary, a planar ring around the
    // forearm (or wrist), whose normal is the forearm's axis.
    const dvec3 n = pa.axes[2];
    dvec3 z = pa.axes[0];
    bool from_cut = false;
    if (!indices.empty()) {
      std::vector<uint8_t> boundary;
      MeshBoundaryJob bj{positions, indices, &boundary, &out.edge_length_sum};
      bj.Run(passes->threads);
      std::vector<float> pts;
      for (size_t i = 0; i < boundary.size(); ++i) {
        if (!boundary[i]) continue;
        const dvec3 q = (Vertex(positions, static_cast<uint32_t>(i)) - mean) * mm;
        pts.insert(pts.end(), {static_cast<float>(q.x), static_cast<float>(q.y), static_cast<float>(q.z)});
      }
      const auto ring = LargestCluster(pts, 6.0f);
      spdlog::debug("open boundary: {} vertices, largest cluster {}", pts.size() / 3, ring.size());
      if (ring.size() >= 30) {
        double s[10] = {};
        for (uint32_t k : ring) {
          const double x = pts[3 * k], y = pts[3 * k + 1], zz = pts[3 * k + 2];
          s[0] += 1; s[1] += x; s[2] += y; s[3] += zz;
          s[4] += x * x; s[5] += x * y; s[6] += x * zz; s[7] += y * y; s[8] += y * zz; s[9] += zz * zz;
        }
        const PrincipalAxes rp = PrincipalAxesOf(MomentsFromSums(s));
        spdlog::debug("boundary cluster sigmas {:.1f} {:.1f} {:.1f}", rp.sigma[0], rp.sigma[1], rp.sigma[2]);
        // A cut is a ring (two long axes, one short) some centimetres across.
        if (rp.sigma[2] < 0.35 * rp.sigma[1] && rp.sigma[0] > 8.0) {
          dvec3 d = rp.axes[2];
          if (glm::dot(-rp.mean, d) < 0) d = -d;  // from the cut towards the hand's centroid
          dvec3 in_plane = d - glm::dot(d, n) * n;
          if (glm::length(in_plane) > 0.5) {
            z = glm::normalize(in_plane);
            from_cut = true;
            spdlog::debug("hand direction from the scan's cut: {} boundary vertices, ring {:.0f} x {:.0f} mm",
                          ring.size(), 2 * rp.sigma[0], 2 * rp.sigma[1]);
          }
        }
      }
    }
    if (!from_cut && !indices.empty()) {
      // A closed scan: where the scanner's fusion closed the forearm (or the wrist) it left a flat
      // cap, the one large plane of the surface, across the hand's axis, with all of the mesh on
      // one side of it.
      std::vector<FlatCap> caps;
      FlatCapJob cj{positions, indices, 1.0 / mm, 12.0, n, 6, 250.0 / (mm * mm), &caps};
      cj.Run(passes->threads);
      for (const FlatCap& cap : caps) {
        const double area_mm2 = cap.area * mm * mm, r0 = cap.extent[0] * mm, r1 = cap.extent[1] * mm;
        spdlog::debug("flat patch: {:.0f} mm2, sigmas {:.1f} x {:.1f} mm, normal . palm normal {:.2f}, beyond {:.4f}",
                      area_mm2, r0, r1, std::abs(glm::dot(cap.normal, n)), cap.beyond);
        // A section of a wrist or forearm: a few centimetres across (a filled ellipse's sigma is
        // half its semi-axis), not a sliver, the rest of the scan behind it.
        if (!(area_mm2 > 250.0 && r0 > 5.0 && r0 < 45.0 && r1 > 0.25 * r0 && cap.beyond < 0.002 &&
              std::abs(glm::dot(cap.normal, n)) < 0.7)) {
          continue;
        }
        const dvec3 d = -cap.normal;  // from the cap into the hand
        const dvec3 in_plane = d - glm::dot(d, n) * n;
        if (glm::length(in_plane) > 0.5) {
          z = glm::normalize(in_plane);
          from_cut = true;
          note("the scan is closed: its proximal end was told by the flat cap where the scan was closed");
          spdlog::debug("hand direction from the scan's flat cap: {:.0f} mm2", area_mm2);
          break;
        }
      }
    }
    if (!from_cut) {
      // No cut (a closed scan): the longest axis, pointing to its thinner end (the fingertips).
      z = glm::normalize(z - glm::dot(z, n) * n);
      const glm::dmat4 f0z = FrameFromAxes(glm::cross(n, z), n, z, mean * mm) * scale;
      Axial a = AxialProfile(positions, *passes, f0z, -5.0 * pa.sigma[0] * mm, 5.0 * pa.sigma[0] * mm, 512);
      const int span = a.last - a.first + 1, end = std::max(2, span / 10);
      auto mean_thickness = [&](int from, int to) {
        double sum = 0;
        int c = 0;
        for (int b = from; b <= to; ++b) {
          if (a.count[b]) {
            sum += a.thickness[b];
            ++c;
          }
        }
        return c ? sum / c : 0.0;
      };
      const double low = mean_thickness(a.first, a.first + end), high = mean_thickness(a.last - end, a.last);
      if (high > low) z = -z;
      if (std::abs(high - low) < 0.15 * std::max(high, low)) {
        note("the scan has no cut and its finger end was told from its wrist end by a small thickness difference");
      }
    }
    const dvec3 x = glm::cross(n, z);
    glm::dmat4 f = FrameFromAxes(x, n, z, mean * mm) * scale;
    out.to_frame = f;
  }
}

}  // namespace handrig::stages
