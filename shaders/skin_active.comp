#version 450
#extension GL_GOOGLE_include_directive : require
// Skin weights, step 2 bookkeeping: lists the blocks of 256 vertices the next relaxation sweep
// must visit: those the previous sweep flagged (a neighbouring vertex in another block changed,
// or the block itself had not settled). On the first sweep: every block except those whose vertices all carry the same seed code as
// every vertex of the neighbouring blocks (all seeds of one group, or all seeds of none): there
// every neighbour's distances plus an edge are no shorter than a vertex's own. Blocks elsewhere
// cannot change, so they are skipped. The list length is the x of the relaxation's indirect
// dispatch.
layout(local_size_x = 256) in;

layout(std430, binding = 0) readonly buffer BlockGraph { uint block_graph[]; };  // rows (blocks + 1), then neighbour blocks
layout(std430, binding = 1) buffer Blocks { uint blocks[]; };                    // changed flags (2 x blocks), active lists, seed codes
layout(std430, binding = 2) buffer Args { uint args[]; };                        // per chunk: indirect workgroup counts

#include "skin_active_push.h"  // pc: the push constants, declared once for the shader and its C++ pass

void main() {
  const uint i = gl_GlobalInvocationID.x;
  if (i >= pc.block_count) return;
  const uint b = pc.block_first + i;
  const uint r1 = block_graph[b + 1u];
  bool visit;
  if (pc.all != 0u) {
    const uint codes = blocks[pc.mask_offset + b];
    visit = bitCount(codes) != 1;
    for (uint r = block_graph[b]; r < r1 && !visit; ++r) {
      visit = blocks[pc.mask_offset + block_graph[pc.block_total + 1u + r]] != codes;
    }
  } else {
    visit = blocks[pc.changed_in + b] != 0u;
  }
  if (visit) blocks[pc.list_offset + atomicAdd(args[pc.length_index], 1u)] = b;
}
