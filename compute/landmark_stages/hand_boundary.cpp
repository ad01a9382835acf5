#include "compute/landmark_stages/hand_boundary.h"

#include <algorithm>

namespace handrig::stages {

JobCheck HandBoundaryJob::Validate() const {
  if (JobCheck c = CheckPositions("positions", positions); !c) return c;
  if (!(mean_edge > 0)) return {"mean_edge: " + std::to_string(mean_edge) + ", not > 0"};
  if (!strategy) return {"strategy: none"};
  if (!passes) return {"passes: none"};
  if (!output) return {"output: none"};
  return {};
}

void HandBoundaryJob::Run() const {
  HandBoundaryOutput& out = *output;
  out.key = strategy->key;
  if (out.key == EnvelopeKey::Angle) {
    out.key_min = static_cast<float>(-kPi);
    out.key_max = static_cast<float>(kPi);
  } else {
    // Across the hand, about its centroid: a scan in the paper frame need not sit at x = 0 (a
    // hand cut from a body model lies half a metre out).
    const float half = static_cast<float>(std::max(150.0, breadth));
    out.key_min = static_cast<float>(centroid_x) - half;
    out.key_max = static_cast<float>(centroid_x) + half;
  }
  // Bins no narrower than ~1.5 vertex spacings along the boundary, else sparse bins hold only
  // part of a section and the envelope shows false notches.
  const double spacing = mean_edge;
  const double extent = out.key == EnvelopeKey::Angle ? 2.0 * kPi * std::max(60.0, tip_z - knee_z) : out.key_max - out.key_min;
  const uint32_t bins = static_cast<uint32_t>(std::clamp(extent / (1.5 * spacing), 256.0, double(kMaxEnvelopeBins)));
  out.envelope.assign(bins, 0);
  out.envelope_vertex.assign(bins, 0);
  out.norms.clear();
  if (strategy->surface_extrema) out.norms.assign(positions.size() / 3, 0.0f);
  HandNormJob job;
  job.positions = positions;
  job.to_frame = ToFloat(to_frame);
  job.origin = glm::vec3(origin);
  job.envelope_z_min = static_cast<float>(wrist_z);
  job.key = out.key;
  job.key_min = out.key_min;
  job.key_max = out.key_max;
  job.bins = bins;
  job.norms = out.norms;
  job.envelope = out.envelope;
  job.envelope_vertex = out.envelope_vertex;
  passes->RunHandNorm(job);
}

}  // namespace handrig::stages
