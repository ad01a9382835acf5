#include "engine/context.h"
#include "engine/sanitizer_support.h"
#include "core/atomic_file.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>

namespace handrig::engine {

const char* ResultName(VkResult result) {
  switch (result) {
    case VK_SUCCESS: return "VK_SUCCESS";
    case VK_NOT_READY: return "VK_NOT_READY";
    case VK_TIMEOUT: return "VK_TIMEOUT";
    case VK_INCOMPLETE: return "VK_INCOMPLETE";
    case VK_ERROR_OUT_OF_HOST_MEMORY: return "VK_ERROR_OUT_OF_HOST_MEMORY";
    case VK_ERROR_OUT_OF_DEVICE_MEMORY: return "VK_ERROR_OUT_OF_DEVICE_MEMORY";
    case VK_ERROR_INITIALIZATION_FAILED: return "VK_ERROR_INITIALIZATION_FAILED";
    case VK_ERROR_DEVICE_LOST: return "VK_ERROR_DEVICE_LOST";
    case VK_ERROR_MEMORY_MAP_FAILED: return "VK_ERROR_MEMORY_MAP_FAILED";
    case VK_ERROR_LAYER_NOT_PRESENT: return "VK_ERROR_LAYER_NOT_PRESENT";
    case VK_ERROR_EXTENSION_NOT_PRESENT: return "VK_ERROR_EXTENSION_NOT_PRESENT";
    case VK_ERROR_FEATURE_NOT_PRESENT: return "VK_ERROR_FEATURE_NOT_PRESENT";
    case VK_ERROR_INCOMPATIBLE_DRIVER: return "VK_ERROR_INCOMPATIBLE_DRIVER";
    case VK_ERROR_TOO_MANY_OBJECTS: return "VK_ERROR_TOO_MANY_OBJECTS";
    case VK_ERROR_FORMAT_NOT_SUPPORTED: return "VK_ERROR_FORMAT_NOT_SUPPORTED";
    case VK_ERROR_OUT_OF_POOL_MEMORY: return "VK_ERROR_OUT_OF_POOL_MEMORY";
    default: return "VkResult(other)";
  }
}

void Check(VkResult result, const char* what) {
  if (result != VK_SUCCESS) {
    throw VulkanError(std::string(what) + " failed: " + ResultName(result) + " (" +
                      std::to_string(static_cast<int>(result)) + ")");
  }
}

const char* DeviceTypeName(VkPhysicalDeviceType type) {
  switch (type) {
    case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU: return "discrete GPU";
    case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU: return "integrated GPU";
    case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU: return "virtual GPU";
    case VK_PHYSICAL_DEVICE_TYPE_CPU: return "CPU";
    default: return "other";
  }
}

namespace {

constexpr const char* kValidationLayer = "VK_LAYER_KHRONOS_validation";
constexpr const char* kNoDeviceHint =
    "no Vulkan device is available: install a GPU driver or Mesa's lavapipe "
    "(apt install mesa-vulkan-drivers), or run with --device cpu to use the CPU implementation";

bool EnvFlag(const char* name) {
  const char* v = std::getenv(name);
  return v && *v && std::strcmp(v, "0") != 0;
}

// Higher is better: prefer real GPUs, then anything else that computes.
int TypeScore(VkPhysicalDeviceType type) {
  switch (type) {
    case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU: return 4;
    case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU: return 3;
    case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU: return 2;
    case VK_PHYSICAL_DEVICE_TYPE_CPU: return 1;
    default: return 0;
  }
}

// The queue family to use: compute+graphics if any (lets the renderer share it), else compute.
int PickQueueFamily(VkPhysicalDevice pd, bool* graphics) {
  uint32_t n = 0;
  vkGetPhysicalDeviceQueueFamilyProperties(pd, &n, nullptr);
  std::vector<VkQueueFamilyProperties> families(n);
  vkGetPhysicalDeviceQueueFamilyProperties(pd, &n, families.data());
  int compute_only = -1;
  for (uint32_t i = 0; i < n; ++i) {
    const VkQueueFlags f = families[i].queueFlags;
    if ((f & VK_QUEUE_COMPUTE_BIT) && (f & VK_QUEUE_GRAPHICS_BIT)) {
      *graphics = true;
      return static_cast<int>(i);
    }
    if ((f & VK_QUEUE_COMPUTE_BIT) && compute_only < 0) compute_only = static_cast<int>(i);
  }
  *graphics = false;
  return compute_only;
}

DeviceInfo Describe(VkPhysicalDevice pd, uint32_t index) {
  VkPhysicalDeviceSubgroupProperties subgroup{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_SUBGROUP_PROPERTIES};
  VkPhysicalDeviceMaintenance3Properties maint3{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_MAINTENANCE_3_PROPERTIES};
  subgroup.pNext = &maint3;
  VkPhysicalDeviceProperties2 props2{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2};
  props2.pNext = &subgroup;
  vkGetPhysicalDeviceProperties2(pd, &props2);
  const VkPhysicalDeviceProperties& p = props2.properties;

  DeviceInfo info;
  info.index = index;
  info.name = p.deviceName;
  info.type = p.deviceType;
  info.api_version = p.apiVersion;
  info.vendor_id = p.vendorID;
  info.device_id = p.deviceID;
  info.subgroup_size = subgroup.subgroupSize;
  info.max_storage_buffer_range = p.limits.maxStorageBufferRange;
  info.min_storage_buffer_offset_alignment = std::max<VkDeviceSize>(1, p.limits.minStorageBufferOffsetAlignment);
  info.max_texel_buffer_elements = p.limits.maxTexelBufferElements;
  info.min_texel_buffer_offset_alignment = std::max<VkDeviceSize>(1, p.limits.minTexelBufferOffsetAlignment);
  info.non_coherent_atom_size = std::max<VkDeviceSize>(1, p.limits.nonCoherentAtomSize);
  info.max_allocation_size = maint3.maxMemoryAllocationSize;
  info.max_workgroup_count_x = p.limits.maxComputeWorkGroupCount[0];
  info.max_workgroup_invocations = p.limits.maxComputeWorkGroupInvocations;
  info.max_shared_memory_bytes = p.limits.maxComputeSharedMemorySize;

  VkPhysicalDeviceMemoryProperties mem;
  vkGetPhysicalDeviceMemoryProperties(pd, &mem);
  bool device_local_host_visible = false;
  for (uint32_t i = 0; i < mem.memoryTypeCount; ++i) {
    const auto f = mem.memoryTypes[i].propertyFlags;
    if ((f & VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT) && (f & VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT)) {
      device_local_host_visible = true;
    }
  }
  // A discrete GPU may expose a small host-visible BAR window: that is not unified memory.
  info.unified_memory = device_local_host_visible && (p.deviceType == VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU ||
                                                      p.deviceType == VK_PHYSICAL_DEVICE_TYPE_CPU);

  bool graphics = false;
  const int family = PickQueueFamily(pd, &graphics);
  info.has_graphics = graphics;
  if (family >= 0) {
    uint32_t n = 0;
    vkGetPhysicalDeviceQueueFamilyProperties(pd, &n, nullptr);
    std::vector<VkQueueFamilyProperties> families(n);
    vkGetPhysicalDeviceQueueFamilyProperties(pd, &n, families.data());
    if (families[family].timestampValidBits > 0) info.timestamp_period_ns = p.limits.timestampPeriod;
  }
  return info;
}

bool HasLayer(const char* name) {
  uint32_t n = 0;
  vkEnumerateInstanceLayerProperties(&n, nullptr);
  std::vector<VkLayerProperties> layers(n);
  vkEnumerateInstanceLayerProperties(&n, layers.data());
  return std::any_of(layers.begin(), layers.end(),
                     [&](const VkLayerProperties& l) { return std::strcmp(l.layerName, name) == 0; });
}

bool HasInstanceExtension(const char* name) {
  uint32_t n = 0;
  vkEnumerateInstanceExtensionProperties(nullptr, &n, nullptr);
  std::vector<VkExtensionProperties> exts(n);
  vkEnumerateInstanceExtensionProperties(nullptr, &n, exts.data());
  return std::any_of(exts.begin(), exts.end(),
                     [&](const VkExtensionProperties& e) { return std::strcmp(e.extensionName, name) == 0; });
}

std::vector<VkPhysicalDevice> EnumerateDevices(VkInstance instance) {
  uint32_t n = 0;
  Check(vkEnumeratePhysicalDevices(instance, &n, nullptr), "vkEnumeratePhysicalDevices");
  std::vector<VkPhysicalDevice> devices(n);
  if (n) Check(vkEnumeratePhysicalDevices(instance, &n, devices.data()), "vkEnumeratePhysicalDevices");
  PinVulkanLibrariesForLeakChecking();  // drivers are loaded now
  return devices;
}

VkInstance CreateBareInstance(const std::vector<const char*>& layers, const std::vector<const char*>& extensions,
                              const void* next, bool portability) {
  VkApplicationInfo app{VK_STRUCTURE_TYPE_APPLICATION_INFO};
  app.pApplicationName = "handrig";
  app.applicationVersion = VK_MAKE_VERSION(0, 1, 0);
  app.pEngineName = "handrig";
  app.apiVersion = VK_API_VERSION_1_1;
  VkInstanceCreateInfo ci{VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO};
  ci.pNext = next;
  ci.pApplicationInfo = &app;
  ci.enabledLayerCount = static_cast<uint32_t>(layers.size());
  ci.ppEnabledLayerNames = layers.data();
  ci.enabledExtensionCount = static_cast<uint32_t>(extensions.size());
  ci.ppEnabledExtensionNames = extensions.data();
  if (portability) ci.flags |= VK_INSTANCE_CREATE_ENUMERATE_PORTABILITY_BIT_KHR;
  VkInstance instance = VK_NULL_HANDLE;
  const VkResult r = vkCreateInstance(&ci, nullptr, &instance);
  if (r == VK_ERROR_INCOMPATIBLE_DRIVER || r == VK_ERROR_INITIALIZATION_FAILED) {
    throw VulkanError(std::string("vkCreateInstance failed (") + ResultName(r) + "): " + kNoDeviceHint);
  }
  Check(r, "vkCreateInstance");
  return instance;
}

std::string DefaultCacheDir() {
  if (const char* xdg = std::getenv("XDG_CACHE_HOME"); xdg && *xdg) return std::string(xdg) + "/handrig";
  if (const char* home = std::getenv("HOME"); home && *home) return std::string(home) + "/.cache/handrig";
  return {};
}

}  // namespace

std::vector<DeviceInfo> Context::ListDevices() {
  const bool portability = HasInstanceExtension(VK_KHR_PORTABILITY_ENUMERATION_EXTENSION_NAME);
  std::vector<const char*> exts;
  if (portability) exts.push_back(VK_KHR_PORTABILITY_ENUMERATION_EXTENSION_NAME);
  VkInstance instance = CreateBareInstance({}, exts, nullptr, portability);
  std::vector<DeviceInfo> out;
  try {
    const auto devices = EnumerateDevices(instance);
    for (uint32_t i = 0; i < devices.size(); ++i) out.push_back(Describe(devices[i], i));
  } catch (...) {
    vkDestroyInstance(instance, nullptr);
    throw;
  }
  vkDestroyInstance(instance, nullptr);
  return out;
}

Context::Context(const DeviceOptions& options) {
  validation_ = options.validation || EnvFlag("HANDRIG_VALIDATION");
  try {
    CreateInstance();
    std::string selector = options.device;
    if (selector.empty()) {
      if (const char* env = std::getenv("HANDRIG_DEVICE")) selector = env;
    }
    PickDevice(selector);
    CreateDevice();
    std::string cache = options.pipeline_cache_path;
    if (cache.empty()) {
      if (const char* env = std::getenv("HANDRIG_PIPELINE_CACHE")) cache = env;
    }
    LoadPipelineCache(cache);
  } catch (...) {
    if (device_) vkDestroyDevice(device_, nullptr);
    if (messenger_) {
      auto destroy = reinterpret_cast<PFN_vkDestroyDebugUtilsMessengerEXT>(
          vkGetInstanceProcAddr(instance_, "vkDestroyDebugUtilsMessengerEXT"));
      if (destroy) destroy(instance_, messenger_, nullptr);
    }
    if (instance_) vkDestroyInstance(instance_, nullptr);
    throw;
  }
}

Context::~Context() {
  if (device_) {
    vkDeviceWaitIdle(device_);
    try {
      SavePipelineCache();
    } catch (const std::exception& e) {
      spdlog::warn("pipeline cache not saved: {}", e.what());
    }
    vkDestroyPipelineCache(device_, pipeline_cache_, nullptr);
    vkDestroyDevice(device_, nullptr);
  }
  if (messenger_) {
    auto destroy = reinterpret_cast<PFN_vkDestroyDebugUtilsMessengerEXT>(
        vkGetInstanceProcAddr(instance_, "vkDestroyDebugUtilsMessengerEXT"));
    if (destroy) destroy(instance_, messenger_, nullptr);
  }
  if (instance_) vkDestroyInstance(instance_, nullptr);
}

VKAPI_ATTR VkBool32 VKAPI_CALL Context::DebugCallback(VkDebugUtilsMessageSeverityFlagBitsEXT severity,
                                                      VkDebugUtilsMessageTypeFlagsEXT types,
                                                      const VkDebugUtilsMessengerCallbackDataEXT* data,
                                                      void* user) {
  auto* self = static_cast<Context*>(user);
  const std::string msg = data && data->pMessage ? data->pMessage : "(no message)";
  if (severity & VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT) {
    spdlog::error("vulkan validation: {}", msg);
  } else {
    spdlog::warn("vulkan validation: {}", msg);
  }
  std::lock_guard lock(self->messages_mutex_);
  self->messages_.push_back(msg);
  return VK_FALSE;
}

void Context::CreateInstance() {
  std::vector<const char*> layers;
  std::vector<const char*> exts;
  const bool portability = HasInstanceExtension(VK_KHR_PORTABILITY_ENUMERATION_EXTENSION_NAME);
  if (portability) exts.push_back(VK_KHR_PORTABILITY_ENUMERATION_EXTENSION_NAME);

  VkValidationFeatureEnableEXT enables[] = {VK_VALIDATION_FEATURE_ENABLE_SYNCHRONIZATION_VALIDATION_EXT};
  VkValidationFeaturesEXT features{VK_STRUCTURE_TYPE_VALIDATION_FEATURES_EXT};
  features.enabledValidationFeatureCount = 1;
  features.pEnabledValidationFeatures = enables;

  VkDebugUtilsMessengerCreateInfoEXT messenger_ci{VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT};
  messenger_ci.messageSeverity =
      VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
  messenger_ci.messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
                             VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT;
  messenger_ci.pfnUserCallback = &Context::DebugCallback;
  messenger_ci.pUserData = this;

  const void* next = nullptr;
  if (validation_) {
    if (!HasLayer(kValidationLayer)) {
      throw VulkanError(
          "validation was requested but VK_LAYER_KHRONOS_validation is not installed "
          "(apt install vulkan-validationlayers)");
    }
    layers.push_back(kValidationLayer);
    exts.push_back(VK_EXT_DEBUG_UTILS_EXTENSION_NAME);
    // Messages during instance creation go to the same callback.
    messenger_ci.pNext = &features;
    next = &messenger_ci;
  }
  instance_ = CreateBareInstance(layers, exts, next, portability);
  if (validation_) {
    messenger_ci.pNext = nullptr;
    auto create = reinterpret_cast<PFN_vkCreateDebugUtilsMessengerEXT>(
        vkGetInstanceProcAddr(instance_, "vkCreateDebugUtilsMessengerEXT"));
    if (!create) throw VulkanError("vkCreateDebugUtilsMessengerEXT is not available");
    Check(create(instance_, &messenger_ci, nullptr, &messenger_), "vkCreateDebugUtilsMessengerEXT");
  }
}

void Context::PickDevice(const std::string& selector) {
  const auto devices = EnumerateDevices(instance_);
  if (devices.empty()) throw VulkanError(kNoDeviceHint);

  std::vector<DeviceInfo> infos;
  for (uint32_t i = 0; i < devices.size(); ++i) infos.push_back(Describe(devices[i], i));

  auto usable = [&](const DeviceInfo& info) {
    bool graphics = false;
    return PickQueueFamily(devices[info.index], &graphics) >= 0 && info.api_version >= VK_API_VERSION_1_1;
  };

  int chosen = -1;
  if (!selector.empty() && selector != "auto" && selector != "gpu") {
    const bool numeric = std::all_of(selector.begin(), selector.end(), [](unsigned char c) { return std::isdigit(c); });
    if (numeric) {
      const unsigned long idx = std::stoul(selector);
      if (idx < infos.size()) chosen = static_cast<int>(idx);
    } else {
      std::string want = selector;
      std::transform(want.begin(), want.end(), want.begin(), [](unsigned char c) { return std::tolower(c); });
      for (const auto& info : infos) {
        std::string name = info.name;
        std::transform(name.begin(), name.end(), name.begin(), [](unsigned char c) { return std::tolower(c); });
        if (name.find(want) != std::string::npos) {
          chosen = static_cast<int>(info.index);
          break;
        }
      }
    }
    if (chosen < 0) {
      std::string list;
      for (const auto& info : infos) list += "\n  " + std::to_string(info.index) + ": " + info.name;
      throw VulkanError("no Vulkan device matches '" + selector + "'; available devices:" + list);
    }
    if (!usable(infos[chosen])) throw VulkanError("device '" + infos[chosen].name + "' has no compute queue or is older than Vulkan 1.1");
  } else {
    int best_score = -1;
    for (const auto& info : infos) {
      if (!usable(info)) continue;
      const int score = TypeScore(info.type);
      if (score > best_score) {
        best_score = score;
        chosen = static_cast<int>(info.index);
      }
    }
    if (chosen < 0) throw VulkanError(std::string("no Vulkan device with a compute queue: ") + kNoDeviceHint);
  }
  physical_ = devices[chosen];
  info_ = infos[chosen];
  vkGetPhysicalDeviceMemoryProperties(physical_, &memory_);
  bool graphics = false;
  queue_family_ = static_cast<uint32_t>(PickQueueFamily(physical_, &graphics));
  spdlog::info("vulkan device: {} ({}, Vulkan {}.{}.{}, {} memory){}", info_.name, DeviceTypeName(info_.type),
               VK_API_VERSION_MAJOR(info_.api_version), VK_API_VERSION_MINOR(info_.api_version),
               VK_API_VERSION_PATCH(info_.api_version), info_.unified_memory ? "unified" : "dedicated",
               validation_ ? ", validation on" : "");
}

void Context::CreateDevice() {
  const float priority = 1.0f;
  VkDeviceQueueCreateInfo qci{VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO};
  qci.queueFamilyIndex = queue_family_;
  qci.queueCount = 1;
  qci.pQueuePriorities = &priority;

  VkPhysicalDeviceFeatures supported{};
  vkGetPhysicalDeviceFeatures(physical_, &supported);
  VkPhysicalDeviceFeatures enabled{};
  // Optional features used by some passes when present (checked again before use).
  enabled.shaderInt64 = supported.shaderInt64;
  enabled.fragmentStoresAndAtomics = supported.fragmentStoresAndAtomics;

  VkDeviceCreateInfo dci{VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO};
  dci.queueCreateInfoCount = 1;
  dci.pQueueCreateInfos = &qci;
  dci.pEnabledFeatures = &enabled;
  Check(vkCreateDevice(physical_, &dci, nullptr, &device_), "vkCreateDevice");
  vkGetDeviceQueue(device_, queue_family_, 0, &queue_);
}

void Context::LoadPipelineCache(const std::string& path_option) {
  std::vector<char> data;
  if (path_option != "off") {
    std::string dir = path_option.empty() ? DefaultCacheDir() : std::string();
    if (!path_option.empty()) {
      pipeline_cache_file_ = path_option;
    } else if (!dir.empty()) {
      char name[96];
      std::snprintf(name, sizeof(name), "/pipeline-cache-%04x-%04x.bin", info_.vendor_id, info_.device_id);
      pipeline_cache_file_ = dir + name;
    }
    if (!pipeline_cache_file_.empty()) {
      std::ifstream in(pipeline_cache_file_, std::ios::binary);
      if (in) data.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    }
    pipeline_cache_on_disk_ = data;
  }
  // Only hand the driver a cache written by this very device and driver build.
  if (data.size() >= sizeof(VkPipelineCacheHeaderVersionOne)) {
    VkPipelineCacheHeaderVersionOne header;
    std::memcpy(&header, data.data(), sizeof(header));
    VkPhysicalDeviceProperties props;
    vkGetPhysicalDeviceProperties(physical_, &props);
    if (header.headerVersion != VK_PIPELINE_CACHE_HEADER_VERSION_ONE || header.vendorID != props.vendorID ||
        header.deviceID != props.deviceID ||
        std::memcmp(header.pipelineCacheUUID, props.pipelineCacheUUID, VK_UUID_SIZE) != 0) {
      data.clear();
    }
  } else {
    data.clear();
  }
  VkPipelineCacheCreateInfo ci{VK_STRUCTURE_TYPE_PIPELINE_CACHE_CREATE_INFO};
  ci.initialDataSize = data.size();
  ci.pInitialData = data.empty() ? nullptr : data.data();
  Check(vkCreatePipelineCache(device_, &ci, nullptr, &pipeline_cache_), "vkCreatePipelineCache");
  spdlog::debug("pipeline cache: {} ({} bytes loaded)", pipeline_cache_file_.empty() ? "off" : pipeline_cache_file_,
                data.size());
}

void Context::SavePipelineCache() {
  if (pipeline_cache_file_.empty() || !pipeline_cache_) return;
  size_t size = 0;
  Check(vkGetPipelineCacheData(device_, pipeline_cache_, &size, nullptr), "vkGetPipelineCacheData");
  std::vector<char> data(size);
  Check(vkGetPipelineCacheData(device_, pipeline_cache_, &size, data.data()), "vkGetPipelineCacheData");
  data.resize(size);
  // Nothing new (every pipeline came from the cache, or the driver keeps none, as lavapipe):
  // rewriting the same bytes would cost two fsyncs per run.
  if (data == pipeline_cache_on_disk_) return;
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(fs::path(pipeline_cache_file_).parent_path(), ec);
  // Atomically, so a concurrent or interrupted run never sees half a cache. The cache only saves
  // time: a failure is logged, not raised.
  try {
    util::WriteFileAtomically(pipeline_cache_file_, std::span(reinterpret_cast<const uint8_t*>(data.data()), size));
  } catch (const util::AtomicWriteError& e) {
    spdlog::debug("pipeline cache not saved: {}", e.what());
  }
}

uint32_t Context::FindMemoryType(uint32_t type_bits, VkMemoryPropertyFlags required,
                                 VkMemoryPropertyFlags preferred) const {
  uint32_t fallback = UINT32_MAX;
  for (uint32_t i = 0; i < memory_.memoryTypeCount; ++i) {
    if (!(type_bits & (1u << i))) continue;
    const auto flags = memory_.memoryTypes[i].propertyFlags;
    if ((flags & required) != required) continue;
    if ((flags & preferred) == preferred) return i;
    if (fallback == UINT32_MAX) fallback = i;
  }
  return fallback;
}

std::vector<std::string> Context::validation_messages() const {
  std::lock_guard lock(messages_mutex_);
  return messages_;
}

void Context::ClearValidationMessages() {
  std::lock_guard lock(messages_mutex_);
  messages_.clear();
}

}  // namespace handrig::engine
