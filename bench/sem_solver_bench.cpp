// Micro-benchmarks of the sparse LU candidates for the SEM tangent K (non-symmetric: sliding
// contacts and geometric terms): factorization and one solve, on the network of a prepared 2D
// sample. The sample is STAIRCASE_SEM_SAMPLE, by default out/sem-bench/prepared-1024/final.sample
// (bench/sem_bench.sh prepares it). The choice of the path follower rests on these figures (docs/performance.md).
#include <benchmark/benchmark.h>

#include <Eigen/KLUSupport>
#include <Eigen/SparseLU>
#include <Eigen/UmfPackSupport>

#include <cstdlib>
#include <filesystem>
#include <memory>

#include "staircase/dynamics/forces.hpp"
#include "staircase/io/sample_file.hpp"
#include "staircase/sem/contact_network.hpp"
#include "staircase/sem/stiffness_matrix.hpp"

using namespace staircase;

namespace {

// The tangent of the sample's network with every sliding-free contact sticking, plus a few percent
// of contacts sliding (non-associated), as along a path.
const Eigen::SparseMatrix<double>* sample_tangent() {
  static std::unique_ptr<Eigen::SparseMatrix<double>> k;
  if (k) return k.get();
  const char* env = std::getenv("STAIRCASE_SEM_SAMPLE");
  const std::filesystem::path path = env ? env : "out/sem-bench/prepared-1024/final.sample";
  if (!std::filesystem::exists(path)) return nullptr;
  auto s = io::load_sample<2>(path);
  io::resume(s);
  s.contact.friction_coefficient = 0.25;
  for (int a = 0; a < 2; ++a) s.cell.driver[a].control = geometry::AxisControl::stress;
  dynamics::evaluate_forces(s);
  auto net = sem::build_network(s);
  for (std::size_t c = 0; c < net.size(); c += 20) {
    net.status[c] = sem::ContactStatus::sliding;
    net.slide_sign[c] = 1.0;
  }
  const double p = s.cell.driver[0].target_stress;
  k = std::make_unique<Eigen::SparseMatrix<double>>(sem::assemble_stiffness(s, net, {}, Vec<2>(p, p)));
  k->makeCompressed();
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

using SparseLuColamd = Eigen::SparseLU<Eigen::SparseMatrix<double>, Eigen::COLAMDOrdering<int>>;
using SparseLuAmd = Eigen::SparseLU<Eigen::SparseMatrix<double>, Eigen::AMDOrdering<int>>;
using Umfpack = Eigen::UmfPackLU<Eigen::SparseMatrix<double>>;
using Klu = Eigen::KLU<Eigen::SparseMatrix<double>>;

}  // namespace

BENCHMARK(factorize<SparseLuColamd>)->Unit(benchmark::kMillisecond);
BENCHMARK(factorize<SparseLuAmd>)->Unit(benchmark::kMillisecond);
BENCHMARK(factorize<Umfpack>)->Unit(benchmark::kMillisecond);
BENCHMARK(factorize<Klu>)->Unit(benchmark::kMillisecond);
BENCHMARK(solve<SparseLuColamd>)->Unit(benchmark::kMicrosecond);
BENCHMARK(solve<SparseLuAmd>)->Unit(benchmark::kMicrosecond);
BENCHMARK(solve<Umfpack>)->Unit(benchmark::kMicrosecond);
BENCHMARK(solve<Klu>)->Unit(benchmark::kMicrosecond);
