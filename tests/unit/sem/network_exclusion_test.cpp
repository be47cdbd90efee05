// NetworkOptions::excluded: grains kept out of the SEM network as rattlers, and the grains that
// this leaves with fewer force-carrying contacts than the rattler rule asks (2 with friction) out
// with them, as analysis::coordination removes rattlers again and again.
#include <gtest/gtest.h>

#include "staircase/dynamics/forces.hpp"
#include "staircase/dynamics/integrator.hpp"
#include "staircase/sem/contact_network.hpp"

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

}  // namespace
}  // namespace staircase
