#pragma once
// Randomized tests print their seed and take another one from STAIRCASE_TEST_SEED, so that a
// failure can be replayed and other seeds tried without recompiling.
#include <cstdint>
#include <cstdio>
#include <cstdlib>

namespace staircase::scenarios {

inline std::uint64_t test_seed(std::uint64_t fallback) {
  const char* env = std::getenv("STAIRCASE_TEST_SEED");
  const std::uint64_t seed = env ? std::strtoull(env, nullptr, 10) : fallback;
  std::printf("  seed %llu (set STAIRCASE_TEST_SEED to change it)\n", static_cast<unsigned long long>(seed));
  return seed;
}

}  // namespace staircase::scenarios
