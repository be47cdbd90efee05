#include "staircase/sem/path_following.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <deque>
#include <limits>
#include <numbers>

#include <fmt/format.h>
#include <omp.h>

#include "staircase/analysis/coordination.hpp"
#include "staircase/core/assert.hpp"
#include "staircase/dynamics/forces.hpp"
#include "staircase/sem/equilibrium_correction.hpp"
#include "staircase/sem/fixed_pattern_assembly.hpp"
#include "staircase/sem/lemke.hpp"
#include "staircase/sem/rate_complementarity.hpp"
#include "staircase/sem/tangent_solver.hpp"

namespace staircase::sem {
namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();
constexpr int kMaxStatusIterations = 60;
// A contact flipped this many times in one consistency iteration is cycling; the combinations of
// the statuses of the cycling contacts are enumerated when there are at most kMaxCombinations.
constexpr int kCycleFlips = 3;
constexpr std::size_t kMaxCombinations = 256;
constexpr std::size_t kStiffnessHistory = 20;
// A contact below this fraction of the mean normal force whose status the consistency iteration
// cannot settle is opened.
constexpr double kFlickerForce = 1e-4;
// A grain whose contacts all carry less than this fraction of the mean normal force, and whose
// statuses would end the path (a local mechanism of the grain, or no consistent status left for it),
// leaves the network instead (rescue_weak_grains): a rattler in the making.
constexpr double kWeakGrainForce = 1e-2;
// The most such rescues of one response.
constexpr int kMaxRescues = 4;
// An open contact whose gap is below this fraction of the mean overlap touches: it is at the apex
// of its Coulomb cone, where its status is decided by the response (see status_check).
constexpr double kApexGap = 1e-9;
// Relative rounding allowed in the consistency conditions of the statuses.
constexpr double kStatusRounding = 1e-10;
// Relative rounding allowed in |F_T| = mu F_N (on_cone, and a sticking force beyond the cone in
// sanitize_statuses): a contact set sliding has |F_T| = mu F_N to the last bits, while the moves
// update F_T and F_N separately.
constexpr double kConeRounding = 1e-9;
// Rounds of the LCP that open the apex contacts the previous one opened with their tangential spring.
constexpr int kMaxApexReleaseRounds = 4;
// K is refactorized when its low-rank part exceeds this rank, or when the factorized K0 is this many
// events old (K0 holds the geometry and forces of its state: the geometric terms drift slowly).
constexpr int kMaxLowRank = 64;
// A contact with more events than this in one cascade (at one load level) is cycling.
constexpr int kMaxCascadeVisits = 4;
constexpr long long kMaxFactorAge = 64;
// The equilibrium corrections (def.equilibrium_correction): the out-of-balance force aimed at, in
// units of P a, unless the rounding of the overlaps sets a higher floor; and the most per step.
constexpr double kCorrectionTarget = 1e-12;
constexpr int kMaxCorrections = 12;
// Corrections that stall above this many times their target refactorize K.
constexpr double kStalledCorrection = 10.0;

// The path is serial code: the force evaluations of its records run on one thread too. An OpenMP
// team's start and barriers cost milliseconds each when the cores are shared (a 4900-disk record
// took tens of ms on the loaded 2-core machine, against 1 ms on one thread), and the results do
// not change (the force loop sums in pair order on any number of threads). The observer of the
// records runs with the threads the caller had.
class SerialSection {
 public:
  SerialSection() : saved_(omp_get_max_threads()) { omp_set_num_threads(1); }
  ~SerialSection() { omp_set_num_threads(saved_); }
  SerialSection(const SerialSection&) = delete;
  SerialSection& operator=(const SerialSection&) = delete;
  int saved() const { return saved_; }

