// SkinWeightsJob: validation and the CPU reference. The arithmetic mirrors shaders/skin_*.comp
// operation for operation (no fused multiply-adds on either side), so the GPU pass can be
// tested against it.
#include "compute/rig/skin_weights.h"

#include <algorithm>
#include <bit>
#include <chrono>
#include <cmath>
#include <cstring>

#include "compute/rig/rig_error.h"
#include "core/parallel_for.h"

namespace handrig {

namespace skin_detail {

float Weight3(const SkinState& s) {
  return (s.joints >> 24) == kNoJoint ? 0.0f : std::max(0.0f, ((1.0f - s.w0) - s.w1) - s.w2);
}

std::vector<GpuBone> PackBones(std::span<const SkinBone> bones) {
  std::vector<GpuBone> out(bones.size());
  for (size_t i = 0; i < bones.size(); ++i) {
    const SkinBone& b = bones[i];
    const glm::vec3 ab = b.end - b.start;
    const float l2 = ab.x * ab.x + ab.y * ab.y + ab.z * ab.z;
    out[i] = {{b.start.x, b.start.y, b.start.z, 1.0f / b.blend_width},
              {ab.x, ab.y, ab.z, l2 > 0.0f ? 1.0f / l2 : 0.0f},
              {b.joint, b.group, b.contact_mask, 0u}};
  }
  return out;
}

std::vector<GraphChunk> PlanGraphChunks(std::span<const uint32_t> offsets, uint64_t max_range, uint64_t offset_alignment,
                                        uint32_t max_chunk_vertices) {
  constexpr uint32_t kGranule = kRelaxBlock;
  const uint32_t n = static_cast<uint32_t>(offsets.size() - 1);
  const uint64_t align_edges = std::max<uint64_t>(1, offset_alignment / 8);  // 8 bytes per edge
  std::vector<GraphChunk> chunks;
  uint32_t first = 0;
  while (first < n) {
    GraphChunk c;
    c.first = first;
    c.edge_base = static_cast<uint32_t>(offsets[first] / align_edges * align_edges);
    uint32_t end = first;
    // Grow by whole granules while the edges fit one binding (and the cap allows).
    while (end < n) {
      const uint32_t next = std::min<uint32_t>(n, end + kGranule);
      if (max_chunk_vertices && next - first > max_chunk_vertices && end > first) break;
      if ((uint64_t{offsets[next]} - c.edge_base) * 8 > max_range || uint64_t{next - first} * 16 > max_range) {
        if (end == first) throw RigError("skin weights: 256 vertices' edges do not fit one storage binding");
        break;
      }
      end = next;
    }
    c.count = end - first;
    c.edge_end = offsets[end];
    chunks.push_back(c);
    first = end;
  }
  return chunks;
}

std::vector<uint32_t> BuildBlockGraph(std::span<const uint32_t> offsets, std::span<const uint32_t> edges) {
  const size_t n = offsets.size() - 1;
  const size_t blocks = (n + kRelaxBlock - 1) / kRelaxBlock;
  // Rows in parallel (each block's from its own vertices), then concatenated.
  std::vector<std::vector<uint32_t>> nb(blocks);
  ParallelFor(blocks, 0, [&](size_t b0, size_t b1, unsigned) {
    for (size_t b = b0; b < b1; ++b) {
      std::vector<uint32_t>& out = nb[b];
      for (size_t v = b * kRelaxBlock, v1 = std::min(n, v + kRelaxBlock); v < v1; ++v) {
        for (uint32_t e = offsets[v]; e < offsets[v + 1]; ++e) {
          const uint32_t c = edges[2 * size_t{e}] / kRelaxBlock;
          if (c != b && (out.empty() || out.back() != c)) out.push_back(c);
        }
      }
      std::sort(out.begin(), out.end());
      out.erase(std::unique(out.begin(), out.end()), out.end());
    }
  });
  std::vector<uint32_t> g(blocks + 1);
  for (size_t b = 0; b < blocks; ++b) g[b + 1] = g[b] + static_cast<uint32_t>(nb[b].size());
  g.reserve(g.size() + g.back());
  for (const auto& row : nb) g.insert(g.end(), row.begin(), row.end());
  return g;
}

}  // namespace skin_detail

using skin_detail::GpuBone;
using skin_detail::kNoJoint;
using skin_detail::SkinState;

JobCheck SkinWeightsJob::Validate() const {
  const size_t n = positions.size() / 3;
  if (positions.empty() || positions.size() % 3 != 0) return {"positions must be xyz triples of at least one vertex"};
  if (n > (1u << 26)) return {"more than 2^26 vertices"};
  if (bones.empty() || bones.size() > kMaxSkinBones) {
    return {"1.." + std::to_string(kMaxSkinBones) + " bones required, got " + std::to_string(bones.size())};
  }
  for (size_t i = 0; i < bones.size(); ++i) {
    const SkinBone& b = bones[i];
    if (b.group >= kMaxSkinGroups || b.joint > 255 || !(b.blend_width > 0.0f) || !std::isfinite(b.blend_width)) {
      return {"bone " + std::to_string(i) + " (joint " + std::to_string(b.joint) + ") has a group >= " +
              std::to_string(kMaxSkinGroups) + ", a joint > 255 or no positive blend width"};
    }
    if ((b.contact_mask >> bones.size()) != 0 && bones.size() < 32) {
      return {"bone " + std::to_string(i) + " has contacts with bones that do not exist"};
    }
  }
  if (graph_offsets.size() != n + 1 || graph_offsets.front() != 0 || graph_offsets.back() * size_t{2} != graph_edges.size()) {
    return {"the vertex graph does not match the " + std::to_string(n) + " vertices"};
  }
  for (size_t v = 0; v < n; ++v) {
    if (graph_offsets[v + 1] < graph_offsets[v]) return {"vertex graph offsets decrease at vertex " + std::to_string(v)};
  }
  for (size_t e = 0; e < graph_edges.size(); e += 2) {
    if (graph_edges[e] >= n) {
      return {"vertex graph edge " + std::to_string(e / 2) + " leads to vertex " + std::to_string(graph_edges[e])};
    }
  }
  if (!(distance_unit > 0.0f)) return {"distance_unit must be positive"};
  if (reach < 2 || reach > 0xfffe) return {"reach must be 2..65534 units"};
  if (!(ambiguity_margin >= 0.0f) || !(graph_penalty >= 0.0f)) return {"ambiguity_margin and graph_penalty must be >= 0"};
  if (!(smoothing_alpha >= 0.0f && smoothing_alpha <= 1.0f)) return {"smoothing_alpha must be 0..1"};
  if (joints.size() != 4 * n || weights.size() != 4 * n) return {"joints and weights need 4 entries per vertex"};
  if (!group_distance.empty() && group_distance.size() != kMaxSkinGroups * n) {
    return {"group_distance needs 8 entries per vertex"};
  }
  return {};
}

void ScaleSkinWeightsToHand(SkinWeightsJob& job, double hand_length_m) {
  const double s = hand_length_m > 0.0 ? hand_length_m / 0.185 : 1.0;
  job.reach = static_cast<uint32_t>(std::clamp(std::round(0.007 * s / job.distance_unit), 2.0, 65534.0));
}

namespace {

using Clock = std::chrono::steady_clock;
double Ms(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

glm::vec3 Vec(const float* v) { return {v[0], v[1], v[2]}; }

float SegmentDistance2(const glm::vec3& p, const GpuBone& b) {
  return handrig::SegmentDistance2(p, Vec(b.start_inv_width), Vec(b.ab_inv_len2), b.ab_inv_len2[3]);
}

// Step 1: the group a vertex seeds, or -1.
int SeedGroup(const glm::vec3& p, std::span<const GpuBone> bones, float margin2) {
  float best = 3.0e38f;
  uint32_t nearest = 0;
  float d2[kMaxSkinBones];  // each bone's distance once (the same bits as computing it twice)
  for (uint32_t b = 0; b < bones.size(); ++b) {
    d2[b] = SegmentDistance2(p, bones[b]);
    if (d2[b] < best) {
      best = d2[b];
      nearest = b;
    }
  }
  float conflict = 3.0e38f;
  const uint32_t mask = bones[nearest].info[2];
  for (uint32_t m = mask & (bones.size() < 32 ? (1u << bones.size()) - 1u : ~0u); m != 0; m &= m - 1) {
    conflict = std::min(conflict, d2[std::countr_zero(m)]);
  }
  return conflict > margin2 * best ? static_cast<int>(bones[nearest].info[1]) : -1;
}

// Insert (w, j) into a descending top-4; equal weights keep the earlier entry first.
inline void Insert4(float w, uint32_t j, float (&tw)[4], uint32_t (&tj)[4]) {
  for (int i = 0; i < 4; ++i) {
    const bool swap = w > tw[i];
    const float fw = swap ? tw[i] : w;
    const uint32_t fj = swap ? tj[i] : j;
    tw[i] = swap ? w : tw[i];
    tj[i] = swap ? j : tj[i];
    w = fw;
    j = fj;
  }
}

SkinState Normalised(const float (&tw)[4], const uint32_t (&tj)[4]) {
  const float s = ((tw[0] + tw[1]) + tw[2]) + tw[3];
  SkinState out;
  out.joints = (tj[0] & 0xffu) | (tj[1] & 0xffu) << 8 | (tj[2] & 0xffu) << 16 | (tj[3] & 0xffu) << 24;
  out.w0 = tw[0] / s;
  out.w1 = tw[1] / s;
  out.w2 = tw[2] / s;
  return out;
}

struct WeightParams {
  bool connectivity;
  float penalty_per_unit;  // graph_penalty * distance_unit
  float fade_start;        // units
  float inv_fade;          // 1 / (reach - fade_start)
};

// Step 3 for one vertex. d = its 8 group distances. Returns whether no group reached it.
bool VertexWeights(const glm::vec3& p, const uint16_t* d, std::span<const GpuBone> bones, const WeightParams& w,
                   SkinState* out) {
  float e[kMaxSkinBones];
  float fade[kMaxSkinBones];
  float e_min = 3.0e38f;
  uint32_t nearest = 0;
  bool any = false;
  for (uint32_t b = 0; b < bones.size(); ++b) {
    const float dist = std::sqrt(SegmentDistance2(p, bones[b]));
    const uint32_t g = d[bones[b].info[1]];
    const bool reached = !w.connectivity || g != kUnreached;
    const float gd = static_cast<float>(g);
    e[b] = w.connectivity ? dist + w.penalty_per_unit * gd : dist;
    const float t = std::min(std::max((gd - w.fade_start) * w.inv_fade, 0.0f), 1.0f);
    fade[b] = !w.connectivity ? 1.0f : reached ? 1.0f - t * t * (3.0f - 2.0f * t) : 0.0f;
    if (reached && e[b] < e_min) {
      any = true;
      e_min = e[b];
      nearest = b;
    }
  }
  const bool fallback = !any;
  if (fallback) {  // nothing reached this vertex (an island): Euclidean distance alone
    for (uint32_t b = 0; b < bones.size(); ++b) {
      e[b] = std::sqrt(SegmentDistance2(p, bones[b]));
      fade[b] = 1.0f;
      if (e[b] < e_min) {
        e_min = e[b];
        nearest = b;
      }
    }
  }
  float tw[4] = {0, 0, 0, 0};
  uint32_t tj[4] = {kNoJoint, kNoJoint, kNoJoint, kNoJoint};
  for (uint32_t b = 0; b < bones.size(); ++b) {
    const float x = (e[b] - e_min) * bones[b].start_inv_width[3];
    const float k = x < 1.0f ? ((1.0f - x) * (1.0f - x)) * (1.0f + 2.0f * x) : 0.0f;
    Insert4(k * fade[b], bones[b].info[0], tw, tj);
  }
  if (!(tw[0] > 0.0f)) {  // every kernel faded out: the nearest bone alone
    tw[0] = 1.0f;
    tj[0] = bones[nearest].info[0];
  }
  *out = Normalised(tw, tj);
  return fallback;
}

// Step 4 for one vertex: per joint (in increasing order), own weight first, then the
// neighbours' in row order, as shaders/skin_smooth.comp sums them.
SkinState SmoothVertex(uint32_t v, std::span<const SkinState> in, std::span<const uint32_t> offsets,
                       std::span<const uint32_t> edges, float alpha) {
  const uint32_t begin = offsets[v], end = offsets[v + 1];
  if (begin == end) return in[v];
  float acc[32];
  uint32_t mask = 0;
  auto add_state = [&](const SkinState& s, float scale) {
    const float w[4] = {s.w0, s.w1, s.w2, skin_detail::Weight3(s)};
    for (int i = 0; i < 4; ++i) {
      if (!(w[i] > 0.0f)) continue;
      const uint32_t j = (s.joints >> (8 * i)) & 31u;
      const float c = scale * w[i];
      if (mask & (1u << j)) {
        acc[j] = acc[j] + c;
      } else {
        acc[j] = c;
        mask |= 1u << j;
      }
    }
  };
  add_state(in[v], 1.0f - alpha);
  const float a_nb = alpha / static_cast<float>(end - begin);
  for (uint32_t e = begin; e < end; ++e) add_state(in[edges[2 * size_t{e}]], a_nb);
  float tw[4] = {0, 0, 0, 0};
  uint32_t tj[4] = {kNoJoint, kNoJoint, kNoJoint, kNoJoint};
  for (uint32_t m = mask; m != 0; m &= m - 1) {
    const uint32_t j = static_cast<uint32_t>(std::countr_zero(m));
    Insert4(acc[j], j, tw, tj);
  }
  return Normalised(tw, tj);
}

// Step 2: exact multi-source shortest paths from one group's seeds, capped at reach (Dial's
// bucket queue: integer lengths).
void GroupDistances(uint32_t group, std::span<uint16_t> d, std::span<const uint32_t> offsets,
                    std::span<const uint32_t> edges, uint32_t reach) {
  const size_t n = offsets.size() - 1;
  std::vector<std::vector<uint32_t>> buckets(reach + 1);
  for (size_t v = 0; v < n; ++v) {
    if (d[kMaxSkinGroups * v + group] == 0) buckets[0].push_back(static_cast<uint32_t>(v));
  }
  for (uint32_t dist = 0; dist <= reach; ++dist) {
    for (size_t i = 0; i < buckets[dist].size(); ++i) {
      const uint32_t v = buckets[dist][i];
      if (d[kMaxSkinGroups * v + group] != dist) continue;  // settled earlier at a smaller distance
      for (uint32_t e = offsets[v]; e < offsets[v + 1]; ++e) {
        const uint32_t u = edges[2 * size_t{e}];
        const uint64_t nd = uint64_t{dist} + edges[2 * size_t{e} + 1];
        uint16_t& du = d[kMaxSkinGroups * size_t{u} + group];
        if (nd <= reach && nd < du) {
          du = static_cast<uint16_t>(nd);
          buckets[nd].push_back(u);
        }
      }
    }
    std::vector<uint32_t>().swap(buckets[dist]);
  }
}

}  // namespace

void SkinWeightsJob::Run(unsigned threads) const {
  if (const JobCheck c = Validate(); !c) throw RigError("skin weights: " + c.why);
  threads = ResolveThreads(threads);
  const size_t n = positions.size() / 3;
  const std::vector<GpuBone> gb = skin_detail::PackBones(bones);
  SkinWeightsStats st;

  auto t0 = Clock::now();
  std::vector<uint16_t> own_distance;
  std::span<uint16_t> d = group_distance;
  if (d.empty()) {
    own_distance.resize(kMaxSkinGroups * n);
    d = own_distance;
  }
  const float margin2 = (1.0f + ambiguity_margin) * (1.0f + ambiguity_margin);
  std::vector<std::array<uint32_t, kMaxSkinGroups>> seeds(threads);
  ParallelFor(n, threads, [&](size_t b, size_t e, unsigned ti) {
    for (size_t v = b; v < e; ++v) {
      uint16_t* dv = &d[kMaxSkinGroups * v];
      std::fill(dv, dv + kMaxSkinGroups, kUnreached);
      if (!use_connectivity) continue;
      const int g = SeedGroup(Vec(&positions[3 * v]), gb, margin2);
      if (g >= 0) {
        dv[g] = 0;
        ++seeds[ti][g];
      }
    }
  });
  for (const auto& s : seeds) {
    for (uint32_t g = 0; g < kMaxSkinGroups; ++g) st.seeds[g] += s[g];
  }
  st.seed_ms = Ms(t0);

  t0 = Clock::now();
  if (use_connectivity) {
    // One group per item, the most seeded first: the palm's sweep is the longest, and contiguous
    // ranges of groups left one core idle for most of it. Groups write their own distances only.
    std::vector<uint32_t> order;
    for (uint32_t g = 0; g < kMaxSkinGroups; ++g) {
      if (st.seeds[g] > 0) order.push_back(g);
    }
    std::stable_sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) { return st.seeds[a] > st.seeds[b]; });
    ParallelForEach(order.size(), threads, [&](size_t i, unsigned) {
      GroupDistances(order[i], d, graph_offsets, graph_edges, reach);
    });
  }
  st.distance_ms = Ms(t0);

