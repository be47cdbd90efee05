#pragma once
// The contact network of the static elastoplastic method (theory 10): the force-carrying contacts of a
// packing, rattlers removed, each with its status, its forces and the degrees of freedom it couples.
// Built from a state::System and written back to it, so that every SEM state can be measured,
// checked for equilibrium and saved by the same code as a DEM state.
//
// Kinematics (theory 10.1, generalized to d = 2 and 3 and to walls and periodic cells): the relative
// displacement of the contact points is a linear form of the degrees of freedom,
//   du = sum_k c_k U_k,
// with one vector coefficient c_k per degree of freedom the contact touches (ContactTerms). The
// generalized internal force of a contact force F (acting on j, or on the wall) is then c_k . F on
// DOF k, and the spring part of the stiffness is c_k^T Q^T D Q c_l with Q the contact frame (n, t)
// and D the status-dependent 2x2 (3x3) law. The contact point sits midway through the overlap, at
// levers R - h/2 from the centres, as in the dynamics (forces.cpp): SEM and DEM share the model.
#include <array>
#include <cstdint>
#include <vector>

#include "staircase/state/system.hpp"

namespace staircase::sem {

enum class ContactStatus : std::uint8_t { sticking, sliding, open };

// Degrees of freedom: for each grain of the network D translations and 1 (2D) or 3 (3D) rotations;
// the mobile walls (their normal displacement, outward positive); in a periodic cell the strain
// components (e_11, e_22, [e_33], then engineering shears 2 e_ab, a < b; extension positive).
// A translation may be pinned (-1) to remove the rigid translation of a periodic packing.
template <int D>
struct DofLayout {
  std::vector<int> translation;  // first DOF of grain g's translations, -1 if none (rattler or pinned)
  std::vector<int> rotation;     // first DOF of its rotations, -1 for rattlers
  std::array<int, D> wall{};     // DOF of the mobile wall of axis k, -1 if that axis has none
  int strain = -1;               // first strain DOF, -1 without
  int strains = 0;               // strain DOFs: the D normal ones, then the shears unless left out
  int size = 0;

  static constexpr int kStrainDofs = D * (D + 1) / 2;
};

template <int D>
struct ContactNetwork {
  // One entry per contact of the initial network: grain pairs, then grain-wall contacts.
  std::vector<std::uint32_t> grain_i;
  std::vector<std::uint32_t> grain_j;       // unused for a wall contact
  std::vector<std::int8_t> wall;            // -1 for a grain pair, else 2 k (fixed) or 2 k + 1 (mobile)
  std::vector<std::array<std::int8_t, D>> image;  // periodic image of j
  std::vector<std::uint32_t> source;        // index in System::pairs or wall_contacts when built
  std::vector<ContactStatus> status;
  std::vector<double> slide_sign;           // 2D: sign of F_T while sliding
  std::vector<double> friction;             // mu of the contact (grains or walls)
  std::vector<double> effective_radius;
  std::vector<double> plastic_overlap;      // h_p: F_N = F_el(h - h_p) (associated sliding dilates)
  std::vector<double> tangential_force;     // 2D: F_T along t = (-n_y, n_x) [force]
  std::vector<Vec<D>> tangential_force_3d;  // 3D: F_T as a vector
  // 3D: contacts whose overlap decreases along the response, so that a K_T that depends on the
  // overlap (Hertz-Mindlin) falls and F_T is rescaled with it, as the dynamics does (interaction.hpp);
  // empty: none. Where K_T grows F_T is kept, so the tangent depends on this choice.
  std::vector<bool> normal_unloading;
  std::vector<bool> in_network;             // grain kept (not a rattler)
  std::vector<bool> has_dofs;               // grain has DOFs: in_network, or a rattler kept mobile
                                            // (NetworkOptions::rattler_dofs); empty: in_network
  DofLayout<D> dofs;

  std::size_t size() const { return grain_i.size(); }
  bool is_wall(std::size_t c) const { return wall[c] >= 0; }

