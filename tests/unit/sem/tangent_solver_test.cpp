// TangentSolver and SparseRhsSolve against direct solutions: the solve of a right-hand side with a
// few nonzeros through SparseRhsSolve's halves is klu_solve's, the low-rank (Woodbury) updates give the solution of the updated
// matrix, and a refactorization reuses the pivots only where klu_factor would choose them again;
// UMFPACK's factors serve the same way.
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include <Eigen/SparseLU>

#include "staircase/sem/sparse_rhs_solve.hpp"
#include "staircase/sem/tangent_solver.hpp"

namespace staircase {
namespace {

// An unsymmetric matrix with the pattern of a 2D lattice (a stiffness-like 5-point stencil, the
// off-diagonal couplings unequal both ways), diagonally dominant by the factor dominance.
Eigen::SparseMatrix<double> lattice_matrix(int side, double dominance, double skew) {
  const int n = side * side;
  std::vector<Eigen::Triplet<double>> t;
  for (int y = 0; y < side; ++y)
    for (int x = 0; x < side; ++x) {
      const int i = y * side + x;
      t.emplace_back(i, i, 4.0 * dominance + 0.01 * (i % 7));
      const int neighbours[4][2] = {{x + 1, y}, {x - 1, y}, {x, y + 1}, {x, y - 1}};
      for (const auto& nb : neighbours) {
        if (nb[0] < 0 || nb[0] >= side || nb[1] < 0 || nb[1] >= side) continue;
        const int j = nb[1] * side + nb[0];
        t.emplace_back(i, j, -1.0 + (i < j ? skew : -skew));
      }
    }
  Eigen::SparseMatrix<double> k(n, n);
  k.setFromTriplets(t.begin(), t.end());
  k.makeCompressed();
  return k;
}

Eigen::VectorXd direct_solve(const Eigen::SparseMatrix<double>& k, const Eigen::VectorXd& b) {
  Eigen::SparseLU<Eigen::SparseMatrix<double>> lu(k);
  return lu.solve(b);
}

double relative_difference(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  return (a - b).norm() / b.norm();
}

// A KLU factorization of k with klu_solve at hand, freed at the end of the test.
struct KluFactors {
  explicit KluFactors(Eigen::SparseMatrix<double>& k) : n(static_cast<int>(k.rows())) {
    klu_defaults(&common);
    symbolic = klu_analyze(n, k.outerIndexPtr(), k.innerIndexPtr(), &common);
    numeric = klu_factor(k.outerIndexPtr(), k.innerIndexPtr(), k.valuePtr(), symbolic, &common);
  }
  ~KluFactors() {
    if (numeric) klu_free_numeric(&numeric, &common);
    if (symbolic) klu_free_symbolic(&symbolic, &common);
  }
  KluFactors(const KluFactors&) = delete;
  KluFactors& operator=(const KluFactors&) = delete;
  Eigen::VectorXd solve(const Eigen::VectorXd& b) {
    Eigen::VectorXd x = b;
    klu_solve(symbolic, numeric, n, 1, x.data(), &common);
    return x;
  }
  int n;
  klu_common common;
  klu_symbolic* symbolic = nullptr;
  klu_numeric* numeric = nullptr;
};

// K0^-1 b for a sparse b through the halves the implicit Woodbury form uses: the sparse forward
// half (its nonzeros spread), then the dense backward half.
Eigen::VectorXd sparse_rhs_solve(sem::SparseRhsSolve& sparse, const int* rows, const double* values, int count, int n) {
  std::vector<int> index;
  std::vector<double> value;
  sparse.forward_sparse(rows, values, count, index, value);
  Eigen::VectorXd f = Eigen::VectorXd::Zero(n), x(n);
  for (std::size_t q = 0; q < index.size(); ++q) f[index[q]] = value[q];
  sparse.backward_dense(f.data(), x.data());
  return x;
}

TEST(SparseRhsSolve, EqualsTheDenseRightHandSideSolveOfKlu) {
  auto k = lattice_matrix(30, 1.2, 0.3);
  const int n = static_cast<int>(k.rows());
  KluFactors klu(k);
  ASSERT_NE(klu.numeric, nullptr);
  sem::SparseRhsSolve sparse;
  ASSERT_TRUE(sparse.extract(klu.numeric, klu.symbolic, &klu.common));
  for (int first : {0, 17, 311, 899 - 3}) {
    const int rows[3] = {first, first + 1, (first + 450) % n};
    const double values[3] = {1.0, 2.0, 3.0};
    Eigen::VectorXd b = Eigen::VectorXd::Zero(n);
    for (int a = 0; a < 3; ++a) b[rows[a]] = values[a];
    const Eigen::VectorXd x = sparse_rhs_solve(sparse, rows, values, 3, n);
    EXPECT_LE(relative_difference(x, klu.solve(b)), 1e-15) << "rows from " << first;
    EXPECT_LE((k * x - b).norm() / b.norm(), 1e-12);
  }
}

// The lattice with three DOFs per node, coupled to every DOF of the node and of its neighbours, as
// the translations and rotation of a grain: its factors have supernodes of three columns and more.
Eigen::SparseMatrix<double> block_lattice_matrix(int side, double skew) {
  const auto nodes = lattice_matrix(side, 1.0, 0.0);
  std::vector<Eigen::Triplet<double>> t;
  for (int col = 0; col < nodes.outerSize(); ++col)
    for (Eigen::SparseMatrix<double>::InnerIterator it(nodes, col); it; ++it)
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) {
          const int i = 3 * static_cast<int>(it.row()) + a, j = 3 * col + b;
          const double coupling = i == j ? 30.0 + 0.1 * (i % 5) : -0.8 + 0.05 * ((i + 2 * j) % 7) + (i < j ? skew : -skew);
          t.emplace_back(i, j, coupling);
        }
  Eigen::SparseMatrix<double> k(3 * nodes.rows(), 3 * nodes.cols());
  k.setFromTriplets(t.begin(), t.end());
  k.makeCompressed();
  return k;
}

// Bit for bit (equal doubles; a zero's sign aside).
void expect_same_bits(const Eigen::VectorXd& x, const Eigen::VectorXd& reference) {
  ASSERT_EQ(x.size(), reference.size());
  int differing = 0;
  for (Eigen::Index i = 0; i < x.size(); ++i) differing += x[i] != reference[i];
  EXPECT_EQ(differing, 0);
}

// On factors with supernodes of three columns and more: the dense halves together are klu_solve to
// the bit, the sparse forward half is the dense one on a sparse right-hand side (its nonzeros,
// nothing else), and upper_transpose_sparse gives the g with v^T K0^-1 b = g . (L^-1 P R^-1 b).
TEST(SparseRhsSolve, SupernodalSolvesAreKlusToTheBit) {
  auto k = block_lattice_matrix(18, 0.1);
  const int n = static_cast<int>(k.rows());
  KluFactors klu(k);
  ASSERT_NE(klu.numeric, nullptr);
  sem::SparseRhsSolve sparse;
  ASSERT_TRUE(sparse.extract(klu.numeric, klu.symbolic, &klu.common));
  // The runs the solves take: at least three columns on average.
  EXPECT_LE(3 * sparse.lower().supernodes(), n);
  EXPECT_LE(3 * sparse.upper().supernodes(), n);
  const Eigen::VectorXd b = Eigen::VectorXd::LinSpaced(n, -2.0, 1.0);
  Eigen::VectorXd f(n), x(n);
  sparse.forward_dense(b.data(), f.data());
  Eigen::VectorXd f_copy = f;
  sparse.backward_dense(f_copy.data(), x.data());
  expect_same_bits(x, klu.solve(b));
  EXPECT_LE((k * x - b).norm() / b.norm(), 1e-12);
  for (int first : {0, 40, 500, n - 4}) {
    const int rows[4] = {first, first + 1, first + 2, (first + n / 2) % n};
    const double values[4] = {1.0, -0.7, 0.4, 2.0};
    Eigen::VectorXd dense = Eigen::VectorXd::Zero(n);
    for (int a = 0; a < 4; ++a) dense[rows[a]] = values[a];
    expect_same_bits(sparse_rhs_solve(sparse, rows, values, 4, n), klu.solve(dense));
    Eigen::VectorXd expected(n);
    sparse.forward_dense(dense.data(), expected.data());
    std::vector<int> index;
    std::vector<double> value;
    sparse.forward_sparse(rows, values, 4, index, value);
    Eigen::VectorXd got = Eigen::VectorXd::Zero(n);
    for (std::size_t q = 0; q < index.size(); ++q) got[index[q]] = value[q];
    expect_same_bits(got, expected);
    EXPECT_LT(static_cast<int>(index.size()), n);  // a reach, not every row
    sparse.upper_transpose_sparse(rows, values, 4, index, value);
    double g_dot_f = 0.0;
    for (std::size_t q = 0; q < index.size(); ++q) g_dot_f += value[q] * f[index[q]];
    EXPECT_NEAR(g_dot_f, dense.dot(x), 1e-12 * dense.norm() * x.norm());
  }
}

TEST(TangentSolver, LowRankUpdatesSolveTheUpdatedMatrix) {
  const auto k0 = lattice_matrix(20, 1.1, 0.2);
  const int n = static_cast<int>(k0.rows());
  sem::TangentSolver solver;
  ASSERT_TRUE(solver.factorize(k0, false));
  // Two "contacts": blocks on a few DOFs each, one of rank 1, one of rank 2.
  const int dofs_a[2] = {5, 6};
  Eigen::MatrixXd block_a(2, 2);
  block_a << 0.7, -0.7, 0.35, -0.35;  // rank 1
  const int dofs_b[3] = {100, 120, 399};
  Eigen::MatrixXd block_b(3, 3);
  block_b << 1.0, 0.2, 0.0, -0.3, 0.5, 0.1, 0.0, 0.0, 0.0;  // rank 2
  ASSERT_TRUE(solver.update(dofs_a, 2, block_a));
  ASSERT_TRUE(solver.update(dofs_b, 3, block_b));
  EXPECT_EQ(solver.rank(), 3);
  Eigen::SparseMatrix<double> k = k0;
  for (int a = 0; a < 2; ++a)
    for (int c = 0; c < 2; ++c) k.coeffRef(dofs_a[a], dofs_a[c]) += block_a(a, c);
  for (int a = 0; a < 3; ++a)
    for (int c = 0; c < 3; ++c) k.coeffRef(dofs_b[a], dofs_b[c]) += block_b(a, c);
  const Eigen::VectorXd b = Eigen::VectorXd::LinSpaced(n, -1.0, 2.0);
  EXPECT_LE(relative_difference(solver.solve(b), direct_solve(k, b)), 1e-12);
  Eigen::VectorXd unit = Eigen::VectorXd::Zero(n);
  unit[n - 1] = 2.5;
  EXPECT_LE(relative_difference(solver.solve_unit(n - 1, 2.5), direct_solve(k, unit)), 1e-12);
}

// A matrix that KLU splits into two diagonal blocks coupled one way (two lattices, the first loaded
// by the second only): no supernodal factors, so the updates take the explicit form (Z formed by
// klu_solve), which must solve the updated matrix as well.
TEST(TangentSolver, LowRankUpdatesSolveTheUpdatedMatrixWithoutSupernodalFactors) {
  const auto block = lattice_matrix(10, 1.1, 0.2);
  const int m = static_cast<int>(block.rows()), n = 2 * m;
  std::vector<Eigen::Triplet<double>> t;
  for (int col = 0; col < m; ++col)
    for (Eigen::SparseMatrix<double>::InnerIterator it(block, col); it; ++it) {
      t.emplace_back(static_cast<int>(it.row()), col, it.value());
      t.emplace_back(m + static_cast<int>(it.row()), m + col, it.value());
    }
  for (int i = 0; i < m; i += 7) t.emplace_back(i, m + (i * 3) % m, -0.5);  // block 1 feels block 2 only
  Eigen::SparseMatrix<double> k0(n, n);
  k0.setFromTriplets(t.begin(), t.end());
  k0.makeCompressed();
  sem::TangentSolver solver;
  ASSERT_TRUE(solver.factorize(k0, false));
  const int dofs[3] = {5, 6, m + 40};  // a "contact" joining the blocks both ways
  Eigen::MatrixXd change(3, 3);
  change << 0.9, -0.2, -0.6, -0.2, 0.5, 0.1, -0.6, 0.1, 0.7;
  ASSERT_TRUE(solver.update(dofs, 3, change));
  Eigen::SparseMatrix<double> k = k0;
  for (int a = 0; a < 3; ++a)
    for (int c = 0; c < 3; ++c) k.coeffRef(dofs[a], dofs[c]) += change(a, c);
  const Eigen::VectorXd b = Eigen::VectorXd::LinSpaced(n, -1.0, 2.0);
  EXPECT_LE(relative_difference(solver.solve(b), direct_solve(k, b)), 1e-12);
  Eigen::VectorXd unit = Eigen::VectorXd::Zero(n);
  unit[3] = -1.5;
  EXPECT_LE(relative_difference(solver.solve_unit(3, -1.5), direct_solve(k, unit)), 1e-12);
}

TEST(TangentSolver, RefactorizesWithTheSamePivotsOnlyWhenKluWouldChooseThem) {
  auto k = lattice_matrix(20, 1.1, 0.2);
  const int n = static_cast<int>(k.rows());
  const Eigen::VectorXd b = Eigen::VectorXd::LinSpaced(n, 1.0, 3.0);
  sem::TangentSolver solver;
  ASSERT_TRUE(solver.factorize(k, false));
  // The second factorization of a pattern is a fresh one: the first is kept (the previous factors).
  ASSERT_TRUE(solver.factorize(k, true));
  EXPECT_EQ(solver.refactorizations(), 0);
  EXPECT_EQ(solver.reused_factorizations(), 0);
  // New values, same pattern, still diagonally dominant: the diagonal pivots hold.
  for (int i = 0; i < k.nonZeros(); ++i) k.valuePtr()[i] *= 1.0 + 0.05 * ((i * 7919) % 11) / 11.0;
  ASSERT_TRUE(solver.factorize(k, true));
  EXPECT_EQ(solver.refactorizations(), 1);
  EXPECT_LE(relative_difference(solver.solve(b), direct_solve(k, b)), 1e-12);
  // A diagonal entry far below its column (1e-6 of the couplings): klu_factor pivots off the
  // diagonal there, so the refactorization is refused and klu_factor runs.
  k.coeffRef(210, 210) = 1e-6;
  ASSERT_TRUE(solver.factorize(k, true));
  EXPECT_EQ(solver.refactorizations(), 1);
  EXPECT_LE(relative_difference(solver.solve(b), direct_solve(k, b)), 1e-10);
  // Back to a dominant diagonal: the previous factors have diagonal pivots, which are reused.
  k.coeffRef(210, 210) = 4.4;
  ASSERT_TRUE(solver.factorize(k, true));
  EXPECT_EQ(solver.refactorizations(), 2);
  EXPECT_LE(relative_difference(solver.solve(b), direct_solve(k, b)), 1e-12);
  // Slightly changed again: the previous factors pivoted off the diagonal, the current ones take it.
  for (int i = 0; i < k.nonZeros(); ++i) k.valuePtr()[i] *= 1.0 + 1e-3 * (i % 3);
  ASSERT_TRUE(solver.factorize(k, true));
  EXPECT_EQ(solver.refactorizations(), 3);
  EXPECT_LE(relative_difference(solver.solve(b), direct_solve(k, b)), 1e-12);
  EXPECT_EQ(solver.reused_factorizations(), 0);
}

// Two matrices in turn on one pattern (the status iteration near q1 alternates between two status
// sets): from the third factorization on, each K0 is the one before the current, and its factors
// are taken back, with the solutions of a fresh factorization; a changed value is noticed.
TEST(TangentSolver, TakesBackThePreviousFactorsWhenK0ReturnsToTheBit) {
  auto a = lattice_matrix(20, 1.1, 0.2);
  auto b_matrix = a;
  for (int i = 0; i < b_matrix.nonZeros(); ++i) b_matrix.valuePtr()[i] *= 1.0 + 0.03 * ((i * 31) % 7) / 7.0;
  const int n = static_cast<int>(a.rows());
  const Eigen::VectorXd b = Eigen::VectorXd::LinSpaced(n, 1.0, 3.0);
  sem::TangentSolver solver;
  ASSERT_TRUE(solver.factorize(a, false));
  ASSERT_TRUE(solver.factorize(b_matrix, true));
  EXPECT_EQ(solver.reused_factorizations(), 0);
  for (int round = 0; round < 4; ++round) {
    const auto& k = round % 2 == 0 ? a : b_matrix;
    ASSERT_TRUE(solver.factorize(k, true));
    EXPECT_EQ(solver.reused_factorizations(), round + 1);
    EXPECT_LE(relative_difference(solver.solve(b), direct_solve(k, b)), 1e-12);
    Eigen::VectorXd e = Eigen::VectorXd::Zero(n);
    e[37] = 2.0;
    EXPECT_LE(relative_difference(solver.solve_unit(37, 2.0), direct_solve(k, e)), 1e-12);
  }
  EXPECT_EQ(solver.factorizations(), 6);
  auto changed = a;  // a is the previous one now: one value off by a rounding
  changed.valuePtr()[5] = std::nextafter(changed.valuePtr()[5], 10.0);
  ASSERT_TRUE(solver.factorize(changed, true));
  EXPECT_EQ(solver.reused_factorizations(), 4);
  EXPECT_LE(relative_difference(solver.solve(b), direct_solve(changed, b)), 1e-12);
}

// UMFPACK's factors (the 3D tangent's) in the same supernodal form: solves, low-rank updates and the
// previous factors taken back as with KLU's, rows of very different scales (UMFPACK scales them the
// other way round from KLU), and a singular K0 refused.
TEST(TangentSolver, MultifrontalFactorsSolveAndUpdateTheMatrix) {
  auto k0 = lattice_matrix(20, 1.1, 0.2);
  const int n = static_cast<int>(k0.rows());
  for (int i = 0; i < k0.nonZeros(); ++i)
    if (k0.innerIndexPtr()[i] % 9 == 0) k0.valuePtr()[i] *= 1e4;  // every ninth row 1e4 times larger
  sem::TangentSolver solver(sem::TangentSolver::Method::multifrontal);
  ASSERT_TRUE(solver.factorize(k0, false));
  const Eigen::VectorXd b = Eigen::VectorXd::LinSpaced(n, -1.0, 2.0);
  EXPECT_LE(relative_difference(solver.solve(b), direct_solve(k0, b)), 1e-12);
  const int dofs[3] = {100, 120, 399};
  Eigen::MatrixXd block(3, 3);
  block << 1.0, 0.2, 0.0, -0.3, 0.5, 0.1, 0.0, 0.0, 0.0;  // rank 2
  ASSERT_TRUE(solver.update(dofs, 3, block));
  EXPECT_EQ(solver.rank(), 2);
  Eigen::SparseMatrix<double> k = k0;
  for (int a = 0; a < 3; ++a)
    for (int c = 0; c < 3; ++c) k.coeffRef(dofs[a], dofs[c]) += block(a, c);
  EXPECT_LE(relative_difference(solver.solve(b), direct_solve(k, b)), 1e-12);
  Eigen::VectorXd unit = Eigen::VectorXd::Zero(n);
  unit[n - 1] = 2.5;
  EXPECT_LE(relative_difference(solver.solve_unit(n - 1, 2.5), direct_solve(k, unit)), 1e-12);

  auto other = k0;  // new values on the pattern, then k0 again: its factors are taken back
  for (int i = 0; i < other.nonZeros(); ++i) other.valuePtr()[i] *= 1.0 + 0.04 * ((i * 13) % 5) / 5.0;
  ASSERT_TRUE(solver.factorize(other, true));
  EXPECT_EQ(solver.rank(), 0);
  EXPECT_LE(relative_difference(solver.solve(b), direct_solve(other, b)), 1e-12);
  ASSERT_TRUE(solver.factorize(k0, true));
  EXPECT_EQ(solver.reused_factorizations(), 1);
  EXPECT_LE(relative_difference(solver.solve(b), direct_solve(k0, b)), 1e-12);

  auto singular = k0;  // row 37 zero, on the same pattern
  for (int col = 0; col < n; ++col)
    for (Eigen::SparseMatrix<double>::InnerIterator it(singular, col); it; ++it)
      if (it.row() == 37) it.valueRef() = 0.0;
  EXPECT_FALSE(solver.factorize(singular, true));
  EXPECT_FALSE(solver.solve(b).allFinite());
  EXPECT_FALSE(solver.update(dofs, 3, block));
  ASSERT_TRUE(solver.factorize(other, true));  // and back to a regular one
  EXPECT_LE(relative_difference(solver.solve(b), direct_solve(other, b)), 1e-12);
}

// Many right-hand sides in one pass (the LCP's columns of a 3D path): each column the one-column
// solve to the bit, on both methods' factors, before and after a low-rank update, over more
// columns than one pass takes.
TEST(TangentSolver, ManyRightHandSidesAreTheOneColumnSolvesToTheBit) {
  const std::vector<Eigen::SparseMatrix<double>> matrices = {lattice_matrix(20, 1.1, 0.2), block_lattice_matrix(8, 0.1)};
  for (const auto& k0 : matrices) {
    const int n = static_cast<int>(k0.rows());
    Eigen::MatrixXd b(n, 45);
    for (int j = 0; j < b.cols(); ++j)
      for (int i = 0; i < n; ++i) b(i, j) = std::sin(0.37 * i + 1.3 * j) + ((i + j) % 7 == 0 ? 3.0 : 0.0);
    const int dofs[3] = {17, n / 2 + 3, n - 4};
    Eigen::MatrixXd block(3, 3);
    block << 0.8, 0.1, 0.0, -0.2, 0.4, 0.3, 0.0, 0.1, 0.6;
    Eigen::SparseMatrix<double> k = k0;
    for (int a = 0; a < 3; ++a)
      for (int c = 0; c < 3; ++c) k.coeffRef(dofs[a], dofs[c]) += block(a, c);
    for (const auto method : {sem::TangentSolver::Method::klu, sem::TangentSolver::Method::multifrontal}) {
      sem::TangentSolver solver(method);
      ASSERT_TRUE(solver.factorize(k0, false));
      for (const bool updated : {false, true}) {
        if (updated) ASSERT_TRUE(solver.update(dofs, 3, block));
        const long long before = solver.solves();
        const Eigen::MatrixXd x = solver.solve_many(b);
        EXPECT_EQ(solver.solves() - before, b.cols());
        for (int j = 0; j < b.cols(); ++j) expect_same_bits(x.col(j), solver.solve(b.col(j)));
        EXPECT_LE(relative_difference(x.col(44), direct_solve(updated ? k : k0, b.col(44))), 1e-12);
      }
    }
  }
}

}  // namespace
}  // namespace staircase
