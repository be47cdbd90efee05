// docs/validation.md 1.4-1.5, impacts of a grain on a flat frictional wall (the fixed wall of a walled axis, theory 3).
//
// Sign conventions. n_w is the wall's unit normal pointing into the cell (towards the grain), t the
// direction of the incoming tangential velocity, v_n > 0 the approach speed and v_t > 0 the
// tangential speed, the grain arriving without spin. The contact point of the grain moves at
// u = v + w x (-R n_w) relative to the wall; friction opposes its tangential part and acts at -R n_w,
// so its torque -R n_w x (-F t) = R F (n_w x t) spins the grain about n_w x t. For the wall at y = 0
// and motion along +x, n_w x t = e_y x e_x = -e_z: the spin w_z turns negative, the sense of forward
// rolling (a grain rolling along +x on the floor has w_z R = -v_x).
//
// Oblique impact, rigid limit, gross sliding throughout (Coulomb impulse mu (1 + e) m v_n):
//   v_t' / v_t = 1 - mu (1 + e) / tan(theta),   w' = kappa mu (1 + e) (v_n / R) (n_w x t),
// kappa = 5/2 for a sphere (I = 2 m R^2 / 5), 2 for a disk (I = m R^2 / 2), tan(theta) = v_t / v_n.
// The contact point slides until the end iff u_t' = v_t' - kappa mu (1 + e) v_n stays positive:
//   tan(theta) >= (1 + kappa) mu (1 + e) = (7/2) mu (1 + e) (sphere), 3 mu (1 + e) (disk).
//
// Tangential spring without sliding during a linear normal contact (mu large, no damping): the
// contact point's tangential velocity oscillates with omega_t^2 = K_T (1/m + R^2/I) =
// (1 + kappa) K_T / m for the normal contact time pi sqrt(m / K_N), so that
//   u_t' = u_t cos(pi sqrt((1 + kappa) K_T / K_N)) = u_t cos(pi sqrt(7 K_T / (2 K_N))) for a sphere
// (reversed exactly for K_T / K_N = 2/7), u_t cos(pi sqrt(3 K_T / K_N)) for a disk.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>

#include "grain_on_wall.hpp"
#include "impact_probe.hpp"
#include "staircase/dynamics/integrator.hpp"

using namespace staircase;

