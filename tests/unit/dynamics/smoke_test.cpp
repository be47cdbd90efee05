#include <gtest/gtest.h>

#include "staircase/dynamics/forces.hpp"
#include "staircase/dynamics/integrator.hpp"

using namespace staircase;

TEST(Smoke, TwoDisksBounceApartElastically) {
  state::System<2> s;
  s.cell.h = Mat<2>::Identity() * 10.0;
  s.cell.boundary = {geometry::AxisBoundary::periodic, geometry::AxisBoundary::periodic};
  s.particles.add(Vec<2>(4.0, 5.0), 0.5, 1.0);
  s.particles.add(Vec<2>(5.2, 5.0), 0.5, 1.0);
  s.particles.set_velocity(0, Vec<2>(1.0, 0.0));
  s.particles.set_velocity(1, Vec<2>(-1.0, 0.0));
  s.contact.elastic = contact::LinearSpring{1e4, 5e3};
  s.neighbors.skin = 0.2;
  s.time_step = dynamics::shortest_contact_period(s, 0.0) / 100.0;
  dynamics::prepare(s);
  for (int k = 0; k < 5000; ++k) dynamics::step(s);
  EXPECT_NEAR(s.particles.velocity(0)[0], -1.0, 1e-3);
  EXPECT_NEAR(s.particles.velocity(1)[0], 1.0, 1e-3);
}
