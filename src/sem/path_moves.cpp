#include "path_follower.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace staircase::sem::detail {

// Moves the DOFs by du and updates the forces by the incremental laws of the statuses; the load
// changes by dq along the move (the energy ledger integrates its work).
void PathFollower::move(const Eigen::VectorXd& du, double dq) {
  ledger_.before_move(s_, net_, applied_stress());
  std::vector<double> dn, dt;
  contact_increments(du, dn, dt);
  std::vector<double> overlap_before(net_.size()), force_before(net_.size());
  for (std::size_t c = 0; c < net_.size(); ++c) {
    const auto g = geometry(c);
    overlap_before[c] = g.overlap;
    force_before[c] = normal_force(s_, net_, c, g);
  }
  const Eigen::VectorXd positions_before = def_.equilibrium_correction ? dof_positions() : Eigen::VectorXd();
  auto& p = s_.particles;
  for (std::size_t g = 0; g < p.size(); ++g) {
    if (!net_.in_network[g]) continue;  // pinned (pin_departed_grains): du is zero there, to rounding
    if (const int tr = net_.dofs.translation[g]; tr >= 0) {
      p.x[0][g] += du[tr];
      p.x[1][g] += du[tr + 1];
    }
    if (const int rot = net_.dofs.rotation[g]; rot >= 0) p.angle[g] += du[rot];
  }
  for (int k = 0; k < 2; ++k)
    if (net_.dofs.wall[k] >= 0) s_.cell.h(k, k) += du[net_.dofs.wall[k]];
  geometry_valid_ = false;
  if (def_.equilibrium_correction) midpoint_increments(du, positions_before, dn, dt);
  for (std::size_t c = 0; c < net_.size(); ++c) {
    if (net_.status[c] == ContactStatus::open) {
      // Associated: an open contact stays at the apex, its separation plastic dilation (status_check).
      if (associated()) net_.plastic_overlap[c] = geometry(c).overlap;
      continue;
    }
    const double mu = net_.friction[c];
    const auto g = geometry(c);
    const auto k = contact_stiffness(s_, net_, c, overlap_before[c]);
    if (net_.status[c] == ContactStatus::sticking) {
      net_.tangential_force[c] -= k.tangential * dt[c];
      continue;
    }
    const double smu = net_.slide_sign[c] * mu;
    if (def_.parts.sliding_rule == SlidingRule::associated && mu > 0.0) {
      // dF_N = -k_a (du_N + s mu du_T); the elastic overlap follows it, the rest is dilation.
      const double ka = k.normal * k.tangential / (k.tangential + mu * mu * k.normal);
      const double df_n = -ka * (dn[c] + smu * dt[c]);
      net_.plastic_overlap[c] += (g.overlap - overlap_before[c]) - df_n / k.normal;
    }
    net_.tangential_force[c] = smu * normal_force(s_, net_, c, g);  // h_p just updated: F_el(h - h_p)
  }
  ledger_.after_move(s_, net_, dt, applied_stress() + Vec<2>(0.0, dq));
}

// The positions of the translation and wall DOFs (the rotations: zero, the disks' geometry does not
// depend on their angles).
Eigen::VectorXd PathFollower::dof_positions() const {
  Eigen::VectorXd x = Eigen::VectorXd::Zero(net_.dofs.size);
  for (std::size_t g = 0; g < s_.particles.size(); ++g)
    if (const int tr = net_.dofs.translation[g]; tr >= 0) {
      x[tr] = s_.particles.x[0][g];
      x[tr + 1] = s_.particles.x[1][g];
    }
  for (int k = 0; k < 2; ++k)
    if (net_.dofs.wall[k] >= 0) x[net_.dofs.wall[k]] = s_.cell.h(k, k);
  return x;
}

// The contact increments of a move integrated by the trapezoid rule over its geometry: dn, dt
// computed in the geometry of the start (A) become the mean of the increments in the geometries
// of A and B, with the displacement as realized (positions_before: dof_positions() at A). The
// geometry of A alone leaves an error of second order in the move, F_T (du_T(B) - du_T(A)) / 2,
// in the energy balance (docs/theory.md 13.5); the increments added to the coordinates round, by
// 1e-8 of a move's own work.
void PathFollower::midpoint_increments(const Eigen::VectorXd& du, const Eigen::VectorXd& positions_before, std::vector<double>& dn,
                         std::vector<double>& dt) const {
  // dU realized = du + e; the mean of the two geometries applied to du, the rounding e in B's.
  Eigen::VectorXd realized = dof_positions() - positions_before;
  for (std::size_t g = 0; g < s_.particles.size(); ++g)
    if (const int rot = net_.dofs.rotation[g]; rot >= 0) realized[rot] = du[rot];
  std::vector<double> dn_b, dt_b;
  contact_increments(2.0 * realized - du, dn_b, dt_b);
  for (std::size_t c = 0; c < dn.size(); ++c) {
    dn[c] = 0.5 * (dn[c] + dn_b[c]);
    dt[c] = 0.5 * (dt[c] + dt_b[c]);
  }
}

