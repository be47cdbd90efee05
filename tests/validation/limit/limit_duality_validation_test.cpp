// The static and the kinematic limit analyses (docs/theory.md 12) on prepared samples: by LP
// duality the largest admissible deviator equals the least upper bound of the collapse mechanisms.
// Checked on small 2D packings between frictionless and frictional walls and on a 3D periodic cell
// (both pyramids), to 1e-7 relative; the 2D mechanism is checked from the positions alone (flow
// rule at every contact, the power balance of the loads, complementary slackness with the forces).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include <fmt/format.h>

#include "prepared_sample.hpp"
#include "staircase/experiment/protocol_config.hpp"
#include "staircase/io/config.hpp"
#include "staircase/experiment/system_builder.hpp"
#include "staircase/prep/protocol.hpp"
#include "staircase/limit/kinematic_limit_analysis.hpp"

namespace staircase {
namespace {

constexpr double kAgreement = 1e-7;

struct Sample2D {
  int n, seed;
  double wall_friction;
};

class LimitDuality2D : public ::testing::TestWithParam<Sample2D> {};

// The relative velocity of contact c's points (j's, or the wall's, against i's) from the grains'
// velocities and positions: du = v_j + w_j x (-l_j n) - v_i - w_i x (l_i n), 2D (w x r = w (-r_y, r_x)).
Vec<2> relative_velocity(const state::System<2>& s, const sem::ContactNetwork<2>& net, std::size_t c,
                         const Eigen::VectorXd& u) {
  const auto& p = s.particles;
  const auto& dofs = net.dofs;
  const auto i = net.grain_i[c];
  auto spin = [](double w, const Vec<2>& r) { return Vec<2>(-w * r[1], w * r[0]); };
  auto velocity = [&](std::uint32_t g) {
    const int tr = dofs.translation[g];
    return tr >= 0 ? Vec<2>(u[tr], u[tr + 1]) : Vec<2>::Zero().eval();
  };
  Vec<2> n, point_i, point_j = Vec<2>::Zero();
  if (net.is_wall(c)) {
    const int axis = net.wall[c] / 2;
    const bool upper = net.wall[c] % 2 == 1;
    n = Vec<2>::Unit(axis) * (upper ? 1.0 : -1.0);
    point_i = p.radius[i] * n;
    if (upper) point_j = u[dofs.wall[axis]] * Vec<2>::Unit(axis);  // the mobile wall's velocity
    return point_j - velocity(i) - spin(u[dofs.rotation[i]], point_i);
  }
  const auto j = net.grain_j[c];
  const Vec<2> l = p.position(j) - p.position(i);
  n = l.normalized();
  const double h = p.radius[i] + p.radius[j] - l.norm();
  point_i = (p.radius[i] - 0.5 * h) * n;
  point_j = -(p.radius[j] - 0.5 * h) * n;
  return velocity(j) + spin(u[dofs.rotation[j]], point_j) - velocity(i) - spin(u[dofs.rotation[i]], point_i);
}

TEST_P(LimitDuality2D, StaticAndKinematicOptimaAgree) {
  const Sample2D sample = GetParam();
  // Prepared between frictionless walls, then analysed with the walls' friction, as the CLI does for
  // sample.from with contact.wall_friction set: the same geometry, only the walls' cones differ.
  auto s = scenarios::prepared_sample<2>({fmt::format("sample.n={}", sample.n), fmt::format("sample.seed={}", sample.seed),
                        "contact.kappa=1e5"});
  s.contact.wall_friction_coefficient = sample.wall_friction;
  limit::LimitDef def;
  def.pressure = 1.0;
  const auto statics = limit::limit_analysis<2>(s, def);
  ASSERT_EQ(statics.status, limit::LimitStatus::optimal) << statics.reason;
  const auto kinematics = limit::kinematic_limit_analysis<2>(s, statics.network, def);
  ASSERT_EQ(kinematics.status, limit::LimitStatus::optimal) << kinematics.reason;
  std::printf("n %d seed %d mu_w %.2f: q_u / P static %.12f kinematic %.12f gap %.2e, LP %.3f s / %.3f s\n",
              sample.n, sample.seed, sample.wall_friction, statics.q_u, kinematics.q_u,
              limit::duality_gap(statics, kinematics), statics.solve_seconds, kinematics.solve_seconds);
  EXPECT_GT(statics.q_u, 0.0);
  EXPECT_NEAR(kinematics.q_u / statics.q_u, 1.0, kAgreement);
  EXPECT_LT(limit::duality_gap(statics, kinematics), kAgreement);

  // The mechanism, from the positions: admissible at every contact (du_n >= mu |du_t|), the power
  // of the loads P A_0 U_0 + (P + q_u) A_1 U_1 zero (axial wall at -1), and no contact force doing
  // work on it (F . du = 0: a force inside the cone only where the contact is fixed, F_T against
  // the slip and du_n = mu |du_t| where it slides).
  const auto& net = statics.network;
  const auto& u = kinematics.velocity;
  ASSERT_NEAR(u[net.dofs.wall[1]], -1.0, 1e-12);
  std::size_t sliding = 0;
  double largest_power = 0.0, force_scale = 0.0;
  for (std::size_t c = 0; c < net.size(); ++c) {
    const Vec<2> du = relative_velocity(s, net, c, u);
    const Vec<2>& f = statics.force[c];
    const Vec<2> n = net.is_wall(c)
                         ? Vec<2>(Vec<2>::Unit(net.wall[c] / 2) * (net.wall[c] % 2 == 1 ? 1.0 : -1.0))
                         : Vec<2>((s.particles.position(net.grain_j[c]) - s.particles.position(net.grain_i[c])).normalized());
    const Vec<2> t(-n[1], n[0]);
    EXPECT_GE(du.dot(n) - net.friction[c] * std::abs(du.dot(t)), -1e-9) << "contact " << c;
    if (du.norm() > 1e-7 && net.friction[c] > 0.0) ++sliding;
    largest_power = std::max(largest_power, std::abs(f.dot(du)));
    force_scale = std::max(force_scale, f.norm());
  }
  EXPECT_LT(largest_power, 1e-8 * force_scale);
  EXPECT_GT(sliding, 0u);
  const double load_power = s.cell.face_area(0) * u[net.dofs.wall[0]] - (1.0 + statics.q_u) * s.cell.face_area(1);
  EXPECT_NEAR(load_power / s.cell.face_area(1), 0.0, 1e-8);
}

INSTANTIATE_TEST_SUITE_P(SmallPackings, LimitDuality2D,
                         ::testing::Values(Sample2D{30, 1, 0.0}, Sample2D{30, 1, 0.25}, Sample2D{50, 2, 0.0},
                                           Sample2D{50, 2, 0.25}, Sample2D{80, 3, 0.0}, Sample2D{80, 3, 0.25}),
                         [](const auto& instance) {
                           const Sample2D& p = instance.param;
                           return fmt::format("n{}_seed{}_{}", p.n, p.seed,
                                              p.wall_friction > 0.0 ? "frictional_walls" : "frictionless_walls");
                         });

// 3D periodic cell, triaxial load with zero shear stresses: the duality holds for each pyramid (the
// flow rule written on the same pyramid), inscribed and circumscribed.
TEST(LimitDuality3D, StaticAndKinematicOptimaAgreeOnBothPyramids) {
  const auto s = scenarios::prepared_sample<3>({"sample.dim=3", "sample.n=60", "sample.seed=2", "sample.boundary=periodic"});
  for (bool circumscribed : {false, true}) {
    limit::LimitDef def;
    def.pressure = 1.0e5;
    def.pyramid_faces = 8;
    def.circumscribed = circumscribed;
    const auto statics = limit::limit_analysis<3>(s, def);
    ASSERT_EQ(statics.status, limit::LimitStatus::optimal) << statics.reason;
    const auto kinematics = limit::kinematic_limit_analysis<3>(s, statics.network, def);
    ASSERT_EQ(kinematics.status, limit::LimitStatus::optimal) << kinematics.reason;
    EXPECT_NEAR(kinematics.q_u / statics.q_u, 1.0, kAgreement) << "circumscribed " << circumscribed;
    EXPECT_LT(kinematics.flow_violation, 1e-9);
  }
}

// A cell that keeps its right angles (the triaxial tests' cell, LimitDef::orthogonal_cell) has no
// shear strain DOFs: its shear stresses react freely instead of being held at zero, so its LP has
// fewer rows and q_u can only rise (by 11 % on the 60 glass beads of state A of seed 1); the duality holds
// on it too.
TEST(LimitDuality3D, AnOrthogonalCellFreesTheShearStressesAndRaisesTheLimit) {
  const auto s = scenarios::prepared_sample<3>({"sample.dim=3", "sample.n=60", "sample.seed=2", "sample.boundary=periodic"});
  limit::LimitDef def;
  def.pressure = 1.0e5;
  def.pyramid_faces = 8;
  const auto zero_shear = limit::limit_analysis<3>(s, def);
  def.orthogonal_cell = true;
  const auto orthogonal = limit::limit_analysis<3>(s, def);
  ASSERT_EQ(zero_shear.status, limit::LimitStatus::optimal) << zero_shear.reason;
  ASSERT_EQ(orthogonal.status, limit::LimitStatus::optimal) << orthogonal.reason;
  EXPECT_EQ(zero_shear.network.dofs.strains, 6);
  EXPECT_EQ(orthogonal.network.dofs.strains, 3);
  EXPECT_EQ(orthogonal.rows, zero_shear.rows - 3);
  EXPECT_GE(orthogonal.q_u, zero_shear.q_u * (1.0 - 1e-9));
  EXPECT_LT(orthogonal.residual, 1e-8);
  // The network of the zero-shear analysis is numbered again without its shears.
  const auto kinematics = limit::kinematic_limit_analysis<3>(s, zero_shear.network, def);
  ASSERT_EQ(kinematics.status, limit::LimitStatus::optimal) << kinematics.reason;
  EXPECT_NEAR(kinematics.q_u / orthogonal.q_u, 1.0, kAgreement);
  EXPECT_LT(kinematics.flow_violation, 1e-9);
}

}  // namespace
}  // namespace staircase
