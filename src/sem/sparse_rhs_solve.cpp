#include "staircase/sem/sparse_rhs_solve.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

namespace staircase::sem {
namespace {

// The off-diagonal entries of a column-compressed triangle (klu_extract keeps the diagonal in it).
void drop_diagonal(int n, const std::vector<int>& p, const std::vector<int>& i, const std::vector<double>& x,
                   std::vector<int>& out_p, std::vector<int>& out_i, std::vector<double>& out_x, std::vector<double>* diag) {
  out_p.assign(static_cast<std::size_t>(n) + 1, 0);
  out_i.clear();
  out_x.clear();
  out_i.reserve(i.size());
  out_x.reserve(x.size());
  if (diag) diag->assign(static_cast<std::size_t>(n), 0.0);
  for (int k = 0; k < n; ++k) {
    for (int q = p[k]; q < p[k + 1]; ++q) {
      if (i[q] == k) {
        if (diag) (*diag)[k] = x[q];
        continue;
      }
      out_i.push_back(i[q]);
      out_x.push_back(x[q]);
    }
    out_p[k + 1] = static_cast<int>(out_i.size());
  }
}

}  // namespace

bool SparseRhsSolve::extract(klu_numeric* numeric, klu_symbolic* symbolic, klu_common* common) {
  ready_ = false;
  if (!numeric || !symbolic || numeric->nzoff != 0) return false;
  n_ = symbolic->n;
  const std::size_t n = static_cast<std::size_t>(n_);
  row_perm_.resize(n);
  col_perm_.resize(n);
  row_scale_.assign(n, 1.0);
  const bool scaled = numeric->Rs != nullptr;
  ep_.resize(n + 1);
  ei_.resize(static_cast<std::size_t>(std::max(numeric->lnz, numeric->unz)));
  ex_.resize(ei_.size());
  // L, then U (two calls: one buffer).
  if (!klu_extract(numeric, symbolic, ep_.data(), ei_.data(), ex_.data(), nullptr, nullptr, nullptr, nullptr, nullptr,
                   nullptr, row_perm_.data(), col_perm_.data(), scaled ? row_scale_.data() : nullptr, nullptr, common))
    return false;
  drop_diagonal(n_, ep_, ei_, ex_, l_p_, l_i_, l_x_, nullptr);
  if (!klu_extract(numeric, symbolic, nullptr, nullptr, nullptr, ep_.data(), ei_.data(), ex_.data(), nullptr, nullptr,
                   nullptr, nullptr, nullptr, nullptr, nullptr, common))
    return false;
  drop_diagonal(n_, ep_, ei_, ex_, u_p_, u_i_, u_x_, &u_diag_);
  row_pos_.resize(n);
  for (int k = 0; k < n_; ++k) row_pos_[static_cast<std::size_t>(row_perm_[k])] = k;
  work_.assign(n, 0.0);
  in_reach_.assign(n, 0);
  scaled_ = scaled;
  ready_ = true;
  return true;
}

double SparseRhsSolve::largest_multiplier() const {
  double largest = 0.0;
  for (double x : l_x_) largest = std::max(largest, std::abs(x));
  return largest;
}

void SparseRhsSolve::solve(Eigen::VectorXd& x, const int* rows, int count) {
  std::array<double, kMaxRows> values;
  for (int a = 0; a < count; ++a) values[static_cast<std::size_t>(a)] = x[rows[a]];
  solve(rows, values.data(), count, x.data());
}

void SparseRhsSolve::solve(const int* rows, const double* values, int count, double* x) {
  if (count > kMaxRows) throw std::invalid_argument("SparseRhsSolve: too many nonzeros in the right-hand side");
  double* w = work_.data();
  // w = (R^-1 b)(P), as klu_solve: its nonzeros start the reach.
  reach_.clear();
  for (int a = 0; a < count; ++a) {
    const int i = rows[a];
    const int k = row_pos_[static_cast<std::size_t>(i)];
    w[k] = scaled_ ? values[a] / row_scale_[static_cast<std::size_t>(k)] : values[a];
    if (!in_reach_[static_cast<std::size_t>(k)]) {
      in_reach_[static_cast<std::size_t>(k)] = 1;
      stack_.push_back(k);
    }
  }
  // The reach in the graph of L (an edge k -> i for each L(i, k) != 0).
  while (!stack_.empty()) {
    const int k = stack_.back();
    stack_.pop_back();
    reach_.push_back(k);
    for (int q = l_p_[k]; q < l_p_[k + 1]; ++q) {
      const int i = l_i_[q];
      if (in_reach_[static_cast<std::size_t>(i)]) continue;
      in_reach_[static_cast<std::size_t>(i)] = 1;
      stack_.push_back(i);
    }
  }
  // Forward: the columns of the reach in klu_solve's order (the others would subtract zeros).
  std::sort(reach_.begin(), reach_.end());
  for (int k : reach_) {
    in_reach_[static_cast<std::size_t>(k)] = 0;
    const double xk = w[k];
    for (int q = l_p_[k]; q < l_p_[k + 1]; ++q) w[l_i_[q]] -= l_x_[q] * xk;
  }
  // Backward over every column of U, then x(Q) = w.
  for (int k = n_ - 1; k >= 0; --k) {
    const double xk = w[k] / u_diag_[static_cast<std::size_t>(k)];
    w[k] = xk;
    for (int q = u_p_[k]; q < u_p_[k + 1]; ++q) w[u_i_[q]] -= u_x_[q] * xk;
  }
  for (int k = 0; k < n_; ++k) {
    x[col_perm_[static_cast<std::size_t>(k)]] = w[k];
    w[k] = 0.0;
  }
}

}  // namespace staircase::sem
