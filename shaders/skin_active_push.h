// Push constants of shaders/skin_active.comp (compute/rig/skin_weights_pass.cpp): see push_layout.h.
#ifndef HANDRIG_SKIN_ACTIVE_PUSH_H
#define HANDRIG_SKIN_ACTIVE_PUSH_H

#include "push_layout.h"

HANDRIG_PUSH_BEGIN(ActivePush)
  uint block_first;   // this chunk's first block
  uint block_count;   // its blocks
  uint block_total;   // blocks of the whole mesh (the row array's length - 1)
  uint all;           // 1: every block (first sweep)
  uint changed_in;    // offset of the previous sweep's flags in Blocks
  uint list_offset;   // offset of this chunk's active list
  uint length_index;  // index of its length in Args (x of the relaxation's indirect workgroup counts)
  uint mask_offset;   // offset of the per-block seed codes (skin_seed)
HANDRIG_PUSH_END

#endif
