#pragma once
// The incremental status problem of the SEM path as a linear complementarity problem (docs/theory.md
// 10.3.3), 2D. For a load rate b, the contacts on their Coulomb cone (F_N > 0, |F_T| = mu F_N, slide
// sign s) are the candidates: each sticks or slides, decided by the response, which depends on them
// all. With a slip rate lambda_c >= 0 per candidate (du^p_T = -s lambda, and, associated rule, the
// dilation du^p_N = mu lambda):
//
//     dF_N = -K_N (du_N - a mu lambda),  dF_T = -K_T (du_T + s lambda),  a = 1 associated, 0 not,
//     K_stick dU = b + sum_c lambda_c g_c,   g_c = sum_k c_k . (a mu K_N n - s K_T t) on DOF k,
//     w_c = mu dF_N - s dF_T = -mu K_N du_N + s K_T du_T + (K_T + a mu^2 K_N) lambda_c >= 0,
//     lambda_c >= 0,  w_c lambda_c = 0,
//
// K_stick the tangent with every candidate sticking (geometric terms included: they are the same
// for both statuses). w_c >= 0 keeps a sticking candidate in its cone; w_c = 0 keeps a slider on it.
// Eliminating dU = u0 + sum_d lambda_d v_d (u0 = K_stick^-1 b, v_d = K_stick^-1 g_d) gives
// LCP(q, M): w = q + M lambda, with q_c = y_c . u0, M_cd = y_c . v_d + d_c delta_cd. Eliminating
// lambda_c of a slider from K_stick gives exactly the sliding block of stiffness_matrix.hpp
// (K_slide = K_stick + g_c y_c^T / d_c): the LCP's solutions are the consistent status sets.
#include <cstddef>
#include <functional>
#include <vector>

#include <Eigen/Core>

#include "staircase/sem/contact_network.hpp"

namespace staircase::sem {

struct SlidingCandidate {
  std::size_t contact = 0;
  double sign = 1.0;             // s: the side of the cone, sign(F_T)
  double friction = 0.0;         // mu
  double normal_stiffness = 0.0; // K_N
  double tangential_stiffness = 0.0;  // K_T
};

struct RateLcp {
  Eigen::MatrixXd m;
  Eigen::VectorXd q;
  Eigen::VectorXd base;                 // u0 = K_stick^-1 b
  std::vector<Eigen::VectorXd> columns; // v_c = K_stick^-1 g_c
};

// solve(r) returns K_stick^-1 r with the tangent of every candidate sticking.
RateLcp assemble_rate_lcp(const ContactNetwork<2>& net, const std::vector<ContactGeometry<2>>& geometry,
                          const std::vector<SlidingCandidate>& candidates, bool associated, const Eigen::VectorXd& base,
                          const std::function<Eigen::VectorXd(const Eigen::VectorXd&)>& solve);

// dU = u0 + sum_c lambda_c v_c.
Eigen::VectorXd rate_response(const RateLcp& lcp, const Eigen::VectorXd& lambda);

}  // namespace staircase::sem
