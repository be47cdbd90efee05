#pragma once
// The energy ledger of the SEM path (theory 13.5: work of the external load = elastic energy
// change + frictional dissipation, statics having no kinetic energy and no dashpots).
//
// The path is a chain of moves: the linear step of a segment, U -> U + du, with the wall loads
// changing linearly with q along it, and the Newton corrections, at constant load. Per move A -> B:
//   boundary work      W = -sum_walls int sigma_k A_k dL_k; sigma_k and the face area A_k are both
//                      linear along the move, their product quadratic: Simpson's rule is exact.
//   elastic energy     a state function of the network, sum over closed contacts of
//                      int F_el d(h - h_p) + F_T^2 / (2 K_T)  (1/2 K_N (h - h_p)^2 for the linear law).
//   friction           sliding contacts: the work of the contact force on the plastic part of the
//                      relative displacement, -F_T du_T^p + F_N dh_p, with the mean force of the move
//                      (exact for the linear law, whose forces are linear along the move) and
//                      du_T^p = du_T - du_T^e, du_T^e = -dF_T / K_T. du_T is the tangential increment
//                      the path follower applied (in the geometry at the start of the move).
//   status changes     the energy a contact loses when its status changes between moves (a force
//                      clipped onto the cone, a contact opened with a residual force) is dissipated:
//                      booked into friction_dissipation, and reported apart as `released`.
// The residual W - dE - D is not zero by construction: W comes from the loads on the walls, dE and
// D from the contact states. Per move it is the work of the out-of-balance forces (trapezoid rule)
// plus terms of the discrete kinematics (the tangential increment taken in the geometry at the
// start of the move). The out-of-balance force a linear step leaves is of first order in it, the
// tangent being held over a segment, so each move leaves a residual of second order and the path
// one that falls like the step length; on the first segment the out-of-balance forces of the
// prepared DEM state (in equilibrium to its tolerance only) work too, and at the default tolerance
// the corrections' own residual forces set a floor. With the equilibrium corrections
// (equilibrium_correction.hpp) each step is booked from one equilibrium state to the next
// (begin_step, end_step) and only the third-order work along its chord is left: the path's residual
// falls like the square of the step, to round-off with the steps cut to a budget. Measured in
// docs/theory.md 13.5, 13.5.1 and tests/validation/sem/sem_energy_test.cpp.
#include <functional>
#include <vector>

#include "staircase/sem/stiffness_matrix.hpp"

namespace staircase::sem {

struct EnergyBalance {
  double boundary_work = 0.0;         // work of the wall loads on the sample since the start [energy]
  double elastic_energy = 0.0;        // stored in the contact springs now [energy]
  double elastic_change = 0.0;        // elastic_energy less its value at the start [energy]
  double friction_dissipation = 0.0;  // plastic work of sliding, plus `released` [energy]
  double released = 0.0;              // part of friction_dissipation lost at status changes [energy]
  double residual = 0.0;              // boundary_work - elastic_change - friction_dissipation [energy]
};

// Elastic energy of the closed contacts of the network in the current configuration of s.
double network_elastic_energy(const state::System<2>& system, const ContactNetwork<2>& network);

class EnergyLedger {
 public:
  // The reference state: the start of the path.
  void start(const state::System<2>& system, const ContactNetwork<2>& network);
  // Before a move: the forces and the wall loads of state A (the applied wall stresses sigma_x, sigma_y).
  void before_move(const state::System<2>& system, const ContactNetwork<2>& network, const Vec<2>& wall_stress);
  // After it: du_t the tangential increments the move applied per contact, wall_stress the applied
  // stresses at B (the load moves linearly from A's to B's).
  void after_move(const state::System<2>& system, const ContactNetwork<2>& network, const std::vector<double>& du_t,
                  const Vec<2>& wall_stress);
  // A linear step and the corrections that bring it back to equilibrium, booked as one move from
  // the equilibrium state before the step (the first before_move after begin_step) to the one after
  // the corrections (end_step, wall_stress the applied stresses there). Each move between starts
  // from the step's start (equilibrium_correction.hpp): the last one's tangential increments are
  // the step's. The intermediate states of a step are out of balance, so the trapezoid rule over
  // separate moves would book the work of their out-of-balance forces, a residual of second order
  // per step; between two equilibrium states the generalized forces of the contacts equal the wall
  // loads at both ends, and the trapezoid rule over the chord leaves third order only
  // (docs/theory.md 13.5).
  void begin_step();
  void end_step(const state::System<2>& system, const ContactNetwork<2>& network, const Vec<2>& wall_stress);
  // The last move (or step) booked: its boundary work and its own residual, W - dE - D.
  struct MoveBalance {
    double work = 0.0, residual = 0.0, elastic_energy = 0.0;  // elastic_energy: at its end
  };
  const MoveBalance& last_move() const { return last_move_; }
  // The balance in the current state (energy changes since the last move booked as released).
  EnergyBalance balance(const state::System<2>& system, const ContactNetwork<2>& network);

  // The state of a closed contact that the ledger compares across a move (the path follower's K_T of
  // a move is that of its start).
  struct ContactState {
    double normal_force, tangential_force, plastic_overlap, tangential_stiffness;
  };
  // The states of the closed contacts of the network, and their elastic energy. overlaps, when
  // given, returns the overlaps h of the current configuration, one per contact (a cache of the
  // caller's that contact_geometry filled: the ledger then computes no geometry of its own).
  using OverlapSource = std::function<const double*()>;
  static double snapshot(const state::System<2>& system, const ContactNetwork<2>& network,
                         std::vector<ContactState>& states, const OverlapSource& overlaps = {});
  void use_overlaps(OverlapSource overlaps) { overlaps_ = std::move(overlaps); }

 private:
  void book_status_changes(double energy_now);
  void book_move(const state::System<2>& system, const ContactNetwork<2>& network, const std::vector<double>& du_t,
                 const Vec<2>& wall_stress);

  OverlapSource overlaps_;
  double start_energy_ = 0.0;
  double tracked_energy_ = 0.0;  // the elastic energy the ledger accounts for (after the last move)
  double work_ = 0.0, plastic_work_ = 0.0, released_ = 0.0;
  std::vector<ContactState> before_, after_;
  MoveBalance last_move_;
  bool in_step_ = false, step_started_ = false;  // between begin_step and end_step; A recorded
  std::vector<double> step_du_t_;                // the tangential increments of the step (its last move)
  Vec<2> stress_before_ = Vec<2>::Zero(), area_before_ = Vec<2>::Zero(), length_before_ = Vec<2>::Zero();
};

}  // namespace staircase::sem
