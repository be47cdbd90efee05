#pragma once
// Limit analysis of a contact network (theory 12): the largest deviator q_u for which contact forces
// exist on the current network that balance the load (statically admissible) and satisfy F_N >= 0,
// |F_T| <= mu F_N (plastically admissible). The geometry is frozen (rigid grains, small
// displacements), so this is a linear program, solved by COIN-OR Clp.
//
// Equilibrium: the transpose of the kinematic map du = sum_k c_k U_k of contact_network.hpp. For
// every degree of freedom k, sum_contacts c_k . F = f_ext,k, with f_ext = 0 on the grains (force and
// moment) and, on the load DOFs, the work-conjugate of the applied stress:
//   2D walls:      the mobile wall of axis a carries sigma_a A_a (every walled axis is loaded, as in
//                  path_following.cpp: lateral sigma_0 = P, axial sigma_1 = P + q);
//   3D periodic:   the strain DOF e_ab carries V sigma_ab, with sigma = diag(P, ..., P, P + q) and
//                  zero shear stresses (the whole stress tensor is prescribed: a triaxial load with
//                  fixed principal axes; the last axis is the axial one), or, for a cell that keeps
//                  its right angles as the triaxial tests' does (orthogonal_cell), the normal
//                  strains only: the shear stresses are then whatever the forces give.
// Fixed walls react freely; rattlers are not in the network. In 3D one grain's translation is
// pinned (its force balance follows from the others').
//
// Friction cone: each contact force is a non-negative combination of generators on the cone's
// boundary, F = sum_m lambda_m (n + mu e_m), lambda_m >= 0, so that the LP has only equality rows
// and bounds. In 2D the two generators e = +-t give the cone exactly; in 3D m = pyramid_faces
// generators e_m = cos(2 pi m / M) t1 + sin(2 pi m / M) t2 span the inscribed pyramid, a subset of the
// cone: q_u of the pyramid is a lower bound of q_u of the cone, rising to it as M grows (monotonically
// when M doubles: the pyramids are nested). The circumscribed pyramid (generators mu / cos(pi / M)
// away from n) contains the cone and gives an upper bound, which brackets the cone's q_u.
#include <string>
#include <vector>

#include "staircase/sem/contact_network.hpp"

namespace staircase::limit {

struct LimitDef {
  double pressure = 0.0;       // P: the lateral stress, and the unit of q
  int pyramid_faces = 8;       // 3D: faces of the pyramid inscribed in the Coulomb cone (>= 3)
  bool circumscribed = false;  // 3D: the pyramid circumscribed about the cone instead (an upper bound of q_u)
  // Periodic: the cell keeps its right angles, as in the triaxial tests (triaxial_src, sem): no shear
  // strain DOFs, so the shear stresses react freely; false: they are prescribed zero.
  bool orthogonal_cell = false;
  double limit_tolerance = 1e-9;  // a contact is at the Coulomb limit when |F_T| >= (1 - tol) F_T,max
};

enum class LimitStatus { optimal, unbounded, infeasible, failed };

template <int D>
struct LimitResult {
  LimitStatus status = LimitStatus::failed;
  std::string reason;           // a sentence for the summary
  double q_u = 0.0;             // the limit deviator [stress] (when optimal)
  sem::ContactNetwork<D> network;    // the network the forces belong to
  std::vector<Vec<D>> force;          // the force of every network contact on j (or on the wall) [force]
  std::vector<double> normal_force;   // F_N = F . n [force]
  std::vector<double> tangential_force;  // 2D: F_T along t = (-n_y, n_x), signed; 3D: |F_T| [force]
  std::vector<bool> at_limit;   // |F_T| on the cone (2D) or on a face of the pyramid (3D), F_N > 0
  std::size_t limit_contacts = 0;    // how many are at the limit (frictional ones only)
  std::size_t unloaded_contacts = 0; // contacts with F_N = 0 at the optimum
  double residual = 0.0;        // largest out-of-balance of the optimum's forces, in units of P a^(d-1)
                                // (forces), P a^d (moments), P A_a or P V (load DOFs)
  int rows = 0, columns = 0;    // size of the LP
  double seconds = 0.0;         // wall time: network, assembly, solve, recovery
  double solve_seconds = 0.0;   // wall time of the Clp solve alone
  double cpu_seconds = 0.0;     // processor time of the whole analysis (unaffected by other jobs)
  double solve_cpu_seconds = 0.0;  // processor time of the solve
};

// Completes a network's DOF layout with the DOFs that carry the load: every walled axis's mobile
// wall in 2D (stress-controlled for the analysis whatever its driver), the strain DOFs of a periodic
// cell (one grain's translation pinned). Throws for a cell that mixes walls and periodic axes.
// With orthogonal_cell the strain DOFs are the normal ones only (a layout with shears is numbered
// again without them).
template <int D>
void complete_load_dofs(const state::System<D>& system, sem::ContactNetwork<D>& network, bool orthogonal_cell = false);

// The network of the current state that the analysis uses: sem::build_network (force-carrying
// contacts, rattlers removed) with the load DOFs.
template <int D>
sem::ContactNetwork<D> limit_network(const state::System<D>& system);

// On a given network (its DOF layout is completed with the load DOFs if it lacks them).
template <int D>
LimitResult<D> limit_analysis(const state::System<D>& system, sem::ContactNetwork<D> network, const LimitDef& def);

// On the network of the current state (sem::build_network: force-carrying contacts, rattlers removed).
template <int D>
LimitResult<D> limit_analysis(const state::System<D>& system, const LimitDef& def);

}  // namespace staircase::limit
