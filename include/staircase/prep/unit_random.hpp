#pragma once
// A double uniform in [0, 1) from the top 53 bits of a 64-bit Mersenne twister draw. Done by hand,
// not by std::uniform_real_distribution (whose algorithm the standard leaves open), so that a
// seed gives the same sample with every standard library.
#include <random>

namespace staircase::prep {

inline double unit_random(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

}  // namespace staircase::prep
