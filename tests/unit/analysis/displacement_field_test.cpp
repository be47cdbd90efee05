// Displacement fields (theory 13.4): the affine part of a homogeneous deformation is removed exactly,
// walls and periodic cells alike (the correlation length: tests/validation/analysis).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "staircase/analysis/displacement_field.hpp"

namespace staircase {
namespace {

state::System<2> box(double size, bool walls) {
  state::System<2> s;
  s.cell.h = Mat<2>::Identity() * size;
  s.cell.boundary.fill(walls ? geometry::AxisBoundary::walls : geometry::AxisBoundary::periodic);
  return s;
}

TEST(DisplacementField, AffineCompressionBetweenWallsLeavesNoFluctuation) {
  auto from = box(10.0, true);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int k = 0; k < 50; ++k) from.particles.add(Vec<2>(10.0 * unit(rng), 10.0 * unit(rng)), 0.3, 1.0);
  auto to = from;
  to.cell.h(0, 0) = 10.2;
  to.cell.h(1, 1) = 9.7;
  for (std::size_t k = 0; k < to.particles.size(); ++k) {
    to.particles.x[0][k] *= 1.02;
    to.particles.x[1][k] *= 0.97;
  }
  const auto f = analysis::displacement_field(from, to);
  EXPECT_LT(f.rms_non_affine, 1e-12);
  EXPECT_NEAR(f.displacement[7][1], -0.03 * from.particles.x[1][7], 1e-12);
  EXPECT_GT(f.rms_affine, 0.01);
}

// Periodic cell sheared and compressed, with a known fluctuation on every grain, some of which
// carry the grain across the boundary (it comes back wrapped); the ids are shuffled.
TEST(DisplacementField, PeriodicShearRecoversTheFluctuation) {
  auto from = box(8.0, false);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int k = 0; k < 40; ++k) from.particles.add(Vec<2>(8.0 * unit(rng), 8.0 * unit(rng)), 0.3, 1.0);
  Mat<2> f;
  f << 0.99, 0.02, 0.0, 1.01;
  auto to = from;
  to.cell.h = f * from.cell.h;
  std::vector<Vec<2>> fluctuation;
  Vec<2> mean = Vec<2>::Zero();
  for (std::size_t k = 0; k < to.particles.size(); ++k) {
    fluctuation.emplace_back(0.4 * (unit(rng) - 0.5), 0.4 * (unit(rng) - 0.5));
    mean += fluctuation.back() / 40.0;
  }
  // Reversed order, positions wrapped into [0, H).
  to.particles = {};
  for (int k = 39; k >= 0; --k) {
    Vec<2> x = f * from.particles.position(k) + fluctuation[k];
    Vec<2> s = to.cell.h.inverse() * x;
    for (int a = 0; a < 2; ++a) s[a] -= std::floor(s[a]);
    to.particles.add(to.cell.h * s, 0.3, 1.0);
    to.particles.id.back() = from.particles.id[k];
  }
  const auto field = analysis::displacement_field(from, to);
  for (int k = 0; k < 40; ++k) {
    const std::size_t at = 39 - k;
    EXPECT_NEAR((field.non_affine[at] - (fluctuation[k] - mean)).norm(), 0.0, 1e-12) << k;
  }
}

}  // namespace
}  // namespace staircase
