// How a compute pass spreads a chunk of vertices over workgroups (see shaders/common.glsl):
// 256 lanes per workgroup, each lane handling whole quads of 4 vertices.
#pragma once

#include <cstdint>

#include "engine/context.h"
#include "shaders/quad_walk.h"

namespace handrig {

using QuadWalk = gpu::QuadWalk;  // declared once for C++ and GLSL (shaders/quad_walk.h)

inline constexpr uint32_t kLanesPerGroup = 256;

// GPUs: neighbouring lanes read neighbouring quads (coalesced), 16 steps per lane. CPU devices
// (lavapipe runs a workgroup on one core, 8 lanes at a time): long contiguous runs per lane and
// few, large workgroups, which keeps bins coherent and cuts atomics and dispatch overhead.
// `coalesced` forces the GPU layout (for shaders that reduce across neighbouring lanes).
inline QuadWalk MakeQuadWalk(const engine::DeviceInfo& info, uint32_t vertices, bool coalesced = false) {
  QuadWalk w{};
  w.quads = (vertices + 3) / 4;
  const bool cpu = info.type == VK_PHYSICAL_DEVICE_TYPE_CPU && !coalesced;
  w.steps = cpu ? 64 : 16;
  w.per_group = kLanesPerGroup * w.steps;
  w.lane_stride = cpu ? w.steps : 1;
  w.step_stride = cpu ? 1 : kLanesPerGroup;
  return w;
}

inline uint32_t QuadWalkGroups(const QuadWalk& w) { return (w.quads + w.per_group - 1) / w.per_group; }

}  // namespace handrig
