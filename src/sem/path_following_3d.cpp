#include "staircase/sem/path_following_3d.hpp"

#include "load_program.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <optional>
#include <tuple>
#include <stdexcept>
#include <unordered_map>

#include <fmt/format.h>
#include <unsupported/Eigen/IterativeSolvers>

#include "staircase/dynamics/forces.hpp"
#include "staircase/dynamics/integrator.hpp"
#include "staircase/dynamics/relaxation.hpp"
#include "staircase/dynamics/state_guard.hpp"
#include "staircase/sem/fixed_pattern_assembly.hpp"
#include "staircase/sem/lemke.hpp"
#include "staircase/sem/tangent_solver.hpp"

namespace staircase::sem {
namespace {

constexpr int kMaxCorrections = 40;
// The corrections have stalled where the largest out-of-balance force fell by less than kStallRatio
// over the last kStallWindow of them: the ones left would not reach the tolerance either.
constexpr int kStallWindow = 10;
constexpr double kStallRatio = 0.5;
// A frictional contact whose |F_T| is within this fraction of mu F_N is on its cone: its status is
// the one its response allows (the status LCP), and it is no event to reach the cone from there.
// The band is wide because the corrections and the kernel move a contact that just reached its
// cone back inside by a hair: with a narrow band it reached the cone again after a tiny step, over
// and over (theory 10.5). The kernel makes the forces, so a contact the LCP lets slide from inside
// the band sticks until it reaches the cone, and the corrections balance what the step mispredicted.
constexpr double kOnCone = 1e-3;
// A step to a contact reaching the cone goes this fraction past it, so that the kernel's return
// mapping puts it on the cone instead of just inside.
constexpr double kPastEvent = 1e-6;
// The corrections bring the out-of-balance forces below this fraction of the tolerance (as in 2D).
constexpr double kCorrectionFraction = 0.1;
// Where Lemke's method ends on a ray (which under the non-associated rule proves nothing), the path
// takes a probe step of this fraction of test.dq_over_p with the dynamics' statuses and lets the
// kernel's return mapping and the corrections settle them: an equilibrium found there is the
// evidence that the path goes on; none is the evidence of the end.
constexpr double kProbeStep = 0.01;
// A factorization of K is reused by at most this many later calls on the same network (factor()),
// and by the first kReusedCorrections corrections of a step.
constexpr int kMaxFactorAge = 16;
constexpr int kReusedCorrections = 4;
constexpr double kFlungGrain = 10.0;
// Weak grains (theory 10.3.2): every contact below this fraction of the mean normal force; a local
// mechanism of such grains releases them from the network, at most kMaxReleases times per step.
constexpr double kWeakGrainForce = 1e-2;
constexpr int kMaxReleases = 4;
// Where the cone's LCP gives no correction (lcp_correction), one solves the consistent tangent (the
// statuses the kernel's return mapping left) by GMRES, preconditioned by the factorization of the
// sticking one: K_cons = K_stick + one rank per sliding contact, so a few iterations resolve the
// soft modes that sliding opens, where the sticking tangent alone converged by a constant factor
// per correction and stalled near q1.
constexpr int kKrylovIterations = 40;
constexpr double kKrylovTolerance = 1e-6;
// Associated rule: pairs of network grains closer than this many diameters are open contacts of the
// network (contacts at the apex of their cone).
constexpr double kGapPairs = 1e-2;
constexpr double kLoosestKrylovTolerance = 1e-1;
constexpr double kKrylovMargin = 0.25;
constexpr double kSmallestKrylovFraction = 0.125;
constexpr long long kRelaxationSteps = 200000;
// A relaxation that strains the cell by more than kSnapRatio times what the step predicted, and by
// more than kSnapFloor P of load on the initial axial compliance (the DEM's resolution of a stall
// of q), is a snap-through.
constexpr double kSnapRatio = 3.0;
constexpr double kSnapFloor = 2e-3;
constexpr double kLargestStrainStep = 1e-2;
// Corrections (no relaxation) that strained the cell by more than the step predicted (kRetryRatio
// times, and beyond the snap floor) may have been thrown by the step's own imbalance into a
// rearrangement that the quasistatic load does not make: the step is retried kStepCut as long,
// down to kSmallestSnapStep P, where such a strain is a readjustment of a soft network.
constexpr double kRetryRatio = 1.0;
constexpr double kStepCut = 0.125;
constexpr double kSmallestSnapStep = 1e-4;
// A relaxation's snap-through, which can be kicked by the step's imbalance too, is retried once
// after a step this much shorter (a relaxation to the next branch costs many time steps: once).
constexpr double kSnapStepCut = 1.0 / 64.0;
constexpr double kInfinity = std::numeric_limits<double>::infinity();

using detail::Leg;
using detail::load_program;

// Eigen's preconditioner interface over a factorization the path keeps: compute() leaves it alone.
class FactorizationPreconditioner {
 public:
  void use(TangentSolver* solver) { solver_ = solver; }
  template <typename MatrixType>
  FactorizationPreconditioner& analyzePattern(const MatrixType&) { return *this; }
  template <typename MatrixType>
  FactorizationPreconditioner& factorize(const MatrixType&) { return *this; }
  template <typename MatrixType>
  FactorizationPreconditioner& compute(const MatrixType&) { return *this; }
  template <typename Rhs>
  Eigen::VectorXd solve(const Rhs& b) const { return solver_->solve(Eigen::VectorXd(b)); }
  Eigen::ComputationInfo info() const { return Eigen::Success; }

 private:
  TangentSolver* solver_ = nullptr;
};

// What the response u does to one contact, per unit of load: the relative displacement of its
// contact points split along n and in the tangent plane, and the change of its branch vector.
struct ContactRate {
  double du_n = 0.0;
  Vec<3> du_t = Vec<3>::Zero();
  Vec<3> dl = Vec<3>::Zero();
};

class Follower3d {
 public:
  Follower3d(state::System<3>& s, const SemDef& def) : s_(s), def_(def) {
    if (!(def.pressure > 0.0)) throw std::invalid_argument("SEM: the lateral pressure must be > 0");
    if (!(def.record_dq > 0.0)) throw std::invalid_argument("SEM: the record interval of q must be > 0");
    if (s.cell.any_walls()) throw std::invalid_argument("3D SEM path following needs a fully periodic cell");
    // The kernel slides by the path's rule; under the associated one the dilation (each contact's
    // h_p) is part of the state, which keeps the rule when the path ends (and in its sample file).
    s.contact.associated_sliding = associated();
    options_.strain_dofs = true;
    options_.shear_strain_dofs = false;
    options_.pin_translation = true;
    saved_damping_ = s.contact.damping_ratio;
    s.contact.damping_ratio = 0.0;  // the kernel's steps are displacements, not motions
    for (int k = 0; k < 3; ++k) {
      s.cell.driver[k].control = geometry::AxisControl::stress;
      s.cell.driver[k].target_stress = def.pressure;
    }
    at_rest();
    dynamics::evaluate_forces(s);
    diameter_ = 2.0 * s.particles.largest_radius();
    if (associated()) options_.gap_pairs = kGapPairs * diameter_;
  }

