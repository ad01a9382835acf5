#include "compute/profile.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>

#include "compute/ordered_float.h"
#include "compute/quad_walk.h"
#include "engine/sequence.h"
#include "shaders/profile_push.h"
#include "shaders/spirv.h"
#include "core/parallel_for.h"

namespace handrig {

JobCheck ProfileJob::Validate() const {
  const size_t cells = axes.size() * bins;
  if (positions.empty() || positions.size() % 3 != 0) {
    return {"positions: " + std::to_string(positions.size()) + " floats, not one or more xyz triples"};
  }
  if (axes.empty() || axes.size() > kMaxProfileAxes) {
    return {"axes: " + std::to_string(axes.size()) + ", not in 1.." + std::to_string(kMaxProfileAxes)};
  }
  if (bins < 1 || bins > kMaxProfileBins) {
    return {"bins: " + std::to_string(bins) + ", not in 1.." + std::to_string(kMaxProfileBins)};
  }
  if (quad_stride < 1) return {"quad_stride: " + std::to_string(quad_stride) + ", not >= 1"};
  if (!(spill >= 0) || !std::isfinite(spill)) return {"spill: " + std::to_string(spill) + ", not finite and >= 0"};
  if (t_max.size() != cells || t_min.size() != cells || w_max.size() != cells || w_min.size() != cells ||
      count.size() != cells) {
    return {"outputs: not axes x bins = " + std::to_string(cells) + " cells each"};
  }
  for (size_t i = 0; i < axes.size(); ++i) {
    const ProfileAxis& a = axes[i];
    if (!(a.s_max > a.s_min) || !std::isfinite(a.s_min) || !std::isfinite(a.s_max)) {
      return {"axis " + std::to_string(i) + ": s range [" + std::to_string(a.s_min) + ", " + std::to_string(a.s_max) +
              "] is not finite and increasing"};
    }
  }
  return {};
}

void ProfileJob::Run(unsigned threads) const {
  const size_t n = positions.size() / 3;
  const size_t cells = axes.size() * bins;
  threads = ResolveThreads(threads);
  const glm::mat4 tr = glm::transpose(to_frame);
  const glm::vec4 r0 = tr[0], r1 = tr[1], r2 = tr[2];
  struct Cell {
    float t_max = -std::numeric_limits<float>::infinity(), t_min = std::numeric_limits<float>::infinity();
    float w_max = -std::numeric_limits<float>::infinity(), w_min = std::numeric_limits<float>::infinity();
    uint32_t count = 0;
    void Add(float t, float w) {
      Extend(t, w, 0.0f);
      ++count;
    }
    void Extend(float t, float w, float k) {  // t, w moved inwards by k; no count
      t_max = std::max(t_max, t - k); t_min = std::min(t_min, t + k);
      w_max = std::max(w_max, w - k); w_min = std::min(w_min, w + k);
    }
  };
  // A member in bin `local` (fraction u of the way along it) of axis a reaches its neighbours:
  // moved in by spill x d / (1 - d / bin length), d its distance past the neighbour's edge, so
  // that its reach ends (infinitely far in) where it would enter the bin beyond (spill_at below).
  std::vector<std::vector<Cell>> local(threads, std::vector<Cell>(cells));
  const size_t quads = (n + 3) / 4, used = (quads + quad_stride - 1) / quad_stride;
  // The axes and options as locals: the loop's stores into the cells would otherwise make the
  // compiler reload them (all floats) for every vertex and axis. The same values, the same
  // arithmetic.
  struct LocalAxis {
    ProfileAxis ax;
    float scale;
  };
  std::array<LocalAxis, kMaxProfileAxes> axis_data;
  const size_t axis_count = axes.size();
  for (size_t a = 0; a < axis_count; ++a) {
    axis_data[a].ax = axes[a];
    axis_data[a].scale = static_cast<float>(bins) / (axes[a].s_max - axes[a].s_min);
  }
  const size_t nbins = bins, stride = quad_stride;
  const bool nearest = nearest_only;
  const float spill_k = spill;
  const float* const pos = positions.data();
  ParallelFor(used, threads, [&](size_t qb, size_t qe, unsigned ti) {
    Cell* out = local[ti].data();
    const std::array<LocalAxis, kMaxProfileAxes> la = axis_data;
    const glm::vec4 row0 = r0, row1 = r1, row2 = r2;
    const auto spill_at = [&](Cell* o, size_t a, size_t lb, float u, float bin_len, float t, float w) {
      const auto inwards = [&](float frac) { return spill_k * (frac * bin_len) / (1.0f - frac); };
      if (lb > 0 && u < 1.0f) o[a * nbins + lb - 1].Extend(t, w, inwards(u));
      if (lb + 1 < nbins && u > 0.0f) o[a * nbins + lb + 1].Extend(t, w, inwards(1.0f - u));
    };
    for (size_t qi = qb; qi < qe; ++qi) {
     for (size_t i = 4 * qi * stride, i_end = std::min(n, i + 4); i < i_end; ++i) {
      const glm::vec4 p(pos[3 * i], pos[3 * i + 1], pos[3 * i + 2], 1.0f);
      const glm::vec3 q(glm::dot(row0, p), glm::dot(row1, p), glm::dot(row2, p));
      float best_r = 3e38f, best_t = 0, best_w = 0, best_u = 0, best_len = 0;
      size_t best = SIZE_MAX;
      for (size_t a = 0; a < axis_count; ++a) {
        const ProfileAxis& ax = la[a].ax;
        const glm::vec3 d = q - ax.origin;
        // The cheap tests first (most vertices lie outside most axes' s range); the same values
        // as computing all three then testing.
        const float s = glm::dot(d, ax.axis);
        if (s < ax.s_min || s >= ax.s_max) continue;
        const float w = glm::dot(d, ax.w_dir);
        if (std::abs(w) > ax.w_limit) continue;
        const float t = glm::dot(d, ax.t_dir);
        const float r = std::sqrt(t * t + w * w);
        if (r > ax.radius) continue;
        const float scale = la[a].scale;
        const float x = (s - ax.s_min) * scale, f = std::floor(x);
        const size_t cell = a * nbins + static_cast<size_t>(std::clamp(f, 0.0f, static_cast<float>(nbins - 1)));
        if (!nearest) {
          out[cell].Add(t, w);
          if (spill_k > 0) spill_at(out, a, cell - a * nbins, x - f, 1.0f / scale, t, w);
        } else if (r < best_r) {
          best_r = r; best = cell; best_t = t; best_w = w; best_u = x - f; best_len = 1.0f / scale;
        }
      }
      if (nearest && best != SIZE_MAX) {
        out[best].Add(best_t, best_w);
        if (spill_k > 0) spill_at(out, best / nbins, best % nbins, best_u, best_len, best_t, best_w);
      }
     }
    }
  });
  for (size_t c = 0; c < cells; ++c) {
    Cell m;
    for (const auto& l : local) {
      m.t_max = std::max(m.t_max, l[c].t_max); m.t_min = std::min(m.t_min, l[c].t_min);
      m.w_max = std::max(m.w_max, l[c].w_max); m.w_min = std::min(m.w_min, l[c].w_min);
      m.count += l[c].count;
    }
    if (m.count == 0) m = Cell{};  // no member: empty, whatever its neighbours spilled (as the shader reads it back)
    t_max[c] = m.t_max; t_min[c] = m.t_min; w_max[c] = m.w_max; w_min[c] = m.w_min; count[c] = m.count;
  }
}

namespace {
using Push = gpu::ProfilePush;  // declared once for this pass and its shader
static_assert(sizeof(Push) == 100);
// Shared cells: as many as the device allows (at most 8192 uints = 32 KiB).
uint32_t SharedUints(const engine::DeviceInfo& info) {
  return std::clamp<uint32_t>(info.max_shared_memory_bytes / 4, 5, 8192) / 5 * 5;
}
struct GpuAxis {
  float origin_smin[4], axis_smax[4], t_radius[4], w_limit[4], scale[4];
};
}  // namespace

ProfilePass::ProfilePass(engine::Context& ctx)
    : ctx_(ctx), pipeline_(ctx, {"profile", shaders::profile_comp(), 3, sizeof(Push), {SharedUints(ctx.info())}}) {}

void ProfilePass::Run(const ProfileJob& job, const DeviceMesh& mesh) {
  if (const JobCheck c = job.Validate(); !c) throw std::invalid_argument("ProfileJob: " + c.why);
  if (mesh.vertex_count() != job.positions.size() / 3) throw std::invalid_argument("ProfilePass: mesh/job mismatch");
  using namespace engine;
  const size_t cells = job.axes.size() * job.bins;
  StorageBuffer axes(ctx_, job.axes.size() * sizeof(GpuAxis), HostAccess::Write);
  StorageBuffer bins(ctx_, cells * 5 * 4, HostAccess::ReadWrite);
  auto ga = axes.host_as<GpuAxis>();
  for (size_t a = 0; a < job.axes.size(); ++a) {
    const ProfileAxis& x = job.axes[a];
    ga[a] = {{x.origin.x, x.origin.y, x.origin.z, x.s_min},
             {x.axis.x, x.axis.y, x.axis.z, x.s_max},
             {x.t_dir.x, x.t_dir.y, x.t_dir.z, std::min(x.radius, 1e18f) * std::min(x.radius, 1e18f)},
             {x.w_dir.x, x.w_dir.y, x.w_dir.z, std::min(x.w_limit, 3e38f)},
             {static_cast<float>(job.bins) / (x.s_max - x.s_min), 0, 0, 0}};
  }
  auto init = bins.host_as<uint32_t>();
  for (size_t c = 0; c < cells; ++c) {
    init[5 * c] = kOrderedEmptyMax;
    init[5 * c + 1] = kOrderedEmptyMin;
    init[5 * c + 2] = kOrderedEmptyMax;
    init[5 * c + 3] = kOrderedEmptyMin;
    init[5 * c + 4] = 0;
  }
  Push push{};
  const glm::mat4 t = glm::transpose(job.to_frame);
  push.row0 = t[0];
  push.row1 = t[1];
  push.row2 = t[2];
  push.axis_count = static_cast<uint32_t>(job.axes.size());
  push.bins = job.bins;
  push.nearest_only = job.nearest_only ? 1 : 0;
  push.use_shared = cells * 5 <= SharedUints(ctx_.info()) ? 1 : 0;
  push.quad_stride = job.quad_stride;
  push.spill = job.spill;
  Sequence seq(ctx_, static_cast<uint32_t>(mesh.chunks().size()) + 1, 1);
  seq.Begin();
  seq.Upload(axes);
  seq.Upload(bins);
  seq.BeginTimer("profile");
  for (const VertexChunk& c : mesh.chunks()) {
    push.count = c.count;
    // The walk covers the used quads only: every quad_stride-th of the whole mesh (the CPU
    // reference's choice), starting in this chunk at quad_offset.
    const uint32_t first_quad = c.first / 4, quads = (c.count + 3) / 4;
    push.quad_offset = (job.quad_stride - first_quad % job.quad_stride) % job.quad_stride;
    const uint32_t used = quads > push.quad_offset ? (quads - push.quad_offset + job.quad_stride - 1) / job.quad_stride : 0;
    if (used == 0) continue;
    push.walk = MakeQuadWalk(ctx_.info(), 4 * used);
    seq.Dispatch(pipeline_, {BufferRange(mesh.positions(), uint64_t{c.first} * 12, ChunkBytes(c, 12)), axes, bins},
                 push, QuadWalkGroups(push.walk));
    seq.Barrier();
  }
  seq.EndTimer();
  seq.Download(bins);
  seq.Run();
  last_device_ms_ = seq.TimerMs("profile");
  const auto out = bins.host_as<uint32_t>();
  constexpr float inf = std::numeric_limits<float>::infinity();
  for (size_t c = 0; c < cells; ++c) {
    const bool empty = out[5 * c + 4] == 0;
    job.t_max[c] = empty ? -inf : FloatFromOrdered(out[5 * c]);
    job.t_min[c] = empty ? inf : FloatFromOrdered(out[5 * c + 1]);
    job.w_max[c] = empty ? -inf : FloatFromOrdered(out[5 * c + 2]);
    job.w_min[c] = empty ? inf : FloatFromOrdered(out[5 * c + 3]);
    job.count[c] = out[5 * c + 4];
  }
}

void ProfileBuffers::Resize(size_t axes, uint32_t bins) {
  const size_t cells = axes * bins;
  t_max.assign(cells, 0);
  t_min.assign(cells, 0);
  w_max.assign(cells, 0);
  w_min.assign(cells, 0);
  count.assign(cells, 0);
}

void ProfileBuffers::Attach(ProfileJob& job) {
  job.t_max = t_max;
  job.t_min = t_min;
  job.w_max = w_max;
  job.w_min = w_min;
  job.count = count;
}

}  // namespace handrig
