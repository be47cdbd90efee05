#include "staircase/sem/path_following.hpp"

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>

#include <fmt/format.h>

#include "staircase/analysis/coordination.hpp"
#include "staircase/dynamics/forces.hpp"
#include "staircase/sem/tangent_solver.hpp"

namespace staircase::sem {
namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();
constexpr int kMaxStatusIterations = 60;
constexpr std::size_t kStiffnessHistory = 20;
// A contact below this fraction of the mean normal force whose status the consistency iteration
// cannot settle is opened.
constexpr double kFlickerForce = 1e-4;
// K is refactorized when its low-rank part exceeds this rank, or when the factorized K0 is this many
// events old (K0 holds the geometry and forces of its state: the geometric terms drift slowly).
constexpr int kMaxLowRank = 64;
// A contact with more events than this in one cascade (at one load level) is cycling.
constexpr int kMaxCascadeVisits = 4;
constexpr long long kMaxFactorAge = 64;

// One leg of the load program: from the current q to target, loading (q rising) or unloading.
struct Leg {
  double target;
  bool unloading;
};

std::vector<Leg> load_program(const SemDef& def) {
  std::vector<Leg> legs;
  for (double at : def.unload_at) {
    if (at >= def.max_q) break;
    legs.push_back({at, false});
    legs.push_back({std::max(0.0, at - def.unload_by), true});
  }
  legs.push_back({def.max_q, false});
  return legs;
}

// Why the current step of a segment ends.
enum class EventKind { none, reaches_cone, opens, closes };

class PathFollower {
 public:
  PathFollower(dynamics::System<2>& s, const SemDef& def) : s_(s), def_(def) {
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
    net_ = build_network(s, options_);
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
    const double axial = s.cell.h(1, 1) > 0.0 ? s.wall_force_upper[1] / s.cell.face_area(1) : 0.0;
    q_ = axial - def.pressure;
  }

