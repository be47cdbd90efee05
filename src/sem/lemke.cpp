#include "staircase/sem/lemke.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <optional>
#include <vector>

#include <Eigen/LU>

namespace staircase::sem {
namespace {

// A warm path longer than this is no longer the few pivots from a good guess that it is for: the
// updates of its revised form would cost more than the dense tableau's pivots.
constexpr int kWarmPivots = 64;
// The smallest ratio of the pivots of the LU of M_SS for a usable warm basis.
constexpr double kSmallestPivotRatio = 1e-12;
// A warm solution whose complementarity residual exceeds this is given up for the cold start.
constexpr double kWarmResidual = 1e-9;

// The z part of a basic solution: basic[i] is the variable of row i (w_0..w_{m-1}, z_0..z_{m-1},
// then z0), values[i] its value; the non-basic ones are 0.
Eigen::VectorXd z_part(const std::vector<int>& basic, const Eigen::VectorXd& values) {
  const int n = static_cast<int>(basic.size());
  Eigen::VectorXd z = Eigen::VectorXd::Zero(n);
  for (int i = 0; i < n; ++i)
    if (basic[i] >= n && basic[i] < 2 * n) z[basic[i] - n] = std::max(0.0, values[i]);
  return z;
}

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

  int most_negative_row() const {
    int row = 0;
    for (int i = 1; i < n_; ++i)
      if (rhs_[i] < rhs_[row]) row = i;
    return row;
  }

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
  Eigen::VectorXd z() const { return z_part(basic_, rhs_); }

 private:
  int n_;
  int threads_;
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> t_;  // n x (n + 1)
  Eigen::VectorXd rhs_;
  std::vector<int> basic_;        // the basic variable of each row
  std::vector<int> column_of_;    // each variable's column in t_, -1 while basic
};

// Lemke's path from the complementary basis of a guessed set S (z_S basic, w basic elsewhere), in
// revised form: the basis is B = B0 E_1^-1 ... E_k^-1, B0 = [e_N, -M_:S] held by a dense LU of
// M_SS, each E an elementary column (the entering column in the previous basis), so a column of
// the tableau is B^-1 a (one LU solve and k updates of O(m)) and a pivot costs O(m) besides. The
// path is meant to be short (a good guess is a few pivots from the solution); one that is not, a
// tie of the ratio test, or a ray, is given up (nullopt), and the caller starts cold. (Principal
// pivots by Murty's least-index rule instead cycled on the SEM's problems, whose M is no P-matrix.)
class WarmPath {
 public:
  WarmPath(const Eigen::MatrixXd& m, const Eigen::VectorXd& q, const std::vector<std::uint8_t>& guess)
      : m_(m), n_(static_cast<int>(q.size())) {
    for (int k = 0; k < n_; ++k) (guess[static_cast<std::size_t>(k)] ? in_s_ : in_n_).push_back(k);
    lu_.compute(m_(in_s_, in_s_));
    m_ns_ = m_(in_n_, in_s_);
    basic_.resize(n_);
    for (int k = 0; k < n_; ++k) basic_[k] = guess[static_cast<std::size_t>(k)] ? n_ + k : k;
    x_ = basis_solve(q);
  }

  // A nearly singular M_SS gives a basis that rounding spoils (the pivots of its LU tell it at no
  // cost; an estimate of the condition number would cost as much as the factorization).
  bool usable() const {
    if (in_s_.empty()) return true;
    const Eigen::VectorXd pivots = lu_.matrixLU().diagonal().cwiseAbs();
    return pivots.minCoeff() > kSmallestPivotRatio * pivots.maxCoeff();
  }

  std::optional<Eigen::VectorXd> solve(int max_pivots, double pivot_tolerance, int& pivots) {
    pivots = 0;
    if (x_.minCoeff() >= 0.0) return basic_z();
    // The covering vector d = B0 1: every basic variable of B0 grows with z0. (Lifting the
    // infeasible rows only, or those more than the rest, solved no more of the SEM's problems and
    // gave up later where the guess was not enough.)
    Eigen::VectorXd a = -Eigen::VectorXd::Ones(n_);  // B0^-1 (-d)
    int entering = artificial();
    int row = 0;
    for (int i = 1; i < n_; ++i)
      if (x_[i] < x_[row]) row = i;
    while (pivots < max_pivots) {
      const int left = pivot(row, entering, a);
      ++pivots;
      if (left == artificial()) return basic_z();
      entering = left < n_ ? left + n_ : left - n_;
      a = column(entering);
      row = leaving_row(a, pivot_tolerance);
      if (row < 0) return std::nullopt;  // a ray, or a tie: the cold start decides
    }
    return std::nullopt;
  }

 private:
  int artificial() const { return 2 * n_; }

