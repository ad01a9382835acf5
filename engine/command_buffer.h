// The command buffer every recorder (Sequence, OffscreenRenderer) records into, and its submit.
#pragma once

#include <vulkan/vulkan.h>

#include "engine/context.h"

namespace handrig::engine {

// A command pool on the context's queue family with one primary command buffer, resettable for
// re-recording; destroying the pool frees the buffer. Throws VulkanError (and creates nothing).
void CreateCommandBuffer(const Context& ctx, VkCommandPool* pool, VkCommandBuffer* cmd);

// Resets `fence` and submits `cmd` on the context's queue (shared: under its mutex), signalling
// `fence`; `what` names the submit in a VulkanError.
void SubmitCommandBuffer(Context& ctx, VkCommandBuffer cmd, VkFence fence, const char* what);

}  // namespace handrig::engine