  SemOutcome run(const SemObserver3d& on_record) {
    SemOutcome out;
    std::string failure;
    ContactNetwork<3> net = network();
    const state::System<3> initial = s_;
    if (!correct(net, failure)) {
      s_ = initial;  // the sample as given, not what the failed corrections left
      return finish(out, "the initial state could not be brought to equilibrium: " + failure);
    }
    // The energy ledger starts from the balanced prepared state.
    s_.energy = state::EnergyLedger{};
    start_elastic_ = dynamics::elastic_energy(s_);
    record(on_record, false);
    for (const Leg& leg : load_program(def_)) {
      const double direction = leg.target >= q_ ? 1.0 : -1.0;
      double next_record = direction > 0 ? std::floor(q_ / def_.record_dq + 1e-9) * def_.record_dq + def_.record_dq
                                         : std::ceil(q_ / def_.record_dq - 1e-9) * def_.record_dq - def_.record_dq;
      int releases_in_step = 0;
      bool retrying = false;
      double step_cap = kInfinity;  // lowered where a step's corrections or relaxation strained the cell
      bool snap_retried = false;    // the step that snapped was retried shorter once
      while (direction * (leg.target - q_) > 1e-12 * def_.pressure) {
        if (events_ >= def_.max_events) {
          out.events_spent = true;
          return finish(out, fmt::format("event budget of {} spent", def_.max_events));
        }
        if (!retrying) releases_in_step = 0;
        retrying = false;
        net = network();
        Eigen::VectorXd u;
        bool probing = false;
        if (!consistent_response(net, direction, u, failure)) {
          if (!lcp_failed_) return finish(out, failure);
          net = network();  // the dynamics' statuses
          if (!factor(net, false)) return finish(out, failure + "; the tangent with the dynamics' statuses is singular");
          Eigen::VectorXd b = Eigen::VectorXd::Zero(net.dofs.size);
          b[net.dofs.strain + 2] = -direction * s_.cell.volume();
          u = solver_.solve(b);
          probing = true;
          ++probe_steps_;
        }
        path_sliding_ = sliding_contacts(net);
        const double work = -direction * s_.cell.volume() * u[net.dofs.strain + 2];  // b . u per dq^2
        if (!leg.unloading) {
          if (initial_work_ == 0.0) initial_work_ = work;
          if (!(work > 0.0))
            return finish(out, fmt::format("negative second-order work along the consistent response "
                                           "(dF . dU = {:.3g} per dq^2)",
                                           work));
          if (work > def_.divergence_factor * initial_work_)
            return finish(out, fmt::format("diverging increments: the axial compliance is {:.3g} times the initial one",
                                           work / initial_work_));
        }
        // A local mechanism: K still resists the load but no longer one grain's motion, which the
        // response then makes huge (as in 2D, theory 10.3).
        const double axial_move = std::abs(u[net.dofs.strain + 2]) * s_.cell.h(2, 2);
        const GrainMove grain = largest_grain_move(net.dofs, s_.particles.radius, u);
        if (axial_move > 0.0 && grain.size > def_.divergence_factor * axial_move && releases_in_step < kMaxReleases &&
            release_weak_grains(net, u, axial_move)) {
          ++releases_in_step;
          retrying = true;
          continue;
        }
        if (axial_move > 0.0 && grain.size > def_.divergence_factor * axial_move)
          return finish(out, fmt::format("diverging increments: grain {} moves {:.3g} times as much as the cell's "
                                         "axial length changes (a local mechanism)",
                                         grain.grain, grain.size / axial_move));
        double step = direction * (leg.target - q_);
        if (def_.max_step > 0.0) step = std::min(step, def_.max_step);
        step = std::min(step, step_cap);
        if (probing) step = std::min(step, kProbeStep * def_.record_dq);
        bool at_record = false;
        const double to_record = direction * (next_record - q_);
        if (to_record > 0.0 && to_record <= step) {
          step = to_record;
          at_record = true;
        }
        const double to_event = first_event(net, u);
        if (to_event < step) {
          step = std::max(to_event * (1.0 + kPastEvent), 1e-14 * def_.pressure);
          at_record = false;
          ++events_;
        }
        const state::System<3> before = s_;  // the last equilibrium: where the path ends if this step finds none
        const double q_before = q_;
        if (!move(net, u * step)) {
          s_ = before;
          q_ = q_before;
          return finish(out, "diverging increments: a grain of the step moved farther than the neighbour list follows");
        }
        q_ += direction * step;
        // move() booked the cell's work at the load of the step's start; the axial stress rose
        // linearly along it (the trapezoid rule).
        s_.energy.boundary_work -= 0.5 * direction * step * last_area_dh_[2];
        if (at_record) q_ = next_record;  // the step was cut there: no drift of the recorded levels
        last_work_ = step * step * work;
        last_stiffness_ = path_stiffness(net, u, work);
        ContactNetwork<3> after = network();
        std::string correction_failure;
        const long long relaxations_before = relaxations_;
        const Vec<3> predicted_strain = step * Vec<3>(u.segment<3>(net.dofs.strain));
        if (initial_compliance_ == 0.0) initial_compliance_ = std::abs(u[net.dofs.strain + 2]);
        if (!correct(after, correction_failure)) {
          s_ = before;
          q_ = q_before;
          return finish(out, probing ? failure + "; a probe step of " + fmt::format("{:.3g}", step / def_.pressure) +
                                           " P found no equilibrium (" + correction_failure + ")"
                                     : "the out-of-balance forces could not be corrected: " + correction_failure);
        }
        // A relaxation that took the cell far beyond the step's own strain has carried the path
        // through a loss of stability (a snap-through: the DEM's q stalls there while the network
        // rearranges) rather than corrected the step: the end of regime I (theory 10.5), where the
        // step retried once kSnapStepCut as long snaps too. Corrections that did so are retried
        // after a shorter step (kRetryRatio).
        if (!leg.unloading) {
          Vec<3> strain;
          for (int k = 0; k < 3; ++k) strain[k] = (s_.cell.h(k, k) - before.cell.h(k, k)) / before.cell.h(k, k);
          const double jump = (strain - predicted_strain).cwiseAbs().maxCoeff();
          const double floor = initial_compliance_ * kSnapFloor * def_.pressure;
          const double predicted = predicted_strain.cwiseAbs().maxCoeff();
          const bool relaxed = relaxations_ > relaxations_before;
          if (!relaxed && jump > std::max(kRetryRatio * predicted, floor) && step > kSmallestSnapStep * def_.pressure) {
            s_ = before;
            q_ = q_before;
            step_cap = step * kStepCut;
            ++step_retries_;
            retrying = true;
            continue;
          }
          if (relaxed && jump > std::max(kSnapRatio * predicted, floor)) {
            s_ = before;
            q_ = q_before;
            if (!snap_retried && step > kSmallestSnapStep * def_.pressure) {
              step_cap = step * kSnapStepCut;
              snap_retried = true;
              ++step_retries_;
              retrying = true;
              continue;
            }
            return finish(out, fmt::format("a relaxation carried the path through a loss of stability (the cell strained "
                                           "{:.3g} beyond the step's {:.3g}, as {:.3g} P of load on the initial tangent)",
                                           jump, predicted_strain.cwiseAbs().maxCoeff(),
                                           jump / (initial_compliance_ * def_.pressure)));
          }
        }
        step_cap = kInfinity;
        snap_retried = false;
        if (at_record) {
          record(on_record, leg.unloading);
          next_record += direction * def_.record_dq;
        }
      }
      q_ = leg.target;
      if (std::abs(q_ - last_recorded_q_) > 1e-9 * def_.record_dq) record(on_record, leg.unloading);
    }
    out.reached_max_q = true;
    out.q1 = q_;
    return finish(out, "max_q_over_p reached");
  }

 private:
  bool associated() const { return def_.parts.sliding_rule == SlidingRule::associated; }
  Vec<3> applied() const { return Vec<3>(def_.pressure, def_.pressure, def_.pressure + q_); }

  void at_rest() {
    for (auto& a : s_.particles.v) std::fill(a.begin(), a.end(), 0.0);
    for (auto& a : s_.particles.w) std::fill(a.begin(), a.end(), 0.0);
    s_.cell.h_dot.setZero();
  }

