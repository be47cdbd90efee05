#pragma once
// The stiffness matrix of the contact network, K = -d f_int / dU, so that dF_ext = K dU (theory 10.2),
// assembled from each contact's status, and the generalized forces that go with it.
//
// Per contact, with du = sum_k c_k U_k (ContactTerms), the frame Q = (n, t) and the incremental
// law dF = -D Q du in that frame:
//   spring part     c_k^T Q^T D Q c_l, with D = diag(K_N, K_T) (sticking),
//                   [[K_N, 0], [s mu K_N, 0]] (sliding, non-associated: dF_T = s mu dF_N),
//                   k_a (1, s mu)(1, s mu)^T, k_a = K_N K_T / (K_T + mu^2 K_N) (sliding, associated);
//                   in 3D s is the direction of F_T in the tangent plane, and the tangential
//                   direction normal to it keeps K_T (the force turns on the cone);
//   geometric part  (2D grain pairs) -(F_N/d) G_phi G_phi^T + (F_T/d) G_N G_phi^T + (F_T/2) E G_N^T:
//                   the turn of the normal with the branch vector, and (last term) the change of the
//                   levers R - h/2 with the overlap, E = 1 on both rotations (see docs/theory.md);
//                   (3D grain pairs) -c_k . dF/dU_l - F . dc_k/dU_l with the turn of the normal
//                   (F_N dn), the transport of F_T as the dynamics does it (projected on the new
//                   tangent plane, turned about n by the mean spin of the pair), the levers and, on a
//                   periodic cell, the branch vector in the coefficients of the strain DOFs; a sticking
//                   contact in network.normal_unloading adds the Mindlin rescaling F_T dK_T / K_T;
//   load part       the stress-controlled walls: the load sigma_k A_k on wall k changes with the
//                   positions of the other walls, d(sigma_k A_k)/dw_m = sigma_k A_k / H_mm; on a
//                   periodic cell with strain DOFs, the load sigma_k V on the normal strain e_k
//                   changes with every normal strain, d(sigma_k V)/de_m = sigma_k V.
// Strain DOFs are increments of strain of the current cell (extension positive): their generalized
// forces are sum F_a l_b over the contacts, with the current branch vectors (V times the contact
// stress), and these coefficients change with the branch vectors, as the geometric part has it.
// Open contacts contribute nothing. Each part can be switched off for study.
#include <Eigen/Core>
#include <Eigen/SparseCore>

#include "staircase/sem/contact_network.hpp"

namespace staircase::sem {

enum class SlidingRule { non_associated, associated };

struct StiffnessParts {
  bool spring = true;
  bool geometric = true;
  bool load = true;
  SlidingRule sliding_rule = SlidingRule::non_associated;
};

// Stiffnesses of one contact in its current state.
struct ContactStiffness {
  double normal;      // K_N
  double tangential;  // K_T
  double tangential_slope = 0.0;  // dK_T/dh
};

template <int D>
ContactStiffness contact_stiffness(const state::System<D>& system, const ContactNetwork<D>& network, std::size_t c,
                                   double overlap);

// The normal force of contact c in its current geometry, F_el(h - h_p).
template <int D>
double normal_force(const state::System<D>& system, const ContactNetwork<D>& network, std::size_t c,
                    const ContactGeometry<D>& g);

// One contact's part of K (spring and geometric terms) on the DOFs it touches, for the given status
// (and slide sign): block(a, b) is the entry of K at (dof[a], dof[b]). An open status gives zeros.
// The path follower uses the difference of two blocks as the low-rank change of K at an event.
template <int D>
struct ContactBlock {
  static constexpr int kMax = ContactTerms<D>::kMax;
  std::array<int, kMax> dof{};
  Eigen::Matrix<double, kMax, kMax> block;
  int count = 0;
};

template <int D>
ContactBlock<D> contact_block(const state::System<D>& system, const ContactNetwork<D>& network, std::size_t c,
                              const StiffnessParts& parts, ContactStatus status, double slide_sign);

// The assembled matrix on network.dofs. The pattern depends only on the network's contacts (open
// ones included, as explicit zeros), so that a symbolic factorization stays valid along a path.
// wall_stress: the stress applied on each stress-controlled axis (load part).
template <int D>
Eigen::SparseMatrix<double> assemble_stiffness(const state::System<D>& system, const ContactNetwork<D>& network,
                                               const StiffnessParts& parts, const Vec<D>& wall_stress);

// The generalized force of the contacts on the DOFs plus the external load of the boundaries:
// -sigma_k A_k on the mobile wall of axis k, -sigma_k V on the normal strain e_k of a periodic cell
// (no load on its shears): zero in equilibrium.
template <int D>
Eigen::VectorXd out_of_balance(const state::System<D>& system, const ContactNetwork<D>& network,
                               const Vec<D>& wall_stress);

}  // namespace staircase::sem