namespace {

void report(const std::string& what, double measured, double expected) {
  std::printf("  [closed form] %-52s measured %-12.6g expected %-12.6g error %+.2e\n", what.c_str(), measured, expected,
              measured - expected);
}

template <int D>
constexpr double kSpinFactor = D == 2 ? 2.0 : 2.5;  // m R^2 / I

template <int D>
Vec<3> as_3d(const Vec<D>& v) {
  Vec<3> out = Vec<3>::Zero();
  for (int a = 0; a < D; ++a) out[a] = v[a];
  return out;
}
template <int D>
Vec<3> spin_3d(const RotVec<D>& w) {
  if constexpr (D == 2) return Vec<3>(0.0, 0.0, w[0]);
  else return w;
}

struct WallImpact {
  double restitution;         // v_n' / v_n
  double tangential_ratio;    // v_t' / v_t
  double spin_r_over_vn;      // (w' . (n_w x t)) R / v_n
  double contact_point_ratio; // u_t' / u_t
  std::int64_t sticking_steps;  // contact steps at which the spring was inside the Coulomb cone
  std::int64_t last_sticking_step;  // index (from 1) of the last of them among the contact steps, 0 if none
  std::int64_t contact_steps;
};

struct WallImpactDef {
  double tan_theta = 1.0;
  double friction = 0.3;
  double damping = 0.0;
  double tangential_over_normal = 1.0;  // K_T / K_N
  int wall_axis = 1;
  int tangential_axis = 0;
  double initial_spin = 0.0;            // about n_w x t, times R / v_n
  double steps_per_period = 2000.0;     // of the stiffer of the normal and tangential oscillations
};

template <int D>
WallImpact wall_impact(const WallImpactDef& c) {
  const double k_n = 1e5, radius = 0.5, v_n = 1.0;
  contact::ContactModel model;
  model.elastic = contact::LinearSpring{k_n, c.tangential_over_normal * k_n};
  model.wall_friction_coefficient = c.friction;
  model.damping_ratio = c.damping;
  scenarios::GrainOnWallDef<D> def;
  def.wall_axis = c.wall_axis;
  def.tangential_axis = c.tangential_axis;
  def.radius = radius;
  def.approach_speed = v_n;
  def.tangential_speed = c.tan_theta * v_n;
  const Vec<3> n_w = Vec<3>::Unit(c.wall_axis);
  const Vec<3> t = Vec<3>::Unit(c.tangential_axis);
  const Vec<3> spin_axis = n_w.cross(t);
  if constexpr (D == 2) def.spin[0] = spin_axis[2] * c.initial_spin * v_n / radius;
  else def.spin = spin_axis * c.initial_spin * v_n / radius;
  auto s = scenarios::grain_on_wall<D>(def, model, 1.0);
  const double stiffest = std::max(1.0, (1.0 + kSpinFactor<D>) * c.tangential_over_normal);
  s.time_step = dynamics::shortest_contact_period(s, 0.0) / c.steps_per_period / std::sqrt(stiffest);

  auto contact_point = [&](const state::System<D>& sys) {
    const Vec<3> u = as_3d<D>(sys.particles.velocity(0)) + spin_3d<D>(sys.particles.spin(0)).cross(-radius * n_w);
    return u.dot(t);
  };
  const double u_before = contact_point(s);
  WallImpact r{};
  const auto record = scenarios::run_impact<D>(
      s,
      [&](const state::System<D>& sys) { return radius - sys.particles.position(0)[c.wall_axis]; }, 10000000,
      [&](const state::System<D>& sys, double) {
        ++r.contact_steps;
        for (std::size_t k = 0; k < sys.wall_contacts.size(); ++k)
          if (sys.wall_contacts.history.normal_force[k] > 0.0 && !sys.wall_contacts.history.sliding[k]) {
            ++r.sticking_steps;
            r.last_sticking_step = r.contact_steps;
            break;
          }
      });
  const Vec<3> v = as_3d<D>(s.particles.velocity(0));
  r.restitution = v.dot(n_w) / v_n;
  r.tangential_ratio = v.dot(t) / def.tangential_speed;
  r.spin_r_over_vn = spin_3d<D>(s.particles.spin(0)).dot(spin_axis) * radius / v_n;
  r.contact_point_ratio = contact_point(s) / u_before;
  EXPECT_EQ(r.contact_steps, record.contact_steps);
  return r;
}

// Gross sliding: Coulomb impulse, with the restitution measured on the same impact.
template <int D>
void check_gross_sliding(const WallImpactDef& c, const std::string& label) {
  const WallImpact r = wall_impact<D>(c);
  const double mu1e = c.friction * (1.0 + r.restitution);
  const double threshold = (1.0 + kSpinFactor<D>) * mu1e;
  ASSERT_GT(c.tan_theta, threshold) << label << ": the case must lie above the gross-sliding threshold";
  report(label + ": v_t'/v_t", r.tangential_ratio, 1.0 - mu1e / c.tan_theta);
  report(label + ": w' R / v_n", r.spin_r_over_vn, kSpinFactor<D> * mu1e);
  EXPECT_NEAR(r.tangential_ratio, 1.0 - mu1e / c.tan_theta, 2e-3) << label;
  EXPECT_NEAR(r.spin_r_over_vn / (kSpinFactor<D> * mu1e), 1.0, 2e-3) << label;
  // Without damping the spring is on the cone from the first step. With damping the viscous force
  // jumps to eta v_n at first contact and the spring needs a few steps to catch up.
  if (c.damping == 0.0) {
    EXPECT_EQ(r.sticking_steps, 0) << label << ": the contact must slide at every step";
  } else {
    EXPECT_LT(r.last_sticking_step, r.contact_steps / 50) << label << ": the contact must slide after its start";
  }
}

}  // namespace

TEST(ObliqueImpact, SphereSlidingThroughoutGetsTheCoulombImpulse) {
  // e = 1 (no damping) at 1.2, 2 and 4 times the threshold 7 mu; wall normal along y (n_w x t = -e_z),
  // then along z with the tangential velocity along x (-e_y), and along x with it along z (-e_y).
  for (double factor : {1.2, 2.0, 4.0}) {
    WallImpactDef c;
    c.friction = 0.2;
    c.tan_theta = factor * 3.5 * c.friction * 2.0;
    check_gross_sliding<3>(c, "sphere, wall y, x, " + std::to_string(factor) + " x threshold");
  }
  WallImpactDef c;
  c.friction = 0.3;
  c.tan_theta = 1.5 * 3.5 * c.friction * 2.0;
  c.wall_axis = 2;
  c.tangential_axis = 0;
  check_gross_sliding<3>(c, "sphere, wall z, tangential x");
  c.wall_axis = 0;
  c.tangential_axis = 2;
  check_gross_sliding<3>(c, "sphere, wall x, tangential z");
}

TEST(ObliqueImpact, SphereWithDampingSlidingThroughoutGetsTheCoulombImpulse) {
  // e < 1 from zeta = 0.2. At first contact the viscous force jumps to eta v_n = 2 zeta sqrt(m K_N) v_n
  // while the spring force grows like K_T v_t t: the spring reaches the cone after
  // omega_0 t* = 2 mu zeta / ((K_T/K_N) tan(theta) - mu), and the friction impulse falls short by a
  // fraction 2 mu zeta^2 / ((1 + e)((K_T/K_N) tan(theta) - mu)) of mu (1 + e) m v_n. A stiff
  // tangential spring, K_T = 20 K_N, keeps that below 2e-4 (8e-4 with K_T = 4 K_N).
  WallImpactDef c;
  c.friction = 0.25;
  c.damping = 0.2;
  c.tangential_over_normal = 20.0;
  c.tan_theta = 2.0 * 3.5 * c.friction * 2.0;
  check_gross_sliding<3>(c, "sphere, zeta = 0.2");
}