  SemOutcome run(const SemObserver& on_record) {
    SemOutcome out;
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
        if (events_ >= def_.max_events) return finish(out, fmt::format("event budget of {} spent", def_.max_events));
        if (fresh) {
          std::string failure;
          if (!consistent_response(direction, u, failure)) return finish(out, failure);
          work = load_vector(direction).dot(u);  // second-order work per unit dq^2
          stiffness = path_stiffness(u, work);
        }
        if (fresh && !leg.unloading) {
          if (initial_work_ == 0.0) initial_work_ = work;
          push_history(stiffness);
          if (!(work > 0.0))
            return finish(out, fmt::format("negative second-order work along the consistent response "
                                           "(dF . dU = {:.3g} per dq^2)", work));
          if (work > def_.divergence_factor * initial_work_)
            return finish(out, fmt::format("diverging increments: the axial compliance is {:.3g} times the initial one",
                                           work / initial_work_));
        }
        // The step: to the first event, the next record level or the end of the leg.
        double step = direction * (leg.target - q_);
        if (def_.max_step > 0.0) step = std::min(step, def_.max_step);
        bool at_record = false;
        const double to_record = direction * (next_record - q_);
        if (to_record > 0.0 && to_record <= step) {
          step = to_record;
          at_record = true;
        }
        std::size_t event_contact = 0;
        EventKind event = EventKind::none;
        first_event(step, event_contact, event);
        if (event != EventKind::none) at_record = false;
        move(u * step, direction * step);
        q_ += direction * step;
        correct(at_record || direction * (leg.target - q_) <= 1e-12 * def_.pressure);
        last_work_ = step * step * work;
        last_stiffness_ = stiffness;
        // Events at one load level follow one another (a cascade); a cascade in which one contact
        // comes back again and again (a cycle of statuses), or that does not end, means the
        // statuses cannot settle.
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
        if (cycling || zero_steps > 4 * static_cast<long long>(net_.size()) + 100)
          return finish(out, "no consistent set of contact statuses (events cascade at one load level)");
        fresh = event != EventKind::none;
        if (fresh) {
          apply_event(event_contact, event);
          ++events_;
        }
        if (sanitize_statuses()) fresh = true;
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

 private:
  Vec<2> applied_stress() const { return Vec<2>(def_.pressure, def_.pressure + q_); }

  Eigen::VectorXd load_vector(double direction) const {
    Eigen::VectorXd b = Eigen::VectorXd::Zero(net_.dofs.size);
    b[net_.dofs.wall[1]] = -direction * s_.cell.face_area(1);  // dF_ext on the axial wall: -dq A
    return b;
  }

  // Brings the solver to the tangent of the current statuses: a fresh factorization of K when the
  // DOFs changed or the low-rank part grew too large or old, otherwise the low-rank change of every
  // contact whose status differs from the one the solver holds.
  bool factor() {
    const bool refactor = !pattern_ready_ || solver_.rank() > kMaxLowRank || events_ - factored_at_event_ > kMaxFactorAge;
    if (!refactor) {
      for (std::size_t c = 0; c < net_.size(); ++c) {
        const bool same = solver_status_[c] == net_.status[c] &&
                          (net_.status[c] != ContactStatus::sliding || solver_sign_[c] == net_.slide_sign[c]);
        if (same) continue;
        const auto before = contact_block(s_, net_, c, def_.parts, solver_status_[c], solver_sign_[c]);
        const auto after = contact_block(s_, net_, c, def_.parts, net_.status[c], net_.slide_sign[c]);
        const Eigen::MatrixXd change = (after.block - before.block).topLeftCorner(after.count, after.count);
        solver_status_[c] = net_.status[c];
        solver_sign_[c] = net_.slide_sign[c];
        ++low_rank_updates_;
        if (!solver_.update(after.dof.data(), after.count, change)) return full_factorization();  // confirm
      }
      return true;
    }
    return full_factorization();
  }

  bool full_factorization() {
    const auto k = assemble_stiffness(s_, net_, def_.parts, applied_stress());
    const bool ok = solver_.factorize(k, pattern_ready_);
    pattern_ready_ = true;
    solver_status_ = net_.status;
    solver_sign_ = net_.slide_sign;
    factored_at_event_ = events_;
    return ok;
  }

  // du_N and du_T of every contact for the DOF increment u, in the current geometry.
  void contact_increments(const Eigen::VectorXd& u, std::vector<double>& dn, std::vector<double>& dt) const {
    dn.assign(net_.size(), 0.0);
    dt.assign(net_.size(), 0.0);
    for (std::size_t c = 0; c < net_.size(); ++c) {
      const auto g = contact_geometry(s_, net_, c);
      const auto terms = contact_terms(net_, c, g);
      Vec<2> du = Vec<2>::Zero();
      for (int a = 0; a < terms.count; ++a) du += terms.coefficient[a] * u[terms.dof[a]];
      dn[c] = du.dot(g.normal);
      dt[c] = du[1] * g.normal[0] - du[0] * g.normal[1];
    }
  }

  bool at_cone(std::size_t c, const ContactGeometry<2>& g) const {
    const double f_n = normal_force(s_, net_, c, g);
    return std::abs(net_.tangential_force[c]) >= net_.friction[c] * f_n * (1.0 - 1e-9);
  }

  // Solves for the response to a unit dq with statuses made consistent with it (SPEC 7.2, 7.3).
  bool consistent_response(double direction, Eigen::VectorXd& u, std::string& failure) {
    std::vector<int> flipped(net_.size(), 0);
    for (int iteration = 0; iteration < kMaxStatusIterations; ++iteration) {
      const Eigen::VectorXd b = load_vector(direction);  // the DOFs change when grains leave the network
      if (!factor()) {
        failure = "singular consistent system (the factorization found no pivot)";
        return false;
      }
      u = solver_.solve(b);
      ++status_iterations_;
      if (!u.allFinite()) {
        failure = "singular consistent system (non-finite response)";
        return false;
      }
      contact_increments(u, dn_, dt_);
      // A contact slides iff the elastic trial increment points out of the cone: s dF_T >= mu dF_N.
      std::size_t worst = net_.size();
      double worst_violation = 0.0;
      std::vector<std::size_t> flips;
      for (std::size_t c = 0; c < net_.size(); ++c) {
        const double mu = net_.friction[c];
        if (net_.status[c] == ContactStatus::open || mu == 0.0) continue;
        const auto g = contact_geometry(s_, net_, c);
        const auto k = contact_stiffness(s_, net_, c, g.overlap);
        const double trial_n = -k.normal * dn_[c], trial_t = -k.tangential * dt_[c];
        const double scale = 1e-10 * (std::abs(trial_n) * mu + std::abs(trial_t));
        double violation = 0.0;
        if (net_.status[c] == ContactStatus::sliding) {
          violation = mu * trial_n - net_.slide_sign[c] * trial_t;  // > 0: it sticks
        } else if (at_cone(c, g)) {
          const double sign = net_.tangential_force[c] >= 0.0 ? 1.0 : -1.0;
          violation = sign * trial_t - mu * trial_n;  // > 0: it slides
        }
        if (violation > scale) {
          flips.push_back(c);
          if (violation / (scale + 1e-300) > worst_violation) {
            worst_violation = violation / (scale + 1e-300);
            worst = c;
          }
        }
      }
      if (flips.empty()) return true;
      // All at once first; one at a time (the worst) if that does not settle.
      if (iteration >= kMaxStatusIterations / 2) flips.assign(1, worst);
      // A contact that keeps flipping while it carries almost no force is about to open: its status
      // is undecided only by rounding, so it is opened rather than allowed to stall the path.
      bool opened = false;
      for (std::size_t c : flips) {
        const auto g = contact_geometry(s_, net_, c);
        if (++flipped[c] >= 3 && normal_force(s_, net_, c, g) < kFlickerForce * mean_normal_force_) {
          open_contact(c, g);
          opened = true;
        }
      }
      if (opened) {
        prune_rattlers();
        continue;
      }
      for (std::size_t c : flips) {
        if (net_.status[c] == ContactStatus::sliding) {
          net_.status[c] = ContactStatus::sticking;
        } else {
          net_.status[c] = ContactStatus::sliding;
          net_.slide_sign[c] = net_.tangential_force[c] >= 0.0 ? 1.0 : -1.0;
        }
        ++status_flips_;
      }
    }
    failure = fmt::format("no consistent set of contact statuses after {} iterations", kMaxStatusIterations);
    return false;
  }

  // The largest step (in units of dq) before an event, with the rates of the last consistent response.
  void first_event(double& step, std::size_t& contact, EventKind& kind) const {
    for (std::size_t c = 0; c < net_.size(); ++c) {
      const auto g = contact_geometry(s_, net_, c);
      const auto k = contact_stiffness(s_, net_, c, g.overlap);
      const double mu = net_.friction[c];
      auto consider = [&](double candidate, EventKind what) {
        candidate = std::max(candidate, 0.0);
        if (candidate < step) {
          step = candidate;
          contact = c;
          kind = what;
        }
      };
      if (net_.status[c] == ContactStatus::open) {
        const double gap_rate = -dn_[c];  // d(h - h_p)/dq
        const double h = g.overlap - net_.plastic_overlap[c];
        if (gap_rate > 0.0 && net_.in_network[net_.grain_i[c]] && (net_.is_wall(c) || net_.in_network[net_.grain_j[c]]))
          consider(-h / gap_rate, EventKind::closes);
        continue;
      }
      const double f_n = normal_force(s_, net_, c, g);
      double rate_n = -k.normal * dn_[c], rate_t = -k.tangential * dt_[c];
      if (net_.status[c] == ContactStatus::sliding) {
        const double smu = net_.slide_sign[c] * mu;
        if (def_.parts.sliding_rule == SlidingRule::associated && mu > 0.0)
          rate_n = -k.normal * k.tangential / (k.tangential + mu * mu * k.normal) * (dn_[c] + smu * dt_[c]);
      } else {
        const double f_t = net_.tangential_force[c];
        if (rate_t - mu * rate_n > 0.0) consider((mu * f_n - f_t) / (rate_t - mu * rate_n), EventKind::reaches_cone);
        if (rate_t + mu * rate_n < 0.0) consider(-(mu * f_n + f_t) / (rate_t + mu * rate_n), EventKind::reaches_cone);
      }
      if (rate_n < 0.0) consider(f_n / -rate_n, EventKind::opens);
    }
  }

  // Moves the DOFs by du and updates the forces by the incremental laws of the statuses; the load
  // changes by dq along the move (the energy ledger integrates its work).
  void move(const Eigen::VectorXd& du, double dq = 0.0) {
    ledger_.before_move(s_, net_, applied_stress());
    std::vector<double> dn, dt;
    contact_increments(du, dn, dt);
    std::vector<double> overlap_before(net_.size()), force_before(net_.size());
    for (std::size_t c = 0; c < net_.size(); ++c) {
      const auto g = contact_geometry(s_, net_, c);
      overlap_before[c] = g.overlap;
      force_before[c] = normal_force(s_, net_, c, g);
    }
    auto& p = s_.particles;
    for (std::size_t g = 0; g < p.size(); ++g) {
      if (const int tr = net_.dofs.translation[g]; tr >= 0) {
        p.x[0][g] += du[tr];
        p.x[1][g] += du[tr + 1];
      }
      if (const int rot = net_.dofs.rotation[g]; rot >= 0) p.angle[g] += du[rot];
    }
    for (int k = 0; k < 2; ++k)
      if (net_.dofs.wall[k] >= 0) s_.cell.h(k, k) += du[net_.dofs.wall[k]];
    for (std::size_t c = 0; c < net_.size(); ++c) {
      if (net_.status[c] == ContactStatus::open) continue;
      const double mu = net_.friction[c];
      const auto g = contact_geometry(s_, net_, c);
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

  double largest_out_of_balance(const Eigen::VectorXd& r) const {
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
  void correct(bool at_record) {
    const double allowed = (at_record ? 1e-3 : 1e-1) * def_.tolerance;
    for (int iteration = 0; iteration < 4; ++iteration) {
      const Eigen::VectorXd r = out_of_balance(s_, net_, applied_stress());
      residual_ = largest_out_of_balance(r);
      if (residual_ < allowed) return;
      const Eigen::VectorXd delta = solver_.solve(r);
      if (!delta.allFinite()) return;
      move(delta);
    }
    residual_ = largest_out_of_balance(out_of_balance(s_, net_, applied_stress()));
  }

  void apply_event(std::size_t c, EventKind kind) {
    const auto g = contact_geometry(s_, net_, c);
    switch (kind) {
      case EventKind::reaches_cone: {
        const double f_n = normal_force(s_, net_, c, g);
        net_.status[c] = ContactStatus::sliding;
        net_.slide_sign[c] = net_.tangential_force[c] >= 0.0 ? 1.0 : -1.0;
        net_.tangential_force[c] = net_.slide_sign[c] * net_.friction[c] * f_n;
        break;
      }
      case EventKind::opens:
        open_contact(c, g);
        prune_rattlers();
        break;
      case EventKind::closes:
        net_.status[c] = ContactStatus::sticking;
        net_.tangential_force[c] = 0.0;
        net_.plastic_overlap[c] = g.overlap;  // touching with zero force
        break;
      case EventKind::none:
        break;
    }
  }

  void open_contact(std::size_t c, const ContactGeometry<2>& g) {
    net_.status[c] = ContactStatus::open;
    net_.tangential_force[c] = 0.0;
    net_.plastic_overlap[c] = g.overlap;  // the gap is measured from here: it closes at h = h_p
  }

  // Statuses that rounding or a correction left outside their domain: a sticking force beyond the
  // cone is put on it (sliding), a compressive force that vanished opens the contact, unless the
  // last response compresses it (a contact that just closed, or reached the cone at its apex, with
  // zero force and a growing one: opening it would start a cycle of events at one load level).
  bool sanitize_statuses() {
    bool opened = false, changed = false;
    for (std::size_t c = 0; c < net_.size(); ++c) {
      if (net_.status[c] == ContactStatus::open) continue;
      const auto g = contact_geometry(s_, net_, c);
      const double f_n = normal_force(s_, net_, c, g);
      const bool compressed_by_response = c < dn_.size() && dn_[c] < 0.0;
      if (!(f_n > analysis::kDefaultForceTolerance * mean_normal_force_) && !compressed_by_response) {
        open_contact(c, g);
        opened = changed = true;
        ++events_;
        continue;
      }
      const double mu = net_.friction[c];
      if (net_.status[c] == ContactStatus::sticking && std::abs(net_.tangential_force[c]) > mu * f_n * (1.0 + 1e-9)) {
        net_.status[c] = ContactStatus::sliding;
        net_.slide_sign[c] = net_.tangential_force[c] >= 0.0 ? 1.0 : -1.0;
        net_.tangential_force[c] = net_.slide_sign[c] * mu * f_n;
        ++events_;
        changed = true;
      }
    }
    if (opened) prune_rattlers();
    return changed;
  }

  // Grains left with too few closed contacts leave the network (as in analysis::coordination).
  void prune_rattlers() {
    const int minimum = s_.contact.friction_coefficient > 0.0 ? 2 : 3;
    bool changed = true, any = false;
    while (changed) {
      changed = false;
      std::vector<int> count(s_.particles.size(), 0);
      for (std::size_t c = 0; c < net_.size(); ++c) {
        if (net_.status[c] == ContactStatus::open) continue;
        ++count[net_.grain_i[c]];
        if (!net_.is_wall(c)) ++count[net_.grain_j[c]];
      }
      for (std::size_t g = 0; g < count.size(); ++g) {
        if (!net_.in_network[g] || count[g] >= minimum) continue;
        net_.in_network[g] = false;
        changed = any = true;
        for (std::size_t c = 0; c < net_.size(); ++c)
          if (net_.status[c] != ContactStatus::open && (net_.grain_i[c] == g || (!net_.is_wall(c) && net_.grain_j[c] == g)))
            open_contact(c, contact_geometry(s_, net_, c));
      }
    }
    if (any) {
      number_dofs(s_, net_, options_);
      pattern_ready_ = false;
    }
  }

  // At a reversal of the load every sliding contact sticks (SPEC 7.3).
  void reverse() {
    for (std::size_t c = 0; c < net_.size(); ++c)
      if (net_.status[c] == ContactStatus::sliding && net_.friction[c] > 0.0) net_.status[c] = ContactStatus::sticking;
  }

  double path_stiffness(const Eigen::VectorXd& u, double work) const {
    double norm2 = 0.0;
    for (std::size_t g = 0; g < s_.particles.size(); ++g) {
      if (const int tr = net_.dofs.translation[g]; tr >= 0) norm2 += u[tr] * u[tr] + u[tr + 1] * u[tr + 1];
      if (const int rot = net_.dofs.rotation[g]; rot >= 0) norm2 += u[rot] * u[rot] * mean_radius_ * mean_radius_;
    }
    for (int k = 0; k < 2; ++k)
      if (net_.dofs.wall[k] >= 0) norm2 += u[net_.dofs.wall[k]] * u[net_.dofs.wall[k]];
    return norm2 > 0.0 ? work / norm2 / mean_normal_stiffness_ : 0.0;
  }

  void push_history(double stiffness) {
    stiffness_history_.push_back(stiffness);
    q_history_.push_back(q_);
    if (stiffness_history_.size() > kStiffnessHistory) {
      stiffness_history_.pop_front();
      q_history_.pop_front();
    }
  }

  std::pair<std::size_t, std::size_t> counts() const {
    std::size_t sliding = 0, open = 0;
    for (std::size_t c = 0; c < net_.size(); ++c) {
      if (net_.status[c] == ContactStatus::open) ++open;
      else if (net_.status[c] == ContactStatus::sliding && net_.friction[c] > 0.0) ++sliding;
    }
    return {sliding, open};
  }

  // Grains that left the network carry no force: where a network grain has since pressed into one
  // of them, it is pushed back to touching (with zero force), as the grain would be moved away
  // freely in a quasistatic process. Only the contacts of the initial network are looked at.
  void settle_detached_grains() {
    auto& p = s_.particles;
    for (int pass = 0; pass < 4; ++pass) {
      bool moved = false;
      for (std::size_t c = 0; c < net_.size(); ++c) {
        if (net_.status[c] != ContactStatus::open) continue;
        const std::uint32_t i = net_.grain_i[c];
        const bool wall = net_.is_wall(c);
        const bool detached_i = !net_.in_network[i];
        const bool detached_j = !wall && !net_.in_network[net_.grain_j[c]];
        if (!detached_i && !detached_j) continue;
        const auto g = contact_geometry(s_, net_, c);
        if (!(g.overlap > 0.0)) continue;
        const double share_i = wall ? 1.0 : (detached_i && detached_j ? 0.5 : (detached_i ? 1.0 : 0.0));
        for (int a = 0; a < 2; ++a) {
          p.x[a][i] -= share_i * g.overlap * g.normal[a];
          if (!wall) p.x[a][net_.grain_j[c]] += (1.0 - share_i) * g.overlap * g.normal[a];
        }
        moved = true;
      }
      if (!moved) return;
    }
  }

  void record(const SemObserver& on_record, bool unloading) {
    last_recorded_q_ = q_;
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
    on_record(s_, point);
  }

  SemOutcome& finish(SemOutcome& out, const std::string& reason) {
    out.reason = reason;
    if (!out.reached_max_q) out.q1 = q_;
    out.events = events_;
    std::tie(out.sliding, out.open) = counts();
    out.factorizations = solver_.factorizations();
    out.low_rank_updates = low_rank_updates_;
    out.solves = solver_.solves();
    out.status_iterations = status_iterations_;
    out.factor_seconds = solver_.factor_seconds();
    out.solve_seconds = solver_.solve_seconds();
    out.status_flips = status_flips_;
    out.stiffness_history.assign(stiffness_history_.begin(), stiffness_history_.end());
    out.q_history.assign(q_history_.begin(), q_history_.end());
    out.energy = ledger_.balance(s_, net_);
    settle_detached_grains();
    write_back(s_, net_);
    dynamics::evaluate_forces(s_);
    write_back(s_, net_);
    return out;
  }

  dynamics::System<2>& s_;
  SemDef def_;
  NetworkOptions options_;
  ContactNetwork<2> net_;
  TangentSolver solver_;
  EnergyLedger ledger_;
  bool pattern_ready_ = false;
  std::vector<ContactStatus> solver_status_;  // the statuses (and slide signs) of the solver's operator
  std::vector<double> solver_sign_;
  long long factored_at_event_ = 0, low_rank_updates_ = 0;
  double q_ = 0.0;
  double last_recorded_q_ = -1.0;
  double diameter_ = 0.0, mean_radius_ = 0.0, mean_normal_stiffness_ = 1.0, mean_normal_force_ = 0.0;
  double initial_work_ = 0.0, last_work_ = 0.0, last_stiffness_ = 0.0, residual_ = 0.0;
  long long events_ = 0, status_flips_ = 0, status_iterations_ = 0;
  std::vector<double> dn_, dt_;
  std::vector<int> cascade_events_;          // events per contact in the current cascade
  std::vector<std::size_t> cascade_contacts_;  // the contacts that have some
  std::deque<double> stiffness_history_, q_history_;
};

}  // namespace

SemOutcome follow_path(dynamics::System<2>& s, const SemDef& def, const SemObserver& on_record) {
  PathFollower follower(s, def);
  return follower.run(on_record);
}

}  // namespace staircase::sem
