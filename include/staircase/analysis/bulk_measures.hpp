#pragma once
// Bulk values of a walled sample (theory 1.1, 9.7): walls order the grains next to them and change density
// and coordination by terms of order perimeter / area, so the study reports, next to whole-sample
// values, those of the grains whose centres lie farther than a margin (one largest diameter) from
// every wall. The bulk solid fraction is the volume of those grains over the volume of the inner
// region that holds their centres: grains cut by the region's edge are counted whole or not at all,
// which is unbiased on average. On periodic axes there is no wall and the region spans the cell.
#include <cstddef>

#include "staircase/analysis/coordination.hpp"
#include "staircase/state/system.hpp"

namespace staircase::analysis {

struct BulkMeasures {
  std::size_t grains = 0;        // grains in the bulk region
  double solid_fraction = 0.0;
  double z = 0.0;                // mean force-carrying contacts per bulk grain (rattlers count 0)
  double z_star = 0.0;           // the same over the bulk grains that are not rattlers
  double rattler_fraction = 0.0;
};

template <int D>
BulkMeasures bulk_measures(const state::System<D>& system, const Coordination& coordination, double margin);

}  // namespace staircase::analysis
