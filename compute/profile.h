// Binned silhouettes of a mesh along up to eight axes at once: for every bin along an axis, the
// extent of its member vertices in the two perpendicular directions. With one axis along the
// hand (z) this is the cross-section profile used to find the wrist and orient the hand; with
// one axis per finger (paper step 2.2-2.3) it is each Finger boundary: t_max/t_min are the
// dorsal/palmar silhouettes of the finger projected onto its (axis, t) plane, and their
// distances from the finger's line are the Finger norm.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include <glm/glm.hpp>

#include "compute/device_mesh.h"
#include "engine/pipeline.h"
#include "core/job_check.h"

namespace handrig {

inline constexpr uint32_t kMaxProfileAxes = 8;
inline constexpr uint32_t kMaxProfileBins = 512;

struct ProfileAxis {
  glm::vec3 origin{0.0f};               // where s = 0 (paper frame)
  glm::vec3 axis{0.0f, 0.0f, 1.0f};     // unit direction of s
  glm::vec3 t_dir{0.0f, 1.0f, 0.0f};    // unit, perpendicular to axis: the projection plane's other direction
  glm::vec3 w_dir{1.0f, 0.0f, 0.0f};    // unit, perpendicular to both: across the projection
  float s_min = 0.0f;                   // s at the low edge of bin 0
  float s_max = 1.0f;                   // s at the high edge of the last bin
  float radius = 1e30f;                 // members lie within this distance of the axis line
  float w_limit = 1e30f;                // and within |w| <= w_limit
};

struct ProfileJob {
  std::span<const float> positions;     // xyz per vertex, input coordinates
  glm::mat4 to_frame{1.0f};             // input -> paper frame (affine rows used)
  std::span<const ProfileAxis> axes;    // 1..kMaxProfileAxes axes
  uint32_t bins = 128;                  // bins per axis, 1..kMaxProfileBins
  bool nearest_only = true;             // a vertex counts only for the member axis it is nearest to
  uint32_t quad_stride = 1;             // use every quad_stride-th run of 4 vertices (silhouettes of dense scans need not see every vertex)
  std::span<float> t_max;               // out: axes.size() * bins, -inf where empty
  std::span<float> t_min;               // out: +inf where empty
  std::span<float> w_max;               // out: -inf where empty
  std::span<float> w_min;               // out: +inf where empty
  std::span<uint32_t> count;            // out: member vertices per bin
  float spill = 0;                      // > 0: a member's t and w also reach the two neighbouring bins, moved inwards by spill x d / (1 - d / bin length), d its distance past their edge (silhouettes then move continuously as vertices cross bin edges); counts stay per bin

  JobCheck Validate() const;
  void Run(unsigned threads = 0) const;  // CPU reference
};

class ProfilePass {
 public:
  explicit ProfilePass(engine::Context& ctx);
  void Run(const ProfileJob& job, const DeviceMesh& mesh);
  double last_device_ms() const { return last_device_ms_; }

 private:
  engine::Context& ctx_;
  engine::ComputePipeline pipeline_;
  double last_device_ms_ = 0;
};

// Output arrays for a job, owned (convenience for callers).
struct ProfileBuffers {
  std::vector<float> t_max, t_min, w_max, w_min;
  std::vector<uint32_t> count;
  void Resize(size_t axes, uint32_t bins);
  void Attach(ProfileJob& job);
};

}  // namespace handrig