  Vec<3> tangential(const ContactNetwork<3>& net, std::size_t c, const ContactGeometry<3>& g) const {
    const Vec<3>& f = net.tangential_force_3d[c];
    return f - f.dot(g.normal) * g.normal;
  }

  bool on_cone(const ContactNetwork<3>& net, std::size_t c, const ContactGeometry<3>& g) const {
    const double mu = net.friction[c];
    const double f_n = normal_force(s_, net, c, g);
    return mu > 0.0 && f_n > 0.0 && tangential(net, c, g).norm() >= (1.0 - kOnCone) * mu * f_n;
  }

  // The network of the current state: a contact on its cone keeps the status the dynamics left it
  // (the first guess of the iteration), one inside sticks. Under the associated rule a contact that
  // opens stays at the apex of its cone, a contact of the model with zero force: the pairs of
  // network grains with a gap below kGapPairs diameters (at the apex, or touching below the force
  // threshold) are in the network too, open (zero blocks), in the order of their grains, so that a
  // contact that leaves the apex or returns to it leaves the tangent's pattern as it was. Without
  // them such contacts, coming and going at nearly every step, made nearly every factorization a
  // fresh analysis, and paths ended short of q_u (theory 10.5).
  ContactNetwork<3> network() {
    rejoin_loaded_grains();
    ContactNetwork<3> net = build_network(s_, options_);
    if (associated()) {
      std::vector<std::size_t> order(net.size());
      for (std::size_t c = 0; c < order.size(); ++c) order[c] = c;
      auto key = [&](std::size_t c) { return std::tuple(net.grain_i[c], net.grain_j[c], net.image[c]); };
      std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return key(a) < key(b); });
      net.permute(order);
    }
    for (std::size_t c = 0; c < net.size(); ++c) {
      if (net.friction[c] == 0.0 || net.status[c] == ContactStatus::open) continue;  // a permanent slider, open
      if (!on_cone(net, c, contact_geometry(s_, net, c))) net.status[c] = ContactStatus::sticking;
    }
    // Which contacts unload: the last response's answer as the first guess (a pair's key is its
    // grains: only a guess, so two images of one pair may share it).
    net.normal_unloading.assign(net.size(), false);
    for (std::size_t c = 0; c < net.size(); ++c)
      if (const auto it = unloading_guess_.find(pair_key(net, c)); it != unloading_guess_.end())
        net.normal_unloading[c] = it->second;
    return net;
  }

  // The weak bound (kWeakGrainForce of the mean normal force of the touching pairs), and each
  // grain's largest contact force.
  double weak_force(std::vector<double>& largest) const {
    const auto& f = s_.pairs.history.normal_force;
    largest.assign(s_.particles.size(), 0.0);
    double sum = 0.0;
    std::size_t count = 0;
    for (std::size_t k = 0; k < f.size(); ++k) {
      if (!(f[k] > 0.0)) continue;
      sum += f[k];
      ++count;
      largest[s_.pairs.i[k]] = std::max(largest[s_.pairs.i[k]], f[k]);
      largest[s_.pairs.j[k]] = std::max(largest[s_.pairs.j[k]], f[k]);
    }
    return count ? kWeakGrainForce * sum / static_cast<double>(count) : 0.0;
  }

  // A local mechanism of weak grains (a grain leaving its cage, a rattler in the making, as in 2D,
  // theory 10.3.2) does not end the path: those grains leave the network (they then move with the
  // cell; their contacts' forces still count in their neighbours' balance, kernel_out_of_balance)
  // and the response is solved again. True if every grain of the mechanism was weak and left.
  bool release_weak_grains(const ContactNetwork<3>& net, const Eigen::VectorXd& u, double axial_move) {
    std::vector<double> largest;
    const double weak = weak_force(largest);
    std::vector<std::size_t> mechanism;
    for (std::size_t g = 0; g < s_.particles.size(); ++g) {
      double size = 0.0;
      if (const int tr = net.dofs.translation[g]; tr >= 0) size = u.segment<3>(tr).norm();
      if (const int rot = net.dofs.rotation[g]; rot >= 0) size = std::max(size, s_.particles.radius[g] * u.segment<3>(rot).norm());
      if (!(size <= def_.divergence_factor * axial_move)) mechanism.push_back(g);
    }
    if (mechanism.empty()) return false;
    for (std::size_t g : mechanism)
      if (!(largest[g] < weak)) return false;
    for (std::size_t g : mechanism) options_.excluded[g] = true;
    released_ += static_cast<long long>(mechanism.size());
    return true;
  }

  // A released grain that the network's motion loads again (a contact no longer weak) rejoins it.
  void rejoin_loaded_grains() {
    if (options_.excluded.empty()) {
      options_.excluded.assign(s_.particles.size(), false);
      return;
    }
    if (std::find(options_.excluded.begin(), options_.excluded.end(), true) == options_.excluded.end()) return;
    std::vector<double> largest;
    const double weak = weak_force(largest);
    for (std::size_t g = 0; g < s_.particles.size(); ++g)
      if (options_.excluded[g] && largest[g] >= weak) options_.excluded[g] = false;
  }

  std::uint64_t pair_key(const ContactNetwork<3>& net, std::size_t c) const {
    return static_cast<std::uint64_t>(net.grain_i[c]) * s_.particles.size() + net.grain_j[c];
  }

  ContactRate rate(const ContactNetwork<3>& net, std::size_t c, const ContactGeometry<3>& g,
                   const Eigen::VectorXd& u) const {
    const ContactTerms<3> terms = contact_terms(net, c, g);
    ContactRate r;
    Vec<3> du = Vec<3>::Zero();
    for (int k = 0; k < terms.count; ++k) {
      du += terms.coefficient[k] * u[terms.dof[k]];
      if (terms.is_translation[k] || terms.strain_component[k][0] >= 0) r.dl += terms.coefficient[k] * u[terms.dof[k]];
    }
    r.du_n = du.dot(g.normal);
    r.du_t = du - r.du_n * g.normal;
    return r;
  }

  // The tangent of the network, with the swing of each grain held by exactly two contacts held by
  // a spring of the contacts' normal stiffness: such a grain turns about the line through its two
  // contact points (a rigid motion that moves neither point) against no stiffness but a geometric
  // one of order F_N / a, which the load does not drive, and which rounding and the corrections'
  // residuals drove to swings of a tenth of a diameter and more. The DEM lets it swing; the kernel
  // that makes the path's forces does too, so the spring steers the steps and nothing else.
  const Eigen::SparseMatrix<double>& tangent(const ContactNetwork<3>& net) {
    // The pattern is the network's: built again only where its contacts or DOFs changed.
    if (!assembly_.ready() || net.grain_i != assembled_i_ || net.grain_j != assembled_j_ ||
        net.dofs.translation != assembled_translation_ || net.dofs.rotation != assembled_rotation_) {
      assembly_.build(s_, net, def_.parts, applied());
      assembled_i_ = net.grain_i;
      assembled_j_ = net.grain_j;
      assembled_translation_ = net.dofs.translation;
      assembled_rotation_ = net.dofs.rotation;
    }
    Eigen::SparseMatrix<double>& k = assembly_.assemble(s_, net, def_.parts, applied());
    const std::size_t n = s_.particles.size();
    std::vector<int> closed(n, 0);
    std::vector<std::array<std::size_t, 2>> held_by(n);
    for (std::size_t c = 0; c < net.size(); ++c) {
      if (!(normal_force(s_, net, c, contact_geometry(s_, net, c)) > 0.0)) continue;
      for (const std::uint32_t g : {net.grain_i[c], net.grain_j[c]})
        if (closed[g]++ < 2) held_by[g][closed[g] - 1] = c;
    }
    for (std::size_t g = 0; g < n; ++g) {
      const int tr = net.dofs.translation[g], rot = net.dofs.rotation[g];
      if (closed[g] != 2 || rot < 0) continue;
      Vec<3> point[2];  // the contact points, from the centre of g
      double stiffness = 0.0;
      for (int k2 = 0; k2 < 2; ++k2) {
        const std::size_t c = held_by[g][k2];
        const ContactGeometry<3> geo = contact_geometry(s_, net, c);
        point[k2] = net.grain_i[c] == g ? Vec<3>(geo.lever_i * geo.normal) : Vec<3>(-geo.lever_j * geo.normal);
        stiffness += 0.5 * contact_stiffness(s_, net, c, geo.overlap).normal;
      }
      const double radius = s_.particles.radius[g];
      const Vec<3> axis = (point[1] - point[0]).normalized();
      // The swing, in DOFs scaled to length (rotations times the radius): translation axis x (-p0).
      Eigen::Matrix<double, 6, 1> mode;
      mode.head<3>() = tr >= 0 ? Vec<3>(axis.cross(-point[0])) : Vec<3>(Vec<3>::Zero());
      mode.tail<3>() = radius * axis;
      mode.normalize();
      int dof[6];
      double scale[6];
      for (int a = 0; a < 3; ++a) {
        dof[a] = tr >= 0 ? tr + a : -1;
        scale[a] = 1.0;
        dof[3 + a] = rot + a;
        scale[3 + a] = radius;
      }
      for (int a = 0; a < 6; ++a)
        for (int b = 0; b < 6; ++b)
          if (dof[a] >= 0 && dof[b] >= 0 && mode[a] != 0.0 && mode[b] != 0.0 &&
              !assembly_.add_to_entry(dof[a], dof[b], stiffness * scale[a] * mode[a] * mode[b] * scale[b]))
            throw std::logic_error("3D SEM: a swing spring outside the pattern of its grain's contacts");
    }
    return k;
  }

