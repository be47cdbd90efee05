#include "staircase/sem/equilibrium_correction.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace staircase::sem {

CorrectionOutcome restore_equilibrium(const CorrectionHooks& hooks, const CorrectionDef& def, Eigen::VectorXd& increment) {
  CorrectionOutcome out;
  Eigen::VectorXd r = hooks.out_of_balance();
  out.residual = hooks.largest(r);
  double previous = std::numeric_limits<double>::infinity();
  while (out.residual > def.target && out.iterations < def.max_iterations) {
    // Linear convergence falls by the contraction rate per iteration; once rounding dominates the
    // out-of-balance force wanders at its floor instead, and a further solve buys nothing.
    if (!(out.residual < 0.5 * previous)) break;
    const Eigen::VectorXd delta = hooks.solve(r);
    if (!delta.allFinite()) break;
    increment += delta;
    hooks.move_to(increment);
    ++out.iterations;
    previous = out.residual;
    r = hooks.out_of_balance();
    out.residual = hooks.largest(r);
    if (!(out.residual <= previous)) {  // a tangent too far from the true one: the correction is undone
      increment -= delta;
      hooks.move_to(increment);
      out.residual = previous;
      break;
    }
  }
  out.converged = out.residual <= def.target;
  return out;
}

double rounding_floor(double largest_coordinate, double normal_stiffness, double unit_force) {
  // One overlap rounds by eps |x|, its force by K_N eps |x|; a grain sums a few contacts.
  constexpr double kContactsPerGrain = 4.0;
  return kContactsPerGrain * std::numeric_limits<double>::epsilon() * largest_coordinate * normal_stiffness / unit_force;
}

void ChordStepControl::update(double dq, double work, double residual, double rounding) {
  // The residual of a short step is rounding: it says nothing of C, and taken for the chord's error
  // it would shrink the steps without end. So C is measured on the long steps only (those before
  // the limit applies, and any whose error grew past the rounding), and the largest is kept: C
  // grows along the path as the packing softens.
  if (!(std::abs(residual) > rounding) || !(std::abs(work) > 0.0) || !(dq > 0.0)) return;
  coefficient_ = std::max(coefficient_, std::abs(residual) / (std::abs(work) * dq * dq));
}

double ChordStepControl::limit() const {
  constexpr double kSafety = 0.8;  // C varies from step to step
  if (!(coefficient_ > 0.0)) return std::numeric_limits<double>::infinity();
  // Towards q1 the compliance diverges, C with its square: the steps are not cut below a fraction of
  // the first limit (there the budget is exceeded rather than the path's cost multiplied).
  return kSafety * std::sqrt(budget_ / std::min(coefficient_, kMaxGrowth * initial_coefficient_));
}

void StepStart::save(const state::System<2>& s, const ContactNetwork<2>& net) {
  x_ = s.particles.x;
  angle_ = s.particles.angle;
  h_ = s.cell.h;
  tangential_force_ = net.tangential_force;
  plastic_overlap_ = net.plastic_overlap;
}

void StepStart::restore(state::System<2>& s, ContactNetwork<2>& net) const {
  s.particles.x = x_;
  s.particles.angle = angle_;
  s.cell.h = h_;
  net.tangential_force = tangential_force_;
  net.plastic_overlap = plastic_overlap_;
}

}  // namespace staircase::sem
