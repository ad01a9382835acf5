#include <gtest/gtest.h>

#include <sys/stat.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <string>
#include <vector>

#include "engine/buffer.h"
#include "engine/pipeline.h"
#include "engine/sequence.h"
#include "shaders/test_spirv.h"
#include "tests/vulkan_test.h"

namespace handrig {
namespace {

using test::VulkanTest;
using namespace engine;

TEST_F(VulkanTest, DeviceIsChosenAndDescribed) {
  const DeviceInfo& info = ctx().info();
  EXPECT_FALSE(info.name.empty());
  EXPECT_GE(info.api_version, VK_API_VERSION_1_1);
  EXPECT_GT(info.max_storage_buffer_range, 0u);
  EXPECT_GT(info.max_workgroup_count_x, 0u);
  // The chosen device is the best kind present.
  const auto all = Context::ListDevices();
  ASSERT_FALSE(all.empty());
  for (const auto& d : all) {
    auto rank = [](VkPhysicalDeviceType t) {
      return t == VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU ? 4 : t == VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU ? 3
             : t == VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU ? 2 : t == VK_PHYSICAL_DEVICE_TYPE_CPU ? 1 : 0;
    };
    EXPECT_LE(rank(d.type), rank(info.type)) << d.name;
  }
}

TEST_F(VulkanTest, UnknownDeviceSelectorIsAClearError) {
  DeviceOptions options;
  options.device = "no-such-gpu-xyz";
  options.pipeline_cache_path = "off";
  try {
    Context bad(options);
    FAIL() << "expected an error";
  } catch (const VulkanError& e) {
    EXPECT_NE(std::string(e.what()).find("no-such-gpu-xyz"), std::string::npos) << e.what();
  }
}

// The cache file is written when the driver's data differs from the file's, and left alone
// (no rewrite, no fsyncs) when a run added nothing: the same inode and bytes after a second run.
TEST_F(VulkanTest, PipelineCacheIsWrittenOnceAndNotRewrittenUnchanged) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("handrig-cache-test-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const fs::path file = dir / "cache.bin";
  DeviceOptions options;
  options.validation = true;
  options.pipeline_cache_path = file.string();
  {
    Context first(options);
    ComputePipeline pipeline(first, {"scale", shaders::scale_comp(), 2, 8, {64}});
    EXPECT_TRUE(first.validation_messages().empty());
  }
  ASSERT_TRUE(fs::exists(file)) << "the first run writes the cache";
  struct stat before {};
  ASSERT_EQ(::stat(file.c_str(), &before), 0);
  std::ifstream in(file, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), {});
  {
    Context second(options);
    ComputePipeline pipeline(second, {"scale", shaders::scale_comp(), 2, 8, {64}});  // from the cache
    EXPECT_TRUE(second.validation_messages().empty());
  }
  struct stat after {};
  ASSERT_EQ(::stat(file.c_str(), &after), 0);
  std::ifstream again(file, std::ios::binary);
  EXPECT_EQ(std::string((std::istreambuf_iterator<char>(again)), {}), bytes);
  EXPECT_EQ(after.st_ino, before.st_ino) << "an unchanged cache was replaced (written again)";
  fs::remove_all(dir);
}

TEST_F(VulkanTest, DispatchRoundTripAndTimers) {
  const uint32_t n = 100'003;  // not a multiple of any workgroup size
  StorageBuffer in(ctx(), n * sizeof(float), HostAccess::Write);
  StorageBuffer out(ctx(), n * sizeof(float), HostAccess::Read);
  auto src = in.host_as<float>();
  for (uint32_t i = 0; i < n; ++i) src[i] = static_cast<float>(i) * 0.5f;

  ComputePipeline pipeline(ctx(), {"scale", shaders::scale_comp(), 2, 8, {64}});
  struct Push {
    uint32_t count;
    float factor;
  } push{n, 3.0f};
  Sequence seq(ctx());
  seq.Begin();
  seq.Upload(in);
  seq.BeginTimer("scale");
  seq.Dispatch(pipeline, {in, out}, push, GroupCount(n, 64 * 16, ctx().info().max_workgroup_count_x));
  seq.EndTimer();
  seq.Download(out);
  seq.Run();

  auto dst = out.host_as<float>();
  for (uint32_t i = 0; i < n; ++i) ASSERT_EQ(dst[i], static_cast<float>(i) * 1.5f) << i;
  if (ctx().info().timestamp_period_ns > 0) {
    const double ms = seq.TimerMs("scale");
    EXPECT_GE(ms, 0.0);
    EXPECT_LT(ms, 10'000.0);
  }
}

TEST_F(VulkanTest, ResubmittingARecordedSequenceRepeatsTheWork) {
  const uint32_t n = 4096;
  StorageBuffer buf(ctx(), n * sizeof(float), HostAccess::ReadWrite);
  StorageBuffer tmp(ctx(), n * sizeof(float), HostAccess::None);
  auto h = buf.host_as<float>();
  std::fill(h.begin(), h.end(), 1.0f);
  ComputePipeline pipeline(ctx(), {"scale", shaders::scale_comp(), 2, 8, {64}});
  struct Push {
    uint32_t count;
    float factor;
  } push{n, 2.0f};
  Sequence seq(ctx());
  seq.Begin();
  seq.Upload(buf);
  seq.Dispatch(pipeline, {buf, tmp}, push, 4);
  seq.Barrier();
  seq.Dispatch(pipeline, {tmp, buf}, push, 4);
  seq.Download(buf);
  seq.End();
  // Re-submitted as recorded: each round multiplies by 4, reading what the last round left.
  for (int round = 0; round < 3; ++round) seq.Run();
  for (uint32_t i = 0; i < n; ++i) ASSERT_EQ(buf.host_as<float>()[i], 64.0f);
}

TEST_F(VulkanTest, IndirectDispatchReadsItsWorkgroupCountWhenItRuns) {
  // The counts are written by commands recorded before the dispatch (here fills; in the skin
  // weights a shader), so they are read on the device, not when recorded: 0 workgroups write
  // nothing, 2 (a grid-stride loop) everything.
  const uint32_t n = 1024;
  StorageBuffer src(ctx(), n * sizeof(float), HostAccess::Write);
  StorageBuffer dst(ctx(), n * sizeof(float), HostAccess::Read);
  StorageBuffer args(ctx(), 16, HostAccess::None);
  auto h = src.host_as<float>();
  std::fill(h.begin(), h.end(), 3.0f);
  ComputePipeline pipeline(ctx(), {"scale", shaders::scale_comp(), 2, 8, {64}});
  struct Push {
    uint32_t count;
    float factor;
  } push{n, 2.0f};
  for (uint32_t groups : {0u, 2u}) {
    Sequence seq(ctx());
    seq.Begin();
    seq.Upload(src);
    seq.Fill(dst, 0);
    seq.Fill(args, 1);
    seq.Barrier();
    seq.Fill(args, groups, 0, 4);
    seq.Barrier();
    seq.DispatchIndirect(pipeline, {src, dst}, push, args, 0);
    seq.Download(dst);
    seq.Run();
    for (uint32_t i = 0; i < n; ++i) ASSERT_EQ(dst.host_as<float>()[i], groups ? 6.0f : 0.0f) << groups << " groups, " << i;
  }
  Sequence seq(ctx());
  seq.Begin();
  EXPECT_THROW(seq.DispatchIndirect(pipeline, {src, dst}, push, args, 2), VulkanError);  // misaligned
  EXPECT_THROW(seq.DispatchIndirect(pipeline, {src, dst}, push, args, 8), VulkanError);  // past the end
  seq.End();
}

TEST_F(VulkanTest, ValidationCatchesAMissingBarrier) {
  // Proves the layers are live: a fill followed by a dispatch that reads the buffer, with no
  // barrier between them, is a read-after-write hazard synchronization validation must report.
  ComputePipeline pipeline(ctx(), {"scale", shaders::scale_comp(), 2, 8, {64}});
  StorageBuffer a(ctx(), 1024, HostAccess::None);
  StorageBuffer b(ctx(), 1024, HostAccess::None);
  struct Push {
    uint32_t count;
    float factor;
  } push{256, 1.0f};
  Sequence seq(ctx());
  seq.Begin();
  seq.Fill(a, 0);
  seq.Dispatch(pipeline, {a, b}, push, 1);
  seq.Run();
  const auto messages = ctx().validation_messages();
  ctx().ClearValidationMessages();
  ASSERT_FALSE(messages.empty());
  EXPECT_NE(messages.front().find("READ_AFTER_WRITE"), std::string::npos) << messages.front();
}

TEST_F(VulkanTest, MismatchedBindingsAreRejected) {
  ComputePipeline pipeline(ctx(), {"scale", shaders::scale_comp(), 2, 8, {64}});
  StorageBuffer a(ctx(), 256, HostAccess::None);
  Sequence seq(ctx());
  seq.Begin();
  uint64_t push = 0;
  EXPECT_THROW(seq.Dispatch(pipeline, {a}, push, 1), VulkanError);
  seq.End();
}

// Texel views: ranges outside the buffer, misaligned or past maxTexelBufferElements are refused
// with a VulkanError, and a view where the pipeline expects a buffer (or the reverse) too.
TEST_F(VulkanTest, TexelViewsCheckTheirRangeAndBinding) {
  const DeviceInfo& info = ctx().info();
  ASSERT_GT(info.max_texel_buffer_elements, 0u);
  StorageBuffer a(ctx(), 4096, HostAccess::None);
  EXPECT_NO_THROW(TexelView(ctx(), a, VK_FORMAT_R32G32B32A32_SFLOAT, 16));
  EXPECT_NO_THROW(TexelView(ctx(), a, VK_FORMAT_R32G32B32A32_UINT, 16, 0, 1024));
  EXPECT_THROW(TexelView(ctx(), a, VK_FORMAT_R32G32B32A32_UINT, 16, 0, 1024, true), VulkanError);  // made without storage texels
  StorageBuffer st(ctx(), 4096, HostAccess::None, false, true);
  EXPECT_NO_THROW(TexelView(ctx(), st, VK_FORMAT_R32G32B32A32_UINT, 16, 0, 1024, true));  // rgba32ui: required of every device
  EXPECT_THROW(TexelView(ctx(), a, VK_FORMAT_R32G32B32A32_SFLOAT, 16, 4096 - 512, 1024), VulkanError);  // past the end
  EXPECT_THROW(TexelView(ctx(), a, VK_FORMAT_R32G32B32A32_SFLOAT, 16, 0, 1000), VulkanError);  // not whole texels
  if (info.min_texel_buffer_offset_alignment > 1) {
    EXPECT_THROW(TexelView(ctx(), a, VK_FORMAT_R32G32B32A32_SFLOAT, 16, info.min_texel_buffer_offset_alignment / 2, 16),
                 VulkanError);
  }
  if (uint64_t{info.max_texel_buffer_elements} * 16 < (uint64_t{1} << 30)) {
    StorageBuffer big(ctx(), (uint64_t{info.max_texel_buffer_elements} + 1) * 16, HostAccess::None);
    EXPECT_THROW(TexelView(ctx(), big, VK_FORMAT_R32G32B32A32_SFLOAT, 16), VulkanError);
  }
  EXPECT_THROW(ComputePipeline(ctx(), {"scale", shaders::scale_comp(), 2, 8, {64}, 0b01, 0b01}), VulkanError);  // both kinds
  EXPECT_THROW(ComputePipeline(ctx(), {"scale", shaders::scale_comp(), 2, 8, {64}, 0, 0b100}), VulkanError);  // past the bindings
  ComputePipeline pipeline(ctx(), {"scale", shaders::scale_comp(), 2, 8, {64}});
  const TexelView view(ctx(), a, VK_FORMAT_R32G32B32A32_SFLOAT, 16);
  Sequence seq(ctx());
  seq.Begin();
  uint64_t push = 0;
  EXPECT_THROW(seq.Dispatch(pipeline, {view, a}, push, 1), VulkanError);  // binding 0 is a storage buffer
  seq.End();
}

}  // namespace
}  // namespace handrig