  // K factorized for the network's statuses. With reuse, a factorization of a network with the same
  // contacts and DOFs at most kMaxFactorAge calls old is kept instead, however far the geometry has
  // moved since: the tangent only steers the steps and the corrections, whose forces are the
  // kernel's (a correction that does not converge with it asks for a fresh one). The LCP needs the
  // tangent of every frictional contact sticking, which a factorization with sliders cannot serve;
  // the corrections take either.
  bool factor(const ContactNetwork<3>& net, bool reuse) {
    const bool same_network = net.dofs.size == factored_dofs_ && net.grain_i == factored_i_ && net.grain_j == factored_j_ &&
                              net.dofs.translation == factored_translation_;
    bool sticking = true;  // every frictional contact: the LCP's tangent, which only such a factorization serves
    for (std::size_t c = 0; c < net.size() && sticking; ++c)
      sticking = net.friction[c] == 0.0 || net.status[c] != ContactStatus::sliding;
    std::vector<bool> open(net.size());
    for (std::size_t c = 0; c < net.size(); ++c) open[c] = net.status[c] == ContactStatus::open;
    // A contact that opened or closed since changes K by its stiffness: no reuse (the pattern stays).
    const bool same_open = open == factored_open_;
    if (reuse && same_network && same_open && factored_ok_ && factor_age_ < kMaxFactorAge &&
        (factored_sticking_ || !sticking)) {
      ++factor_age_;
      return true;
    }
    const Eigen::SparseMatrix<double>& k = tangent(net);
    // The same contacts give the same pattern: KLU then
    // reuses its analysis and, where they still hold, its pivots.
    const bool same_pattern = same_network && factored_ok_ && k.nonZeros() == factored_nonzeros_;
    factored_ok_ = solver_.factorize(k, same_pattern);
    factored_nonzeros_ = k.nonZeros();
    factor_age_ = 0;
    column_cache_.clear();
    factored_sticking_ = sticking;
    factored_dofs_ = net.dofs.size;
    factored_i_ = net.grain_i;
    factored_j_ = net.grain_j;
    factored_translation_ = net.dofs.translation;
    factored_open_ = std::move(open);
    return factored_ok_;
  }

  // The rate of contact c's yield function per unit of the response, y . dU, as a row over its DOFs:
  // -mu K_N du_n + K_T s . du_T (s the direction of F_T, normal to n), and for a sticking
  // Hertz-Mindlin contact that unloads the rescaling of F_T as K_T changes with the branch.
  struct YieldRow {
    std::array<int, ContactTerms<3>::kMax> dof{};
    std::array<double, ContactTerms<3>::kMax> value{};
    int count = 0;
    double dot(const Eigen::VectorXd& x) const {
      double sum = 0.0;
      for (int k = 0; k < count; ++k) sum += value[k] * x[dof[k]];
      return sum;
    }
  };
  YieldRow yield_row(const ContactNetwork<3>& net, std::size_t c, const ContactGeometry<3>& g, const Vec<3>& s) const {
    const ContactTerms<3> terms = contact_terms(net, c, g);
    const ContactStiffness k = contact_stiffness(s_, net, c, g.overlap);
    const double rescale = net.normal_unloading[c] && k.tangential > 0.0
                               ? (k.tangential_slope / k.tangential) * tangential(net, c, g).norm()
                               : 0.0;
    YieldRow row;
    row.count = terms.count;
    for (int t = 0; t < terms.count; ++t) {
      const double along_n = terms.coefficient[t].dot(g.normal);
      const bool moves_branch = terms.is_translation[t] || terms.strain_component[t][0] >= 0;
      row.dof[t] = terms.dof[t];
      row.value[t] = -net.friction[c] * k.normal * along_n + k.tangential * terms.coefficient[t].dot(s) +
                     (moves_branch ? rescale * along_n : 0.0);
    }
    return row;
  }

