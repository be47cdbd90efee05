// The 3D stiffness matrix (theory 10.2) against central finite differences of the internal forces of
// two spheres in a periodic cell with its six strain DOFs, for each status, both sliding rules and
// both contact laws. The force function here is written from the contact law of the dynamics
// (interaction.hpp: F_T projected on the new tangent plane, turned about n by the mean spin, rescaled
// when a Hertz-Mindlin K_T falls, incremented by -K_T du_T, returned onto the cone), independently of
// the assembly.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "staircase/dynamics/forces.hpp"
#include "staircase/dynamics/integrator.hpp"
#include "staircase/sem/stiffness_matrix.hpp"

namespace staircase {
namespace {

constexpr double kFriction = 0.4;
constexpr double kRi = 0.5, kRj = 0.35;
constexpr int kDofs = 18;  // 2 x (3 translations + 3 rotations) + 6 strains

enum class Law { linear, hertz_mindlin };

struct Pair {
  state::System<3> system;
  sem::ContactNetwork<3> network;
  Law law;
  bool unloading;
};

contact::NormalResponse response(const Pair& p, double overlap) {
  const double r_eff = kRi * kRj / (kRi + kRj);
  return std::visit([&](const auto& law) { return law.normal(overlap, r_eff); }, p.system.contact.elastic);
}

// Sphere i inside a large periodic cell, sphere j touching it along a direction off every axis, with
// a tangential force of ratio F_T / (mu F_N) along a direction off the cell's axes too.
Pair make_pair(Law law, double tangential_ratio, sem::ContactStatus status, bool unloading = false) {
  state::System<3> s;
  s.cell.h = Mat<3>::Identity() * 10.0;
  s.cell.h_start = s.cell.h;
  s.cell.boundary.fill(geometry::AxisBoundary::periodic);
  const Vec<3> n = Vec<3>(0.6, 0.3, 0.74).normalized();
  const double overlap = law == Law::linear ? 0.02 : 0.004;
  const Vec<3> xi(5.0, 5.0, 5.0);
  s.particles.add(xi, kRi, 1.0);
  s.particles.add(xi + (kRi + kRj - overlap) * n, kRj, 1.0);
  if (law == Law::linear) s.contact.elastic = contact::LinearSpring{1.0e3, 0.6e3};
  else s.contact.elastic = contact::HertzMindlin{1.0e5, 0.3};
  s.contact.friction_coefficient = kFriction;
  s.neighbors.skin = 0.1;
  s.time_step = 1e-3;
  dynamics::prepare(s);
  Pair p{s, {}, law, unloading};
  const Vec<3> t = n.cross(Vec<3>(0.2, -1.0, 0.4)).normalized();
  p.system.pairs.history.set_tangential(0, tangential_ratio * kFriction * response(p, overlap).elastic_force * t);
  sem::NetworkOptions options;
  options.remove_rattlers = false;
  options.strain_dofs = true;
  p.network = sem::build_network(p.system, options);
  p.network.status[0] = status;
  p.network.normal_unloading.assign(1, unloading);
  return p;
}

Mat<3> strain_of(const Eigen::VectorXd& u) {
  Mat<3> e;
  e << u[12], 0.5 * u[15], 0.5 * u[16], 0.5 * u[15], u[13], 0.5 * u[17], 0.5 * u[16], 0.5 * u[17], u[14];
  return e;
}

// The generalized forces of the contact on (u_i, theta_i, u_j, theta_j, e_11, e_22, e_33, 2e_12,
// 2e_13, 2e_23) after the displacement u, the grains moving with the cell's strain: F on j and -F on
// i at levers R - h/2, and F . dl / de on the strains.
Eigen::VectorXd contact_forces(const Pair& p, const Eigen::VectorXd& u, sem::SlidingRule rule) {
  const auto& s = p.system;
  const Vec<3> l0 = s.particles.position(1) - s.particles.position(0);
  const Vec<3> n0 = l0.normalized();
  const double h0 = kRi + kRj - l0.norm();
  const Vec<3> f_t0 = p.network.tangential_force_3d[0];
  const Vec<3> ui = u.segment<3>(0), wi = u.segment<3>(3), uj = u.segment<3>(6), wj = u.segment<3>(9);
  const Mat<3> e = strain_of(u);
  // The linearized relative displacement of the contact points (what an increment of the springs sees).
  const Vec<3> du = uj - ui + e * l0 - ((kRi - 0.5 * h0) * wi + (kRj - 0.5 * h0) * wj).cross(n0);
  const double du_n = du.dot(n0);
  const Vec<3> du_t = du - du_n * n0;

  const Vec<3> l = l0 + uj - ui + e * l0;
  const Vec<3> n = l.normalized();
  const double h = kRi + kRj - l.norm();
  const contact::NormalResponse now = response(p, h), before = response(p, h0);
  // Transport as the dynamics does it: projected on the new plane with its magnitude kept, turned
  // about n by the mean spin, rescaled where K_T falls.
  Vec<3> trial = f_t0 - n.dot(f_t0) * n;
  trial *= f_t0.norm() / trial.norm();
  trial += (0.5 * (wi + wj).dot(n)) * n.cross(trial);
  trial *= f_t0.norm() / trial.norm();
  if (p.unloading) trial *= now.tangential_stiffness / before.tangential_stiffness;
  trial -= before.tangential_stiffness * du_t;
  double f_n = now.elastic_force;
  Vec<3> f_t = trial;
  switch (p.network.status[0]) {
    case sem::ContactStatus::sticking:
      break;
    case sem::ContactStatus::sliding:
      if (rule == sem::SlidingRule::associated) {
        const double kn = before.normal_stiffness, kt = before.tangential_stiffness;
        const double ka = kn * kt / (kt + kFriction * kFriction * kn);
        f_n = before.elastic_force - ka * (du_n + kFriction * f_t0.normalized().dot(du_t));
      }
      f_t = kFriction * f_n * trial.normalized();
      break;
    case sem::ContactStatus::open:
      f_n = 0.0;
      f_t.setZero();
      break;
  }
  const Vec<3> force = f_n * n + f_t;
  const Vec<3> moment = n.cross(force);
  Eigen::VectorXd f(kDofs);
  f.segment<3>(0) = -force;
  f.segment<3>(3) = -(kRi - 0.5 * h) * moment;
  f.segment<3>(6) = force;
  f.segment<3>(9) = -(kRj - 0.5 * h) * moment;
  for (int a = 0; a < 3; ++a) f[12 + a] = force[a] * l[a];
  f[15] = 0.5 * (force[0] * l[1] + force[1] * l[0]);
  f[16] = 0.5 * (force[0] * l[2] + force[2] * l[0]);
  f[17] = 0.5 * (force[1] * l[2] + force[2] * l[1]);
  return f;
}

Eigen::MatrixXd finite_difference_stiffness(const Pair& p, sem::SlidingRule rule) {
  const double step = 1e-6;
  Eigen::MatrixXd k(kDofs, kDofs);
  for (int col = 0; col < kDofs; ++col) {
    Eigen::VectorXd u = Eigen::VectorXd::Zero(kDofs);
    u[col] = step;
    const Eigen::VectorXd plus = contact_forces(p, u, rule);
    u[col] = -step;
    const Eigen::VectorXd minus = contact_forces(p, u, rule);
    k.col(col) = -(plus - minus) / (2.0 * step);
  }
  return k;
}

Eigen::MatrixXd assembled(const Pair& p, const sem::StiffnessParts& parts) {
  return Eigen::MatrixXd(sem::assemble_stiffness(p.system, p.network, parts, Vec<3>(Vec<3>::Zero())));
}

struct Case {
  const char* name;
  Law law;
  double tangential_ratio;
  sem::ContactStatus status;
  sem::SlidingRule rule;
  bool unloading;
};

class Stiffness3dByStatus : public ::testing::TestWithParam<Case> {};

// Tolerance 1e-6 of the largest entry; the geometric terms (F_N / d, F_T / d, F_T and the virial
// terms F l) are 1e-2 to 1e-1 of it here, so dropping them, or the rescaling, is far beyond it.
TEST_P(Stiffness3dByStatus, MatchesFiniteDifferencesOfTheInternalForces) {
  const Case& c = GetParam();
  const Pair p = make_pair(c.law, c.tangential_ratio, c.status, c.unloading);
  ASSERT_EQ(p.network.size(), 1u);
  ASSERT_EQ(p.network.dofs.size, kDofs);
  sem::StiffnessParts parts;
  parts.sliding_rule = c.rule;
  const Eigen::MatrixXd fd = finite_difference_stiffness(p, c.rule);
  const Eigen::MatrixXd k = assembled(p, parts);
  const double scale = std::max(1.0, fd.cwiseAbs().maxCoeff());
  EXPECT_LT((k - fd).cwiseAbs().maxCoeff(), 1e-6 * scale) << "K =\n" << k << "\nFD =\n" << fd;
  if (c.status != sem::ContactStatus::open) {
    parts.geometric = false;
    EXPECT_GT((assembled(p, parts) - fd).cwiseAbs().maxCoeff(), 1e-3 * scale) << "the geometric terms are not tested";
  }
}

INSTANTIATE_TEST_SUITE_P(
    Statuses, Stiffness3dByStatus,
    ::testing::Values(
        Case{"linear_sticking", Law::linear, 0.6, sem::ContactStatus::sticking, sem::SlidingRule::non_associated, false},
        Case{"linear_sliding_non_associated", Law::linear, 1.0, sem::ContactStatus::sliding,
             sem::SlidingRule::non_associated, false},
        Case{"linear_sliding_associated", Law::linear, 1.0, sem::ContactStatus::sliding, sem::SlidingRule::associated,
             false},
        Case{"linear_open", Law::linear, 0.0, sem::ContactStatus::open, sem::SlidingRule::non_associated, false},
        Case{"hertz_mindlin_sticking_loading", Law::hertz_mindlin, 0.6, sem::ContactStatus::sticking,
             sem::SlidingRule::non_associated, false},
        Case{"hertz_mindlin_sticking_unloading", Law::hertz_mindlin, 0.6, sem::ContactStatus::sticking,
             sem::SlidingRule::non_associated, true},
        Case{"hertz_mindlin_sliding_non_associated", Law::hertz_mindlin, 1.0, sem::ContactStatus::sliding,
             sem::SlidingRule::non_associated, false},
        Case{"hertz_mindlin_sliding_associated", Law::hertz_mindlin, 1.0, sem::ContactStatus::sliding,
             sem::SlidingRule::associated, true}),
    [](const ::testing::TestParamInfo<Case>& param_info) { return std::string(param_info.param.name); });

// The Mindlin rescaling is what separates a sticking Hertz-Mindlin contact that unloads from one
// that loads: the two tangents differ by F_T (dK_T / dh) / K_T (n . b), resolved above.
TEST(Stiffness3d, UnloadingHertzMindlinContactRescalesItsTangentialForce) {
  const Pair loading = make_pair(Law::hertz_mindlin, 0.6, sem::ContactStatus::sticking, false);
  const Pair unloading = make_pair(Law::hertz_mindlin, 0.6, sem::ContactStatus::sticking, true);
  const Eigen::MatrixXd difference = assembled(unloading, {}) - assembled(loading, {});
  const double f_t = loading.network.tangential_force_3d[0].norm();
  const double overlap = 0.004;
  // dK_T/dh / K_T = 1 / (2 h) for K_T proportional to sqrt(h): entries of order F_T / (2 h).
  EXPECT_GT(difference.cwiseAbs().maxCoeff(), 0.1 * f_t / (2.0 * overlap));
  EXPECT_LT(difference.cwiseAbs().maxCoeff(), 2.0 * f_t / (2.0 * overlap));
}

// A rigid rotation of the pair about its centre leaves every contact force's magnitude and its
// orientation relative to the pair unchanged: the spring part and the geometric part of K then sum,
// on the rigid rotation, to the rotation of the out-of-balance forces (the load stiffness of a
// rotating frame), which for one isolated pair is the turn of F itself: K U = -dtheta x f.
TEST(Stiffness3d, RigidRotationOnlyTurnsTheForces) {
  for (sem::ContactStatus status : {sem::ContactStatus::sticking, sem::ContactStatus::sliding}) {
    const Pair p = make_pair(Law::linear, status == sem::ContactStatus::sliding ? 1.0 : 0.6, status);
    const Eigen::MatrixXd k = assembled(p, {});
    const Vec<3> axis = Vec<3>(0.3, -0.5, 0.8).normalized();
    const Vec<3> centre = 0.5 * (p.system.particles.position(0) + p.system.particles.position(1));
    Eigen::VectorXd u = Eigen::VectorXd::Zero(kDofs);
    for (int g = 0; g < 2; ++g) {
      u.segment<3>(6 * g) = axis.cross(p.system.particles.position(g) - centre);
      u.segment<3>(6 * g + 3) = axis;
    }
    const Eigen::VectorXd f = contact_forces(p, Eigen::VectorXd::Zero(kDofs), sem::SlidingRule::non_associated);
    const Eigen::VectorXd ku = k * u;
    for (int block = 0; block < 4; ++block) {
      const Vec<3> expected = -axis.cross(Vec<3>(f.segment<3>(3 * block)));
      EXPECT_LT((Vec<3>(ku.segment<3>(3 * block)) - expected).norm(), 1e-9 * k.cwiseAbs().maxCoeff())
          << "block " << block << " status " << static_cast<int>(status);
    }
  }
}


// The tangent of a whole network against the dynamics' own contact update: 32 spheres of slightly
// different sizes on a jittered FCC lattice in a periodic cube (12 contacts each, every orientation,
// images across the cell), tangential forces of 0.3 mu F_N in random directions. A displacement U
// is applied as one time step of length 1 of the force kernel (forces.cpp) with the grains' velocities
// and spins equal to their displacements and rotations and the cell strained by E, positions moved
// to (I + E) x + u: the kernel then transports, increments and (if sliding) returns F_T exactly as
// in a DEM run. K must be minus the derivative of the resulting generalized forces. Sticking contacts
// (no contact on its cone) and frictionless ones keep the update smooth, so that central differences
// apply.
struct Lattice {
  state::System<3> system;
  sem::ContactNetwork<3> network;
};

Lattice make_lattice(double friction) {
  state::System<3> s;
  const double spacing = 1.0;  // FCC cube edge: nearest neighbours at 0.7071
  s.cell.h = Mat<3>::Identity() * 2.0 * spacing;
  s.cell.h_start = s.cell.h;
  s.cell.boundary.fill(geometry::AxisBoundary::periodic);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> jitter(-0.003, 0.003), size(0.358, 0.364);
  const Vec<3> basis[4] = {{0.0, 0.0, 0.0}, {0.5, 0.5, 0.0}, {0.5, 0.0, 0.5}, {0.0, 0.5, 0.5}};
  for (int x = 0; x < 2; ++x)
    for (int y = 0; y < 2; ++y)
      for (int z = 0; z < 2; ++z)
        for (const Vec<3>& b : basis) {
          const Vec<3> centre = spacing * (Vec<3>(x + 0.25, y + 0.25, z + 0.25) + b);
          s.particles.add(centre + Vec<3>(jitter(rng), jitter(rng), jitter(rng)), size(rng), 1.0);
        }
  s.contact.elastic = contact::LinearSpring{1.0e3, 0.6e3};
  s.contact.friction_coefficient = friction;
  s.contact.damping_ratio = 0.0;
  s.neighbors.skin = 0.1;
  s.time_step = 1e-3;
  dynamics::prepare(s);
  std::normal_distribution<double> gauss;
  for (std::size_t k = 0; k < s.pairs.size(); ++k) {
    const double f_n = s.pairs.history.normal_force[k];
    if (!(f_n > 0.0) || friction == 0.0) continue;
    const Vec<3> l = s.particles.position(s.pairs.j[k]) - s.particles.position(s.pairs.i[k]) +
                     s.cell.h * s.pairs.image_vector(k);
    const Vec<3> n = l.normalized();
    Vec<3> t(gauss(rng), gauss(rng), gauss(rng));
    t = (t - t.dot(n) * n).normalized();
    s.pairs.history.set_tangential(k, 0.3 * friction * f_n * t);
  }
  sem::NetworkOptions options;
  options.remove_rattlers = false;
  options.strain_dofs = true;
  Lattice lattice{s, sem::build_network(s, options)};
  return lattice;
}

// The contacts' generalized forces after the kernel's step by U (see above).
Eigen::VectorXd kernel_forces(const Lattice& lattice, const Eigen::VectorXd& u) {
  const auto& net = lattice.network;
  const auto& dofs = net.dofs;
  state::System<3> s = lattice.system;
  Mat<3> e;
  e << u[dofs.strain], 0.5 * u[dofs.strain + 3], 0.5 * u[dofs.strain + 4], 0.5 * u[dofs.strain + 3],
      u[dofs.strain + 1], 0.5 * u[dofs.strain + 5], 0.5 * u[dofs.strain + 4], 0.5 * u[dofs.strain + 5],
      u[dofs.strain + 2];
  const Mat<3> h0 = s.cell.h;
  for (std::size_t g = 0; g < s.particles.size(); ++g) {
    const Vec<3> move = u.segment<3>(dofs.translation[g]);
    const Vec<3> turn = u.segment<3>(dofs.rotation[g]);
    s.particles.set_position(g, (Mat<3>::Identity() + e) * s.particles.position(g) + move);
    s.particles.set_velocity(g, move);
    s.particles.set_spin(g, turn);
  }
  s.cell.h = (Mat<3>::Identity() + e) * h0;
  s.cell.h_dot = e * h0;
  s.time_step = 1.0;
  dynamics::compute_forces(s);
  Eigen::VectorXd f = Eigen::VectorXd::Zero(dofs.size);
  for (std::size_t c = 0; c < net.size(); ++c) {
    const std::size_t k = net.source[c];
    const std::uint32_t i = net.grain_i[c], j = net.grain_j[c];
    const Vec<3> l = s.particles.position(j) - s.particles.position(i) + s.cell.h * s.pairs.image_vector(k);
    const Vec<3> n = l.normalized();
    const double h = s.particles.radius[i] + s.particles.radius[j] - l.norm();
    const Vec<3> force = s.pairs.history.normal_force[k] * n + s.pairs.history.tangential(k);
    const Vec<3> moment = n.cross(force);
    f.segment<3>(dofs.translation[i]) -= force;
    f.segment<3>(dofs.translation[j]) += force;
    f.segment<3>(dofs.rotation[i]) -= (s.particles.radius[i] - 0.5 * h) * moment;
    f.segment<3>(dofs.rotation[j]) -= (s.particles.radius[j] - 0.5 * h) * moment;
    for (int a = 0; a < 3; ++a) f[dofs.strain + a] += force[a] * l[a];
    f[dofs.strain + 3] += 0.5 * (force[0] * l[1] + force[1] * l[0]);
    f[dofs.strain + 4] += 0.5 * (force[0] * l[2] + force[2] * l[0]);
    f[dofs.strain + 5] += 0.5 * (force[1] * l[2] + force[2] * l[1]);
  }
  return f;
}

// The out-of-balance force with the load sigma_k V(U) on the normal strains, V(U) the volume of the
// strained cell.
Eigen::VectorXd kernel_out_of_balance(const Lattice& lattice, const Eigen::VectorXd& u, const Vec<3>& stress) {
  Eigen::VectorXd r = kernel_forces(lattice, u);
  const int e = lattice.network.dofs.strain;
  const double volume = lattice.system.cell.volume() * (1.0 + u[e]) * (1.0 + u[e + 1]) * (1.0 + u[e + 2]);
  for (int a = 0; a < 3; ++a) r[e + a] -= stress[a] * volume;
  return r;
}

void expect_tangent_of_the_kernel(double friction) {
  const Lattice lattice = make_lattice(friction);
  const auto& net = lattice.network;
  ASSERT_GT(net.size(), 150u);  // about 12 contacts per sphere
  for (std::size_t c = 0; c < net.size(); ++c) {
    ASSERT_FALSE(net.is_wall(c));
    ASSERT_EQ(net.status[c], friction > 0.0 ? sem::ContactStatus::sticking : sem::ContactStatus::sliding);
  }
  const int size = net.dofs.size;
  ASSERT_EQ(size, 32 * 6 + 6);
  const double step = 1e-7;
  Eigen::MatrixXd fd(size, size);
  for (int col = 0; col < size; ++col) {
    Eigen::VectorXd u = Eigen::VectorXd::Zero(size);
    u[col] = step;
    const Eigen::VectorXd plus = kernel_forces(lattice, u);
    u[col] = -step;
    fd.col(col) = -(plus - kernel_forces(lattice, u)) / (2.0 * step);
  }
  sem::StiffnessParts parts;
  parts.load = false;
  const Eigen::MatrixXd k(sem::assemble_stiffness(lattice.system, net, parts, Vec<3>(Vec<3>::Zero())));
  const double scale = fd.cwiseAbs().maxCoeff();
  EXPECT_LT((k - fd).cwiseAbs().maxCoeff(), 1e-6 * scale);
  parts.geometric = false;
  const Eigen::MatrixXd spring(sem::assemble_stiffness(lattice.system, net, parts, Vec<3>(Vec<3>::Zero())));
  EXPECT_GT((spring - fd).cwiseAbs().maxCoeff(), 1e-3 * scale) << "the geometric terms are not tested";
}

// The load part: the applied stresses (unequal, as on a triaxial path) work on the strained volume.
// Shear strains change the volume only at second order, and carry no load.
TEST(Stiffness3d, LoadPartIsTheTangentOfTheAppliedStressOnTheStrainedCell) {
  const Lattice lattice = make_lattice(0.5);
  const Vec<3> stress(40.0, 55.0, 90.0);  // of the order of the lattice's own contact stress
  const int size = lattice.network.dofs.size;
  const double step = 1e-7;
  Eigen::MatrixXd fd(size, size);
  for (int col = 0; col < size; ++col) {
    Eigen::VectorXd u = Eigen::VectorXd::Zero(size);
    u[col] = step;
    const Eigen::VectorXd plus = kernel_out_of_balance(lattice, u, stress);
    u[col] = -step;
    fd.col(col) = -(plus - kernel_out_of_balance(lattice, u, stress)) / (2.0 * step);
  }
  const Eigen::MatrixXd k(sem::assemble_stiffness(lattice.system, lattice.network, {}, stress));
  EXPECT_LT((k - fd).cwiseAbs().maxCoeff(), 1e-6 * fd.cwiseAbs().maxCoeff());
  sem::StiffnessParts parts;
  parts.load = false;
  const Eigen::MatrixXd unloaded(sem::assemble_stiffness(lattice.system, lattice.network, parts, stress));
  EXPECT_GT((unloaded - fd).cwiseAbs().maxCoeff(), 0.5 * stress[0] * lattice.system.cell.volume());
}

// out_of_balance in 3D: each grain's net contact force and torque, and V (sigma_contact - sigma) on
// the strains, the same numbers as the kernel's forces.
TEST(Stiffness3d, OutOfBalanceIsTheKernelsForcesLessTheLoad) {
  const Lattice lattice = make_lattice(0.5);
  const Vec<3> stress(40.0, 55.0, 90.0);
  const Eigen::VectorXd r = sem::out_of_balance(lattice.system, lattice.network, stress);
  const Eigen::VectorXd expected = kernel_out_of_balance(lattice, Eigen::VectorXd::Zero(lattice.network.dofs.size), stress);
  EXPECT_LT((r - expected).cwiseAbs().maxCoeff(), 1e-12 * expected.cwiseAbs().maxCoeff());
  // The strain rows are V (sigma_contact - sigma): the Love-Weber stress of the contacts.
  const Mat<3> contact_stress = dynamics::love_weber_stress(lattice.system);
  for (int a = 0; a < 3; ++a)
    EXPECT_NEAR(r[lattice.network.dofs.strain + a], (contact_stress(a, a) - stress[a]) * lattice.system.cell.volume(),
                1e-9 * stress[a] * lattice.system.cell.volume());
}

TEST(Stiffness3d, IsTheTangentOfTheDynamicsContactUpdateOnAStickingNetwork) { expect_tangent_of_the_kernel(0.5); }

TEST(Stiffness3d, IsTheTangentOfTheDynamicsContactUpdateOnAFrictionlessNetwork) { expect_tangent_of_the_kernel(0.0); }

}  // namespace
}  // namespace staircase
