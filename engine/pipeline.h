// Compute pipelines built from embedded SPIR-V, through the context's persistent pipeline cache.
#pragma once

#include <vulkan/vulkan.h>

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "engine/context.h"

namespace handrig::engine {

struct ComputePipelineDesc {
  std::string name;                     // for logs and timers
  std::span<const uint32_t> spirv;      // SPIR-V words (handrig::shaders::<name>())
  uint32_t storage_buffers = 0;         // bindings 0..n-1 in set 0, storage buffers unless in texel_mask
  uint32_t push_constant_bytes = 0;     // size of the push-constant block (multiple of 4, <= 128)
  std::vector<uint32_t> specialization; // values for constant_id 0..n-1 (e.g. workgroup size)
  uint32_t texel_mask = 0;              // bit i: binding i is a uniform texel buffer (BufferRange of a TexelView)
  uint32_t storage_texel_mask = 0;      // bit i: binding i is a storage texel buffer (imageBuffer: a TexelView made for storage)
};

class ComputePipeline {
 public:
  ComputePipeline(Context& ctx, const ComputePipelineDesc& desc);
  ~ComputePipeline();
  ComputePipeline(const ComputePipeline&) = delete;
  ComputePipeline& operator=(const ComputePipeline&) = delete;

  VkPipeline handle() const { return pipeline_; }
  VkPipelineLayout layout() const { return layout_; }
  VkDescriptorSetLayout set_layout() const { return set_layout_; }
  uint32_t storage_buffers() const { return storage_buffers_; }
  bool is_texel(uint32_t binding) const { return binding < 32 && ((texel_mask_ | storage_texel_mask_) >> binding & 1u) != 0; }
  VkDescriptorType descriptor_type(uint32_t binding) const {
    if (binding < 32 && (storage_texel_mask_ >> binding & 1u) != 0) return VK_DESCRIPTOR_TYPE_STORAGE_TEXEL_BUFFER;
    return is_texel(binding) ? VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER : VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
  }
  uint32_t push_constant_bytes() const { return push_bytes_; }
  const std::string& name() const { return name_; }

 private:
  Context& ctx_;
  std::string name_;
  uint32_t storage_buffers_ = 0;
  uint32_t texel_mask_ = 0;
  uint32_t storage_texel_mask_ = 0;
  uint32_t push_bytes_ = 0;
  VkDescriptorSetLayout set_layout_ = VK_NULL_HANDLE;
  VkPipelineLayout layout_ = VK_NULL_HANDLE;
  VkPipeline pipeline_ = VK_NULL_HANDLE;
};

// Workgroups needed for `items` at `per_group` items each, clamped to [1, max_groups].
uint32_t GroupCount(uint64_t items, uint64_t per_group, uint32_t max_groups);

}  // namespace handrig::engine
