#pragma once
// test.unload_at: where a loading test reverses its load (values of q/P, or axial strains).
#include <vector>

#include "staircase/io/config.hpp"

namespace staircase::experiment {

// Comma-separated positive numbers in ascending order; throws core::InputError naming the bad item,
// or when points are given without a positive test.unload_by.
std::vector<double> unload_points(const io::Config& config);

}  // namespace staircase::experiment
