// The correlation length of the non-affine displacement field (theory 13.4) recovered from a synthetic
// field whose correlation is known in closed form.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "staircase/analysis/displacement_field.hpp"
#include "test_seed.hpp"

namespace staircase {
namespace {

state::System<2> box(double size) {
  state::System<2> s;
  s.cell.h = Mat<2>::Identity() * size;
  s.cell.boundary.fill(geometry::AxisBoundary::walls);
  return s;
}

// u(x) = sqrt(2/M) sum_m e_m cos(k_m . x + phi_m), e_m random unit vectors, phi_m random phases and
// |k_m| the quantiles (m + 1/2)/M of the radial distribution of the 2D spectral density of
// exp(-r / l), F(k) = 1 - (1 + k^2 l^2)^(-1/2): then C(r) = (1/M) sum_m J0(k_m r) -> exp(-r / l).
// What is left is the noise of one realization in a finite box, (L / l)^2 = 3600 correlation
// areas: over seeds 1..8 and 11 both lengths scattered by up to 12 % (a Gaussian C of the same l
// would give 1.4 l and 0.7 l, a factor-2 error in r twice or half).
TEST(DisplacementField, CorrelationLengthOfASyntheticExponentialField) {
  const double l = 1.0, size = 60.0;
  auto s = box(size);
  std::mt19937_64 rng(scenarios::test_seed(11));
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int k = 0; k < 3000; ++k) s.particles.add(Vec<2>(size * unit(rng), size * unit(rng)), 0.25, 1.0);
  const int modes = 3000;
  std::vector<Vec<2>> u(s.particles.size(), Vec<2>::Zero());
  for (int m = 0; m < modes; ++m) {
    const double quantile = (m + 0.5) / modes;
    const double magnitude = std::sqrt(1.0 / std::pow(1.0 - quantile, 2) - 1.0) / l;
    const double angle = 2.0 * std::numbers::pi * unit(rng), direction = 2.0 * std::numbers::pi * unit(rng);
    const Vec<2> k = magnitude * Vec<2>(std::cos(angle), std::sin(angle));
    const Vec<2> e(std::cos(direction), std::sin(direction));
    const double phase = 2.0 * std::numbers::pi * unit(rng);
    for (std::size_t g = 0; g < u.size(); ++g)
      u[g] += std::sqrt(2.0 / modes) * e * std::cos(k.dot(s.particles.position(g)) + phase);
  }
  const auto c = analysis::vector_correlation(s, u, 0.125, 8.0);
  RecordProperty("length", std::to_string(c.length));
  RecordProperty("length_1e", std::to_string(c.length_1e));
  EXPECT_NEAR(c.length / l, 1.0, 0.15);
  EXPECT_NEAR(c.length_1e / l, 1.0, 0.15);
  // Beyond a few lengths the field is uncorrelated.
  EXPECT_LT(std::abs(c.value.back()), 0.1);
}

}  // namespace
}  // namespace staircase
