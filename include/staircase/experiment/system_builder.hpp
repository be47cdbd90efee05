#pragma once
// From an experiment's configuration to a ready state::System<D>: the grains (a generated random gas, or
// a sample or LAMMPS data file), the contact model, the boundary inertia and the time step.
#include <string>

#include "staircase/io/config.hpp"
#include "staircase/state/system.hpp"

namespace staircase::experiment {

template <int D>
state::System<D> build_system(const io::Config& config);

// Contact model of the experiment (theory 1.1, 1.2 defaults per dimension).
contact::ContactModel contact_model_from(const io::Config& config);

// Overlap at which the law's elastic force equals P a^(d-1): the typical deflection of a contact
// at the experiment's pressure, used for the time step of a non-linear law and for the wall and
// cell damping.
double reference_overlap(const contact::ContactModel& model, int dim, double pressure, double diameter);

// Mass and damping of every mobile wall or cell component: the mass in units of one layer of grains
// (m_mean N^((d-1)/d)), the damping a fraction of critical for the sample stiffness K_N N^((d-2)/d),
// K_N taken at the reference overlap of the pressure.
template <int D>
void set_boundary_inertia(state::System<D>& system, double mass_factor, double damping_ratio, double pressure);
// The damping alone, for the masses the boundaries have: a fraction of critical for the sample stiffness.
template <int D>
void set_boundary_damping(state::System<D>& system, double damping_ratio, double pressure);

// Mean grain mass, the m of the inertial number (theory 9.2).
template <int D>
double mean_grain_mass(const state::System<D>& system);

// Largest diameter of the grains (or sample.diameter when there are none).
template <int D>
double largest_diameter(const state::System<D>& system);

}  // namespace staircase::experiment
