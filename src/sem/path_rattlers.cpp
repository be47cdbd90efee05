#include "path_follower.hpp"

#include <algorithm>
#include <cmath>

namespace staircase::sem::detail {

// The largest normal force of each grain's closed contacts.
std::vector<double> PathFollower::largest_contact_forces() const {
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
std::vector<std::uint32_t> PathFollower::mechanism_grains(const Eigen::VectorXd& u) const {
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
bool PathFollower::rescue_weak_grains(const std::vector<std::uint32_t>& grains, bool all_weak) {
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
void PathFollower::remove_grain(std::uint32_t g) {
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
bool PathFollower::expel_weak_grains(const std::vector<std::size_t>& contacts) {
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

// Grains left with too few force-carrying contacts leave the network (as in analysis::coordination):
// they carry no force. A contact closed at the apex (F_N = 0) does not count: a grain whose closed
// contacts all carry no force has a floppy mode along which sliders at the apex have no stiffness,
// and its statuses would be decided by rounding.
void PathFollower::prune_rattlers() {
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

// Grains outside the network carry no force: where the network's motion has pressed one into a
// grain or a wall (a rattler in a cage that shrinks, or a grain that left the network), it is
// pushed back to touching, as it would be moved away freely in a quasistatic process. The DEM's
// candidate pairs are the ones looked at (the path moves the grains by far less than their skin).
// An overlap left after the passes is a contact that the network lacks: the DEM's view of the
// state counts it as created (curve.csv contacts_created).
void PathFollower::settle_detached_grains() {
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
bool PathFollower::track_detached_grains() {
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

}  // namespace staircase::sem::detail
