// The playback skinning shaders' vertex I/O: each lane skins whole quads of vertices (4k..4k+3),
// so inputs arrive as whole vec4 texels per quad and positions/normals leave as three aligned
// vec4s per quad. All inputs are uniform texel buffers: lavapipe fetches a texel as one vector
// per lane where a storage-buffer load goes lane by lane and component by component (the bone
// loads alone were half the pass). The mesh may be split into slices (one dispatch each, the
// views and output ranges offset to the slice: compute/play/skin_pass.cpp); k counts from the
// slice's first quad. Every buffer is padded to whole quads; padding vertices have zero weights.
#ifndef HANDRIG_SKIN_QUADS_GLSL
#define HANDRIG_SKIN_QUADS_GLSL

layout(local_size_x = 64) in;

layout(binding = 0) uniform samplerBuffer positions;  // quad k: texels 3k..3k+2, xyz per vertex
layout(binding = 1) uniform usamplerBuffer normals;   // quad k: texel k, an octahedral normal per vertex
layout(binding = 2) uniform usamplerBuffer joints;    // quad k: texel k, 4 x u8 joint indices per vertex
layout(binding = 3) uniform samplerBuffer weights;    // vertex v: texel v
layout(binding = 4) uniform samplerBuffer bones;      // joint j: texels 2j, 2j + 1 (LBS rotation + translation, DQS real + dual)
layout(std430, binding = 5) writeonly buffer OutPositions { vec4 out_pos4[]; };
layout(std430, binding = 6) writeonly buffer OutNormals { vec4 out_nrm4[]; };

layout(push_constant) uniform Push {
  uint quads;        // quads in this slice
  uint has_normals;  // 0: positions only
} pc;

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

uvec4 Joints(uint packed) { return uvec4(packed & 0xffu, (packed >> 8) & 0xffu, (packed >> 16) & 0xffu, packed >> 24); }

#define STORE_QUAD(buf, k, v)                                  \
  {                                                            \
    buf[3u * (k)] = vec4(v[0], v[1].x);                        \
    buf[3u * (k) + 1u] = vec4(v[1].yz, v[2].xy);               \
    buf[3u * (k) + 2u] = vec4(v[2].z, v[3]);                   \
  }

// Skins one vertex (defined by the including shader).
void SkinVertex(vec3 p, vec3 n, uvec4 j, vec4 w, out vec3 op, out vec3 on);

void main() {
  const uint stride = gl_NumWorkGroups.x * gl_WorkGroupSize.x;
  for (uint k = gl_GlobalInvocationID.x; k < pc.quads; k += stride) {
    const int t = int(k);
    const vec4 pa = texelFetch(positions, 3 * t), pb = texelFetch(positions, 3 * t + 1),
               pc_ = texelFetch(positions, 3 * t + 2);
    const vec3 p[4] = vec3[4](pa.xyz, vec3(pa.w, pb.xy), vec3(pb.zw, pc_.x), pc_.yzw);
    vec3 n[4];
    if (pc.has_normals != 0u) {
      const uvec4 on = texelFetch(normals, t);
      n = vec3[4](OctNormal(on.x), OctNormal(on.y), OctNormal(on.z), OctNormal(on.w));
    } else {
      n = vec3[4](vec3(0.0, 0.0, 1.0), vec3(0.0, 0.0, 1.0), vec3(0.0, 0.0, 1.0), vec3(0.0, 0.0, 1.0));
    }
    const uvec4 j = texelFetch(joints, t);
    vec3 op[4], on[4];
    SkinVertex(p[0], n[0], Joints(j.x), texelFetch(weights, 4 * t), op[0], on[0]);
    SkinVertex(p[1], n[1], Joints(j.y), texelFetch(weights, 4 * t + 1), op[1], on[1]);
    SkinVertex(p[2], n[2], Joints(j.z), texelFetch(weights, 4 * t + 2), op[2], on[2]);
    SkinVertex(p[3], n[3], Joints(j.w), texelFetch(weights, 4 * t + 3), op[3], on[3]);
    STORE_QUAD(out_pos4, k, op);
    if (pc.has_normals != 0u) STORE_QUAD(out_nrm4, k, on);
  }
}

#endif
