// docs/validation.md 1.1, linear spring-dashpot normal impact. Two equal grains collide head-on; the relative
// overlap obeys m* h'' + eta h' + K_N h = 0 with eta = 2 zeta sqrt(m* K_N) (theory 4.2), so that
//   unclipped (the force may turn attractive, the contact ends at h = 0):
//     e = exp(-pi zeta / sqrt(1 - zeta^2)),   t_c = pi / (omega_0 sqrt(1 - zeta^2)),  omega_0^2 = K_N / m*;
//   clipped (total normal force >= 0): e from the tabulated values of docs/validation.md 1.1.
// The energy ledger's viscous dissipation must equal the kinetic energy lost, (1 - e^2) m* v^2 / 2.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <string>
#include <cmath>
#include <numbers>

#include "impact_probe.hpp"
#include "staircase/dynamics/forces.hpp"
#include "staircase/dynamics/integrator.hpp"
#include "two_grain_collision.hpp"

using namespace staircase;

namespace {

// Prints a measured value next to its closed form, so that the validation log records the errors.
void report(const std::string& what, double measured, double expected) {
  std::printf("  [closed form] %-44s measured %-12.6g expected %-12.6g rel. error %+.2e\n", what.c_str(), measured,
              expected, measured / expected - 1.0);
}

constexpr std::array<double, 6> kZeta = {0.05, 0.1, 0.2, 0.3, 0.5, 0.7};
// docs/validation.md 1.1: restitution with the total normal force clipped at zero.
constexpr std::array<double, 6> kClipped = {0.85876, 0.74408, 0.57174, 0.45098, 0.29844, 0.21028};
// docs/validation.md 1.1: unclipped restitution; equal to exp(-pi zeta / sqrt(1 - zeta^2)) to the digits shown.
constexpr std::array<double, 6> kUnclipped = {0.85447, 0.72925, 0.52662, 0.37233, 0.16303, 0.04599};

constexpr double kStepsPerPeriod = 20000.0;

struct LinearImpact {
  double restitution;
  double duration;
  double omega_0;
  double kinetic_lost;
  double viscous_dissipation;
};

template <int D>
LinearImpact linear_impact(double zeta, bool clip) {
  contact::ContactModel model;
  model.elastic = contact::LinearSpring{1.0e4, 0.5e4};
  model.damping_ratio = zeta;
  model.clip_attraction = clip;
  scenarios::TwoGrainCollisionDef def;
  def.radius_i = 0.5;
  def.radius_j = 0.4;  // unequal, so that m* (not m) is tested
  def.approach_speed = 1.0;
  // The damped response is first order in dt, for two reasons. (1) The kernel evaluates the viscous
  // force of step n+1 with the half-step velocity v_(n+1/2): to leading order the contact behaves as
  // if K_N and eta were both multiplied by (1 + zeta omega_0 dt), which gives
  //   d ln e = -pi zeta^2 omega_0 dt / (2 (1 - zeta^2)^(3/2)).
  // (2) The total force jumps at first contact (to -eta v_n) and, unclipped, at separation; the step
  // that straddles either instant gets a fraction of that jump's impulse wrong. Measured (equal disks,
  // unclipped): with dt = T/200 e is low by 0.5% (zeta = 0.1), 1.7% (0.3), 6.7% (0.7); with T/1000
  // by 0.09%, 0.22%, 2.1%; with T/20000 by less than 0.08%, well inside the 0.3% tolerance, which
  // still rejects a wrong m* or eta (several per cent).
  auto s = scenarios::two_grain_collision<D>(def, model, 1.0);
  s.time_step = dynamics::shortest_contact_period(s, 0.0) / kStepsPerPeriod;
  const double m_eff = s.particles.mass[0] * s.particles.mass[1] / (s.particles.mass[0] + s.particles.mass[1]);
  const double v_before = (s.particles.velocity(1) - s.particles.velocity(0))[0];
  const auto record = scenarios::run_impact<D>(
      s, [](const state::System<D>& sys) { return scenarios::pair_overlap(sys); }, 1000000);
  const double v_after = (s.particles.velocity(1) - s.particles.velocity(0))[0];
  LinearImpact out;
  out.restitution = -v_after / v_before;
  out.duration = record.duration();
  out.omega_0 = std::sqrt(1.0e4 / m_eff);
  out.kinetic_lost = 0.5 * m_eff * (v_before * v_before - v_after * v_after);
  out.viscous_dissipation = s.energy.damping_dissipation;
  return out;
}

template <int D>
void check_restitution(bool clip) {
  for (std::size_t k = 0; k < kZeta.size(); ++k) {
    const double zeta = kZeta[k];
    const LinearImpact r = linear_impact<D>(zeta, clip);
    const double expected = clip ? kClipped[k] : kUnclipped[k];
    report("e, d = " + std::to_string(D) + (clip ? ", clipped" : ", unclipped") + ", zeta = " + std::to_string(zeta),
           r.restitution, expected);
    EXPECT_NEAR(r.restitution / expected, 1.0, 3e-3) << "d = " << D << ", zeta = " << zeta << ", clip = " << clip
                                                       << ": e = " << r.restitution << ", expected " << expected;
    // Ledger: viscous dissipation equals the kinetic energy lost (the springs are relaxed again).
    EXPECT_NEAR(r.viscous_dissipation / r.kinetic_lost, 1.0, 3e-3) << "d = " << D << ", zeta = " << zeta;
  }
}

}  // namespace

