// The Vulkan device a command runs on.
#pragma once

#include <memory>
#include <string>

#include "engine/context.h"

namespace handrig::app {

struct DeviceChoice {
  std::string device = "auto";  // auto (the best GPU, else lavapipe), cpu (none), an index or a name substring
  bool validation = false;      // the Khronos validation layers
};

// nullptr for "cpu" (the CPU references of every pass); otherwise a context, or a VulkanError
// whose message says there is no device and that --device cpu works without one.
std::unique_ptr<engine::Context> OpenDevice(const DeviceChoice& choice);

}  // namespace handrig::app
