// theory 4.3: the tangential force is carried along with the contact, so that a rigid-body rotation of
// a loaded pair in contact leaves |F_T|, F_N and the orientation of F_T relative to the pair
// unchanged: after a rotation Q of the pair, F_T = Q F_T(0) and F_N = F_N(0).
//
// The pair is driven through the rigid motion by the integrator itself: the grains are made so heavy
// that their contact forces cannot change their motion, and before every step their velocities are
// set to the chord of the rigid rotation over that step (x(t + dt) - x(t)) / dt and their spins to
// the rotation rate, so that the drift lands exactly on the rotated positions.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>

#include "staircase/dynamics/integrator.hpp"

using namespace staircase;

namespace {

template <int D>
Mat<D> rotation(double angle, const Vec<3>& axis) {
  if constexpr (D == 2) {
    (void)axis;
    return Eigen::Rotation2Dd(angle).toRotationMatrix();
  } else {
    return Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
  }
}

struct Rotated {
  double tangential_ratio;   // |F_T| / |F_T(0)|
  double direction_error;    // |F_T - Q F_T(0)| / |F_T(0)|
  double normal_ratio;       // F_N / F_N(0)
};

// Rotates a pair with the given overlap h and a stored tangential force F_T(0) by `angle` about
// `axis` (3D) or z (2D), in `steps` steps of the integrator.
template <int D>
Rotated rotate_loaded_pair(const Vec<D>& normal, const Vec<D>& tangential_direction, const Vec<3>& axis, double angle,
                           int steps, double overlap) {
  state::System<D> s;
  s.cell.h = Mat<D>::Identity() * 10.0;
  s.cell.h_start = s.cell.h;
  s.cell.boundary.fill(geometry::AxisBoundary::periodic);
  const double ri = 0.5, rj = 0.4;
  const Vec<D> centre = Vec<D>::Constant(5.0);
  // Heavy grains (density 1e12): the contact forces change the velocities by about 1e-14 per step.
  s.particles.add(centre - 0.5 * (ri + rj - overlap) * normal, ri, 1e12);
  s.particles.add(centre + 0.5 * (ri + rj - overlap) * normal, rj, 1e12);
  const double k_n = 1e4, k_t = 0.5e4, mu = 0.5;
  s.contact.elastic = contact::LinearSpring{k_n, k_t};
  s.contact.friction_coefficient = mu;
  s.neighbors.skin = 0.05;
  const double rate = 1.0;  // [rad / time]
  s.time_step = angle / rate / steps;
  dynamics::prepare(s);
  EXPECT_EQ(s.pairs.size(), 1u);
  // A tangential spring loaded to half the Coulomb bound, F_T(0) = (mu F_N / 2) t.
  const double f_n0 = k_n * overlap;
  const Vec<D> ft0 = 0.5 * mu * f_n0 * tangential_direction.normalized();
  s.pairs.history.set_tangential(0, ft0);
  s.pairs.history.tangential_stiffness[0] = k_t;

  const Vec<D> x0i = s.particles.position(0), x0j = s.particles.position(1);
  RotVec<D> spin;
  if constexpr (D == 2) spin[0] = rate;
  else spin = rate * axis.normalized();
  for (int k = 0; k < steps; ++k) {
    const Mat<D> q_now = rotation<D>(rate * s.time_step * k, axis);
    const Mat<D> q_next = rotation<D>(rate * s.time_step * (k + 1), axis);
    s.particles.set_velocity(0, (q_next - q_now) * (x0i - centre) / s.time_step);
    s.particles.set_velocity(1, (q_next - q_now) * (x0j - centre) / s.time_step);
    s.particles.set_spin(0, spin);
    s.particles.set_spin(1, spin);
    dynamics::step(s);
  }
  const Mat<D> q = rotation<D>(angle, axis);
  const Vec<D> ft = s.pairs.history.tangential(0);
  return {ft.norm() / ft0.norm(), (ft - q * ft0).norm() / ft0.norm(), s.pairs.history.normal_force[0] / f_n0};
}

void report(const char* what, const Rotated& r) {
  std::printf("  [closed form] %-32s |F_T|/|F_T0| - 1 = %+.2e, |F_T - Q F_T0|/|F_T0| = %.2e, F_N/F_N0 - 1 = %+.2e\n",
              what, r.tangential_ratio - 1.0, r.direction_error, r.normal_ratio - 1.0);
}

}  // namespace

TEST(TangentialTransport, RigidRotationOfLoadedPairKeepsTangentialForce2D) {
  // A quarter turn, 2000 steps. A scheme that measured the tangential increment at lever arms that
  // do not turn rigidly with the pair (R_i and R_j, contact points h apart) would add K_T h theta =
  // 3.1 |F_T(0)| here, and the spring would end on the Coulomb cone.
  const Vec<2> n = Vec<2>(std::cos(0.3), std::sin(0.3));
  const Vec<2> t(-n[1], n[0]);
  for (double sign : {1.0, -1.0}) {
    const Rotated r = rotate_loaded_pair<2>(n, sign * t, Vec<3>::UnitZ(), 0.5 * std::numbers::pi, 2000, 0.01);
    report(sign > 0 ? "2D, F_T along +t" : "2D, F_T along -t", r);
    EXPECT_NEAR(r.tangential_ratio, 1.0, 1e-3);
    EXPECT_LT(r.direction_error, 1e-3);
    EXPECT_NEAR(r.normal_ratio, 1.0, 1e-9);
  }
}

TEST(TangentialTransport, RigidRotationOfLoadedPairKeepsTangentialForce3D) {
  // Rotation axis oblique to the normal, so that both the tilt of the normal (projection onto the
  // new tangent plane) and the twist about it (mean spin) are exercised.
  //
  // Time discretisation: the half-step velocities are chords of the rotation, centred on t + dt/2,
  // while the spin term w x l n uses the normal at t + dt. For an axis oblique to n the two differ
  // by d (w.n) w_perp dt / 2 in the tangent plane, a relative velocity that loads the spring at
  // first order in dt: after a rotation theta, about 0.1 theta (w dt) K_T d / |F_T(0)| here. In a
  // quasistatic run w dt is 1e-8 or less; here the overlap is large (h = 0.05, so that
  // K_T d / |F_T(0)| = 36) and a quarter turn takes 20000 steps, which leaves about 5e-4, inside
  // the 2e-3 tolerance. The lever-arm error of the 2D test would still be 3.1 |F_T(0)|.
  const Vec<3> n = Vec<3>(1.0, 0.4, -0.3).normalized();
  const Vec<3> t1 = n.cross(Vec<3>::UnitZ()).normalized();
  const Vec<3> t2 = n.cross(t1);
  const Vec<3> axis = Vec<3>(0.2, -0.5, 1.0);
  for (const Vec<3>& t : {t1, t2, Vec<3>(t1 + 2.0 * t2)}) {
    const Rotated r = rotate_loaded_pair<3>(n, t, axis, 0.5 * std::numbers::pi, 20000, 0.05);
    report("3D", r);
    EXPECT_NEAR(r.tangential_ratio, 1.0, 2e-3);
    EXPECT_LT(r.direction_error, 2e-3);
    EXPECT_NEAR(r.normal_ratio, 1.0, 1e-9);
  }
  // A rotation about the normal itself: only the twist of the mean spin turns F_T.
  const Rotated r = rotate_loaded_pair<3>(n, t1, n, 0.5 * std::numbers::pi, 2000, 0.05);
  report("3D, about the normal", r);
  EXPECT_NEAR(r.tangential_ratio, 1.0, 1e-3);
  EXPECT_LT(r.direction_error, 1e-3);
}