  // The row whose basic variable leaves when a variable of column a (in the current basis) enters,
  // by the minimum ratio; -1 for a ray, or for a tie, which the lexicographic rule of the cold path
  // would need the rows of B^-1 to break.
  int leaving_row(const Eigen::VectorXd& a, double tolerance) const {
    const double scale = a.cwiseAbs().maxCoeff();
    if (!(scale > 0.0)) return -1;
    int best_row = -1, ties = 0;
    double best = 0.0;
    for (int i = 0; i < n_; ++i) {
      if (!(a[i] > tolerance * scale)) continue;
      const double ratio = x_[i] / a[i];
      if (best_row < 0 || ratio < best - 1e-12 * (1.0 + std::abs(best))) {
        best_row = i;
        best = ratio;
        ties = 0;
      } else if (ratio <= best + 1e-12 * (1.0 + std::abs(best))) {
        if (basic_[i] == artificial()) best_row = i;  // z0 leaves: the path ends on a solution
        ++ties;
      }
    }
    if (ties > 0 && basic_[best_row] != artificial()) return -1;
    return best_row;
  }

  // B0^-1 r: y_S = -M_SS^-1 r_S, y_N = r_N + M_NS y_S, then the elementary updates in order.
  Eigen::VectorXd basis_solve(const Eigen::VectorXd& r) const {
    Eigen::VectorXd y(n_);
    const Eigen::VectorXd y_s = in_s_.empty() ? Eigen::VectorXd() : Eigen::VectorXd(-lu_.solve(r(in_s_)));
    Eigen::VectorXd y_n = r(in_n_);
    if (!in_s_.empty()) y_n.noalias() += m_ns_ * y_s;
    y(in_s_) = y_s;
    y(in_n_) = y_n;
    for (std::size_t e = 0; e < eta_rows_.size(); ++e) apply_eta(e, y);
    return y;
  }

  void apply_eta(std::size_t e, Eigen::VectorXd& y) const {
    const int r = eta_rows_[e];
    const Eigen::VectorXd& a = eta_columns_[e];
    const double yr = y[r] / a[r];
    y.noalias() -= yr * a;
    y[r] = yr;
  }

  // B^-1 times the column of a variable in [I, -M, -d].
  Eigen::VectorXd column(int variable) const {
    if (variable < n_) return basis_solve(Eigen::VectorXd::Unit(n_, variable));
    return basis_solve(-m_.col(variable - n_));
  }

  int pivot(int row, int variable, const Eigen::VectorXd& a) {
    eta_rows_.push_back(row);
    eta_columns_.push_back(a);
    apply_eta(eta_rows_.size() - 1, x_);
    const int left = basic_[row];
    basic_[row] = variable;
    return left;
  }

  Eigen::VectorXd basic_z() const { return z_part(basic_, x_); }

  const Eigen::MatrixXd& m_;
  int n_;
  std::vector<int> in_s_, in_n_;
  Eigen::PartialPivLU<Eigen::MatrixXd> lu_;
  Eigen::MatrixXd m_ns_;
  std::vector<int> basic_;
  Eigen::VectorXd x_;  // the basic values
  std::vector<int> eta_rows_;
  std::vector<Eigen::VectorXd> eta_columns_;
};

// The largest |min(w_i, z_i |M_:i|)|, relative to the scale of q (w = q + M z computed afresh).
double complementarity_residual(const Eigen::MatrixXd& m, const Eigen::VectorXd& q, const Eigen::VectorXd& z,
                                const Eigen::VectorXd& w) {
  const double scale = q.cwiseAbs().maxCoeff() + 1e-300;
  double residual = 0.0;
  for (Eigen::Index i = 0; i < q.size(); ++i)
    residual = std::max(residual, std::abs(std::min(w[i], z[i] * m.col(i).cwiseAbs().maxCoeff())));
  return residual / scale;
}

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
  const int max_pivots = options.max_pivots > 0 ? options.max_pivots : 50 * n + 100;

  if (options.start.size() == static_cast<std::size_t>(n) &&
      std::any_of(options.start.begin(), options.start.end(), [](std::uint8_t g) { return g != 0; })) {
    WarmPath warm(scaled, scaled_q, options.start);
    int pivots = 0;
    const std::optional<Eigen::VectorXd> z =
        warm.usable() ? warm.solve(std::min(max_pivots, kWarmPivots), options.pivot_tolerance, pivots) : std::nullopt;
    if (z) {
      const Eigen::VectorXd candidate = s.cwiseProduct(*z);
      const Eigen::VectorXd w = q + m * candidate;
      const double residual = complementarity_residual(m, q, candidate, w);
      if (residual <= kWarmResidual) {  // rounding along the updates checked, as a cold path is not
        result.status = LcpStatus::solved;
        result.warm_started = true;
        result.pivots = pivots;
        result.z = candidate;
        result.w = w;
        result.residual = residual;
        return result;
      }
    }
    result.abandoned_pivots = pivots;
  }

  Tableau t(scaled, scaled_q, options.threads);
  // First pivot: z0 enters at the row of the most negative q, the smallest z0 that makes every w >= 0.
  int row = t.most_negative_row();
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
  result.residual = complementarity_residual(m, q, result.z, result.w);
  return result;
}

}  // namespace staircase::sem
