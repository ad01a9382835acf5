// The model the play, serve and CAN tests stream: the tests' cached 20k-vertex hand, rigged on
// the CPU (2 threads) from its truth landmarks and written as a .glb.
#pragma once

#include <string>

#include "compute/rig/rig.h"
#include "io/gltf/hand_model_glb.h"
#include "tests/rig_test_hands.h"

namespace handrig::test {

inline void WriteTestModel(const std::string& path) {
  const synth::GeneratedHand& g = CachedHand(20'000);
  RigHandOptions o;
  o.threads = 2;
  io::WriteHandModelGlb(path, RigHand(nullptr, g.mesh, *g.truth, o).model);
}

}  // namespace handrig::test
