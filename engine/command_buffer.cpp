#include "engine/command_buffer.h"

#include <mutex>

namespace handrig::engine {

void CreateCommandBuffer(const Context& ctx, VkCommandPool* pool, VkCommandBuffer* cmd) {
  VkCommandPoolCreateInfo cpi{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
  cpi.flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
  cpi.queueFamilyIndex = ctx.queue_family();
  Check(vkCreateCommandPool(ctx.device(), &cpi, nullptr, pool), "vkCreateCommandPool");
  VkCommandBufferAllocateInfo cai{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
  cai.commandPool = *pool;
  cai.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
  cai.commandBufferCount = 1;
  const VkResult r = vkAllocateCommandBuffers(ctx.device(), &cai, cmd);
  if (r != VK_SUCCESS) {
    vkDestroyCommandPool(ctx.device(), *pool, nullptr);
    *pool = VK_NULL_HANDLE;
  }
  Check(r, "vkAllocateCommandBuffers");
}

void SubmitCommandBuffer(Context& ctx, VkCommandBuffer cmd, VkFence fence, const char* what) {
  Check(vkResetFences(ctx.device(), 1, &fence), "vkResetFences");
  VkSubmitInfo si{VK_STRUCTURE_TYPE_SUBMIT_INFO};
  si.commandBufferCount = 1;
  si.pCommandBuffers = &cmd;
  std::lock_guard lock(ctx.queue_mutex());
  Check(vkQueueSubmit(ctx.queue(), 1, &si, fence), what);
}

}  // namespace handrig::engine