  // The LCP of the contacts of cone (theory 10.3.3, one variable per contact: its slip along the
  // direction s of its F_T) on the factorized sticking tangent, for the response base = K_stick^-1 b:
  // a slip lambda_v >= 0 adds the force -K_T s lambda_v at the contact (associated: and
  // mu K_N n lambda_v, the dilation), u = base + sum_v lambda_v K_stick^-1 h_v, complementary to
  // w_v = slack_v + y_v . u + K_T lambda_v >= 0, the room left in the cone (slack_v = mu F_N - |F_T|
  // now). start: the warm start's guess. lambda and u are set where Lemke's method solves it.
  LcpResult cone_lcp(const ContactNetwork<3>& net, const std::vector<std::size_t>& cone, const Eigen::VectorXd& base,
                     const std::vector<double>& slack, const std::vector<std::uint8_t>& start, Eigen::VectorXd& u,
                     std::vector<double>& lambda) {
    const std::size_t m = cone.size();
    std::vector<const Eigen::VectorXd*> columns(m);
    std::vector<ContactGeometry<3>> geometry(m);
    std::vector<Vec<3>> direction_of(m);
    std::vector<ContactStiffness> stiffness_of(m);
    std::vector<std::size_t> missing;  // the contacts whose column K^-1 h_v is not kept
    for (std::size_t v = 0; v < m; ++v) {
      const std::size_t c = cone[v];
      geometry[v] = contact_geometry(s_, net, c);
      direction_of[v] = tangential(net, c, geometry[v]).normalized();
      stiffness_of[v] = contact_stiffness(s_, net, c, geometry[v].overlap);
      if (!column_cache_.contains(pair_key(net, c))) missing.push_back(v);
    }
    // K^-1 h_v is kept for the life of the factorization, as K itself is: both steer, the kernel
    // makes the forces (100 beads: the same end to 1.3e-4 P, curves to 1e-5, in 0.57 the time).
    // The missing ones are solved together: one pass over the factors for all of them.
    Eigen::MatrixXd h = Eigen::MatrixXd::Zero(net.dofs.size, static_cast<Eigen::Index>(missing.size()));
    for (std::size_t a = 0; a < missing.size(); ++a) {
      const std::size_t v = missing[a], c = cone[v];
      const ContactTerms<3> terms = contact_terms(net, c, geometry[v]);
      // The slip's force on j: -K_T s, and under the associated rule the dilation's mu K_N n.
      const double dilation = associated() ? net.friction[c] * stiffness_of[v].normal : 0.0;
      const Vec<3> slip_force = -stiffness_of[v].tangential * direction_of[v] + dilation * geometry[v].normal;
      for (int k = 0; k < terms.count; ++k) h(terms.dof[k], static_cast<Eigen::Index>(a)) += terms.coefficient[k].dot(slip_force);
    }
    if (!missing.empty()) {
      const Eigen::MatrixXd solved = solver_.solve_many(h);
      for (std::size_t a = 0; a < missing.size(); ++a)
        column_cache_.emplace(pair_key(net, cone[missing[a]]), solved.col(static_cast<Eigen::Index>(a)));
    }
    for (std::size_t v = 0; v < m; ++v) columns[v] = &column_cache_.find(pair_key(net, cone[v]))->second;
    // w_v = y_v . dU + K_T lambda_v, y_v . dU = -mu K_N du_n + K_T s . du_T (+ the rescaling of F_T):
    // y_v is a row over the contact's few DOFs, formed once, so that M costs m^2 short dot products.
    std::vector<YieldRow> rows(m);
    for (std::size_t v = 0; v < m; ++v) rows[v] = yield_row(net, cone[v], geometry[v], direction_of[v]);
    Eigen::MatrixXd lcp_m(m, m);
    Eigen::VectorXd lcp_q(m);
    for (std::size_t v = 0; v < m; ++v) {
      lcp_q[v] = slack[v] + rows[v].dot(base);
      for (std::size_t w = 0; w < m; ++w) lcp_m(v, w) = rows[v].dot(*columns[w]);
      // The slip's own rate of the yield function: K_T, and mu^2 K_N of the dilation (associated).
      const double mu = net.friction[cone[v]];
      lcp_m(v, v) += stiffness_of[v].tangential + (associated() ? mu * mu * stiffness_of[v].normal : 0.0);
    }
    LcpOptions options;
    options.start = start;
    const LcpResult lcp = solve_lcp_lemke(lcp_m, lcp_q, options);
    if (lcp.status != LcpStatus::solved) return lcp;
    u = base;
    lambda.assign(m, 0.0);
    for (std::size_t v = 0; v < m; ++v) {
      lambda[v] = std::max(0.0, lcp.z[v]);
      if (lambda[v] > 0.0) u += lambda[v] * *columns[v];
    }
    return lcp;
  }

  // The statuses of the contacts on their cone decided at once, as the linear complementarity
  // problem they form (theory 10.3.3, here with one variable per contact: its slip along the
  // direction s of its F_T): with K_stick the tangent with each of them sticking, a slip lambda_v >= 0
  // adds the force -K_T s lambda_v at the contact (associated: and mu K_N n lambda_v, the dilation),
  // dU = u0 + sum_v lambda_v K_stick^-1 h_v, and is complementary to w_v = mu dF_N - s . dF_T >= 0,
  // the rate of the force staying in the cone. Lemke's method solves it or ends on a ray (no
  // solution for a copositive-plus M, which neither rule's M is here). A sticking Hertz-Mindlin
  // contact whose overlap fell along the previous step's response takes the Mindlin rescaling.
  bool consistent_response(ContactNetwork<3>& net, double direction, Eigen::VectorXd& u, std::string& failure) {
    Eigen::VectorXd b = Eigen::VectorXd::Zero(net.dofs.size);
    b[net.dofs.strain + 2] = -direction * s_.cell.volume();  // the axial stress rises by dq (compression positive)
    lcp_failed_ = false;
    std::vector<std::size_t> cone;
    for (std::size_t c = 0; c < net.size(); ++c)
      if (net.status[c] != ContactStatus::open && on_cone(net, c, contact_geometry(s_, net, c))) cone.push_back(c);
    const std::vector<ContactStatus> guess = net.status;  // the dynamics' flags: the warm start of the LCP
    for (std::size_t c : cone) net.status[c] = ContactStatus::sticking;
    if (!factor(net, true)) {
      failure = "singular consistent system (the tangent with every contact on its cone sticking)";
      return false;
    }
    const Eigen::VectorXd base = solver_.solve(b);
    ++status_iterations_;
    if (!base.allFinite()) {
      failure = "singular consistent system (a response that is not finite)";
      return false;
    }
    u = base;
    if (!cone.empty()) {
      std::vector<std::uint8_t> start(cone.size());
      for (std::size_t v = 0; v < cone.size(); ++v) start[v] = guess[cone[v]] == ContactStatus::sliding ? 1 : 0;
      std::vector<double> lambda;
      const LcpResult lcp = cone_lcp(net, cone, base, std::vector<double>(cone.size(), 0.0), start, u, lambda);
      ++lcp_solves_;
      lcp_failed_ = lcp.status != LcpStatus::solved;
      if (lcp_failed_) {
        failure = fmt::format("no consistent set of contact statuses (Lemke's method on the {} contacts on their cone "
                              "ends on {} after {} pivots)", cone.size(), to_string(lcp.status), lcp.pivots);
        return false;
      }
      for (std::size_t v = 0; v < cone.size(); ++v) {
        const ContactStatus want = lambda[v] > 0.0 ? ContactStatus::sliding : ContactStatus::sticking;
        if (want != net.status[cone[v]]) ++status_flips_;
        net.status[cone[v]] = want;
      }
    }
    // Which contacts unload along this response: the next step's tangent (lagged by one step,
    // which halves the factorizations and moved no recorded strain by more than 1e-7 of its
    // range on 100 beads to q = 0.5 P; the steps themselves are the kernel's, whatever K).
    for (std::size_t c = 0; c < net.size(); ++c) {
      if (net.friction[c] == 0.0) continue;
      const ContactGeometry<3> g = contact_geometry(s_, net, c);
      if (contact_stiffness(s_, net, c, g.overlap).tangential_slope == 0.0) continue;
      unloading_guess_[pair_key(net, c)] = rate(net, c, g, u).du_n > 0.0;
    }
    return true;
  }

  // The load (per unit of the response u) at which the first sticking contact reaches its cone or
  // a contact opens; infinity if none does.
  double first_event(const ContactNetwork<3>& net, const Eigen::VectorXd& u) const {
    // A contact carrying less than the out-of-balance force the corrections leave stops no step:
    // whether it opens or slides changes forces below what equilibrium resolves, and the kernel
    // and the corrections settle it within the step (the contacts of weak grains otherwise opened
    // and reached their cones after tiny steps, over and over: theory 10.5).
    const double floor = kCorrectionFraction * def_.tolerance * def_.pressure * diameter_ * diameter_;
    double first = kInfinity;
    for (std::size_t c = 0; c < net.size(); ++c) {
      const ContactGeometry<3> g = contact_geometry(s_, net, c);
      const double f_n = normal_force(s_, net, c, g);
      if (!(f_n > floor)) continue;
      const ContactRate r = rate(net, c, g, u);
      const ContactStiffness k = contact_stiffness(s_, net, c, g.overlap);
      const double df_n = -k.normal * r.du_n;
      if (df_n < 0.0) first = std::min(first, f_n / -df_n);  // opens
      const double mu = net.friction[c];
      if (mu == 0.0 || net.status[c] != ContactStatus::sticking || on_cone(net, c, g)) continue;
      // |F_T + x a|^2 = mu^2 (F_N + x df_n)^2, F_T inside the cone at x = 0.
      const Vec<3> f_t = tangential(net, c, g);
      Vec<3> a = -k.tangential * r.du_t;
      if (net.normal_unloading[c] && k.tangential > 0.0)
        a -= (k.tangential_slope / k.tangential) * g.normal.dot(r.dl) * f_t;
      const double qa = a.squaredNorm() - mu * mu * df_n * df_n;
      const double qb = 2.0 * (f_t.dot(a) - mu * mu * f_n * df_n);
      const double qc = f_t.squaredNorm() - mu * mu * f_n * f_n;  // < 0
      double x = kInfinity;
      if (std::abs(qa) < 1e-300) {
        if (qb > 0.0) x = -qc / qb;
      } else {
        const double disc = qb * qb - 4.0 * qa * qc;
        if (disc >= 0.0) {
          const double root = std::sqrt(disc);
          // The positive root where the function rises through zero (qc < 0 at x = 0).
          const double x1 = (-qb - root) / (2.0 * qa), x2 = (-qb + root) / (2.0 * qa);
          for (double cand : {x1, x2})
            if (cand > 0.0) x = std::min(x, cand);
        }
      }
      first = std::min(first, x);
    }
    return first;
  }

