// Scanner noise: every vertex moves along its normal by a Gaussian amount, as a structured-light
// or laser scanner's depth error does.
#pragma once

#include <cstdint>
#include <vector>

#include "core/mesh.h"

namespace handrig::synth {

// Displaces vertex i by sigma_mm * N(0, 1) along its normal; the normal draw for vertex i depends
// only on (seed, i).
void AddNormalNoise(io::Mesh& mesh, double sigma_mm, uint64_t seed);

}  // namespace handrig::synth