// out_of_balance() of the current state, read from the geometry cache (the same arithmetic).
Eigen::VectorXd PathFollower::out_of_balance_now() const {
  Eigen::VectorXd r = Eigen::VectorXd::Zero(net_.dofs.size);
  for (std::size_t c = 0; c < net_.size(); ++c) {
    if (net_.status[c] == ContactStatus::open) continue;
    const auto& g = geometry(c);
    const Vec<2> t(-g.normal[1], g.normal[0]);
    const Vec<2> force = normal_force(s_, net_, c, g) * g.normal + net_.tangential_force[c] * t;
    for_each_contact_term(net_, c, g, [&](int dof, const Vec<2>& coefficient) { r[dof] += coefficient.dot(force); });
  }
  const Vec<2> stress = applied_stress();
  for (int k = 0; k < 2; ++k)
    if (net_.dofs.wall[k] >= 0) r[net_.dofs.wall[k]] -= stress[k] * s_.cell.face_area(k);
  return r;
}

double PathFollower::largest_out_of_balance(const Eigen::VectorXd& r) const {
  const double unit_force = def_.pressure * diameter_;
  double worst = 0.0;
  for (std::size_t g = 0; g < s_.particles.size(); ++g) {
    if (const int tr = net_.dofs.translation[g]; tr >= 0)
      worst = std::max(worst, std::hypot(r[tr], r[tr + 1]) / unit_force);
    if (const int rot = net_.dofs.rotation[g]; rot >= 0) worst = std::max(worst, std::abs(r[rot]) / (unit_force * diameter_));
  }
  for (int k = 0; k < 2; ++k)
    if (net_.dofs.wall[k] >= 0) worst = std::max(worst, std::abs(r[net_.dofs.wall[k]]) / (def_.pressure * s_.cell.face_area(k)));
  return worst;
}

// Newton corrections with the tangent of the segment: the finite step leaves out-of-balance forces
// of second order (the normals turned, the levers changed); the load is the new one. Between
// records a residual of a tenth of the tolerance is left (it is of relative order 1e-6 of the
// forces and does not move the events); recorded states are corrected to 1e-3 of it.
void PathFollower::correct(bool at_record) {
  if (def_.equilibrium_correction) return restore();
  const double allowed = (at_record ? 1e-3 : 1e-1) * def_.tolerance;
  for (int iteration = 0; iteration < 4; ++iteration) {
    const Eigen::VectorXd r = out_of_balance_now();
    residual_ = largest_out_of_balance(r);
    if (residual_ < allowed) return;
    const Eigen::VectorXd delta = solver_.solve(r);
    if (!delta.allFinite()) return;
    move(delta);
    ++corrections_;
  }
  residual_ = largest_out_of_balance(out_of_balance_now());
}

// The rounding of the elastic energy E of the network: each contact's, F_N h / 2, is computed
// from an overlap h rounded by eps a (the branch vector of two grains, a long), F_N eps a, a
// fraction 2 eps a / h of it: about 2 eps (a / h_mean) E in all, one sign taken for the bound.
double PathFollower::energy_rounding(double elastic_energy) const {
  return 2.0 * std::numeric_limits<double>::epsilon() * diameter_ / mean_overlap_ * std::abs(elastic_energy);
}

// A step from the current state by the increment the path follower is about to move it by
// (restore() corrects that increment).
// opening: the contact that the step's event opens (net_.size(): none).
void PathFollower::begin_step(const Eigen::VectorXd& increment, std::size_t opening) {
  step_start_.save(s_, net_);
  step_increment_ = increment;
  opening_contact_ = opening;
  ledger_.begin_step();
}

