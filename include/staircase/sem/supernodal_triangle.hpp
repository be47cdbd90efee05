#pragma once
// A triangular factor of a sparse LU (L unit lower or U upper, by column, as klu_extract gives them)
// regrouped into supernodes, for the triangular solves of SparseRhsSolve.
//
// For L a supernode is a run of consecutive columns [k0, k1) that share their rows beyond the run and
// fill the triangle inside it: column k holds rows k+1 .. k1-1 and the shared set S (rows >= k1). U
// is grouped the same way by rows (the column runs of U^T): row k of the run holds columns
// k+1 .. k1-1 and the shared set S (columns >= k1), and the backward pass goes by rows,
// x_k = (w_k - sum_(j > k) U(k, j) x_j) / U(k, k). AMD numbers the DOFs of one grain (two
// translations and a rotation, which touch the same contacts) next to one another, so most
// supernodes of the SEM tangent span three columns or more. The shared entries are stored once per
// supernode, as one dense row of the run's values each: a solve loads one index per shared row (L)
// or column (U) instead of one per entry, and keeps the run's sums in registers.
//
// The arithmetic is klu_solve's, entry for entry: each entry x_i of the solution receives the same
// subtractions x_i -= L(i, k) x_k (U(i, k) x_k) in the same order of k as in KLU's column loop (the
// columns of a run taken in KLU's order, no other operation on x_i in between), without fused
// multiply-adds (src/CMakeLists.txt), so the result is klu_solve's to the bit.
#include <vector>

namespace staircase::sem {

class SupernodalTriangle {
 public:
  enum class Kind { unit_lower, upper };

  // From the triangle by column, as klu_extract gives it (p, i, x: column k holds the entries p[k] ..
  // p[k+1]-1, its diagonal among them), n columns.
  void build(Kind kind, int n, const std::vector<int>& p, const std::vector<int>& i, const std::vector<double>& x);

  // w <- L^-1 w.
  void forward(double* w) const;
  // w <- L^-1 w where w is nonzero only in the columns of reach (increasing, closed under the graph
  // of L, as SparseRhsSolve computes it): only the supernodes met are visited.
  void forward_on(double* w, const std::vector<int>& reach) const;
  // w <- U^-1 w.
  void backward(double* w) const;
  // The same passes on m right-hand sides at once, w by rows (entry (k, j) at w[k m + j]): one pass
  // over the factor for all of them, each column's arithmetic that of forward (backward) to the bit.
  void forward_many(double* w, int m) const;
  void backward_many(double* w, int m) const;
  // U only: g <- U^-T g where g is nonzero only in the rows of reach (increasing, closed under the
  // graph of U^T, as transpose_reach gives it).
  void transpose_forward_on(double* g, const std::vector<int>& reach) const;
  // U only: the rows that U^-T b can make nonzero, b nonzero at rows[0 .. count) (increasing, in
  // reach); entry_ and visited_ are scratch kept between calls.
  void transpose_reach(const int* rows, int count, std::vector<int>& reach) const;

  int supernodes() const { return static_cast<int>(first_.size()) - 1; }

 private:
  // Supernode s: columns (L) or rows (U) first_[s] .. first_[s+1]-1, its shared rows (L) or columns
  // (U, in decreasing order: the order of the pass) rows_[rows_p_[s] .. rows_p_[s+1]), and for each
  // of them a dense row of the run's width values from shared_p_[s] on. inside_p_[k]: the entries
  // inside the run that x_k updates (L(k+1 .. k1-1, k); U(k0 .. k-1, k)).
  void forward_supernode(double* w, int s, int from) const;
  void refill(const std::vector<double>& x);  // new values on the pattern of the last build
  Kind kind_ = Kind::unit_lower;
  std::vector<int> first_, of_, rows_p_, rows_, inside_p_, shared_p_;
  std::vector<double> inside_, shared_, diagonal_;
  // The place of each input entry in shared_, inside_ or diagonal_ (none: L's unit diagonal).
  struct Place {
    enum Where : int { none, shared, inside, diagonal } where;
    int index;
  };
  std::vector<Place> place_;
  mutable std::vector<int> entry_, visited_, stack_;  // transpose_reach's scratch (entry_: k1 when not met)
  int pattern_n_ = -1;
  std::vector<int> pattern_p_, pattern_i_;  // the input pattern of the last build
};

}  // namespace staircase::sem