TEST(LinearSpringDashpot, ClippedRestitutionMatchesSpecTable2D) { check_restitution<2>(true); }
TEST(LinearSpringDashpot, ClippedRestitutionMatchesSpecTable3D) { check_restitution<3>(true); }
TEST(LinearSpringDashpot, UnclippedRestitutionIsExpOfMinusPiZetaOverRoot2D) { check_restitution<2>(false); }
TEST(LinearSpringDashpot, UnclippedRestitutionIsExpOfMinusPiZetaOverRoot3D) { check_restitution<3>(false); }

TEST(LinearSpringDashpot, UnclippedFormulaMatchesSpecTable) {
  // e = exp(-pi zeta / sqrt(1 - zeta^2)) reproduces the tabulated unclipped values (5 digits).
  for (std::size_t k = 0; k < kZeta.size(); ++k) {
    const double z = kZeta[k];
    EXPECT_NEAR(std::exp(-std::numbers::pi * z / std::sqrt(1.0 - z * z)), kUnclipped[k], 6e-6) << "zeta = " << z;
  }
}

TEST(LinearSpringDashpot, UnclippedContactDurationIsPiOverDampedFrequency) {
  // t_c = pi / (omega_0 sqrt(1 - zeta^2)), the half period of the damped oscillator.
  for (double zeta : {0.0, 0.1, 0.3, 0.5, 0.7}) {
    for (int d : {2, 3}) {
      const LinearImpact r = d == 2 ? linear_impact<2>(zeta, false) : linear_impact<3>(zeta, false);
      const double expected = std::numbers::pi / (r.omega_0 * std::sqrt(1.0 - zeta * zeta));
      report("t_c, d = " + std::to_string(d) + ", zeta = " + std::to_string(zeta), r.duration, expected);
      EXPECT_NEAR(r.duration / expected, 1.0, 3e-3) << "d = " << d << ", zeta = " << zeta << ": t_c = " << r.duration
                                                    << ", expected " << expected;
    }
  }
}

TEST(LinearSpringDashpot, UndampedImpactIsElastic) {
  // zeta = 0: e = 1 and no dissipation is booked.
  const LinearImpact r = linear_impact<3>(0.0, true);
  EXPECT_NEAR(r.restitution, 1.0, 1e-5);
  EXPECT_EQ(r.viscous_dissipation, 0.0);
}
