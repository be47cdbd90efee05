#pragma once
// Solves K x = b along an SEM path, where K changes by a few contacts at each event.
//
// K = K0 + U V^T: K0 is factorized once (KLU, SuiteSparse's sparse LU, chosen over Eigen's SparseLU
// and UMFPACK by bench/sem_solver_bench for 2D networks; UMFPACK for 3D ones, see Method; the
// symbolic analysis is kept while the pattern holds, and so are the pivots where they still are the
// ones a fresh factorization would choose: see factorize), and each event adds the low-rank change
// of one contact's block (a status change alters a block of rank 1 to 3). The Woodbury identity then gives
//   K^-1 b = y - Z (I + V^T Z)^-1 V^T y,   y = K0^-1 b,   Z = K0^-1 U,
// so an event costs a few triangular solves and a small dense factorization instead of a sparse
// factorization. On the supernodal factors (SparseRhsSolve: every network with one BTF block, that
// is every connected one) Z is not formed: the implicit form below keeps the two sparse halves of
// each column instead, which saves a backward pass over U per rank at the price of one per solve
// (at 4900 disks the solves took 1.2 instead of 1.6 to 2.4 s to q/P = 0.48). Without
// them (KLU found several blocks) Z is formed by klu_solve. The caller decides when to refactorize
// (rank() too large, or K0 too old).
#include <chrono>
#include <vector>

#include <Eigen/Dense>
#include <Eigen/SparseCore>
#include <klu.h>

#include "staircase/sem/sparse_rhs_solve.hpp"

namespace staircase::sem {

class TangentSolver {
 public:
  // How K0 is factorized. klu: left-looking, no dense kernels, the pivots of a refactorization
  // reused; the fastest where the factors stay sparse (2D networks). multifrontal: UMFPACK, whose
  // fronts are dense blocks for the BLAS; for the nearly dense factors of a 3D packing, several
  // times faster than KLU with an optimized BLAS (OpenBLAS), as fast with the reference one. Its
  // factors are copied into the supernodal form, so the solves and updates are the same code.
  enum class Method { klu, multifrontal };

  explicit TangentSolver(Method method = Method::klu);
  ~TangentSolver();
  TangentSolver(const TangentSolver&) = delete;
  TangentSolver& operator=(const TangentSolver&) = delete;

  // Factorizes K0 and drops the low-rank part. same_pattern: the sparsity pattern is that of the
  // previous call, so the symbolic analysis is reused, and the numeric factorization too where it
  // can: klu_refactor (about 4 times faster than klu_factor) reuses the previous pivot sequence,
  // which is kept only when klu_factor would choose the same one, every pivot on the diagonal and
  // the diagonal preference test passed (|L| <= 1 / tol); the factors are then those of klu_factor
  // (the same operations in the same order). False when the numeric factorization failed (a
  // singular K0).
  bool factorize(const Eigen::SparseMatrix<double>& k0, bool same_pattern);

  // Adds P B P^T to the operator, P the columns of the identity at dofs (B count x count, dense).
  // False when the updated operator is singular to working precision.
  bool update(const int* dofs, int count, const Eigen::MatrixXd& block);

  // x = K^-1 b with the current operator.
  Eigen::VectorXd solve(const Eigen::VectorXd& b);
  // X = K^-1 B, column for column the result of solve, in one pass over the factors per block of
  // columns (the factors of a 3D packing stream from memory once for many right-hand sides).
  Eigen::MatrixXd solve_many(const Eigen::MatrixXd& b);

  // x = K^-1 (scale e_dof): the load of a path, one DOF, whose direction holds from event to
  // event. K0^-1 e_dof is kept from one call to the next until K0 is factorized again, so that
  // after a low-rank update the response costs the Woodbury correction alone, no sparse solve.
  Eigen::VectorXd solve_unit(int dof, double scale);

  // Drops the low-rank part: the operator is K0 again (its factors and K0^-1 e_unit are kept). The
  // caller then adds the net change of K against K0, which after many status flips that went back
  // is of a much lower rank than the updates that accumulated.
  void drop_updates();

  int rank() const { return static_cast<int>(v_columns_.size()); }
  long long factorizations() const { return factorizations_; }
  long long refactorizations() const { return refactorizations_; }  // of which reused the pivots
  long long reused_factorizations() const { return reuses_; }        // of which were the previous one's
  // Sparse triangular solves: a pair per solve and, in the implicit form, per response after an
  // update (one backward pass), and per rank of an update (two sparse halves; explicit form: a pair).
  long long solves() const { return solves_; }
  double factor_seconds() const { return factor_seconds_; }
  double solve_seconds() const { return solve_seconds_; }

