// The one random generator of mjbench: explicitly seeded, identical on every platform.
//
// std::uniform_*_distribution are implementation-defined, so draws are mapped from the raw
// 64-bit engine output here instead; the same seed gives the same numbers everywhere.
#pragma once

#include <cstdint>
#include <random>

namespace mjbench::sim {

// splitmix64's finaliser: a well-mixed 64-bit hash of a 64-bit value (for deriving seeds).
inline uint64_t SplitMix64(uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

class Rng {
 public:
  explicit Rng(uint64_t seed) : engine_(seed) {}

  uint64_t Next() { return engine_(); }
  // Uniform in [0, 1) with 53 random bits.
  double Uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }
  // Uniform integer in [0, n); n > 0.
  uint64_t Below(uint64_t n) { return static_cast<uint64_t>(Uniform() * static_cast<double>(n)) % n; }
  // A child seed for an independent stream (for example the planner's).
  uint64_t Fork() { return engine_() ^ 0x9E3779B97F4A7C15ull; }

 private:
  std::mt19937_64 engine_;
};

}  // namespace mjbench::sim
