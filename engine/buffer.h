// Buffers: one VkBuffer with its own memory, and StorageBuffer, device storage the host can fill
// and read (device-local + staging on a discrete GPU, one mapped buffer on unified memory).
#pragma once

#include <vulkan/vulkan.h>

#include <cstddef>
#include <span>

#include "engine/context.h"

namespace handrig::engine {

enum class MemoryKind {
  Device,        // device-local; host-mapped too where the device has unified memory
  HostUpload,    // host-visible, written by the host, read by the device (staging in)
  HostReadback,  // host-visible and preferably cached, written by the device (staging out)
};

class Buffer {
 public:
  Buffer() = default;
  Buffer(Context& ctx, VkDeviceSize size, VkBufferUsageFlags usage, MemoryKind kind);
  ~Buffer();
  Buffer(Buffer&& other) noexcept;
  Buffer& operator=(Buffer&& other) noexcept;
  Buffer(const Buffer&) = delete;
  Buffer& operator=(const Buffer&) = delete;

  VkBuffer handle() const { return buffer_; }
  VkDeviceSize size() const { return size_; }
  // Host pointer for the whole buffer, nullptr when not host-visible.
  std::byte* mapped() const { return mapped_; }
  bool host_coherent() const { return coherent_; }
  // Make host writes visible to the device / device writes visible to the host on
  // non-coherent memory (no-ops on coherent memory). Ranges are widened to the atom size.
  void FlushHostWrites(VkDeviceSize offset = 0, VkDeviceSize size = VK_WHOLE_SIZE) const;
  void InvalidateForHostReads(VkDeviceSize offset = 0, VkDeviceSize size = VK_WHOLE_SIZE) const;

 private:
  void Release();
  Context* ctx_ = nullptr;
  VkBuffer buffer_ = VK_NULL_HANDLE;
  VkDeviceMemory memory_ = VK_NULL_HANDLE;
  VkDeviceSize size_ = 0;
  std::byte* mapped_ = nullptr;
  bool coherent_ = true;
};

enum class HostAccess { None, Write, Read, ReadWrite };

// Storage buffer for shaders with an optional host view (also viewable as a uniform texel buffer: TexelView). Write through host(), then
// Sequence::Upload; after Sequence::Download and the wait, read through host().
class StorageBuffer {
 public:
  StorageBuffer() = default;
  // force_staging: a staging buffer even where the device memory is host-visible (tests the
  // discrete-GPU path on unified memory). storage_texels: also usable through storage texel
  // views (TexelView with storage; then every view's format must support storage texels).
  StorageBuffer(Context& ctx, VkDeviceSize size, HostAccess access, bool force_staging = false, bool storage_texels = false);

  VkBuffer handle() const { return device_.handle(); }
  VkDeviceSize size() const { return size_; }
  bool staged() const { return staging_.handle() != VK_NULL_HANDLE; }
  HostAccess access() const { return access_; }
  bool storage_texels() const { return storage_texels_; }
  // The host's copy (the staging buffer, or the device buffer itself on unified memory).
  std::span<std::byte> host() const;
  template <class T>
  std::span<T> host_as() const {
    auto h = host();
    return {reinterpret_cast<T*>(h.data()), h.size() / sizeof(T)};
  }
  const Buffer& device_buffer() const { return device_; }
  const Buffer& staging_buffer() const { return staging_; }
  // The buffer that holds host data (staging when staged, else the device buffer).
  const Buffer& host_buffer() const { return staged() ? staging_ : device_; }

 private:
  Buffer device_;
  Buffer staging_;
  VkDeviceSize size_ = 0;
  HostAccess access_ = HostAccess::None;
  bool storage_texels_ = false;
};

// A formatted view of (a range of) a StorageBuffer, bound as a uniform texel buffer
// (texelFetch on a samplerBuffer) or a storage texel buffer (imageLoad/imageStore on an
// imageBuffer): lavapipe fetches a texel's channels as one vector per lane where a storage or
// uniform load gathers them scalar by scalar. Throws VulkanError when the device cannot use
// `format` for that kind of texel buffer, when the offset is not a multiple of
// minTexelBufferOffsetAlignment or the view exceeds maxTexelBufferElements.
class TexelView {
 public:
  TexelView() = default;
  // storage: for a storage texel buffer binding (imageBuffer, read and written by the shader).
  TexelView(Context& ctx, const StorageBuffer& buffer, VkFormat format, uint32_t texel_bytes, VkDeviceSize offset = 0,
            VkDeviceSize range = VK_WHOLE_SIZE, bool storage = false);
  ~TexelView();
  TexelView(TexelView&& other) noexcept;
  TexelView& operator=(TexelView&& other) noexcept;
  TexelView(const TexelView&) = delete;
  TexelView& operator=(const TexelView&) = delete;

  VkBufferView handle() const { return view_; }

 private:
  Context* ctx_ = nullptr;
  VkBufferView view_ = VK_NULL_HANDLE;
};

}  // namespace handrig::engine
