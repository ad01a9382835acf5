// Shared by the skin-weight passes (skin_seed, skin_relax, skin_weights, skin_smooth): the bone
// layout, the segment distance and the 4-influence state, written operation for operation like
// compute/rig/skin_weights.cpp (`precise`: no fused multiply-adds) so CPU and GPU agree.
#ifndef HANDRIG_SKIN_COMMON_GLSL
#define HANDRIG_SKIN_COMMON_GLSL

#define UNREACHED 0xffffu
#define RELAX_BLOCK 256u  // vertices per relaxation block (= skin_detail::kRelaxBlock; 128 and 512 measured no better); skin_relax runs RELAX_BLOCK / 4 lanes
#define MAX_BONES 32u

struct Bone {
  vec4 start_inv_width;  // xyz segment start (model space, m), w 1 / blend width
  vec4 ab_inv_len2;      // xyz end - start, w 1 / |end - start|^2 (0 for a point)
  uvec4 info;            // x skin joint, y group, z contact mask (bones of other fingers that can touch), w 0
};

// Bones as uniform texel buffers (3 texels each: start_inv_width, ab_inv_len2 as rgba32f through
// bone_f, info as rgba32ui through bone_u, views of the same buffer): a texel fetch is one vector
// per lane on lavapipe, where a storage or shared load of the same bone goes lane by lane.
#define BONE_AT(b) \
  Bone(texelFetch(bone_f, int(3u * (b))), texelFetch(bone_f, int(3u * (b) + 1u)), texelFetch(bone_u, int(3u * (b) + 2u)))

float SegmentDistance2(vec3 p, Bone b) {
  precise const vec3 ap = p - b.start_inv_width.xyz;
  precise const float t =
      min(max((ap.x * b.ab_inv_len2.x + ap.y * b.ab_inv_len2.y + ap.z * b.ab_inv_len2.z) * b.ab_inv_len2.w, 0.0), 1.0);
  precise const vec3 q = ap - vec3(t * b.ab_inv_len2.x, t * b.ab_inv_len2.y, t * b.ab_inv_len2.z);
  precise const float d2 = q.x * q.x + q.y * q.y + q.z * q.z;
  return d2;
}

// Graph distance of group g in a vertex's 8 packed u16 distances.
uint GroupDistance(uvec4 d, uint g) {
  const uint word = g < 2u ? d.x : g < 4u ? d.y : g < 6u ? d.z : d.w;
  return (word >> (16u * (g & 1u))) & 0xffffu;
}

// A vertex's influences: x = 4 joint bytes (NO_JOINT for an unused slot), yzw = weights 0..2 as
// float bits; weight 3 is 1 minus their sum when slot 3 is used, else 0.
#define NO_JOINT 0xffu
float Weight3(uvec4 s) {
  precise const float w = ((1.0 - uintBitsToFloat(s.y)) - uintBitsToFloat(s.z)) - uintBitsToFloat(s.w);
  return (s.x >> 24u) == NO_JOINT ? 0.0 : max(0.0, w);
}

// Insert (w, j) into a descending top-4; equal weights keep the earlier entry first.
void Insert4(float w, uint j, inout float tw[4], inout uint tj[4]) {
  for (int i = 0; i < 4; ++i) {
    const bool s = w > tw[i];
    const float fw = s ? tw[i] : w;
    const uint fj = s ? tj[i] : j;
    tw[i] = s ? w : tw[i];
    tj[i] = s ? j : tj[i];
    w = fw;
    j = fj;
  }
}

uvec4 Normalised(float tw[4], uint tj[4]) {
  precise const float s = ((tw[0] + tw[1]) + tw[2]) + tw[3];
  precise const float w0 = tw[0] / s, w1 = tw[1] / s, w2 = tw[2] / s;
  const uint joints = (tj[0] & 0xffu) | (tj[1] & 0xffu) << 8 | (tj[2] & 0xffu) << 16 | (tj[3] & 0xffu) << 24;
  return uvec4(joints, floatBitsToUint(w0), floatBitsToUint(w1), floatBitsToUint(w2));
}

#endif
