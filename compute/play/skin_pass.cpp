// SkinPass: shaders/skin_lbs.comp and skin_dqs.comp behind one pre-recorded command buffer.
#include "compute/play/skin_pass.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>

#include "compute/play/oct_normal.h"
#include "compute/rig/skinning.h"
#include "shaders/skin_vertex_push.h"
#include "shaders/spirv.h"

namespace handrig {

namespace {
using Push = gpu::SkinVertexPush;  // declared once for this pass and its shaders
static_assert(sizeof(Push) == 8);
constexpr uint32_t kGroupSize = 256;  // local_size_x of both shaders (skin_vertex.glsl)
// Bytes per quad of vertices, per buffer (skin_vertex.glsl; buffers are padded to whole quads so
// that every slice starts at a multiple of 16 bytes x a power of two).
constexpr uint64_t kPositionQuad = 48, kNormalQuad = 16, kInfluenceQuad = 64, kOutQuad = 48;
constexpr double kWeightScale = 8388608.0;  // 2^23: 24-bit fixed-point weights in [0, 2) (skin_vertex.glsl)
constexpr uint32_t kTexel = 16;              // influences and bones: 4 x 32-bit texels

// Texels per vertex position: 1 where the device takes R32G32B32_SFLOAT uniform texel buffers
// (lavapipe), else 3 x R32_SFLOAT (SwiftShader; optional in Vulkan).
uint32_t PositionTexels(const engine::Context& ctx, const SkinPassOptions& options) {
  VkFormatProperties fp{};
  vkGetPhysicalDeviceFormatProperties(ctx.physical_device(), VK_FORMAT_R32G32B32_SFLOAT, &fp);
  const bool rgb = (fp.bufferFeatures & VK_FORMAT_FEATURE_UNIFORM_TEXEL_BUFFER_BIT) != 0;
  return rgb && !options.scalar_positions ? 1 : 3;
}

engine::ComputePipelineDesc PipelineDesc(SkinMethod method, uint32_t position_texels) {
  constexpr uint32_t texels = 0xfu;  // bindings 0-3: uniform texel buffers; 4, 5: storage
  if (method == SkinMethod::Linear) {
    return {"skin_lbs", shaders::skin_lbs_comp(), 6, sizeof(Push), {position_texels}, texels};
  }
  return {"skin_dqs", shaders::skin_dqs_comp(), 6, sizeof(Push), {position_texels}, texels};
}

// Quads per slice: the largest power of two within every view and binding limit, so that the
// slices' offsets are multiples of any alignment the device asks for (checked by the views).
uint64_t SliceQuads(const engine::DeviceInfo& info, uint32_t position_texels, uint32_t max_slice_quads) {
  const uint64_t texels = info.max_texel_buffer_elements;  // each view has 4 texels a quad, positions 4 or 12
  uint64_t limit = std::min({texels / (4 * position_texels), uint64_t{info.max_storage_buffer_range} / kOutQuad,
                             uint64_t{1} << 24});
  if (max_slice_quads > 0) limit = std::min<uint64_t>(limit, max_slice_quads);
  uint64_t q = 1;
  while (q * 2 <= limit) q *= 2;
  // Offsets are multiples of 16 * q bytes: at least the alignments (powers of two, by the spec).
  const uint64_t align = std::max(info.min_texel_buffer_offset_alignment, info.min_storage_buffer_offset_alignment);
  while (q * kNormalQuad < align) q *= 2;
  return q;
}
}  // namespace

SkinMethod ParseSkinMethod(std::string_view text) {
  if (text == "lbs") return SkinMethod::Linear;
  if (text == "dqs") return SkinMethod::DualQuaternion;
  throw std::invalid_argument("--skinning '" + std::string(text) + "': expected lbs or dqs");
}

const char* SkinMethodName(SkinMethod method) { return method == SkinMethod::Linear ? "lbs" : "dqs"; }

JobCheck SkinMesh::Validate() const {
  const size_t n = positions.size() / 3;
  if (positions.size() % 3 != 0) return {"positions are not xyz triples"};
  if (n == 0) return {"no vertices"};
  if (n > 0xffffffffu / 4) return {"too many vertices"};
  if (!normals.empty() && normals.size() != 3 * n) return {"normals and positions differ in count"};
  if (joints.size() != 4 * n || weights.size() != 4 * n) return {"joints/weights are not 4 per vertex"};
  if (joint_count == 0) return {"no skin joints"};
  for (size_t i = 0; i < weights.size(); ++i) {
    if (!(weights[i] >= 0.0f && weights[i] < 2.0f)) {  // the pass's fixed point (NaN fails too)
      return {"vertex " + std::to_string(i / 4) + " has weight " + std::to_string(weights[i]) + ", outside [0, 2)"};
    }
  }
  for (size_t i = 0; i < joints.size(); ++i) {
    if (joints[i] >= joint_count) {
      return {"vertex " + std::to_string(i / 4) + " names joint " + std::to_string(joints[i]) + " of " +
              std::to_string(joint_count)};
    }
  }
  return {};
}

void SkinOnCpu(SkinMethod method, const SkinMesh& mesh, std::span<const glm::mat4> m, std::span<float> out_positions,
               std::span<float> out_normals, unsigned threads) {
  if (method == SkinMethod::Linear) {
    SkinningJob job{{mesh.positions, mesh.normals, mesh.joints, mesh.weights, out_positions, out_normals}, m};
    job.Run(threads);
    return;
  }
  std::vector<DualQuat> dq(m.size());
  DualQuatsFromMatrices(m, dq);
  DualQuatSkinningJob job{{mesh.positions, mesh.normals, mesh.joints, mesh.weights, out_positions, out_normals}, dq};
  job.Run(threads);
}

SkinPass::SkinPass(engine::Context& ctx, SkinMethod method, const SkinMesh& mesh, const SkinPassOptions& options)
    : ctx_(ctx),
      method_(method),
      position_texels_(PositionTexels(ctx, options)),
      pipeline_(ctx, PipelineDesc(method, position_texels_)) {
  using namespace engine;
  if (const JobCheck c = mesh.Validate(); !c) throw std::invalid_argument("skinning: " + c.why);
  if (mesh.joint_count > kMaxJoints) {
    throw std::invalid_argument("skinning: " + std::to_string(mesh.joint_count) + " joints; the GPU pass takes at most " +
                                std::to_string(kMaxJoints));
  }
  count_ = static_cast<uint32_t>(mesh.positions.size() / 3);
  joint_count_ = mesh.joint_count;
  has_normals_ = !mesh.normals.empty();
  const uint64_t n = count_;
  const uint64_t quads = (n + 3) / 4;  // the shaders skin whole quads of vertices
  const uint64_t slice = SliceQuads(ctx.info(), position_texels_, options.max_slice_quads);
  slices_ = static_cast<uint32_t>((quads + slice - 1) / slice);
  const bool staged = options.force_staging;
  positions_ = StorageBuffer(ctx, quads * kPositionQuad, HostAccess::Write, staged);
  normals_ = StorageBuffer(ctx, has_normals_ ? quads * kNormalQuad : kTexel, HostAccess::Write, staged);
  influences_ = StorageBuffer(ctx, quads * kInfluenceQuad, HostAccess::Write, staged);
  bones_ = StorageBuffer(ctx, uint64_t{joint_count_} * 2 * kTexel, HostAccess::Write, staged);
  out_positions_ = StorageBuffer(ctx, quads * kOutQuad, HostAccess::Read, staged);
  out_normals_ = StorageBuffer(ctx, has_normals_ ? quads * kOutQuad : kTexel, HostAccess::Read, staged);
  dual_quats_.resize(joint_count_);

  // The rest data, once, packed; padding vertices get zero weights (they skin to the origin).
  for (StorageBuffer* b : {&positions_, &normals_, &influences_}) std::memset(b->host().data(), 0, b->size());
  std::memcpy(positions_.host().data(), mesh.positions.data(), n * 12);
  if (has_normals_) {
    uint32_t* packed = normals_.host_as<uint32_t>().data();
    for (size_t v = 0; v < n; ++v) {
      packed[v] = PackOctNormal({mesh.normals[3 * v], mesh.normals[3 * v + 1], mesh.normals[3 * v + 2]});
    }
  }
  // An influence: the weight in 24-bit fixed point, 2^-23 a step (within 6e-8 of the float;
  // in [0, 2): Problem, above) above the joint index (< joint_count <= 256).
  uint32_t* influences = influences_.host_as<uint32_t>().data();
  for (size_t i = 0; i < 4 * n; ++i) {
    const auto code = static_cast<uint32_t>(std::min(std::lround(double{mesh.weights[i]} * kWeightScale), 0xffffffl));
    influences[i] = code << 8 | mesh.joints[i];
  }
  std::memset(bones_.host().data(), 0, bones_.size());
  {
    Sequence upload(ctx, 1, 0);
    upload.Begin();
    for (const StorageBuffer* b : {&positions_, &normals_, &influences_}) upload.Upload(*b);
    upload.Run();
  }

  // The per-sample recording: bones in, skin (one dispatch per slice), results out.
  bone_view_ = TexelView(ctx, bones_, VK_FORMAT_R32G32B32A32_SFLOAT, kTexel);
  views_.reserve(size_t{slices_} * 3);
  seq_ = std::make_unique<Sequence>(ctx, slices_, 1);
  seq_->Begin();
  seq_->Upload(bones_);
  seq_->BeginTimer("skin");
  for (uint64_t first = 0; first < quads; first += slice) {
    const uint64_t q = std::min(slice, quads - first);
    if (position_texels_ == 1) {
      views_.emplace_back(ctx, positions_, VK_FORMAT_R32G32B32_SFLOAT, 12, first * kPositionQuad, q * kPositionQuad);
    } else {
      views_.emplace_back(ctx, positions_, VK_FORMAT_R32_SFLOAT, 4, first * kPositionQuad, q * kPositionQuad);
    }
    if (has_normals_) {
      views_.emplace_back(ctx, normals_, VK_FORMAT_R32_UINT, 4, first * kNormalQuad, q * kNormalQuad);
    } else {
      views_.emplace_back(ctx, normals_, VK_FORMAT_R32_UINT, 4);
    }
    views_.emplace_back(ctx, influences_, VK_FORMAT_R32G32B32A32_UINT, kTexel, first * kInfluenceQuad,
                        q * kInfluenceQuad);
    const size_t v = views_.size() - 3;
    const BufferRange out_n = has_normals_ ? BufferRange(out_normals_, first * kOutQuad, q * kOutQuad)
                                           : BufferRange(out_normals_);
    const Push push{static_cast<uint32_t>(4 * q), has_normals_ ? 1u : 0u};
    seq_->Dispatch(pipeline_,
                   {views_[v], views_[v + 1], views_[v + 2], bone_view_,
                    BufferRange(out_positions_, first * kOutQuad, q * kOutQuad), out_n},
                   push, GroupCount(4 * q, kGroupSize, ctx.info().max_workgroup_count_x));
  }
  seq_->EndTimer();
  seq_->Download(out_positions_);
  if (has_normals_) seq_->Download(out_normals_);
  seq_->End();
}

void SkinPass::Submit(std::span<const glm::mat4> m) {
  if (m.size() != joint_count_) {
    throw std::invalid_argument("skinning: " + std::to_string(m.size()) + " matrices for " +
                                std::to_string(joint_count_) + " joints");
  }
  for (uint32_t j = 0; j < joint_count_; ++j) {
    // Both shaders take rotation + translation: a scaled or sheared matrix would be skinned wrong.
    const glm::mat3 r(m[j]);
    const glm::mat3 e = glm::transpose(r) * r - glm::mat3(1.0f);
    float worst = 0;
    for (int c = 0; c < 3; ++c) worst = std::max(worst, glm::length(e[c]));
    const glm::vec3 t(m[j][3]);
    if (!std::isfinite(t.x) || !std::isfinite(t.y) || !std::isfinite(t.z)) {
      throw std::invalid_argument("skinning: the matrix of joint " + std::to_string(j) + " has a non-finite translation");
    }
    if (!(worst < 1e-3f) || !(glm::determinant(r) > 0.0f)) {
      throw std::invalid_argument("skinning: the matrix of joint " + std::to_string(j) +
                                  " is not a rotation + translation (scale, shear or mirror)");
    }
  }
  seq_->Wait();  // the device must be done with the bone buffer before the host rewrites it
  float* bones = bones_.host_as<float>().data();
  DualQuatsFromMatrices(m, dual_quats_);
  if (method_ == SkinMethod::Linear) {
    for (uint32_t j = 0; j < joint_count_; ++j) {  // the real parts are the rotations
      std::memcpy(bones + 8 * j, &dual_quats_[j].real, 16);
      const glm::vec4 t(glm::vec3(m[j][3]), 0.0f);
      std::memcpy(bones + 8 * j + 4, &t, 16);
    }
  } else {
    std::memcpy(bones, dual_quats_.data(), dual_quats_.size() * sizeof(DualQuat));
  }
  bones_.host_buffer().FlushHostWrites();
  seq_->Submit();
}

std::span<const float> SkinPass::positions() const {
  return {out_positions_.host_as<const float>().data(), size_t{count_} * 3};
}

std::span<const float> SkinPass::normals() const {
  if (!has_normals_) return {};
  return {out_normals_.host_as<const float>().data(), size_t{count_} * 3};
}

}  // namespace handrig
