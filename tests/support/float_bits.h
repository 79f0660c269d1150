// A float's bit pattern and back, for tests that walk or compare floats bit for bit.
#pragma once

#include <cstdint>
#include <cstring>

namespace symx::testing {

inline float FromBits(uint32_t u) {
  float f;
  std::memcpy(&f, &u, sizeof f);
  return f;
}

inline uint32_t Bits(float f) {
  uint32_t u;
  std::memcpy(&u, &f, sizeof u);
  return u;
}

}  // namespace symx::testing
