#include "compute/landmark_stages/output.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "compute/frame.h"
#include "compute/landmark_stages/anatomy.h"

namespace handrig::stages {

JobCheck OutputJob::Validate() const {
  const size_t n = framed.size() / 3;
  if (JobCheck c = CheckPositions("framed", framed); !c) return c;
  if (!joints) return {"joints: none"};
  if (!fingers) return {"fingers: none"};
  if (!landmarks) return {"landmarks: none"};
  if (!uncertainty_mm) return {"uncertainty_mm: none"};
  return CheckFingerVertices("roots", roots, n);
}

void OutputJob::Run() const {
  HandLandmarks& out = *landmarks;
  auto P = [&](uint32_t v) { return Framed(framed, v); };
  const auto& joint = *joints;
  out.units = units;
  out.hand = right ? Handedness::Right : Handedness::Left;
  out.to_paper_frame = to_frame;
  const glm::dmat4 inv = glm::inverse(to_frame);
  auto back = [&](const dvec3& q) { return Apply(inv, q); };
  out.joints[0] = back(wrist);
  // Finger metacarpal bases (CMC of index..little): no surface cue. They sit on the distal
  // carpal row, about half as far from the hand's midline (the wrist -> middle MCP line) as the
  // heads; the metacarpal's length is its share of the hand length.
  const double hand_length = glm::length(joint[2][3] - wrist);
  const dvec3 midline = glm::normalize(joint[2][0] - wrist);
  for (int f = 0; f < 5; ++f) {
    const int first = FingerFirstJoint(static_cast<Finger>(f));
    if (f == 0) {
      out.joints[first] = back(joint[0][0]);
      out.joints[first + 1] = back(joint[0][1]);
      out.joints[first + 2] = back(joint[0][2]);
      out.joints[first + 3] = back(joint[0][3]);
    } else {
      const dvec3 mcp = joint[f][0];
      const dvec3 rel = mcp - wrist;
      const double along = glm::dot(rel, midline);
      const dvec3 lateral = rel - along * midline;
      const double len = std::min(kMetacarpalShare[f] * hand_length, 0.95 * glm::length(rel));
      const double drop = std::sqrt(std::max(0.0, len * len - 0.25 * glm::dot(lateral, lateral)));
      out.joints[first] = back(wrist + (along - drop) * midline + 0.5 * lateral);
      for (int k = 0; k < 4; ++k) out.joints[first + 1 + k] = back(joint[f][k]);
    }
    out.fingers[f].tip = back(joint[f][3]);
    out.fingers[f].roots = {back(P(roots[f][0])), back(P(roots[f][1]))};
  }
  // Uncertainty per joint (one standard deviation, mm), from where it came: a surface point or a
  // Finger-boundary extremum is as good as the surface and its bins; a joint from proportions
  // carries the spread of the proportions (5-15 % of the segment it was measured along, Buryanov
  // & Kotiuk 2010 report 5-10 %), plus 1 mm for the anchor it hangs from; a finger MCP the webs
// placed as well, the spread of the two estimates combined (JointsJob).
  {
    auto& u = *uncertainty_mm;
    auto bone = [&](const dvec3& a, const dvec3& b) { return glm::length(a - b); };
    for (int f = 0; f < 5; ++f) {
      const int first = FingerFirstJoint(static_cast<Finger>(f));
      const auto& from = (*fingers)[f].from_profile;
      const auto& J = joint[f];  // [0] MCP (thumb CMC), [1] PIP (thumb MCP), [2] DIP (thumb IP), [3] tip
      u[FingerTipJoint(static_cast<Finger>(f))] = 1.0;
      const double distal = from[2] ? 1.5 : 1.0 + 0.08 * bone(J[3], J[2]);
      if (f == 0) {
        u[first + 2] = distal;
        u[first + 1] = from[1] ? 2.0 : 1.0 + 0.12 * bone(J[2], J[1]);
        u[first] = 1.0 + 0.15 * bone(J[1], J[0]);
      } else {
        u[first + 3] = distal;
        u[first + 2] = from[1] ? 2.0 : 1.0 + 0.08 * bone(J[3], J[1]);
        u[first + 1] = 1.0 + (*fingers)[f].mcp_sd * bone(J[1], J[0]);
        u[first] = 1.0 + 0.15 * bone(J[0], wrist + 0.5 * (J[0] - wrist));
      }
    }
    u[0] = wrist_from_proportions ? 1.0 + 0.1 * bone(joint[2][0], wrist) : 3.0;
  }
  // Measurements, in mm.
  out.measurements_mm["hand_length"] = glm::length(joint[2][3] - wrist);
  {
    // Breadth across the MCP heads: the extent across the index..little MCPs' section.
    const dvec3 a = joint[1][0], b = joint[4][0];
    dvec3 across = b - a;
    across.z = 0;
    const double len = glm::length(across);
    double lo = 1e30, hi = -1e30;
    if (len > 1e-6) {
      across /= len;
      const double z = 0.5 * (a.z + b.z);
      const size_t n = framed.size() / 3;
      for (size_t i = 0; i < n; ++i) {
        const dvec3 q = P(static_cast<uint32_t>(i));
        if (std::abs(q.z - z) > 1.0) continue;
        const double s = glm::dot(q - a, across);
        if (s < -0.6 * len || s > 1.6 * len) continue;  // keep the thumb out
        lo = std::min(lo, s);
        hi = std::max(hi, s);
      }
    }
    out.measurements_mm["hand_breadth"] = hi > lo ? hi - lo : 0.0;
  }
  for (int f = 0; f < 5; ++f) {
    out.measurements_mm[std::string(kFingerNames[f]) + "_length"] = glm::length(joint[f][3] - bases[f]);
  }
}

}  // namespace handrig::stages
