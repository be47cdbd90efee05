#include "staircase/sem/sparse_rhs_solve.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <umfpack.h>

namespace staircase::sem {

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
  ei_.resize(static_cast<std::size_t>(numeric->unz));
  ex_.resize(ei_.size());
  // L (kept by column, with its unit diagonal, for the reach), then U (one buffer).
  l_p_.resize(n + 1);
  l_i_.resize(static_cast<std::size_t>(numeric->lnz));
  l_x_.resize(l_i_.size());
  if (!klu_extract(numeric, symbolic, l_p_.data(), l_i_.data(), l_x_.data(), ep_.data(), ei_.data(), ex_.data(), nullptr,
                   nullptr, nullptr, row_perm_.data(), col_perm_.data(), scaled ? row_scale_.data() : nullptr, nullptr,
                   common))
    return false;
  scaled_ = scaled;
  finish_extract();
  return true;
}

bool SparseRhsSolve::extract_umfpack(void* numeric) {
  ready_ = false;
  int lnz = 0, unz = 0, rows = 0, columns = 0, diagonal = 0;
  if (!numeric || umfpack_di_get_lunz(&lnz, &unz, &rows, &columns, &diagonal, numeric) != UMFPACK_OK || rows != columns)
    return false;
  n_ = rows;
  const std::size_t n = static_cast<std::size_t>(n_);
  l_row_p_.resize(n + 1);
  l_row_j_.resize(static_cast<std::size_t>(lnz));
  l_row_x_.resize(l_row_j_.size());
  ep_.resize(n + 1);
  ei_.resize(static_cast<std::size_t>(unz));
  ex_.resize(ei_.size());
  row_perm_.resize(n);
  col_perm_.resize(n);
  umfpack_scale_.resize(n);
  int reciprocal = 0;
  if (umfpack_di_get_numeric(l_row_p_.data(), l_row_j_.data(), l_row_x_.data(), ep_.data(), ei_.data(), ex_.data(),
                             row_perm_.data(), col_perm_.data(), nullptr, &reciprocal, umfpack_scale_.data(),
                             numeric) != UMFPACK_OK)
    return false;
  // L by column, as klu_extract gives it: the transpose of UMFPACK's rows.
  l_p_.assign(n + 1, 0);
  for (int j : l_row_j_) ++l_p_[static_cast<std::size_t>(j) + 1];
  for (std::size_t k = 0; k < n; ++k) l_p_[k + 1] += l_p_[k];
  l_next_.assign(l_p_.begin(), l_p_.end() - 1);
  l_i_.resize(l_row_j_.size());
  l_x_.resize(l_row_j_.size());
  for (int i = 0; i < n_; ++i)
    for (int q = l_row_p_[static_cast<std::size_t>(i)]; q < l_row_p_[static_cast<std::size_t>(i) + 1]; ++q) {
      const int at = l_next_[static_cast<std::size_t>(l_row_j_[static_cast<std::size_t>(q)])]++;
      l_i_[static_cast<std::size_t>(at)] = i;
      l_x_[static_cast<std::size_t>(at)] = l_row_x_[static_cast<std::size_t>(q)];
    }
  // UMFPACK scales row i of A by Rs[i] (or 1 / Rs[i]); the passes divide by a factor in pivot order.
  row_scale_.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    const double r = umfpack_scale_[static_cast<std::size_t>(row_perm_[k])];
    row_scale_[k] = reciprocal ? 1.0 / r : r;
  }
  scaled_ = true;
  finish_extract();
  return true;
}

void SparseRhsSolve::finish_extract() {
  const std::size_t n = static_cast<std::size_t>(n_);
  lower_.build(SupernodalTriangle::Kind::unit_lower, n_, l_p_, l_i_, l_x_);
  upper_.build(SupernodalTriangle::Kind::upper, n_, ep_, ei_, ex_);
  row_pos_.resize(n);
  for (int k = 0; k < n_; ++k) row_pos_[static_cast<std::size_t>(row_perm_[k])] = k;
  col_pos_.resize(n);
  for (int k = 0; k < n_; ++k) col_pos_[static_cast<std::size_t>(col_perm_[k])] = k;
  work_.assign(n, 0.0);
  in_reach_.assign(n, 0);
  ready_ = true;
}

