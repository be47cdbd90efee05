#pragma once
// The measurements of one state (theory 8) gathered in one place, for summary.json and curve.csv.
// Axis 1 (axial) is the last Cartesian axis (y in 2D, z in 3D); the deviator is q = sigma_1 -
// sigma_3 with sigma_3 the mean lateral stress; p = tr(sigma) / d. On a walled axis the stress
// is the wall stress (force over face length or area); on a periodic axis it is the Love-Weber
// stress. Compression positive.
#include "staircase/analysis/coordination.hpp"
#include "staircase/dynamics/equilibrium.hpp"
#include "staircase/state/system.hpp"

namespace staircase::analysis {

template <int D>
struct StateMeasures {
  double solid_fraction = 0.0;
  Coordination coordination;
  Mat<D> love_weber = Mat<D>::Zero();  // internal stress, contacts + kinetic
  Vec<D> axis_stress = Vec<D>::Zero(); // the stress on each axis as the boundary sees it
  Vec<D> strain = Vec<D>::Zero();      // shortening strains since cell.h_start
  double volumetric_strain = 0.0;
  double mean_stress = 0.0;            // p
  double deviator = 0.0;               // q
  double kinetic_energy = 0.0;         // grains (fluctuations), translations and rotations
  double elastic_energy = 0.0;
  dynamics::EquilibriumReport equilibrium;
};

template <int D>
StateMeasures<D> measure_state(state::System<D>& system, const dynamics::EquilibriumCriterion& criterion);

// Stiffness number of the contact law at pressure P (theory 9.3): K_N / P (2D linear), K_N / (P a)
// (3D linear), (E / ((1 - nu^2) P))^(2/3) (Hertz-Mindlin).
double stiffness_number(const contact::ContactModel& model, int dim, double pressure, double diameter);

}  // namespace staircase::analysis
