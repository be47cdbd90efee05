// Force indeterminacy h and mechanisms k (theory 13.1) on hand-built networks with counts worked out
// by hand, and on random networks against a dense rank-revealing decomposition of the same H.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>

#include "square_lattice.hpp"
#include "staircase/dynamics/integrator.hpp"
#include "staircase/limit/indeterminacy.hpp"

namespace staircase {
namespace {

contact::ContactModel linear_model(double mu) {
  contact::ContactModel model;
  model.elastic = contact::LinearSpring{100.0, 50.0};
  model.friction_coefficient = mu;
  return model;
}

// Three equal frictional disks touching in a triangle, far from the (fixed) walls. A disk with two
// sticking contacts would need its two forces on the chord between the contact points, which
// misses its centre: no self-stress (h = 0); the 6 contact constraints are independent and leave
// the 3 rigid motions of the triangle (k = 3).
TEST(Indeterminacy, TriangleOfThreeDisks) {
  state::System<2> s;
  s.cell.h = Mat<2>::Identity() * 10.0;
  s.cell.h_start = s.cell.h;
  s.cell.boundary.fill(geometry::AxisBoundary::walls);
  const double r = 0.5, d = 2.0 * r - 0.01;
  s.particles.add(Vec<2>(5.0, 5.0), r, 1.0);
  s.particles.add(Vec<2>(5.0 + d, 5.0), r, 1.0);
  s.particles.add(Vec<2>(5.0 + 0.5 * d, 5.0 + 0.5 * std::sqrt(3.0) * d), r, 1.0);
  s.contact = linear_model(0.5);
  s.neighbors.skin = 0.1;
  s.time_step = 1e-3;
  dynamics::prepare(s);
  const auto h = limit::indeterminacy(s);
  EXPECT_EQ(h.contacts, 3);
  EXPECT_EQ(h.unknowns, 6);
  EXPECT_EQ(h.dofs, 9);
  EXPECT_EQ(h.degree, 0);
  EXPECT_EQ(h.mechanisms, 3);
}

// Frictionless periodic square lattice of n x n disks (rotations dropped, one translation pinned):
// the normal forces of each row and column of contacts are uniform line tensions, 2n
// self-stresses; each row can slide along x and each column along y, 2n modes less the 2 of the
// rigid translation.
TEST(Indeterminacy, FrictionlessSquareLattice) {
  for (int n : {4, 5}) {
    auto s = scenarios::square_lattice<2>({n, 0.5, 0.01, 1.0, 0.0, false}, linear_model(0.0));
    dynamics::prepare(s);
    const auto h = limit::indeterminacy(s);
    EXPECT_EQ(h.unknowns, 2 * n * n);
    EXPECT_EQ(h.dofs, 2 * n * n - 2);
    EXPECT_EQ(h.degree, 2 * n) << n;
    EXPECT_EQ(h.mechanisms, 2 * n - 2) << n;
  }
}

// Frictional (sticking) periodic square lattice: the only mechanism is the checkerboard gear,
// theta_ij = (-1)^(i+j) theta, which exists when n is even; h follows from h - k = N_f - N_dof =
// 4 N - (3 N - 2).
TEST(Indeterminacy, FrictionalSquareLattice) {
  for (int n : {4, 5}) {
    auto s = scenarios::square_lattice<2>({n, 0.5, 0.01, 1.0, 0.0, false}, linear_model(0.5));
    dynamics::prepare(s);
    const auto h = limit::indeterminacy(s);
    const int grains = n * n, gear = n % 2 == 0 ? 1 : 0;
    EXPECT_EQ(h.mechanisms, gear) << n;
    EXPECT_EQ(h.degree, 4 * grains - (3 * grains - 2) + gear) << n;
  }
}

// Frictionless simple cubic lattice (3D): 3 n^2 line tensions, 3 n^2 sliding rows less 3.
TEST(Indeterminacy, FrictionlessCubicLattice) {
  const int n = 3;
  auto s = scenarios::square_lattice<3>({n, 0.5, 0.01, 1.0, 0.0, false}, linear_model(0.0));
  dynamics::prepare(s);
  const auto h = limit::indeterminacy(s);
  EXPECT_EQ(h.degree, 3 * n * n);
  EXPECT_EQ(h.mechanisms, 3 * n * n - 3);
}

// Random dense packings with random statuses (sticking, sliding, open): the sparse rank equals the
// rank of a dense SVD of the same matrix, and h - k = N_f - N_dof with N_f counted from statuses.
template <int D>
void check_random_networks(bool stress_controlled) {
  constexpr int R = kRotationDofs<D>;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int trial = 0; trial < 6; ++trial) {
    state::System<D> s;
    const double size = D == 2 ? 5.0 : 3.0;
    s.cell.h = Mat<D>::Identity() * size;
    s.cell.h_start = s.cell.h;
    s.cell.boundary.fill(geometry::AxisBoundary::periodic);
    for (int a = 0; a < D && stress_controlled; ++a) s.cell.driver[a].control = geometry::AxisControl::stress;
    const int grains = D == 2 ? 30 : 25;
    for (int g = 0; g < grains; ++g) {
      Vec<D> x;
      for (int a = 0; a < D; ++a) x[a] = size * unit(rng);
      s.particles.add(x, 0.45 + 0.2 * unit(rng), 1.0);
    }
    s.contact = linear_model(trial % 3 == 2 ? 0.0 : 0.4);
    s.neighbors.skin = 0.1;
    s.time_step = 1e-3;
    dynamics::prepare(s);
    auto net = sem::build_network(s);
    for (std::size_t c = 0; c < net.size(); ++c) {
      const double u = unit(rng);
      if (u < 0.15) net.status[c] = sem::ContactStatus::open;
      else if (u < 0.45 || net.friction[c] == 0.0) net.status[c] = sem::ContactStatus::sliding;
      net.slide_sign[c] = unit(rng) < 0.5 ? -1.0 : 1.0;
      if constexpr (D == 3) net.tangential_force_3d[c] = Vec<D>::Random();
    }
    auto m = limit::equilibrium_matrix(s, net);
    const auto h = limit::indeterminacy(s, net);
    ASSERT_GT(h.contacts, 0);
    const long long unknowns = D * (h.contacts - h.sliding) + h.sliding;
    const bool frictional = s.contact.friction_coefficient > 0.0;
    const long long dofs = (D + (frictional ? R : 0)) * h.grains - D + (stress_controlled ? D : 0);
    EXPECT_EQ(h.unknowns, unknowns);
    EXPECT_EQ(h.dofs, dofs);
    EXPECT_EQ(h.degree - h.mechanisms, unknowns - dofs);
    const Eigen::MatrixXd dense(m.transpose);
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(dense);
    svd.setThreshold(1e-9 / svd.singularValues()(0));
    EXPECT_EQ(h.rank, svd.rank()) << "trial " << trial;
  }
}

TEST(Indeterminacy, RandomNetworks2D) {
  check_random_networks<2>(false);
  check_random_networks<2>(true);
}

TEST(Indeterminacy, RandomNetworks3D) {
  check_random_networks<3>(false);
  check_random_networks<3>(true);
}

}  // namespace
}  // namespace staircase
