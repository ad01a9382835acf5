#include "engine/buffer.h"

#include <algorithm>
#include <utility>

namespace handrig::engine {

Buffer::Buffer(Context& ctx, VkDeviceSize size, VkBufferUsageFlags usage, MemoryKind kind) : ctx_(&ctx), size_(size) {
  if (size == 0) throw VulkanError("cannot create an empty Vulkan buffer");
  if (ctx.info().max_allocation_size && size > ctx.info().max_allocation_size) {
    throw VulkanError("buffer of " + std::to_string(size) + " bytes exceeds the device's largest allocation (" +
                      std::to_string(ctx.info().max_allocation_size) + " bytes)");
  }
  VkBufferCreateInfo bci{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
  bci.size = size;
  bci.usage = usage;
  bci.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
  Check(vkCreateBuffer(ctx.device(), &bci, nullptr, &buffer_), "vkCreateBuffer");

  VkMemoryRequirements req;
  vkGetBufferMemoryRequirements(ctx.device(), buffer_, &req);
  uint32_t type = UINT32_MAX;
  const VkMemoryPropertyFlags host = VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT;
  switch (kind) {
    case MemoryKind::Device:
      if (ctx.info().unified_memory) {
        type = ctx.FindMemoryType(req.memoryTypeBits, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT | host,
                                  VK_MEMORY_PROPERTY_HOST_COHERENT_BIT | VK_MEMORY_PROPERTY_HOST_CACHED_BIT);
      }
      if (type == UINT32_MAX) type = ctx.FindMemoryType(req.memoryTypeBits, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT);
      if (type == UINT32_MAX) type = ctx.FindMemoryType(req.memoryTypeBits, 0);
      break;
    case MemoryKind::HostUpload:
      type = ctx.FindMemoryType(req.memoryTypeBits, host | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT);
      if (type == UINT32_MAX) type = ctx.FindMemoryType(req.memoryTypeBits, host);
      break;
    case MemoryKind::HostReadback:
      type = ctx.FindMemoryType(req.memoryTypeBits, host, VK_MEMORY_PROPERTY_HOST_CACHED_BIT);
      break;
  }
  if (type == UINT32_MAX) {
    Release();
    throw VulkanError("no suitable Vulkan memory type for a buffer");
  }
  VkMemoryAllocateInfo mai{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
  mai.allocationSize = req.size;
  mai.memoryTypeIndex = type;
  const VkResult r = vkAllocateMemory(ctx.device(), &mai, nullptr, &memory_);
  if (r != VK_SUCCESS) {
    Release();
    Check(r, "vkAllocateMemory");
  }
  Check(vkBindBufferMemory(ctx.device(), buffer_, memory_, 0), "vkBindBufferMemory");
  const auto flags = ctx.memory_properties().memoryTypes[type].propertyFlags;
  coherent_ = (flags & VK_MEMORY_PROPERTY_HOST_COHERENT_BIT) != 0;
  if (flags & host) {
    void* p = nullptr;
    Check(vkMapMemory(ctx.device(), memory_, 0, VK_WHOLE_SIZE, 0, &p), "vkMapMemory");
    mapped_ = static_cast<std::byte*>(p);
  }
}

Buffer::~Buffer() { Release(); }

Buffer::Buffer(Buffer&& o) noexcept { *this = std::move(o); }

Buffer& Buffer::operator=(Buffer&& o) noexcept {
  if (this != &o) {
    Release();
    ctx_ = std::exchange(o.ctx_, nullptr);
    buffer_ = std::exchange(o.buffer_, VK_NULL_HANDLE);
    memory_ = std::exchange(o.memory_, VK_NULL_HANDLE);
    size_ = std::exchange(o.size_, 0);
    mapped_ = std::exchange(o.mapped_, nullptr);
    coherent_ = o.coherent_;
  }
  return *this;
}

void Buffer::Release() {
  if (!ctx_) return;
  if (memory_ && mapped_) vkUnmapMemory(ctx_->device(), memory_);
  if (buffer_) vkDestroyBuffer(ctx_->device(), buffer_, nullptr);
  if (memory_) vkFreeMemory(ctx_->device(), memory_, nullptr);
  buffer_ = VK_NULL_HANDLE;
  memory_ = VK_NULL_HANDLE;
  mapped_ = nullptr;
}

namespace {
VkMappedMemoryRange AtomRange(const Context& ctx, VkDeviceMemory memory, VkDeviceSize offset, VkDeviceSize size) {
  const VkDeviceSize atom = ctx.info().non_coherent_atom_size;
  VkMappedMemoryRange r{VK_STRUCTURE_TYPE_MAPPED_MEMORY_RANGE};
  r.memory = memory;
  r.offset = offset / atom * atom;
  r.size = size == VK_WHOLE_SIZE ? VK_WHOLE_SIZE : ((offset + size - r.offset + atom - 1) / atom) * atom;
  return r;
}
}  // namespace

void Buffer::FlushHostWrites(VkDeviceSize offset, VkDeviceSize size) const {
  if (coherent_ || !mapped_) return;
  auto r = AtomRange(*ctx_, memory_, offset, size);
  Check(vkFlushMappedMemoryRanges(ctx_->device(), 1, &r), "vkFlushMappedMemoryRanges");
}

void Buffer::InvalidateForHostReads(VkDeviceSize offset, VkDeviceSize size) const {
  if (coherent_ || !mapped_) return;
  auto r = AtomRange(*ctx_, memory_, offset, size);
  Check(vkInvalidateMappedMemoryRanges(ctx_->device(), 1, &r), "vkInvalidateMappedMemoryRanges");
}

StorageBuffer::StorageBuffer(Context& ctx, VkDeviceSize size, HostAccess access, bool force_staging, bool storage_texels)
    : size_(size), access_(access), storage_texels_(storage_texels) {
  // Storage texel usage only where asked: with it, every view's format must support storage.
  const VkBufferUsageFlags storage_texel_usage =
      storage_texels ? static_cast<VkBufferUsageFlags>(VK_BUFFER_USAGE_STORAGE_TEXEL_BUFFER_BIT) : VkBufferUsageFlags{0};
  const VkBufferUsageFlags usage = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT |
                                   storage_texel_usage | VK_BUFFER_USAGE_TRANSFER_SRC_BIT |
                                   VK_BUFFER_USAGE_TRANSFER_DST_BIT | VK_BUFFER_USAGE_INDIRECT_BUFFER_BIT;
  device_ = Buffer(ctx, size, usage, MemoryKind::Device);
  if (access != HostAccess::None && (!device_.mapped() || force_staging)) {
    const MemoryKind kind = access == HostAccess::Write ? MemoryKind::HostUpload : MemoryKind::HostReadback;
    staging_ = Buffer(ctx, size, VK_BUFFER_USAGE_TRANSFER_SRC_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT, kind);
  }
}

std::span<std::byte> StorageBuffer::host() const {
  if (access_ == HostAccess::None) return {};
  const Buffer& b = host_buffer();
  return {b.mapped(), static_cast<size_t>(size_)};
}

TexelView::TexelView(Context& ctx, const StorageBuffer& buffer, VkFormat format, uint32_t texel_bytes,
                     VkDeviceSize offset, VkDeviceSize range, bool storage)
    : ctx_(&ctx) {
  if (range == VK_WHOLE_SIZE) range = buffer.size() - offset;
  if (texel_bytes == 0 || offset % ctx.info().min_texel_buffer_offset_alignment != 0 || offset + range > buffer.size() ||
      range % texel_bytes != 0 || range / texel_bytes > ctx.info().max_texel_buffer_elements) {
    throw VulkanError("texel view of " + std::to_string(range) + " bytes at " + std::to_string(offset) +
                      " is misaligned or exceeds the device's limits");
  }
  if (storage && !buffer.storage_texels()) throw VulkanError("storage texel view of a buffer made without storage_texels");
  VkFormatProperties fp;
  vkGetPhysicalDeviceFormatProperties(ctx.physical_device(), format, &fp);
  const VkFormatFeatureFlags need = storage ? VK_FORMAT_FEATURE_STORAGE_TEXEL_BUFFER_BIT : VK_FORMAT_FEATURE_UNIFORM_TEXEL_BUFFER_BIT;
  if (!(fp.bufferFeatures & need)) {
    throw VulkanError("format " + std::to_string(format) + " is not usable for " + (storage ? "storage" : "uniform") +
                      " texel buffers on " + ctx.info().name);
  }
  VkBufferViewCreateInfo vi{VK_STRUCTURE_TYPE_BUFFER_VIEW_CREATE_INFO};
  vi.buffer = buffer.handle();
  vi.format = format;
  vi.offset = offset;
  vi.range = range;
  Check(vkCreateBufferView(ctx.device(), &vi, nullptr, &view_), "vkCreateBufferView");
}

TexelView::~TexelView() {
  if (view_) vkDestroyBufferView(ctx_->device(), view_, nullptr);
}

TexelView::TexelView(TexelView&& other) noexcept
    : ctx_(other.ctx_), view_(std::exchange(other.view_, VK_NULL_HANDLE)) {}

TexelView& TexelView::operator=(TexelView&& other) noexcept {
  if (this != &other) {
    if (view_) vkDestroyBufferView(ctx_->device(), view_, nullptr);
    ctx_ = other.ctx_;
    view_ = std::exchange(other.view_, VK_NULL_HANDLE);
  }
  return *this;
}

}  // namespace handrig::engine
