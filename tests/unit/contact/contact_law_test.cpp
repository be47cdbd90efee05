// The contact laws of theory 4.2 against their closed forms: the elastic normal force, its tangent
// stiffness (checked as a derivative by central finite differences), the tangential stiffness ratio,
// the stored energy (whose derivative must be the force); and one contact step of resolve_contact:
// viscous damping at a fraction of the instantaneous critical damping, clipping, Coulomb sliding,
// the Mindlin rescaling of F_T when K_T drops, and the energy each of them books.
#include <gtest/gtest.h>

#include <cmath>

#include "staircase/contact/hertz_mindlin.hpp"
#include "staircase/contact/interaction.hpp"
#include "staircase/contact/linear_spring.hpp"
#include "staircase/contact/tangential_transport.hpp"

using namespace staircase;

namespace {

// Central difference of f at x with a relative step.
template <class F>
double derivative(F f, double x) {
  const double dx = 1e-5 * x;
  return (f(x + dx) - f(x - dx)) / (2.0 * dx);
}

const contact::HertzMindlin kGlass{70e9, 0.3};

}  // namespace

TEST(HertzMindlin, NormalForceScalesWithOverlapToThreeHalves) {
  // F_N = (4/3) E* sqrt(R*) h^(3/2), E* = E / (2 (1 - nu^2)) (theory 4.2).
  const double r_star = 0.5e-3, h = 1e-6;
  const double e_star = 70e9 / (2.0 * (1.0 - 0.09));
  const double f = kGlass.normal(h, r_star).elastic_force;
  EXPECT_NEAR(f / (4.0 / 3.0 * e_star * std::sqrt(r_star) * std::pow(h, 1.5)), 1.0, 1e-14);
  EXPECT_NEAR(kGlass.normal(4.0 * h, r_star).elastic_force / f, 8.0, 8e-14);
  // Equal spheres of diameter a (R* = a/4): F_N = (Etilde sqrt(a) / 3) h^(3/2), Etilde = E / (1 - nu^2).
  const double a = 4.0 * r_star;
  EXPECT_NEAR(f / (70e9 / 0.91 * std::sqrt(a) / 3.0 * std::pow(h, 1.5)), 1.0, 1e-14);
}

TEST(HertzMindlin, NormalStiffnessIsDerivativeOfForce) {
  for (double h : {1e-7, 1e-6, 1e-5}) {
    const double r_star = 0.5e-3;
    const double k_n = kGlass.normal(h, r_star).normal_stiffness;
    const double fd = derivative([&](double x) { return kGlass.normal(x, r_star).elastic_force; }, h);
    EXPECT_NEAR(k_n / fd, 1.0, 1e-9) << "h = " << h;
    // K_N = (Etilde sqrt(a) / 2) h^(1/2) for equal spheres (theory 4.2).
    EXPECT_NEAR(k_n / (70e9 / 0.91 * std::sqrt(4.0 * r_star) / 2.0 * std::sqrt(h)), 1.0, 1e-14);
  }
}

TEST(HertzMindlin, TangentialStiffnessRatioIsTwoOneMinusNuOverTwoMinusNu) {
  for (double nu : {0.0, 0.2, 0.3, 0.45, -0.5}) {
    const contact::HertzMindlin law{1e9, nu};
    const auto r = law.normal(1e-6, 1e-3);
    EXPECT_NEAR(r.tangential_stiffness / r.normal_stiffness, 2.0 * (1.0 - nu) / (2.0 - nu), 1e-15) << "nu = " << nu;
  }
}

TEST(HertzMindlin, NormalEnergyDerivativeEqualsForce) {
  const double r_star = 0.5e-3;
  for (double h : {1e-7, 1e-6, 1e-5}) {
    const double fd = derivative([&](double x) { return kGlass.normal_energy(x, r_star); }, h);
    EXPECT_NEAR(fd / kGlass.normal(h, r_star).elastic_force, 1.0, 1e-9) << "h = " << h;
  }
  EXPECT_EQ(kGlass.normal_energy(0.0, r_star), 0.0);
}

TEST(LinearSpring, NormalForceStiffnessAndEnergyAreLinearSpring) {
  const contact::LinearSpring law{2e4, 1e4};
  for (double h : {1e-4, 1e-3, 1e-2}) {
    const auto r = law.normal(h, 0.5);
    EXPECT_DOUBLE_EQ(r.elastic_force, 2e4 * h);
    EXPECT_DOUBLE_EQ(r.normal_stiffness, 2e4);
    EXPECT_DOUBLE_EQ(r.tangential_stiffness, 1e4);
    EXPECT_NEAR(derivative([&](double x) { return law.normal(x, 0.5).elastic_force; }, h) / r.normal_stiffness, 1.0,
                1e-9);
    EXPECT_NEAR(derivative([&](double x) { return law.normal_energy(x, 0.5); }, h) / r.elastic_force, 1.0, 1e-9);
  }
}

