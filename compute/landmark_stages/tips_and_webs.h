// Stage 4, tips and webs (paper step 1.4-1.5): the five fingertips and the four webs between
// them, the thumb's end of the row, and the outer roots. Default mode: the most persistent maxima
// of the Hand norm on the surface and the saddles where their components merge; the paper's way
// (and the fallback for point clouds): the Hand boundary's extrema, outer roots by vertex count.
#pragma once

#include <array>
#include <span>
#include <string>
#include <vector>

#include "compute/landmark_stages/stage_common.h"
#include "compute/landmark_stages/strategy.h"
#include "core/job_check.h"

namespace handrig::stages {

struct TipsAndWebsOutput {
  std::array<uint32_t, 5> tips{};                  // tip vertices, thumb..little
  std::array<dvec3, 5> tip_points{};               // the tips as points, paper frame: the vertices', or soft peaks (strategy)
  std::array<std::array<uint32_t, 2>, 5> roots{};  // per finger its two root vertices, radial (thumb) side first
  double surface_extrema_ms = -1;                  // time of the surface's merge tree (-1: not run)
  std::array<std::vector<uint32_t>, 5> free_parts;  // per finger touching a neighbour: its part above the contact (sorted; else empty)
  uint32_t fused_thumb_contact = UINT32_MAX;        // a thumb fused along the index: a vertex of the seam at its tip (else UINT32_MAX)
  uint32_t pinch_contact = UINT32_MAX;              // thumb and index tip to tip: a vertex of their fused pad (else UINT32_MAX);
                                                    // their tip points lie inside it (where the thumb's line leaves it)
  std::vector<dvec3> pinch_index_line;              // a pinch's curled index: its centre line, tip first (paper frame)
};

struct TipsAndWebsJob {
  std::span<const float> framed;            // paper-frame xyz per vertex
  std::span<const uint32_t> indices;        // triangles (empty: a point cloud, the boundary's extrema only)
  std::span<const float> norms;             // Hand norm per vertex (HandBoundaryJob; needed for the surface's extrema)
  std::span<float> envelope;                // in/out: the Hand boundary; its dips between samples are filled here
  std::span<const uint32_t> envelope_vertex;  // the vertex per envelope bin
  EnvelopeKey key = EnvelopeKey::X;         // the envelope's key
  float key_min = 0, key_max = 1;           // its range
  dvec3 origin{0.0};                        // Hand-norm origin, paper frame (the angle key is about it)
  double wrist_z = -1e30;                   // the surface's extrema are taken distal of it
  const LandmarkStrategy* strategy = nullptr;  // surface extrema or the boundary's; refusal advice
  TipsAndWebsOutput* output = nullptr;      // out
  std::vector<std::string>* notes = nullptr;  // out, optional: fallbacks and small margins

  JobCheck Validate() const;
  // Throws HandError when the boundary or surface does not show five fingers.
  void Run() const;
};

}  // namespace handrig::stages
