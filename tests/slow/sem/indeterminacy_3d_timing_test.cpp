// Timing of the force indeterminacy count of the 3D periodic packing bench/data/pack3d_N4000.data
// (4000 glass beads, mu = 0.3): SuiteSparseQR with each fill-reducing ordering it offers.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include <SuiteSparseQR.hpp>

#include "staircase/dynamics/forces.hpp"
#include "staircase/dynamics/integrator.hpp"
#include "staircase/io/config.hpp"
#include "staircase/io/system_builder.hpp"
#include "staircase/sem/indeterminacy.hpp"

namespace staircase {
namespace {

TEST(Indeterminacy3dTiming, Orderings) {
  const auto config = io::Config::from_file(std::string(STAIRCASE_SOURCE_DIR) + "/examples/measure.toml");
  auto s = io::build_system<3>(config);
  dynamics::prepare(s);
  const auto net = sem::build_network(s);
  auto h = sem::equilibrium_matrix(s, net);
  std::printf("H^T %ld x %ld, nnz %ld\n", h.transpose.rows(), h.transpose.cols(), h.transpose.nonZeros());
  const char* which = std::getenv("ORDERINGS");
  for (int ordering : {SPQR_ORDERING_METIS, SPQR_ORDERING_CHOLMOD, SPQR_ORDERING_AMD, SPQR_ORDERING_BEST}) {
    if (which && !std::strchr(which, '0' + ordering)) continue;
    auto a = h.transpose;
    const auto t0 = std::chrono::steady_clock::now();
    const long long rank = sem::sparse_rank(a, 1e-9, ordering);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("ordering %d: rank %lld, h = %lld, %.2f s\n", ordering, rank, h.transpose.rows() - rank, seconds);
  }
}

}  // namespace
}  // namespace staircase