  // The displacement that takes each grain outside the network off the one contact it is pressed
  // on: along the contact's normal, by its overlap; zero for the others. A rattler that the
  // network's motion pushes moves away in the dynamics and carries no force; held to the cell, it
  // pushed back like a spring fixed to the cell, which stiffened the path (theory 10.5).
  std::vector<Vec<3>> rattler_escapes(const ContactNetwork<3>& net) const {
    const auto& p = s_.particles;
    std::vector<Vec<3>> escape(p.size(), Vec<3>::Zero());
    std::vector<int> pressed(p.size(), 0);
    auto outside = [&](std::uint32_t g) { return net.dofs.translation[g] < 0 && net.dofs.rotation[g] < 0; };
    const auto& f = s_.pairs.history.normal_force;
    for (std::size_t k = 0; k < s_.pairs.size(); ++k) {
      const auto i = s_.pairs.i[k], j = s_.pairs.j[k];
      if (!(f[k] > 0.0) || outside(i) == outside(j)) continue;
      Vec<3> image;
      for (int a = 0; a < 3; ++a) image[a] = s_.pairs.image[a][k];
      const Vec<3> branch = p.position(j) - p.position(i) + s_.cell.h * image;
      const double distance = branch.norm();
      const double overlap = p.radius[i] + p.radius[j] - distance;
      if (!(overlap > 0.0) || !(distance > 0.0)) continue;
      const Vec<3> n = branch / distance;
      const std::uint32_t g = outside(j) ? j : i;
      escape[g] += (outside(j) ? 1.0 : -1.0) * overlap * n;
      ++pressed[g];
    }
    for (std::size_t g = 0; g < p.size(); ++g)
      if (pressed[g] != 1) escape[g].setZero();  // pressed on two sides: wedged, the network takes it
    return escape;
  }

  // One static step of the force kernel by the DOF increment u (see the header). False where a grain
  // moved farther than the neighbour list can follow (a response that diverges); the state is then
  // the caller's to restore. Grains outside the network move with the cell, and off their one
  // pressed contact (rattler_escapes, lagged by one step: each step relieves what the last pressed).
  bool move(const ContactNetwork<3>& net, const Eigen::VectorXd& u) {
    const auto& dofs = net.dofs;
    Mat<3> e = Mat<3>::Zero();
    for (int a = 0; a < 3; ++a) e(a, a) = u[dofs.strain + a];
    if (!(e.cwiseAbs().maxCoeff() < kLargestStrainStep)) return false;  // a diverging response, not a step
    const Mat<3> h_old = s_.cell.h;
    const Mat<3> map = Mat<3>::Identity() + e;
    auto& p = s_.particles;
    const std::vector<Vec<3>> escape = rattler_escapes(net);
    for (std::size_t g = 0; g < p.size(); ++g) {
      const int tr = dofs.translation[g], rot = dofs.rotation[g];
      const Vec<3> shift = tr >= 0 ? Vec<3>(u.segment<3>(tr)) : escape[g];
      const Vec<3> turn = rot >= 0 ? Vec<3>(u.segment<3>(rot)) : Vec<3>(Vec<3>::Zero());
      p.set_position(g, map * p.position(g) + shift);
      p.set_velocity(g, shift);
      p.set_spin(g, turn);
    }
    const double v_old = s_.cell.volume();
    s_.cell.h = map * h_old;
    s_.cell.h_dot = e * h_old;
    // The work of the applied stresses (compression positive) on the cell: -sigma_a A_a dL_a per
    // axis, the face's area at the middle of the move.
    const double v_new = s_.cell.volume();
    const Vec<3> sigma = applied();
    for (int a = 0; a < 3; ++a) {
      const double dl = s_.cell.h(a, a) - h_old(a, a);
      last_area_dh_[a] = 0.5 * (v_old / h_old(a, a) + v_new / s_.cell.h(a, a)) * dl;
      s_.energy.boundary_work -= sigma[a] * last_area_dh_[a];
    }
    const double dt = s_.time_step;
    s_.time_step = 1.0;
    bool followed = true;
    try {
      const double closure = s_.neighbors.update(s_.particles, s_.cell, s_.pairs, s_.wall_contacts);
      dynamics::compute_forces(s_, closure);
    } catch (const neighbor::RunawayMotion&) {
      followed = false;
    } catch (const neighbor::CellTooThin&) {  // a step that collapses the cell is no step either
      followed = false;
    }
    s_.time_step = dt;
    at_rest();
    return followed;
  }

  // The out-of-balance forces on the network's DOFs as the kernel gives them: each grain's force and
  // torque from every one of its contacts, and V (sigma - applied) on the strains. It is
  // out_of_balance() of the network but for the contacts the network leaves out (rattlers' below
  // the force threshold, released grains' below kWeakGrainForce of the mean), which must count in
  // their neighbours' balance.
  Eigen::VectorXd kernel_out_of_balance(const ContactNetwork<3>& net) {
    Eigen::VectorXd r = Eigen::VectorXd::Zero(net.dofs.size);
    const auto& p = s_.particles;
    for (std::size_t g = 0; g < p.size(); ++g) {
      if (const int tr = net.dofs.translation[g]; tr >= 0)
        for (int a = 0; a < 3; ++a) r[tr + a] = p.f[a][g];
      if (const int rot = net.dofs.rotation[g]; rot >= 0)
        for (int a = 0; a < 3; ++a) r[rot + a] = p.torque[a][g];
    }
    const Vec<3> sigma = dynamics::axis_stress(s_);
    for (int k = 0; k < 3; ++k) r[net.dofs.strain + k] = s_.cell.volume() * (sigma[k] - applied()[k]);
    return r;
  }

  double largest_out_of_balance(const ContactNetwork<3>& net) {
    const Eigen::VectorXd r = kernel_out_of_balance(net);
    const double p = def_.pressure, a = diameter_;
    const auto& dofs = net.dofs;
    double largest = 0.0;
    for (std::size_t g = 0; g < s_.particles.size(); ++g) {
      if (const int tr = dofs.translation[g]; tr >= 0) largest = std::max(largest, r.segment<3>(tr).norm() / (p * a * a));
      if (const int rot = dofs.rotation[g]; rot >= 0)
        largest = std::max(largest, r.segment<3>(rot).norm() / (p * a * a * a));
    }
    for (int k = 0; k < 3; ++k) largest = std::max(largest, std::abs(r[dofs.strain + k]) / (p * s_.cell.volume()));
    return largest;
  }

