// The playback skinning shaders' vertex I/O: one vertex per lane, every input a uniform texel
// buffer (lavapipe fetches a texel as one vector per lane, where a storage-buffer load goes lane
// by lane and component by component). A lane per vertex rather than per quad of vertices: the
// quad's 4 inputs and outputs per lane spilled from llvmpipe's 16 vector registers (a quad per
// lane was 1.35x slower once the loads were texel fetches). The mesh may be split into slices
// (one dispatch each, the views and output ranges offset to the slice:
// compute/play/skin_pass.cpp); v counts from the slice's first vertex. Every buffer is padded to
// whole quads of vertices; padding vertices have zero weights.
#ifndef HANDRIG_SKIN_VERTEX_GLSL
#define HANDRIG_SKIN_VERTEX_GLSL

// 256 lanes a workgroup: 64 and 16 were 3 % and 30 % slower on lavapipe (per-group costs), 512
// and 1024 the same.
layout(local_size_x = 256) in;
// 1: positions are R32G32B32_SFLOAT texels, one per vertex; 3: R32_SFLOAT texels, three per
// vertex (devices without 3-channel texel buffers, e.g. SwiftShader).
layout(constant_id = 0) const uint kPositionTexels = 1u;

layout(binding = 0) uniform samplerBuffer positions;    // vertex v: xyz (kPositionTexels)
layout(binding = 1) uniform usamplerBuffer normals;     // vertex v: texel v, an octahedral normal
layout(binding = 2) uniform usamplerBuffer influences;  // vertex v: texel v, per influence weight << 8 | joint
layout(binding = 3) uniform samplerBuffer bones;        // joint j: texels 2j, 2j + 1 (LBS rotation + translation, DQS real + dual)
layout(std430, binding = 4) writeonly buffer OutPositions { float out_pos[]; };
layout(std430, binding = 5) writeonly buffer OutNormals { float out_nrm[]; };

#include "skin_vertex_push.h"  // pc: the push constants, declared once for the shader and its C++ pass

#define BONE(i) texelFetch(bones, int(i))

// compute/play/oct_normal.cpp's UnpackOctNormal without the normalisation: both skinnings
// transform normals linearly and normalise afterwards.
vec3 OctNormal(uint packed) {
  const vec2 f = unpackSnorm2x16(packed);
  vec3 n = vec3(f, 1.0 - abs(f.x) - abs(f.y));
  const float t = max(-n.z, 0.0);
  n.x += n.x >= 0.0 ? -t : t;
  n.y += n.y >= 0.0 ? -t : t;
  return packed == 0x80008000u ? vec3(0.0) : n;  // kOctNormalZero
}

// Skins one vertex (defined by the including shader).
void SkinVertex(vec3 p, vec3 n, uvec4 j, vec4 w, out vec3 op, out vec3 on);

void main() {
  const uint v = gl_GlobalInvocationID.x;
  if (v >= pc.vertices) return;
  const int t = int(v);
  vec3 p;
  if (kPositionTexels == 1u) {
    p = texelFetch(positions, t).xyz;
  } else {
    p = vec3(texelFetch(positions, 3 * t).x, texelFetch(positions, 3 * t + 1).x, texelFetch(positions, 3 * t + 2).x);
  }
  const vec3 n = pc.has_normals != 0u ? OctNormal(texelFetch(normals, t).x) : vec3(0.0, 0.0, 1.0);
  // An influence: the weight in 24-bit fixed point (2^-23 a step) above an 8-bit joint index,
  // one texel for all four (compute/play/skin_pass.cpp).
  const uvec4 u = texelFetch(influences, t);
  vec3 op, on;
  SkinVertex(p, n, u & 0xffu, vec4(u >> 8) * (1.0 / 8388608.0), op, on);
  out_pos[3u * v] = op.x;
  out_pos[3u * v + 1u] = op.y;
  out_pos[3u * v + 2u] = op.z;
  if (pc.has_normals != 0u) {
    out_nrm[3u * v] = on.x;
    out_nrm[3u * v + 1u] = on.y;
    out_nrm[3u * v + 2u] = on.z;
  }
}

#endif
