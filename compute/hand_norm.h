// Hand norm and Hand boundary (paper step 1.1-1.3): every vertex's distance from the origin and
// the upper envelope of (key, Hand norm), key = paper-frame x (paper mode) or the polar angle
// about the origin in the palm plane (default mode, where spread fingers separate better).
// The envelope is the part of MATLAB's `boundary` that holds the tips and roots.
#pragma once

#include <cstdint>
#include <span>

#include <glm/glm.hpp>

#include "compute/device_mesh.h"
#include "engine/pipeline.h"
#include "core/job_check.h"

namespace handrig {

enum class EnvelopeKey : uint32_t {
  X = 0,      // paper-frame x (across the fingers), as in the paper's Figure 1
  Angle = 1,  // atan2(x - origin.x, z - origin.z): polar angle in the palm plane, radians
};

inline constexpr uint32_t kMaxEnvelopeBins = 2048;
inline constexpr uint32_t kNoVertex = 0xffffffffu;

struct HandNormJob {
  std::span<const float> positions;       // xyz per vertex, input coordinates
  glm::mat4 to_frame{1.0f};               // input -> paper frame (mm); only the affine rows are used
  glm::vec3 origin{0.0f};                 // Hand-norm origin, paper frame
  float envelope_z_min = -1e30f;          // vertices with paper-frame z below are left out of the envelope (forearm)
  EnvelopeKey key = EnvelopeKey::X;       // what the envelope is binned over
  float key_min = 0.0f;                   // key at the low edge of bin 0
  float key_max = 1.0f;                   // key at the high edge of the last bin
  uint32_t bins = 1024;                   // envelope bins, 1..kMaxEnvelopeBins
  std::span<float> norms;                 // out, optional (empty: skipped): Hand norm per vertex (mm)
  std::span<float> envelope;              // out: largest Hand norm per bin, -1 where the bin is empty
  std::span<uint32_t> envelope_vertex;    // out: the vertex holding it (lowest index on ties), kNoVertex if empty

  JobCheck Validate() const;
  // CPU reference; threads = 0 uses every core.
  void Run(unsigned threads = 0) const;
  // Only the per-vertex norms (when requested).
  void RunNorms(unsigned threads = 0) const;
};

// Bin of `key` (clamped to the range), identical on CPU and GPU.
uint32_t EnvelopeBin(float key, float key_min, float key_max, uint32_t bins);

// The same job on the GPU: the envelope in one dispatch per chunk, its vertices in a second;
// requested per-vertex norms are computed on the host meanwhile.
class HandNormPass {
 public:
  explicit HandNormPass(engine::Context& ctx);
  // Runs `job` on `mesh` (which must hold job.positions) and fills the job's outputs.
  void Run(const HandNormJob& job, const DeviceMesh& mesh);
  double last_device_ms() const { return last_device_ms_; }

 private:
  engine::Context& ctx_;
  engine::ComputePipeline max_pipeline_;
  engine::ComputePipeline vertex_pipeline_;
  double last_device_ms_ = 0;
};

}  // namespace handrig
