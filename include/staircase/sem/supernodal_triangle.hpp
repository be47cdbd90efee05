#pragma once
// A triangular factor of a sparse LU (L unit lower or U upper, by column, as klu_extract gives them)
// regrouped into supernodes, for the triangular solves of SparseRhsSolve.
//
// A supernode is a run of consecutive columns [k0, k1) that share their rows outside the run and
// fill the triangle inside it: for L, column k holds rows k+1 .. k1-1 and the shared set S (rows
// >= k1); for U, column k holds rows k0 .. k-1 and S (rows < k0). AMD numbers the DOFs of one grain
// (two translations and a rotation, which touch the same contacts) next to one another, so most
// supernodes of the SEM tangent span at least three columns. The shared rows are then stored once,
// with the run's values as one dense row each: a solve loads one index per row of S instead of one
// per entry, and updates each such entry of the solution once per supernode (a register chain)
// instead of once per column.
//
// The arithmetic is klu_solve's, entry for entry: each entry x_i of the solution receives the same
// subtractions x_i -= U(i, k) x_k (L(i, k) x_k) in the same order of k as in KLU's column loop
// (columns of a supernode taken in KLU's order, and no other operation on x_i in between), without
// fused multiply-adds, so the result is klu_solve's to the bit.
#include <vector>

namespace staircase::sem {

class SupernodalTriangle {
 public:
  enum class Kind { unit_lower, upper };

  // From the triangle by column, as klu_extract gives it (p, i, x: column k holds the entries p[k] ..
  // p[k+1]-1, its diagonal among them), n columns.
  void build(Kind kind, int n, const std::vector<int>& p, const std::vector<int>& i, const std::vector<double>& x);

  // w <- L^-1 w over the columns from first on (w is zero in the columns before first).
  void forward(double* w, int first = 0) const;
  // w <- L^-1 w where w is nonzero only in the columns of reach (increasing, closed under the graph
  // of L: reach_of gives it): only the supernodes met are visited.
  void forward_on(double* w, const std::vector<int>& reach) const;
  // w <- U^-1 w.
  void backward(double* w) const;

  int supernodes() const { return static_cast<int>(first_.size()) - 1; }
  int supernode_of(int column) const { return of_[static_cast<std::size_t>(column)]; }
  int first_column(int s) const { return first_[static_cast<std::size_t>(s)]; }
  int end_column(int s) const { return first_[static_cast<std::size_t>(s) + 1]; }

 private:
  // Columns first_[s] .. first_[s+1]-1 for supernode s; its shared rows rows_[rows_p_[s] ..
  // rows_p_[s+1]); the dense values: inside the triangle (by column, the rows in increasing order for
  // L, decreasing for U: the order of the updates does not matter between rows) and one row of
  // width values per shared row, in the order the columns are applied (increasing k for L,
  // decreasing for U).
  void forward_supernode(double* w, int s, int from) const;
  void refill(const std::vector<double>& x);  // new values on the pattern of the last build
  Kind kind_ = Kind::unit_lower;
  std::vector<int> first_, of_, rows_p_, rows_, inside_p_, shared_p_;
  std::vector<double> inside_, shared_, diagonal_;
  std::vector<int> transposed_p_, transposed_i_, scratch_, mark_, position_;  // for build (kept: no allocations)
  std::vector<double> transposed_x_;
  // The place of each input entry in shared_, inside_ or diagonal_ (none: L's unit diagonal).
  struct Place {
    enum Where : int { none, shared, inside, diagonal } where;
    int index;
  };
  std::vector<Place> place_, working_place_;
  int pattern_n_ = -1;
  std::vector<int> pattern_p_, pattern_i_;  // the input pattern of the last build
};

}  // namespace staircase::sem
