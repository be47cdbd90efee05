#pragma once
// The kinematic (upper-bound) limit analysis of a contact network: the dual of limit_analysis.hpp's
// static LP, formulated from the kinematics and solved on its own, so that the two optima check
// each other (docs/theory.md 12, "Kinematic LP").
//
// Unknowns: the velocities U of the network's DOFs (grains' translations and rotations, mobile walls
// outward positive, or the cell's strain rates); the fixed walls do not move. The relative velocity
// of a contact, j's contact point against i's (or the wall's against i's), is du = sum_k c_k U_k
// (contact_network.hpp). Associated flow rule: du lies in the dual of the Coulomb cone,
//   du . (n + mu e_m) >= 0  for every edge e_m of the cone (2D: e = +-t, du_n >= mu |du_t|),
// i.e. a sliding contact dilates at the friction angle and an open one separates. With rigid grains
// the contact forces then do no work (mu F_N |du_t| of friction is the work F_N du_n of the
// dilation), so the upper-bound theorem reads: the load cannot be carried if the loads supply power
// to an admissible mechanism. The loads are sigma_a on the mobile wall of area A_a (2D) or V sigma on
// the strain rates (3D, zero shear stresses); with the axial rate normalized (-A_1 U_1 = 1 in 2D,
// -V e_dd = 1 in 3D: unit power of the deviator q),
//   q_u = min over admissible mechanisms of  P sum_a A_a U_a  (2D: P times the volume rate;
//                                            3D: P V tr(e), the power absorbed by the confinement)
// per unit power of q: the deviator must pay for the dilation against P. By LP duality q_u is the
// static optimum (up to the solvers' tolerances); the optimal U is a collapse mechanism.
//
// 3D: the flow rule is written on the same pyramid as the static LP (pyramid_faces, circumscribed),
// so that the duality is exact for the pyramid, not for the cone.
#include <string>

#include <Eigen/Dense>

#include "staircase/limit/limit_analysis.hpp"

namespace staircase::limit {

template <int D>
struct KinematicLimitResult {
  LimitStatus status = LimitStatus::failed;  // unbounded: no admissible mechanism; infeasible: one that
                                             // takes power from the loads without limit
  std::string reason;
  double q_u = 0.0;                 // the least upper bound [stress] (when optimal)
  Eigen::VectorXd velocity;         // U of every DOF of the network's layout, per unit axial rate:
                                    // 2D, the axial wall moves at -1 (translations [-], rotations
                                    // [1/length]); 3D, e_dd = -1 (translations [length], rotations [-])
  std::size_t moving_contacts = 0;  // contacts with du != 0 in the mechanism (sliding or opening)
  double flow_violation = 0.0;      // largest du . (n + mu e_m) < 0 recomputed from the optimum, in
                                    // units of the axial wall's velocity (2D) or a e_dd (3D)
  int rows = 0, columns = 0;        // size of the LP
  double seconds = 0.0;             // wall time: assembly, solve, recovery
  double solve_seconds = 0.0;       // wall time of the Clp solve alone
  double cpu_seconds = 0.0;         // processor time of the whole analysis
  double solve_cpu_seconds = 0.0;   // processor time of the solve
};

// On a given network (its DOF layout is completed with the load DOFs if it lacks them); pass the
// static result's network to compare the two optima on the same contacts.
template <int D>
KinematicLimitResult<D> kinematic_limit_analysis(const state::System<D>& system, sem::ContactNetwork<D> network,
                                                 const LimitDef& def);

// On the network of the current state (as limit_analysis builds it).
template <int D>
KinematicLimitResult<D> kinematic_limit_analysis(const state::System<D>& system, const LimitDef& def);

// |q_static - q_kinematic| / |q_static|: the duality gap of two optimal results (NaN otherwise).
template <int D>
double duality_gap(const LimitResult<D>& statics, const KinematicLimitResult<D>& kinematics);

}  // namespace staircase::limit