double SparseRhsSolve::largest_multiplier() const {
  double largest = 0.0;
  for (int k = 0; k < n_; ++k)
    for (int q = l_p_[static_cast<std::size_t>(k)]; q < l_p_[static_cast<std::size_t>(k) + 1]; ++q)
      if (l_i_[static_cast<std::size_t>(q)] != k) largest = std::max(largest, std::abs(l_x_[static_cast<std::size_t>(q)]));
  return largest;
}

void SparseRhsSolve::take_reach(std::vector<int>& index, std::vector<double>& value) {
  double* w = work_.data();
  index.clear();
  value.clear();
  for (int k : reach_) {
    if (w[k] != 0.0) {
      index.push_back(k);
      value.push_back(w[k]);
    }
    w[k] = 0.0;
  }
}

void SparseRhsSolve::forward_sparse(const int* rows, const double* values, int count, std::vector<int>& index,
                                    std::vector<double>& value) {
  if (count > kMaxRows) throw std::invalid_argument("SparseRhsSolve: too many nonzeros in the right-hand side");
  double* w = work_.data();
  // w = (R^-1 b)(P), as klu_solve: its nonzeros start the reach.
  reach_.clear();
  for (int a = 0; a < count; ++a) {
    const int k = row_pos_[static_cast<std::size_t>(rows[a])];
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
    for (int q = l_p_[k]; q < l_p_[k + 1]; ++q) {  // the diagonal (unit) is in the reach already
      const int i = l_i_[q];
      if (in_reach_[static_cast<std::size_t>(i)]) continue;
      in_reach_[static_cast<std::size_t>(i)] = 1;
      stack_.push_back(i);
    }
  }
  // The columns of the reach in the dense pass's order (the others would subtract zeros).
  std::sort(reach_.begin(), reach_.end());
  for (int k : reach_) in_reach_[static_cast<std::size_t>(k)] = 0;
  lower_.forward_on(w, reach_);
  take_reach(index, value);
}

void SparseRhsSolve::upper_transpose_sparse(const int* rows, const double* values, int count, std::vector<int>& index,
                                            std::vector<double>& value) {
  if (count > kMaxRows) throw std::invalid_argument("SparseRhsSolve: too many nonzeros in the right-hand side");
  double* g = work_.data();
  seeds_.clear();
  for (int a = 0; a < count; ++a) {
    const int k = col_pos_[static_cast<std::size_t>(rows[a])];
    g[k] += values[a];
    seeds_.push_back(k);
  }
  upper_.transpose_reach(seeds_.data(), count, reach_);
  upper_.transpose_forward_on(g, reach_);
  take_reach(index, value);
}

void SparseRhsSolve::forward_dense(const double* b, double* f) const {
  for (int k = 0; k < n_; ++k) {
    const double v = b[row_perm_[static_cast<std::size_t>(k)]];
    f[k] = scaled_ ? v / row_scale_[static_cast<std::size_t>(k)] : v;
  }
  lower_.forward(f);
}

void SparseRhsSolve::backward_dense(double* f, double* x) const {
  upper_.backward(f);
  for (int k = 0; k < n_; ++k) x[col_perm_[static_cast<std::size_t>(k)]] = f[k];
}

void SparseRhsSolve::forward_dense_many(const double* b, double* f, int m) const {
  for (int k = 0; k < n_; ++k) {
    const int row = row_perm_[static_cast<std::size_t>(k)];
    double* fk = f + static_cast<std::ptrdiff_t>(k) * m;
    for (int j = 0; j < m; ++j) {
      const double v = b[static_cast<std::ptrdiff_t>(j) * n_ + row];
      fk[j] = scaled_ ? v / row_scale_[static_cast<std::size_t>(k)] : v;
    }
  }
  lower_.forward_many(f, m);
}

void SparseRhsSolve::backward_dense_many(double* f, double* x, int m) const {
  upper_.backward_many(f, m);
  for (int k = 0; k < n_; ++k) {
    const int column = col_perm_[static_cast<std::size_t>(k)];
    const double* fk = f + static_cast<std::ptrdiff_t>(k) * m;
    for (int j = 0; j < m; ++j) x[static_cast<std::ptrdiff_t>(j) * n_ + column] = fk[j];
  }
}

}  // namespace staircase::sem
