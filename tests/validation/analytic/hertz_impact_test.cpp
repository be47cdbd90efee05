// docs/validation.md 1.2, 1.3, Hertz impacts of two spheres under the Hertz-Mindlin law of theory 4.2,
//   F_N = (4/3) E* sqrt(R*) h^(3/2),  E* = E / (2 (1 - nu^2)),  R* = R_i R_j / (R_i + R_j).
// Elastic impact at relative speed v (m* the reduced mass):
//   delta_max = (15 m* v^2 / (16 E* sqrt(R*)))^(2/5),  F_max = (4/3) E* sqrt(R*) delta_max^(3/2),
//   t_c = 2.94327 delta_max / v.
// Damped impact, eta_N = 2 zeta sqrt(m* K_N(h)) with K_N(h) = dF_N/dh: the damping force scales like
// h^(1/4) h', the equation m* h'' + eta_N(h) h' + F_N(h) = 0 has no velocity scale, so e does not
// depend on v; unclipped, e = exp(-pi beta / sqrt(1 - beta^2)), beta = zeta sqrt(6/5).
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <string>
#include <cmath>
#include <numbers>

#include "impact_probe.hpp"
#include "staircase/dynamics/integrator.hpp"
#include "two_grain_collision.hpp"

using namespace staircase;

namespace {

// Prints a measured value next to its closed form, so that the validation log records the errors.
void report(const std::string& what, double measured, double expected) {
  std::printf("  [closed form] %-44s measured %-12.6g expected %-12.6g rel. error %+.2e\n", what.c_str(), measured,
              expected, measured / expected - 1.0);
}

struct HertzImpact {
  double restitution;
  double max_overlap;
  double max_force;
  double duration;
};

// Elastic contact time 2.94327 delta_max / v for two equal spheres of a material.
double hertz_contact_time(double young, double poisson, double density, double radius, double speed) {
  const double e_star = young / (2.0 * (1.0 - poisson * poisson));
  const double r_star = 0.5 * radius;
  const double m_star = 0.5 * density * 4.0 / 3.0 * std::numbers::pi * radius * radius * radius;
  const double delta = std::pow(15.0 * m_star * speed * speed / (16.0 * e_star * std::sqrt(r_star)), 0.4);
  return 2.94327 * delta / speed;
}

HertzImpact hertz_impact(double young, double poisson, double density, double radius, double speed, double zeta,
                         bool clip, double steps_per_contact) {
  contact::ContactModel model;
  model.elastic = contact::HertzMindlin{young, poisson};
  model.damping_ratio = zeta;
  model.clip_attraction = clip;
  scenarios::TwoGrainCollisionDef def;
  def.radius_i = def.radius_j = radius;
  def.density = density;
  def.approach_speed = speed;
  // Start one hundredth of the contact time away from touching.
  def.initial_gap = 0.01 * speed * hertz_contact_time(young, poisson, density, radius, speed);
  const double dt = hertz_contact_time(young, poisson, density, radius, speed) / steps_per_contact;
  auto s = scenarios::two_grain_collision<3>(def, model, dt);
  const double v_before = (s.particles.velocity(1) - s.particles.velocity(0))[0];
  const auto record = scenarios::run_impact<3>(
      s, [](const state::System<3>& sys) { return scenarios::pair_overlap(sys); },
      static_cast<std::int64_t>(10 * steps_per_contact));
  const double v_after = (s.particles.velocity(1) - s.particles.velocity(0))[0];
  return {-v_after / v_before, record.max_overlap, record.max_normal_force, record.duration()};
}

constexpr std::array<double, 6> kZeta = {0.05, 0.1, 0.2, 0.3, 0.5, 0.7};
// Clipped restitution of the same equation, from an independent fourth-order Runge-Kutta
// integration of h'' = -h^(3/2) - 2 zeta sqrt(3/2) h^(1/4) h' with F clipped at 0 (step 1e-4 of
// the natural time, converged to 1e-6).
constexpr std::array<double, 6> kClipped = {0.846776, 0.724674, 0.545403, 0.423114, 0.273152, 0.189155};

// The damped cases: glass-like spheres of 1 mm, dt = t_c / 10000 (the viscous force lags by dt/2,
// see linear_normal_impact_test.cpp; here that costs at most 0.1% of e at zeta = 0.7).
constexpr double kYoung = 70e9, kPoisson = 0.3, kDensity = 2500.0, kRadius = 1e-3;
constexpr double kStepsPerContact = 10000.0;

}  // namespace

