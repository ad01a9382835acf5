#version 450
// Binned silhouettes along up to eight axes (see compute/profile.h). Each lane carries a running
// bin (axis, bin, extents, count) and flushes it when the bin changes, into workgroup-shared
// cells when they fit the device's shared memory (merged into the output once per workgroup),
// else straight into the output with global atomics.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"

layout(local_size_x = 256) in;
layout(constant_id = 0) const uint SHARED_UINTS = 1;  // shared cells * 5, sized to the device limit
#define NO_BIN 0xffffffffu

struct Axis {
  vec4 origin_smin;   // xyz origin, w s_min
  vec4 axis_smax;     // xyz axis, w s_max
  vec4 t_radius;      // xyz t_dir, w radius squared
  vec4 w_limit;       // xyz w_dir, w |w| limit
  vec4 scale;         // x: bins / (s_max - s_min)
};

layout(std430, binding = 0) readonly buffer Positions { vec4 pos4[]; };
layout(std430, binding = 1) readonly buffer Axes { Axis axes[]; };
layout(std430, binding = 2) buffer Bins { uint bins_out[]; };  // [axis][bin][t_max, t_min, w_max, w_min, count]

#include "profile_push.h"  // pc: the push constants, declared once for the shader and its C++ pass

shared uint cells[SHARED_UINTS];

uint run_bin = NO_BIN;
uint run_tmax, run_tmin, run_wmax, run_wmin, run_count;

void Flush() {
  if (run_bin == NO_BIN) return;
  const uint o = 5u * run_bin;
  if (pc.use_shared != 0u) {
    atomicMax(cells[o], run_tmax);
    atomicMin(cells[o + 1u], run_tmin);
    atomicMax(cells[o + 2u], run_wmax);
    atomicMin(cells[o + 3u], run_wmin);
    atomicAdd(cells[o + 4u], run_count);
  } else {
    atomicMax(bins_out[o], run_tmax);
    atomicMin(bins_out[o + 1u], run_tmin);
    atomicMax(bins_out[o + 2u], run_wmax);
    atomicMin(bins_out[o + 3u], run_wmin);
    atomicAdd(bins_out[o + 4u], run_count);
  }
}

// A member's t, w moved inwards by k into a neighbouring bin (no count): straight atomics, as
// the neighbour differs from vertex to vertex.
void Extend(uint bin, float t, float w, float k) {
  const uint o = 5u * bin;
  const uint tmax = orderedFromFloat(t - k), tmin = orderedFromFloat(t + k);
  const uint wmax = orderedFromFloat(w - k), wmin = orderedFromFloat(w + k);
  if (pc.use_shared != 0u) {
    atomicMax(cells[o], tmax);
    atomicMin(cells[o + 1u], tmin);
    atomicMax(cells[o + 2u], wmax);
    atomicMin(cells[o + 3u], wmin);
  } else {
    atomicMax(bins_out[o], tmax);
    atomicMin(bins_out[o + 1u], tmin);
    atomicMax(bins_out[o + 2u], wmax);
    atomicMin(bins_out[o + 3u], wmin);
  }
}

// Axis a's bin `local`, a member at fraction u along it (bin length len): its two neighbours,
// moved in by spill x d / (1 - d / len), d its distance past the neighbour's edge (the CPU
// reference's rule: the reach ends infinitely far in where the member would enter the next bin).
void Spill(uint a, uint local, float u, float len, float t, float w) {
  if (local > 0u && u < 1.0) Extend(a * pc.bins + local - 1u, t, w, pc.spill * (u * len) / (1.0 - u));
  if (local + 1u < pc.bins && u > 0.0) Extend(a * pc.bins + local + 1u, t, w, pc.spill * ((1.0 - u) * len) / u);
}

void Add(uint bin, float t, float w) {
  if (bin != run_bin) {
    Flush();
    run_bin = bin;
    run_tmax = 0u; run_tmin = 0xffffffffu; run_wmax = 0u; run_wmin = 0xffffffffu; run_count = 0u;
  }
  const uint ot = orderedFromFloat(t), ow = orderedFromFloat(w);
  run_tmax = max(run_tmax, ot); run_tmin = min(run_tmin, ot);
  run_wmax = max(run_wmax, ow); run_wmin = min(run_wmin, ow);
  run_count += 1u;
}

