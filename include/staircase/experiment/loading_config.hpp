#pragma once
// The loading tests (loading::SicDef, loading::SrcDef) from the experiment keys of [test], in the
// units of the sample: loads given over P times P, the strain rate of test.inertial_number.
#include <vector>

#include "staircase/dynamics/equilibrium.hpp"
#include "staircase/io/config.hpp"
#include "staircase/loading/biaxial_sic.hpp"
#include "staircase/loading/triaxial_src.hpp"
#include "staircase/state/system.hpp"

namespace staircase::experiment {

// unload_at: the reversal points of test.unload_at, over P (unload_points.hpp).
loading::SicDef sic_definition(const io::Config& config, const dynamics::EquilibriumCriterion& criterion,
                               const std::vector<double>& unload_at);

template <int D>
loading::SrcDef src_definition(const io::Config& config, const state::System<D>& system,
                               const dynamics::EquilibriumCriterion& criterion, const std::vector<double>& unload_at);

// The strain rate of test.strain_rate, or of test.inertial_number (I = rate sqrt(m / P) in 2D,
// rate sqrt(m / (a P)) in 3D, m the mean grain mass, a the largest diameter).
template <int D>
double src_strain_rate(const io::Config& config, const state::System<D>& system);

// The inertial number of a strain rate on this sample (the inverse of src_strain_rate).
template <int D>
double inertial_number_of(const state::System<D>& system, double strain_rate, double pressure);

}  // namespace staircase::experiment
