// The Vulkan device a subcommand runs on, chosen by --device and --validation.
#pragma once

#include <memory>

#include "tools/app/device.h"
#include "tools/handrig/commands.h"

namespace handrig::cli {

inline std::unique_ptr<engine::Context> OpenDevice(const Globals& globals) {
  return app::OpenDevice({globals.device, globals.validation});
}

}  // namespace handrig::cli
