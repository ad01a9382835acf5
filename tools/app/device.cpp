#include "tools/app/device.h"

namespace handrig::app {

std::unique_ptr<engine::Context> OpenDevice(const DeviceChoice& globals) {
  if (globals.device == "cpu") return nullptr;
  engine::DeviceOptions options;
  options.device = globals.device == "auto" ? std::string() : globals.device;
  options.validation = globals.validation;
  try {
    return std::make_unique<engine::Context>(options);
  } catch (const engine::VulkanError& e) {
    throw engine::VulkanError(std::string(e.what()) +
                              (globals.device == "auto" ? " (or run with --device cpu)" : ""));
  }
}

}  // namespace handrig::app
