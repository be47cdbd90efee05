#include "path_follower.hpp"

#include "staircase/core/assert.hpp"

namespace staircase::sem::detail {

Eigen::VectorXd PathFollower::load_vector(double direction) const {
  Eigen::VectorXd b = Eigen::VectorXd::Zero(net_.dofs.size);
  b[net_.dofs.wall[1]] = -direction * s_.cell.face_area(1);  // dF_ext on the axial wall: -dq A
  return b;
}

// K^-1 b for the load of a unit dq (load_vector): a single DOF, the axial wall.
Eigen::VectorXd PathFollower::response(double direction) {
  return solver_.solve_unit(net_.dofs.wall[1], -direction * s_.cell.face_area(1));
}

// Brings the solver to the tangent of the current statuses: a fresh factorization of K when the
// low-rank part grew too large or old (or a caller asked for one), otherwise the low-rank change of
// every contact whose status differs from the one the solver holds and of every grain that left or
// rejoined the network since (the pin of pin_departed_grains, added or taken off: rank 3). Grains
// leave and rejoin hundreds of times on a path of thousands of disks; a factorization each time was
// most of the factorizations.
bool PathFollower::factor() {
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

PathFollower::GrainPin PathFollower::grain_pin(std::uint32_t g) const {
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
void PathFollower::pin_departed_grains() {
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

bool PathFollower::full_factorization() {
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

}  // namespace staircase::sem::detail