TEST(HertzMindlin, ElasticImpactOfGlassSpheresMatchesHertzTheory) {
  // docs/validation.md 1.2: E = 48 GPa, nu = 0.20, rho = 2800 kg/m^3, R = 10 mm, v = 20 m/s:
  // delta_max = 274.11 um, F_max = 10.697 kN, t_c = 40.34 us.
  const HertzImpact r = hertz_impact(48e9, 0.20, 2800.0, 0.010, 20.0, 0.0, true, 2000.0);
  report("delta_max [m]", r.max_overlap, 274.11e-6);
  report("F_max [N]", r.max_force, 10.697e3);
  report("t_c [s]", r.duration, 40.34e-6);
  EXPECT_NEAR(r.max_overlap / 274.11e-6, 1.0, 5e-3) << "delta_max = " << r.max_overlap;
  EXPECT_NEAR(r.max_force / 10.697e3, 1.0, 5e-3) << "F_max = " << r.max_force;
  EXPECT_NEAR(r.duration / 40.34e-6, 1.0, 5e-3) << "t_c = " << r.duration;
  EXPECT_NEAR(r.restitution, 1.0, 1e-4);
}

TEST(HertzMindlin, ElasticImpactScalesWithSpeedToTheOneFifth) {
  // delta_max ~ v^(4/5) and t_c ~ v^(-1/5): a factor 32 in speed gives 16 and 1/2.
  const HertzImpact slow = hertz_impact(kYoung, kPoisson, kDensity, kRadius, 0.1, 0.0, true, 2000.0);
  const HertzImpact fast = hertz_impact(kYoung, kPoisson, kDensity, kRadius, 3.2, 0.0, true, 2000.0);
  EXPECT_NEAR(fast.max_overlap / slow.max_overlap, 16.0, 16.0 * 1e-3);
  EXPECT_NEAR(fast.duration / slow.duration, 0.5, 0.5 * 1e-3);
}

TEST(HertzMindlin, DampedRestitutionDoesNotDependOnImpactVelocity) {
  for (double zeta : {0.1, 0.5}) {
    for (bool clip : {true, false}) {
      const double e_slow = hertz_impact(kYoung, kPoisson, kDensity, kRadius, 0.01, zeta, clip, kStepsPerContact).restitution;
      const double e_mid = hertz_impact(kYoung, kPoisson, kDensity, kRadius, 1.0, zeta, clip, kStepsPerContact).restitution;
      const double e_fast = hertz_impact(kYoung, kPoisson, kDensity, kRadius, 10.0, zeta, clip, kStepsPerContact).restitution;
      // A damping coefficient frozen at some overlap instead would move e by several per cent here.
      report("e(0.01 m/s) / e(1 m/s), zeta = " + std::to_string(zeta) + (clip ? " clipped" : ""), e_slow, e_mid);
      report("e(10 m/s) / e(1 m/s), zeta = " + std::to_string(zeta) + (clip ? " clipped" : ""), e_fast, e_mid);
      EXPECT_NEAR(e_slow / e_mid, 1.0, 1e-4) << "zeta = " << zeta << ", clip = " << clip;
      EXPECT_NEAR(e_fast / e_mid, 1.0, 1e-4) << "zeta = " << zeta << ", clip = " << clip;
    }
  }
}

TEST(HertzMindlin, UnclippedDampedRestitutionIsExpOfMinusPiBetaOverRoot) {
  // e = exp(-pi beta / sqrt(1 - beta^2)), beta = zeta sqrt(6/5) (docs/validation.md 1.3). A direct RK4 integration
  // of the equation agrees with this formula to 1e-6 for every zeta below, so the 0.3% tolerance
  // is the time-discretisation budget only.
  for (double zeta : kZeta) {
    const double beta = zeta * std::sqrt(6.0 / 5.0);
    const double expected = std::exp(-std::numbers::pi * beta / std::sqrt(1.0 - beta * beta));
    const double e = hertz_impact(kYoung, kPoisson, kDensity, kRadius, 1.0, zeta, false, kStepsPerContact).restitution;
    report("e unclipped, zeta = " + std::to_string(zeta), e, expected);
    EXPECT_NEAR(e / expected, 1.0, 3e-3) << "zeta = " << zeta << ": e = " << e << ", expected " << expected;
  }
}

TEST(HertzMindlin, ClippedDampedRestitutionMatchesDirectIntegration) {
  for (std::size_t k = 0; k < kZeta.size(); ++k) {
    const double e = hertz_impact(kYoung, kPoisson, kDensity, kRadius, 1.0, kZeta[k], true, kStepsPerContact).restitution;
    report("e clipped, zeta = " + std::to_string(kZeta[k]), e, kClipped[k]);
    EXPECT_NEAR(e / kClipped[k], 1.0, 3e-3) << "zeta = " << kZeta[k] << ": e = " << e << ", expected " << kClipped[k];
  }
}