void Vertex(vec3 v, uint index) {
  const vec4 p = vec4(v, 1.0);
  const vec3 q = vec3(dot(pc.row0, p), dot(pc.row1, p), dot(pc.row2, p));
  float best_r = 3.0e38;
  uint best_bin = NO_BIN;
  float best_t = 0.0, best_w = 0.0, best_u = 0.0, best_len = 0.0;
  const bool live = index < pc.count;
  for (uint a = 0u; a < pc.axis_count; ++a) {
    const vec4 o = axes[a].origin_smin, ax = axes[a].axis_smax, tr = axes[a].t_radius, wl = axes[a].w_limit;
    const float scale = axes[a].scale.x;
    const vec3 d = q - o.xyz;
    const float s = dot(d, ax.xyz);
    const float t = dot(d, tr.xyz);
    const float w = dot(d, wl.xyz);
    const float r2 = t * t + w * w;
    // Selects, not branches: the lanes stay converged.
    const bool member = live && s >= o.w && s < ax.w && r2 <= tr.w && abs(w) <= wl.w;
    const float x = (s - o.w) * scale, f = floor(x);
    const uint bin = a * pc.bins + uint(clamp(f, 0.0, float(pc.bins - 1u)));
    const bool take = member && (pc.nearest_only == 0u || r2 < best_r);
    best_r = take ? r2 : best_r;
    best_bin = take ? bin : best_bin;
    best_t = take ? t : best_t;
    best_w = take ? w : best_w;
    best_u = take ? x - f : best_u;
    best_len = take ? 1.0 / scale : best_len;
    if (pc.nearest_only == 0u && member) {
      Add(bin, t, w);
      if (pc.spill > 0.0) Spill(a, bin - a * pc.bins, x - f, 1.0 / scale, t, w);
    }
  }
  if (pc.nearest_only != 0u && best_bin != NO_BIN) {
    Add(best_bin, best_t, best_w);
    if (pc.spill > 0.0) Spill(best_bin / pc.bins, best_bin % pc.bins, best_u, best_len, best_t, best_w);
  }
}

void main() {
  const uint cell_uints = pc.axis_count * pc.bins * 5u;
  if (pc.use_shared != 0u) {
    for (uint i = gl_LocalInvocationID.x; i < cell_uints; i += gl_WorkGroupSize.x) {
      const uint k = i % 5u;
      cells[i] = (k == 1u || k == 3u) ? 0xffffffffu : 0u;
    }
    barrier();
  }
  for (uint st = 0u; st < pc.walk.steps; ++st) {
    const uint kk = QUAD_INDEX(pc.walk, st);
    if (kk >= pc.walk.quads) break;
    const uint k = pc.quad_offset + kk * pc.quad_stride;
    vec3 v[4];
    LOAD_QUAD(pos4, k, v);
    Vertex(v[0], 4u * k);
    Vertex(v[1], 4u * k + 1u);
    Vertex(v[2], 4u * k + 2u);
    Vertex(v[3], 4u * k + 3u);
  }
  Flush();
  if (pc.use_shared != 0u) {
    barrier();
    for (uint c = gl_LocalInvocationID.x; c < cell_uints / 5u; c += gl_WorkGroupSize.x) {
      const uint o = 5u * c;
      if (cells[o + 4u] == 0u && cells[o] == 0u && cells[o + 2u] == 0u) continue;  // untouched (neither member nor spill)
      atomicMax(bins_out[o], cells[o]);
      atomicMin(bins_out[o + 1u], cells[o + 1u]);
      atomicMax(bins_out[o + 2u], cells[o + 2u]);
      atomicMin(bins_out[o + 3u], cells[o + 3u]);
      atomicAdd(bins_out[o + 4u], cells[o + 4u]);
    }
  }
}
