// A network whose whole SEM path is known by hand (theory 10.3): the symmetric rhombus of four disks
// L, R (on the lateral walls), T, B (on the axial walls), each touching its two neighbours along
// branch vectors at a = 45 degrees; frictionless walls, grain friction mu = tan(phi), linear springs.
//
// The path. Under the biaxial load (lateral P, axial P + q) the network and the load keep both
// mirror symmetries, so no disk turns and the four grain contacts carry the same F_N and F_T
// (F_T > 0 along t = (-sin a, cos a) for the contact L -> T). Balance of T and of L (their wall
// forces pass through their centres):
//   (P + q) W = N_top  = 2 (F_N sin a + F_T cos a),      P H = N_side = 2 (F_N cos a - F_T sin a),
// W, H the box sides. At q = 0 the isotropic state has F_T = 0 and F_N = P W / (2 sin a). Loading
// flattens the rhombus: a falls, the tangential springs take F_T = K_T int d da ~ K_T d0 (a0 - a)
// (no rotation: du_T = d da, d = |l|). The statuses: all four grain contacts stick (no event)
// until F_T / F_N reaches mu, the one event, reached by all four together; then every disk has both
// grain contacts sliding and the rhombus is a mechanism (it flattens at constant load): q1 is the
// event load. With F_T = mu F_N the balance gives the limit-analysis closed form on the geometry
// of that state,
//   q1 / P = (H / W) tan(a + phi) - 1,
// and the geometry there follows from the springs (overlaps: walls N / K_N, grains F_N / K_N):
//   F_N = P H / (2 (cos a - mu sin a)),   d = 2R - F_N / K_N,   a = a0 - mu F_N / (K_T d0),
//   W = 2 (d cos a + R - P H / K_N),      H = 2 (d sin a + R - (P + q1) W / K_N),
// a fixed point reached in a few iterations (each one gains a factor P / K_N). Left out: the
// change of d along the path in the integral of F_T (relative 1e-5 of F_T, shifting a by 5e-11)
// and terms of second order in the strains (1e-10): the tolerance 1e-7 on q1 covers them, while an
// error of first order (a wrong geometry, lever or load term) is of order 1e-5 and fails it; the
// path's own location of the event is good to about 1e-8 (below).
// The rigid limit (K_N -> infinity): q1 / P = tan(45 deg + phi) - 1 = 2 mu / (1 - mu).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "staircase/dynamics/integrator.hpp"
#include "staircase/sem/path_following.hpp"

#include "walled_box.hpp"

