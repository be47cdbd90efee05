// Conservation laws of the contact kernel and the integrator: an oblique, frictional, spinning
// collision of two grains conserves linear and angular momentum (about any point) to rounding. The
// pair's forces are equal and opposite and act, with the torques, at one shared contact point
// (R - h/2 from each centre), so that sum x x F + sum torque = 0; velocity Verlet then conserves
// sum m x x v + I w exactly. Also: one thread and several give bit-for-bit the same run.
#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "random_gas.hpp"
#include "staircase/dynamics/integrator.hpp"

using namespace staircase;

namespace {

template <int D>
Vec<3> lift(const Vec<D>& v) {
  Vec<3> out = Vec<3>::Zero();
  for (int a = 0; a < D; ++a) out[a] = v[a];
  return out;
}
template <int D>
Vec<3> lift_spin(const RotVec<D>& w) {
  if constexpr (D == 2) return Vec<3>(0.0, 0.0, w[0]);
  else return w;
}

template <int D>
void check_oblique_collision(bool hertz) {
  state::System<D> s;
  s.cell.h = Mat<D>::Identity() * 20.0;
  s.cell.h_start = s.cell.h;
  s.cell.boundary.fill(geometry::AxisBoundary::periodic);
  Vec<D> xi = Vec<D>::Constant(10.0), xj = Vec<D>::Constant(10.0);
  xi[0] -= 0.6;
  xj[0] += 0.4;
  xj[1] += 0.45;  // impact parameter: the grains meet obliquely
  s.particles.add(xi, 0.5, 1.0);
  s.particles.add(xj, 0.4, 1.3);
  Vec<D> vi = Vec<D>::Zero(), vj = Vec<D>::Zero();
  vi[0] = 1.0;
  vj[0] = -0.5;
  if constexpr (D == 3) vj[2] = 0.2;
  s.particles.set_velocity(0, vi);
  s.particles.set_velocity(1, vj);
  s.particles.set_spin(0, RotVec<D>::Constant(3.0));
  s.particles.set_spin(1, RotVec<D>::Constant(-2.0));
  if (hertz) s.contact.elastic = contact::HertzMindlin{1e6, 0.3};
  else s.contact.elastic = contact::LinearSpring{1e4, 5e3};
  s.contact.friction_coefficient = 0.4;
  s.contact.damping_ratio = 0.1;
  s.neighbors.skin = 0.1;
  s.time_step = dynamics::shortest_contact_period(s, 0.01) / 200.0;

  auto momentum = [&] {
    Vec<3> p = Vec<3>::Zero();
    for (std::size_t g = 0; g < 2; ++g) p += s.particles.mass[g] * lift<D>(s.particles.velocity(g));
    return p;
  };
  // About a point away from the pair, so that the orbital part matters.
  const Vec<3> origin(1.0, -2.0, 3.0);
  auto angular_momentum = [&] {
    Vec<3> l = Vec<3>::Zero();
    for (std::size_t g = 0; g < 2; ++g) {
      const Vec<3> x = lift<D>(s.particles.position(g)) - origin;
      l += s.particles.mass[g] * x.cross(lift<D>(s.particles.velocity(g)));
      l += s.particles.inertia[g] * lift_spin<D>(s.particles.spin(g));
    }
    return l;
  };
  dynamics::prepare(s);
  const Vec<3> p0 = momentum(), l0 = angular_momentum();
  bool touched = false, slid = false;
  for (int k = 0; k < 3000; ++k) {
    dynamics::step(s);
    for (std::size_t c = 0; c < s.pairs.size(); ++c) {
      touched |= s.pairs.history.normal_force[c] > 0.0;
      slid |= s.pairs.history.sliding[c] != 0;
    }
  }
  ASSERT_TRUE(touched);
  EXPECT_TRUE(slid) << "the collision should reach the Coulomb cone";
  // The spins changed: the tangential force did work on them.
  EXPECT_GT(std::abs(lift_spin<D>(s.particles.spin(0))[2] - 3.0), 1e-2);
  const std::string label = std::string(D == 2 ? "2D" : "3D") + (hertz ? ", Hertz" : ", linear");
  EXPECT_LT((momentum() - p0).norm(), 1e-13 * p0.norm()) << label;
  EXPECT_LT((angular_momentum() - l0).norm(), 1e-12 * l0.norm()) << label;
}

}  // namespace

TEST(PairConservation, ObliqueFrictionalCollisionConservesMomentaIn2D) {
  check_oblique_collision<2>(false);
  check_oblique_collision<2>(true);
}

TEST(PairConservation, ObliqueFrictionalCollisionConservesMomentaIn3D) {
  check_oblique_collision<3>(false);
  check_oblique_collision<3>(true);
}

namespace {

// Runs a gas with enough pairs for the parallel path of the force kernel (at least 2048: blocks
// resolved by several threads, then gathered per grain) on 1 and on 3 threads.
template <int D>
void check_same_run_on_one_and_three_threads(int grains, double solid_fraction) {
  scenarios::RandomGasDef def;
  def.grains = grains;
  def.diameter_min = 0.8;
  def.solid_fraction = solid_fraction;
  def.skin = 0.4;
  def.seed = 5;
  contact::ContactModel model;
  model.elastic = contact::HertzMindlin{1e5, 0.3};
  model.friction_coefficient = 0.3;
  model.damping_ratio = 0.1;
  auto run = [&](int threads) {
    const int before = omp_get_max_threads();
    omp_set_num_threads(threads);
    auto s = scenarios::random_gas_periodic<D>(def, model);
    s.time_step = dynamics::shortest_contact_period(s, 0.01) / 50.0;
    dynamics::prepare(s);
    for (int k = 0; k < 50; ++k) dynamics::step(s);
    omp_set_num_threads(before);
    return s;
  };
  const auto one = run(1);
  const auto many = run(3);
  std::size_t touching = 0;
  for (double fn : one.pairs.history.normal_force) touching += fn > 0.0 ? 1 : 0;
  std::printf("  %dD: %zu candidate pairs, %zu touching at the end\n", D, one.pairs.size(), touching);
  ASSERT_GT(one.pairs.size(), 4096u) << "too few pairs for the parallel path of the force kernel";
  ASSERT_GT(touching, 100u) << "too few contacts for the test to mean anything";
  for (int a = 0; a < D; ++a) {
    EXPECT_EQ(one.particles.x[a], many.particles.x[a]);
    EXPECT_EQ(one.particles.v[a], many.particles.v[a]);
  }
  for (int a = 0; a < kRotationDofs<D>; ++a) EXPECT_EQ(one.particles.w[a], many.particles.w[a]);
  EXPECT_EQ(one.energy.friction_dissipation, many.energy.friction_dissipation);
  EXPECT_EQ(one.energy.damping_dissipation, many.energy.damping_dissipation);
}

}  // namespace

TEST(Determinism, OneThreadAndSeveralGiveTheSameRun) { check_same_run_on_one_and_three_threads<2>(6000, 0.45); }

TEST(Determinism, OneThreadAndSeveralGiveTheSameRunIn3D) { check_same_run_on_one_and_three_threads<3>(3000, 0.28); }
