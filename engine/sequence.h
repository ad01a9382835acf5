// Command recording and submission: dispatches, barriers, host transfers and timestamp timers,
// in one command buffer that can be submitted once or re-submitted as recorded.
#pragma once

#include <vulkan/vulkan.h>

#include <cstdint>
#include <initializer_list>
#include <string>
#include <vector>

#include "engine/buffer.h"
#include "engine/context.h"
#include "engine/pipeline.h"

namespace handrig::engine {

// A storage-buffer binding (a whole buffer or a range of it) or a uniform texel buffer (a view) (offset aligned to
// minStorageBufferOffsetAlignment, range <= maxStorageBufferRange).
struct BufferRange {
  VkBuffer buffer = VK_NULL_HANDLE;   // the buffer
  VkDeviceSize offset = 0;            // first byte bound
  VkDeviceSize range = VK_WHOLE_SIZE; // bytes bound
  VkBufferView view = VK_NULL_HANDLE; // for a uniform texel buffer binding: the view (buffer unused)
  BufferRange() = default;
  BufferRange(VkBuffer b, VkDeviceSize o = 0, VkDeviceSize r = VK_WHOLE_SIZE) : buffer(b), offset(o), range(r) {}
  BufferRange(const StorageBuffer& b, VkDeviceSize o = 0, VkDeviceSize r = VK_WHOLE_SIZE)
      : buffer(b.handle()), offset(o), range(r) {}
  BufferRange(const TexelView& v) : view(v.handle()) {}
};

struct Timing {
  std::string name;   // timer name given to BeginTimer
  double device_ms;   // device time between the two timestamps
};

class Sequence {
 public:
  // max_dispatches bounds the descriptor sets one recording may use.
  explicit Sequence(Context& ctx, uint32_t max_dispatches = 256, uint32_t max_timers = 32);
  ~Sequence();
  Sequence(const Sequence&) = delete;
  Sequence& operator=(const Sequence&) = delete;

  // Starts a new recording (waits for a pending submission first).
  void Begin();
  void Dispatch(const ComputePipeline& pipeline, std::initializer_list<BufferRange> buffers, const void* push,
                uint32_t push_bytes, uint32_t groups_x, uint32_t groups_y = 1, uint32_t groups_z = 1);
  template <class Push>
  void Dispatch(const ComputePipeline& pipeline, std::initializer_list<BufferRange> buffers, const Push& push,
                uint32_t groups_x, uint32_t groups_y = 1, uint32_t groups_z = 1) {
    Dispatch(pipeline, buffers, &push, sizeof(Push), groups_x, groups_y, groups_z);
  }
  // Workgroup counts (3 x uint32) read by the device from `args` at `offset` when the dispatch
  // runs, e.g. written by an earlier dispatch (then call Barrier between them).
  void DispatchIndirect(const ComputePipeline& pipeline, std::initializer_list<BufferRange> buffers, const void* push,
                        uint32_t push_bytes, const StorageBuffer& args, VkDeviceSize offset);
  template <class Push>
  void DispatchIndirect(const ComputePipeline& pipeline, std::initializer_list<BufferRange> buffers, const Push& push,
                        const StorageBuffer& args, VkDeviceSize offset) {
    DispatchIndirect(pipeline, buffers, &push, sizeof(Push), args, offset);
  }
  // Makes earlier compute and transfer writes visible to later compute and transfer commands.
  void Barrier();
  // Fills `size` bytes at `offset` with a 32-bit pattern (then call Barrier before use).
  void Fill(const StorageBuffer& buffer, uint32_t value, VkDeviceSize offset = 0, VkDeviceSize size = VK_WHOLE_SIZE);
  // Host data written through buffer.host() reaches the device buffer (a copy when staged).
  void Upload(const StorageBuffer& buffer, VkDeviceSize offset = 0, VkDeviceSize size = VK_WHOLE_SIZE);
  // Device results become readable through buffer.host() after Wait().
  void Download(const StorageBuffer& buffer, VkDeviceSize offset = 0, VkDeviceSize size = VK_WHOLE_SIZE);
  // Device-time timers around groups of commands (not nested).
  void BeginTimer(const std::string& name);
  void EndTimer();
  void End();

  void Submit();
  // Waits for the submission (timeout_ns; throws on timeout) and reads back timers.
  void Wait(uint64_t timeout_ns = 60'000'000'000ull);
  // Non-blocking: true when nothing is pending or the submission has finished (then as Wait()).
  bool Poll();
  // End (if recording), Submit, Wait.
  void Run();
  bool pending() const { return pending_; }

  const std::vector<Timing>& timings() const { return timings_; }
  double TimerMs(const std::string& name) const;  // NaN when absent
  VkCommandBuffer command_buffer() const { return cmd_; }
  bool recording() const { return recording_; }

 private:
  void Bind(const ComputePipeline& pipeline, std::initializer_list<BufferRange> buffers, const void* push,
            uint32_t push_bytes);
  void RecordTimestamp();
  Context& ctx_;
  VkCommandPool pool_ = VK_NULL_HANDLE;
  VkCommandBuffer cmd_ = VK_NULL_HANDLE;
  VkDescriptorPool descriptors_ = VK_NULL_HANDLE;
  VkQueryPool queries_ = VK_NULL_HANDLE;
  VkFence fence_ = VK_NULL_HANDLE;
  uint32_t max_dispatches_ = 0;
  uint32_t max_timers_ = 0;
  uint32_t dispatches_ = 0;
  uint32_t queries_used_ = 0;
  std::vector<std::string> timer_names_;
  std::vector<Timing> timings_;
  std::vector<uint64_t> ticks_;  // timestamp read-back
  std::vector<const Buffer*> to_invalidate_;
  bool recording_ = false;
  bool pending_ = false;
  bool timer_open_ = false;
};

}  // namespace handrig::engine