 private:
  struct SparseColumn {  // a column of V: a few entries
    std::vector<int> dof;
    std::vector<double> value;
    double dot(const double* x) const;  // x: a full column (a pointer: a column of Z is not copied)
  };
  // The implicit form (on the supernodal factors, K0^-1 = Q U^-1 L^-1 P R^-1): Z = Q U^-1 W is never
  // formed. A rank keeps w = L^-1 P R^-1 u and g = U^-T Q^T v, both sparse (the reach of a contact's
  // few DOFs), so that V^T K0^-1 b = G^T f and K^-1 b = Q U^-1 (f - W C^-1 G^T f), f = L^-1 P R^-1 b,
  // C = I + G^T W: an update costs two sparse passes instead of a backward pass over all of U, and
  // a solve one backward pass whatever the rank.
  struct ImplicitColumn {
    std::vector<int> w_index, g_index;  // pivot order
    std::vector<double> w_value, g_value;
  };
  bool implicit() const { return sparse_.ready(); }
  void implicit_correction(double* f, int stride = 1) const;  // f <- f - W C^-1 G^T f (f[k stride]: entry k)

  bool refresh_capacitance();
  void free_numeric();
  void base_solve(Eigen::VectorXd& x);  // x <- K0^-1 x
  bool fresh_factor(const Eigen::SparseMatrix<double>& k0);
  bool pivots_still_chosen();  // the refactorized pivots pass klu_factor's test
  bool multifrontal_factor(const Eigen::SparseMatrix<double>& k0, bool keep_analysis);
  bool has_previous() const;  // factors of the previous K0 are kept
  // y <- the solution with the low-rank updates, from y = K0^-1 b (the Woodbury correction).
  void apply_updates(Eigen::VectorXd& y) const;

  // The factorization before the current one, kept: where a status iteration goes back to the
  // statuses of the previous K0 in the same configuration (near q1 two status sets alternate, each
  // update from the other found singular), K0 is the previous one to the bit and its factors are
  // taken back instead of recomputed. Its numeric object is otherwise the one refactorized next
  // (with every pivot on the diagonal, all numeric objects of a symbolic analysis have the same
  // pivot sequence and pattern).
  struct Factors {
    klu_numeric* numeric = nullptr;
    bool diagonal_pivots = false, ok = false;
    SparseRhsSolve sparse;
    std::vector<double> values;  // of K0
    int unit_dof = -1;
    Eigen::VectorXd unit_solution, unit_forward;
  };
  void swap_previous();
  Factors previous_;
  bool ok_ = false;             // the current factorization succeeded
  std::vector<double> values_;  // the current K0's values

  Method method_ = Method::klu;
  void* umfpack_symbolic_ = nullptr;
  std::vector<double> umfpack_control_;
  klu_common common_;
  klu_symbolic* symbolic_ = nullptr;
  klu_numeric* numeric_ = nullptr;
  bool diagonal_pivots_ = false;  // the last klu_factor chose every pivot on the diagonal
  SparseRhsSolve sparse_;         // the factors again, for the update columns (a few nonzeros)
  Eigen::Index size_ = 0;
  std::vector<SparseColumn> v_columns_;  // U enters only through Z = K0^-1 U
  Eigen::MatrixXd z_;            // K0^-1 U, one column per rank (the first rank() columns; more allocated)
  int unit_dof_ = -1;            // K0^-1 e_unit_dof_ (solve_unit), -1 when none is kept
  Eigen::VectorXd unit_solution_;
  Eigen::VectorXd unit_forward_;  // implicit form: L^-1 P R^-1 e_unit_dof_
  std::vector<ImplicitColumn> implicit_columns_;
  std::vector<double> dense_;     // zero between calls (the implicit capacitance's dot products)
  Eigen::VectorXd forward_work_;
  Eigen::MatrixXd capacitance_;  // I + V^T Z
  Eigen::PartialPivLU<Eigen::MatrixXd> capacitance_lu_;
  long long factorizations_ = 0, refactorizations_ = 0, reuses_ = 0, solves_ = 0;
  double factor_seconds_ = 0.0, solve_seconds_ = 0.0;
};

}  // namespace staircase::sem
