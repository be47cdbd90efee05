// The stiffness matrix of theory 10.2 against central finite differences of the internal forces of a
// two-grain system (unequal radii, non-zero F_N and F_T), for each status; the force function here
// is written independently of the assembly, from the contact law and the geometry alone.
#include <gtest/gtest.h>

#include <cmath>

#include "staircase/dynamics/forces.hpp"
#include "staircase/dynamics/integrator.hpp"
#include "staircase/sem/stiffness_matrix.hpp"

namespace staircase {
namespace {

constexpr double kNormal = 1.0e3, kTangential = 0.6e3, kFriction = 0.4;
constexpr double kRi = 0.5, kRj = 0.35;

struct Pair {
  state::System<2> system;
  sem::ContactNetwork<2> network;
};

// Grain i at the centre of a large walled cell, grain j touching it along the direction alpha with
// overlap h, and a tangential force ratio F_T / (mu F_N).
Pair make_pair(double tangential_ratio, sem::ContactStatus status) {
  state::System<2> s;
  s.cell.h = Mat<2>::Identity() * 10.0;
  s.cell.h_start = s.cell.h;
  s.cell.boundary.fill(geometry::AxisBoundary::walls);
  const double alpha = 0.7, overlap = 0.02;
  const Vec<2> xi(5.0, 5.0);
  const Vec<2> n(std::cos(alpha), std::sin(alpha));
  s.particles.add(xi, kRi, 1.0);
  s.particles.add(xi + (kRi + kRj - overlap) * n, kRj, 1.0);
  s.contact.elastic = contact::LinearSpring{kNormal, kTangential};
  s.contact.friction_coefficient = kFriction;
  s.neighbors.skin = 0.1;
  s.time_step = 1e-3;
  dynamics::prepare(s);
  const Vec<2> t(-n[1], n[0]);
  const double f_n = kNormal * overlap;
  s.pairs.history.set_tangential(0, tangential_ratio * kFriction * f_n * t);
  sem::NetworkOptions options;
  options.remove_rattlers = false;
  Pair p{s, sem::build_network(s, options)};
  p.network.status[0] = status;
  return p;
}

// The generalized forces of the contact on (x_i, y_i, theta_i, x_j, y_j, theta_j) after the
// displacement u from the reference state: F_N n + F_T t on j at levers R - h/2, minus that on i.
Eigen::VectorXd contact_forces(const Pair& p, const Eigen::VectorXd& u, sem::SlidingRule rule) {
  const auto& s = p.system;
  const Vec<2> xi0 = s.particles.position(0), xj0 = s.particles.position(1);
  const Vec<2> l0 = xj0 - xi0;
  const Vec<2> n0 = l0.normalized(), t0(-n0[1], n0[0]);
  const double h0 = kRi + kRj - l0.norm();
  const double f_n0 = kNormal * h0;
  const double f_t0 = p.network.tangential_force[0];
  const double sign = f_t0 >= 0.0 ? 1.0 : -1.0;
  // The linearized relative displacement of the contact points (what an increment of the springs sees).
  const Vec<2> dl(u[3] - u[0], u[4] - u[1]);
  const double du_n = dl.dot(n0);
  const double du_t = dl.dot(t0) - (kRi - 0.5 * h0) * u[2] - (kRj - 0.5 * h0) * u[5];

  const Vec<2> l = l0 + dl;
  const Vec<2> n = l.normalized(), t(-n[1], n[0]);
  const double h = kRi + kRj - l.norm();
  double f_n = kNormal * h, f_t = 0.0;
  switch (p.network.status[0]) {
    case sem::ContactStatus::sticking:
      f_t = f_t0 - kTangential * du_t;
      break;
    case sem::ContactStatus::sliding:
      if (rule == sem::SlidingRule::associated) {
        const double ka = kNormal * kTangential / (kTangential + kFriction * kFriction * kNormal);
        f_n = f_n0 - ka * (du_n + sign * kFriction * du_t);
      }
      f_t = sign * kFriction * f_n;
      break;
    case sem::ContactStatus::open:
      f_n = 0.0;
      break;
  }
  const Vec<2> force = f_n * n + f_t * t;
  Eigen::VectorXd f(6);
  f << -force[0], -force[1], -(kRi - 0.5 * h) * f_t, force[0], force[1], -(kRj - 0.5 * h) * f_t;
  return f;
}

Eigen::MatrixXd finite_difference_stiffness(const Pair& p, sem::SlidingRule rule) {
  const double step = 1e-6;
  Eigen::MatrixXd k(6, 6);
  for (int col = 0; col < 6; ++col) {
    Eigen::VectorXd u = Eigen::VectorXd::Zero(6);
    u[col] = step;
    const Eigen::VectorXd plus = contact_forces(p, u, rule);
    u[col] = -step;
    const Eigen::VectorXd minus = contact_forces(p, u, rule);
    k.col(col) = -(plus - minus) / (2.0 * step);
  }
  return k;
}

Eigen::MatrixXd assembled(const Pair& p, const sem::StiffnessParts& parts) {
  return Eigen::MatrixXd(sem::assemble_stiffness(p.system, p.network, parts, Vec<2>(Vec<2>::Zero())));
}

struct Case {
  const char* name;
  double tangential_ratio;
  sem::ContactStatus status;
  sem::SlidingRule rule;
};

class StiffnessByStatus : public ::testing::TestWithParam<Case> {};

// The geometric terms are of order F_N / d = 24 here, the springs 1e3: an error in either would
// exceed the tolerance 1e-5 K_N by far (the test also checks that dropping them is detected).
TEST_P(StiffnessByStatus, MatchesFiniteDifferencesOfTheInternalForces) {
  const Case& c = GetParam();
  const Pair p = make_pair(c.tangential_ratio, c.status);
  ASSERT_EQ(p.network.size(), 1u);
  ASSERT_EQ(p.network.dofs.size, 6);
  sem::StiffnessParts parts;
  parts.sliding_rule = c.rule;
  const Eigen::MatrixXd fd = finite_difference_stiffness(p, c.rule);
  const Eigen::MatrixXd k = assembled(p, parts);
  EXPECT_LT((k - fd).cwiseAbs().maxCoeff(), 1e-5 * kNormal) << "K =\n" << k << "\nFD =\n" << fd;
  if (c.status != sem::ContactStatus::open) {
    parts.geometric = false;
    EXPECT_GT((assembled(p, parts) - fd).cwiseAbs().maxCoeff(), 1.0) << "the geometric terms are not tested";
  }
}

INSTANTIATE_TEST_SUITE_P(
    Statuses, StiffnessByStatus,
    ::testing::Values(Case{"sticking", 0.6, sem::ContactStatus::sticking, sem::SlidingRule::non_associated},
                      Case{"sticking_negative_tangential", -0.3, sem::ContactStatus::sticking,
                           sem::SlidingRule::non_associated},
                      Case{"sliding_non_associated", 1.0, sem::ContactStatus::sliding, sem::SlidingRule::non_associated},
                      Case{"sliding_non_associated_negative", -1.0, sem::ContactStatus::sliding,
                           sem::SlidingRule::non_associated},
                      Case{"sliding_associated", 1.0, sem::ContactStatus::sliding, sem::SlidingRule::associated},
                      Case{"open", 0.0, sem::ContactStatus::open, sem::SlidingRule::non_associated}),
    [](const ::testing::TestParamInfo<Case>& param_info) { return std::string(param_info.param.name); });

// Without geometric terms the associated rule gives a symmetric matrix, the non-associated one not.
TEST(Stiffness, AssociatedSlidingWithoutGeometricTermsIsSymmetric) {
  const Pair p = make_pair(1.0, sem::ContactStatus::sliding);
  sem::StiffnessParts parts;
  parts.geometric = false;
  parts.sliding_rule = sem::SlidingRule::associated;
  const Eigen::MatrixXd associated = assembled(p, parts);
  EXPECT_LT((associated - associated.transpose()).cwiseAbs().maxCoeff(), 1e-12 * kNormal);
  parts.sliding_rule = sem::SlidingRule::non_associated;
  const Eigen::MatrixXd coulomb = assembled(p, parts);
  EXPECT_GT((coulomb - coulomb.transpose()).cwiseAbs().maxCoeff(), 0.1 * kFriction * kNormal);
}

// The generalized force of the network balances the contact forces: zero net force on the pair,
// and the torques are those of F_T at the levers R - h/2.
TEST(Stiffness, OutOfBalanceIsTheContactForceOnEachGrain) {
  const Pair p = make_pair(0.5, sem::ContactStatus::sticking);
  const Eigen::VectorXd r = sem::out_of_balance(p.system, p.network, Vec<2>(Vec<2>::Zero()));
  const Eigen::VectorXd expected = contact_forces(p, Eigen::VectorXd::Zero(6), sem::SlidingRule::non_associated);
  EXPECT_LT((r - expected).cwiseAbs().maxCoeff(), 1e-12 * kNormal);
  EXPECT_NEAR(r[0] + r[3], 0.0, 1e-12);
  EXPECT_NEAR(r[1] + r[4], 0.0, 1e-12);
}

}  // namespace
}  // namespace staircase