// The step ends where the predicted normal force of the contact it opens is zero; the corrections
// move it by their own small amount, to either side. On the tension side the contact's force is
// clipped to zero while K still has its stiffness, and the modified Newton iteration stalls (at
// 1e-8 to 1e-6 P a, measured). So during the step's corrections that contact carries the tension
// of its spring, K_N (h - h_p) (and s mu times it, sliding): the forces stay smooth, the
// corrections converge, and the event opens it at a force of the order of the corrections', which
// the equilibration after the event removes (equilibrate_statuses).
void PathFollower::add_opening_tension(Eigen::VectorXd& r) const {
  const std::size_t c = opening_contact_;
  if (c >= net_.size() || net_.status[c] == ContactStatus::open) return;
  const auto& g = geometry(c);
  const double stretch = g.overlap - net_.plastic_overlap[c];
  if (!(stretch < 0.0)) return;  // pressing: normal_force() has it
  const double f_n = contact_stiffness(s_, net_, c, g.overlap).normal * stretch;
  const double f_t = net_.status[c] == ContactStatus::sliding ? net_.slide_sign[c] * net_.friction[c] * f_n : 0.0;
  const Vec<2> force = f_n * g.normal + f_t * Vec<2>(-g.normal[1], g.normal[0]);
  const auto terms = contact_terms(net_, c, g);
  for (int a = 0; a < terms.count; ++a) r[terms.dof[a]] += terms.coefficient[a].dot(force);
}

// To equilibrium, to the rounding floor, with the factorization at hand (equilibrium_correction.hpp).
void PathFollower::restore() {
  const CorrectionHooks hooks{[&] {
                                Eigen::VectorXd r = out_of_balance_now();
                                add_opening_tension(r);
                                return r;
                              },
                              [&](const Eigen::VectorXd& r) { return largest_out_of_balance(r); },
                              [&](const Eigen::VectorXd& r) { return solver_.solve(r); },
                              [&](const Eigen::VectorXd& increment) {
                                step_start_.restore(s_, net_);
                                geometry_valid_ = false;
                                move(increment);
                              }};
  CorrectionOutcome outcome = restore_equilibrium(hooks, {correction_target_, kMaxCorrections}, step_increment_);
  corrections_ += outcome.iterations;
  if (outcome.residual > kStalledCorrection * correction_target_ && full_factorization()) {
    // The held K0 is too far from the tangent (towards q1, where K becomes singular, measured: the
    // corrections stall at 1e-5 to 1e-4 P a): Newton with K of the current state.
    outcome = restore_equilibrium(hooks, {correction_target_, kMaxCorrections}, step_increment_);
    corrections_ += outcome.iterations;
  }
  residual_ = outcome.residual;
}

// The prepared state is in equilibrium to the DEM's tolerance only: the path starts from the
// equilibrium state of the network next to it (the ledger's reference), with the statuses the
// DEM left (a force the corrections took beyond the cone is put on it).
void PathFollower::start_in_equilibrium() {
  double largest_coordinate = 0.0;
  for (int k = 0; k < 2; ++k) largest_coordinate = std::max(largest_coordinate, std::abs(s_.cell.h(k, k)));
  double largest_stiffness = 0.0;
  for (std::size_t c = 0; c < net_.size(); ++c)
    largest_stiffness = std::max(largest_stiffness, contact_stiffness(s_, net_, c, geometry(c).overlap).normal);
  correction_target_ = std::max(kCorrectionTarget, rounding_floor(largest_coordinate, largest_stiffness, def_.pressure * diameter_));
  // Before a step is measured: C = 1 / (kappa P^2), kappa = a / h_mean the stiffness number, as
  // measured (C kappa P^2 = 0.9 on the first long steps of the 100-disk validation sample, growing
  // to about 20 towards q = 0.3 P).
  chord_control_ = ChordStepControl(def_.energy_step_budget, mean_overlap_ / diameter_ / (def_.pressure * def_.pressure));
  if (!factor()) return;
  begin_step(Eigen::VectorXd::Zero(net_.dofs.size), net_.size());
  restore();
  ledger_.end_step(s_, net_, applied_stress());  // the ledger starts after
  sanitize_statuses();
}

// An event, or a force put back on its cone, changes forces by the small amount that the step's
// corrections moved the event off its predicted place: the state is brought back to equilibrium
// with the new statuses (the tangent the next response needs anyway), a move of its own, at
// constant load. Left to the next step, that out-of-balance force would work along it, a residual
// of first order in the step.
void PathFollower::equilibrate_statuses() {
  prune_rattlers();
  {  // as the consistency iteration starts: a grain with every contact sliding would turn freely
    std::vector<Flip> start;
    keep_rotations_resisted(start);
    for (const Flip& f : start) net_.status[f.contact] = f.status;
  }
  if (!factor()) return;  // the consistency iteration reports it
  begin_step(Eigen::VectorXd::Zero(net_.dofs.size), net_.size());
  restore();
  ledger_.end_step(s_, net_, applied_stress());
  sanitize_statuses();
}

}  // namespace staircase::sem::detail
