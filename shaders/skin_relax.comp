#version 450
// Skin weights, step 2: one in-place relaxation sweep of the 8 group distances along the vertex
// graph (d_v = min(d_v, d_u + |uv|), capped at reach), over the active blocks of 256 vertices
// only (one workgroup per block, listed by skin_active). Reading neighbours that other
// workgroups are updating is harmless: every value read is the length of a real path, so the
// sweeps converge to the exact shortest distances, and a sweep that changes nothing proves it.
// Work follows the changes: sweep 0 relaxes its blocks whole while many vertices change, then,
// like every later sweep, relaxes lists of the vertices next to one that changed; a vertex that
// changed marks its neighbours in other blocks pending (a bit per vertex) and flags their
// blocks for the next sweep, which starts from the pending ones. A block still changing after
// pc.inner_sweeps keeps its list as pending bits and flags itself.
#extension GL_GOOGLE_include_directive : require
#include "skin_common.glsl"

layout(local_size_x = RELAX_BLOCK / 4u) in;

// The graph arrives through uniform texel buffers, the distances through a coherent storage
// texel buffer (read and written in place: a uniform texel view would not see this dispatch's
// own writes after a barrier): on lavapipe a texel is one vector per lane, where a storage
// buffer load goes lane by lane and component by component (with a branch for each).
layout(binding = 0) uniform usamplerBuffer offsets;  // this chunk's rows (count + 1), r32ui
layout(binding = 1) uniform usamplerBuffer edges;    // neighbour, length (rg32ui); from edge_base
layout(rgba32ui, binding = 2) coherent uniform uimageBuffer dist;  // whole mesh (8 u16 group distances a texel), relaxed in place
layout(std430, binding = 3) buffer Counters { uint counters[]; };  // [flag_index]: blocks that changed
layout(std430, binding = 5) readonly buffer Args { uint args[]; };  // [length_index]: blocks listed (the indirect workgroup count)
layout(std430, binding = 4) buffer Blocks { uint blocks[]; };  // changed flags (2 x blocks), active lists, seed codes

#include "skin_relax_push.h"  // pc: the push constants, declared once for the shader and its C++ pass

#define LANES (RELAX_BLOCK / 4u)

// In-block work lists (a bit per vertex dedups them): a block costs about what its wavefront
// touches, not 256 vertices an inner sweep.
shared uint dirty_bits[2][RELAX_BLOCK / 32u];
shared uint dirty_list[2][RELAX_BLOCK];
shared uint dirty_count[2];
shared uint changed_bits[RELAX_BLOCK / 32u];  // vertices changed in this dispatch (their neighbour blocks are flagged)
shared uint round_changes;  // vertices a whole-block inner sweep changed
#define LIST_SWITCH 32u     // sweep 0 turns to lists once an inner sweep changes at most this many

uvec4 Candidate(uvec4 best, uvec4 nd, uint len) {
  uvec4 lo = (nd & 0xffffu) + len;
  uvec4 hi = (nd >> 16u) + len;
  lo = mix(lo, uvec4(UNREACHED), greaterThan(lo, uvec4(pc.reach)));
  hi = mix(hi, uvec4(UNREACHED), greaterThan(hi, uvec4(pc.reach)));
  return min(best & 0xffffu, lo) | (min(best >> 16u, hi) << 16u);
}

// Relaxes vertex i (chunk-local); returns whether it changed.
bool Relax(uint i) {
  if (i >= pc.count) return false;
  const uint v = pc.first + i;
  const uvec4 own = imageLoad(dist, int(v));
  uvec4 best = own;
  const uint e1 = texelFetch(offsets, int(i + 1u)).x;
  for (uint e = texelFetch(offsets, int(i)).x; e < e1; ++e) {
    const uvec2 nl = texelFetch(edges, int(e - pc.edge_base)).xy;
    best = Candidate(best, imageLoad(dist, int(nl.x)), nl.y);
  }
  const bool changed = any(notEqual(best, own));
  if (changed) imageStore(dist, int(v), best);
  return changed;
}

// Lists vertex i's neighbours inside `block` for list `next` (once each).
void ListNeighbours(uint i, uint block, uint next) {
  const uint e1 = texelFetch(offsets, int(i + 1u)).x;
  for (uint e = texelFetch(offsets, int(i)).x; e < e1; ++e) {
    const uint u = texelFetch(edges, int(e - pc.edge_base)).x;
    if (u / RELAX_BLOCK == block) {
      const uint lu = u % RELAX_BLOCK, bit = 1u << (lu & 31u);
      if ((atomicOr(dirty_bits[next][lu >> 5u], bit) & bit) == 0u) dirty_list[next][atomicAdd(dirty_count[next], 1u)] = lu;
    }
  }
}

// Marks vertex i's neighbours outside `block` pending and flags their blocks for the next sweep.
void FlagNeighbourBlocks(uint i, uint block) {
  if (i >= pc.count) return;
  const uint e1 = texelFetch(offsets, int(i + 1u)).x;
  for (uint e = texelFetch(offsets, int(i)).x; e < e1; ++e) {
    const uint u = texelFetch(edges, int(e - pc.edge_base)).x;
    if (u / RELAX_BLOCK != block) {
      atomicOr(blocks[pc.pending_offset + u / 32u], 1u << (u & 31u));
      blocks[pc.changed_out + u / RELAX_BLOCK] = 1u;
    }
  }
}

