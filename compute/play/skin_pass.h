// GPU skinning for playback: LBS or DQS of the whole mesh per sample, from a command buffer
// recorded once. The mesh lives on the device in persistent buffers (device-local + staging on
// a discrete GPU, mapped on unified memory: engine::StorageBuffer), read through uniform texel
// views, packed to 32 bytes a vertex (positions 3 floats, normal 2 x snorm16 octahedral:
// oct_normal.h, per influence a 24-bit fixed-point weight in [0, 2) and a u8 joint); per
// sample only the bone data (joints x 32 bytes: LBS rotation quaternion + translation, DQS the
// dual quaternion) is written and the recording re-submitted. Nothing is allocated per sample.
// Meshes larger than one texel view (maxTexelBufferElements, 65536 on SwiftShader) are skinned
// in slices, one dispatch each, in the same recording.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string_view>
#include <vector>

#include <glm/glm.hpp>

#include "compute/play/dq_skinning.h"
#include "engine/buffer.h"
#include "engine/pipeline.h"
#include "engine/sequence.h"
#include "core/job_check.h"

namespace handrig {

enum class SkinMethod { Linear, DualQuaternion };
// "lbs" or "dqs"; throws std::invalid_argument naming both.
SkinMethod ParseSkinMethod(std::string_view text);
const char* SkinMethodName(SkinMethod method);

// The skinned mesh's rest data (copied to the device by the pass's constructor).
struct SkinMesh {
  std::span<const float> positions;  // xyz per vertex
  std::span<const float> normals;    // xyz per vertex; empty: positions only
  std::span<const uint16_t> joints;  // 4 joint indices per vertex
  std::span<const float> weights;    // 4 weights per vertex
  uint32_t joint_count = 0;          // skin joints (bone matrices per sample)
  JobCheck Validate() const;
};

// The CPU reference of one pass sample: LBS (SkinningJob) or DQS (DualQuatSkinningJob).
void SkinOnCpu(SkinMethod method, const SkinMesh& mesh, std::span<const glm::mat4> skin_matrices,
               std::span<float> out_positions, std::span<float> out_normals, unsigned threads = 0);

// For tests: the paths other devices take, on any device.
struct SkinPassOptions {
  uint32_t max_slice_quads = 0;  // quads per dispatch at most (0: as the device's limits allow)
  bool force_staging = false;    // staging copies in and out, as on a discrete GPU
  bool scalar_positions = false; // positions as 3 R32_SFLOAT texels, as on devices without RGB32F texel buffers
};

class SkinPass {
 public:
  static constexpr uint32_t kMaxJoints = 256;  // joint indices travel as u8
  // Throws std::invalid_argument for a bad mesh or more than kMaxJoints joints,
  // engine::VulkanError for device failures.
  SkinPass(engine::Context& ctx, SkinMethod method, const SkinMesh& mesh, const SkinPassOptions& options = {});

  // Writes the bone data for `skin_matrices` (joint_count rigid matrices, posed world x inverse
  // bind) and submits the recording; waits for the previous submission first. Throws
  // std::invalid_argument for a matrix that is not a rotation + translation or whose
  // translation is not finite.
  void Submit(std::span<const glm::mat4> skin_matrices);
  // True once the last submission's fence signalled (non-blocking); outputs readable then.
  bool Poll() { return seq_->Poll(); }
  void Wait() { seq_->Wait(); }
  bool pending() const { return seq_->pending(); }

  // The skinned vertices (host view) after Wait/Poll.
  std::span<const float> positions() const;
  std::span<const float> normals() const;  // empty when the mesh has none
  uint32_t vertex_count() const { return count_; }
  // Device time of the last submission's dispatches (ms, from timestamps); NaN when the queue
  // has no timestamps.
  double device_ms() const { return seq_->TimerMs("skin"); }
  uint32_t slices() const { return slices_; }
  SkinMethod method() const { return method_; }

 private:
  engine::Context& ctx_;
  SkinMethod method_;
  uint32_t position_texels_ = 1;  // texels per vertex position (skin_vertex.glsl's kPositionTexels)
  uint32_t count_ = 0;
  uint32_t joint_count_ = 0;
  bool has_normals_ = false;
  uint32_t slices_ = 0;
  engine::ComputePipeline pipeline_;
  engine::StorageBuffer positions_, normals_, influences_, bones_, out_positions_, out_normals_;
  engine::TexelView bone_view_;
  std::vector<engine::TexelView> views_;  // per slice: positions, normals, influences
  std::vector<DualQuat> dual_quats_;  // scratch, sized once
  std::unique_ptr<engine::Sequence> seq_;  // sized for the slices
};

}  // namespace handrig
