#include "staircase/sem/lemke.hpp"

#include <omp.h>

#include <random>
#include <vector>

#include <Eigen/Dense>
#include <gtest/gtest.h>

namespace staircase::sem {
namespace {

// Every complementary basis (z_i = 0 or w_i = 0 for each i) solved directly: the LCP's solutions,
// independently of any pivoting.
std::vector<Eigen::VectorXd> all_solutions(const Eigen::MatrixXd& m, const Eigen::VectorXd& q) {
  const int n = static_cast<int>(q.size());
  std::vector<Eigen::VectorXd> solutions;
  for (int mask = 0; mask < (1 << n); ++mask) {
    std::vector<int> active;  // z_i > 0 allowed, w_i = 0
    for (int i = 0; i < n; ++i)
      if (mask & (1 << i)) active.push_back(i);
    Eigen::VectorXd z = Eigen::VectorXd::Zero(n);
    if (!active.empty()) {
      Eigen::MatrixXd a(active.size(), active.size());
      Eigen::VectorXd b(active.size());
      for (std::size_t r = 0; r < active.size(); ++r) {
        b[r] = -q[active[r]];
        for (std::size_t c = 0; c < active.size(); ++c) a(r, c) = m(active[r], active[c]);
      }
      const Eigen::FullPivLU<Eigen::MatrixXd> lu(a);
      if (!lu.isInvertible()) continue;
      const Eigen::VectorXd x = lu.solve(b);
      for (std::size_t r = 0; r < active.size(); ++r) z[active[r]] = x[r];
    }
    const Eigen::VectorXd w = q + m * z;
    if (z.minCoeff() >= -1e-12 && w.minCoeff() >= -1e-12) solutions.push_back(z);
  }
  return solutions;
}

void expect_complementary(const Eigen::MatrixXd& m, const Eigen::VectorXd& q, const LcpResult& r) {
  ASSERT_EQ(r.status, LcpStatus::solved);
  const Eigen::VectorXd w = q + m * r.z;
  const double scale = q.cwiseAbs().maxCoeff();
  EXPECT_GE(r.z.minCoeff(), 0.0);
  EXPECT_GE(w.minCoeff(), -1e-12 * scale);
  EXPECT_LT(std::abs(w.dot(r.z)), 1e-10 * scale * (1.0 + r.z.cwiseAbs().maxCoeff()));
}

TEST(Lemke, FindsTheUniqueSolutionOfPMatrixProblems) {
  std::mt19937_64 random(7);
  std::normal_distribution<double> normal;
  for (int trial = 0; trial < 40; ++trial) {
    const int n = 2 + trial % 7;
    // Non-symmetric, with a positive definite symmetric part: a P-matrix, one solution.
    Eigen::MatrixXd a(n, n), skew(n, n);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) {
        a(i, j) = normal(random);
        skew(i, j) = normal(random);
      }
    const Eigen::MatrixXd m = a * a.transpose() + 0.1 * Eigen::MatrixXd::Identity(n, n) + (skew - skew.transpose());
    Eigen::VectorXd q(n);
    for (int i = 0; i < n; ++i) q[i] = normal(random);
    const LcpResult r = solve_lcp_lemke(m, q);
    expect_complementary(m, q, r);
    const auto solutions = all_solutions(m, q);
    ASSERT_EQ(solutions.size(), 1u) << "trial " << trial;
    EXPECT_LT((r.z - solutions.front()).cwiseAbs().maxCoeff(), 1e-9 * (1.0 + solutions.front().cwiseAbs().maxCoeff()));
  }
}

TEST(Lemke, SolvesScaledProblemsWithStiffnessesOfDifferentOrders) {
  // Rows and columns of very different scales (spring stiffnesses against geometric terms).
  Eigen::MatrixXd m(3, 3);
  m << 2e5, -1e5, 0.0, -1.2e5, 3e5, 10.0, 0.0, 5.0, 1e-2;
  const Eigen::VectorXd q = Eigen::Vector3d(-1.0, 2.0, -3e-7);
  const LcpResult r = solve_lcp_lemke(m, q);
  expect_complementary(m, q, r);
  const auto solutions = all_solutions(m, q);
  ASSERT_EQ(solutions.size(), 1u);
  EXPECT_LT((r.z - solutions.front()).cwiseAbs().maxCoeff(), 1e-9 * solutions.front().cwiseAbs().maxCoeff());
}

TEST(Lemke, EndsOnARayWhenACopositivePlusProblemHasNoSolution) {
  // w1 = -1 + z2 >= 0 needs z2 >= 1; w2 = -1 - z1 >= 0 cannot hold. M is skew: positive semi-definite.
  Eigen::MatrixXd m(2, 2);
  m << 0.0, 1.0, -1.0, 0.0;
  const LcpResult r = solve_lcp_lemke(m, Eigen::Vector2d(-1.0, -1.0));
  EXPECT_EQ(r.status, LcpStatus::ray);
  EXPECT_TRUE(all_solutions(m, Eigen::Vector2d(-1.0, -1.0)).empty());
  EXPECT_GE(r.ray.minCoeff(), 0.0);
  EXPECT_GT(r.ray.maxCoeff(), 0.0);
}

TEST(Lemke, RayOfANonCopositiveProblemHasANegativeQuadraticForm) {
  // M = [[1, -3], [-3, 1]], q = (-1, -1): no solution (z = (a, 0) leaves w_2 = -1 - 3a < 0, both
  // positive needs a = b = -1/2). Lemke ends on a ray whose direction z >= 0 has z . M z < 0.
  Eigen::MatrixXd m(2, 2);
  m << 1.0, -3.0, -3.0, 1.0;
  const Eigen::VectorXd q = Eigen::Vector2d(-1.0, -1.0);
  const LcpResult r = solve_lcp_lemke(m, q);
  ASSERT_TRUE(all_solutions(m, q).empty());
  ASSERT_EQ(r.status, LcpStatus::ray);
  EXPECT_GE(r.ray.minCoeff(), 0.0);
  EXPECT_LT(r.ray.dot(m * r.ray), 0.0);
}

TEST(Lemke, TerminatesOnDegenerateProblems) {
  // Ties in every ratio test: equal rows of q, a rank-deficient M.
  const int n = 6;
  Eigen::MatrixXd m = Eigen::MatrixXd::Ones(n, n) + Eigen::MatrixXd::Identity(n, n);
  m(0, 1) = m(1, 0) = 2.0;  // rows 0 and 1 coincide
  const Eigen::VectorXd q = -Eigen::VectorXd::Ones(n);
  const LcpResult r = solve_lcp_lemke(m, q);
  expect_complementary(m, q, r);
}

TEST(Lemke, ReturnsZeroWhenQIsNonNegative) {
  const Eigen::MatrixXd m = -Eigen::MatrixXd::Identity(3, 3);
  const LcpResult r = solve_lcp_lemke(m, Eigen::Vector3d(1.0, 0.0, 2.0));
  EXPECT_EQ(r.status, LcpStatus::solved);
  EXPECT_EQ(r.pivots, 0);
  EXPECT_EQ(r.z.norm(), 0.0);
}

// Large enough for the pivots to be shared among threads: the same pivots and solution, to the bit,
// on one thread and on two, and a complementary solution.
TEST(Lemke, ThreadsChangeNoBitOfTheSolution) {
  const int n = 600;
  std::mt19937_64 random(11);
  std::normal_distribution<double> normal;
  Eigen::MatrixXd a(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) a(i, j) = normal(random) / n;
  const Eigen::MatrixXd m = a * a.transpose() + Eigen::MatrixXd::Identity(n, n);
  Eigen::VectorXd q(n);
  for (int i = 0; i < n; ++i) q[i] = normal(random);
  const int threads = omp_get_max_threads();
  omp_set_num_threads(1);
  const LcpResult one = solve_lcp_lemke(m, q);
  omp_set_num_threads(2);
  const LcpResult two = solve_lcp_lemke(m, q);
  omp_set_num_threads(threads);
  expect_complementary(m, q, one);
  EXPECT_GT(one.pivots, n / 4);
  EXPECT_EQ(one.pivots, two.pivots);
  EXPECT_TRUE(one.z == two.z);
}

}  // namespace
}  // namespace staircase::sem
