// Deterministic random numbers for the generator: the same seed gives the same hand on every
// platform and thread count (std:: distributions are implementation-defined, so they are avoided).
#pragma once

#include <cmath>
#include <cstdint>

namespace handrig::synth {

// SplitMix64 (Steele, Lea, Flood 2014): a tiny, well-mixed 64-bit generator.
inline uint64_t SplitMix64(uint64_t& state) {
  uint64_t z = (state += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

// A stateless hash of (stream, index): per-vertex randomness that does not depend on the order
// in which threads visit vertices.
inline uint64_t HashIndex(uint64_t stream, uint64_t index) {
  uint64_t state = stream ^ (index * 0xD1B54A32D192ED03ull);
  return SplitMix64(state);
}

// Uniform in [0, 1) from the top 53 bits.
inline double ToUnit(uint64_t bits) { return static_cast<double>(bits >> 11) * 0x1.0p-53; }

class Random {
 public:
  explicit Random(uint64_t seed) : state_(seed) {}
  uint64_t Next() { return SplitMix64(state_); }
  double Uniform() { return ToUnit(Next()); }                             // [0, 1)
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }
  // Standard normal by Box-Muller (one value per call; simple over fast).
  double Gaussian() {
    const double u1 = 1.0 - Uniform();  // (0, 1]: log is finite
    const double u2 = Uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
  }

 private:
  uint64_t state_;
};

// Independent streams derived from the user's seed, one per use, so changing how many numbers
// one stage draws never changes another stage.
enum class Stream : uint64_t { Pose = 1, Noise = 2, Orientation = 3, SecondHand = 4, Bones = 5 };
inline uint64_t StreamSeed(uint64_t seed, Stream s) {
  uint64_t state = seed ^ (static_cast<uint64_t>(s) * 0xA0761D6478BD642Full);
  return SplitMix64(state);
}

}  // namespace handrig::synth
