#pragma once
// Consistency checks of a state::System<D> built from an experiment, before any work is done or any file is
// written: the readers check each value of a file on its own (a number, positive, finite), this
// checks the state as a whole. Throws core::InputError naming the source, the grain (by id and row) or
// the axis, the value found and what was expected:
//   - the cell: positive edges, rectangular when walled, positive volume (geometry::Cell::validate);
//   - every grain: finite position, velocity and spin, positive finite radius and mass;
//   - walled axes: each grain's centre strictly between the walls (a grain may overlap a wall by
//     less than its radius, never beyond), and the walls farther apart than the largest diameter;
//   - periodic axes: the cell at least twice the neighbour cutoff (largest diameter + skin) wide, so
//     that no grain meets its own image (the same rule the neighbour list enforces, checked here so
//     that the run fails before writing anything).
#include <string>

#include "staircase/state/system.hpp"

namespace staircase::io {

template <int D>
void validate_system(const state::System<D>& system, const std::string& source);

}  // namespace staircase::io
