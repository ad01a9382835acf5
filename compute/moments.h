// Vertex count, centroid and covariance of (transformed) positions: the input to the PCA
// alignment and to the centroid of paper step 1.1.
#pragma once

#include <cstdint>
#include <span>

#include <glm/glm.hpp>

#include "compute/device_mesh.h"
#include "engine/pipeline.h"
#include "core/job_check.h"

namespace handrig {

struct Moments {
  uint64_t count = 0;            // vertices that passed the z filter
  glm::dvec3 mean{0.0};          // centroid
  glm::dmat3 covariance{0.0};    // population covariance
};

struct MomentsJob {
  std::span<const float> positions;  // xyz per vertex, input coordinates
  glm::mat4 transform{1.0f};         // applied first: q = transform * p (affine rows used)
  float z_min = -1e30f;              // only vertices with q.z >= z_min count
  Moments* result = nullptr;         // out

  JobCheck Validate() const;
  void Run(unsigned threads = 0) const;  // CPU reference
};

class MomentsPass {
 public:
  explicit MomentsPass(engine::Context& ctx);
  void Run(const MomentsJob& job, const DeviceMesh& mesh);
  double last_device_ms() const { return last_device_ms_; }

 private:
  engine::Context& ctx_;
  engine::ComputePipeline pipeline_;
  double last_device_ms_ = 0;
};

// Turns raw sums (count, sx, sy, sz, sxx, sxy, sxz, syy, syz, szz) into Moments.
Moments MomentsFromSums(const double sums[10]);

// Adds one point to such raw sums.
inline void AddToMomentSums(double sums[10], const glm::dvec3& q) {
  sums[0] += 1; sums[1] += q.x; sums[2] += q.y; sums[3] += q.z;
  sums[4] += q.x * q.x; sums[5] += q.x * q.y; sums[6] += q.x * q.z; sums[7] += q.y * q.y; sums[8] += q.y * q.z; sums[9] += q.z * q.z;
}

}  // namespace handrig
