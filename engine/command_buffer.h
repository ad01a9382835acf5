// The command buffer every recorder (Sequence, OffscreenRenderer) submits from.
#pragma once

#include <vulkan/vulkan.h>

#include "engine/context.h"

namespace handrig::engine {

// A command pool on the context's queue family with one primary command buffer, resettable for
// re-recording; destroying the pool frees the buffer. Throws VulkanError (and creates nothing).
void CreateCommandBuffer(const Context& ctx, VkCommandPool* pool, VkCommandBuffer* cmd);

}  // namespace handrig::engine