namespace {

// One step of resolve_contact for a 3D contact along n = e_x.
struct Step {
  contact::ContactOutcome<3> out;
  Vec<3> tangential_force;
  double stiffness;
};

template <class Law>
Step one_step(const Law& law, double overlap, const Vec<3>& relative_velocity, const Vec<3>& tangential_force,
              double previous_stiffness, double friction, double damping, bool clip, double dt = 1e-4,
              double mass = 2.0, double radius = 0.25) {
  const contact::ContactKinematics<3> kin{KVec<3>(Vec<3>::UnitX()), overlap, KVec<3>(relative_velocity), 0.0};
  const contact::ContactParameters par{radius, mass, friction, damping, clip};
  KVec<3> ft = tangential_force;
  Step s;
  s.out = contact::resolve_contact<3>(law, kin, par, dt, ft, previous_stiffness);
  s.tangential_force = ft.eigen();
  s.stiffness = previous_stiffness;
  return s;
}

}  // namespace

TEST(ResolveContact, ViscousForceIsFractionOfInstantaneousCriticalDamping) {
  // F_N = F_el - eta v_n, eta = 2 zeta sqrt(m_eff K_N(h)) (theory 4.2), with K_N at the current overlap.
  const double h = 1e-6, m = 2e-3, r = 0.5e-3, zeta = 0.3, v_n = -0.1;  // approaching: v_n < 0
  const auto spring = kGlass.normal(h, r);
  const Step s = one_step(kGlass, h, Vec<3>(v_n, 0, 0), Vec<3>::Zero(), 0.0, 0.0, zeta, true, 1e-8, m, r);
  const double eta = 2.0 * zeta * std::sqrt(m * spring.normal_stiffness);
  EXPECT_NEAR(s.out.normal_force / (spring.elastic_force - eta * v_n), 1.0, 1e-14);
  // The ledger books the viscous power -(F_N - F_el) v_n dt.
  EXPECT_NEAR(s.out.dissipated_damping / (eta * v_n * v_n * 1e-8), 1.0, 1e-12);
}

TEST(ResolveContact, AttractiveTotalForceIsClippedOnlyWhenAsked) {
  const contact::LinearSpring law{1e4, 5e3};
  const double h = 1e-4, m = 1.0, zeta = 0.5, v_n = 1.0;  // separating fast: F_el - eta v_n < 0
  const double eta = 2.0 * zeta * std::sqrt(m * 1e4);
  const Step clipped = one_step(law, h, Vec<3>(v_n, 0, 0), Vec<3>::Zero(), 0.0, 0.3, zeta, true, 1e-4, m);
  const Step free = one_step(law, h, Vec<3>(v_n, 0, 0), Vec<3>::Zero(), 0.0, 0.3, zeta, false, 1e-4, m);
  EXPECT_EQ(clipped.out.normal_force, 0.0);
  EXPECT_NEAR(free.out.normal_force, 1e4 * h - eta * v_n, 1e-12);
  EXPECT_LT(free.out.normal_force, 0.0);
  // Clipped, the dashpot only cancels the spring: it dissipates F_el v_n dt.
  EXPECT_NEAR(clipped.out.dissipated_damping, 1e4 * h * v_n * 1e-4, 1e-15);
}

TEST(ResolveContact, TangentialSpringGrowsByMinusKtVtDt) {
  const contact::LinearSpring law{1e4, 5e3};
  const Vec<3> v(0.0, 0.2, -0.1);  // purely tangential
  const Step s = one_step(law, 1e-3, v, Vec<3>(0, 0.01, 0), 5e3, 1.0, 0.0, true, 1e-3);
  const Vec<3> expected = Vec<3>(0, 0.01, 0) - 5e3 * 1e-3 * v;
  EXPECT_LT((s.tangential_force - expected).norm(), 1e-14);
  EXPECT_FALSE(s.out.sliding);
  EXPECT_EQ(s.out.dissipated_friction, 0.0);
  EXPECT_LT((s.out.force.eigen() - (10.0 * Vec<3>::UnitX() + expected)).norm(), 1e-12);
}

