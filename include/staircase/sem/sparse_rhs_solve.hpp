#pragma once
// K0^-1 b for a right-hand side b with a few nonzeros (the change of one contact's block touches at
// most six DOFs), with the factors of a KLU factorization, and the halves of such solves that the
// implicit Woodbury form of TangentSolver keeps (forward_sparse, upper_transpose_sparse).
//
// KLU solves (R^-1 K0)(P, Q) = L U by a forward pass over every column of L and a backward pass over
// every column of U. For such a b, the forward pass only needs the columns of L in the reach of b's
// nonzeros in the graph of L (Gilbert and Peierls): about 12 % of L for a contact of a 4900-disk
// network (AMD ordering), so the solve costs the backward pass and little more. The columns of the
// reach are taken in increasing order and each pass does the operations of klu_solve in its order,
// so the result is klu_solve's to the bit (up to the sign of zeros). Both passes run on the factors
// regrouped into supernodes (SupernodalTriangle: the backward pass by rows of U, three and more at a
// time), which made the solves about 1.7 times faster at 4900 disks; the full solves of
// TangentSolver take the same route (solve_dense).
#include <vector>

#include <Eigen/Dense>
#include <klu.h>

#include "staircase/sem/supernodal_triangle.hpp"

namespace staircase::sem {

class SparseRhsSolve {
 public:
  // Copies the factors out of a factorization with one diagonal block (no BTF off-diagonal part);
  // false (and unusable) otherwise.
  bool extract(klu_numeric* numeric, klu_symbolic* symbolic, klu_common* common);
  bool ready() const { return ready_; }
  void clear() { ready_ = false; }

  // The largest |L(i, k)| below the diagonal (the pivot test of a refactorization).
  double largest_multiplier() const;

  // x <- K0^-1 x, x zero but at rows (distinct, at most kMaxRows).
  void solve(Eigen::VectorXd& x, const int* rows, int count);
  // x[0, n) = K0^-1 b, b zero but b[rows[a]] = values[a]: straight into x (a column of a matrix).
  void solve(const int* rows, const double* values, int count, double* x);

  // x <- K0^-1 x for a dense x: klu_solve's result (to the bit), on the supernodal factors.
  void solve_dense(double* x);

  // The two halves of solve_dense, for the implicit Woodbury form of TangentSolver (K0^-1 =
  // Q U^-1 L^-1 P R^-1): f[0, n) = L^-1 (R^-1 b)(P), in pivot order; then x = Q U^-1 f (f is
  // overwritten).
  void forward_dense(const double* b, double* f) const;
  void backward_dense(double* f, double* x) const;
  // A sparse right-hand side b (zero but b[rows[a]] = values[a]) through either half: the nonzeros
  // of L^-1 (R^-1 b)(P), and of U^-T (Q^T b), in pivot order (index increasing).
  void forward_sparse(const int* rows, const double* values, int count, std::vector<int>& index, std::vector<double>& value);
  void upper_transpose_sparse(const int* rows, const double* values, int count, std::vector<int>& index,
                              std::vector<double>& value);

  static constexpr int kMaxRows = 64;

  const SupernodalTriangle& lower() const { return lower_; }
  const SupernodalTriangle& upper() const { return upper_; }

 private:
  bool ready_ = false;
  int n_ = 0;
  std::vector<int> l_p_, l_i_;  // L by column, its unit diagonal included (the graph of the reach)
  std::vector<double> l_x_;
  SupernodalTriangle lower_, upper_;  // the same factors by supernode, for the solves
  std::vector<int> row_perm_, row_pos_, col_perm_, col_pos_;  // P, P^-1, Q, Q^-1
  std::vector<double> row_scale_;                   // R, in the pivot order (klu_extract's Rs)
  std::vector<double> work_;                        // zero between calls
  std::vector<char> in_reach_;                      // zero between calls
  bool scaled_ = false;
  std::vector<int> reach_, stack_, seeds_;
  // work_ <- L^-1 (R^-1 b)(P) on the reach of b's rows in the graph of L (reach_, increasing).
  void forward_on_reach(const int* rows, const double* values, int count);
  // klu_extract's output, kept to avoid allocations
  std::vector<int> ep_, ei_;
  std::vector<double> ex_;
};

}  // namespace staircase::sem
