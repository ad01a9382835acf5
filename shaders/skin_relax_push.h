// Push constants of shaders/skin_relax.comp (compute/rig/skin_weights_pass.cpp): see push_layout.h.
#ifndef HANDRIG_SKIN_RELAX_PUSH_H
#define HANDRIG_SKIN_RELAX_PUSH_H

#include "push_layout.h"

HANDRIG_PUSH_BEGIN(RelaxPush)
  uint count;           // vertices in this chunk
  uint first;           // the chunk's first vertex (a multiple of 256)
  uint edge_base;       // first edge of the Edges binding
  uint reach;           // distances above this stay unreached
  uint flag_index;      // counter to bump when a block changed
  uint changed_out;     // offset of this sweep's changed flags in Blocks
  uint list_offset;     // offset of this chunk's active list in Blocks
  uint length_index;    // index of its length in Args
  uint all;             // 1: sweep 0 (whole blocks first), else start from the pending vertices
  uint pending_offset;  // offset in Blocks of the pending bits (a bit per vertex, 8 words per block)
  uint inner_sweeps;    // inner sweeps of a block before the rest waits for the next sweep (>= 1)
HANDRIG_PUSH_END

#endif
