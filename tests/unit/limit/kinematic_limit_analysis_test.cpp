// The kinematic (upper-bound) limit analysis on the hand-solvable networks of limit_analysis_test.cpp:
// its least upper bound equals the closed forms of q_u that follow from the friction angle, and the
// static LP's optimum, to 1e-8 relative; where the closed form fixes it, the collapse mechanism too.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include <fmt/format.h>

#include "staircase/dynamics/integrator.hpp"
#include "staircase/limit/kinematic_limit_analysis.hpp"

#include "walled_box.hpp"

namespace staircase {
namespace {

constexpr double kRadius = 0.5, kOverlap = 1e-4, kPressure = 1.0;

// Both LPs on the network of every touching grain (no rattler removal), the load DOFs numbered.
struct BothBounds {
  sem::ContactNetwork<2> network;
  limit::LimitResult<2> statics;
  limit::KinematicLimitResult<2> kinematics;
};

BothBounds solve(state::System<2>& s) {
  dynamics::prepare(s);
  sem::NetworkOptions options;
  options.remove_rattlers = false;
  BothBounds b;
  b.network = sem::build_network(s, options);
  limit::complete_load_dofs(s, b.network);
  limit::LimitDef def;
  def.pressure = kPressure;
  b.statics = limit::limit_analysis<2>(s, b.network, def);
  b.kinematics = limit::kinematic_limit_analysis<2>(s, b.network, def);
  return b;
}

void expect_both(const BothBounds& b, double expected, const std::string& what) {
  ASSERT_EQ(b.statics.status, limit::LimitStatus::optimal) << b.statics.reason;
  ASSERT_EQ(b.kinematics.status, limit::LimitStatus::optimal) << b.kinematics.reason;
  EXPECT_NEAR(b.statics.q_u / kPressure, expected, 1e-8 * std::abs(expected)) << what;
  EXPECT_NEAR(b.kinematics.q_u / kPressure, expected, 1e-8 * std::abs(expected)) << what;
  EXPECT_LT(limit::duality_gap(b.statics, b.kinematics), 1e-8) << what;
  EXPECT_LT(b.kinematics.flow_violation, 1e-9) << what;
}

// The disk wedged between frictional lateral walls (static derivation in limit_analysis_test.cpp:
// q_u / P = 2 mu_w H / W - 1). Kinematics, axial wall at -1, lateral wall at U_0, disk (v, w), lever
// R: the top contact may only slide if it opens (du_n = -1 - v_y >= mu_w |v_x - R w|); the lateral
// ones, v_x >= mu_w |v_y - R w| and U_0 - v_x >= mu_w |v_y + R w|. Least U_0 = 2 mu_w, reached by
// v_y = -1, v_x = R w = mu_w / (1 - mu_w): the disk rolls down the fixed wall, sliding on both.
// The bound q / P = (H / W) U_0 - 1 is the static one.
TEST(KinematicLimitAnalysis, DiskWedgedBetweenFrictionalWalls) {
  for (double wall_mu : {0.1, 0.3, 0.45}) {
    const double width = 2.0 * (kRadius - kOverlap), height = 5.0;
    auto s = scenarios::frictional_walled_box(width, height, 0.0, wall_mu);
    s.particles.add(Vec<2>(0.5 * width, height - kRadius + kOverlap), kRadius, 1.0);
    const auto b = solve(s);
    expect_both(b, 2.0 * wall_mu * height / width - 1.0, fmt::format("mu_w = {}", wall_mu));
    const auto& u = b.kinematics.velocity;
    const auto& dofs = b.network.dofs;
    EXPECT_NEAR(u[dofs.wall[1]], -1.0, 1e-12);
    EXPECT_NEAR(u[dofs.wall[0]], 2.0 * wall_mu, 1e-8);
    EXPECT_NEAR(u[dofs.translation[0] + 1], -1.0, 1e-8);
    EXPECT_NEAR(u[dofs.translation[0]], wall_mu / (1.0 - wall_mu), 1e-8);
    EXPECT_EQ(b.kinematics.moving_contacts, 2u);  // the top contact neither opens nor slides
  }
}

// The two-disk column between frictional walls: q_u / P = (H / W) ((1 + mu_w) tan a - mu_w) - 1.
TEST(KinematicLimitAnalysis, TwoDiskColumnBetweenFrictionalWalls) {
  for (double wall_mu : {0.0, 0.2, 0.4}) {
    const double alpha = 60.0 * std::numbers::pi / 180.0;
    const Vec<2> a(kRadius - kOverlap, kRadius - kOverlap);
    const Vec<2> b = a + (2.0 * kRadius - kOverlap) * Vec<2>(std::cos(alpha), std::sin(alpha));
    const double width = b[0] + kRadius - kOverlap, height = b[1] + kRadius - kOverlap;
    auto s = scenarios::frictional_walled_box(width, height, 0.0, wall_mu);
    s.particles.add(a, kRadius, 1.0);
    s.particles.add(b, kRadius, 1.0);
    expect_both(solve(s), height / width * ((1.0 + wall_mu) * std::tan(alpha) - wall_mu) - 1.0,
                fmt::format("mu_w = {}", wall_mu));
  }
}

// The symmetric rhombus of frictional disks between frictionless walls: q_u / P = tan(a + phi) - 1
// with a = 45 degrees. Kinematically: the four contacts slide, dilating at the friction angle.
TEST(KinematicLimitAnalysis, SymmetricRhombusFollowsTheFrictionAngle) {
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
    expect_both(solve(s), std::tan(alpha + std::atan(mu)) - 1.0, fmt::format("mu = {}", mu));
  }
}

// A disk touching both axial walls: no admissible mechanism compresses them (the static LP is
// unbounded, its dual infeasible).
TEST(KinematicLimitAnalysis, DirectColumnHasNoMechanism) {
  const double side = 2.0 * (kRadius - kOverlap);
  auto s = scenarios::frictional_walled_box(side, side, 0.3, 0.0);
  s.particles.add(Vec<2>(0.5 * side, 0.5 * side), kRadius, 1.0);
  const auto b = solve(s);
  EXPECT_EQ(b.statics.status, limit::LimitStatus::unbounded) << b.statics.reason;
  EXPECT_EQ(b.kinematics.status, limit::LimitStatus::unbounded) << b.kinematics.reason;
  EXPECT_TRUE(std::isnan(limit::duality_gap(b.statics, b.kinematics)));
}

}  // namespace
}  // namespace staircase
