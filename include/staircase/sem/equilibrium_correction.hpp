#pragma once
// Equilibrium restored after each linear step of the SEM path (theory 10.3: the path is a sequence of
// equilibrium states; its energy balance at round-off). docs/theory.md 13.5.1.
//
// A linear step U -> U + K^-1 dF_ext dq is exact only for the tangent of its start: on the updated
// geometry (the normals turned, the levers changed) and with the tangent the solver holds (its
// factorized K0 keeps the geometric terms of its own state, up to 64 events old) it leaves
// out-of-balance forces r of first order in the step. Modified Newton corrections with that same
// factorization (no new factorization, one solve each; the statuses those of the step) remove them:
// dU += K^-1 r. They converge linearly, at the rate of |I - K0^-1 K|, measured about 1e-4: one or
// two corrections reach the floor that rounding sets.
//
// Each iterate is the whole increment of the step applied from the step's start (StepStart), not
// a further move from the previous iterate, as a return mapping starts from the last converged
// state: the incremental laws of the tangential forces are path dependent (sliding, and the
// geometric terms: K is not symmetric), so a path through the out-of-balance intermediate state
// would differ from the chord between the two equilibrium states by a work of second order,
// du . (K - K^T) . dU_correction / 2, which the energy balance would show.
//
// The floor: a contact force K_N h is computed from an overlap h = R_i + R_j - |x_j - x_i|, a
// difference of numbers of the order of the coordinates; its rounding, eps |x|, is a fraction
// eps |x| / h of the overlap (1e-11 for kappa = 1e5 and |x| = 10 diameters). The out-of-balance
// force cannot be brought below that fraction of the contact forces: rounding_floor() bounds it,
// and the corrections stop there, or when the out-of-balance force stops falling.
#include <functional>
#include <vector>

#include <Eigen/Core>

#include "staircase/sem/contact_network.hpp"

namespace staircase::sem {

struct CorrectionDef {
  double target = 0.0;      // largest out-of-balance force to reach (in the units of `largest`)
  int max_iterations = 12;  // corrections at most (each one solve)
};

struct CorrectionOutcome {
  int iterations = 0;      // corrections applied
  double residual = 0.0;   // largest out-of-balance force left (units of `largest`)
  bool converged = false;  // residual <= target (false: rounding, or the iterations, stopped it first)
};

// What the corrections act on: the path follower's state, its solver and its moves.
struct CorrectionHooks {
  std::function<Eigen::VectorXd()> out_of_balance;               // r = F_int - F_ext in the current state
  std::function<double(const Eigen::VectorXd&)> largest;         // the largest component of r, scaled
  std::function<Eigen::VectorXd(const Eigen::VectorXd&)> solve;  // K^-1 r with the held factorization
  std::function<void(const Eigen::VectorXd&)> move_to;           // the state: the step's start moved by this increment
};

// Corrections from the current state, the step's start moved by `increment` (updated in place):
// increment += K^-1 r (the sign of out_of_balance: K dU = -dF_int), until the largest out-of-balance
// force is at most def.target, or it falls by less than half in an iteration (the rounding floor,
// or a tangent too far from the true one), or def.max_iterations are spent. A correction that
// raises the out-of-balance force is undone.
CorrectionOutcome restore_equilibrium(const CorrectionHooks& hooks, const CorrectionDef& def, Eigen::VectorXd& increment);

// The out-of-balance force that the rounding of the overlaps leaves, in units of unit_force (P a
// for grains): largest_coordinate the largest |x| of the sample, normal_stiffness the largest K_N.
double rounding_floor(double largest_coordinate, double normal_stiffness, double unit_force);

// The length of the steps, bounded so that the energy balance of the path holds to round-off. The
// step's chord (the straight move between two equilibrium states in DOF space) leaves the curved
// equilibrium path by a deviation of second order in the step, along which the out-of-balance
// forces work: r(s) = -s (1 - s) N(dU, dU) / 2, N the second derivative of the internal forces (the
// turn of the normals), so the step's own residual is N(dU, dU) . dU / 12, of third order, a
// fraction C dq^2 of the step's work; the path's residual falls like dq^2 (measured ratio 15 to 19
// for steps 4 times shorter). C is measured on the steps long enough for their residual to stand
// out of the rounding of the energies, and the steps are kept below sqrt(budget / C), so that each
// step's residual stays below about `budget` times its work.
class ChordStepControl {
 public:
  // initial_coefficient: C before any step is measured (the first steps would otherwise go unbounded).
  ChordStepControl(double budget, double initial_coefficient)
      : budget_(budget), initial_coefficient_(initial_coefficient), coefficient_(initial_coefficient) {}
  // After a step of length dq (in q) that did `work` with residual `residual`; rounding: the
  // rounding of the step's energies, below which a residual is noise.
  void update(double dq, double work, double residual, double rounding);
  // The longest next step.
  double limit() const;

 private:
  static constexpr double kMaxGrowth = 1e3;  // C used at most this many times the initial one (steps 1/32)
  double budget_, initial_coefficient_;
  double coefficient_;  // C, the step's residual over its work and dq^2
};

// The state that a step starts from and that its corrections return to: what a move of the path
// follower changes (positions, angles, wall positions, the tangential forces and plastic overlaps
// of the contacts); the statuses hold during a step.
class StepStart {
 public:
  void save(const state::System<2>& system, const ContactNetwork<2>& network);
  void restore(state::System<2>& system, ContactNetwork<2>& network) const;

 private:
  std::array<std::vector<double>, 2> x_;
  std::vector<double> angle_, tangential_force_, plastic_overlap_;
  Mat<2> h_ = Mat<2>::Identity();
};

}  // namespace staircase::sem
