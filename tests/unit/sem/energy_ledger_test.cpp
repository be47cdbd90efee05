// The SEM energy ledger (sem/energy_ledger.hpp) on one disk pressed between the two y walls of a
// walled cell, against hand integrals: the elastic energy of the wall springs, the work of wall
// loads that change linearly while the face area changes too (a quadratic integrand), the
// dissipation of a contact sliding on a frictional wall, and the booking of an energy jump.
#include <gtest/gtest.h>

#include <cmath>

#include "staircase/dynamics/integrator.hpp"
#include "staircase/sem/energy_ledger.hpp"

#include "walled_box.hpp"

namespace staircase {
namespace {

constexpr double kNormal = 1.0e3, kTangential = 0.5e3, kWallFriction = 0.4;
constexpr double kLx = 20.0, kLy = 10.0, kOverlap = 0.01;  // overlap with each y wall
constexpr double kRadius = 0.5 * kLy + kOverlap;

struct Disk {
  state::System<2> system;
  sem::ContactNetwork<2> network;
};

// Both walls of each axis: the lower fixed, the upper stress-controlled (a DOF of the network).
Disk make_disk() {
  auto s = scenarios::walled_box(kLx, kLy);
  for (auto& d : s.cell.driver) d.control = geometry::AxisControl::stress;
  s.particles.add(Vec<2>(0.5 * kLx, 0.5 * kLy), kRadius, 1.0);
  s.contact.elastic = contact::LinearSpring{kNormal, kTangential};
  s.contact.wall_friction_coefficient = kWallFriction;
  s.neighbors.skin = 0.1;
  s.time_step = 1e-3;
  dynamics::prepare(s);
  sem::NetworkOptions options;
  options.remove_rattlers = false;
  Disk d{s, sem::build_network(s, options)};
  return d;
}

std::size_t contact_with(const sem::ContactNetwork<2>& net, int wall) {
  for (std::size_t c = 0; c < net.size(); ++c)
    if (net.wall[c] == wall) return c;
  ADD_FAILURE() << "no contact with wall " << wall;
  return 0;
}

TEST(EnergyLedger, ElasticEnergyOfTheWallSprings) {
  const Disk d = make_disk();
  ASSERT_EQ(d.network.size(), 2u);
  EXPECT_NEAR(sem::network_elastic_energy(d.system, d.network), 2 * 0.5 * kNormal * kOverlap * kOverlap, 1e-12);
}

// The upper y wall moves in by 0.002 while its stress goes from 1 to 3; the upper x wall moves out
// by 0.05 (the face area of the y wall, L_x, grows with it) under a constant stress 0.5.
TEST(EnergyLedger, WorkOfLoadsAndFaceAreasThatChangeAlongTheMove) {
  Disk d = make_disk();
  auto& s = d.system;
  sem::EnergyLedger ledger;
  ledger.start(s, d.network);
  const Vec<2> before(0.5, 1.0), after(0.5, 3.0);
  const double d_ly = -0.002, d_lx = 0.05;
  ledger.before_move(s, d.network, before);
  s.cell.h(1, 1) += d_ly;
  s.cell.h(0, 0) += d_lx;
  const std::vector<double> du_t(d.network.size(), 0.0);
  ledger.after_move(s, d.network, du_t, after);
  const auto e = ledger.balance(s, d.network);
  // y: -d_ly int_0^1 (1 + 2 t)(L_x + d_lx t) dt; x: -d_lx 0.5 int_0^1 (L_y + d_ly t) dt.
  const double work_y = -d_ly * (kLx + 0.5 * d_lx + 2.0 * (0.5 * kLx + d_lx / 3.0));
  const double work_x = -d_lx * 0.5 * (kLy + 0.5 * d_ly);
  EXPECT_NEAR(e.boundary_work, work_y + work_x, 1e-13);
  const double h_top = kOverlap - d_ly;
  EXPECT_NEAR(e.elastic_change, 0.5 * kNormal * (h_top * h_top - kOverlap * kOverlap), 1e-12);
  EXPECT_EQ(e.friction_dissipation, 0.0);
  EXPECT_NEAR(e.residual, e.boundary_work - e.elastic_change, 1e-15);
  EXPECT_EQ(e.released, 0.0);
}

// The lower contact slides on the wall at F_T = mu F_N while the disk moves along it by 0.003:
// the whole tangential increment is plastic, the dissipation mu F_N times the slip.
TEST(EnergyLedger, SlidingOnAFrictionalWallDissipatesMuFnTimesTheSlip) {
  Disk d = make_disk();
  auto& s = d.system;
  auto& net = d.network;
  const std::size_t c = contact_with(net, 2 * 1);  // the lower (fixed) y wall
  const double f_n = kNormal * kOverlap;
  net.status[c] = sem::ContactStatus::sliding;
  // F_T on the wall along +x opposes the wall's motion relative to the disk, -x: it slides.
  net.slide_sign[c] = 1.0;
  net.tangential_force[c] = kWallFriction * f_n;
  sem::EnergyLedger ledger;
  ledger.start(s, net);
  ledger.before_move(s, net, Vec<2>::Zero());
  const double slip = 0.003;
  s.particles.x[0][0] += slip;
  // The contact point's tangential displacement: the wall's (0) less the disk's, along t = (1, 0).
  std::vector<double> du_t(net.size(), 0.0);
  du_t[c] = -slip;
  ledger.after_move(s, net, du_t, Vec<2>::Zero());
  const auto e = ledger.balance(s, net);
  EXPECT_NEAR(e.friction_dissipation, kWallFriction * f_n * slip, 1e-12 * kWallFriction * f_n * slip);
  EXPECT_NEAR(e.elastic_change, 0.0, 1e-15);
  EXPECT_EQ(e.boundary_work, 0.0);
}

// An energy change between moves (here the tangential force of a sticking contact set to zero, as
// a contact that opens) is booked as released, in friction_dissipation, not left in the residual.
TEST(EnergyLedger, EnergyLostBetweenMovesIsReleased) {
  Disk d = make_disk();
  auto& net = d.network;
  const std::size_t c = contact_with(net, 2 * 1 + 1);
  net.status[c] = sem::ContactStatus::sticking;
  net.tangential_force[c] = 1.5;
  sem::EnergyLedger ledger;
  ledger.start(d.system, net);
  net.tangential_force[c] = 0.0;
  const auto e = ledger.balance(d.system, net);
  EXPECT_NEAR(e.released, 0.5 * 1.5 * 1.5 / kTangential, 1e-15);
  EXPECT_NEAR(e.friction_dissipation, e.released, 1e-18);
  EXPECT_NEAR(e.residual, 0.0, 1e-15);
}

}  // namespace
}  // namespace staircase