  // Reorders the contacts: contact k of the result is contact order[k] of this network (the DOF
  // layout is unchanged).
  void permute(const std::vector<std::size_t>& order) {
    auto apply = [&](auto& v) {
      if (v.size() != order.size()) return;  // an optional column left empty
      auto copy = v;
      for (std::size_t k = 0; k < order.size(); ++k) v[k] = copy[order[k]];
    };
    apply(grain_i);
    apply(grain_j);
    apply(wall);
    apply(image);
    apply(source);
    apply(status);
    apply(slide_sign);
    apply(friction);
    apply(effective_radius);
    apply(plastic_overlap);
    apply(tangential_force);
    apply(tangential_force_3d);
    apply(normal_unloading);
  }
};

// The geometry of one contact in the current configuration of the system.
template <int D>
struct ContactGeometry {
  Vec<D> normal;       // from i to j (or to the wall)
  Vec<D> branch;       // l = x_j - x_i + H image (grain pairs)
  double distance;     // |l| (grain pairs)
  double overlap;      // h (negative: a gap)
  double lever_i;      // centre of i to the contact point
  double lever_j;      // centre of j to the contact point (0 for a wall)
};

template <int D>
ContactGeometry<D> contact_geometry(const state::System<D>& system, const ContactNetwork<D>& network, std::size_t c);

// Up to 2 (D + R) + strain DOFs: the coefficients c_k of du = sum_k c_k U_k.
template <int D>
struct ContactTerms {
  static constexpr int kMax = 2 * (D + kRotationDofs<D>) + DofLayout<D>::kStrainDofs;
  std::array<int, kMax> dof{};
  std::array<Vec<D>, kMax> coefficient{};
  std::array<std::uint8_t, kMax> is_translation{};  // translations (and walls): the entries of G_N, G_phi
  std::array<std::uint8_t, kMax> is_rotation{};     // rotations: the entries of E (lever change)
  // What the 3D geometric terms need of each term: the rotation axis (else -1) and its grain's lever,
  // and for a strain DOF its components (a, b) (else -1), whose coefficient moves with the branch.
  std::array<std::int8_t, kMax> rotation_axis{};
  std::array<double, kMax> lever{};
  std::array<std::array<std::int8_t, 2>, kMax> strain_component{};
  int count = 0;
};

template <int D>
ContactTerms<D> contact_terms(const ContactNetwork<D>& network, std::size_t c,
                              const ContactGeometry<D>& g);

// 2D: f(dof, c_k) for each term of contact_terms, in its order and with its coefficients (the same
// arithmetic), without building ContactTerms: the path reads the terms of every contact at each
// solve and correction.
template <class F>
inline void for_each_contact_term(const ContactNetwork<2>& net, std::size_t c, const ContactGeometry<2>& g, F&& f) {
  const auto& dofs = net.dofs;
  auto grain = [&](std::uint32_t k, double sign, double lever) {
    if (const int tr = dofs.translation[k]; tr >= 0) {
      f(tr, Vec<2>(sign * Vec<2>::UnitX()));
      f(tr + 1, Vec<2>(sign * Vec<2>::UnitY()));
    }
    if (const int rot = dofs.rotation[k]; rot >= 0) f(rot, Vec<2>(-lever * -g.normal[1], -lever * g.normal[0]));
  };
  grain(net.grain_i[c], -1.0, g.lever_i);
  if (net.is_wall(c)) {
    const int axis = net.wall[c] / 2;
    if (net.wall[c] % 2 == 1 && dofs.wall[axis] >= 0) f(dofs.wall[axis], Vec<2>::Unit(axis).eval());
    return;
  }
  grain(net.grain_j[c], 1.0, g.lever_j);
}

struct NetworkOptions {
  bool strain_dofs = false;          // periodic axes: add the strain DOFs (moduli)
  bool shear_strain_dofs = true;     // with strain_dofs: the shears too (false: the cell stays orthogonal,
                                     // as in the DEM's triaxial tests)
  bool pin_translation = false;      // periodic: pin one grain's translation
  double force_tolerance = 1e-9;     // as analysis::force_threshold: below it a contact is absent
  bool remove_rattlers = true;       // false: keep every grain that touches (tests of small systems)
  double gap_pairs = 0.0;            // also the candidate pairs (and wall contacts) of network grains with a
                                     // gap below this [length], as open contacts: the SEM path closes them
                                     // when the gap does (contact creation); 0: the force-carrying ones only
  bool rattler_dofs = false;         // with gap_pairs: rattlers with a gap pair to a network grain or a wall get
                                     // DOFs, and their gap pairs join open, so that a path can follow a rattler
                                     // that the network's motion wedges into load
  std::vector<bool> excluded;        // grains kept out as rattlers (a path's released weak grains); the grains
                                     // this leaves with too few force-carrying contacts leave too
};

// The network of the current state (forces as the last force evaluation left them): force-carrying
// contacts between non-rattlers, their statuses from the sliding flags of the dynamics, and the
// DOF layout. Rattlers are removed by the rule of analysis::coordination.
template <int D>
ContactNetwork<D> build_network(const state::System<D>& system, const NetworkOptions& options = {});

// Renumbers the DOFs after grains left the network (in_network changed).
template <int D>
void number_dofs(const state::System<D>& system, ContactNetwork<D>& network, const NetworkOptions& options);

// The grain that a DOF vector u moves the most, and by how much: the largest component of its
// translation, or of its rotation times its radius (the displacement of its rim). Along a loading
// path no grain moves much more than the walls that load it (at most 2.13 times the axial wall, all
// along the 4900-disk path to q/P = 0.55); a grain whose rotation K no longer resists (a local mechanism)
// moves by orders of magnitude more (7.7e15 times, measured).
struct GrainMove {
  double size = 0.0;
  std::size_t grain = 0;
};
template <int D>
GrainMove largest_grain_move(const DofLayout<D>& dofs, const std::vector<double>& radius, const Eigen::VectorXd& u);

// Writes forces and statuses back into the system's contact history (tangential force as a vector,
// normal force, sliding flag); open contacts get zero force.
void write_back(state::System<2>& system, const ContactNetwork<2>& network);

}  // namespace staircase::sem
