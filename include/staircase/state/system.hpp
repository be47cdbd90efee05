#pragma once
// Everything a DEM run evolves: grains, cell (with its walls), contact model, candidate contacts with
// their history, and the energy ledger. The force kernel and the integrator are free functions on
// this aggregate so that the static solver can read the same state without the dynamics.
#include <array>
#include <cstdint>

#include "staircase/contact/contact_law.hpp"
#include "staircase/geometry/cell.hpp"
#include "staircase/geometry/particles.hpp"
#include "staircase/neighbor/contact_lists.hpp"
#include "staircase/neighbor/verlet_list.hpp"

namespace staircase::state {

// Energies exchanged since the ledger was reset [energy; per unit thickness in 2D].
struct EnergyLedger {
  double boundary_work = 0.0;        // work of the imposed stresses or strain rates on the cell/walls
  double damping_dissipation = 0.0;  // normal viscous damping of the contacts
  double friction_dissipation = 0.0; // Coulomb sliding, and the Mindlin rescaling of F_T
  double boundary_dissipation = 0.0; // viscous damping of the wall / cell motion
  double relaxation_dissipation = 0.0; // kinetic energy removed by a FIRE quench (preparation only)
};

template <int D>
struct System {
  geometry::Particles<D> particles;
  geometry::Cell<D> cell;
  contact::ContactModel contact;
  neighbor::PairList<D> pairs;
  neighbor::WallContactList<D> wall_contacts;
  neighbor::VerletList<D> neighbors;

  double time = 0.0;
  double time_step = 0.0;
  std::int64_t steps = 0;
  EnergyLedger energy;

  // Results of the last force evaluation.
  std::array<double, D> wall_force_lower{};  // normal force of the grains on the fixed wall of each axis
  std::array<double, D> wall_force_upper{};  // ... on the mobile wall (pushing outward: positive)
  Mat<D> stress = Mat<D>::Zero();            // Love-Weber stress (contacts + kinetic), when requested
  bool stress_current = false;

  static constexpr int dimension = D;
};

}  // namespace staircase::state
