// SkinWeightsPass: SkinWeightsJob on the GPU (shaders/skin_seed, skin_active, skin_relax,
// skin_weights, skin_smooth). The passes work in a spatial vertex order; per-vertex arrays that
// they gather from at random (group distances, influences) are bound whole, positions and graph
// rows per chunk.
#include <algorithm>
#include <chrono>
#include <cstring>

#include <meshoptimizer.h>

#include "compute/device_mesh.h"
#include "compute/quad_walk.h"
#include "compute/rig/rig_error.h"
#include "compute/rig/skin_weights.h"
#include "engine/sequence.h"
#include "shaders/skin_active_push.h"
#include "shaders/skin_relax_push.h"
#include "shaders/skin_seed_push.h"
#include "shaders/skin_smooth_push.h"
#include "shaders/skin_weights_push.h"
#include "shaders/spirv.h"
#include "core/parallel_for.h"

namespace handrig {

namespace {

using Clock = std::chrono::steady_clock;
double Ms(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

// Each pass's push constants, declared once for it and its shader (shaders/skin_*_push.h).
using gpu::ActivePush;
using gpu::RelaxPush;
using gpu::SeedPush;
using gpu::SmoothPush;
using gpu::WeightsPush;
static_assert(sizeof(WeightsPush::group_bones) == kMaxSkinGroups * sizeof(uint32_t));
static_assert(sizeof(SeedPush) == 44 && sizeof(ActivePush) == 32 && sizeof(RelaxPush) == 44 && sizeof(WeightsPush) == 80 &&
              sizeof(SmoothPush) == 36);

// Sweeps recorded per submission: a 1M-vertex hand converges in about 12, and a sweep past
// convergence costs almost nothing (its indirect dispatches are empty).
constexpr uint32_t kSweepsPerBatch = 16;
constexpr uint32_t kSweepCounter = 32;  // counters [32, 48): per sweep of a batch
constexpr uint32_t kCounters = 64;

// Keeps `buffer` if it is large enough, else allocates `bytes` (large fresh allocations fault in
// slowly, so buffers live across runs).
void Ensure(engine::Context& ctx, engine::StorageBuffer& buffer, uint64_t bytes, engine::HostAccess access,
            bool storage_texels = false) {
  bytes = std::max<uint64_t>(bytes, 16);
  if (buffer.handle() != VK_NULL_HANDLE && buffer.size() >= bytes) return;
  buffer = engine::StorageBuffer();
  buffer = engine::StorageBuffer(ctx, bytes, access, false, storage_texels);
}

}  // namespace

SkinWeightsPass::SkinWeightsPass(engine::Context& ctx)
    : ctx_(ctx),
      seed_(ctx, {"skin_seed", shaders::skin_seed_comp(), 6, sizeof(SeedPush), {}, 0b010011}),
      active_(ctx, {"skin_active", shaders::skin_active_comp(), 3, sizeof(ActivePush), {}}),
      relax_(ctx, {"skin_relax", shaders::skin_relax_comp(), 6, sizeof(RelaxPush), {}, 0b000011, 0b000100}),
      weights_(ctx, {"skin_weights", shaders::skin_weights_comp(), 6, sizeof(WeightsPush), {}, 0b100111}),
      smooth_(ctx, {"skin_smooth", shaders::skin_smooth_comp(), 4, sizeof(SmoothPush), {}, 0b0111}) {}

void SkinWeightsPass::Run(const SkinWeightsJob& job) {
  using namespace engine;
  if (const JobCheck c = job.Validate(); !c) throw RigError("skin weights: " + c.why);
  const DeviceInfo& info = ctx_.info();
  const uint32_t n = static_cast<uint32_t>(job.positions.size() / 3);
  const uint64_t padded = PaddedVertexCount(n);
  // Group distances and influences are bound whole: 16 bytes a vertex in one storage binding
  // and one texel view.
  const uint64_t max_vertices = std::min<uint64_t>(info.max_storage_buffer_range / 16, info.max_texel_buffer_elements);
  if (padded > max_vertices) {
    throw RigError("skin weights: " + std::to_string(n) + " vertices need " + std::to_string(padded * 16) +
                   " bytes in one storage binding and " + std::to_string(padded) + " texels in one texel view; " +
                   info.name + " allows " + std::to_string(info.max_storage_buffer_range) + " bytes and " +
                   std::to_string(info.max_texel_buffer_elements) + " texels (at most " + std::to_string(max_vertices) +
                   " vertices)");
  }
  const uint32_t block_total = (n + skin_detail::kRelaxBlock - 1) / skin_detail::kRelaxBlock;
  const uint64_t edges = job.graph_edges.size() / 2;
  SkinWeightsStats st;

  // Inputs, in spatial order: blocks of consecutive vertices become compact patches, so a sweep
  // visits few blocks and every gather stays local. Results return in the job's order.
  auto t0 = Clock::now();
  Ensure(ctx_, positions_, padded * 12, HostAccess::Write);
  Ensure(ctx_, offsets_, (uint64_t{n} + 1) * 4, HostAccess::Write);
  Ensure(ctx_, edges_, edges * 8, HostAccess::Write);
  Ensure(ctx_, bones_, kMaxSkinBones * sizeof(skin_detail::GpuBone), HostAccess::Write);
  Ensure(ctx_, distance_, padded * 16, HostAccess::Read, true);  // relaxed through a storage texel view
  Ensure(ctx_, state_[0], padded * 16, HostAccess::Read);
  Ensure(ctx_, state_[1], padded * 16, HostAccess::Read);
  Ensure(ctx_, flags_, kCounters * 4, HostAccess::Read);
  to_new_.resize(n);
  to_old_.resize(n);
  meshopt_spatialSortRemap(to_new_.data(), job.positions.data(), n, 3 * sizeof(float));
  for (uint32_t v = 0; v < n; ++v) to_old_[to_new_[v]] = v;
  float* pos = positions_.host_as<float>().data();
  uint32_t* off = offsets_.host_as<uint32_t>().data();
  uint32_t* edge = edges ? edges_.host_as<uint32_t>().data() : nullptr;
  off[0] = 0;
  for (uint32_t p = 0; p < n; ++p) {
    const uint32_t v = to_old_[p];
    off[p + 1] = off[p] + (job.graph_offsets[v + 1] - job.graph_offsets[v]);
  }
  ParallelFor(n, 0, [&](size_t b, size_t e, unsigned) {
    for (size_t p = b; p < e; ++p) {
      const uint32_t v = to_old_[p];
      std::memcpy(pos + 3 * p, job.positions.data() + 3 * size_t{v}, 12);
      uint32_t out = off[p];
      for (uint32_t k = job.graph_offsets[v]; k < job.graph_offsets[v + 1]; ++k, ++out) {
        edge[2 * size_t{out}] = to_new_[job.graph_edges[2 * size_t{k}]];
        edge[2 * size_t{out} + 1] = job.graph_edges[2 * size_t{k} + 1];
      }
    }
  });
  std::memset(pos + 3 * size_t{n}, 0, (padded - n) * 12);
  const std::span<const uint32_t> offsets(off, size_t{n} + 1);
  // Graph rows and edges are read through texel views of each chunk (4-byte texels at the
  // smallest), positions too: each chunk within the storage and texel limits, its offsets
  // aligned for both.
  const uint64_t max_range = std::min<uint64_t>(info.max_storage_buffer_range, uint64_t{info.max_texel_buffer_elements} * 4);
  const uint64_t alignment = std::max(info.min_storage_buffer_offset_alignment, info.min_texel_buffer_offset_alignment);
  const auto chunks = skin_detail::PlanGraphChunks(offsets, max_range, alignment, max_chunk_vertices);
  std::vector<uint32_t> block_graph;
  if (job.use_connectivity) block_graph = skin_detail::BuildBlockGraph(offsets, {edge, 2 * edges});
  Ensure(ctx_, block_graph_, block_graph.size() * 4, HostAccess::Write);
  // Blocks: changed flags of two sweeps, the active lists, the seed codes per block. Args: per
  // chunk the relaxation's indirect workgroup counts (x: its active list's length, 1, 1, pad),
  // a buffer of their own (the relaxation writes Blocks while a later chunk's counts are read).
  const uint32_t mask_offset = 3 * block_total;
  const uint32_t pending_offset = 4 * block_total;  // then a bit per vertex (8 words per block)
  Ensure(ctx_, blocks_, uint64_t{12} * block_total * 4, HostAccess::None);
  Ensure(ctx_, args_, chunks.size() * 16, HostAccess::None);
  if (!block_graph.empty()) std::memcpy(block_graph_.host().data(), block_graph.data(), block_graph.size() * 4);
  const auto gb = skin_detail::PackBones(job.bones);
  std::memcpy(bones_.host().data(), gb.data(), gb.size() * sizeof(skin_detail::GpuBone));
  st.upload_ms = Ms(t0);

  const uint32_t bone_count = static_cast<uint32_t>(job.bones.size());
  const uint32_t conn = job.use_connectivity ? 1u : 0u;
  const uint32_t per_recording =
      static_cast<uint32_t>(chunks.size()) * (2 * kSweepsPerBatch + job.smoothing_iterations + 3) + 8;
  Sequence seq(ctx_, per_recording, kSweepsPerBatch + 4);

  // Texel views: positions and graph per chunk; bones, group distances and influences whole.
  struct ChunkViews {
    TexelView positions, offsets, edges;
  };
  std::vector<ChunkViews> views(chunks.size());
  for (size_t ci = 0; ci < chunks.size(); ++ci) {
    const auto& c = chunks[ci];
    views[ci].positions = TexelView(ctx_, positions_, VK_FORMAT_R32G32B32A32_SFLOAT, 16, uint64_t{c.first} * 12,
                                    PaddedVertexCount(c.count) * 12);
    views[ci].offsets = TexelView(ctx_, offsets_, VK_FORMAT_R32_UINT, 4, uint64_t{c.first} * 4, (uint64_t{c.count} + 1) * 4);
    views[ci].edges = TexelView(ctx_, edges_, VK_FORMAT_R32G32_UINT, 8, uint64_t{c.edge_base} * 8,
                                std::max<uint64_t>(8, uint64_t{c.edge_end - c.edge_base} * 8));
  }
  const TexelView bone_f(ctx_, bones_, VK_FORMAT_R32G32B32A32_SFLOAT, 16, 0, kMaxSkinBones * sizeof(skin_detail::GpuBone));
  const TexelView bone_u(ctx_, bones_, VK_FORMAT_R32G32B32A32_UINT, 16, 0, kMaxSkinBones * sizeof(skin_detail::GpuBone));
  const TexelView distance_view(ctx_, distance_, VK_FORMAT_R32G32B32A32_UINT, 16, 0, padded * 16);
  const TexelView distance_image(ctx_, distance_, VK_FORMAT_R32G32B32A32_UINT, 16, 0, padded * 16, true);
  const TexelView state_view[2] = {TexelView(ctx_, state_[0], VK_FORMAT_R32G32B32A32_UINT, 16, 0, padded * 16),
                                   TexelView(ctx_, state_[1], VK_FORMAT_R32G32B32A32_UINT, 16, 0, padded * 16)};

  // Seeds, recorded with the first batch of sweeps (one submission less).
  seq.Begin();
  seq.Upload(positions_);
  seq.Upload(offsets_);
  if (edges) seq.Upload(edges_);
  seq.Upload(bones_);
  if (!block_graph.empty()) seq.Upload(block_graph_);
  seq.Fill(flags_, 0);
  seq.Fill(blocks_, 0, uint64_t{mask_offset} * 4, uint64_t{9} * block_total * 4);  // seed codes, pending bits
  seq.Fill(args_, 1, 0, chunks.size() * 16);  // y = z = 1 (x is cleared per sweep)
  seq.Barrier();
  seq.BeginTimer("skin_seed");
  for (size_t ci = 0; ci < chunks.size(); ++ci) {
    const auto& c = chunks[ci];
    SeedPush push{MakeQuadWalk(info, c.count, true), c.count, c.first, bone_count, conn,
                  (1.0f + job.ambiguity_margin) * (1.0f + job.ambiguity_margin), mask_offset};
    seq.Dispatch(seed_, {views[ci].positions, bone_f, distance_, flags_, bone_u, blocks_}, push, QuadWalkGroups(push.walk));
    seq.Barrier();  // the chunks' atomics share the counters
  }
  seq.EndTimer();
  bool seed_timed = false;
  auto read_seed_timer = [&] {
    if (!seed_timed) st.seed_ms = seq.TimerMs("skin_seed");
    seed_timed = true;
  };

  // Graph distances: batches of sweeps, all in one command buffer each, until one changes
  // nothing. Each sweep lists its blocks (skin_active) and relaxes them in an indirect dispatch
  // of exactly that many workgroups.
  st.converged = !job.use_connectivity;
  while (job.use_connectivity && !st.converged && st.sweeps < max_sweeps) {
    if (!seq.recording()) seq.Begin();
    seq.Fill(flags_, 0, kSweepCounter * 4, kSweepsPerBatch * 4);
    for (uint32_t s = 0; s < kSweepsPerBatch; ++s) {
      const uint32_t sweep = st.sweeps + s;
      const uint32_t changed_out = (sweep % 2) * block_total, changed_in = ((sweep + 1) % 2) * block_total;
      seq.Fill(blocks_, 0, uint64_t{changed_out} * 4, uint64_t{block_total} * 4);
      for (size_t ci = 0; ci < chunks.size(); ++ci) seq.Fill(args_, 0, 16 * ci, 4);
      seq.Barrier();
      seq.BeginTimer("sweep" + std::to_string(s));
      for (size_t ci = 0; ci < chunks.size(); ++ci) {
        const auto& c = chunks[ci];
        const uint32_t b0 = c.first / skin_detail::kRelaxBlock;
        const uint32_t nb = (c.count + skin_detail::kRelaxBlock - 1) / skin_detail::kRelaxBlock;
        ActivePush push{b0, nb, block_total, sweep == 0 ? 1u : 0u, changed_in, 2 * block_total + b0,
                        4 * static_cast<uint32_t>(ci), mask_offset};
        seq.Dispatch(active_, {block_graph_, blocks_, args_}, push, GroupCount(nb, 256, info.max_workgroup_count_x));
      }
      seq.Barrier();
      for (size_t ci = 0; ci < chunks.size(); ++ci) {
        const auto& c = chunks[ci];
        const uint32_t b0 = c.first / skin_detail::kRelaxBlock;
        RelaxPush push{c.count, c.first, c.edge_base, job.reach, kSweepCounter + s, changed_out,
                       2 * block_total + b0, 4 * static_cast<uint32_t>(ci), sweep == 0 ? 1u : 0u, pending_offset,
                       std::max(1u, max_inner_sweeps)};
        seq.DispatchIndirect(relax_, {views[ci].offsets, views[ci].edges, distance_image, flags_, blocks_, args_}, push,
                             args_, 16 * ci);
      }
      seq.EndTimer();
      seq.Barrier();
    }
    seq.Download(flags_);
    seq.Run();
    read_seed_timer();
    const auto counters = flags_.host_as<uint32_t>();
    for (uint32_t s = 0; s < kSweepsPerBatch && !st.converged; ++s) {
      ++st.sweeps;
      st.converged = counters[kSweepCounter + s] == 0;
      const double ms = seq.TimerMs("sweep" + std::to_string(s));
      st.distance_ms += ms;
      st.sweep_ms.push_back(ms);
      st.sweep_blocks.push_back(counters[kSweepCounter + s]);
    }
  }

  // Weights and smoothing.
  if (!seq.recording()) seq.Begin();
  seq.BeginTimer("skin_weights");
  for (size_t ci = 0; ci < chunks.size(); ++ci) {
    const auto& c = chunks[ci];
    const float fade_start = 0.5f * static_cast<float>(job.reach);
    WeightsPush push{MakeQuadWalk(info, c.count, true), c.count, c.first, bone_count, conn,
                     job.graph_penalty * job.distance_unit, fade_start,
                     1.0f / (static_cast<float>(job.reach) - fade_start), {}};
    for (uint32_t b = 0; b < bone_count; ++b) push.group_bones[job.bones[b].group] |= 1u << b;
    seq.Dispatch(weights_, {views[ci].positions, bone_f, distance_view, state_[0], flags_, bone_u}, push, QuadWalkGroups(push.walk));
    seq.Barrier();
  }
  seq.BeginTimer("skin_smooth");
  for (uint32_t it = 0; it < job.smoothing_iterations; ++it) {
    for (size_t ci = 0; ci < chunks.size(); ++ci) {
      const auto& c = chunks[ci];
      SmoothPush push{MakeQuadWalk(info, c.count, true), c.count, c.first, c.edge_base, job.smoothing_alpha};
      seq.Dispatch(smooth_, {views[ci].offsets, views[ci].edges, state_view[it % 2], state_[(it + 1) % 2]}, push,
                   QuadWalkGroups(push.walk));
      seq.Barrier();
    }
  }
  seq.EndTimer();
  const StorageBuffer& result = state_[job.smoothing_iterations % 2];
  seq.Download(result, 0, padded * 16);
  if (!job.group_distance.empty()) seq.Download(distance_, 0, padded * 16);
  seq.Download(flags_);
  seq.Run();
  read_seed_timer();
  st.weights_ms = seq.TimerMs("skin_weights");
  st.smooth_ms = job.smoothing_iterations ? seq.TimerMs("skin_smooth") : 0.0;

  const auto t1 = Clock::now();
  const auto counters = flags_.host_as<uint32_t>();
  for (uint32_t g = 0; g < kMaxSkinGroups; ++g) st.seeds[g] = counters[g];
  st.fallback_vertices = counters[8];
  const auto* s = reinterpret_cast<const skin_detail::SkinState*>(result.host().data());
  const auto* d = reinterpret_cast<const uint16_t*>(distance_.host().data());
  ParallelFor(n, 0, [&](size_t b, size_t e, unsigned) {
    for (size_t v = b; v < e; ++v) {
      const skin_detail::SkinState& sv = s[to_new_[v]];
      const float w[4] = {sv.w0, sv.w1, sv.w2, skin_detail::Weight3(sv)};
      for (int i = 0; i < 4; ++i) {
        const uint32_t j = (sv.joints >> (8 * i)) & 0xffu;
        job.joints[4 * v + i] = static_cast<uint16_t>(j == skin_detail::kNoJoint ? 0 : j);
        job.weights[4 * v + i] = w[i];
      }
      if (!job.group_distance.empty()) {
        std::memcpy(&job.group_distance[kMaxSkinGroups * v], d + kMaxSkinGroups * size_t{to_new_[v]}, 2 * kMaxSkinGroups);
      }
    }
  });
  st.download_ms = Ms(t1);
  last_device_ms_ = st.seed_ms + st.distance_ms + st.weights_ms + st.smooth_ms;
  if (job.stats) *job.stats = st;
}

}  // namespace handrig
