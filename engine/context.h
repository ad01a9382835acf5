// Vulkan instance, physical-device choice and logical device: the root of the engine layer.
// Knows nothing about hands; compute passes get everything Vulkan from here.
#pragma once

#include <vulkan/vulkan.h>

#include <cstdint>
#include <mutex>
#include <stdexcept>
#include <string>
#include <vector>

namespace handrig::engine {

// Any Vulkan failure: the message names the call and the VkResult.
class VulkanError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Throws VulkanError naming `what` when `result` is not VK_SUCCESS.
void Check(VkResult result, const char* what);
const char* ResultName(VkResult result);

struct DeviceOptions {
  std::string device;                // "" picks the best device; else an index ("1") or a name substring
  bool validation = false;           // Khronos validation + synchronization validation (also HANDRIG_VALIDATION=1)
  std::string pipeline_cache_path;   // "" = $XDG_CACHE_HOME/handrig (or ~/.cache/handrig); "off" disables
};

// What the rest of the code needs to know about the chosen device.
struct DeviceInfo {
  uint32_t index = 0;                         // position in vkEnumeratePhysicalDevices
  std::string name;                           // VkPhysicalDeviceProperties::deviceName
  VkPhysicalDeviceType type = VK_PHYSICAL_DEVICE_TYPE_OTHER;  // discrete, integrated, cpu, ...
  uint32_t api_version = 0;                   // device's Vulkan version
  uint32_t vendor_id = 0;                     // PCI vendor
  uint32_t device_id = 0;                     // PCI device
  bool unified_memory = false;                // a DEVICE_LOCAL memory type is also HOST_VISIBLE
  uint32_t subgroup_size = 0;                 // informative only: code never assumes a size
  VkDeviceSize max_storage_buffer_range = 0;  // largest range one storage binding may cover
  VkDeviceSize min_storage_buffer_offset_alignment = 1;  // binding offsets must be multiples of this
  uint32_t max_texel_buffer_elements = 0;     // texels one texel-buffer view may cover
  VkDeviceSize min_texel_buffer_offset_alignment = 1;  // texel view offsets must be multiples of this
  VkDeviceSize non_coherent_atom_size = 1;    // flush/invalidate granularity
  VkDeviceSize max_allocation_size = 0;       // maintenance3 limit on one allocation
  uint32_t max_workgroup_count_x = 0;         // maxComputeWorkGroupCount[0]
  uint32_t max_workgroup_invocations = 0;     // maxComputeWorkGroupInvocations
  uint32_t max_shared_memory_bytes = 0;       // maxComputeSharedMemorySize
  double timestamp_period_ns = 0.0;           // ns per timestamp tick; 0 when the queue has no timestamps
  bool has_graphics = false;                  // the chosen queue also supports graphics (offscreen rendering)
};

const char* DeviceTypeName(VkPhysicalDeviceType type);

// Owns instance, device, one compute(+graphics) queue and the persistent pipeline cache.
class Context {
 public:
  explicit Context(const DeviceOptions& options = {});
  ~Context();
  Context(const Context&) = delete;
  Context& operator=(const Context&) = delete;

  // All physical devices, without creating a logical device (for `handrig devices`).
  static std::vector<DeviceInfo> ListDevices();

  VkInstance instance() const { return instance_; }
  VkPhysicalDevice physical_device() const { return physical_; }
  VkDevice device() const { return device_; }
  VkQueue queue() const { return queue_; }
  uint32_t queue_family() const { return queue_family_; }
  VkPipelineCache pipeline_cache() const { return pipeline_cache_; }
  const DeviceInfo& info() const { return info_; }
  const VkPhysicalDeviceMemoryProperties& memory_properties() const { return memory_; }

  // Memory type with all `required` flags, preferring those that also have `preferred`;
  // UINT32_MAX when none.
  uint32_t FindMemoryType(uint32_t type_bits, VkMemoryPropertyFlags required,
                          VkMemoryPropertyFlags preferred = 0) const;

  // Validation messages (errors and warnings) seen so far; tests assert there are none.
  bool validation_enabled() const { return validation_; }
  std::vector<std::string> validation_messages() const;
  void ClearValidationMessages();

  // Writes the pipeline cache to disk now (also done by the destructor).
  void SavePipelineCache();

  // Serialises queue submissions from several threads.
  std::mutex& queue_mutex() { return queue_mutex_; }

 private:
  static VKAPI_ATTR VkBool32 VKAPI_CALL DebugCallback(VkDebugUtilsMessageSeverityFlagBitsEXT severity,
                                                      VkDebugUtilsMessageTypeFlagsEXT types,
                                                      const VkDebugUtilsMessengerCallbackDataEXT* data,
                                                      void* user);
  void CreateInstance();
  void PickDevice(const std::string& selector);
  void CreateDevice();
  void LoadPipelineCache(const std::string& path_option);

  VkInstance instance_ = VK_NULL_HANDLE;
  VkDebugUtilsMessengerEXT messenger_ = VK_NULL_HANDLE;
  VkPhysicalDevice physical_ = VK_NULL_HANDLE;
  VkDevice device_ = VK_NULL_HANDLE;
  VkQueue queue_ = VK_NULL_HANDLE;
  uint32_t queue_family_ = 0;
  VkPipelineCache pipeline_cache_ = VK_NULL_HANDLE;
  std::string pipeline_cache_file_;
  std::vector<char> pipeline_cache_on_disk_;  // the file's bytes as loaded (empty: none)
  VkPhysicalDeviceMemoryProperties memory_{};
  DeviceInfo info_;
  bool validation_ = false;
  mutable std::mutex messages_mutex_;
  std::vector<std::string> messages_;
  std::mutex queue_mutex_;
};

}  // namespace handrig::engine
