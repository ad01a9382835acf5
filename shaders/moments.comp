#version 450
// Count, first and second moments of transformed positions q = M p over the vertices with
// q.z >= z_min, as one partial sum per workgroup (summed in double on the host).
#extension GL_GOOGLE_include_directive : require
#extension GL_KHR_shader_subgroup_arithmetic : require
#include "common.glsl"

layout(local_size_x = 256) in;

layout(std430, binding = 0) readonly buffer Positions { vec4 pos4[]; };       // this chunk, whole quads
layout(std430, binding = 1) writeonly buffer Partials { float partials[]; };  // 10 per workgroup

#include "moments_push.h"  // pc: the push constants, declared once for the shader and its C++ pass

shared float red[10][256];  // per-subgroup sums (at most 256 subgroups of size >= 1)

void Accumulate(inout float s[10], vec3 p, bool valid) {
  const vec4 h = vec4(p, 1.0);
  const vec3 q = vec3(dot(pc.row0, h), dot(pc.row1, h), dot(pc.row2, h));
  // A weight instead of a branch keeps the lanes converged.
  const float w = (valid && q.z >= pc.z_min) ? 1.0 : 0.0;
  const vec3 qw = q * w;
  s[0] += w;
  s[1] += qw.x; s[2] += qw.y; s[3] += qw.z;
  s[4] += qw.x * q.x; s[5] += qw.x * q.y; s[6] += qw.x * q.z;
  s[7] += qw.y * q.y; s[8] += qw.y * q.z; s[9] += qw.z * q.z;
}

void main() {
  float s[10] = float[10](0., 0., 0., 0., 0., 0., 0., 0., 0., 0.);
  for (uint st = 0u; st < pc.walk.steps; ++st) {
    const uint k = QUAD_INDEX(pc.walk, st);
    if (k >= pc.walk.quads) break;
    vec3 v[4];
    LOAD_QUAD(pos4, k, v);
    for (uint j = 0u; j < 4u; ++j) Accumulate(s, v[j], 4u * k + j < pc.count);
  }
  for (int k = 0; k < 10; ++k) {
    const float t = subgroupAdd(s[k]);
    if (subgroupElect()) red[k][gl_SubgroupID] = t;
  }
  barrier();
  if (gl_LocalInvocationID.x == 0u) {
    const uint o = 10u * (pc.group_offset + gl_WorkGroupID.x);
    for (int k = 0; k < 10; ++k) {
      float t = 0.0;
      for (uint g = 0u; g < gl_NumSubgroups; ++g) t += red[k][g];
      partials[o + uint(k)] = t;
    }
  }
}
