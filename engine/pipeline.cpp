#include "engine/pipeline.h"

#include <algorithm>

namespace handrig::engine {

ComputePipeline::ComputePipeline(Context& ctx, const ComputePipelineDesc& desc)
    : ctx_(ctx), name_(desc.name), storage_buffers_(desc.storage_buffers),
      texel_mask_(desc.texel_mask),
      storage_texel_mask_(desc.storage_texel_mask),
      push_bytes_(desc.push_constant_bytes) {
  if (desc.spirv.empty()) throw VulkanError("pipeline '" + name_ + "': empty SPIR-V");
  if (push_bytes_ % 4 != 0 || push_bytes_ > 128) {
    throw VulkanError("pipeline '" + name_ + "': push constants must be a multiple of 4 and at most 128 bytes");
  }
  if (storage_buffers_ < 32 && ((texel_mask_ | storage_texel_mask_) >> storage_buffers_) != 0) {
    throw VulkanError("pipeline '" + name_ + "': texel_mask or storage_texel_mask names a binding past storage_buffers");
  }
  if ((texel_mask_ & storage_texel_mask_) != 0) {
    throw VulkanError("pipeline '" + name_ + "': a binding in both texel_mask and storage_texel_mask");
  }
  VkDevice dev = ctx.device();
  std::vector<VkDescriptorSetLayoutBinding> bindings(storage_buffers_);
  for (uint32_t i = 0; i < storage_buffers_; ++i) {
    bindings[i].binding = i;
    bindings[i].descriptorType = descriptor_type(i);
    bindings[i].descriptorCount = 1;
    bindings[i].stageFlags = VK_SHADER_STAGE_COMPUTE_BIT;
  }
  VkDescriptorSetLayoutCreateInfo dsl{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
  dsl.bindingCount = storage_buffers_;
  dsl.pBindings = bindings.data();
  Check(vkCreateDescriptorSetLayout(dev, &dsl, nullptr, &set_layout_), "vkCreateDescriptorSetLayout");

  VkPushConstantRange range{VK_SHADER_STAGE_COMPUTE_BIT, 0, push_bytes_};
  VkPipelineLayoutCreateInfo pli{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
  pli.setLayoutCount = 1;
  pli.pSetLayouts = &set_layout_;
  pli.pushConstantRangeCount = push_bytes_ ? 1 : 0;
  pli.pPushConstantRanges = push_bytes_ ? &range : nullptr;
  Check(vkCreatePipelineLayout(dev, &pli, nullptr, &layout_), "vkCreatePipelineLayout");

  VkShaderModuleCreateInfo smi{VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO};
  smi.codeSize = desc.spirv.size_bytes();
  smi.pCode = desc.spirv.data();
  VkShaderModule module = VK_NULL_HANDLE;
  Check(vkCreateShaderModule(dev, &smi, nullptr, &module), "vkCreateShaderModule");

  std::vector<VkSpecializationMapEntry> entries(desc.specialization.size());
  for (uint32_t i = 0; i < entries.size(); ++i) entries[i] = {i, i * 4u, 4u};
  VkSpecializationInfo spec{static_cast<uint32_t>(entries.size()), entries.data(),
                            desc.specialization.size() * 4, desc.specialization.data()};

  VkComputePipelineCreateInfo cpi{VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO};
  cpi.stage.sType = VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO;
  cpi.stage.stage = VK_SHADER_STAGE_COMPUTE_BIT;
  cpi.stage.module = module;
  cpi.stage.pName = "main";
  cpi.stage.pSpecializationInfo = entries.empty() ? nullptr : &spec;
  cpi.layout = layout_;
  const VkResult r = vkCreateComputePipelines(dev, ctx.pipeline_cache(), 1, &cpi, nullptr, &pipeline_);
  vkDestroyShaderModule(dev, module, nullptr);
  if (r != VK_SUCCESS) {
    vkDestroyPipelineLayout(dev, layout_, nullptr);
    vkDestroyDescriptorSetLayout(dev, set_layout_, nullptr);
    Check(r, ("vkCreateComputePipelines(" + name_ + ")").c_str());
  }
}

ComputePipeline::~ComputePipeline() {
  VkDevice dev = ctx_.device();
  vkDestroyPipeline(dev, pipeline_, nullptr);
  vkDestroyPipelineLayout(dev, layout_, nullptr);
  vkDestroyDescriptorSetLayout(dev, set_layout_, nullptr);
}

uint32_t GroupCount(uint64_t items, uint64_t per_group, uint32_t max_groups) {
  const uint64_t groups = per_group ? (items + per_group - 1) / per_group : 1;
  return static_cast<uint32_t>(std::clamp<uint64_t>(groups, 1, std::max<uint32_t>(1, max_groups)));
}

}  // namespace handrig::engine