  t0 = Clock::now();
  WeightParams wp;
  wp.connectivity = use_connectivity;
  wp.penalty_per_unit = graph_penalty * distance_unit;
  wp.fade_start = 0.5f * static_cast<float>(reach);
  wp.inv_fade = 1.0f / (static_cast<float>(reach) - wp.fade_start);
  std::vector<SkinState> state(n), other(smoothing_iterations > 0 ? n : 0);
  std::vector<uint32_t> fallback(threads, 0);
  ParallelFor(n, threads, [&](size_t b, size_t e, unsigned ti) {
    for (size_t v = b; v < e; ++v) {
      if (VertexWeights(Vec(&positions[3 * v]), &d[kMaxSkinGroups * v], gb, wp, &state[v])) ++fallback[ti];
    }
  });
  for (uint32_t f : fallback) st.fallback_vertices += f;
  st.weights_ms = Ms(t0);

  t0 = Clock::now();
  for (uint32_t it = 0; it < smoothing_iterations; ++it) {
    ParallelFor(n, threads, [&](size_t b, size_t e, unsigned) {
      for (size_t v = b; v < e; ++v) {
        other[v] = SmoothVertex(static_cast<uint32_t>(v), state, graph_offsets, graph_edges, smoothing_alpha);
      }
    });
    state.swap(other);
  }
  st.smooth_ms = Ms(t0);

  ParallelFor(n, threads, [&](size_t b, size_t e, unsigned) {
    for (size_t v = b; v < e; ++v) {
      const SkinState& s = state[v];
      const float w[4] = {s.w0, s.w1, s.w2, skin_detail::Weight3(s)};
      for (int i = 0; i < 4; ++i) {
        const uint32_t j = (s.joints >> (8 * i)) & 0xffu;
        joints[4 * v + i] = static_cast<uint16_t>(j == kNoJoint ? 0 : j);
        weights[4 * v + i] = w[i];
      }
    }
  });
  if (stats) *stats = st;
}

}  // namespace handrig
