// The complementarity form of the status problem against the assembled stiffness: eliminating the
// slip rate of a contact on its cone from K_stick must give the sliding block of the stiffness
// matrix, K_slide = K_stick + g y^T / d (rate_complementarity.hpp), for both sliding rules and both
// sides of the cone.
#include <gtest/gtest.h>

#include <cmath>

#include <Eigen/Dense>

#include "staircase/dynamics/integrator.hpp"
#include "staircase/sem/rate_complementarity.hpp"
#include "staircase/sem/stiffness_matrix.hpp"

namespace staircase {
namespace {

constexpr double kNormal = 1.0e3, kTangential = 0.6e3, kFriction = 0.4;
constexpr double kRi = 0.5, kRj = 0.35;

struct Pair {
  state::System<2> system;
  sem::ContactNetwork<2> network;
};

// Two grains in a large walled cell, touching along alpha, with F_T = sign mu F_N (on the cone).
Pair pair_on_cone(double sign) {
  state::System<2> s;
  s.cell.h = Mat<2>::Identity() * 10.0;
  s.cell.h_start = s.cell.h;
  s.cell.boundary.fill(geometry::AxisBoundary::walls);
  const double alpha = 0.7, overlap = 0.02;
  const Vec<2> xi(5.0, 5.0), n(std::cos(alpha), std::sin(alpha));
  s.particles.add(xi, kRi, 1.0);
  s.particles.add(xi + (kRi + kRj - overlap) * n, kRj, 1.0);
  s.contact.elastic = contact::LinearSpring{kNormal, kTangential};
  s.contact.friction_coefficient = kFriction;
  s.neighbors.skin = 0.1;
  s.time_step = 1e-3;
  dynamics::prepare(s);
  s.pairs.history.set_tangential(0, sign * kFriction * kNormal * overlap * Vec<2>(-n[1], n[0]));
  sem::NetworkOptions options;
  options.remove_rattlers = false;
  Pair p{s, sem::build_network(s, options)};
  return p;
}

Eigen::MatrixXd stiffness(const Pair& p, sem::ContactStatus status, double sign, sem::SlidingRule rule) {
  sem::StiffnessParts parts;
  parts.sliding_rule = rule;
  const auto b = sem::contact_block(p.system, p.network, 0, parts, status, sign);
  Eigen::MatrixXd k = Eigen::MatrixXd::Zero(p.network.dofs.size, p.network.dofs.size);
  for (int r = 0; r < b.count; ++r)
    for (int c = 0; c < b.count; ++c) k(b.dof[r], b.dof[c]) += b.block(r, c);
  return k;
}

struct Case {
  double sign;
  sem::SlidingRule rule;
};

class RateLcpBlocks : public ::testing::TestWithParam<Case> {};

TEST_P(RateLcpBlocks, EliminatingTheSlipGivesTheSlidingBlock) {
  const Case c = GetParam();
  Pair p = pair_on_cone(c.sign);
  ASSERT_EQ(p.network.size(), 1u);
  const int n = p.network.dofs.size;
  const auto geometry = std::vector<sem::ContactGeometry<2>>{sem::contact_geometry(p.system, p.network, 0)};
  const bool associated = c.rule == sem::SlidingRule::associated;
  const std::vector<sem::RateVariable> variables = {sem::cone_face(0, c.sign, kFriction, kNormal, kTangential, associated)};
  // With the identity as "solve", the column is g itself, and q for a unit base vector e_k is y_k.
  const auto identity = [](const Eigen::VectorXd& r) { return r; };
  Eigen::VectorXd g, y(n);
  for (int k = 0; k < n; ++k) {
    const auto lcp = sem::assemble_rate_lcp(p.network, geometry, variables, Eigen::VectorXd::Unit(n, k), identity);
    y[k] = lcp.q[0];
    g = lcp.columns[0];
  }
  const double d = kTangential + (associated ? kFriction * kFriction * kNormal : 0.0);
  const Eigen::MatrixXd from_lcp = stiffness(p, sem::ContactStatus::sticking, c.sign, c.rule) + g * y.transpose() / d;
  const Eigen::MatrixXd sliding = stiffness(p, sem::ContactStatus::sliding, c.sign, c.rule);
  EXPECT_LT((from_lcp - sliding).cwiseAbs().maxCoeff(), 1e-12 * kNormal) << "from the LCP:\n" << from_lcp << "\nassembled:\n"
                                                                            << sliding;
  // A wrong sign of the slip (sliding towards the inside of the cone) would not match.
  const Eigen::MatrixXd wrong = stiffness(p, sem::ContactStatus::sticking, c.sign, c.rule) - g * y.transpose() / d;
  EXPECT_GT((wrong - sliding).cwiseAbs().maxCoeff(), 1e-2 * kNormal);
}

INSTANTIATE_TEST_SUITE_P(BothRulesAndSides, RateLcpBlocks,
                         ::testing::Values(Case{1.0, sem::SlidingRule::non_associated}, Case{-1.0, sem::SlidingRule::non_associated},
                                           Case{1.0, sem::SlidingRule::associated}, Case{-1.0, sem::SlidingRule::associated}));

}  // namespace
}  // namespace staircase
