#pragma once
// The supernodal factors of a KLU (or UMFPACK) factorization and the passes over them that the
// implicit Woodbury form of TangentSolver needs, with K0^-1 = Q U^-1 L^-1 P R^-1 (KLU solves
// (R^-1 K0)(P, Q) = L U).
//
// Dense right-hand sides go through forward_dense and backward_dense: together klu_solve's steps and
// arithmetic, so klu_solve's result to the bit (up to the sign of zeros), on the factors regrouped
// into supernodes (SupernodalTriangle: the backward pass by rows of U, three and more at a time,
// which made the solves about 1.7 times faster at 4900 disks).
//
// The change of one contact's block touches at most six DOFs. For such a sparse b, L^-1 (R^-1 b)(P)
// is nonzero only on the reach of b's nonzeros in the graph of L (Gilbert and Peierls): about 12 %
// of L for a contact of a 4900-disk network (AMD ordering), visited in increasing order with the
// operations of the dense pass (forward_sparse). U^-T (Q^T b) likewise lives on the reach in the
// graph of U^T (upper_transpose_sparse).
#include <vector>

#include <klu.h>

#include "staircase/sem/supernodal_triangle.hpp"

namespace staircase::sem {

class SparseRhsSolve {
 public:
  // Copies the factors out of a factorization with one diagonal block (no BTF off-diagonal part);
  // false (and unusable) otherwise.
  bool extract(klu_numeric* numeric, klu_symbolic* symbolic, klu_common* common);
  // Copies the factors out of an UMFPACK numeric object (P R A Q = L U): the same form, with R's
  // factors turned into KLU's divisors in pivot order. False (and unusable) where UMFPACK fails.
  bool extract_umfpack(void* numeric);
  bool ready() const { return ready_; }
  void clear() { ready_ = false; }

  // The largest |L(i, k)| below the diagonal (the pivot test of a refactorization).
  double largest_multiplier() const;

  // The two halves of K0^-1 b for a dense b: f[0, n) = L^-1 (R^-1 b)(P), in pivot order; then
  // x = Q U^-1 f (f is overwritten).
  void forward_dense(const double* b, double* f) const;
  void backward_dense(double* f, double* x) const;
  // The same for m right-hand sides at once: b and x by columns (leading dimension n), f by rows
  // (SupernodalTriangle::forward_many); each column's result that of the one-column passes.
  void forward_dense_many(const double* b, double* f, int m) const;
  void backward_dense_many(double* f, double* x, int m) const;
  // A sparse right-hand side b (zero but b[rows[a]] = values[a], rows distinct, at most kMaxRows):
  // the nonzeros of L^-1 (R^-1 b)(P), and of U^-T (Q^T b), in pivot order (index increasing).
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
  // The nonzeros of work_ on reach_ into index, value; work_ zero again.
  void take_reach(std::vector<int>& index, std::vector<double>& value);
  // After the factors are in l_p_ .. ex_ and the permutations and scale in place: the supernodes.
  void finish_extract();
  // klu_extract's output (U, and UMFPACK's), kept to avoid allocations
  std::vector<int> ep_, ei_;
  std::vector<double> ex_;
  std::vector<int> l_row_p_, l_row_j_, l_next_;  // UMFPACK's L by row, and the transpose's cursor
  std::vector<double> l_row_x_, umfpack_scale_;
};

}  // namespace staircase::sem
