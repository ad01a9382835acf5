#include "compute/moments.h"

#include <array>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

#include "compute/quad_walk.h"
#include "engine/sequence.h"
#include "shaders/moments_push.h"
#include "shaders/spirv.h"
#include "core/parallel_for.h"

namespace handrig {

Moments MomentsFromSums(const double s[10]) {
  Moments m;
  m.count = static_cast<uint64_t>(s[0] + 0.5);
  if (m.count == 0) return m;
  const double n = s[0];
  m.mean = glm::dvec3(s[1], s[2], s[3]) / n;
  const glm::dvec3& c = m.mean;
  const double xx = s[4] / n - c.x * c.x, xy = s[5] / n - c.x * c.y, xz = s[6] / n - c.x * c.z;
  const double yy = s[7] / n - c.y * c.y, yz = s[8] / n - c.y * c.z, zz = s[9] / n - c.z * c.z;
  m.covariance = glm::dmat3(xx, xy, xz, xy, yy, yz, xz, yz, zz);
  return m;
}

JobCheck MomentsJob::Validate() const {
  if (!result) return {"result: none"};
  if (positions.size() % 3 != 0 || positions.empty()) {
    return {"positions: " + std::to_string(positions.size()) + " floats, not one or more xyz triples"};
  }
  return {};
}

void MomentsJob::Run(unsigned threads) const {
  const size_t n = positions.size() / 3;
  threads = ResolveThreads(threads);
  const glm::mat4 t = glm::transpose(transform);
  const glm::vec4 r0 = t[0], r1 = t[1], r2 = t[2];
  std::vector<std::array<double, 10>> partial(threads, std::array<double, 10>{});
  ParallelFor(n, threads, [&](size_t b, size_t e, unsigned ti) {
    double s[10] = {};
    for (size_t i = b; i < e; ++i) {
      const glm::vec4 p(positions[3 * i], positions[3 * i + 1], positions[3 * i + 2], 1.0f);
      const double x = glm::dot(r0, p), y = glm::dot(r1, p), z = glm::dot(r2, p);
      if (z < z_min) continue;
      s[0] += 1; s[1] += x; s[2] += y; s[3] += z;
      s[4] += x * x; s[5] += x * y; s[6] += x * z; s[7] += y * y; s[8] += y * z; s[9] += z * z;
    }
    std::copy(s, s + 10, partial[ti].begin());
  });
  double sums[10] = {};
  for (const auto& p : partial) {
    for (int k = 0; k < 10; ++k) sums[k] += p[k];
  }
  *result = MomentsFromSums(sums);
}

namespace {
using Push = gpu::MomentsPush;  // declared once for this pass and its shader
static_assert(sizeof(Push) == 80);
}  // namespace

MomentsPass::MomentsPass(engine::Context& ctx)
    : ctx_(ctx), pipeline_(ctx, {"moments", shaders::moments_comp(), 2, sizeof(Push), {}}) {}

void MomentsPass::Run(const MomentsJob& job, const DeviceMesh& mesh) {
  if (const JobCheck c = job.Validate(); !c) throw std::invalid_argument("MomentsJob: " + c.why);
  if (mesh.vertex_count() != job.positions.size() / 3) throw std::invalid_argument("MomentsPass: mesh/job mismatch");
  using namespace engine;
  std::vector<uint32_t> groups;
  uint32_t total = 0;
  for (const VertexChunk& c : mesh.chunks()) {
    groups.push_back(QuadWalkGroups(MakeQuadWalk(ctx_.info(), c.count)));
    total += groups.back();
  }
  StorageBuffer partials(ctx_, uint64_t{total} * 10 * 4, HostAccess::Read);
  Push push{};
  const glm::mat4 t = glm::transpose(job.transform);
  push.row0 = t[0];
  push.row1 = t[1];
  push.row2 = t[2];
  push.z_min = job.z_min;
  Sequence seq(ctx_, static_cast<uint32_t>(mesh.chunks().size()) + 1, 1);
  seq.Begin();
  seq.BeginTimer("moments");
  uint32_t offset = 0;
  for (size_t k = 0; k < mesh.chunks().size(); ++k) {
    const VertexChunk& c = mesh.chunks()[k];
    push.count = c.count;
    push.walk = MakeQuadWalk(ctx_.info(), c.count);
    push.group_offset = offset;
    seq.Dispatch(pipeline_, {BufferRange(mesh.positions(), uint64_t{c.first} * 12, ChunkBytes(c, 12)), partials},
                 push, groups[k]);
    offset += groups[k];
  }
  seq.EndTimer();
  seq.Download(partials);
  seq.Run();
  last_device_ms_ = seq.TimerMs("moments");
  const auto p = partials.host_as<float>();
  double sums[10] = {};
  for (uint32_t g = 0; g < total; ++g) {
    for (int k = 0; k < 10; ++k) sums[k] += p[10 * g + k];
  }
  *job.result = MomentsFromSums(sums);
}

}  // namespace handrig