TEST(ResolveContact, CoulombSlidingClipsToConeAndBooksDissipation) {
  // |F_T,trial| > mu F_N: F_T = mu F_N along the trial, dissipation (|F_T,trial| - mu F_N) mu F_N / K_T.
  const contact::LinearSpring law{1e4, 5e3};
  const double mu = 0.3, f_n = 10.0;
  const Vec<3> v(0.0, -1.0, 0.5);
  const Step s = one_step(law, 1e-3, v, Vec<3>(0, 2.0, 0), 5e3, mu, 0.0, true, 1e-3);
  const Vec<3> trial = Vec<3>(0, 2.0, 0) - 5.0 * v;
  EXPECT_TRUE(s.out.sliding);
  EXPECT_NEAR(s.tangential_force.norm(), mu * f_n, 1e-12);
  EXPECT_LT((s.tangential_force.normalized() - trial.normalized()).norm(), 1e-14);
  EXPECT_NEAR(s.out.dissipated_friction, (trial.norm() - mu * f_n) * mu * f_n / 5e3, 1e-15);
}

TEST(ResolveContact, MindlinRescalingScalesTangentialForceWhenStiffnessDrops) {
  // Unloading: K_T(h) drops, F_T <- F_T K_T(new) / K_T(old), releasing (1 - ratio) |F_T|^2 / (2 K_T,old).
  const double r = 0.5e-3, h_old = 2e-6, h_new = 1e-6;
  const double kt_old = kGlass.normal(h_old, r).tangential_stiffness;
  const double kt_new = kGlass.normal(h_new, r).tangential_stiffness;
  const Vec<3> ft(0.0, 0.3, -0.2);
  const Step s = one_step(kGlass, h_new, Vec<3>::Zero(), ft, kt_old, 1e3, 0.0, true, 1e-4, 2e-3, r);
  const double ratio = kt_new / kt_old;
  EXPECT_NEAR(ratio, std::sqrt(0.5), 1e-14);  // K_T ~ h^(1/2)
  EXPECT_LT((s.tangential_force - ratio * ft).norm(), 1e-15);
  EXPECT_DOUBLE_EQ(s.stiffness, kt_new);
  EXPECT_NEAR(s.out.dissipated_friction, 0.5 * ft.squaredNorm() / kt_old * (1.0 - ratio), 1e-18);
  // The stored energy |F_T|^2 / (2 K_T) is not increased by the scheme.
  EXPECT_LE(0.5 * s.tangential_force.squaredNorm() / kt_new, 0.5 * ft.squaredNorm() / kt_old);
}

TEST(ResolveContact, StiffeningKeepsTangentialForceAndBooksTheEnergyItHides) {
  // Loading: K_T grows, F_T is kept; |F_T|^2 / (2 K_T) drops by |F_T|^2 (1/K_T,old - 1/K_T) / 2, which
  // the ledger books (energy balance of theory 8.6).
  const double r = 0.5e-3, h_old = 1e-6, h_new = 2e-6;
  const double kt_old = kGlass.normal(h_old, r).tangential_stiffness;
  const double kt_new = kGlass.normal(h_new, r).tangential_stiffness;
  const Vec<3> ft(0.0, 0.3, -0.2);
  const Step s = one_step(kGlass, h_new, Vec<3>::Zero(), ft, kt_old, 1e3, 0.0, true, 1e-4, 2e-3, r);
  EXPECT_LT((s.tangential_force - ft).norm(), 1e-15);
  EXPECT_DOUBLE_EQ(s.stiffness, kt_new);
  EXPECT_NEAR(s.out.dissipated_friction, 0.5 * ft.squaredNorm() * (1.0 / kt_old - 1.0 / kt_new), 1e-18);
  // A new contact (no previous stiffness) books nothing.
  const Step fresh = one_step(kGlass, h_new, Vec<3>::Zero(), Vec<3>::Zero(), 0.0, 1e3, 0.0, true, 1e-4, 2e-3, r);
  EXPECT_EQ(fresh.out.dissipated_friction, 0.0);
}

TEST(TangentialTransport, ProjectionKeepsMagnitudeAndTwistRotatesAboutNormal) {
  // Tilted normal: F_T is projected on the new tangent plane with its magnitude kept (theory 4.3).
  KVec<3> ft = Vec<3>(0.0, 1.0, 0.0);
  const Vec<3> n = Vec<3>(0.1, 1.0, 0.0).normalized();
  contact::transport_tangential_force<3>(ft, KVec<3>(n), 0.0);
  EXPECT_NEAR(ft.norm(), 1.0, 1e-15);
  EXPECT_NEAR(ft.eigen().dot(n), 0.0, 1e-14);
  // Twist about the normal by a small angle: F_T turns by that angle, magnitude kept.
  KVec<3> f2 = Vec<3>(0.0, 1.0, 0.0);
  contact::transport_tangential_force<3>(f2, KVec<3>::unit(0), 1e-3);
  EXPECT_NEAR(f2.norm(), 1.0, 1e-15);
  EXPECT_NEAR(std::atan2(f2[2], f2[1]), 1e-3, 1e-9);
}
