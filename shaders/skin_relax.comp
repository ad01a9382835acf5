#version 450
// Skin weights, step 2: one in-place relaxation sweep of the 8 group distances along the vertex
// graph (d_v = min(d_v, d_u + |uv|), capped at reach), over the active blocks of 256 vertices
// only (one workgroup per block, listed by skin_active). Reading neighbours that other
// workgroups are updating is harmless: every value read is the length of a real path, so the
// sweeps converge to the exact shortest distances, and a sweep that changes nothing proves it.
// A vertex that changed flags, for the next sweep, the blocks of its neighbours outside its
// own block (the graph is symmetric: only those can have been invalidated); a block still
// changing after INNER_SWEEPS flags itself.
#extension GL_GOOGLE_include_directive : require
#include "skin_common.glsl"

layout(local_size_x = RELAX_BLOCK / 4u) in;

// The graph arrives through uniform texel buffers (one vector per lane on lavapipe, where a
// storage load goes lane by lane and component by component). The distances cannot: a texel
// view of the buffer relaxed in place would race with this dispatch's own writes.
layout(binding = 0) uniform usamplerBuffer offsets;  // this chunk's rows (count + 1), r32ui
layout(binding = 1) uniform usamplerBuffer edges;    // neighbour, length (rg32ui); from edge_base
layout(std430, binding = 2) coherent buffer Distance { uvec4 dist[]; };  // whole mesh, relaxed in place
layout(std430, binding = 3) buffer Counters { uint counters[]; };  // [flag_index]: blocks that changed
layout(std430, binding = 5) readonly buffer Args { uint args[]; };  // [length_index]: blocks listed (the indirect workgroup count)
layout(std430, binding = 4) buffer Blocks { uint blocks[]; };  // changed flags (2 x blocks), active lists, seed codes

layout(push_constant) uniform Push {
  uint count;         // vertices in this chunk
  uint first;         // the chunk's first vertex (a multiple of 256)
  uint edge_base;     // first edge of the Edges binding
  uint reach;         // distances above this stay unreached
  uint flag_index;    // counter to bump when a block changed
  uint changed_out;   // offset of this sweep's changed flags in Blocks
  uint list_offset;   // offset of this chunk's active list in Blocks
  uint length_index;  // index of its length in Args
} pc;

#define INNER_SWEEPS 16u

shared uint changed;

uvec4 Candidate(uvec4 best, uvec4 nd, uint len) {
  uvec4 lo = (nd & 0xffffu) + len;
  uvec4 hi = (nd >> 16u) + len;
  lo = mix(lo, uvec4(UNREACHED), greaterThan(lo, uvec4(pc.reach)));
  hi = mix(hi, uvec4(UNREACHED), greaterThan(hi, uvec4(pc.reach)));
  return min(best & 0xffffu, lo) | (min(best >> 16u, hi) << 16u);
}

// Returns whether vertex i changed.
bool Relax(uint i) {
  if (i >= pc.count) return false;
  const uint v = pc.first + i;
  const uvec4 own = dist[v];
  uvec4 best = own;
  const uint e1 = texelFetch(offsets, int(i + 1u)).x;
  for (uint e = texelFetch(offsets, int(i)).x; e < e1; ++e) {
    const uvec2 nl = texelFetch(edges, int(e - pc.edge_base)).xy;
    best = Candidate(best, dist[nl.x], nl.y);
  }
  const bool differs = any(notEqual(best, own));
  if (differs) {
    dist[v] = best;
    atomicOr(changed, 1u);
  }
  return differs;
}

// Flags the blocks of vertex i's neighbours outside `block` for the next sweep.
void FlagNeighbourBlocks(uint i, uint block) {
  if (i >= pc.count) return;
  const uint e1 = texelFetch(offsets, int(i + 1u)).x;
  for (uint e = texelFetch(offsets, int(i)).x; e < e1; ++e) {
    const uint nb = texelFetch(edges, int(e - pc.edge_base)).x / RELAX_BLOCK;
    if (nb != block) blocks[pc.changed_out + nb] = 1u;
  }
}

void main() {
  if (gl_WorkGroupID.x >= args[pc.length_index]) return;  // uniform: the whole workgroup (never, when dispatched indirectly)
  const uint block = blocks[pc.list_offset + gl_WorkGroupID.x];  // global block index
  const uint base = block * RELAX_BLOCK - pc.first + 4u * gl_LocalInvocationID.x;
  // Relax the block until it settles (or INNER_SWEEPS): paths inside a block then cost one
  // sweep, not one sweep per edge.
  bool block_changed = false, settled = false;
  uint lane_changed = 0u;  // bit j: vertex base + j changed in this sweep
  for (uint inner = 0u; inner < INNER_SWEEPS; ++inner) {
    if (gl_LocalInvocationID.x == 0u) changed = 0u;
    barrier();
    for (uint j = 0u; j < 4u; ++j) lane_changed |= Relax(base + j) ? 1u << j : 0u;
    memoryBarrierBuffer();
    barrier();
    const bool again = changed != 0u;
    barrier();  // everyone has read `changed` before lane 0 clears it
    if (!again) {
      settled = true;
      break;
    }
    block_changed = true;
  }
  for (uint j = 0u; j < 4u; ++j) {
    if ((lane_changed & (1u << j)) != 0u) FlagNeighbourBlocks(base + j, block);
  }
  if (gl_LocalInvocationID.x == 0u && block_changed) {
    if (!settled) blocks[pc.changed_out + block] = 1u;
    atomicAdd(counters[pc.flag_index], 1u);
  }
}
