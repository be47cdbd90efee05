// Timing of the force indeterminacy count of the 3D periodic packing bench/data/pack3d_N4000.data
// (4000 glass beads, mu = 0.3): SuiteSparseQR with several fill-reducing orderings, and for
// comparison the supernodal Cholesky of the Gram matrix H H^T. Measurements, not assertions (the
// rank is checked by the unit and validation tests); ORDERINGS=64g picks some (6 METIS, 4 CHOLMOD,
// 5 AMD, 8 best, g Gram). Measured (docs/performance.md, State variables): the dense kernels of
// the fronts dominate, so the BLAS matters more than the ordering.
#include <gtest/gtest.h>

#include <chrono>
#include <ctime>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include <Eigen/CholmodSupport>
#include <SuiteSparseQR.hpp>

#include "staircase/dynamics/forces.hpp"
#include "staircase/dynamics/integrator.hpp"
#include "staircase/experiment/system_builder.hpp"
#include "staircase/io/config.hpp"
#include "staircase/limit/indeterminacy.hpp"

namespace staircase {
namespace {

TEST(Indeterminacy3dTiming, Orderings) {
  const std::string source = STAIRCASE_SOURCE_DIR;
  const auto config = io::Config::from_file(source + "/examples/measure.toml",
                                            {"sample.from=" + source + "/bench/data/pack3d_N4000.data"});
  auto s = experiment::build_system<3>(config);
  dynamics::prepare(s);
  const auto net = sem::build_network(s);
  auto h = limit::equilibrium_matrix(s, net);
  std::printf("H^T %ld x %ld, nnz %ld\n", h.transpose.rows(), h.transpose.cols(), h.transpose.nonZeros());
  const char* which = std::getenv("ORDERINGS");
  for (int ordering : {SPQR_ORDERING_METIS, SPQR_ORDERING_CHOLMOD, SPQR_ORDERING_AMD, SPQR_ORDERING_BEST}) {
    if (which && !std::strchr(which, '0' + ordering)) continue;
    auto a = h.transpose;
    const auto t0 = std::chrono::steady_clock::now();
    const std::clock_t c0 = std::clock();
    const long long rank = limit::sparse_rank(a, 1e-9, ordering);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double cpu = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
    std::printf("ordering %d: rank %lld, h = %lld, %.2f s (processor %.2f s)\n", ordering, rank,
                h.transpose.rows() - rank, seconds, cpu);
    EXPECT_EQ(h.transpose.rows() - rank, 11193);  // the count of docs/performance.md
  }
  // The normal-equation form: the supernodal Cholesky of the Gram matrix H H^T (N_dof x N_dof),
  // positive definite when k = 0. Not rank-revealing by itself: timed for comparison.
  if (!which || std::strchr(which, 'g')) {
    const auto t0 = std::chrono::steady_clock::now();
    const std::clock_t c0 = std::clock();
    Eigen::SparseMatrix<double, Eigen::ColMajor, long> gram = h.transpose.transpose() * h.transpose;
    Eigen::CholmodSupernodalLLT<Eigen::SparseMatrix<double, Eigen::ColMajor, long>> llt(gram);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double cpu = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
    std::printf("Gram H H^T %ld x %ld, nnz %ld: Cholesky %s, %.2f s (processor %.2f s)\n", gram.rows(), gram.cols(),
                gram.nonZeros(), llt.info() == Eigen::Success ? "positive definite" : "failed", seconds, cpu);
  }
}

}  // namespace
}  // namespace staircase
