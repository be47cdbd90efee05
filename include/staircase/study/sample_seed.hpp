#pragma once
// The seed of sample k of an ensemble, from the ensemble's base seed (sample.seed) and k alone, so
// that any sample can be made again by hand (`staircase run --set sample.seed=SEED`) and ensembles
// of other base seeds share no sample. It is the (k+1)-th output of the SplitMix64 generator
// (Steele, Lea and Flood 2014) started at the base seed, without its lowest bit so that it stays a
// non-negative 63-bit integer (sample.seed is non-negative):
//   x = base + (k + 1) * 0x9E3779B97F4A7C15          (mod 2^64)
//   z = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9;  z = (z ^ (z >> 27)) * 0x94D049BB133111EB;  z ^= z >> 31
//   seed_k = z >> 1
// The mixing is a bijection of 64-bit words, so two indices give the same seed only if their z
// differ in the lowest bit alone (chance about K^2 / 2^64).
#include <cstdint>

namespace staircase::study {

constexpr std::uint64_t sample_seed(std::uint64_t base_seed, std::uint64_t index) {
  std::uint64_t z = base_seed + (index + 1) * 0x9E3779B97F4A7C15ULL;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  z ^= z >> 31;
  return z >> 1;
}

}  // namespace staircase::study
