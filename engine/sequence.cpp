#include "engine/sequence.h"

#include <cmath>
#include <limits>
#include <mutex>

#include "engine/command_buffer.h"

namespace handrig::engine {

namespace {
constexpr VkAccessFlags kComputeTransferAccess = VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT |
                                                 VK_ACCESS_TRANSFER_READ_BIT | VK_ACCESS_TRANSFER_WRITE_BIT;
constexpr VkPipelineStageFlags kComputeTransferStages =
    VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT;

void MemoryBarrier(VkCommandBuffer cmd, VkPipelineStageFlags src_stage, VkAccessFlags src_access,
                   VkPipelineStageFlags dst_stage, VkAccessFlags dst_access) {
  VkMemoryBarrier b{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
  b.srcAccessMask = src_access;
  b.dstAccessMask = dst_access;
  vkCmdPipelineBarrier(cmd, src_stage, dst_stage, 0, 1, &b, 0, nullptr, 0, nullptr);
}
}  // namespace

Sequence::Sequence(Context& ctx, uint32_t max_dispatches, uint32_t max_timers)
    : ctx_(ctx), max_dispatches_(max_dispatches), max_timers_(max_timers) {
  VkDevice dev = ctx.device();
  CreateCommandBuffer(ctx, &pool_, &cmd_);

  const VkDescriptorPoolSize sizes[] = {{VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, max_dispatches * 8},
                                        {VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER, max_dispatches * 8},
                                        {VK_DESCRIPTOR_TYPE_STORAGE_TEXEL_BUFFER, max_dispatches * 2}};
  VkDescriptorPoolCreateInfo dpi{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
  dpi.maxSets = max_dispatches;
  dpi.poolSizeCount = 3;
  dpi.pPoolSizes = sizes;
  Check(vkCreateDescriptorPool(dev, &dpi, nullptr, &descriptors_), "vkCreateDescriptorPool");

  if (ctx.info().timestamp_period_ns > 0 && max_timers > 0) {
    VkQueryPoolCreateInfo qpi{VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO};
    qpi.queryType = VK_QUERY_TYPE_TIMESTAMP;
    qpi.queryCount = max_timers * 2;
    Check(vkCreateQueryPool(dev, &qpi, nullptr, &queries_), "vkCreateQueryPool");
  }
  VkFenceCreateInfo fci{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
  Check(vkCreateFence(dev, &fci, nullptr, &fence_), "vkCreateFence");
}

Sequence::~Sequence() {
  VkDevice dev = ctx_.device();
  if (pending_) vkWaitForFences(dev, 1, &fence_, VK_TRUE, UINT64_MAX);
  vkDestroyFence(dev, fence_, nullptr);
  if (queries_) vkDestroyQueryPool(dev, queries_, nullptr);
  vkDestroyDescriptorPool(dev, descriptors_, nullptr);
  vkDestroyCommandPool(dev, pool_, nullptr);
}

void Sequence::Begin() {
  if (pending_) Wait();
  Check(vkResetCommandBuffer(cmd_, 0), "vkResetCommandBuffer");
  Check(vkResetDescriptorPool(ctx_.device(), descriptors_, 0), "vkResetDescriptorPool");
  VkCommandBufferBeginInfo bi{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
  Check(vkBeginCommandBuffer(cmd_, &bi), "vkBeginCommandBuffer");
  if (queries_) vkCmdResetQueryPool(cmd_, queries_, 0, max_timers_ * 2);
  dispatches_ = 0;
  queries_used_ = 0;
  timer_names_.clear();
  timings_.clear();
  to_invalidate_.clear();
  recording_ = true;
  timer_open_ = false;
}

void Sequence::Dispatch(const ComputePipeline& pipeline, std::initializer_list<BufferRange> buffers, const void* push,
                        uint32_t push_bytes, uint32_t gx, uint32_t gy, uint32_t gz) {
  const auto& info = ctx_.info();
  if (gx == 0 || gx > info.max_workgroup_count_x) {
    throw VulkanError("pipeline '" + pipeline.name() + "': workgroup count " + std::to_string(gx) +
                      " outside the device limit");
  }
  Bind(pipeline, buffers, push, push_bytes);
  vkCmdDispatch(cmd_, gx, gy, gz);
}

void Sequence::DispatchIndirect(const ComputePipeline& pipeline, std::initializer_list<BufferRange> buffers,
                                const void* push, uint32_t push_bytes, const StorageBuffer& args, VkDeviceSize offset) {
  if (offset % 4 != 0 || offset + 12 > args.size()) {
    throw VulkanError("pipeline '" + pipeline.name() + "': indirect arguments outside their buffer or misaligned");
  }
  Bind(pipeline, buffers, push, push_bytes);
  vkCmdDispatchIndirect(cmd_, args.handle(), offset);
}

void Sequence::Bind(const ComputePipeline& pipeline, std::initializer_list<BufferRange> buffers, const void* push,
                    uint32_t push_bytes) {
  if (!recording_) throw VulkanError("Sequence::Dispatch outside Begin/End");
  if (buffers.size() != pipeline.storage_buffers()) {
    throw VulkanError("pipeline '" + pipeline.name() + "' expects " + std::to_string(pipeline.storage_buffers()) +
                      " buffers, got " + std::to_string(buffers.size()));
  }
  if (push_bytes != pipeline.push_constant_bytes()) {
    throw VulkanError("pipeline '" + pipeline.name() + "' expects " + std::to_string(pipeline.push_constant_bytes()) +
                      " push-constant bytes, got " + std::to_string(push_bytes));
  }
  const auto& info = ctx_.info();
  if (dispatches_ >= max_dispatches_) throw VulkanError("Sequence: too many dispatches in one recording");
  ++dispatches_;

  VkDescriptorSet set = VK_NULL_HANDLE;
  if (pipeline.storage_buffers() > 0) {
    VkDescriptorSetLayout layout = pipeline.set_layout();
    VkDescriptorSetAllocateInfo ai{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
    ai.descriptorPool = descriptors_;
    ai.descriptorSetCount = 1;
    ai.pSetLayouts = &layout;
    Check(vkAllocateDescriptorSets(ctx_.device(), &ai, &set), "vkAllocateDescriptorSets");
    std::vector<VkDescriptorBufferInfo> infos;
    std::vector<VkWriteDescriptorSet> writes;
    std::vector<VkBufferView> views;
    infos.reserve(buffers.size());
    views.reserve(buffers.size());
    uint32_t binding = 0;
    for (const BufferRange& b : buffers) {
      VkWriteDescriptorSet w{VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
      w.dstSet = set;
      w.dstBinding = binding;
      w.descriptorCount = 1;
      w.descriptorType = pipeline.descriptor_type(binding++);
      if (w.descriptorType == VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER || w.descriptorType == VK_DESCRIPTOR_TYPE_STORAGE_TEXEL_BUFFER) {
        if (!b.view) throw VulkanError("pipeline '" + pipeline.name() + "': a texel binding without a view");
        views.push_back(b.view);
        w.pTexelBufferView = &views.back();
        writes.push_back(w);
        continue;
      }
      if (b.view) throw VulkanError("pipeline '" + pipeline.name() + "': a texel view for a buffer binding");
      if (b.offset % info.min_storage_buffer_offset_alignment != 0) {
        throw VulkanError("pipeline '" + pipeline.name() + "': binding offset not aligned to the device limit");
      }
      if (b.range != VK_WHOLE_SIZE && b.range > info.max_storage_buffer_range) {
        throw VulkanError("pipeline '" + pipeline.name() + "': binding range exceeds maxStorageBufferRange");
      }
      infos.push_back({b.buffer, b.offset, b.range});
      w.pBufferInfo = &infos.back();
      writes.push_back(w);
    }
    vkUpdateDescriptorSets(ctx_.device(), static_cast<uint32_t>(writes.size()), writes.data(), 0, nullptr);
  }
  vkCmdBindPipeline(cmd_, VK_PIPELINE_BIND_POINT_COMPUTE, pipeline.handle());
  if (set) vkCmdBindDescriptorSets(cmd_, VK_PIPELINE_BIND_POINT_COMPUTE, pipeline.layout(), 0, 1, &set, 0, nullptr);
  if (push_bytes) vkCmdPushConstants(cmd_, pipeline.layout(), VK_SHADER_STAGE_COMPUTE_BIT, 0, push_bytes, push);
}

void Sequence::Barrier() {
  // Also to the indirect-command stage: a dispatch's arguments may be an earlier command's output.
  MemoryBarrier(cmd_, kComputeTransferStages, VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_TRANSFER_WRITE_BIT,
                kComputeTransferStages | VK_PIPELINE_STAGE_DRAW_INDIRECT_BIT,
                kComputeTransferAccess | VK_ACCESS_INDIRECT_COMMAND_READ_BIT);
}

void Sequence::Fill(const StorageBuffer& buffer, uint32_t value, VkDeviceSize offset, VkDeviceSize size) {
  vkCmdFillBuffer(cmd_, buffer.handle(), offset, size, value);
}

void Sequence::Upload(const StorageBuffer& buffer, VkDeviceSize offset, VkDeviceSize size) {
  if (size == VK_WHOLE_SIZE) size = buffer.size() - offset;
  buffer.host_buffer().FlushHostWrites(offset, size);
  if (!buffer.staged()) return;  // unified memory: the submission itself makes host writes visible
  VkBufferCopy region{offset, offset, size};
  vkCmdCopyBuffer(cmd_, buffer.staging_buffer().handle(), buffer.handle(), 1, &region);
  MemoryBarrier(cmd_, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT, kComputeTransferStages,
                kComputeTransferAccess);
}

void Sequence::Download(const StorageBuffer& buffer, VkDeviceSize offset, VkDeviceSize size) {
  if (size == VK_WHOLE_SIZE) size = buffer.size() - offset;
  if (buffer.staged()) {
    MemoryBarrier(cmd_, kComputeTransferStages, VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_TRANSFER_WRITE_BIT,
                  VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_READ_BIT);
    VkBufferCopy region{offset, offset, size};
    vkCmdCopyBuffer(cmd_, buffer.handle(), buffer.staging_buffer().handle(), 1, &region);
    MemoryBarrier(cmd_, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_HOST_BIT,
                  VK_ACCESS_HOST_READ_BIT);
  } else {
    MemoryBarrier(cmd_, kComputeTransferStages, VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_TRANSFER_WRITE_BIT,
                  VK_PIPELINE_STAGE_HOST_BIT, VK_ACCESS_HOST_READ_BIT);
  }
  to_invalidate_.push_back(&buffer.host_buffer());
}

void Sequence::RecordTimestamp() {
  if (!queries_) return;
  if (queries_used_ >= max_timers_ * 2) throw VulkanError("Sequence: too many timers in one recording");
  vkCmdWriteTimestamp(cmd_, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, queries_, queries_used_++);
}

void Sequence::BeginTimer(const std::string& name) {
  if (timer_open_) EndTimer();
  timer_names_.push_back(name);
  RecordTimestamp();
  timer_open_ = true;
}

void Sequence::EndTimer() {
  if (!timer_open_) return;
  RecordTimestamp();
  timer_open_ = false;
}

void Sequence::End() {
  if (!recording_) return;
  EndTimer();
  Check(vkEndCommandBuffer(cmd_), "vkEndCommandBuffer");
  recording_ = false;
}

void Sequence::Submit() {
  if (recording_) End();
  if (pending_) Wait();
  SubmitCommandBuffer(ctx_, cmd_, fence_, "vkQueueSubmit");
  pending_ = true;
}

void Sequence::Wait(uint64_t timeout_ns) {
  if (!pending_) return;
  const VkResult r = vkWaitForFences(ctx_.device(), 1, &fence_, VK_TRUE, timeout_ns);
  if (r == VK_TIMEOUT) throw VulkanError("GPU work did not finish within the timeout");
  Check(r, "vkWaitForFences");
  pending_ = false;
  for (const Buffer* b : to_invalidate_) b->InvalidateForHostReads();
  timings_.clear();
  if (queries_ && queries_used_ >= 2) {
    ticks_.resize(queries_used_);  // reused: a re-submitted recording allocates nothing per wait
    std::vector<uint64_t>& ticks = ticks_;
    Check(vkGetQueryPoolResults(ctx_.device(), queries_, 0, queries_used_, ticks.size() * sizeof(uint64_t),
                                ticks.data(), sizeof(uint64_t), VK_QUERY_RESULT_64_BIT | VK_QUERY_RESULT_WAIT_BIT),
          "vkGetQueryPoolResults");
    const double period = ctx_.info().timestamp_period_ns;
    for (size_t i = 0; i < timer_names_.size() && 2 * i + 1 < ticks.size(); ++i) {
      const double ms = static_cast<double>(ticks[2 * i + 1] - ticks[2 * i]) * period * 1e-6;
      timings_.push_back({timer_names_[i], ms});
    }
  }
}

bool Sequence::Poll() {
  if (!pending_) return true;
  const VkResult r = vkGetFenceStatus(ctx_.device(), fence_);
  if (r == VK_NOT_READY) return false;
  Check(r, "vkGetFenceStatus");
  Wait();
  return true;
}

void Sequence::Run() {
  Submit();
  Wait();
}

double Sequence::TimerMs(const std::string& name) const {
  double total = 0;
  bool found = false;
  for (const auto& t : timings_) {
    if (t.name == name) {
      total += t.device_ms;
      found = true;
    }
  }
  return found ? total : std::numeric_limits<double>::quiet_NaN();
}

}  // namespace handrig::engine