void main() {
  if (gl_WorkGroupID.x >= args[pc.length_index]) return;  // uniform: the whole workgroup (never, when dispatched indirectly)
  const uint block = blocks[pc.list_offset + gl_WorkGroupID.x];  // global block index
  const uint lane = gl_LocalInvocationID.x;
  const uint block_base = block * RELAX_BLOCK - pc.first;  // chunk-local index of the block's first vertex
  if (lane < RELAX_BLOCK / 32u) {
    dirty_bits[0][lane] = 0u;
    dirty_bits[1][lane] = 0u;
    changed_bits[lane] = 0u;
  }
  if (lane < 2u) dirty_count[lane] = 0u;
  if (lane == 0u) round_changes = 0u;
  memoryBarrierShared();
  barrier();
  uint inner = 0u;
  bool settled = false, full = pc.all != 0u;
  // Sweep 0: whole-block inner sweeps (4 vertices a lane) while many vertices change; once few
  // do (<= LIST_SWITCH), lists of their neighbours take over.
  while (full && inner < pc.inner_sweeps) {
    uint bits = 0u;
    for (uint j = 0u; j < 4u; ++j) bits |= Relax(block_base + 4u * lane + j) ? 1u << j : 0u;
    if (bits != 0u) {
      atomicOr(changed_bits[lane >> 3u], bits << (4u * (lane & 7u)));
      atomicAdd(round_changes, bitCount(bits));
    }
    memoryBarrierShared();
    memoryBarrierImage();
    barrier();
    const uint changes = round_changes;  // uniform
    ++inner;
    barrier();  // everyone has read it before lane 0 clears it
    if (lane == 0u) round_changes = 0u;
    if (changes == 0u) {
      settled = true;
      break;
    }
    if (changes <= LIST_SWITCH || inner == pc.inner_sweeps) {
      for (uint j = 0u; j < 4u; ++j) {
        if ((bits & (1u << j)) != 0u) ListNeighbours(block_base + 4u * lane + j, block, 0u);
      }
      full = false;
    }
    memoryBarrierShared();
    barrier();
  }
  // Later sweeps: the first list holds the pending vertices (a neighbour in another block
  // changed, or this block stopped at the inner cap), taken atomically: bits set meanwhile stay
  // for the next sweep, which their setters flagged this block for.
  if (pc.all == 0u) {
    const uint taken = lane < RELAX_BLOCK / 32u ? atomicExchange(blocks[pc.pending_offset + block * (RELAX_BLOCK / 32u) + lane], 0u) : 0u;
    if (taken != 0u) atomicOr(dirty_bits[0][lane], taken);
    memoryBarrierShared();
    barrier();
    const uint mine = (dirty_bits[0][lane >> 3u] >> (4u * (lane & 7u))) & 0xfu;
    for (uint j = 0u; j < 4u; ++j) {
      if ((mine & (1u << j)) != 0u && block_base + 4u * lane + j < pc.count) dirty_list[0][atomicAdd(dirty_count[0], 1u)] = 4u * lane + j;
    }
    memoryBarrierShared();
    barrier();
  }
  // List sweeps: each relaxes its list and builds the next, until one changes nothing (or the
  // inner cap: the rest stays pending and the block flags itself).
  uint t = 0u;  // list sweeps done; list t & 1 is the current one
  for (; !settled && inner < pc.inner_sweeps; ++inner, ++t) {
    const uint cur = t & 1u, next = cur ^ 1u;
    const uint count = dirty_count[cur];
    if (count == 0u) {  // uniform: read by every lane after the barrier
      settled = true;
      break;
    }
    for (uint k = lane; k < count; k += LANES) {
      const uint local = dirty_list[cur][k];
      if (Relax(block_base + local)) {
        atomicOr(changed_bits[local >> 5u], 1u << (local & 31u));
        ListNeighbours(block_base + local, block, next);
      }
    }
    memoryBarrierShared();
    memoryBarrierImage();
    barrier();
    // Everyone has read list `cur` (and its count): clear it for list sweep t + 2.
    if (lane < RELAX_BLOCK / 32u) dirty_bits[cur][lane] = 0u;
    if (lane == 0u) dirty_count[cur] = 0u;
    memoryBarrierShared();
    barrier();
  }
  if (!settled) {
    settled = dirty_count[t & 1u] == 0u;
    const uint rest = lane < RELAX_BLOCK / 32u ? dirty_bits[t & 1u][lane] : 0u;
    if (rest != 0u) atomicOr(blocks[pc.pending_offset + block * (RELAX_BLOCK / 32u) + lane], rest);
  }
  const uint mine = (changed_bits[lane >> 3u] >> (4u * (lane & 7u))) & 0xfu;
  for (uint j = 0u; j < 4u; ++j) {
    if ((mine & (1u << j)) != 0u) FlagNeighbourBlocks(block_base + 4u * lane + j, block);
  }
  bool block_changed = false;
  for (uint w = 0u; w < RELAX_BLOCK / 32u; ++w) block_changed = block_changed || changed_bits[w] != 0u;
  if (lane == 0u && block_changed) {
    if (!settled) blocks[pc.changed_out + block] = 1u;
    atomicAdd(counters[pc.flag_index], 1u);
  }
}