  // Newton corrections of the out-of-balance forces, each through the kernel; net is the network
  // of the current state and is kept up to date. A correction by a reused factorization that raises
  // the out-of-balance force kFlungGrain times or more (near a soft mode an old tangent can fling a
  // grain) is taken back and done again with a fresh one.
  bool correct(ContactNetwork<3>& net, std::string& failure) {
    bool fresh = false;
    // The best state met on the way that is in equilibrium to the tolerance: where the corrections
    // fail from there (near a soft mode a correction can fling a grain), the path goes on from it.
    std::optional<state::System<3>> balanced;
    double balanced_residual = kInfinity;
    const state::System<3> start = s_;
    auto fall_back = [&](const std::string& why) {
      if (!balanced) {
        failure = why;
        s_ = start;
        return relax(net, failure);
      }
      s_ = std::move(*balanced);
      residual_ = balanced_residual;
      net = network();
      return true;
    };
    std::vector<double> history;  // the largest out-of-balance force before each correction
    for (int it = 0;; ++it) {
      residual_ = largest_out_of_balance(net);
      history.push_back(residual_);
      if (residual_ <= kCorrectionFraction * def_.tolerance) return true;
      if (residual_ <= def_.tolerance && residual_ < balanced_residual) {
        balanced = s_;
        balanced_residual = residual_;
      }
      if (it >= kMaxCorrections)
        return fall_back(fmt::format("{:.3g} of the tolerance left after {} corrections", residual_ / def_.tolerance, it));
      if (it >= kStallWindow && residual_ > kStallRatio * history[it - kStallWindow])
        return fall_back(fmt::format("the corrections stalled at {:.3g} of the tolerance after {}", residual_ / def_.tolerance, it));
      const bool reuse = !fresh && it < kReusedCorrections;
      // The tangent of every frictional contact sticking: stiffer than the consistent one where
      // contacts slide, so that no grain whose contacts all slide turns freely under the
      // correction; the kernel's return mapping slides them.
      ContactNetwork<3> sticking = net;
      for (std::size_t c = 0; c < sticking.size(); ++c)
        if (sticking.friction[c] > 0.0 && sticking.status[c] != ContactStatus::open) sticking.status[c] = ContactStatus::sticking;
      if (!factor(sticking, reuse)) return fall_back("singular tangent");
      const Eigen::VectorXd r = kernel_out_of_balance(net);
      const Eigen::VectorXd delta = solver_.solve(r);
      ++corrections_;
      if (delta.allFinite() && (lcp_correction(net, delta) || krylov_correction(net, r, delta))) continue;
      if (!delta.allFinite()) return fall_back("a correction that is not finite");
      if (!reuse) {  // Newton's own steps: a transient rise of the largest force is theirs to make, within bounds
        if (!move(net, delta)) return fall_back("a correction moved a grain farther than the neighbour list follows");
        net = network();
        if (const double now = largest_out_of_balance(net); !(now < kFlungGrain * kFlungGrain * residual_))
          return fall_back(fmt::format("a correction raised the largest out-of-balance force {:.3g} times", now / residual_));
        continue;
      }
      const state::System<3> before = s_;
      const bool followed = move(net, delta);
      ContactNetwork<3> after = followed ? network() : net;
      if (followed && largest_out_of_balance(after) < kFlungGrain * residual_) {
        net = std::move(after);
        continue;
      }
      s_ = before;
      fresh = true;
      factored_ok_ = false;  // the next factorization is a fresh one
    }
  }

  // The corrections' last resort where Newton's fail (a loosely coordinated network, state C, has
  // grains on their cone whose sliding the sticking tangent cannot follow and the consistent one
  // turns freely): the dynamics' own relaxation (FIRE, the applied stresses on the cell) to
  // kCorrectionFraction of the tolerance, from the state the step left. It balances what the step
  // mispredicted; one that strains the cell far beyond the step has instead carried the path
  // through a loss of stability, which the step loop checks (theory 10.5). False where it finds no
  // equilibrium or the cell collapses.
  bool relax(ContactNetwork<3>& net, std::string& failure) {
    for (int k = 0; k < 3; ++k) s_.cell.driver[k].target_stress = applied()[k];
    s_.contact.damping_ratio = saved_damping_;
    dynamics::RelaxationDef def;
    def.method = dynamics::Relaxation::fire;
    def.criterion.tolerance = kCorrectionFraction * def_.tolerance;
    def.criterion.reference_pressure = def_.pressure;
    def.criterion.reference_diameter = diameter_;
    def.max_steps = kRelaxationSteps;
    ++relaxations_;
    dynamics::RelaxationOutcome out;
    try {
      out = dynamics::relax_to_equilibrium(s_, def);
    } catch (const neighbor::CellTooThin& e) {  // the sample failed under the applied stresses
      s_.contact.damping_ratio = 0.0;
      failure += fmt::format("; the relaxation found no equilibrium (the cell collapsed under the applied stresses: {})",
                             e.what());
      return false;  // the caller takes the state back
    } catch (const dynamics::StateBlowUp& e) {  // or it flew apart (beyond a limit load)
      s_.contact.damping_ratio = 0.0;
      failure += fmt::format("; the relaxation found no equilibrium (the grains ran away under the applied stresses: {})",
                             e.what());
      return false;
    }
    s_.contact.damping_ratio = 0.0;
    at_rest();
    dynamics::evaluate_forces(s_);
    relaxation_steps_ += out.steps;
    net = network();
    residual_ = largest_out_of_balance(net);
    if (!out.converged) {
      failure += "; the relaxation found no equilibrium (" + out.reason + ")";
      return false;
    }
    return true;
  }

  // The correction by K_cons^-1 r, K_cons the tangent of the network's statuses, solved by GMRES
  // on the factorized sticking tangent from its step: kept where the kernel's out-of-balance force
  // falls below what it was (near a free turn of a grain whose contacts all slide, K_cons can send
  // the grain far: the sticking step is then taken instead). False where no contact slides or the
  // step was taken back.
  bool krylov_correction(ContactNetwork<3>& net, const Eigen::VectorXd& r, const Eigen::VectorXd& sticking_step) {
    bool any_sliding = false;
    for (std::size_t c = 0; c < net.size() && !any_sliding; ++c)
      any_sliding = net.friction[c] > 0.0 && net.status[c] == ContactStatus::sliding;
    if (!any_sliding) return false;
    const Eigen::SparseMatrix<double>& k = tangent(net);
    Eigen::GMRES<Eigen::SparseMatrix<double>, FactorizationPreconditioner> gmres;
    gmres.preconditioner().use(&solver_);
    gmres.compute(k);
    gmres.set_restart(kKrylovIterations);
    gmres.setMaxIterations(kKrylovIterations);
    // Inexact Newton: the linear residual need only fall below what the correction must remove to
    // reach its target (a margin for the kernel's non-smooth forces): not to kKrylovTolerance
    // where the residual is already near it.
    const double target = kCorrectionFraction * def_.tolerance;
    gmres.setTolerance(std::clamp(kKrylovMargin * target / residual_, kKrylovTolerance, kLoosestKrylovTolerance));
    const Eigen::VectorXd step = gmres.solveWithGuess(r, sticking_step);
    if (!step.allFinite()) return false;
    return descend(net, step);
  }

  // The step, or half of it up to three times, where it lowers the largest out-of-balance force
  // (the kernel's forces are not smooth where contacts reach or leave their cone); false, the
  // state as it was, where none does.
  bool descend(ContactNetwork<3>& net, const Eigen::VectorXd& step) {
    const state::System<3> before = s_;
    for (double fraction = 1.0; fraction >= kSmallestKrylovFraction; fraction *= 0.5) {
      if (move(net, fraction * step)) {
        ContactNetwork<3> after = network();
        if (largest_out_of_balance(after) < residual_) {
          net = std::move(after);
          return true;
        }
      }
      s_ = before;
    }
    return false;
  }

