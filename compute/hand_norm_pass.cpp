// GPU implementation of HandNormJob: the envelope on the device, the per-vertex norms on the
// host (they are only needed there, and computing them costs less than moving them).
#include <cstring>
#include <stdexcept>

#include "compute/hand_norm.h"
#include "compute/ordered_float.h"
#include "compute/quad_walk.h"
#include "engine/sequence.h"
#include "shaders/hand_norm_push.h"
#include "shaders/spirv.h"

namespace handrig {

namespace {
using Push = gpu::HandNormPush;  // declared once for this pass and its shader
static_assert(sizeof(Push) == 108);
}  // namespace

HandNormPass::HandNormPass(engine::Context& ctx)
    : ctx_(ctx),
      max_pipeline_(ctx, {"hand_norm_max", shaders::hand_norm_comp(), 3, sizeof(Push), {0}}),
      vertex_pipeline_(ctx, {"hand_norm_vertex", shaders::hand_norm_comp(), 3, sizeof(Push), {1}}) {}

void HandNormPass::Run(const HandNormJob& job, const DeviceMesh& mesh) {
  if (const JobCheck c = job.Validate(); !c) throw std::invalid_argument("HandNormJob: " + c.why);
  if (mesh.vertex_count() != job.positions.size() / 3) throw std::invalid_argument("HandNormPass: mesh/job mismatch");
  using namespace engine;
  StorageBuffer envelope(ctx_, job.bins * 4, HostAccess::Read);
  StorageBuffer envelope_vertex(ctx_, job.bins * 4, HostAccess::Read);

  Push push{};
  const glm::mat4 t = glm::transpose(job.to_frame);
  push.row0 = t[0];
  push.row1 = t[1];
  push.row2 = t[2];
  push.origin_zmin[0] = job.origin.x;
  push.origin_zmin[1] = job.origin.y;
  push.origin_zmin[2] = job.origin.z;
  push.origin_zmin[3] = job.envelope_z_min;
  push.key_min = job.key_min;
  push.inv_bin_width = static_cast<float>(job.bins) / (job.key_max - job.key_min);
  push.bins = job.bins;
  push.key_mode = static_cast<uint32_t>(job.key);

  Sequence seq(ctx_, 2 * static_cast<uint32_t>(mesh.chunks().size()) + 2, 2);
  seq.Begin();
  seq.Fill(envelope, kOrderedEmptyMax);
  seq.Fill(envelope_vertex, kNoVertex);
  seq.Barrier();
  for (const ComputePipeline* pipeline : {&max_pipeline_, &vertex_pipeline_}) {
    seq.BeginTimer(pipeline->name());
    for (const VertexChunk& c : mesh.chunks()) {
      push.count = c.count;
      push.first = c.first;
      push.walk = MakeQuadWalk(ctx_.info(), c.count);
      seq.Dispatch(*pipeline,
                   {BufferRange(mesh.positions(), uint64_t{c.first} * 12, ChunkBytes(c, 12)), envelope,
                    envelope_vertex},
                   push, QuadWalkGroups(push.walk));
      seq.Barrier();  // chunks share the envelope's atomics
    }
    seq.EndTimer();
  }
  seq.Download(envelope);
  seq.Download(envelope_vertex);
  seq.Submit();
  // Norms on the host while the device works.
  job.RunNorms();
  seq.Wait();
  last_device_ms_ = seq.TimerMs("hand_norm_max") + seq.TimerMs("hand_norm_vertex");

  const auto env = envelope.host_as<uint32_t>();
  const auto ev = envelope_vertex.host_as<uint32_t>();
  for (uint32_t b = 0; b < job.bins; ++b) {
    job.envelope[b] = env[b] == kOrderedEmptyMax ? -1.0f : FloatFromOrdered(env[b]);
    job.envelope_vertex[b] = ev[b];
  }
}

}  // namespace handrig
