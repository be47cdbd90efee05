#pragma once
// The path follower of follow_path (path_following.hpp), private to the SEM: one class whose state
// is the path's, its members defined by job in path_following.cpp (the event loop), path_tangent.cpp
// (K and its low-rank updates), path_status_rules.cpp (what each status requires of a contact),
// path_status_solution.cpp (the consistent statuses of a response), path_events.cpp (where a step
// ends and what the event changes), path_moves.cpp (moves and equilibrium corrections) and
// path_rattlers.cpp (grains that leave, weak grains, detached grains that rejoin).
#include <array>
#include <cstdint>
#include <deque>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <omp.h>

#include "staircase/analysis/coordination.hpp"
#include "staircase/sem/contact_network.hpp"
#include "staircase/sem/energy_ledger.hpp"
#include "staircase/sem/equilibrium_correction.hpp"
#include "staircase/sem/fixed_pattern_assembly.hpp"
#include "staircase/sem/path_following.hpp"
#include "staircase/sem/tangent_solver.hpp"

namespace staircase::sem::detail {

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

// Why the current step of a segment ends.
enum class EventKind { none, reaches_cone, opens, closes };

class PathFollower {
 public:
  PathFollower(state::System<2>& s, const SemDef& def);
  SemOutcome run(const SemObserver& on_record);

 private:
  // The diagonal spring that holds a grain out of the network in K (pin_departed_grains): stiff as
  // a mean contact, so K's conditioning does not change with it.
  struct GrainPin {
    std::array<int, 3> dof{};
    int count = 0;
    Eigen::Matrix3d block = Eigen::Matrix3d::Zero();
  };

  struct Flip {
    std::size_t contact;
    ContactStatus status;
    double sign;
    double violation;
  };

  struct Enumeration {
    std::size_t tried = 0;       // combinations solved (0: too many to try)
    std::size_t consistent = 0;  // of which consistent, every contact of the network checked
  };

  Vec<2> applied_stress() const { return Vec<2>(def_.pressure, def_.pressure + q_); }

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

  bool has_dofs(std::size_t g) const { return net_.dofs.translation[g] >= 0 || net_.dofs.rotation[g] >= 0; }

  // Both grains of contact c are in the network (an open contact of a grain that left it is gone).
  bool in_network(std::size_t c) const {
    return net_.in_network[net_.grain_i[c]] && (net_.is_wall(c) || net_.in_network[net_.grain_j[c]]);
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

  // path_following.cpp
  std::string fresh_response(double direction, bool unloading, Eigen::VectorXd& u, double& work, double& stiffness);
  bool cascade_cycles(double step, EventKind event, std::size_t event_contact, long long& zero_steps);
  void reverse();
  double path_stiffness(const Eigen::VectorXd& u, double work) const;
  void push_history(double stiffness);
  std::pair<std::size_t, std::size_t> counts() const;
  void record(const SemObserver& on_record, bool unloading);
  SemOutcome& finish(SemOutcome& out, const std::string& reason);

  // path_tangent.cpp
  Eigen::VectorXd load_vector(double direction) const;
  Eigen::VectorXd response(double direction);
  bool factor();
  GrainPin grain_pin(std::uint32_t g) const;
  void pin_departed_grains();
  bool full_factorization();

  // path_status_rules.cpp
  void contact_increments(const Eigen::VectorXd& u, std::vector<double>& dn, std::vector<double>& dt) const;
  double status_check(std::size_t c, const ContactGeometry<2>& g, ContactStatus& want, double& want_sign) const;
  std::vector<std::uint32_t> keep_rotations_resisted(std::vector<Flip>& flips) const;
  bool sanitize_statuses();

  // path_status_solution.cpp
  std::vector<std::size_t> contacts_of(const std::vector<std::uint32_t>& grains) const;
  std::vector<std::size_t> cycling_contacts(const std::vector<int>& flipped) const;
  Enumeration enumerate(double direction, const std::vector<std::size_t>& contacts, Eigen::VectorXd& u);
  bool complementarity_response(double direction, const std::vector<int>& flipped, Eigen::VectorXd& u, std::string& note);
  bool complementarity_round(double direction, const std::vector<std::uint8_t>& released, const std::vector<int>& flipped,
                             Eigen::VectorXd& u, std::string& note, std::vector<std::size_t>& opened_apex);
  bool consistent_response(double direction, Eigen::VectorXd& u, std::string& failure);

  // path_events.cpp
  void first_event(double& step, std::size_t& contact, EventKind& kind, double& sign) const;
  void apply_event(std::size_t c, EventKind kind, double face);
  void open_contact(std::size_t c, const ContactGeometry<2>& g);

  // path_moves.cpp
  void move(const Eigen::VectorXd& du, double dq = 0.0);
  Eigen::VectorXd dof_positions() const;
  void midpoint_increments(const Eigen::VectorXd& du, const Eigen::VectorXd& positions_before, std::vector<double>& dn,
                           std::vector<double>& dt) const;
  Eigen::VectorXd out_of_balance_now() const;
  double largest_out_of_balance(const Eigen::VectorXd& r) const;
  void correct(bool at_record);
  double energy_rounding(double elastic_energy) const;
  void begin_step(const Eigen::VectorXd& increment, std::size_t opening);
  void add_opening_tension(Eigen::VectorXd& r) const;
  void restore();
  void start_in_equilibrium();
  void equilibrate_statuses();

  // path_rattlers.cpp
  std::vector<double> largest_contact_forces() const;
  std::vector<std::uint32_t> mechanism_grains(const Eigen::VectorXd& u) const;
  bool rescue_weak_grains(const std::vector<std::uint32_t>& grains, bool all_weak);
  void remove_grain(std::uint32_t g);
  bool expel_weak_grains(const std::vector<std::size_t>& contacts);
  void prune_rattlers();
  void settle_detached_grains();
  bool track_detached_grains();

  SerialSection serial_;  // first: the constructor's force evaluation is serial too
  state::System<2>& s_;
  SemDef def_;
  NetworkOptions options_;
  ContactNetwork<2> net_;
  TangentSolver solver_;
  FixedPatternAssembly<2> assembly_;  // K on the DOFs of the initial network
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

}  // namespace staircase::sem::detail
