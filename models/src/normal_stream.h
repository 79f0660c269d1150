// The trainer's random streams: independent SplitMix64 streams per model seed
// and standard normal numbers drawn from them.
#pragma once

#include <cmath>
#include <cstdint>

#include "symx/envs/seeding.h"

namespace symx {

// Independent streams of one model seed: 1 = initial weights, 2 = action noise.
inline uint64_t StreamSeed(uint64_t seed, uint64_t stream) {
  SplitMix64 mix(seed * 0x9E3779B97F4A7C15ULL + stream * 0xC2B2AE3D27D4EB4FULL + 0x165667B19E3779F9ULL);
  mix.Next();
  return mix.Next();
}

// Standard normal numbers from SplitMix64 by Box-Muller (pairs, cached).
class NormalStream {
 public:
  explicit NormalStream(uint64_t seed) : rng_(seed) {}
  double Next() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    constexpr double kPi = 3.14159265358979323846;
    const double u1 = 1.0 - rng_.Uniform();  // (0, 1]
    const double u2 = rng_.Uniform();
    const double r = std::sqrt(-2.0 * std::log(u1));
    spare_ = r * std::sin(2.0 * kPi * u2);
    has_spare_ = true;
    return r * std::cos(2.0 * kPi * u2);
  }

 private:
  SplitMix64 rng_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

}  // namespace symx
