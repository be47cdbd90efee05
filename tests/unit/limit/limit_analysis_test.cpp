// Limit analysis (theory 12; docs/validation.md 6.1) on hand-solvable networks: the LP's q_u against closed forms that
// follow from the friction angle, to 1e-8 relative. Every grain touches with the same small overlap
// e, so the geometry (normals, levers R - h/2) is exactly the one the derivations use.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "staircase/dynamics/integrator.hpp"
#include "staircase/limit/limit_analysis.hpp"

#include "walled_box.hpp"

namespace staircase {
namespace {

constexpr double kRadius = 0.5, kOverlap = 1e-4, kPressure = 1.0;

limit::LimitResult<2> solve(state::System<2>& s) {
  dynamics::prepare(s);  // finds the contacts and their (elastic) forces
  sem::NetworkOptions options;
  options.remove_rattlers = false;
  limit::LimitDef def;
  def.pressure = kPressure;
  return limit::limit_analysis<2>(s, sem::build_network(s, options), def);
}

// A disk wedged between the two lateral walls (width W = 2R - 2e) and pressed by the top wall,
// not touching the bottom one; frictional walls (mu_w), box height H.
// Forces on the disk (centre O): left wall (N_L, T_L) at (-R, 0), right wall (-N_R, T_R) at (R, 0),
// top wall (t, -N_top) at (0, R), all levers R (flat walls). Balance:
//   x: N_L - N_R + t = 0,   y: T_L + T_R = N_top,   moment: T_R - T_L - t = 0,
// with N_R = P H (the mobile lateral wall) and N_top = (P + q) W. For t >= 0, T_R <= mu_w N_R gives
// N_top = 2 T_R - t <= 2 mu_w N_R - t; for t = -s < 0, T_L <= mu_w N_L = mu_w (N_R + s) gives
// N_top = 2 T_L - s <= 2 mu_w N_R - (1 - 2 mu_w) s. With mu_w <= 1/2 the maximum is t = 0,
// T_L = T_R = mu_w P H: sigma_1 = 2 mu_w P H / W, so q_u / P = 2 mu_w H / W - 1.
TEST(LimitAnalysis, DiskWedgedBetweenFrictionalWalls) {
  for (double wall_mu : {0.1, 0.3, 0.45}) {
    const double width = 2.0 * (kRadius - kOverlap), height = 5.0;
    auto s = scenarios::frictional_walled_box(width, height, 0.0, wall_mu);
    s.particles.add(Vec<2>(0.5 * width, height - kRadius + kOverlap), kRadius, 1.0);
    const auto r = solve(s);
    ASSERT_EQ(r.status, limit::LimitStatus::optimal) << r.reason;
    const double expected = 2.0 * wall_mu * height / width - 1.0;
    EXPECT_NEAR(r.q_u / kPressure, expected, 1e-8 * std::abs(expected)) << "mu_w = " << wall_mu;
    EXPECT_LT(r.residual, 1e-9);
    EXPECT_EQ(r.limit_contacts, 2u);  // both lateral walls at the limit, the top one free of shear
  }
}

// A two-disk column: disk A in the bottom-left corner (fixed walls), disk B in the top-right corner
// (mobile walls), touching A along n = (cos a, sin a), a > 45 degrees; frictionless grains,
// frictional walls (mu_w). B: the grain force F n passes through its centre, so the moments of the
// wall shears T_top (at (0, R)) and T_side (at (R, 0)) cancel: T_top = T_side = T. Then
//   N_side = F cos a + T = P H,   N_top = F sin a + T = (P + q) W,
// so N_top = N_side + (N_side - T)(tan a - 1), largest for the smallest T: T = -mu_w N_side (the
// side wall binds, N_side < N_top). A, between fixed walls, reacts with T' = 0. Hence
//   q_u / P = (H / W) ((1 + mu_w) tan a - mu_w) - 1.
TEST(LimitAnalysis, TwoDiskColumnBetweenFrictionalWalls) {
  for (double wall_mu : {0.0, 0.2, 0.4}) {
    const double alpha = 60.0 * std::numbers::pi / 180.0;
    const Vec<2> a(kRadius - kOverlap, kRadius - kOverlap);
    const Vec<2> b = a + (2.0 * kRadius - kOverlap) * Vec<2>(std::cos(alpha), std::sin(alpha));
    const double width = b[0] + kRadius - kOverlap, height = b[1] + kRadius - kOverlap;
    auto s = scenarios::frictional_walled_box(width, height, 0.0, wall_mu);
    s.particles.add(a, kRadius, 1.0);
    s.particles.add(b, kRadius, 1.0);
    const auto r = solve(s);
    ASSERT_EQ(r.status, limit::LimitStatus::optimal) << r.reason;
    const double expected = height / width * ((1.0 + wall_mu) * std::tan(alpha) - wall_mu) - 1.0;
    EXPECT_NEAR(r.q_u / kPressure, expected, 1e-8 * expected) << "mu_w = " << wall_mu;
    EXPECT_LT(r.residual, 1e-9);
  }
}

// A symmetric rhombus: disks L, R (on the lateral walls), T, B (on the axial walls), each touching
// its two neighbours along branch vectors at a = 45 degrees to the horizontal; frictionless walls,
// grain friction mu = tan(phi). The network and load are symmetric under both mirrors, and the LP is
// convex, so the mirror average of an optimum is an optimum: q_u is reached by symmetric forces,
// F_N and F_T the same on the four contacts. T (its wall force passes through its centre): the
// vertical balance N_top = 2 (F_N sin a + F_T cos a); L: N_side = 2 (F_N cos a - F_T sin a). With
// F_T = F_N tan(psi), |psi| <= phi, N_top / N_side = tan(a + psi) <= tan(a + phi), so
//   q_u / P = (H / W) tan(a + phi) - 1   (= 2 mu / (1 - mu) for a = 45 degrees, H = W).
TEST(LimitAnalysis, SymmetricRhombusFollowsTheFrictionAngle) {
  for (double mu : {0.1, 0.25, 0.5}) {
    const double alpha = 0.25 * std::numbers::pi;
    const double d = (2.0 * kRadius - kOverlap) * std::cos(alpha);
    const double c = kRadius - kOverlap + d;
    const double side = 2.0 * c;
    auto s = scenarios::frictional_walled_box(side, side, mu, 0.0);
    s.particles.add(Vec<2>(c - d, c), kRadius, 1.0);
    s.particles.add(Vec<2>(c + d, c), kRadius, 1.0);
    s.particles.add(Vec<2>(c, c + d), kRadius, 1.0);
    s.particles.add(Vec<2>(c, c - d), kRadius, 1.0);
    const auto r = solve(s);
    ASSERT_EQ(r.status, limit::LimitStatus::optimal) << r.reason;
    const double expected = std::tan(alpha + std::atan(mu)) - 1.0;
    EXPECT_NEAR(expected, 2.0 * mu / (1.0 - mu), 1e-12);
    EXPECT_NEAR(r.q_u / kPressure, expected, 1e-8 * expected) << "mu = " << mu;
    EXPECT_LT(r.residual, 1e-9);
    EXPECT_GE(r.limit_contacts, 1u);
  }
}

// A disk touching both axial walls carries any axial load by itself: no limit.
TEST(LimitAnalysis, DirectColumnIsUnbounded) {
  const double side = 2.0 * (kRadius - kOverlap);
  auto s = scenarios::frictional_walled_box(side, side, 0.3, 0.0);
  s.particles.add(Vec<2>(0.5 * side, 0.5 * side), kRadius, 1.0);
  const auto r = solve(s);
  EXPECT_EQ(r.status, limit::LimitStatus::unbounded) << r.reason;
}

}  // namespace
}  // namespace staircase
