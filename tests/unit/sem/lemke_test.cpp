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

// A P-matrix problem of n variables with a known solution whose support is the first half: the
// warm start from a guess that differs from it on a few variables finds it in a few pivots.
struct PlantedProblem {
  Eigen::MatrixXd m;
  Eigen::VectorXd q, z;
};

PlantedProblem planted_problem(int n, std::uint64_t seed) {
  std::mt19937_64 random(seed);
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> positive(0.1, 1.0);
  Eigen::MatrixXd a(n, n), skew(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      a(i, j) = normal(random) / std::sqrt(n);
      skew(i, j) = 0.3 * normal(random) / std::sqrt(n);
    }
  PlantedProblem p;
  p.m = a * a.transpose() + Eigen::MatrixXd::Identity(n, n) + (skew - skew.transpose());
  p.z = Eigen::VectorXd::Zero(n);
  Eigen::VectorXd w = Eigen::VectorXd::Zero(n);
  for (int i = 0; i < n; ++i) (i < n / 2 ? p.z : w)[i] = positive(random);
  p.q = w - p.m * p.z;  // w = q + M z with w . z = 0
  return p;
}

TEST(Lemke, WarmStartFromTheExactSupportNeedsNoPivot) {
  const PlantedProblem p = planted_problem(80, 3);
  LcpOptions options;
  options.start.assign(80, 0);
  for (int i = 0; i < 40; ++i) options.start[i] = 1;
  const LcpResult r = solve_lcp_lemke(p.m, p.q, options);
  expect_complementary(p.m, p.q, r);
  EXPECT_TRUE(r.warm_started);
  EXPECT_EQ(r.pivots, 0);
  EXPECT_LT((r.z - p.z).cwiseAbs().maxCoeff(), 1e-10);
}

TEST(Lemke, WarmStartFromANearGuessFindsTheColdSolutionInFewPivots) {
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    const int n = 120;
    const PlantedProblem p = planted_problem(n, seed);
    const LcpResult cold = solve_lcp_lemke(p.m, p.q);
    LcpOptions options;
    options.start.assign(n, 0);
    for (int i = 0; i < n / 2; ++i) options.start[i] = 1;
    // Three of the support missed, three variables outside it guessed.
    for (int k = 0; k < 3; ++k) {
      options.start[static_cast<std::size_t>(5 * k + static_cast<int>(seed))] = 0;
      options.start[static_cast<std::size_t>(n / 2 + 7 * k + static_cast<int>(seed))] = 1;
    }
    const LcpResult warm = solve_lcp_lemke(p.m, p.q, options);
    expect_complementary(p.m, p.q, warm);
    EXPECT_TRUE(warm.warm_started) << "seed " << seed;
    EXPECT_GT(warm.pivots, 0) << "seed " << seed;
    EXPECT_LE(warm.pivots, 20) << "seed " << seed;
    EXPECT_GT(cold.pivots, n / 2);
    // A P-matrix: one solution, the cold path's and the planted one.
    EXPECT_LT((warm.z - cold.z).cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_LT((warm.z - p.z).cwiseAbs().maxCoeff(), 1e-9);
  }
}

TEST(Lemke, WarmStartGivesUpForTheColdRayWhereNoSolutionExists) {
  // The problem of EndsOnARayWhenACopositivePlusProblemHasNoSolution, from every guess: the result
  // is the cold path's ray, the evidence that a warm path (not copositive-plus covered) cannot give.
  Eigen::MatrixXd m(2, 2);
  m << 0.0, 1.0, -1.0, 0.0;
  const Eigen::Vector2d q(-1.0, -1.0);
  for (const std::vector<std::uint8_t>& guess : {std::vector<std::uint8_t>{1, 0}, {0, 1}, {1, 1}}) {
    LcpOptions options;
    options.start = guess;
    const LcpResult r = solve_lcp_lemke(m, q, options);
    EXPECT_EQ(r.status, LcpStatus::ray);
    EXPECT_FALSE(r.warm_started);
    EXPECT_GE(r.ray.minCoeff(), 0.0);
    EXPECT_GT(r.ray.maxCoeff(), 0.0);
  }
}

TEST(Lemke, WarmStartFromASingularBasisFallsBackToTheColdPath) {
  // M_SS singular for S = {0, 1}: the warm basis does not exist; the cold path solves it.
  Eigen::MatrixXd m(3, 3);
  m << 1.0, 1.0, 0.0, 1.0, 1.0, 0.0, 0.0, 0.0, 2.0;
  const Eigen::Vector3d q(-1.0, 1.0, -1.0);
  LcpOptions options;
  options.start = {1, 1, 0};
  const LcpResult r = solve_lcp_lemke(m, q, options);
  expect_complementary(m, q, r);
  EXPECT_FALSE(r.warm_started);
}

}  // namespace
}  // namespace staircase::sem
