// NetworkOptions::excluded: grains kept out of the SEM network as rattlers, and the grains that
// this leaves with fewer force-carrying contacts than the rattler rule asks (2 with friction) out
// with them, as analysis::coordination removes rattlers again and again. NetworkOptions::
// anchored_contacts: the contacts of network grains with those left out, the outer side fixed.
#include <gtest/gtest.h>

#include "staircase/dynamics/forces.hpp"
#include "staircase/dynamics/integrator.hpp"
#include "staircase/sem/contact_network.hpp"
#include "staircase/sem/stiffness_matrix.hpp"

namespace staircase {
namespace {

// Two rows of three disks, far apart, each squeezed between the two walls of x, each disk touching
// its neighbours (the end ones a wall): every grain has two force-carrying contacts.
state::System<2> squeezed_rows() {
  state::System<2> s;
  s.cell.h = Mat<2>::Identity() * 10.0;
  s.cell.h(0, 0) = 2.99;
  s.cell.h_start = s.cell.h;
  s.cell.boundary.fill(geometry::AxisBoundary::walls);
  for (double y : {3.0, 7.0})
    for (int g = 0; g < 3; ++g) s.particles.add(Vec<2>(0.498 + 0.997 * g, y), 0.5, 1.0);
  s.contact.elastic = contact::LinearSpring{1.0e3, 0.5e3};
  s.contact.friction_coefficient = 0.3;
  s.neighbors.skin = 0.1;
  s.time_step = 1e-3;
  dynamics::prepare(s);
  dynamics::evaluate_forces(s);
  return s;
}

TEST(NetworkExclusion, EveryGrainIsInTheNetworkWithoutIt) {
  const state::System<2> s = squeezed_rows();
  const sem::ContactNetwork<2> net = sem::build_network(s);
  EXPECT_EQ(net.size(), 8u);  // per row, two pairs and two wall contacts
  for (int g = 0; g < 6; ++g) EXPECT_TRUE(net.in_network[g]) << g;
}

TEST(NetworkExclusion, AnExcludedGrainTakesTheGrainsItHeldAndNoOthers) {
  for (const int excluded : {0, 1}) {  // an end grain, the middle one of the first row
    const state::System<2> s = squeezed_rows();
    sem::NetworkOptions options;
    options.excluded.assign(6, false);
    options.excluded[excluded] = true;
    const sem::ContactNetwork<2> net = sem::build_network(s, options);
    // The first row unravels: each of its grains is left with one contact, then none.
    for (int g = 0; g < 3; ++g) EXPECT_FALSE(net.in_network[g]) << "excluded " << excluded << ", grain " << g;
    for (int g = 3; g < 6; ++g) EXPECT_TRUE(net.in_network[g]) << "excluded " << excluded << ", grain " << g;
    EXPECT_EQ(net.size(), 4u);
    for (std::size_t c = 0; c < net.size(); ++c) EXPECT_GE(net.grain_i[c], 3u);
    int walls = 0;
    for (int k = 0; k < 2; ++k) walls += net.dofs.wall[k] >= 0;
    EXPECT_EQ(net.dofs.size, 3 * 3 + walls);  // three grains (x, y, theta) and the mobile walls
    for (int g = 0; g < 3; ++g) EXPECT_EQ(net.dofs.translation[g], -1) << g;
  }
}

// A rattler pressed onto a network grain (one contact: out by the rattler rule) still pushes it in
// the dynamics' kernel. With anchored_contacts that contact is in the network, its rattler side
// without DOFs: the grain's row of K holds the contact's springs, K_N n n^T + K_T t t^T, and its
// out-of-balance force the contact's force, as the kernel has them.
TEST(NetworkExclusion, AnchoredContactsGiveTheNetworkTheRattlersSprings) {
  state::System<2> s = squeezed_rows();
  const double overlap = 1e-3;
  s.particles.add(Vec<2>(0.498 + 0.997, 3.0 + 1.0 - overlap), 0.5, 1.0);  // on top of grain 1
  dynamics::prepare(s);
  dynamics::evaluate_forces(s);
  sem::NetworkOptions plain;
  sem::NetworkOptions anchored;
  anchored.anchored_contacts = true;
  const sem::ContactNetwork<2> without = sem::build_network(s, plain);
  const sem::ContactNetwork<2> with = sem::build_network(s, anchored);
  ASSERT_FALSE(with.in_network[6]);  // the rattler
  ASSERT_TRUE(with.in_network[1]);
  ASSERT_EQ(with.size(), without.size() + 1);
  EXPECT_EQ(with.dofs.size, without.dofs.size);
  EXPECT_EQ(with.dofs.translation[6], -1);
  sem::StiffnessParts springs;
  springs.geometric = false;
  springs.load = false;
  const Eigen::MatrixXd k_with = Eigen::MatrixXd(sem::assemble_stiffness(s, with, springs, Vec<2>(Vec<2>::Zero())));
  const Eigen::MatrixXd k_without = Eigen::MatrixXd(sem::assemble_stiffness(s, without, springs, Vec<2>(Vec<2>::Zero())));
  const int tr = with.dofs.translation[1];
  const Eigen::Matrix2d block = (k_with - k_without).block<2, 2>(tr, tr);
  EXPECT_NEAR(block(0, 0), 0.5e3, 1e-9);  // K_T along x, the tangent
  EXPECT_NEAR(block(1, 1), 1.0e3, 1e-9);  // K_N along y, the normal
  EXPECT_NEAR(block(0, 1), 0.0, 1e-9);
  // Nothing else but grain 1's rotation (the lever of the tangential spring) changes.
  const int rot = with.dofs.rotation[1];
  Eigen::MatrixXd rest = k_with - k_without;
  for (int a : {tr, tr + 1, rot}) {
    rest.row(a).setZero();
    rest.col(a).setZero();
  }
  EXPECT_EQ(rest.cwiseAbs().maxCoeff(), 0.0);
  // The contact pushes grain 1 down with K_N times the overlap.
  const Eigen::VectorXd r_with = sem::out_of_balance(s, with, Vec<2>(Vec<2>::Zero()));
  const Eigen::VectorXd r_without = sem::out_of_balance(s, without, Vec<2>(Vec<2>::Zero()));
  EXPECT_NEAR(std::abs(r_with[tr + 1] - r_without[tr + 1]), 1.0e3 * overlap, 1e-6);
}

}  // namespace
}  // namespace staircase
