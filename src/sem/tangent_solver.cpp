#include "staircase/sem/tangent_solver.hpp"

#include <algorithm>
#include <array>
#include <limits>

#include <umfpack.h>

namespace staircase::sem {
namespace {

// Singular values of a block change below this fraction of its largest are rounding.
constexpr double kRankTolerance = 1e-13;
// Reciprocal condition number of the capacitance matrix below which the updated K is singular.
constexpr double kSingularCapacitance = 1e-13;

// sum_q value[q] dense[index[q] stride]: a sparse column (w or g of the implicit form) against a
// full one (entry k at dense[k stride]).
double sparse_dot(const std::vector<int>& index, const std::vector<double>& value, const double* dense, int stride = 1) {
  double sum = 0.0;
  for (std::size_t q = 0; q < index.size(); ++q) sum += value[q] * dense[static_cast<std::ptrdiff_t>(index[q]) * stride];
  return sum;
}

// Right-hand sides per pass of solve_many: the block of the passes (n times this many doubles) stays
// in cache while the factors stream once.
constexpr Eigen::Index kSolveBlock = 32;

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

void TangentSolver::base_solve(Eigen::VectorXd& x) {
  // The explicit form's solve: only without supernodal factors (see implicit()), which UMFPACK's
  // always give where the factorization succeeded.
  if (method_ == Method::multifrontal || !numeric_) {
    x.setConstant(std::numeric_limits<double>::quiet_NaN());
    return;
  }
  klu_solve(symbolic_, numeric_, static_cast<int>(size_), 1, x.data(), &common_);
}

double TangentSolver::SparseColumn::dot(const double* x) const {
  double sum = 0.0;
  for (std::size_t k = 0; k < dof.size(); ++k) sum += value[k] * x[dof[k]];
  return sum;
}

TangentSolver::TangentSolver(Method method) : method_(method) {
  klu_defaults(&common_);
  if (method_ == Method::multifrontal) {
    umfpack_control_.resize(UMFPACK_CONTROL);
    umfpack_di_defaults(umfpack_control_.data());
  }
}

TangentSolver::~TangentSolver() {
  if (umfpack_symbolic_) umfpack_di_free_symbolic(&umfpack_symbolic_);
  free_numeric();
  if (previous_.numeric) klu_free_numeric(&previous_.numeric, &common_);
  if (symbolic_) klu_free_symbolic(&symbolic_, &common_);
}

void TangentSolver::free_numeric() {
  if (numeric_) klu_free_numeric(&numeric_, &common_);
  numeric_ = nullptr;
}

bool TangentSolver::fresh_factor(const Eigen::SparseMatrix<double>& k0) {
  sparse_.clear();
  free_numeric();
  numeric_ = klu_factor(const_cast<int*>(k0.outerIndexPtr()), const_cast<int*>(k0.innerIndexPtr()),
                        const_cast<double*>(k0.valuePtr()), symbolic_, &common_);
  if (!numeric_) return false;
  diagonal_pivots_ = true;
  for (Eigen::Index k = 0; k < size_ && diagonal_pivots_; ++k) diagonal_pivots_ = numeric_->Pnum[k] == symbolic_->P[k];
  return common_.status == KLU_OK;
}

bool TangentSolver::pivots_still_chosen() {
  // klu_factor takes the diagonal entry x_k of the eliminated column as pivot when
  // |x_k| >= tol max_i |x_i| over the rows not yet pivotal, and L(i, k) = x_i / x_k: the test holds
  // iff |L(i, k)| <= 1 / tol. A small margin leaves the ties to a fresh factorization.
  return sparse_.extract(numeric_, symbolic_, &common_) && sparse_.largest_multiplier() <= (1.0 - 1e-9) / common_.tol;
}

void TangentSolver::swap_previous() {
  std::swap(numeric_, previous_.numeric);
  std::swap(diagonal_pivots_, previous_.diagonal_pivots);
  std::swap(ok_, previous_.ok);
  std::swap(sparse_, previous_.sparse);
  std::swap(values_, previous_.values);
  std::swap(unit_dof_, previous_.unit_dof);
  std::swap(unit_solution_, previous_.unit_solution);
  std::swap(unit_forward_, previous_.unit_forward);
}

bool TangentSolver::factorize(const Eigen::SparseMatrix<double>& k0_in, bool same_pattern) {
  const auto start = std::chrono::steady_clock::now();
  Eigen::SparseMatrix<double> compressed;
  const Eigen::SparseMatrix<double>* k0 = &k0_in;
  if (!k0_in.isCompressed()) {
    compressed = k0_in;
    compressed.makeCompressed();
    k0 = &compressed;
  }
  const bool analyzed = method_ == Method::multifrontal ? umfpack_symbolic_ != nullptr : symbolic_ != nullptr;
  const bool keep_analysis = same_pattern && analyzed && k0->rows() == size_;
  const double* values = k0->valuePtr();
  const std::size_t entries = static_cast<std::size_t>(k0->nonZeros());
  v_columns_.clear();
  implicit_columns_.clear();
  capacitance_.resize(0, 0);
  if (keep_analysis && has_previous() && previous_.ok && previous_.values.size() == entries &&
      std::equal(values, values + entries, previous_.values.begin())) {
    swap_previous();  // K0 is the previous one: its factors, and its K0^-1 e_unit
    ++factorizations_;
    ++reuses_;
    factor_seconds_ += seconds_since(start);
    return true;
  }
  if (method_ == Method::multifrontal) {
    const bool ok = multifrontal_factor(*k0, keep_analysis);
    ++factorizations_;
    ok_ = ok;
    values_.assign(values, values + entries);
    unit_dof_ = -1;
    factor_seconds_ += seconds_since(start);
    return ok;
  }
  // The current factors are kept, unless the previous numeric object pivoted off the diagonal and
  // the current one did not: the current one then takes the refactorization.
  if (keep_analysis && (!previous_.numeric || previous_.diagonal_pivots || !(numeric_ && diagonal_pivots_))) swap_previous();
  bool ok = false;
  sparse_.clear();
  if (!keep_analysis) {
    if (previous_.numeric) klu_free_numeric(&previous_.numeric, &common_);
    previous_.ok = false;
    free_numeric();
    if (symbolic_) klu_free_symbolic(&symbolic_, &common_);
    size_ = k0->rows();
    symbolic_ = klu_analyze(static_cast<int>(size_), const_cast<int*>(k0->outerIndexPtr()),
                            const_cast<int*>(k0->innerIndexPtr()), &common_);
    ok = symbolic_ && fresh_factor(*k0);
  } else if (numeric_ && diagonal_pivots_ &&
             klu_refactor(const_cast<int*>(k0->outerIndexPtr()), const_cast<int*>(k0->innerIndexPtr()),
                          const_cast<double*>(k0->valuePtr()), symbolic_, numeric_, &common_) &&
             common_.status == KLU_OK && pivots_still_chosen()) {
    ok = true;
    ++refactorizations_;
  } else {
    ok = fresh_factor(*k0);
  }
  ++factorizations_;
  if (!sparse_.ready() && ok) sparse_.extract(numeric_, symbolic_, &common_);
  ok_ = ok;
  values_.assign(values, values + entries);
  unit_dof_ = -1;
  if (z_.rows() != size_) z_.resize(size_, 0);  // the columns in use are the first rank() ones
  factor_seconds_ += seconds_since(start);
  return ok;
}

bool TangentSolver::has_previous() const {
  return method_ == Method::multifrontal ? previous_.sparse.ready() : previous_.numeric != nullptr;
}

bool TangentSolver::multifrontal_factor(const Eigen::SparseMatrix<double>& k0, bool keep_analysis) {
  // The current factors become the previous ones (taken back where K0 returns to them), and the
  // storage of the previous ones takes the new factors.
  if (keep_analysis) {
    swap_previous();
  } else {
    previous_.ok = false;
    previous_.sparse.clear();
    if (umfpack_symbolic_) umfpack_di_free_symbolic(&umfpack_symbolic_);
    size_ = k0.rows();
    if (umfpack_di_symbolic(static_cast<int>(size_), static_cast<int>(size_), k0.outerIndexPtr(), k0.innerIndexPtr(),
                            k0.valuePtr(), &umfpack_symbolic_, umfpack_control_.data(), nullptr) != UMFPACK_OK) {
      umfpack_symbolic_ = nullptr;
      sparse_.clear();
      return false;
    }
  }
  sparse_.clear();
  void* numeric = nullptr;
  // A singular K0 is UMFPACK's warning, not an error: it is a failed factorization here.
  const int status = umfpack_di_numeric(k0.outerIndexPtr(), k0.innerIndexPtr(), k0.valuePtr(), umfpack_symbolic_, &numeric,
                                        umfpack_control_.data(), nullptr);
  const bool ok = status == UMFPACK_OK && sparse_.extract_umfpack(numeric);
  if (numeric) umfpack_di_free_numeric(&numeric);
  if (!ok) sparse_.clear();
  if (z_.rows() != size_) z_.resize(size_, 0);
  return ok;
}

bool TangentSolver::update(const int* dofs, int count, const Eigen::MatrixXd& block) {
  const auto start = std::chrono::steady_clock::now();
  if (!implicit() && !numeric_) return false;  // no factors: a failed factorization
  // B = W S X^T: the change is sum_i (P W_i s_i)(P X_i)^T, one rank per singular value kept.
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(block, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::VectorXd& sigma = svd.singularValues();
  if (sigma.size() == 0 || !(sigma[0] > 0.0)) return true;
  const Eigen::Index before = static_cast<Eigen::Index>(v_columns_.size());
  for (Eigen::Index i = 0; i < sigma.size() && sigma[i] > kRankTolerance * sigma[0]; ++i) {
    SparseColumn v;
    std::array<double, SparseRhsSolve::kMaxRows> u;  // the column of U, P W_i s_i, on dofs
    for (int a = 0; a < count; ++a) {
      v.dof.push_back(dofs[a]);
      v.value.push_back(svd.matrixV()(a, i));
      u[static_cast<std::size_t>(a)] = svd.matrixU()(a, i) * sigma[i];
    }
    if (implicit()) {
      ImplicitColumn c;
      sparse_.forward_sparse(dofs, u.data(), count, c.w_index, c.w_value);
      sparse_.upper_transpose_sparse(v.dof.data(), v.value.data(), count, c.g_index, c.g_value);
      v_columns_.push_back(std::move(v));
      implicit_columns_.push_back(std::move(c));
      ++solves_;
      continue;
    }
    v_columns_.push_back(std::move(v));
    const Eigen::Index column = static_cast<Eigen::Index>(v_columns_.size()) - 1;
    if (column >= z_.cols()) z_.conservativeResize(size_, std::max<Eigen::Index>(16, 2 * z_.cols()));  // room ahead: no copy per rank
    double* z = z_.col(column).data();
    Eigen::Map<Eigen::VectorXd> zc(z, size_);
    zc.setZero();
    for (int a = 0; a < count; ++a) zc[dofs[a]] += u[static_cast<std::size_t>(a)];
    klu_solve(symbolic_, numeric_, static_cast<int>(size_), 1, z, &common_);
    ++solves_;
  }
  const Eigen::Index r = static_cast<Eigen::Index>(v_columns_.size());
  capacitance_.conservativeResize(r, r);
  if (implicit()) {
    // C(i, j) = [i == j] + g_i . w_j for the new rows and columns, each new w_j (then g_i) spread
    // on a dense scratch once.
    if (dense_.size() != static_cast<std::size_t>(size_)) dense_.assign(static_cast<std::size_t>(size_), 0.0);
    auto spread = [&](const std::vector<int>& index, const std::vector<double>& value) {
      for (std::size_t q = 0; q < index.size(); ++q) dense_[static_cast<std::size_t>(index[q])] = value[q];
    };
    auto clear = [&](const std::vector<int>& index) {
      for (int k : index) dense_[static_cast<std::size_t>(k)] = 0.0;
    };
    for (Eigen::Index j = before; j < r; ++j) {  // new columns, every row
      const auto& cj = implicit_columns_[static_cast<std::size_t>(j)];
      spread(cj.w_index, cj.w_value);
      for (Eigen::Index i = 0; i < r; ++i) {
        const auto& ci = implicit_columns_[static_cast<std::size_t>(i)];
        capacitance_(i, j) = (i == j) + sparse_dot(ci.g_index, ci.g_value, dense_.data());
      }
      clear(cj.w_index);
    }
    for (Eigen::Index i = before; i < r; ++i) {  // new rows, the old columns
      const auto& ci = implicit_columns_[static_cast<std::size_t>(i)];
      spread(ci.g_index, ci.g_value);
      for (Eigen::Index j = 0; j < before; ++j) {
        const auto& cj = implicit_columns_[static_cast<std::size_t>(j)];
        capacitance_(i, j) = sparse_dot(cj.w_index, cj.w_value, dense_.data());
      }
      clear(ci.g_index);
    }
    solve_seconds_ += seconds_since(start);
    return refresh_capacitance();
  }
  for (Eigen::Index i = 0; i < r; ++i)
    for (Eigen::Index j = (i < before ? before : 0); j < r; ++j) capacitance_(i, j) = (i == j) + v_columns_[i].dot(z_.col(j).data());
  solve_seconds_ += seconds_since(start);
  return refresh_capacitance();
}

void TangentSolver::drop_updates() {
  v_columns_.clear();
  implicit_columns_.clear();
  capacitance_.resize(0, 0);
}

bool TangentSolver::refresh_capacitance() {
  if (capacitance_.rows() == 0) return true;
  capacitance_lu_.compute(capacitance_);
  return capacitance_lu_.rcond() > kSingularCapacitance;
}

void TangentSolver::implicit_correction(double* f, int stride) const {
  if (implicit_columns_.empty()) return;
  const Eigen::Index r = static_cast<Eigen::Index>(implicit_columns_.size());
  Eigen::VectorXd t(r);
  for (Eigen::Index i = 0; i < r; ++i) {
    const auto& c = implicit_columns_[static_cast<std::size_t>(i)];
    t[i] = sparse_dot(c.g_index, c.g_value, f, stride);
  }
  const Eigen::VectorXd s = capacitance_lu_.solve(t);
  for (Eigen::Index j = 0; j < r; ++j) {
    const auto& c = implicit_columns_[static_cast<std::size_t>(j)];
    for (std::size_t q = 0; q < c.w_index.size(); ++q)
      f[static_cast<std::ptrdiff_t>(c.w_index[q]) * stride] -= s[j] * c.w_value[q];
  }
}

Eigen::VectorXd TangentSolver::solve_unit(int dof, double scale) {
  const auto start = std::chrono::steady_clock::now();
  if (implicit()) {
    if (unit_dof_ != dof) {
      Eigen::VectorXd e = Eigen::VectorXd::Zero(size_);
      e[dof] = 1.0;
      unit_forward_.resize(size_);
      sparse_.forward_dense(e.data(), unit_forward_.data());
      Eigen::VectorXd f = unit_forward_;
      unit_solution_.resize(size_);
      sparse_.backward_dense(f.data(), unit_solution_.data());
      unit_dof_ = dof;
      ++solves_;
    }
    Eigen::VectorXd x;
    if (implicit_columns_.empty()) {
      x = scale * unit_solution_;
    } else {
      forward_work_ = scale * unit_forward_;
      implicit_correction(forward_work_.data());
      x.resize(size_);
      sparse_.backward_dense(forward_work_.data(), x.data());
      ++solves_;
    }
    solve_seconds_ += seconds_since(start);
    return x;
  }
  if (unit_dof_ != dof) {
    Eigen::VectorXd e = Eigen::VectorXd::Zero(size_);
    e[dof] = 1.0;
    base_solve(e);
    unit_solution_ = std::move(e);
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
  for (std::size_t i = 0; i < v_columns_.size(); ++i) t[static_cast<Eigen::Index>(i)] = v_columns_[i].dot(y.data());
  y.noalias() -= z_.leftCols(static_cast<Eigen::Index>(v_columns_.size())) * capacitance_lu_.solve(t);
}

Eigen::MatrixXd TangentSolver::solve_many(const Eigen::MatrixXd& b) {
  Eigen::MatrixXd x(size_, b.cols());
  if (!implicit()) {
    for (Eigen::Index j = 0; j < b.cols(); ++j) x.col(j) = solve(b.col(j));
    return x;
  }
  const auto start = std::chrono::steady_clock::now();
  std::vector<double> work;
  for (Eigen::Index j0 = 0; j0 < b.cols(); j0 += kSolveBlock) {
    const int m = static_cast<int>(std::min(kSolveBlock, b.cols() - j0));
    work.resize(static_cast<std::size_t>(size_) * static_cast<std::size_t>(m));
    sparse_.forward_dense_many(b.col(j0).data(), work.data(), m);
    for (int j = 0; j < m; ++j) implicit_correction(work.data() + j, m);
    sparse_.backward_dense_many(work.data(), x.col(j0).data(), m);
  }
  solves_ += b.cols();
  solve_seconds_ += seconds_since(start);
  return x;
}

Eigen::VectorXd TangentSolver::solve(const Eigen::VectorXd& b) {
  const auto start = std::chrono::steady_clock::now();
  if (implicit()) {
    forward_work_.resize(size_);
    sparse_.forward_dense(b.data(), forward_work_.data());
    implicit_correction(forward_work_.data());
    Eigen::VectorXd x(size_);
    sparse_.backward_dense(forward_work_.data(), x.data());
    ++solves_;
    solve_seconds_ += seconds_since(start);
    return x;
  }
  Eigen::VectorXd y = b;
  base_solve(y);
  ++solves_;
  apply_updates(y);
  solve_seconds_ += seconds_since(start);
  return y;
}

}  // namespace staircase::sem
