#include "staircase/sem/tangent_solver.hpp"

#include <algorithm>

namespace staircase::sem {
namespace {

// Singular values of a block change below this fraction of its largest are rounding.
constexpr double kRankTolerance = 1e-13;
// Reciprocal condition number of the capacitance matrix below which the updated K is singular.
constexpr double kSingularCapacitance = 1e-13;

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

double TangentSolver::SparseColumn::dot(const Eigen::VectorXd& x) const {
  double sum = 0.0;
  for (std::size_t k = 0; k < dof.size(); ++k) sum += value[k] * x[dof[k]];
  return sum;
}

bool TangentSolver::factorize(const Eigen::SparseMatrix<double>& k0, bool same_pattern) {
  const auto start = std::chrono::steady_clock::now();
  if (!same_pattern || !analyzed_ || k0.rows() != size_) {
    lu_.analyzePattern(k0);
    analyzed_ = true;
  }
  size_ = k0.rows();
  lu_.factorize(k0);
  ++factorizations_;
  unit_dof_ = -1;
  v_columns_.clear();
  if (z_.rows() != size_) z_.resize(size_, 0);  // the columns in use are the first rank() ones
  capacitance_.resize(0, 0);
  factor_seconds_ += seconds_since(start);
  return lu_.info() == Eigen::Success;
}

bool TangentSolver::update(const int* dofs, int count, const Eigen::MatrixXd& block) {
  const auto start = std::chrono::steady_clock::now();
  // B = W S X^T: the change is sum_i (P W_i s_i)(P X_i)^T, one rank per singular value kept.
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(block, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::VectorXd& sigma = svd.singularValues();
  if (sigma.size() == 0 || !(sigma[0] > 0.0)) return true;
  const Eigen::Index before = static_cast<Eigen::Index>(v_columns_.size());
  for (Eigen::Index i = 0; i < sigma.size() && sigma[i] > kRankTolerance * sigma[0]; ++i) {
    SparseColumn v;
    Eigen::VectorXd u = Eigen::VectorXd::Zero(size_);  // the column of U, P W_i s_i
    for (int a = 0; a < count; ++a) {
      v.dof.push_back(dofs[a]);
      v.value.push_back(svd.matrixV()(a, i));
      u[dofs[a]] += svd.matrixU()(a, i) * sigma[i];
    }
    v_columns_.push_back(std::move(v));
    const Eigen::Index column = static_cast<Eigen::Index>(v_columns_.size()) - 1;
    if (column >= z_.cols()) z_.conservativeResize(size_, std::max<Eigen::Index>(16, 2 * z_.cols()));  // room ahead: no copy per rank
    z_.col(column) = lu_.solve(u);
    ++solves_;
  }
  const Eigen::Index r = static_cast<Eigen::Index>(v_columns_.size());
  capacitance_.conservativeResize(r, r);
  for (Eigen::Index i = 0; i < r; ++i)
    for (Eigen::Index j = (i < before ? before : 0); j < r; ++j) capacitance_(i, j) = (i == j) + v_columns_[i].dot(z_.col(j));
  solve_seconds_ += seconds_since(start);
  return refresh_capacitance();
}

bool TangentSolver::refresh_capacitance() {
  if (capacitance_.rows() == 0) return true;
  capacitance_lu_.compute(capacitance_);
  return capacitance_lu_.rcond() > kSingularCapacitance;
}

Eigen::VectorXd TangentSolver::solve_unit(int dof, double scale) {
  const auto start = std::chrono::steady_clock::now();
  if (unit_dof_ != dof) {
    Eigen::VectorXd e = Eigen::VectorXd::Zero(size_);
    e[dof] = 1.0;
    unit_solution_ = lu_.solve(e);
    unit_dof_ = dof;
    ++solves_;
  }
  Eigen::VectorXd y = scale * unit_solution_;
  apply_updates(y);
  solve_seconds_ += seconds_since(start);
  return y;
}

void TangentSolver::apply_updates(Eigen::VectorXd& y) const {
  // Woodbury: (K0 + U V^T)^-1 b = y - Z C^-1 V^T y, with y = K0^-1 b, Z = K0^-1 U, C = I + V^T Z.
  if (v_columns_.empty()) return;
  Eigen::VectorXd t(static_cast<Eigen::Index>(v_columns_.size()));
  for (std::size_t i = 0; i < v_columns_.size(); ++i) t[static_cast<Eigen::Index>(i)] = v_columns_[i].dot(y);
  y.noalias() -= z_.leftCols(static_cast<Eigen::Index>(v_columns_.size())) * capacitance_lu_.solve(t);
}

Eigen::VectorXd TangentSolver::solve(const Eigen::VectorXd& b) {
  const auto start = std::chrono::steady_clock::now();
  Eigen::VectorXd y = lu_.solve(b);
  ++solves_;
  apply_updates(y);
  solve_seconds_ += seconds_since(start);
  return y;
}

}  // namespace staircase::sem
