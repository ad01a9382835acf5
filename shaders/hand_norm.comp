#version 450
// Hand norm of every vertex and the Hand boundary's upper envelope: per bin, the largest norm
// (PHASE 0) and then the lowest-index vertex holding it (PHASE 1). Both phases run this same
// code with `precise` arithmetic (no contraction), so the second recomputes bit-identical norms
// and bins instead of storing 8 bytes per vertex. Each workgroup keeps its own bins in shared
// memory and each lane a running (bin, max), so atomics are issued only when a lane's bin changes.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"

layout(local_size_x = 256) in;
layout(constant_id = 0) const uint PHASE = 0u;
#define MAX_BINS 2048
#define NO_BIN 0xffffffffu

layout(std430, binding = 0) readonly buffer Positions { vec4 pos4[]; };  // this chunk, whole quads
layout(std430, binding = 1) buffer Envelope { uint envelope[]; };        // ordered-float max per bin
layout(std430, binding = 2) buffer EnvelopeVertex { uint envelope_vertex[]; };  // PHASE 1 output

#include "hand_norm_push.h"  // pc: the push constants, declared once for the shader and its C++ pass

shared uint local_env[MAX_BINS];
uint run_bin = NO_BIN;  // this lane's current bin (PHASE 0)
uint run_max = 0u;      // and the largest ordered norm seen in it

void Vertex(vec3 v, uint index) {
  const vec4 p = vec4(v, 1.0);
  precise const vec3 q = vec3(dot(pc.row0, p), dot(pc.row1, p), dot(pc.row2, p));
  precise const vec3 d = q - pc.origin_zmin.xyz;
  precise const float n = length(d);
  precise const float key = pc.key_mode == 0u ? q.x : atan(d.x, d.z);
  precise const float f = floor((key - pc.key_min) * pc.inv_bin_width);
  const bool used = q.z >= pc.origin_zmin.w && index < pc.count;
  const uint bin = used ? uint(clamp(f, 0.0, float(pc.bins - 1u))) : NO_BIN;
  const uint o = orderedFromFloat(n);
  if (PHASE == 0u) {
    if (bin != run_bin) {
      if (run_bin != NO_BIN) atomicMax(local_env[run_bin], run_max);
      run_bin = bin;
      run_max = 0u;
    }
    run_max = max(run_max, o);
  } else if (bin != NO_BIN && o == envelope[bin]) {
    atomicMin(envelope_vertex[bin], pc.first + index);
  }
}

void main() {
  const uint lid = gl_LocalInvocationID.x;
  if (PHASE == 0u) {
    for (uint b = lid; b < pc.bins; b += gl_WorkGroupSize.x) local_env[b] = 0u;
    barrier();
  }
  for (uint st = 0u; st < pc.walk.steps; ++st) {
    const uint k = QUAD_INDEX(pc.walk, st);
    if (k >= pc.walk.quads) break;
    vec3 v[4];
    LOAD_QUAD(pos4, k, v);
    Vertex(v[0], 4u * k);
    Vertex(v[1], 4u * k + 1u);
    Vertex(v[2], 4u * k + 2u);
    Vertex(v[3], 4u * k + 3u);
  }
  if (PHASE == 0u) {
    if (run_bin != NO_BIN) atomicMax(local_env[run_bin], run_max);
    barrier();
    for (uint b = lid; b < pc.bins; b += gl_WorkGroupSize.x) {
      const uint e = local_env[b];
      if (e != 0u) atomicMax(envelope[b], e);
    }
  }
}
