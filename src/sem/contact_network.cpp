#include "staircase/sem/contact_network.hpp"

#include <algorithm>
#include <cmath>
#include <unordered_map>

#include "staircase/analysis/coordination.hpp"

namespace staircase::sem {

template <int D>
ContactGeometry<D> contact_geometry(const state::System<D>& s, const ContactNetwork<D>& net, std::size_t c) {
  const auto& p = s.particles;
  ContactGeometry<D> g;
  const std::uint32_t i = net.grain_i[c];
  if (net.is_wall(c)) {
    const int axis = net.wall[c] / 2;
    const bool upper = net.wall[c] % 2 == 1;
    const double gap = upper ? s.cell.h(axis, axis) - p.x[axis][i] : p.x[axis][i];
    g.normal = Vec<D>::Unit(axis) * (upper ? 1.0 : -1.0);
    g.branch = g.normal * gap;
    g.distance = gap;
    g.overlap = p.radius[i] - gap;
    g.lever_i = p.radius[i];  // a flat wall: the contact point is on the wall plane
    g.lever_j = 0.0;
    return g;
  }
  const std::uint32_t j = net.grain_j[c];
  Vec<D> shift;
  for (int a = 0; a < D; ++a) shift[a] = net.image[c][a];
  g.branch = p.position(j) - p.position(i) + s.cell.h * shift;
  g.distance = g.branch.norm();
  g.normal = g.branch / g.distance;
  g.overlap = p.radius[i] + p.radius[j] - g.distance;
  // Levers R - h/2, as in the force kernel; an open contact keeps R (h < 0 would lengthen them).
  const double half = g.overlap > 0.0 ? 0.5 * g.overlap : 0.0;
  g.lever_i = p.radius[i] - half;
  g.lever_j = p.radius[j] - half;
  return g;
}

template <int D>
ContactTerms<D> contact_terms(const ContactNetwork<D>& net, std::size_t c,
                              const ContactGeometry<D>& g) {
  constexpr int R = kRotationDofs<D>;
  const auto& dofs = net.dofs;
  ContactTerms<D> t;
  auto add = [&](int dof, const Vec<D>& coefficient, bool translation, bool rotation, int axis = -1, double lever = 0.0,
                 int strain_a = -1, int strain_b = -1) {
    if (dof < 0) return;
    t.dof[t.count] = dof;
    t.coefficient[t.count] = coefficient;
    t.is_translation[t.count] = translation ? 1 : 0;
    t.is_rotation[t.count] = rotation ? 1 : 0;
    t.rotation_axis[t.count] = static_cast<std::int8_t>(axis);
    t.lever[t.count] = lever;
    t.strain_component[t.count] = {static_cast<std::int8_t>(strain_a), static_cast<std::int8_t>(strain_b)};
    ++t.count;
  };
  // du = du_j - du_i - (l_i dtheta_i + l_j dtheta_j) x n (+ e . l across a strained periodic cell).
  auto add_grain = [&](std::uint32_t grain, double sign, double lever) {
    const int tr = dofs.translation[grain], rot = dofs.rotation[grain];
    for (int a = 0; a < D; ++a) add(tr < 0 ? -1 : tr + a, sign * Vec<D>::Unit(a), true, false);
    for (int a = 0; a < R; ++a) {
      RotVec<D> axis = RotVec<D>::Zero();
      axis[a] = 1.0;
      add(rot < 0 ? -1 : rot + a, -lever * cross<D>(axis, g.normal), false, true, a, lever);
    }
  };
  add_grain(net.grain_i[c], -1.0, g.lever_i);
  if (net.is_wall(c)) {
    const int axis = net.wall[c] / 2;
    if (net.wall[c] % 2 == 1) add(dofs.wall[axis], Vec<D>::Unit(axis), true, false);
    return t;
  }
  add_grain(net.grain_j[c], 1.0, g.lever_j);
  if (dofs.strain >= 0) {
    int k = dofs.strain;
    for (int a = 0; a < D; ++a) add(k++, Vec<D>::Unit(a) * g.branch[a], false, false, -1, 0.0, a, a);
    if (dofs.strains > D)
      for (int a = 0; a < D; ++a)
        for (int b = a + 1; b < D; ++b)
          add(k++, 0.5 * (Vec<D>::Unit(a) * g.branch[b] + Vec<D>::Unit(b) * g.branch[a]), false, false, -1, 0.0, a, b);
  }
  return t;
}

template <int D>
void number_dofs(const state::System<D>& s, ContactNetwork<D>& net, const NetworkOptions& options) {
  constexpr int R = kRotationDofs<D>;
  const std::size_t n = s.particles.size();
  auto& dofs = net.dofs;
  dofs.translation.assign(n, -1);
  dofs.rotation.assign(n, -1);
  int next = 0;
  bool pinned = !options.pin_translation;
  for (std::size_t g = 0; g < n; ++g) {
    if (!(net.has_dofs.empty() ? net.in_network[g] : net.has_dofs[g])) continue;
    if (pinned) {
      dofs.translation[g] = next;
      next += D;
    } else {
      pinned = true;  // the first grain of the network holds the packing in place
    }
    dofs.rotation[g] = next;
    next += R;
  }
  for (int k = 0; k < D; ++k) {
    const bool mobile_wall = s.cell.walled(k) && s.cell.driver[k].control == geometry::AxisControl::stress;
    dofs.wall[k] = mobile_wall ? next++ : -1;
  }
  dofs.strain = -1;
  dofs.strains = 0;
  if (options.strain_dofs && !s.cell.any_walls()) {
    dofs.strain = next;
    dofs.strains = options.shear_strain_dofs ? DofLayout<D>::kStrainDofs : D;
    next += dofs.strains;
  }
  dofs.size = next;
}

template <int D>
ContactNetwork<D> build_network(const state::System<D>& s, const NetworkOptions& options) {
  const analysis::Coordination coordination = analysis::coordination(s, options.force_tolerance);
  ContactNetwork<D> net;
  net.in_network.assign(s.particles.size(), false);
  for (std::size_t g = 0; g < s.particles.size(); ++g)
    net.in_network[g] = !options.remove_rattlers || !coordination.rattler[g];

  const auto& pf = s.pairs.history.normal_force;
  const auto& wf = s.wall_contacts.history.normal_force;
  const double threshold = analysis::force_threshold(s, options.force_tolerance);
  if (!options.excluded.empty()) {
    for (std::size_t g = 0; g < s.particles.size(); ++g)
      if (options.excluded[g]) net.in_network[g] = false;
    const int minimum = s.contact.friction_coefficient > 0.0 ? 2 : D + 1;  // analysis::coordination's rule
    for (bool changed = true; changed;) {
      changed = false;
      std::vector<int> count(s.particles.size(), 0);
      for (std::size_t k = 0; k < s.pairs.size(); ++k) {
        const auto i = s.pairs.i[k], j = s.pairs.j[k];
        if (!(pf[k] > threshold) || !net.in_network[i] || !net.in_network[j]) continue;
        ++count[i];
        ++count[j];
      }
      for (std::size_t k = 0; k < s.wall_contacts.size(); ++k)
        if (wf[k] > threshold && net.in_network[s.wall_contacts.particle[k]]) ++count[s.wall_contacts.particle[k]];
      for (std::size_t g = 0; g < s.particles.size(); ++g)
        if (net.in_network[g] && count[g] < minimum) {
          net.in_network[g] = false;
          changed = true;
        }
    }
  }

  auto push = [&](std::uint32_t i, std::uint32_t j, int wall, const std::array<std::int8_t, D>& image, std::size_t k,
                  const neighbor::ContactHistory<D>& hist, double mu, double effective_radius) {
    net.grain_i.push_back(i);
    net.grain_j.push_back(j);
    net.wall.push_back(static_cast<std::int8_t>(wall));
    net.image.push_back(image);
    net.source.push_back(static_cast<std::uint32_t>(k));
    net.friction.push_back(mu);
    net.effective_radius.push_back(effective_radius);
    // The dynamics' h_p is the contact's state only under associated sliding (else it is not kept).
    net.plastic_overlap.push_back(s.contact.associated_sliding ? hist.plastic_overlap[k] : 0.0);
    net.tangential_force_3d.push_back(hist.tangential(k));
    net.tangential_force.push_back(0.0);
    net.slide_sign.push_back(0.0);
    // A frictionless contact is a permanent slider with F_T = 0.
    const bool sliding = mu == 0.0 || hist.sliding[k] != 0;
    net.status.push_back(sliding ? ContactStatus::sliding : ContactStatus::sticking);
  };
  for (std::size_t k = 0; k < s.pairs.size(); ++k) {
    const auto i = s.pairs.i[k], j = s.pairs.j[k];
    if (!(pf[k] > threshold) || !net.in_network[i] || !net.in_network[j]) continue;
    std::array<std::int8_t, D> image;
    for (int a = 0; a < D; ++a) image[a] = s.pairs.image[a][k];
    push(i, j, -1, image, k, s.pairs.history, s.contact.friction_coefficient, s.pairs.effective_radius[k]);
  }
  for (std::size_t k = 0; k < s.wall_contacts.size(); ++k) {
    const auto g = s.wall_contacts.particle[k];
    if (!(wf[k] > threshold) || !net.in_network[g]) continue;
    push(g, 0, s.wall_contacts.wall[k], {}, k, s.wall_contacts.history, s.contact.wall_friction_coefficient,
         s.particles.radius[g]);
  }
  // Pairs about to touch, open with their gap (h_p = 0: they close at h = 0); a touching pair
  // below the force threshold is open at the apex (h_p = h).
  const std::size_t pressing = net.size();
  if (options.gap_pairs > 0.0) {
    auto pair_gap = [&](std::size_t k) {
      const auto i = s.pairs.i[k], j = s.pairs.j[k];
      Vec<D> shift;
      for (int a = 0; a < D; ++a) shift[a] = s.pairs.image[a][k];
      return (s.particles.position(j) - s.particles.position(i) + s.cell.h * shift).norm() - s.particles.radius[i] -
             s.particles.radius[j];
    };
    auto wall_gap = [&](std::size_t k) {
      const auto g = s.wall_contacts.particle[k];
      const int axis = s.wall_contacts.wall[k] / 2;
      const bool upper = s.wall_contacts.wall[k] % 2 == 1;
      return (upper ? s.cell.h(axis, axis) - s.particles.x[axis][g] : s.particles.x[axis][g]) - s.particles.radius[g];
    };
    // Mobile rattlers: those next to the network or a wall, so that each is coupled to it (a
    // cluster of rattlers alone would be a block of its own in K).
    std::vector<bool> mobile = net.in_network;
    if (options.rattler_dofs) {
      for (std::size_t k = 0; k < s.pairs.size(); ++k) {
        const auto i = s.pairs.i[k], j = s.pairs.j[k];
        if (net.in_network[i] == net.in_network[j] || !(pair_gap(k) < options.gap_pairs)) continue;
        mobile[net.in_network[i] ? j : i] = true;
      }
      for (std::size_t k = 0; k < s.wall_contacts.size(); ++k)
        if (wall_gap(k) < options.gap_pairs) mobile[s.wall_contacts.particle[k]] = true;
      net.has_dofs = mobile;
    }
    for (std::size_t k = 0; k < s.pairs.size(); ++k) {
      const auto i = s.pairs.i[k], j = s.pairs.j[k];
      if (!mobile[i] || !mobile[j]) continue;
      if (pf[k] > threshold && net.in_network[i] && net.in_network[j]) continue;  // pressing, above
      if (!(pair_gap(k) < options.gap_pairs)) continue;
      std::array<std::int8_t, D> image;
      for (int a = 0; a < D; ++a) image[a] = s.pairs.image[a][k];
      push(i, j, -1, image, k, s.pairs.history, s.contact.friction_coefficient, s.pairs.effective_radius[k]);
    }
    for (std::size_t k = 0; k < s.wall_contacts.size(); ++k) {
      const auto g = s.wall_contacts.particle[k];
      if (!mobile[g] || (wf[k] > threshold && net.in_network[g])) continue;
      if (!(wall_gap(k) < options.gap_pairs)) continue;
      push(g, 0, s.wall_contacts.wall[k], {}, k, s.wall_contacts.history, s.contact.wall_friction_coefficient,
           s.particles.radius[g]);
    }
  }
  number_dofs(s, net, options);
  for (std::size_t c = pressing; c < net.size(); ++c) {
    net.status[c] = ContactStatus::open;
    net.tangential_force_3d[c] = Vec<D>::Zero();
    net.plastic_overlap[c] = std::max(0.0, contact_geometry(s, net, c).overlap);
  }
  // 2D: the tangential force as a signed scalar along t.
  if constexpr (D == 2) {
    for (std::size_t c = 0; c < net.size(); ++c) {
      const auto g = contact_geometry(s, net, c);
      const Vec<2> t(-g.normal[1], g.normal[0]);
      net.tangential_force[c] = net.tangential_force_3d[c].dot(t);
      net.slide_sign[c] = net.tangential_force[c] >= 0.0 ? 1.0 : -1.0;
    }
  }
  return net;
}

void write_back(state::System<2>& s, const ContactNetwork<2>& net) {
  // Contacts are found by key: a neighbour-list rebuild since the network was built reorders the lists.
  std::unordered_map<std::uint64_t, std::size_t> pair_index, wall_index;
  for (std::size_t k = 0; k < s.pairs.size(); ++k) pair_index.emplace(s.pairs.key(k), k);
  for (std::size_t k = 0; k < s.wall_contacts.size(); ++k) wall_index.emplace(s.wall_contacts.key(k), k);
  for (std::size_t c = 0; c < net.size(); ++c) {
    const bool wall = net.is_wall(c);
    auto& hist = wall ? s.wall_contacts.history : s.pairs.history;
    const auto& index = wall ? wall_index : pair_index;
    const auto found = index.find(wall ? neighbor::WallContactList<2>::key(net.grain_i[c], static_cast<std::uint8_t>(net.wall[c]))
                                       : neighbor::PairList<2>::key(net.grain_i[c], net.grain_j[c]));
    if (found == index.end()) continue;  // no longer a candidate: the grains moved apart by more than the skin
    const std::size_t k = found->second;
    const auto g = contact_geometry(s, net, c);
    const Vec<2> t(-g.normal[1], g.normal[0]);
    const bool open = net.status[c] == ContactStatus::open;
    hist.set_tangential(k, open ? Vec<2>::Zero().eval() : Vec<2>(net.tangential_force[c] * t));
    hist.sliding[k] = net.status[c] == ContactStatus::sliding && net.friction[c] > 0.0 ? 1 : 0;
  }
}

template <int D>
GrainMove largest_grain_move(const DofLayout<D>& dofs, const std::vector<double>& radius, const Eigen::VectorXd& u) {
  GrainMove largest;
  for (std::size_t g = 0; g < dofs.translation.size(); ++g) {
    double move = 0.0;
    if (const int t = dofs.translation[g]; t >= 0)
      for (int a = 0; a < D; ++a) move = std::max(move, std::abs(u[t + a]));
    if (const int r = dofs.rotation[g]; r >= 0)
      for (int a = 0; a < kRotationDofs<D>; ++a) move = std::max(move, radius[g] * std::abs(u[r + a]));
    if (move > largest.size) largest = {move, g};
  }
  return largest;
}

template ContactGeometry<2> contact_geometry(const state::System<2>&, const ContactNetwork<2>&, std::size_t);
template ContactGeometry<3> contact_geometry(const state::System<3>&, const ContactNetwork<3>&, std::size_t);
template ContactTerms<2> contact_terms(const ContactNetwork<2>&, std::size_t,
                                       const ContactGeometry<2>&);
template ContactTerms<3> contact_terms(const ContactNetwork<3>&, std::size_t,
                                       const ContactGeometry<3>&);
template void number_dofs(const state::System<2>&, ContactNetwork<2>&, const NetworkOptions&);
template void number_dofs(const state::System<3>&, ContactNetwork<3>&, const NetworkOptions&);
template ContactNetwork<2> build_network(const state::System<2>&, const NetworkOptions&);
template ContactNetwork<3> build_network(const state::System<3>&, const NetworkOptions&);
template GrainMove largest_grain_move(const DofLayout<2>&, const std::vector<double>&, const Eigen::VectorXd&);
template GrainMove largest_grain_move(const DofLayout<3>&, const std::vector<double>&, const Eigen::VectorXd&);

}  // namespace staircase::sem