TEST(ObliqueImpact, DiskSlidingThroughoutGetsTheCoulombImpulse) {
  for (double factor : {1.2, 3.0}) {
    WallImpactDef c;
    c.friction = 0.3;
    c.tan_theta = factor * 3.0 * c.friction * 2.0;
    check_gross_sliding<2>(c, "disk, wall y, " + std::to_string(factor) + " x threshold");
  }
  WallImpactDef c;
  c.friction = 0.3;
  c.tan_theta = 1.5 * 3.0 * c.friction * 2.0;
  c.wall_axis = 0;
  c.tangential_axis = 1;  // n_w x t = +e_z: the spin turns positive
  check_gross_sliding<2>(c, "disk, wall x, tangential y");
  c.damping = 0.3;  // impulse deficit 6e-4, see the sphere case with damping
  c.tangential_over_normal = 20.0;
  check_gross_sliding<2>(c, "disk, zeta = 0.3");
}

TEST(ObliqueImpact, GrossSlidingThresholdIsSevenHalvesMuOnePlusEForSphereAndThreeForDisk) {
  // Just above the threshold the contact slides at every step; just below it stops sliding before
  // the end. A stiff tangential spring (K_T = 20 K_N) approaches the rigid limit. e = 1.
  const double mu = 0.2;
  for (double factor : {1.03, 0.97}) {
    WallImpactDef c;
    c.friction = mu;
    c.tangential_over_normal = 20.0;
    c.tan_theta = factor * 3.5 * mu * 2.0;
    const WallImpact sphere = wall_impact<3>(c);
    c.tan_theta = factor * 3.0 * mu * 2.0;
    const WallImpact disk = wall_impact<2>(c);
    std::printf("  [closed form] %.2f x threshold: sticking steps sphere %lld / %lld, disk %lld / %lld\n", factor,
                static_cast<long long>(sphere.sticking_steps), static_cast<long long>(sphere.contact_steps),
                static_cast<long long>(disk.sticking_steps), static_cast<long long>(disk.contact_steps));
    if (factor > 1.0) {
      EXPECT_EQ(sphere.sticking_steps, 0);
      EXPECT_EQ(disk.sticking_steps, 0);
    } else {
      EXPECT_GT(sphere.sticking_steps, 0);
      EXPECT_GT(disk.sticking_steps, 0);
    }
  }
}

TEST(TangentialSpring, SlidingFreeSphereOnWallEndsWithCosineOfContactPointVelocity) {
  // u_t' / u_t = cos(pi sqrt(7 K_T / (2 K_N))); K_T / K_N = 2/7 reverses it.
  for (double ratio : {2.0 / 7.0, 0.1, 0.5, 1.0}) {
    WallImpactDef c;
    c.friction = 1e6;
    c.tangential_over_normal = ratio;
    c.tan_theta = 0.3;
    c.initial_spin = 0.1;  // u_t = v_t + 0.1 v_n: the formula is about the contact point, not v_t
    c.steps_per_period = 10000.0;  // the phase error at entry and exit is first order in dt
    const WallImpact r = wall_impact<3>(c);
    const double expected = std::cos(std::numbers::pi * std::sqrt(3.5 * ratio));
    report("sphere, K_T/K_N = " + std::to_string(ratio) + ": u_t'/u_t", r.contact_point_ratio, expected);
    EXPECT_NEAR(r.contact_point_ratio, expected, 1e-3) << "K_T/K_N = " << ratio;
    EXPECT_EQ(r.sticking_steps, r.contact_steps);
    EXPECT_NEAR(r.restitution, 1.0, 1e-4);
  }
}

TEST(TangentialSpring, SlidingFreeDiskOnWallEndsWithCosineOfContactPointVelocity) {
  // u_t' / u_t = cos(pi sqrt(3 K_T / K_N)); K_T / K_N = 1/3 reverses it.
  for (double ratio : {1.0 / 3.0, 0.1, 0.5}) {
    WallImpactDef c;
    c.friction = 1e6;
    c.tangential_over_normal = ratio;
    c.tan_theta = 0.3;
    c.steps_per_period = 10000.0;
    const WallImpact r = wall_impact<2>(c);
    const double expected = std::cos(std::numbers::pi * std::sqrt(3.0 * ratio));
    report("disk, K_T/K_N = " + std::to_string(ratio) + ": u_t'/u_t", r.contact_point_ratio, expected);
    EXPECT_NEAR(r.contact_point_ratio, expected, 1e-3) << "K_T/K_N = " << ratio;
  }
}
