#pragma once
// A granular gas: grains placed at random without overlap (random sequential addition, largest
// first) in a square (2D) or cubic (3D) cell whose size gives the requested solid fraction. The
// random numbers come from a 64-bit Mersenne twister turned into doubles by bit manipulation, not
// by std::uniform_real_distribution, so a seed gives the same gas with every standard library.
#include <cstdint>

#include "staircase/state/system.hpp"

namespace staircase::prep {

struct GasDef {
  std::size_t grains = 0;
  double largest_diameter = 1.0;  // a
  double diameter_ratio = 0.5;    // smallest / largest; diameters uniform in [ratio a, a]
  double density = 1.0;
  double solid_fraction = 0.5;
  bool periodic = false;          // periodic cell, or walls on every axis
  std::uint64_t seed = 1;
};

// Fills particles and cell (geometry only; contact model and drivers are the caller's).
// Throws core::InputError when the gas is too dense to place.
template <int D>
void place_random_gas(const GasDef& def, state::System<D>& system);

}  // namespace staircase::prep
