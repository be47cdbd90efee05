#include "staircase/sem/lemke.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace staircase::sem {
namespace {

// Variables of the tableau: w_0..w_{m-1}, z_0..z_{m-1}, then z0. The tableau is kept condensed:
// the columns of the m + 1 non-basic variables only (a basic variable's column is a unit vector),
// which halves the memory each pivot streams through. Its arithmetic is that of the full tableau,
// operation for operation.
class Tableau {
 public:
  Tableau(const Eigen::MatrixXd& m, const Eigen::VectorXd& q, int threads)
      : n_(static_cast<int>(q.size())), threads_(threads > 0 ? threads : omp_get_max_threads()) {
    t_.resize(n_, n_ + 1);
    t_.leftCols(n_) = -m;
    t_.col(n_).setConstant(-1.0);
    rhs_ = q;
    basic_.resize(n_);
    column_of_.assign(2 * n_ + 1, -1);
    for (int i = 0; i < n_; ++i) basic_[i] = i;
    for (int k = 0; k <= n_; ++k) column_of_[n_ + k] = k;
  }

  int artificial() const { return 2 * n_; }
  int complement(int variable) const { return variable < n_ ? variable + n_ : variable - n_; }

  // The entry of row i in the column of a variable of the full tableau.
  double entry(int i, int variable) const {
    const int c = column_of_[variable];
    return c >= 0 ? t_(i, c) : (basic_[i] == variable ? 1.0 : 0.0);
  }

  // The row whose basic variable leaves when `variable` enters, by the lexicographic minimum ratio
  // (-1: no positive entry, a ray).
  int leaving_row(int variable, double tolerance) const {
    const Eigen::VectorXd a = t_.col(column_of_[variable]);
    const double scale = a.cwiseAbs().maxCoeff();
    if (!(scale > 0.0)) return -1;
    std::vector<int> rows;
    double best = 0.0;
    for (int i = 0; i < n_; ++i) {
      if (!(a[i] > tolerance * scale)) continue;
      const double ratio = rhs_[i] / a[i];
      if (rows.empty() || ratio < best - 1e-12 * (1.0 + std::abs(best))) {
        rows.assign(1, i);
        best = ratio;
      } else if (ratio <= best + 1e-12 * (1.0 + std::abs(best))) {
        rows.push_back(i);
      }
    }
    if (rows.empty()) return -1;
    for (int i : rows)
      if (basic_[i] == artificial()) return i;  // z0 leaves: the path ends on a solution
    // Ties: the lexicographically smallest row of B^-1 / a_i (the w columns hold B^-1).
    for (int k = 0; k < n_ && rows.size() > 1; ++k) {
      double smallest = 0.0;
      std::vector<int> kept;
      for (int i : rows) {
        const double v = entry(i, k) / a[i];
        if (kept.empty() || v < smallest - 1e-14) {
          kept.assign(1, i);
          smallest = v;
        } else if (v <= smallest + 1e-14) {
          kept.push_back(i);
        }
      }
      rows.swap(kept);
    }
    return rows.front();
  }

  // Pivots `variable` into the basis at `row`; returns the variable that left, whose column takes
  // the entering one's place. Rows are contiguous (row-major): each elimination is one streaming
  // pass over a row.
  int pivot(int row, int variable) {
    const int c = column_of_[variable];
    const double p = t_(row, c);
    t_(row, c) = 1.0;  // the leaving variable's unit entry, divided below like the rest of the row
    t_.row(row) /= p;
    rhs_[row] /= p;
    const auto pivot_row = t_.row(row);
    const double pivot_rhs = rhs_[row];
    // Rows are independent: threads change no bit of the result. Below a few hundred rows the
    // pivot is too short to share.
#pragma omp parallel for schedule(static) num_threads(threads_) if (n_ >= 512 && threads_ > 1)
    for (int i = 0; i < n_; ++i) {
      if (i == row) continue;
      const double f = t_(i, c);
      if (f == 0.0) continue;
      t_(i, c) = 0.0;  // the leaving variable's entry in a row that is not its own
      t_.row(i) -= f * pivot_row;
      rhs_[i] -= f * pivot_rhs;
    }
    const int left = basic_[row];
    basic_[row] = variable;
    column_of_[variable] = -1;
    column_of_[left] = c;
    return left;
  }