 private:
  int saved_;
};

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
  PathFollower(state::System<2>& s, const SemDef& def) : s_(s), def_(def) {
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

  SemOutcome run(const SemObserver& on_record) {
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
        if (events_ >= def_.max_events) return finish(out, fmt::format("event budget of {} spent", def_.max_events));
        if (fresh) {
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
          if (!consistent) return finish(out, failure);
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
        if (fresh) {
          // A local mechanism: K still resists the load (the compliance is fine) but no longer one
          // grain's motion, which the solve then makes huge (a rotation that none of its contacts
          // resists any more, found at 4900 disks); the corrections after such a step diverge and
          // the path goes on through states out of equilibrium.
          const double wall_move = std::abs(u[net_.dofs.wall[1]]);
          const GrainMove grain = largest_grain_move(net_.dofs, s_.particles.radius, u);
          if (wall_move > 0.0 && grain.size > def_.divergence_factor * wall_move)
            return finish(out, fmt::format("diverging increments: grain {} moves {:.3g} times as much as the axial "
                                           "wall (a local mechanism)", grain.grain, grain.size / wall_move));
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

 private:
  Vec<2> applied_stress() const { return Vec<2>(def_.pressure, def_.pressure + q_); }

  Eigen::VectorXd load_vector(double direction) const {
    Eigen::VectorXd b = Eigen::VectorXd::Zero(net_.dofs.size);
    b[net_.dofs.wall[1]] = -direction * s_.cell.face_area(1);  // dF_ext on the axial wall: -dq A
    return b;
  }

  // K^-1 b for the load of a unit dq (load_vector): a single DOF, the axial wall.
  Eigen::VectorXd response(double direction) {
    return solver_.solve_unit(net_.dofs.wall[1], -direction * s_.cell.face_area(1));
  }

  // Brings the solver to the tangent of the current statuses: a fresh factorization of K when the
  // low-rank part grew too large or old (or a caller asked for one), otherwise the low-rank change of
  // every contact whose status differs from the one the solver holds and of every grain that left or
  // rejoined the network since (the pin of pin_departed_grains, added or taken off: rank 3). Grains
  // leave and rejoin hundreds of times on a path of thousands of disks; a factorization each time was
  // most of the factorizations.
  bool factor() {
    bool refactor = !pattern_ready_ || refactor_pending_ || !factor_ok_ || events_ - factored_at_event_ > kMaxFactorAge;
    auto same = [&](std::size_t c) {
      return solver_status_[c] == net_.status[c] && (net_.status[c] != ContactStatus::sliding || solver_sign_[c] == net_.slide_sign[c]);
    };
    auto pinned_alike = [&](std::size_t g) { return solver_pinned_[g] == !net_.in_network[g] || !has_dofs(g); };
    if (!refactor && solver_.rank() > kMaxLowRank) {
      // The status iterations flip contacts back and forth, and every flip added its rank: the net
      // change of K against K0 (the contacts and pins that differ from K0's) is often a fraction of
      // it. The solver goes back to K0 and takes that net change below, unless it is large too.
      int net_rank = 0;
      for (std::size_t c = 0; c < net_.size() && !refactor; ++c) {
        const bool like_k0 = k0_status_[c] == net_.status[c] && (net_.status[c] != ContactStatus::sliding || k0_sign_[c] == net_.slide_sign[c]);
        refactor = !like_k0 && (net_rank += 2) > kMaxLowRank / 2;
      }
      for (std::size_t g = 0; g < k0_pinned_.size() && !refactor; ++g)
        refactor = k0_pinned_[g] != !net_.in_network[g] && has_dofs(g) && (net_rank += 3) > kMaxLowRank / 2;
      if (!refactor) {
        solver_.drop_updates();
        solver_status_ = k0_status_;
        solver_sign_ = k0_sign_;
        solver_pinned_ = k0_pinned_;
        ++rebased_updates_;
      }
    }
    if (!refactor) {
      // Many changes at once (a complementarity solution, an enumeration's first trial): each update
      // refreshes the dense capacitance, O(rank^3), so past the rank limit a factorization is cheaper.
      int changes = 0;
      for (std::size_t c = 0; c < net_.size() && !refactor; ++c) refactor = !same(c) && ++changes > kMaxLowRank / 2;
      for (std::size_t g = 0; g < solver_pinned_.size() && !refactor; ++g)
        refactor = !pinned_alike(g) && (changes += 3) > kMaxLowRank / 2;
    }
    if (!refactor) {
      // Each update must leave the operator regular: the pins of departing grains go on before their
      // contacts are taken out, those of rejoining grains come off after their contacts are in.
      auto update_pins = [&](bool departing) {
        for (std::size_t g = 0; g < solver_pinned_.size(); ++g) {
          if (pinned_alike(g) || net_.in_network[g] == departing) continue;
          const GrainPin pin = grain_pin(static_cast<std::uint32_t>(g));
          solver_pinned_[g] = departing;
          ++low_rank_updates_;
          const Eigen::MatrixXd change = (departing ? 1.0 : -1.0) * pin.block.topLeftCorner(pin.count, pin.count);
          if (!solver_.update(pin.dof.data(), pin.count, change)) return false;
        }
        return true;
      };
      if (!update_pins(true)) return full_factorization();
      for (std::size_t c = 0; c < net_.size(); ++c) {
        if (same(c)) continue;
        const auto before = contact_block(s_, net_, c, def_.parts, solver_status_[c], solver_sign_[c]);
        const auto after = contact_block(s_, net_, c, def_.parts, net_.status[c], net_.slide_sign[c]);
        const Eigen::MatrixXd change = (after.block - before.block).topLeftCorner(after.count, after.count);
        solver_status_[c] = net_.status[c];
        solver_sign_[c] = net_.slide_sign[c];
        ++low_rank_updates_;
        if (!solver_.update(after.dof.data(), after.count, change)) return full_factorization();  // confirm
      }
      if (!update_pins(false)) return full_factorization();
      return true;
    }
    return full_factorization();
  }

  // The diagonal spring that holds a grain out of the network in K (pin_departed_grains): stiff as
  // a mean contact, so K's conditioning does not change with it.
  struct GrainPin {
    std::array<int, 3> dof{};
    int count = 0;
    Eigen::Matrix3d block = Eigen::Matrix3d::Zero();
  };
  GrainPin grain_pin(std::uint32_t g) const {
    GrainPin pin;
    if (const int tr = net_.dofs.translation[g]; tr >= 0)
      for (int a = 0; a < 2; ++a) {
        pin.dof[pin.count] = tr + a;
        pin.block(pin.count, pin.count) = mean_normal_stiffness_;
        ++pin.count;
      }
    if (const int rot = net_.dofs.rotation[g]; rot >= 0) {
      pin.dof[pin.count] = rot;
      pin.block(pin.count, pin.count) = mean_normal_stiffness_ * mean_radius_ * mean_radius_;
      ++pin.count;
    }
    return pin;
  }

  // Grains that left the network keep their DOFs (the numbering of the initial network holds along
  // the path): their contacts are open, so their rows and columns of K hold explicit zeros, and a
  // diagonal spring pins them. They decouple exactly (their displacement is zero, they exert
  // nothing: the physics of a grain removed from the system), and K keeps its sparsity pattern, so
  // the symbolic analysis of the first factorization serves the whole path (a new one after each
  // departure cost about as much as six refactorizations, measured at 4900 disks).
  void pin_departed_grains() {
    for (std::size_t g = 0; g < s_.particles.size(); ++g) {
      if (net_.in_network[g]) continue;
      const GrainPin pin = grain_pin(static_cast<std::uint32_t>(g));
      for (int k = 0; k < pin.count; ++k) {
        // Every DOF has its diagonal entry in K's pattern: a pin that found none would leave K singular.
        const bool in_pattern = assembly_.add_to_diagonal(pin.dof[k], pin.block(k, k));
        STAIRCASE_ASSERT(in_pattern, "the pin of a departed grain is on K's diagonal");
      }
    }
  }

  bool full_factorization() {
    if (!assembly_.ready()) assembly_.build(s_, net_, def_.parts, applied_stress());
    const auto& k = assembly_.assemble(s_, net_, def_.parts, applied_stress());
    pin_departed_grains();
    const bool ok = solver_.factorize(k, pattern_ready_);
    factor_ok_ = ok;  // a failed factorization is no base for low-rank updates
    pattern_ready_ = true;
    refactor_pending_ = false;
    solver_status_ = net_.status;
    solver_sign_ = net_.slide_sign;
    solver_pinned_.resize(s_.particles.size());
    for (std::size_t g = 0; g < solver_pinned_.size(); ++g) solver_pinned_[g] = !net_.in_network[g];
    k0_status_ = solver_status_;
    k0_sign_ = solver_sign_;
    k0_pinned_ = solver_pinned_;
    factored_at_event_ = events_;
    return ok;
  }

  // du_N and du_T of every contact for the DOF increment u, in the current geometry.
  void contact_increments(const Eigen::VectorXd& u, std::vector<double>& dn, std::vector<double>& dt) const {
    dn.resize(net_.size());
    dt.resize(net_.size());
    for (std::size_t c = 0; c < net_.size(); ++c) {
      const auto& g = geometry(c);
      Vec<2> du = Vec<2>::Zero();
      for_each_contact_term(net_, c, g, [&](int dof, const Vec<2>& coefficient) { du += coefficient * u[dof]; });
      dn[c] = du.dot(g.normal);
      dt[c] = du[1] * g.normal[0] - du[0] * g.normal[1];
    }
  }

  bool associated() const { return def_.parts.sliding_rule == SlidingRule::associated; }

  // The geometry of contact c in the current configuration, computed for all contacts once per
  // configuration (the path reads it about ten times per contact and event).
  const ContactGeometry<2>& geometry(std::size_t c) const {
    if (!geometry_valid_) {
      geometry_cache_.resize(net_.size());
      overlap_cache_.resize(net_.size());
      for (std::size_t d = 0; d < net_.size(); ++d) {
        geometry_cache_[d] = contact_geometry(s_, net_, d);
        overlap_cache_[d] = geometry_cache_[d].overlap;
      }
      geometry_valid_ = true;
    }
    return geometry_cache_[c];
  }

  bool at_cone(std::size_t c, const ContactGeometry<2>& g) const {
    const double f_n = normal_force(s_, net_, c, g);
    return std::abs(net_.tangential_force[c]) >= net_.friction[c] * f_n * (1.0 - 1e-9);
  }

  // A contact at the apex of its Coulomb cone (F_N = F_T = 0, touching): closed with no normal force
  // left, or open with no gap. Under the associated rule every open contact is at the apex: its
  // separation is plastic dilation, not a gap (see status_check).
  bool at_apex(std::size_t c, const ContactGeometry<2>& g) const {
    if (net_.status[c] == ContactStatus::open)
      return associated() || g.overlap - net_.plastic_overlap[c] >= -kApexGap * mean_overlap_;
    return !(normal_force(s_, net_, c, g) > analysis::kDefaultForceTolerance * mean_normal_force_);
  }

  // F_T on the Coulomb cone, to the rounding of the statuses (a sliding contact, or a sticking one
  // that reached the cone and stuck at a reversal).
  bool on_cone(std::size_t c, const ContactGeometry<2>& g) const {
    return std::abs(net_.tangential_force[c]) >= net_.friction[c] * normal_force(s_, net_, c, g) * (1.0 - kConeRounding);
  }

  // How far the status of contact c is from consistent with the response (dn_, dt_) per unit dq:
  // 0 when it is consistent (to rounding), else the violation in units of the rounding allowed, with
  // the status (and slide sign) the response asks for in want, want_sign (theory 10.3, 10.3.1).
  //
  // Away from the apex: a sliding contact goes on sliding iff s dF_T^trial >= mu dF_N^trial, a
  // sticking contact on the cone slides iff its trial increment points out of it; an open contact
  // with a gap is free.
  //
  // At the apex the three statuses partition the trial increments (dF_N, dF_T) = -(K_N du_N, K_T du_T):
  //   sticking  iff the trial lies in the cone, mu dF_N >= |dF_T|;
  //   open      iff the contact does not press: du_N >= 0 (non-associated, a unilateral contact), or,
  //             associated, iff du lies in the dual cone, du_N >= mu |du_T| (the plastic flow of a
  //             standard material at the apex is any outward normal of the cone there: the polar
  //             cone; this is the return of the trial to the apex in the metric of K^-1);
  //   sliding   otherwise, on the face of the trial's side, s = sign(dF_T) (F_T = 0 says nothing):
  //             then F_N grows, -K_N du_N > 0 (non-associated) or -k_a (du_N + s mu du_T) > 0.
  // Each contact thus has exactly one consistent status for a given response. With the "open iff
  // du_N >= 0" of a gap under the associated rule, a contact closing at the apex with a large slip
  // had none (open closes it, sticking leaves the cone, sliding dilates it open again).
  double status_check(std::size_t c, const ContactGeometry<2>& g, ContactStatus& want, double& want_sign) const {
    const double mu = net_.friction[c];
    const ContactStatus status = net_.status[c];
    want = status;
    want_sign = net_.slide_sign[c];
    const bool apex = at_apex(c, g);
    if (!apex && (status == ContactStatus::open || mu == 0.0)) return 0.0;
    const auto k = contact_stiffness(s_, net_, c, g.overlap);
    const double trial_n = -k.normal * dn_[c], trial_t = -k.tangential * dt_[c];
    const double scale = kStatusRounding * (std::abs(trial_n) * std::max(mu, 1.0) + std::abs(trial_t)) + 1e-300;
    double violation = 0.0;
    if (apex) {
      const double inside = mu * trial_n - std::abs(trial_t);  // >= 0: the trial is in the cone
      const double opening = associated() ? -trial_n - mu * k.normal * std::abs(dt_[c]) : -trial_n;  // K_N du_N [- mu K_N |du_T|]
      const double ka = mu > 0.0 && associated() ? k.normal * k.tangential / (k.tangential + mu * mu * k.normal) : k.normal;
      switch (status) {
        case ContactStatus::open: violation = -opening; break;
        case ContactStatus::sticking: violation = mu > 0.0 ? -inside : kInfinity; break;
        case ContactStatus::sliding: {
          const double s = net_.slide_sign[c];
          const double rate_n = associated() ? -ka * (dn_[c] + s * mu * dt_[c]) : trial_n;
          violation = -rate_n * k.normal / ka;  // F_N may not fall below zero (in units of K_N du)
          if (mu > 0.0) violation = std::max(violation, mu * trial_n - s * trial_t);  // the loading condition
          break;
        }
      }
      if (!(violation > scale)) return 0.0;
      if (mu > 0.0 && inside >= 0.0) {
        want = ContactStatus::sticking;
      } else if (opening >= 0.0) {
        want = ContactStatus::open;
      } else {
        want = ContactStatus::sliding;
        want_sign = trial_t >= 0.0 ? 1.0 : -1.0;
      }
      return std::min(violation, std::numeric_limits<double>::max()) / scale;
    }
    if (status == ContactStatus::sliding) {
      violation = mu * trial_n - net_.slide_sign[c] * trial_t;  // > 0: it sticks
      want = ContactStatus::sticking;
    } else if (at_cone(c, g)) {
      const double sign = net_.tangential_force[c] >= 0.0 ? 1.0 : -1.0;
      violation = sign * trial_t - mu * trial_n;  // > 0: it slides
      want = ContactStatus::sliding;
      want_sign = sign;
    }
    return violation > scale ? violation / scale : 0.0;
  }

  struct Flip {
    std::size_t contact;
    ContactStatus status;
    double sign;
    double violation;
  };

  // Non-associated rule: the force of a sliding contact does not depend on its du_T, so a grain
  // whose frictional contacts all slide has a rotation that nothing resists, and K is singular (the
  // grain's rotation column vanishes). Such a status set is never the consistent one: turning the
  // grain changes du_T at all its contacts in the same sense, against the slip of the contacts
  // whose friction torques balance the others'; those stick. So for each grain that the flips would
  // leave without a sticking contact, one is kept (or made) sticking: the one whose flip to sliding
  // is the least violated, else the slider closest to sticking (mu dF_N^trial - s dF_T^trial
  // largest). Its own check then tells whether it may stick. Returns those grains.
  std::vector<std::uint32_t> keep_rotations_resisted(std::vector<Flip>& flips) const {
    std::vector<std::uint32_t> guarded;
    if (associated()) return guarded;
    std::vector<ContactStatus> next = net_.status;
    std::vector<int> flip_of(net_.size(), -1);
    for (std::size_t k = 0; k < flips.size(); ++k) {
      next[flips[k].contact] = flips[k].status;
      flip_of[flips[k].contact] = static_cast<int>(k);
    }
    std::vector<int> frictional(s_.particles.size(), 0), sticking(s_.particles.size(), 0);
    auto count = [&](std::size_t c, int sign) {
      if (next[c] == ContactStatus::open || net_.friction[c] == 0.0) return;
      for (std::uint32_t g : {net_.grain_i[c], net_.is_wall(c) ? std::uint32_t(-1) : net_.grain_j[c]}) {
        if (g == std::uint32_t(-1)) continue;
        frictional[g] += sign;
        if (next[c] == ContactStatus::sticking) sticking[g] += sign;
      }
    };
    for (std::size_t c = 0; c < net_.size(); ++c) count(c, 1);
    for (std::size_t c = 0; c < net_.size(); ++c) {
      for (std::uint32_t g : {net_.grain_i[c], net_.is_wall(c) ? std::uint32_t(-1) : net_.grain_j[c]}) {
        if (g == std::uint32_t(-1) || !net_.in_network[g] || frictional[g] == 0 || sticking[g] > 0) continue;
        // Grain g has no sticking contact: choose the one to keep sticking among its sliders.
        std::size_t best = net_.size();
        double best_score = -kInfinity;
        bool best_is_flip = false;
        for (std::size_t d = 0; d < net_.size(); ++d) {
          if (next[d] != ContactStatus::sliding || net_.friction[d] == 0.0) continue;
          if (net_.grain_i[d] != g && (net_.is_wall(d) || net_.grain_j[d] != g)) continue;
          const bool is_flip = flip_of[d] >= 0 && net_.status[d] == ContactStatus::sticking;
          double score;
          if (is_flip) {
            score = -flips[flip_of[d]].violation;
          } else {
            const auto k = contact_stiffness(s_, net_, d, geometry(d).overlap);
            score = d < dn_.size() ? -net_.friction[d] * k.normal * dn_[d] + net_.slide_sign[d] * k.tangential * dt_[d] : 0.0;
          }
          if ((is_flip && !best_is_flip) || ((is_flip == best_is_flip) && score > best_score)) {
            best = d;
            best_score = score;
            best_is_flip = is_flip;
          }
        }
        if (best == net_.size()) continue;
        count(best, -1);
        next[best] = ContactStatus::sticking;
        count(best, 1);
        if (best_is_flip) {
          flips[flip_of[best]].status = ContactStatus::sticking;  // dropped below
        } else {
          flip_of[best] = static_cast<int>(flips.size());
          flips.push_back({best, ContactStatus::sticking, net_.slide_sign[best], 0.0});
        }
        guarded.push_back(g);
      }
    }
    // A flip "to" the status the contact has is none.
    flips.erase(std::remove_if(flips.begin(), flips.end(),
                               [&](const Flip& f) { return f.status == net_.status[f.contact] && f.sign == net_.slide_sign[f.contact]; }),
                flips.end());
    return guarded;
  }

  // The closed frictional contacts of the given grains.
  std::vector<std::size_t> contacts_of(const std::vector<std::uint32_t>& grains) const {
    std::vector<bool> of(s_.particles.size(), false);
    for (std::uint32_t g : grains) of[g] = true;
    std::vector<std::size_t> contacts;
    for (std::size_t c = 0; c < net_.size(); ++c) {
      if (net_.status[c] == ContactStatus::open || net_.friction[c] == 0.0) continue;
      if (of[net_.grain_i[c]] || (!net_.is_wall(c) && of[net_.grain_j[c]])) contacts.push_back(c);
    }
    return contacts;
  }

  // The contacts whose flips cycle (flipped at least twice), and the other closed contacts of a
  // grain that two of them share: such a grain typically has every contact sliding, a rotation no
  // slider resists, and needs one of its contacts to stick.
  std::vector<std::size_t> cycling_contacts(const std::vector<int>& flipped) const {
    std::vector<int> touches(s_.particles.size(), 0);
    std::vector<bool> chosen(net_.size(), false);
    for (std::size_t c = 0; c < net_.size(); ++c) {
      if (flipped[c] < 2) continue;
      chosen[c] = true;
      ++touches[net_.grain_i[c]];
      if (!net_.is_wall(c)) ++touches[net_.grain_j[c]];
    }
    for (std::size_t c = 0; c < net_.size(); ++c) {
      if (net_.status[c] == ContactStatus::open) continue;
      if (touches[net_.grain_i[c]] >= 2 || (!net_.is_wall(c) && touches[net_.grain_j[c]] >= 2)) chosen[c] = true;
    }
    std::vector<std::size_t> contacts;
    for (std::size_t c = 0; c < net_.size(); ++c)
      if (chosen[c]) contacts.push_back(c);
    return contacts;
  }

  // The largest normal force of each grain's closed contacts.
  std::vector<double> largest_contact_forces() const {
    std::vector<double> largest(s_.particles.size(), 0.0);
    for (std::size_t c = 0; c < net_.size(); ++c) {
      if (net_.status[c] == ContactStatus::open) continue;
      const double f_n = normal_force(s_, net_, c, geometry(c));
      largest[net_.grain_i[c]] = std::max(largest[net_.grain_i[c]], f_n);
      if (!net_.is_wall(c)) largest[net_.grain_j[c]] = std::max(largest[net_.grain_j[c]], f_n);
    }
    return largest;
  }

  // The grains of a local mechanism of the response u (see run): each moving more than
  // def.divergence_factor times the axial wall. Empty if there is none.
  std::vector<std::uint32_t> mechanism_grains(const Eigen::VectorXd& u) const {
    std::vector<std::uint32_t> grains;
    const double limit = def_.divergence_factor * std::abs(u[net_.dofs.wall[1]]);
    if (!(limit > 0.0)) return grains;
    for (std::uint32_t g = 0; g < s_.particles.size(); ++g) {
      if (!net_.in_network[g]) continue;
      GrainMove move;
      if (const int tr = net_.dofs.translation[g]; tr >= 0) move.size = std::max(std::abs(u[tr]), std::abs(u[tr + 1]));
      if (const int rot = net_.dofs.rotation[g]; rot >= 0) move.size = std::max(move.size, s_.particles.radius[g] * std::abs(u[rot]));
      if (!(move.size <= limit)) grains.push_back(g);
    }
    return grains;
  }

  // The given grains that carry less than kWeakGrainForce of the mean normal force on each contact
  // leave the network; with all_weak, only if every one of them does (a grain that carries load is
  // part of the end: the path ends). True if any left.
  bool rescue_weak_grains(const std::vector<std::uint32_t>& grains, bool all_weak) {
    const std::vector<double> largest = largest_contact_forces();
    auto weak = [&](std::uint32_t g) { return largest[g] < kWeakGrainForce * mean_normal_force_; };
    if (all_weak && !std::all_of(grains.begin(), grains.end(), weak)) return false;
    bool any = false;
    for (std::uint32_t g : grains) {
      if (!net_.in_network[g] || !weak(g)) continue;
      remove_grain(g);
      ++rescued_grains_;
      any = true;
    }
    if (any) {
      refactor_pending_ = true;
      prune_rattlers();
    }
    return any;
  }

  // Grain g leaves the network: its closed contacts open (it is pinned in K, pin_departed_grains).
  void remove_grain(std::uint32_t g) {
    for (std::size_t d = 0; d < net_.size(); ++d)
      if (net_.status[d] != ContactStatus::open && (net_.grain_i[d] == g || (!net_.is_wall(d) && net_.grain_j[d] == g)))
        open_contact(d, geometry(d));
    net_.in_network[g] = false;
  }

  // The grains of the given contacts that carry almost no force (every contact below kFlickerForce
  // of the mean normal force) leave the network: they have no consistent status because they are
  // squeezed out of their cage (two contacts on the cone closing like a wedge), a rearrangement
  // that carries no load. True if any did.
  // Grains of the given contacts that stay (they carry more force) are noted in unsettled_grains_.
  bool expel_weak_grains(const std::vector<std::size_t>& contacts) {
    const std::vector<double> largest = largest_contact_forces();
    bool any = false;
    for (std::size_t c : contacts) {
      for (std::uint32_t g : {net_.grain_i[c], net_.is_wall(c) ? net_.grain_i[c] : net_.grain_j[c]}) {
        if (!net_.in_network[g]) continue;
        if (!(largest[g] < kFlickerForce * mean_normal_force_)) {
          if (std::find(unsettled_grains_.begin(), unsettled_grains_.end(), g) == unsettled_grains_.end()) unsettled_grains_.push_back(g);
          continue;
        }
        remove_grain(g);
        ++expelled_grains_;
        any = true;
      }
    }
    if (any) {
      refactor_pending_ = true;
      prune_rattlers();
    }
    return any;
  }

  struct Enumeration {
    std::size_t tried = 0;       // combinations solved (0: too many to try)
    std::size_t consistent = 0;  // of which consistent, every contact of the network checked
  };

  // Every combination of the statuses of the given contacts (the others as they are): at the apex
  // the statuses open, sticking and sliding on either face, elsewhere sticking or sliding (an open
  // contact with a gap is consistent whatever the response). The first consistent combination is
  // kept and its response returned in u; if none is, the statuses are restored. A consistent
  // combination exists and is unique when the incremental problem is well posed; the flips of a
  // guess-solve-check iteration, which changes every inconsistent contact at once, can cycle
  // around it (two contacts of one grain, each consistent only when the other has flipped).
  Enumeration enumerate(double direction, const std::vector<std::size_t>& contacts, Eigen::VectorXd& u) {
    struct Option {
      ContactStatus status;
      double sign;
    };
    std::vector<std::vector<Option>> options;
    std::size_t combinations = 1;
    for (std::size_t c : contacts) {
      const auto g = geometry(c);
      const bool frictional = net_.friction[c] > 0.0;
      std::vector<Option> o;
      if (at_apex(c, g)) {
        o.push_back({ContactStatus::open, 1.0});
        if (frictional) o.push_back({ContactStatus::sticking, 1.0});
        o.push_back({ContactStatus::sliding, 1.0});
        if (frictional) o.push_back({ContactStatus::sliding, -1.0});
      } else if (net_.status[c] != ContactStatus::open && frictional) {
        o.push_back({ContactStatus::sticking, 1.0});
        // Sliding only on the cone: a contact inside it cannot slide, and set sliding there it
        // would jump onto the cone at the next move (F_T = s mu F_N), a force jump that no
        // response predicted (3.9e-2 P a at one step of the 4900-disk path, which the corrections
        // then took tens of iterations to remove).
        if (on_cone(c, g)) o.push_back({ContactStatus::sliding, net_.tangential_force[c] >= 0.0 ? 1.0 : -1.0});
      } else {
        o.push_back({net_.status[c], net_.slide_sign[c]});
      }
      combinations *= o.size();
      if (combinations > kMaxCombinations) return {};
      options.push_back(std::move(o));
    }
    struct Saved {
      ContactStatus status;
      double sign, tangential_force, plastic_overlap;
    };
    std::vector<Saved> saved;
    for (std::size_t c : contacts) saved.push_back({net_.status[c], net_.slide_sign[c], net_.tangential_force[c], net_.plastic_overlap[c]});
    auto set = [&](std::size_t k, const Option& o) {
      const std::size_t c = contacts[k];
      net_.status[c] = o.status;
      net_.slide_sign[c] = o.sign;
      net_.tangential_force[c] = saved[k].tangential_force;
      net_.plastic_overlap[c] = saved[k].plastic_overlap;
      if (o.status == ContactStatus::open) open_contact(c, geometry(c));
    };
    Enumeration e;
    std::vector<std::size_t> index(contacts.size(), 0), chosen;
    double best_work = 0.0;
    const Eigen::VectorXd b = load_vector(direction);  // no grain leaves the network here
    for (std::size_t combination = 0; combination < combinations; ++combination) {
      for (std::size_t k = 0, rest = combination; k < contacts.size(); ++k) {
        index[k] = rest % options[k].size();
        rest /= options[k].size();
        set(k, options[k][index[k]]);
      }
      ++e.tried;
      std::vector<Flip> none;
      if (!keep_rotations_resisted(none).empty()) continue;  // a grain would turn freely: K singular
      if (!factor()) continue;
      const Eigen::VectorXd trial = response(direction);
      ++status_iterations_;
      if (!trial.allFinite()) continue;
      contact_increments(trial, dn_, dt_);
      bool consistent = true;
      for (std::size_t c = 0; c < net_.size() && consistent; ++c) {
        if (net_.status[c] == ContactStatus::open && !in_network(c)) continue;
        ContactStatus want;
        double want_sign;
        consistent = status_check(c, geometry(c), want, want_sign) == 0.0;
      }
      if (!consistent) continue;
      // Several consistent combinations: the response is not unique (a grain may roll on one
      // contact or on another). The one kept has the largest second-order work b . u, the lowest
      // incremental potential u.K u / 2 - b.u = -b.u / 2 of a symmetric tangent: the softest branch.
      const double work = b.dot(trial);
      if (e.consistent++ == 0 || work > best_work) {
        chosen = index;
        u = trial;
        best_work = work;
      }
    }
    ++status_enumerations_;
    if (e.consistent > 1) ++ambiguous_statuses_;
    for (std::size_t k = 0; k < contacts.size(); ++k) {
      if (e.consistent > 0) {
        set(k, options[k][chosen[k]]);
        if (saved[k].status != net_.status[contacts[k]] || saved[k].sign != net_.slide_sign[contacts[k]]) ++status_flips_;
      } else {
        set(k, {saved[k].status, saved[k].sign});
        net_.plastic_overlap[contacts[k]] = saved[k].plastic_overlap;
      }
    }
    if (e.consistent > 0) {
      factor();
      contact_increments(u, dn_, dt_);
    }
    return e;
  }

  // The statuses of the contacts on their cone or at its apex decided at once, as the linear
  // complementarity problem they form (rate_complementarity.hpp), by Lemke's method: a complete
  // pivoting method where the flips of the iteration below cycle or stall. False, with the
  // statuses as they were, when the LCP ends on a ray (the note gives its evidence) or the statuses
  // it gives leave K singular.
  //
  // Non-associated, an apex contact enters the LCP with one face and its opening (see below), so an
  // opening keeps the tangential spring that a real opening drops: the solution's response is then
  // not the tangent's, and other contacts come out inconsistent. Such contacts are opened outright
  // and the LCP solved again without them; their own check then says whether they may stay open.
  // flipped: how often the iteration flipped each contact (the warm start leaves those out of its
  // guess).
  bool complementarity_response(double direction, const std::vector<int>& flipped, Eigen::VectorXd& u, std::string& note) {
    const std::vector<ContactStatus> saved_status = net_.status;
    const std::vector<double> saved_sign = net_.slide_sign, saved_force = net_.tangential_force;
    const std::vector<double> saved_plastic = net_.plastic_overlap;
    // A round prunes the grains that its solution leaves without enough contacts: a failed round's
    // pruning goes with its statuses, or the next round would skip closed contacts of grains it
    // holds pinned out of the network.
    const std::vector<bool> saved_in_network = net_.in_network;
    const std::vector<double> saved_failed_rejoin = failed_rejoin_q_;
    auto restore_statuses = [&] {
      net_.status = saved_status;
      net_.slide_sign = saved_sign;
      net_.tangential_force = saved_force;
      net_.plastic_overlap = saved_plastic;
      net_.in_network = saved_in_network;
      failed_rejoin_q_ = saved_failed_rejoin;
    };
    std::vector<std::uint8_t> released(net_.size(), 0);
    for (int round = 0;; ++round) {
      std::vector<std::size_t> opened_apex;
      if (complementarity_round(direction, released, flipped, u, note, opened_apex)) return true;
      restore_statuses();
      if (opened_apex.empty() || round + 1 >= kMaxApexReleaseRounds) return false;
      for (std::size_t c : opened_apex) released[c] = 1;
    }
  }

  // One LCP solution with the apex contacts marked in released opened beforehand. True with u and
  // the statuses of a consistent solution; else false, the statuses left to the caller to restore,
  // and opened_apex the apex contacts that the solution opened with their tangential spring kept.
  bool complementarity_round(double direction, const std::vector<std::uint8_t>& released, const std::vector<int>& flipped,
                             Eigen::VectorXd& u, std::string& note, std::vector<std::size_t>& opened_apex) {
    ++lcp_solves_;
    const std::vector<ContactStatus> prior_status = net_.status;
    const std::vector<double> prior_sign = net_.slide_sign;
    std::vector<RateVariable> variables;
    std::vector<std::size_t> apex;
    for (std::size_t c = 0; c < net_.size(); ++c) {
      if (!in_network(c)) continue;
      const auto& g = geometry(c);
      const double mu = net_.friction[c];
      const auto k = contact_stiffness(s_, net_, c, g.overlap);
      if (at_apex(c, g)) {
        if (released[c]) {
          open_contact(c, g);
          continue;
        }
        apex.push_back(c);
        if (net_.status[c] == ContactStatus::open) net_.plastic_overlap[c] = g.overlap;  // touching
        net_.status[c] = mu > 0.0 ? ContactStatus::sticking : ContactStatus::sliding;
        net_.tangential_force[c] = 0.0;
        continue;
      }
      if (net_.status[c] == ContactStatus::open || mu == 0.0) continue;
      if (net_.status[c] != ContactStatus::sliding && !on_cone(c, g)) continue;
      const double sign = net_.status[c] == ContactStatus::sliding ? net_.slide_sign[c]
                                                                    : (net_.tangential_force[c] >= 0.0 ? 1.0 : -1.0);
      variables.push_back(cone_face(c, sign, mu, k.normal, k.tangential, associated()));
      net_.status[c] = ContactStatus::sticking;
      net_.slide_sign[c] = sign;
    }
    // A fresh K0: near q1 the response amplifies the drift of the geometric terms of an older one,
    // and the solution's statuses must be checked on the tangent the LCP was formed with.
    refactor_pending_ = true;
    if (!factor()) {
      note = " (the tangent with every contact on its cone or apex sticking is singular)";
      return false;
    }
    const Eigen::VectorXd base = response(direction);
    ++status_iterations_;
    contact_increments(base, dn_, dt_);
    for (std::size_t c : apex) {
      // Non-associated, the two faces of the apex would give the LCP a null direction (their slips
      // cancel: lambda+ = lambda- changes nothing), on which Lemke's method can end: the face is
      // the one the sticking response pushes the tangential force towards.
      const auto k = contact_stiffness(s_, net_, c, geometry(c).overlap);
      const double face = -k.tangential * dt_[c] >= 0.0 ? 1.0 : -1.0;
      for (const RateVariable& v : apex_variables(c, net_.friction[c], k.normal, k.tangential, associated()))
        if (associated() || v.mode == RateMode::open || (v.mode == RateMode::slide_positive) == (face > 0.0)) variables.push_back(v);
    }
    geometry(0);
    const RateLcp lcp = assemble_rate_lcp(net_, geometry_cache_, variables, base,
                                          [&](const Eigen::VectorXd& r) { return solver_.solve(r); });
    LcpOptions lcp_options;
    lcp_options.threads = serial_.saved();  // the caller's threads: the path itself runs on one
    // The warm start's guess: the variables of contacts that slide on that face, or are open, in
    // the statuses the iteration left, but for those it flipped. Lemke's path from the guess
    // brings in what it misses in a few pivots, but seldom takes out a variable it should not
    // hold (a contact the iteration made slide where it sticks), and the contacts it flipped are
    // where it is wrong.
    if (def_.warm_lcp) {
      lcp_options.start.reserve(variables.size());
      for (const RateVariable& v : variables) {
        const ContactStatus before = prior_status[v.contact];
        const bool slides_on_face =
            before == ContactStatus::sliding && (prior_sign[v.contact] > 0.0) == (v.mode == RateMode::slide_positive);
        const bool guessed = v.mode == RateMode::open ? before == ContactStatus::open : slides_on_face;
        const bool was_flipped = v.contact < flipped.size() && flipped[v.contact] > 0;
        lcp_options.start.push_back(guessed && !was_flipped);
      }
    }
    const LcpResult solution = solve_lcp_lemke(lcp.m, lcp.q, lcp_options);
    if (solution.warm_started) ++lcp_warm_solves_;
    if (solution.status != LcpStatus::solved) {
      if (solution.status == LcpStatus::ray) {
        // The ray's multipliers: lambda >= 0 on the contacts it makes slide or open, along which the
        // form lambda . M lambda, the second-order work of those plastic rates in the LCP's metric,
        // is negative.
        const Eigen::VectorXd& ray = solution.ray;
        note = fmt::format(" (Lemke's method on the {} status variables of the contacts on their cone or apex ends on a "
                           "secondary ray after {} pivots: plastic rates on {} of them with lambda . M lambda = {:.3g} "
                           "lambda . D lambda)",
                           variables.size(), solution.pivots, (ray.array() > 0.0).count(),
                           ray.dot(lcp.m * ray) / ray.dot(lcp.m.diagonal().cwiseProduct(ray)));
      } else {
        note = fmt::format(" (Lemke's method on the {} status variables of the contacts on their cone or apex: {} after {} pivots)",
                           variables.size(), to_string(solution.status), solution.pivots);
      }
      return false;
    }
    // The statuses of the solution: a positive multiplier slides (or opens) its contact.
    std::vector<std::uint8_t> face_pos(net_.size(), 0), face_neg(net_.size(), 0), opens(net_.size(), 0);
    for (std::size_t k = 0; k < variables.size(); ++k) {
      if (!(solution.z[static_cast<Eigen::Index>(k)] > 0.0)) continue;
      const RateVariable& v = variables[k];
      (v.mode == RateMode::open ? opens : v.mode == RateMode::slide_positive ? face_pos : face_neg)[v.contact] = 1;
    }
    for (const RateVariable& v : variables) {
      const std::size_t c = v.contact;
      const auto& g = geometry(c);
      if (opens[c] || (associated() && face_pos[c] && face_neg[c])) {
        open_contact(c, g);
      } else if (face_pos[c] || face_neg[c]) {
        net_.status[c] = ContactStatus::sliding;
        net_.slide_sign[c] = face_pos[c] ? 1.0 : -1.0;
        net_.tangential_force[c] = net_.slide_sign[c] * net_.friction[c] * normal_force(s_, net_, c, g);
      }
    }
    prune_rattlers();
    if (!factor()) {
      note = " (the statuses of the complementarity solution leave the tangent singular)";
      return false;
    }
    u = response(direction);
    ++status_iterations_;
    if (!u.allFinite()) {
      note = " (the statuses of the complementarity solution leave the tangent singular)";
      return false;
    }
    contact_increments(u, dn_, dt_);
    std::size_t inconsistent = 0;
    for (std::size_t c = 0; c < net_.size(); ++c) {
      if (net_.status[c] == ContactStatus::open && !in_network(c)) continue;
      ContactStatus want;
      double want_sign;
      if (status_check(c, geometry(c), want, want_sign) > 0.0) ++inconsistent;
    }
    if (inconsistent == 0) return true;
    if (!associated())
      for (std::size_t c : apex)
        if (opens[c]) opened_apex.push_back(c);
    note = fmt::format(" ({} contacts inconsistent with the complementarity solution)", inconsistent);
    return false;
  }

  // Solves for the response to a unit dq with statuses made consistent with it (theory 10.3).
  bool consistent_response(double direction, Eigen::VectorXd& u, std::string& failure) {
    std::vector<int> flipped(net_.size(), 0);
    bool guard_enumerated = false;  // the grains without a sticking contact were enumerated once
    bool cycle_enumerated = false;  // so were the contacts that cycled
    std::string cycle_note;
    unsettled_grains_.clear();
    prune_rattlers();
    {  // events may have left a grain with no sticking contact
      std::vector<Flip> start;
      keep_rotations_resisted(start);
      for (const Flip& f : start) net_.status[f.contact] = f.status;
    }
    for (int iteration = 0; iteration < kMaxStatusIterations; ++iteration) {
      if (!factor()) {
        std::string note;
        if (complementarity_response(direction, flipped, u, note)) return true;
        failure = "singular consistent system (the factorization found no pivot)" + note;
        return false;
      }
      u = response(direction);
      ++status_iterations_;
      if (!u.allFinite()) {
        std::string note;
        if (complementarity_response(direction, flipped, u, note)) return true;
        failure = "singular consistent system (non-finite response)" + note;
        return false;
      }
      contact_increments(u, dn_, dt_);
      std::vector<Flip> flips;
      std::size_t worst = 0;
      double worst_violation = 0.0;
      for (std::size_t c = 0; c < net_.size(); ++c) {
        if (net_.status[c] == ContactStatus::open && !in_network(c)) continue;
        const auto g = geometry(c);
        Flip f{c, net_.status[c], net_.slide_sign[c], 0.0};
        const double violation = status_check(c, g, f.status, f.sign);
        f.violation = violation;
        if (violation > 0.0) {
          if (violation > worst_violation) {
            worst_violation = violation;
            worst = flips.size();
          }
          flips.push_back(f);
        }
      }
      if (flips.empty()) return true;
      // All at once first; one at a time (the worst) if that does not settle.
      if (iteration >= kMaxStatusIterations / 2) flips = {flips[worst]};
      std::vector<std::size_t> inconsistent;
      for (const Flip& f : flips) inconsistent.push_back(f.contact);
      const std::vector<Flip> unguarded = flips;
      const std::vector<std::uint32_t> guarded = keep_rotations_resisted(flips);
      if (flips.empty() && guard_enumerated) flips = unguarded;
      if (flips.empty()) {
        guard_enumerated = true;
        // Every inconsistent contact is the last sticking one of its grain: which of the grain's
        // contacts stick (with the other inconsistent contacts and those that cycled) is decided by
        // trying them all.
        std::vector<std::size_t> contacts = contacts_of(guarded);
        for (std::size_t c : cycling_contacts(flipped)) contacts.push_back(c);
        contacts.insert(contacts.end(), inconsistent.begin(), inconsistent.end());
        std::sort(contacts.begin(), contacts.end());
        contacts.erase(std::unique(contacts.begin(), contacts.end()), contacts.end());
        const Enumeration e = enumerate(direction, contacts, u);
        if (e.consistent > 0) return true;
        if (expel_weak_grains(contacts)) continue;
        // None with the rest of the network as it is: the flips go on, as asked, over the whole network.
        flips = unguarded;
      }
      // A contact that keeps flipping while it carries almost no force is about to open: its status
      // is undecided only by rounding, so it is opened rather than allowed to stall the path.
      bool opened = false;
      for (const Flip& f : flips) {
        const auto g = geometry(f.contact);
        if (++flipped[f.contact] >= 3 && net_.status[f.contact] != ContactStatus::open && !at_apex(f.contact, g) &&
            normal_force(s_, net_, f.contact, g) < kFlickerForce * mean_normal_force_) {
          open_contact(f.contact, g);
          opened = true;
          ++flicker_openings_;
        }
      }
      if (opened) {
        prune_rattlers();
        continue;
      }
      // A contact sent back to a status it had already left: the flips cycle. The statuses of the
      // contacts that cycle are then tried in every combination, the others kept (see enumerate).
      // If none is consistent, the flips go on (other contacts may have to change too).
      if (!cycle_enumerated &&
          std::any_of(flips.begin(), flips.end(), [&](const Flip& f) { return flipped[f.contact] >= kCycleFlips; })) {
        cycle_enumerated = true;
        const std::vector<std::size_t> cycling = cycling_contacts(flipped);
        const Enumeration e = enumerate(direction, cycling, u);
        if (e.consistent > 0) return true;
        if (expel_weak_grains(cycling)) continue;
        if (e.tried > 0)
          cycle_note = fmt::format(" (none of the {} combinations of the statuses of the {} contacts that cycled either)",
                                   e.tried, cycling.size());
      }
      for (const Flip& f : flips) {
        if (f.status == ContactStatus::open) {
          open_contact(f.contact, geometry(f.contact));
        } else {
          net_.status[f.contact] = f.status;
          net_.slide_sign[f.contact] = f.sign;
        }
        ++status_flips_;
      }
      if (std::any_of(flips.begin(), flips.end(), [](const Flip& f) { return f.status == ContactStatus::open; }))
        prune_rattlers();
    }
    std::string note;
    if (complementarity_response(direction, flipped, u, note)) return true;
    failure = fmt::format("no consistent set of contact statuses after {} iterations{}{}", kMaxStatusIterations, cycle_note, note);
    return false;
  }

  bool has_dofs(std::size_t g) const { return net_.dofs.translation[g] >= 0 || net_.dofs.rotation[g] >= 0; }

  // Both grains of contact c are in the network (an open contact of a grain that left it is gone).
  bool in_network(std::size_t c) const {
    return net_.in_network[net_.grain_i[c]] && (net_.is_wall(c) || net_.in_network[net_.grain_j[c]]);
  }

  // The largest step (in units of dq) before an event, with the rates of the last consistent
  // response. A contact at the apex whose status the response satisfies has none: its force grows
  // along a ray from the apex inside its domain (sticking, sliding), or it stays open.
  void first_event(double& step, std::size_t& contact, EventKind& kind, double& sign) const {
    for (std::size_t c = 0; c < net_.size(); ++c) {
      const auto g = geometry(c);
      if (at_apex(c, g)) {
        ContactStatus want;
        double want_sign;
        if (status_check(c, g, want, want_sign) == 0.0) continue;
      }
      const auto k = contact_stiffness(s_, net_, c, g.overlap);
      const double mu = net_.friction[c];
      auto consider = [&](double candidate, EventKind what, double face) {
        candidate = std::max(candidate, 0.0);
        if (candidate < step) {
          step = candidate;
          contact = c;
          kind = what;
          sign = face;
        }
      };
      if (net_.status[c] == ContactStatus::open) {
        const double gap_rate = -dn_[c];  // d(h - h_p)/dq
        const double h = g.overlap - net_.plastic_overlap[c];
        if (gap_rate > 0.0 && !associated() && in_network(c)) consider(-h / gap_rate, EventKind::closes, 0.0);
        continue;
      }
      const double f_n = normal_force(s_, net_, c, g);
      double rate_n = -k.normal * dn_[c], rate_t = -k.tangential * dt_[c];
      if (net_.status[c] == ContactStatus::sliding) {
        const double smu = net_.slide_sign[c] * mu;
        if (associated() && mu > 0.0)
          rate_n = -k.normal * k.tangential / (k.tangential + mu * mu * k.normal) * (dn_[c] + smu * dt_[c]);
      } else {
        const double f_t = net_.tangential_force[c];
        if (rate_t - mu * rate_n > 0.0) consider((mu * f_n - f_t) / (rate_t - mu * rate_n), EventKind::reaches_cone, 1.0);
        if (rate_t + mu * rate_n < 0.0) consider(-(mu * f_n + f_t) / (rate_t + mu * rate_n), EventKind::reaches_cone, -1.0);
      }
      if (rate_n < 0.0) consider(f_n / -rate_n, EventKind::opens, 0.0);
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
  Eigen::VectorXd dof_positions() const {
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
  void midpoint_increments(const Eigen::VectorXd& du, const Eigen::VectorXd& positions_before, std::vector<double>& dn,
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
  Eigen::VectorXd out_of_balance_now() const {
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
  double energy_rounding(double elastic_energy) const {
    return 2.0 * std::numeric_limits<double>::epsilon() * diameter_ / mean_overlap_ * std::abs(elastic_energy);
  }

  // A step from the current state by the increment the path follower is about to move it by
  // (restore() corrects that increment).
  // opening: the contact that the step's event opens (net_.size(): none).
  void begin_step(const Eigen::VectorXd& increment, std::size_t opening) {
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
  void add_opening_tension(Eigen::VectorXd& r) const {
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
  void restore() {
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
  void start_in_equilibrium() {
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
  void equilibrate_statuses() {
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

  // face: the side of the cone reached (+1, -1), which the sign of F_T does not give at the apex.
  void apply_event(std::size_t c, EventKind kind, double face) {
    const auto g = geometry(c);
    switch (kind) {
      case EventKind::reaches_cone: {
        const double f_n = normal_force(s_, net_, c, g);
        net_.status[c] = ContactStatus::sliding;
        net_.slide_sign[c] = face != 0.0 ? face : (net_.tangential_force[c] >= 0.0 ? 1.0 : -1.0);
        net_.tangential_force[c] = net_.slide_sign[c] * net_.friction[c] * f_n;
        break;
      }
      case EventKind::opens:
        open_contact(c, g);
        prune_rattlers();
        break;
      case EventKind::closes:  // at the apex: the next consistency iteration settles its status
        net_.status[c] = net_.friction[c] > 0.0 ? ContactStatus::sticking : ContactStatus::sliding;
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
  // cone is put on it (sliding); a closed contact that the corrections pulled apart (h < h_p, no
  // force) is put back to touching, at the apex, where the next consistency iteration settles its
  // status (opening it here, before the response says so, started cycles of events at one load).
  bool sanitize_statuses() {
    bool changed = false;
    for (std::size_t c = 0; c < net_.size(); ++c) {
      if (net_.status[c] == ContactStatus::open) continue;
      const auto g = geometry(c);
      if (g.overlap < net_.plastic_overlap[c]) {
        if (net_.plastic_overlap[c] - g.overlap > kApexGap * mean_overlap_) changed = true;  // more than rounding
        net_.plastic_overlap[c] = g.overlap;
        net_.tangential_force[c] = 0.0;
        continue;
      }
      const double f_n = normal_force(s_, net_, c, g);
      const double mu = net_.friction[c];
      if (net_.status[c] == ContactStatus::sticking && std::abs(net_.tangential_force[c]) > mu * f_n * (1.0 + kConeRounding)) {
        net_.status[c] = ContactStatus::sliding;
        net_.slide_sign[c] = net_.tangential_force[c] >= 0.0 ? 1.0 : -1.0;
        net_.tangential_force[c] = net_.slide_sign[c] * mu * f_n;
        ++events_;
        changed = true;
      }
    }
    return changed;
  }

  // Grains left with too few force-carrying contacts leave the network (as in analysis::coordination):
  // they carry no force. A contact closed at the apex (F_N = 0) does not count: a grain whose closed
  // contacts all carry no force has a floppy mode along which sliders at the apex have no stiffness,
  // and its statuses would be decided by rounding.
  void prune_rattlers() {
    const int minimum = s_.contact.friction_coefficient > 0.0 ? 2 : 3;
    bool changed = true;
    while (changed) {
      changed = false;
      std::vector<int> count(s_.particles.size(), 0), closed(s_.particles.size(), 0);
      for (std::size_t c = 0; c < net_.size(); ++c) {
        if (net_.status[c] == ContactStatus::open) continue;
        ++closed[net_.grain_i[c]];
        if (!net_.is_wall(c)) ++closed[net_.grain_j[c]];
        if (!(normal_force(s_, net_, c, geometry(c)) > analysis::kDefaultForceTolerance * mean_normal_force_))
          continue;
        ++count[net_.grain_i[c]];
        if (!net_.is_wall(c)) ++count[net_.grain_j[c]];
      }
      for (std::size_t g = 0; g < count.size(); ++g) {
        if (!net_.in_network[g] || count[g] >= minimum) continue;
        // A grain that just rejoined (track_detached_grains) has its contacts at the apex, with no
        // force until the network's next move presses it: they count while they are closed.
        if (!rejoined_.empty() && rejoined_[g]) {
          if (closed[g] >= minimum) continue;
          failed_rejoin_q_[g] = q_;  // the response took it out again (track_detached_grains)
        }
        net_.in_network[g] = false;
        changed = true;
        for (std::size_t c = 0; c < net_.size(); ++c)
          if (net_.status[c] != ContactStatus::open && (net_.grain_i[c] == g || (!net_.is_wall(c) && net_.grain_j[c] == g)))
            open_contact(c, geometry(c));
      }
    }
  }

  // At a reversal of the load every sliding contact sticks (theory 10.3).
  void reverse() {
    for (std::size_t c = 0; c < net_.size(); ++c)
      if (net_.status[c] == ContactStatus::sliding && net_.friction[c] > 0.0) net_.status[c] = ContactStatus::sticking;
  }

  double path_stiffness(const Eigen::VectorXd& u, double work) const {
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

  // Grains outside the network carry no force: where the network's motion has pressed one into a
  // grain or a wall (a rattler in a cage that shrinks, or a grain that left the network), it is
  // pushed back to touching, as it would be moved away freely in a quasistatic process. The DEM's
  // candidate pairs are the ones looked at (the path moves the grains by far less than their skin).
  // An overlap left after the passes is a contact that the network lacks: the DEM's view of the
  // state counts it as created (curve.csv contacts_created).
  void settle_detached_grains() {
    auto& p = s_.particles;
    const auto& pairs = s_.pairs;
    const auto& walls = s_.wall_contacts;
    for (int pass = 0; pass < 4; ++pass) {
      bool moved = false;
      for (std::size_t k = 0; k < pairs.size(); ++k) {
        const std::uint32_t i = pairs.i[k], j = pairs.j[k];
        const bool detached_i = !net_.in_network[i], detached_j = !net_.in_network[j];
        if (!detached_i && !detached_j) continue;
        const Vec<2> branch(p.x[0][j] - p.x[0][i], p.x[1][j] - p.x[1][i]);
        const double distance = branch.norm();
        const double overlap = p.radius[i] + p.radius[j] - distance;
        if (!(overlap > 0.0) || !(distance > 0.0)) continue;
        const Vec<2> normal = branch / distance;
        const double share_i = detached_i && detached_j ? 0.5 : (detached_i ? 1.0 : 0.0);
        for (int a = 0; a < 2; ++a) {
          p.x[a][i] -= share_i * overlap * normal[a];
          p.x[a][j] += (1.0 - share_i) * overlap * normal[a];
        }
        moved = true;
      }
      for (std::size_t k = 0; k < walls.size(); ++k) {
        const std::uint32_t g = walls.particle[k];
        if (net_.in_network[g]) continue;
        const int axis = walls.wall[k] / 2;
        const bool upper = walls.wall[k] % 2 == 1;
        const double overlap = upper ? p.x[axis][g] + p.radius[g] - s_.cell.h(axis, axis) : p.radius[g] - p.x[axis][g];
        if (!(overlap > 0.0)) continue;
        p.x[axis][g] += upper ? -overlap : overlap;
        moved = true;
      }
      if (!moved) return;
      geometry_valid_ = false;
    }
  }

  // Grains outside the network with DOFs (rattlers next to it, grains that left it: pinned in K, their
  // contacts open), after each move of the path. Where a network grain or a wall touches one, the
  // response (the grain held) gives the rate at which each contact closes. The grain is wedged when
  // it cannot get out of the way: two of those contacts point against each other within the
  // friction cones (directions at least pi - 2 atan(mu) apart, their chord inside both cones: the
  // grain cannot slip out sideways) and close on each other, or no rigid motion of the grain keeps
  // every contact from closing (caged, friction aside). A wedged grain rejoins the network, those
  // contacts closed at the apex (h_p = h, no force yet: the next move presses them, or the status
  // iteration opens them if the grain rolls out after all); any other is pushed back to touching,
  // as it would be moved away freely. Contacts with another detached grain are only pushed. True if a
  // grain rejoined.
  bool track_detached_grains() {
    struct Touch {
      std::uint32_t grain;
      std::size_t contact;
      Vec<2> direction;  // from the grain's centre to the contact
      double excess;     // h - h_p
      double closing;    // -du_N per unit dq, the grain held
      bool anchored;     // the other side is in the network or a wall
    };
    std::vector<Touch> touches;
    const double touching = -kApexGap * mean_overlap_;
    for (std::size_t c = 0; c < net_.size(); ++c) {
      if (in_network(c) || net_.status[c] != ContactStatus::open) continue;
      const auto& g = geometry(c);
      const double excess = g.overlap - net_.plastic_overlap[c];
      if (!(excess > touching)) continue;
      const double closing = c < dn_.size() ? -dn_[c] : 0.0;
      const std::uint32_t i = net_.grain_i[c];
      const bool wall = net_.is_wall(c);
      const std::uint32_t j = wall ? i : net_.grain_j[c];
      if (!net_.in_network[i] && has_dofs(i)) touches.push_back({i, c, g.normal, excess, closing, wall || net_.in_network[j]});
      if (!wall && !net_.in_network[j] && has_dofs(j)) touches.push_back({j, c, Vec<2>(-g.normal), excess, closing, net_.in_network[i]});
    }
    if (touches.empty()) return false;
    std::stable_sort(touches.begin(), touches.end(), [](const Touch& a, const Touch& b) { return a.grain < b.grain; });
    bool any = false;
    auto& p = s_.particles;
    std::vector<const Touch*> anchored;
    for (std::size_t first = 0; first < touches.size();) {
      std::size_t last = first;
      while (last < touches.size() && touches[last].grain == touches[first].grain) ++last;
      const std::uint32_t grain = touches[first].grain;
      anchored.clear();
      double scale = 0.0;
      for (std::size_t k = first; k < last; ++k)
        if (touches[k].anchored) {
          anchored.push_back(&touches[k]);
          scale = std::max(scale, std::abs(touches[k].closing));
        }
      bool wedged = false;
      // A grain that the status iteration took out again at once (the network's response with it opens
      // its contacts) is tried again one record interval later: each try costs status iterations.
      if (std::abs(q_ - failed_rejoin_q_[grain]) < def_.record_dq) anchored.clear();
      for (std::size_t a = 0; a < anchored.size() && !wedged; ++a)
        for (std::size_t b = a + 1; b < anchored.size() && !wedged; ++b) {
          const Touch& x = *anchored[a];
          const Touch& y = *anchored[b];
          const double mu = std::min(net_.friction[x.contact], net_.friction[y.contact]);
          wedged = x.direction.dot(y.direction) <= -std::cos(2.0 * std::atan(mu)) &&
                   x.closing + y.closing > 1e-6 * (std::abs(x.closing) + std::abs(y.closing));
        }
      if (!wedged && anchored.size() >= 2 && scale > 0.0) wedged = !can_get_away(anchored, 1e-9 * scale);
      if (wedged) {
        for (const Touch* k : anchored) {
          const std::size_t c = k->contact;
          net_.status[c] = net_.friction[c] > 0.0 ? ContactStatus::sticking : ContactStatus::sliding;
          net_.tangential_force[c] = 0.0;
          net_.plastic_overlap[c] = geometry(c).overlap;  // touching with zero force
        }
        net_.in_network[grain] = true;
        rejoined_[grain] = true;
        any = true;
      } else {
        for (std::size_t k = first; k < last; ++k) {
          if (!(touches[k].excess > 0.0)) continue;
          for (int a = 0; a < 2; ++a) p.x[a][grain] -= touches[k].excess * touches[k].direction[a];
          geometry_valid_ = false;
        }
      }
      first = last;
    }
    return any;
  }

  // Whether a rigid velocity v of a grain keeps every one of its touching contacts from closing,
  // closing + v . direction <= tolerance for each: a linear feasibility problem in the plane, whose
  // feasible set, if not empty, holds the origin, a projection of the origin onto one boundary line,
  // or the intersection of two of them.
  template <class Touches>
  static bool can_get_away(const Touches& touches, double tolerance) {
    auto feasible = [&](const Vec<2>& v) {
      for (const auto* k : touches)
        if (k->closing + v.dot(k->direction) > tolerance) return false;
      return true;
    };
    if (feasible(Vec<2>::Zero())) return true;
    for (const auto* k : touches)
      if (feasible(Vec<2>(-k->closing * k->direction))) return true;
    for (std::size_t a = 0; a < touches.size(); ++a)
      for (std::size_t b = a + 1; b < touches.size(); ++b) {
        const Vec<2>& x = touches[a]->direction;
        const Vec<2>& y = touches[b]->direction;
        const double det = x[0] * y[1] - x[1] * y[0];
        if (std::abs(det) < 1e-12) continue;
        const double rx = -touches[a]->closing, ry = -touches[b]->closing;
        if (feasible(Vec<2>((rx * y[1] - ry * x[1]) / det, (x[0] * ry - y[0] * rx) / det))) return true;
      }
    return false;
  }

  // The DEM's view of a state of the path (its equilibrium criterion, the saved sample) sees the
  // axial wall at the load of the path.
  void set_wall_targets() { s_.cell.driver[1].target_stress = def_.pressure + q_; }

  void record(const SemObserver& on_record, bool unloading) {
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

  SemOutcome& finish(SemOutcome& out, const std::string& reason) {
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

  SerialSection serial_;  // first: the constructor's force evaluation is serial too
  state::System<2>& s_;
  SemDef def_;
  NetworkOptions options_;
  ContactNetwork<2> net_;
  TangentSolver solver_;
  FixedPatternAssembly assembly_;  // K on the DOFs of the initial network
  EnergyLedger ledger_;
  bool pattern_ready_ = false;
  bool refactor_pending_ = false;  // grains left the network: K0 must pin them
  bool follow_detached_ = false;   // detached grains kept out of the way and rejoining (def.wedged_rattlers)
  std::vector<bool> rejoined_;     // grains rejoined since the last move of the path (prune_rattlers spares them)
  std::vector<double> failed_rejoin_q_;  // the q where a grain's last rejoining was undone at once
  bool factor_ok_ = true;          // the last factorization of K0 found its pivots
  std::vector<ContactStatus> solver_status_;  // the statuses (and slide signs) of the solver's operator
  std::vector<double> solver_sign_;
  std::vector<std::uint8_t> solver_pinned_;  // the grains the solver's operator pins (out of the network)
  std::vector<ContactStatus> k0_status_;      // the same for the factorized K0 alone
  std::vector<double> k0_sign_;
  std::vector<std::uint8_t> k0_pinned_;
  long long factored_at_event_ = 0, low_rank_updates_ = 0;
  long long rebased_updates_ = 0;  // low-rank parts dropped for the net change against K0
  double q_ = 0.0;
  double last_recorded_q_ = -1.0;
  double diameter_ = 0.0, mean_radius_ = 0.0, mean_normal_stiffness_ = 1.0, mean_normal_force_ = 0.0, mean_overlap_ = 0.0;
  double initial_work_ = 0.0, last_work_ = 0.0, last_stiffness_ = 0.0, residual_ = 0.0;
  double correction_target_ = kCorrectionTarget;
  StepStart step_start_;             // the state the current step started from
  Eigen::VectorXd step_increment_;   // and its increment
  std::size_t opening_contact_ = 0;  // the contact the step opens (add_opening_tension)
  ChordStepControl chord_control_{0.0, 0.0};
  long long corrections_ = 0;
  long long events_ = 0, status_flips_ = 0, status_iterations_ = 0, flicker_openings_ = 0;
  long long status_enumerations_ = 0, ambiguous_statuses_ = 0, expelled_grains_ = 0, lcp_solves_ = 0;
  long long lcp_warm_solves_ = 0;
  long long rescued_grains_ = 0;
  // The grains of the last consistency iteration for which no combination of their contacts'
  // statuses was consistent (expel_weak_grains), and that stayed in the network.
  std::vector<std::uint32_t> unsettled_grains_;
  std::vector<double> dn_, dt_;
  mutable std::vector<ContactGeometry<2>> geometry_cache_;
  mutable std::vector<double> overlap_cache_;  // their overlaps, for the energy ledger
  mutable bool geometry_valid_ = false;
  std::vector<int> cascade_events_;          // events per contact in the current cascade
  std::vector<std::size_t> cascade_contacts_;  // the contacts that have some
  std::deque<double> stiffness_history_, q_history_;
};

}  // namespace

SemOutcome follow_path(state::System<2>& s, const SemDef& def, const SemObserver& on_record) {
  PathFollower follower(s, def);
  return follower.run(on_record);
}

}  // namespace staircase::sem
