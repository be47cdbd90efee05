#pragma once
// The incremental status problem of the SEM path as a linear complementarity problem (docs/theory.md
// 10.3.3), 2D. For a load rate b, the contacts whose status the response decides are the
// unknowns: those on their Coulomb cone (F_N > 0, |F_T| = mu F_N, slide sign s), which stick or
// slide, and those at its apex (F_N = F_T = 0, touching), which stick, slide on either face or open.
// Each such choice is a plastic multiplier lambda >= 0 that changes the contact's force rates by
// (b_N, b_T) lambda, complementary to a rate w = a_N dF_N + a_T dF_T >= 0 of the force staying in
// its domain:
//
//     cone face s:         w = mu dF_N - s dF_T,  (b_N, b_T) = (a mu K_N, -s K_T)   [slip du^p_T = -s lambda,
//                                                                                      associated dilation mu lambda]
//     apex, opening (non-associated only):  w = dF_N,  (b_N, b_T) = (K_N, 0)          [separation lambda]
//
// (a = 1 for the associated rule, 0 otherwise; an apex contact has both faces, and under the
// associated rule it opens when both slide.) With K_stick the tangent of every such contact
// sticking (its geometric terms are those of every status),
//
//     K_stick dU = b + sum_v lambda_v g_v,   g_v = sum_k c_k . (b_N n + b_T t) on DOF k,
//     w_v = y_v . dU + sum_{u of the same contact} (a_N b_N + a_T b_T)_{v,u} lambda_u,
//     y_v . dU = a_N (-K_N du_N) + a_T (-K_T du_T),
//
// and eliminating dU = u0 + sum_v lambda_v K_stick^-1 g_v gives LCP(q, M): w = q + M lambda. For one
// slider, eliminating its lambda gives exactly the sliding block of stiffness_matrix.hpp
// (K_slide = K_stick + g y^T / d): the LCP's solutions are the consistent status sets.
#include <cstddef>
#include <functional>
#include <vector>

#include <Eigen/Core>

#include "staircase/sem/contact_network.hpp"

namespace staircase::sem {

enum class RateMode : std::uint8_t { slide_positive, slide_negative, open };

struct RateVariable {
  std::size_t contact = 0;
  RateMode mode = RateMode::slide_positive;
  double yield_normal = 0.0, yield_tangential = 0.0;  // a_N, a_T
  double flow_normal = 0.0, flow_tangential = 0.0;    // b_N, b_T
  double normal_stiffness = 0.0, tangential_stiffness = 0.0;
};

// The face s of the cone of a contact with friction mu and stiffnesses K_N, K_T.
RateVariable cone_face(std::size_t contact, double sign, double friction, double normal_stiffness,
                       double tangential_stiffness, bool associated);
// A contact at the apex: both faces and, non-associated, the opening.
std::vector<RateVariable> apex_variables(std::size_t contact, double friction, double normal_stiffness,
                                         double tangential_stiffness, bool associated);

struct RateLcp {
  Eigen::MatrixXd m;
  Eigen::VectorXd q;
  Eigen::VectorXd base;                 // u0 = K_stick^-1 b
  std::vector<Eigen::VectorXd> columns; // K_stick^-1 g_v
};

// solve(r) returns K_stick^-1 r with the tangent of every contact of the variables sticking.
RateLcp assemble_rate_lcp(const ContactNetwork<2>& net, const std::vector<ContactGeometry<2>>& geometry,
                          const std::vector<RateVariable>& variables, const Eigen::VectorXd& base,
                          const std::function<Eigen::VectorXd(const Eigen::VectorXd&)>& solve);

// dU = u0 + sum_v lambda_v K_stick^-1 g_v.
Eigen::VectorXd rate_response(const RateLcp& lcp, const Eigen::VectorXd& lambda);

}  // namespace staircase::sem