  // The z part of the ray along which `variable` enters with no positive entry to stop it: the
  // entering variable grows by 1, each basic variable by -(its entry).
  Eigen::VectorXd ray(int variable) const {
    Eigen::VectorXd z = Eigen::VectorXd::Zero(n_);
    if (variable >= n_ && variable < 2 * n_) z[variable - n_] = 1.0;
    const int c = column_of_[variable];
    for (int i = 0; i < n_; ++i)
      if (basic_[i] >= n_ && basic_[i] < 2 * n_) z[basic_[i] - n_] = std::max(0.0, -t_(i, c));
    return z;
  }

  // The z part of the current basic solution.
  Eigen::VectorXd z() const {
    Eigen::VectorXd z = Eigen::VectorXd::Zero(n_);
    for (int i = 0; i < n_; ++i)
      if (basic_[i] >= n_ && basic_[i] < 2 * n_) z[basic_[i] - n_] = std::max(0.0, rhs_[i]);
    return z;
  }

 private:
  int n_;
  int threads_;
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> t_;  // n x (n + 1)
  Eigen::VectorXd rhs_;
  std::vector<int> basic_;        // the basic variable of each row
  std::vector<int> column_of_;    // each variable's column in t_, -1 while basic
};

}  // namespace

const char* to_string(LcpStatus status) {
  switch (status) {
    case LcpStatus::solved: return "solved";
    case LcpStatus::ray: return "secondary ray";
    case LcpStatus::iteration_limit: return "pivot limit";
  }
  return "?";
}

LcpResult solve_lcp_lemke(const Eigen::MatrixXd& m, const Eigen::VectorXd& q, const LcpOptions& options) {
  const int n = static_cast<int>(q.size());
  LcpResult result;
  result.z = Eigen::VectorXd::Zero(n);
  result.w = q;
  if (n == 0 || q.minCoeff() >= 0.0) {
    result.status = LcpStatus::solved;
    return result;
  }
  // Scaling to unit diagonal: w' = S w, z = S z', M' = S M S, q' = S q.
  Eigen::VectorXd s(n);
  for (int i = 0; i < n; ++i) s[i] = m(i, i) > 0.0 ? 1.0 / std::sqrt(m(i, i)) : 1.0;
  const Eigen::MatrixXd scaled = s.asDiagonal() * m * s.asDiagonal();
  const Eigen::VectorXd scaled_q = s.cwiseProduct(q);

  Tableau t(scaled, scaled_q, options.threads);
  const int max_pivots = options.max_pivots > 0 ? options.max_pivots : 50 * n + 100;
  // First pivot: z0 enters at the row of the most negative q, the smallest z0 that makes every w >= 0.
  int row = 0;
  for (int i = 1; i < n; ++i)
    if (scaled_q[i] < scaled_q[row]) row = i;
  int entering = t.complement(t.pivot(row, t.artificial()));
  result.pivots = 1;
  result.status = LcpStatus::iteration_limit;
  while (result.pivots < max_pivots) {
    row = t.leaving_row(entering, options.pivot_tolerance);
    if (row < 0) {
      result.status = LcpStatus::ray;
      result.ray = s.cwiseProduct(t.ray(entering));
      break;
    }
    const int left = t.pivot(row, entering);
    ++result.pivots;
    if (left == t.artificial()) {
      result.status = LcpStatus::solved;
      break;
    }
    entering = t.complement(left);
  }
  if (result.status != LcpStatus::solved) return result;
  result.z = s.cwiseProduct(t.z());
  result.w = q + m * result.z;
  const double scale = q.cwiseAbs().maxCoeff() + 1e-300;
  double residual = 0.0;
  for (int i = 0; i < n; ++i) residual = std::max(residual, std::abs(std::min(result.w[i], result.z[i] * m.col(i).cwiseAbs().maxCoeff())));
  result.residual = residual / scale;
  return result;
}

}  // namespace staircase::sem
