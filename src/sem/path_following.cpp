#include "path_follower.hpp"
#include "load_program.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <tuple>

#include <fmt/format.h>

#include "staircase/dynamics/forces.hpp"

namespace staircase::sem {
namespace detail {

PathFollower::PathFollower(state::System<2>& s, const SemDef& def) : s_(s), def_(def) {
  if (!(def.pressure > 0.0)) throw std::invalid_argument("SEM: the lateral pressure must be > 0");
  if (!(def.record_dq > 0.0)) throw std::invalid_argument("SEM: the record interval of q must be > 0");
  if (!s.cell.all_walled()) throw std::invalid_argument("SEM path following needs a 2D sample with walls");
  for (int k = 0; k < 2; ++k) {
    s.cell.driver[k].control = geometry::AxisControl::stress;
    s.cell.driver[k].target_stress = def.pressure;
  }
  for (auto& a : s.particles.v) std::fill(a.begin(), a.end(), 0.0);  // a static state: at rest
  for (auto& a : s.particles.w) std::fill(a.begin(), a.end(), 0.0);
  s.cell.h_dot.setZero();
  dynamics::evaluate_forces(s);
  if (def.parts.sliding_rule == SlidingRule::non_associated) {  // associated: an open contact is at its apex
    options_.gap_pairs = def.gap_pairs * 2.0 * s.particles.largest_radius();
    follow_detached_ = options_.gap_pairs > 0.0 && def.wedged_rattlers;
    options_.rattler_dofs = follow_detached_;
  }
  net_ = build_network(s, options_);
  rejoined_.assign(s.particles.size(), false);
  failed_rejoin_q_.assign(s.particles.size(), kInfinity);
  if (net_.dofs.wall[1] < 0) throw std::invalid_argument("SEM: the axial wall must be stress-controlled");
  diameter_ = 2.0 * s.particles.largest_radius();
  double radius_sum = 0.0;
  for (double r : s.particles.radius) radius_sum += r;
  mean_radius_ = radius_sum / static_cast<double>(std::max<std::size_t>(1, s.particles.size()));
  double kn = 0.0;
  for (std::size_t c = 0; c < net_.size(); ++c) kn += contact_stiffness(s, net_, c, contact_geometry(s, net_, c).overlap).normal;
  mean_normal_stiffness_ = net_.size() ? kn / static_cast<double>(net_.size()) : 1.0;
  double fn = 0.0;
  for (std::size_t c = 0; c < net_.size(); ++c) fn += normal_force(s, net_, c, contact_geometry(s, net_, c));
  mean_normal_force_ = net_.size() ? fn / static_cast<double>(net_.size()) : 0.0;
  mean_overlap_ = mean_normal_force_ / mean_normal_stiffness_;
  const double axial = s.cell.h(1, 1) > 0.0 ? s.wall_force_upper[1] / s.cell.face_area(1) : 0.0;
  q_ = axial - def.pressure;
  // The ledger reads the overlaps of the geometry cache (it reads them twice a move).
  ledger_.use_overlaps([this]() -> const double* {
    if (net_.size() == 0) return nullptr;
    geometry(0);
    return overlap_cache_.data();
  });
}

std::string PathFollower::fresh_response(double direction, bool unloading, Eigen::VectorXd& u, double& work,
                                         double& stiffness) {
  std::string failure;
  bool consistent = false;
  for (int rescue = 0;; ++rescue) {
    consistent = consistent_response(direction, u, failure);
    // An end caused by a grain that carries almost no force is a rattler leaving its cage,
    // which the network follows without it (it rejoins if wedged later): the grains of a
    // local mechanism, or those for which no combination of statuses was consistent.
    // A mechanism must be the weak grains' alone; of the unsettled grains the weak ones leave
    // (their neighbours, in the same enumerations, carry load).
    const std::vector<std::uint32_t> culprits = consistent ? mechanism_grains(u) : unsettled_grains_;
    if (culprits.empty() || rescue >= kMaxRescues || !rescue_weak_grains(culprits, consistent)) break;
  }
  if (!consistent) return failure;
  work = load_vector(direction).dot(u);  // second-order work per unit dq^2
  stiffness = path_stiffness(u, work);
  if (!unloading) {
    if (initial_work_ == 0.0) initial_work_ = work;
    push_history(stiffness);
    if (!(work > 0.0))
      return fmt::format("negative second-order work along the consistent response (dF . dU = {:.3g} per dq^2)", work);
    if (work > def_.divergence_factor * initial_work_)
      return fmt::format("diverging increments: the axial compliance is {:.3g} times the initial one", work / initial_work_);
  }
  // A local mechanism: K still resists the load (the compliance is fine) but no longer one
  // grain's motion, which the solve then makes huge (a rotation that none of its contacts
  // resists any more, found at 4900 disks); the corrections after such a step diverge and
  // the path goes on through states out of equilibrium.
  const double wall_move = std::abs(u[net_.dofs.wall[1]]);
  const GrainMove grain = largest_grain_move(net_.dofs, s_.particles.radius, u);
  if (wall_move > 0.0 && grain.size > def_.divergence_factor * wall_move)
    return fmt::format("diverging increments: grain {} moves {:.3g} times as much as the axial wall (a local mechanism)",
                       grain.grain, grain.size / wall_move);
  return {};
}

// Events at one load level follow one another (a cascade); a cascade in which one contact comes
// back again and again (a cycle of statuses), or that does not end, means the statuses cannot
// settle. zero_steps counts the steps of the current cascade.
bool PathFollower::cascade_cycles(double step, EventKind event, std::size_t event_contact, long long& zero_steps) {
  if (step > 1e-13 * def_.pressure) {
    zero_steps = 0;
    for (std::size_t c : cascade_contacts_) cascade_events_[c] = 0;
    cascade_contacts_.clear();
  } else {
    ++zero_steps;
  }
  bool cycling = false;
  if (event != EventKind::none && zero_steps > 0) {
    if (cascade_events_.size() != net_.size()) cascade_events_.assign(net_.size(), 0);
    if (cascade_events_[event_contact]++ == 0) cascade_contacts_.push_back(event_contact);
    cycling = cascade_events_[event_contact] > kMaxCascadeVisits;
  }
  return cycling || zero_steps > 4 * static_cast<long long>(net_.size()) + 100;
}

SemOutcome PathFollower::run(const SemObserver& on_record) {
  SemOutcome out;
  if (def_.equilibrium_correction) start_in_equilibrium();
  ledger_.start(s_, net_);
  record(on_record, false);
  double next_record = std::floor(q_ / def_.record_dq + 1e-9) * def_.record_dq + def_.record_dq;
  bool first_leg = true;
  for (const Leg& leg : load_program(def_)) {
    const double direction = leg.target >= q_ ? 1.0 : -1.0;
    if (!first_leg) reverse();
    first_leg = false;
    next_record = direction > 0 ? std::floor(q_ / def_.record_dq + 1e-9) * def_.record_dq + def_.record_dq
                                : std::ceil(q_ / def_.record_dq - 1e-9) * def_.record_dq - def_.record_dq;
    // Between events the statuses and the tangent hold: a step cut at a record level goes on with
    // the same response (the Newton corrections absorb the slow change of the geometry).
    bool fresh = true;
    long long zero_steps = 0;
    Eigen::VectorXd u;
    double work = 0.0, stiffness = 0.0;
    while (direction * (leg.target - q_) > 1e-12 * def_.pressure) {
      if (events_ >= def_.max_events) {
        out.events_spent = true;
        return finish(out, fmt::format("event budget of {} spent", def_.max_events));
      }
      if (fresh) {
        if (const std::string end = fresh_response(direction, leg.unloading, u, work, stiffness); !end.empty())
          return finish(out, end);
      }
      // The step: to the first event, the next record level or the end of the leg.
      double step = direction * (leg.target - q_);
      if (def_.max_step > 0.0) step = std::min(step, def_.max_step);
      if (def_.equilibrium_correction && def_.energy_step_budget > 0.0) step = std::min(step, chord_control_.limit());
      bool at_record = false;
      const double to_record = direction * (next_record - q_);
      if (to_record > 0.0 && to_record <= step) {
        step = to_record;
        at_record = true;
      }
      std::size_t event_contact = 0;
      EventKind event = EventKind::none;
      double event_sign = 0.0;
      first_event(step, event_contact, event, event_sign);
      if (event != EventKind::none) at_record = false;
      if (def_.equilibrium_correction) begin_step(u * step, event == EventKind::opens ? event_contact : net_.size());
      move(u * step, direction * step);
      q_ += direction * step;
      correct(at_record || direction * (leg.target - q_) <= 1e-12 * def_.pressure);
      if (def_.equilibrium_correction) {
        ledger_.end_step(s_, net_, applied_stress());
        const auto& booked = ledger_.last_move();
        chord_control_.update(step, booked.work, booked.residual, energy_rounding(booked.elastic_energy));
      }
      last_work_ = step * step * work;
      last_stiffness_ = stiffness;
      bool rejoined = false;
      if (follow_detached_) {
        if (step > 1e-13 * def_.pressure) std::fill(rejoined_.begin(), rejoined_.end(), false);
        rejoined = track_detached_grains();
      }
      if (cascade_cycles(step, event, event_contact, zero_steps))
        return finish(out, "no consistent set of contact statuses (events cascade at one load level)");
      fresh = event != EventKind::none;
      if (fresh) {
        apply_event(event_contact, event, event_sign);
        ++events_;
      }
      if (rejoined) fresh = true;
      if (sanitize_statuses()) fresh = true;
      if (fresh && def_.equilibrium_correction) equilibrate_statuses();
      if (at_record) {
        q_ = next_record;  // the step was cut there: no drift of the recorded levels
        record(on_record, leg.unloading);
        next_record += direction * def_.record_dq;
      }
    }
    q_ = leg.target;
    if (std::abs(q_ - last_recorded_q_) > 1e-9 * def_.record_dq) record(on_record, leg.unloading);
  }
  out.reached_max_q = true;
  out.q1 = q_;
  out.reason = "max_q_over_p reached";
  return finish(out, out.reason);
}

// At a reversal of the load every sliding contact sticks (theory 10.3).
void PathFollower::reverse() {
  for (std::size_t c = 0; c < net_.size(); ++c)
    if (net_.status[c] == ContactStatus::sliding && net_.friction[c] > 0.0) net_.status[c] = ContactStatus::sticking;
}

double PathFollower::path_stiffness(const Eigen::VectorXd& u, double work) const {
  double norm2 = 0.0;
  for (std::size_t g = 0; g < s_.particles.size(); ++g) {
    if (!net_.in_network[g]) continue;
    if (const int tr = net_.dofs.translation[g]; tr >= 0) norm2 += u[tr] * u[tr] + u[tr + 1] * u[tr + 1];
    if (const int rot = net_.dofs.rotation[g]; rot >= 0) norm2 += u[rot] * u[rot] * mean_radius_ * mean_radius_;
  }
  for (int k = 0; k < 2; ++k)
    if (net_.dofs.wall[k] >= 0) norm2 += u[net_.dofs.wall[k]] * u[net_.dofs.wall[k]];
  return norm2 > 0.0 ? work / norm2 / mean_normal_stiffness_ : 0.0;
}

void PathFollower::push_history(double stiffness) {
  stiffness_history_.push_back(stiffness);
  q_history_.push_back(q_);
  if (stiffness_history_.size() > kStiffnessHistory) {
    stiffness_history_.pop_front();
    q_history_.pop_front();
  }
}

std::pair<std::size_t, std::size_t> PathFollower::counts() const {
  std::size_t sliding = 0, open = 0;
  for (std::size_t c = 0; c < net_.size(); ++c) {
    if (net_.status[c] == ContactStatus::open) ++open;
    else if (net_.status[c] == ContactStatus::sliding && net_.friction[c] > 0.0) ++sliding;
  }
  return {sliding, open};
}

void PathFollower::record(const SemObserver& on_record, bool unloading) {
  last_recorded_q_ = q_;
  set_wall_targets();
  settle_detached_grains();
  write_back(s_, net_);
  dynamics::evaluate_forces(s_);
  write_back(s_, net_);  // the sliding flags are the statuses (a force exactly on the cone is ambiguous)
  if (!on_record) return;
  SemPoint point;
  point.q = q_;
  point.unloading = unloading;
  point.events = events_;
  std::tie(point.sliding, point.open) = counts();
  point.path_stiffness = last_stiffness_;
  point.second_order_work = last_work_;
  point.residual = residual_;
  point.energy = ledger_.balance(s_, net_);
  omp_set_num_threads(serial_.saved());
  on_record(s_, point);
  omp_set_num_threads(1);
}

SemOutcome& PathFollower::finish(SemOutcome& out, const std::string& reason) {
  out.reason = reason;
  if (!out.reached_max_q) out.q1 = q_;
  out.events = events_;
  std::tie(out.sliding, out.open) = counts();
  out.factorizations = solver_.factorizations();
  out.refactorizations = solver_.refactorizations();
  out.reused_factorizations = solver_.reused_factorizations();
  out.low_rank_updates = low_rank_updates_;
  out.rebased_updates = rebased_updates_;
  out.solves = solver_.solves();
  out.corrections = corrections_;
  out.status_iterations = status_iterations_;
  out.factor_seconds = solver_.factor_seconds();
  out.solve_seconds = solver_.solve_seconds();
  out.status_flips = status_flips_;
  out.status_enumerations = status_enumerations_;
  out.ambiguous_statuses = ambiguous_statuses_;
  out.lcp_solves = lcp_solves_;
  out.lcp_warm_solves = lcp_warm_solves_;
  out.weak_grains_released = rescued_grains_;
  out.stiffness_history.assign(stiffness_history_.begin(), stiffness_history_.end());
  out.q_history.assign(q_history_.begin(), q_history_.end());
  out.energy = ledger_.balance(s_, net_);
  set_wall_targets();
  settle_detached_grains();
  write_back(s_, net_);
  dynamics::evaluate_forces(s_);
  write_back(s_, net_);
  return out;
}

}  // namespace detail

SemOutcome follow_path(state::System<2>& s, const SemDef& def, const SemObserver& on_record) {
  detail::PathFollower follower(s, def);
  return follower.run(on_record);
}

}  // namespace staircase::sem