  // The correction as the kernel makes it: the sticking response to the out-of-balance force and
  // the slips that the return mapping makes along it on the contacts on their cone, decided by the
  // cone's LCP with the room each contact has left (a sliding contact that the correction unloads
  // sticks, as in the kernel; the consistent tangent of krylov_correction lets it slide on, and its
  // step, a first-order mismatch of the kernel's forces, converged by a constant factor). False
  // where no contact is on its cone, Lemke's method finds no solution, or the step lowers no force.
  bool lcp_correction(ContactNetwork<3>& net, const Eigen::VectorXd& sticking_step) {
    std::vector<std::size_t> cone;
    std::vector<double> slack;
    std::vector<std::uint8_t> start;
    for (std::size_t c = 0; c < net.size(); ++c) {
      if (net.friction[c] == 0.0 || net.status[c] == ContactStatus::open) continue;
      const ContactGeometry<3> g = contact_geometry(s_, net, c);
      const bool sliding = net.status[c] == ContactStatus::sliding;
      if (!sliding && !on_cone(net, c, g)) continue;
      cone.push_back(c);
      slack.push_back(std::max(0.0, net.friction[c] * normal_force(s_, net, c, g) - tangential(net, c, g).norm()));
      start.push_back(sliding ? 1 : 0);
    }
    if (cone.empty()) return false;
    Eigen::VectorXd step;
    std::vector<double> lambda;
    ++correction_lcps_;
    if (cone_lcp(net, cone, sticking_step, slack, start, step, lambda).status != LcpStatus::solved || !step.allFinite())
      return false;
    return descend(net, step);
  }

  double path_stiffness(const ContactNetwork<3>& net, const Eigen::VectorXd& u, double work) const {
    double norm2 = 0.0, kn = 0.0;
    const double r = 0.5 * diameter_;
    for (std::size_t g = 0; g < s_.particles.size(); ++g) {
      if (const int tr = net.dofs.translation[g]; tr >= 0) norm2 += u.segment<3>(tr).squaredNorm();
      if (const int rot = net.dofs.rotation[g]; rot >= 0) norm2 += u.segment<3>(rot).squaredNorm() * r * r;
    }
    std::size_t closed = 0;
    for (std::size_t c = 0; c < net.size(); ++c) {
      if (net.status[c] == ContactStatus::open) continue;
      kn += contact_stiffness(s_, net, c, contact_geometry(s_, net, c).overlap).normal;
      ++closed;
    }
    kn = closed ? kn / static_cast<double>(closed) : 1.0;
    return norm2 > 0.0 ? work / norm2 / kn : 0.0;
  }

  // The energy ledger of the path (theory 13.5): the work of the applied stresses on the cell (move(),
  // the relaxations' integrator), the elastic energy of the kernel's springs, and the dissipation
  // the kernel books in its return mapping (Coulomb sliding and the Mindlin rescaling of F_T). The
  // relaxations' viscous and FIRE dissipations enter the residual, which they would otherwise leave.
  EnergyBalance balance() const {
    EnergyBalance b;
    b.boundary_work = s_.energy.boundary_work;
    b.elastic_energy = dynamics::elastic_energy(s_);
    b.elastic_change = b.elastic_energy - start_elastic_;
    b.friction_dissipation = s_.energy.friction_dissipation;
    const double relaxations =
        s_.energy.damping_dissipation + s_.energy.boundary_dissipation + s_.energy.relaxation_dissipation;
    b.residual = b.boundary_work - b.elastic_change - b.friction_dissipation - relaxations;
    return b;
  }

  // The contacts that slide along the path's response at the current load (the statuses of its last
  // step, as the 2D path reports them): the kernel's flags instead say which contacts the last
  // correction's tiny increment pushed over their cone, which flickers from row to row.
  static std::size_t sliding_contacts(const ContactNetwork<3>& net) {
    std::size_t n = 0;
    for (std::size_t c = 0; c < net.size(); ++c) n += net.friction[c] > 0.0 && net.status[c] == ContactStatus::sliding;
    return n;
  }

  void record(const SemObserver3d& on_record, bool unloading) {
    last_recorded_q_ = q_;
    for (int k = 0; k < 3; ++k) s_.cell.driver[k].target_stress = applied()[k];
    if (!on_record) return;
    SemPoint point;
    point.q = q_;
    point.unloading = unloading;
    point.events = events_;
    point.sliding = path_sliding_;
    point.path_stiffness = last_stiffness_;
    point.second_order_work = last_work_;
    point.residual = residual_;
    point.energy = balance();
    on_record(s_, point);
  }

  SemOutcome& finish(SemOutcome& out, const std::string& reason) {
    out.reason = reason;
    if (!out.reached_max_q) out.q1 = q_;
    out.events = events_;
    out.sliding = path_sliding_;
    out.energy = balance();
    out.factorizations = solver_.factorizations();
    out.refactorizations = solver_.refactorizations();
    out.reused_factorizations = solver_.reused_factorizations();
    out.solves = solver_.solves();
    out.corrections = corrections_;
    out.status_iterations = status_iterations_;
    out.status_flips = status_flips_;
    out.lcp_solves = lcp_solves_;
    out.probe_steps = probe_steps_;
    out.step_retries = step_retries_;
    out.correction_lcps = correction_lcps_;
    out.relaxations = relaxations_;
    out.relaxation_steps = relaxation_steps_;
    out.weak_grains_released = released_;
    out.factor_seconds = solver_.factor_seconds();
    out.solve_seconds = solver_.solve_seconds();
    s_.contact.damping_ratio = saved_damping_;
    for (int k = 0; k < 3; ++k) s_.cell.driver[k].target_stress = applied()[k];
    at_rest();
    dynamics::evaluate_forces(s_);
    return out;
  }

  state::System<3>& s_;
  const SemDef& def_;
  NetworkOptions options_;
  // The factors of a 3D packing's tangent are nearly dense: UMFPACK's dense fronts (TangentSolver::Method).
  TangentSolver solver_{TangentSolver::Method::multifrontal};
  FixedPatternAssembly<3> assembly_;
  std::vector<std::uint32_t> assembled_i_, assembled_j_;
  std::vector<int> assembled_translation_, assembled_rotation_;
  bool factored_ok_ = false, factored_sticking_ = false;
  int factor_age_ = 0, factored_dofs_ = -1;
  Eigen::Index factored_nonzeros_ = -1;
  std::vector<std::uint32_t> factored_i_, factored_j_;
  std::vector<int> factored_translation_;
  std::vector<bool> factored_open_;
  std::unordered_map<std::uint64_t, bool> unloading_guess_;
  std::unordered_map<std::uint64_t, Eigen::VectorXd> column_cache_;
  double saved_damping_ = 0.0;
  double diameter_ = 1.0;
  double q_ = 0.0;
  double last_recorded_q_ = -kInfinity;
  double initial_compliance_ = 0.0;
  double initial_work_ = 0.0, last_work_ = 0.0, last_stiffness_ = 0.0, residual_ = 0.0;
  double start_elastic_ = 0.0;
  std::array<double, 3> last_area_dh_{};  // A_a dL_a of the last move
  std::size_t path_sliding_ = 0;  // sliding contacts of the last step's response
  long long lcp_solves_ = 0, probe_steps_ = 0, step_retries_ = 0, correction_lcps_ = 0, released_ = 0, relaxations_ = 0, relaxation_steps_ = 0;
  bool lcp_failed_ = false;
  long long events_ = 0, status_iterations_ = 0, corrections_ = 0, status_flips_ = 0;
};

}  // namespace

SemOutcome follow_path_3d(state::System<3>& s, const SemDef& def, const SemObserver3d& on_record) {
  Follower3d follower(s, def);
  return follower.run(on_record);
}

}  // namespace staircase::sem
