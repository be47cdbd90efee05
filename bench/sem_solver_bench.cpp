// Micro-benchmarks of the sparse LU candidates for the SEM tangent K (non-symmetric: sliding
// contacts and geometric terms): factorization and one solve, on the network of a prepared 2D
// sample. The sample is STAIRCASE_SEM_SAMPLE, by default out/sem-bench/prepared-1024/final.sample
// (bench/sem_bench.sh prepares it). The choice of the path follower rests on these figures (docs/performance.md).
#include <benchmark/benchmark.h>

#include <Eigen/KLUSupport>
#include <Eigen/SparseLU>
#include <Eigen/UmfPackSupport>
#include <cholmod.h>
#include <klu.h>

#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>

#include "staircase/dynamics/forces.hpp"
#include "staircase/io/sample_file.hpp"
#include "staircase/sem/contact_network.hpp"
#include "staircase/sem/stiffness_matrix.hpp"

using namespace staircase;

namespace {

// The tangent of the sample's network with every sliding-free contact sticking, plus a few percent
// of contacts sliding (non-associated), as along a path. STAIRCASE_SEM_DIM=3: a 3D periodic sample,
// the network of the 3D triaxial path (normal strains as DOFs, one translation pinned).
template <int D>
std::unique_ptr<Eigen::SparseMatrix<double>> tangent_of(const std::filesystem::path& path) {
  auto s = io::load_sample<D>(path);
  io::resume(s);
  if (D == 2) s.contact.friction_coefficient = 0.25;
  for (int a = 0; a < D; ++a) s.cell.driver[a].control = geometry::AxisControl::stress;
  dynamics::evaluate_forces(s);
  sem::NetworkOptions options;
  if (D == 3) {
    options.strain_dofs = true;
    options.shear_strain_dofs = false;
    options.pin_translation = true;
  }
  auto net = sem::build_network(s, options);
  for (std::size_t c = 0; c < net.size(); c += 20) {
    net.status[c] = sem::ContactStatus::sliding;
    net.slide_sign[c] = 1.0;
  }
  const double p = s.cell.driver[0].target_stress;
  auto k = std::make_unique<Eigen::SparseMatrix<double>>(sem::assemble_stiffness(s, net, {}, Vec<D>(Vec<D>::Constant(p))));
  k->makeCompressed();
  return k;
}

const Eigen::SparseMatrix<double>* sample_tangent() {
  static std::unique_ptr<Eigen::SparseMatrix<double>> k;
  if (k) return k.get();
  const char* env = std::getenv("STAIRCASE_SEM_SAMPLE");
  const std::filesystem::path path = env ? env : "out/sem-bench/prepared-1024/final.sample";
  if (!std::filesystem::exists(path)) return nullptr;
  const char* dim = std::getenv("STAIRCASE_SEM_DIM");
  k = dim && std::string(dim) == "3" ? tangent_of<3>(path) : tangent_of<2>(path);
  return k.get();
}

template <class Solver>
void factorize(benchmark::State& state) {
  const auto* k = sample_tangent();
  if (!k) return state.SkipWithError("no sample: run bench/sem_bench.sh first or set STAIRCASE_SEM_SAMPLE");
  Solver solver;
  solver.analyzePattern(*k);
  for (auto _ : state) {
    solver.factorize(*k);
    benchmark::DoNotOptimize(solver.info());
  }
  state.counters["dofs"] = static_cast<double>(k->rows());
}

template <class Solver>
void solve(benchmark::State& state) {
  const auto* k = sample_tangent();
  if (!k) return state.SkipWithError("no sample: run bench/sem_bench.sh first or set STAIRCASE_SEM_SAMPLE");
  Solver solver;
  solver.compute(*k);
  const Eigen::VectorXd b = Eigen::VectorXd::Ones(k->rows());
  Eigen::VectorXd x;
  for (auto _ : state) {
    x = solver.solve(b);
    benchmark::DoNotOptimize(x.data());
  }
}

// KLU on a nested-dissection ordering (METIS, through CHOLMOD, of the pattern of K + K^T) given to
// klu_analyze_given, against KLU's own AMD: in 3D the fill of AMD makes the factors nearly dense.
struct KluMetis {
  klu_common common;
  klu_symbolic* symbolic = nullptr;
  klu_numeric* numeric = nullptr;
  Eigen::SparseMatrix<double> a;
  KluMetis() { klu_defaults(&common); }
  ~KluMetis() {
    if (numeric) klu_free_numeric(&numeric, &common);
    if (symbolic) klu_free_symbolic(&symbolic, &common);
  }
  void analyzePattern(const Eigen::SparseMatrix<double>& k) {
    a = k;
    a.makeCompressed();
    Eigen::SparseMatrix<double> sym = Eigen::SparseMatrix<double>(k.transpose()) + k;
    sym.makeCompressed();
    cholmod_common cc;
    cholmod_start(&cc);
    cholmod_sparse view{};
    view.nrow = view.ncol = static_cast<std::size_t>(sym.rows());
    view.nzmax = static_cast<std::size_t>(sym.nonZeros());
    view.p = sym.outerIndexPtr();
    view.i = sym.innerIndexPtr();
    view.x = sym.valuePtr();
    view.stype = 1;  // the upper part, symmetric
    view.itype = CHOLMOD_INT;
    view.xtype = CHOLMOD_REAL;
    view.dtype = CHOLMOD_DOUBLE;
    view.sorted = 1;
    view.packed = 1;
    std::vector<int> perm(static_cast<std::size_t>(sym.rows()));
    cholmod_metis(&view, nullptr, 0, 1, perm.data(), &cc);
    cholmod_finish(&cc);
    symbolic = klu_analyze_given(static_cast<int>(a.rows()), a.outerIndexPtr(), a.innerIndexPtr(), perm.data(),
                                 perm.data(), &common);
  }
  void factorize(const Eigen::SparseMatrix<double>&) {
    if (numeric) klu_free_numeric(&numeric, &common);
    numeric = klu_factor(a.outerIndexPtr(), a.innerIndexPtr(), a.valuePtr(), symbolic, &common);
  }
  void compute(const Eigen::SparseMatrix<double>& k) {
    analyzePattern(k);
    factorize(k);
  }
  Eigen::VectorXd solve(const Eigen::VectorXd& b) {
    Eigen::VectorXd x = b;
    klu_solve(symbolic, numeric, static_cast<int>(x.size()), 1, x.data(), &common);
    return x;
  }
  int info() const { return common.status; }
};

using SparseLuColamd = Eigen::SparseLU<Eigen::SparseMatrix<double>, Eigen::COLAMDOrdering<int>>;
using SparseLuAmd = Eigen::SparseLU<Eigen::SparseMatrix<double>, Eigen::AMDOrdering<int>>;
using Umfpack = Eigen::UmfPackLU<Eigen::SparseMatrix<double>>;
using Klu = Eigen::KLU<Eigen::SparseMatrix<double>>;

}  // namespace

BENCHMARK(factorize<SparseLuColamd>)->Unit(benchmark::kMillisecond);
BENCHMARK(factorize<SparseLuAmd>)->Unit(benchmark::kMillisecond);
BENCHMARK(factorize<Umfpack>)->Unit(benchmark::kMillisecond);
BENCHMARK(factorize<Klu>)->Unit(benchmark::kMillisecond);
BENCHMARK(factorize<KluMetis>)->Unit(benchmark::kMillisecond);
BENCHMARK(solve<SparseLuColamd>)->Unit(benchmark::kMicrosecond);
BENCHMARK(solve<SparseLuAmd>)->Unit(benchmark::kMicrosecond);
BENCHMARK(solve<Umfpack>)->Unit(benchmark::kMicrosecond);
BENCHMARK(solve<Klu>)->Unit(benchmark::kMicrosecond);
BENCHMARK(solve<KluMetis>)->Unit(benchmark::kMicrosecond);