namespace staircase {
namespace {

constexpr double kRadius = 0.5, kPressure = 1.0, kNormalStiffness = 1e5, kTangentialStiffness = 5e4;
const double kAngle = 0.25 * std::numbers::pi;

// The isotropic equilibrium state at P: F_T = 0, N_top = N_side = P W, F_N = P W / (2 sin a).
state::System<2> rhombus(double mu) {
  double side = 4.0 * kRadius, d = 2.0 * kRadius;
  for (int k = 0; k < 50; ++k) {
    const double grain_overlap = kPressure * side / (2.0 * std::sin(kAngle)) / kNormalStiffness;
    const double wall_overlap = kPressure * side / kNormalStiffness;
    d = 2.0 * kRadius - grain_overlap;
    side = 2.0 * (d * std::cos(kAngle) + kRadius - wall_overlap);
  }
  auto s = scenarios::walled_box(side, side);
  s.contact.elastic = contact::LinearSpring{kNormalStiffness, kTangentialStiffness};
  s.contact.friction_coefficient = mu;
  s.contact.wall_friction_coefficient = 0.0;
  s.neighbors.skin = 0.1;
  s.time_step = 1e-3;
  const double c = 0.5 * side, half = d * std::cos(kAngle);
  s.particles.add(Vec<2>(c - half, c), kRadius, 1.0);  // L
  s.particles.add(Vec<2>(c + half, c), kRadius, 1.0);  // R
  s.particles.add(Vec<2>(c, c + half), kRadius, 1.0);  // T
  s.particles.add(Vec<2>(c, c - half), kRadius, 1.0);  // B
  dynamics::prepare(s);
  return s;
}

struct EventState {
  double q, angle, distance, width, height;
};

// The fixed point of the comment above: the state where the four contacts reach the cone.
EventState event_by_hand(double mu) {
  const double d0 = 2.0 * kRadius - kPressure * rhombus(mu).cell.h(0, 0) / (2.0 * std::sin(kAngle)) / kNormalStiffness;
  EventState e{2.0 * mu / (1.0 - mu), kAngle, d0, 4.0 * kRadius, 4.0 * kRadius};
  for (int k = 0; k < 50; ++k) {
    const double f_n = kPressure * e.height / (2.0 * (std::cos(e.angle) - mu * std::sin(e.angle)));
    e.distance = 2.0 * kRadius - f_n / kNormalStiffness;
    e.angle = kAngle - mu * f_n / (kTangentialStiffness * d0);
    e.width = 2.0 * (e.distance * std::cos(e.angle) + kRadius - kPressure * e.height / kNormalStiffness);
    e.q = kPressure * (e.height / e.width * std::tan(e.angle + std::atan(mu)) - 1.0);
    e.height = 2.0 * (e.distance * std::sin(e.angle) + kRadius - (kPressure + e.q) * e.width / kNormalStiffness);
  }
  return e;
}

sem::SemDef definition(sem::SlidingRule rule) {
  sem::SemDef def;
  def.pressure = kPressure;
  def.max_q = 5.0;
  def.record_dq = 1e-3;
  def.tolerance = 1e-11;  // corrections to 1e-12 P a between records: q1 free of their residue
  // record_dq: see the event below.
  def.parts.sliding_rule = rule;
  return def;
}

TEST(SemRhombusPath, EventLoadAndStatusesFollowFromStaticsAndSprings) {
  for (double mu : {0.1, 0.25, 0.4}) {
    for (auto rule : {sem::SlidingRule::non_associated, sem::SlidingRule::associated}) {
      auto s = rhombus(mu);
      const EventState expected = event_by_hand(mu);
      std::size_t records = 0;
      const auto outcome = sem::follow_path(s, definition(rule), [&](state::System<2>& sys, const sem::SemPoint& p) {
        if (p.q >= expected.q) return;  // the last record, at q1
        ++records;
        // Before the event: no contact slides or opens, no disk turns, and the balance of T and L
        // gives F_T / F_N = tan(psi) with tan(a + psi) = N_top / N_side.
        EXPECT_EQ(p.sliding, 0u) << "q = " << p.q;
        EXPECT_EQ(p.open, 0u) << "q = " << p.q;
        EXPECT_EQ(p.events, 0) << "q = " << p.q;
        // Rotations: only the gear mode of the four-cycle (neighbours counter-rotating, no relative
        // slip at any contact), which costs nothing and which the tangent leaves to rounding.
        for (auto [i, j] : {std::pair{0, 2}, {0, 3}, {1, 2}, {1, 3}})
          EXPECT_NEAR(sys.particles.angle[i] + sys.particles.angle[j], 0.0, 1e-12) << "q = " << p.q;
        const Vec<2> branch = sys.particles.position(2) - sys.particles.position(0);
        const double a = std::atan2(branch[1], branch[0]);
        const double ratio = (kPressure + p.q) * sys.cell.h(0, 0) / (kPressure * sys.cell.h(1, 1));
        const double psi = std::atan(ratio) - a;
        for (std::size_t k = 0; k < sys.pairs.size(); ++k) {
          const double f_n = sys.pairs.history.normal_force[k];
          if (!(f_n > 0.0)) continue;
          EXPECT_NEAR(std::abs(sys.pairs.history.tangential(k).norm()) / f_n, std::tan(std::abs(psi)), 1e-8) << "q = " << p.q;
        }
      });
      ASSERT_FALSE(outcome.reached_max_q) << outcome.reason;
      EXPECT_GT(records, 3u);
      // The one event: the four contacts reach the cone together at q1. The path finds it with the
      // rates of the last solved response, reused across record cuts (theory 10.3: between events the
      // response is linear); their drift with the geometry, of relative order P / K_N per unit q,
      // shifts the event by about (P / K_N) record_dq: measured 1e-8 to 4e-8 with record_dq = 1e-3,
      // ten times more with 1e-2. A first-order error of the model (1e-5) is far outside.
      EXPECT_NEAR(outcome.q1 / expected.q, 1.0, 1e-7) << "mu = " << mu << ", " << outcome.reason;
      EXPECT_GE(outcome.events, 1);
      const Vec<2> branch = s.particles.position(2) - s.particles.position(0);
      EXPECT_NEAR(std::atan2(branch[1], branch[0]), expected.angle, 1e-9);  // changes of 1e-5, neglected terms 1e-10
      EXPECT_NEAR(s.cell.h(0, 0), expected.width, 1e-9);
      EXPECT_NEAR(s.cell.h(1, 1), expected.height, 1e-9);
      std::size_t at_cone = 0;
      for (std::size_t k = 0; k < s.pairs.size(); ++k) {
        const double f_n = s.pairs.history.normal_force[k];
        if (!(f_n > 0.0)) continue;
        EXPECT_NEAR(s.pairs.history.tangential(k).norm(), mu * f_n, 1e-8 * f_n);
        ++at_cone;
      }
      EXPECT_EQ(at_cone, 4u);
      // And its rigid limit, to the strains of order P / K_N (measured: 2e-4 relative at mu = 0.4).
      EXPECT_NEAR(outcome.q1 / (2.0 * mu / (1.0 - mu)), 1.0, 50.0 * kPressure / kNormalStiffness);
    }
  }
}

}  // namespace
}  // namespace staircase
