// The watchdog of the integration loops (dynamics/state_guard.hpp): a state that leaves the
// numbers stops the loop at once with the step, the grain and the quantity named, and the step
// budget of a relaxation is exact whatever its check interval.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "square_lattice.hpp"
#include "staircase/dynamics/equilibrium.hpp"
#include "staircase/dynamics/integrator.hpp"
#include "staircase/dynamics/relaxation.hpp"
#include "staircase/dynamics/state_guard.hpp"

using namespace staircase;

namespace {

// A compressed 4 x 4 square lattice of disks (stiffness 1e3, overlap 0.02), walled or periodic.
state::System<2> lattice(bool walls) {
  const contact::ContactModel model = scenarios::soft_springs();
  scenarios::SquareLatticeDef def;
  def.cells_per_side = 4;
  def.radius = 0.5;
  def.overlap = 0.02;
  def.walls = walls;
  auto s = scenarios::square_lattice<2>(def, model);
  s.neighbors.skin = 0.1;
  dynamics::prepare(s);
  return s;
}

std::string blow_up_message(state::System<2>& s, long long max_steps) {
  try {
    for (long long k = 0; k < max_steps; ++k) dynamics::step(s);
  } catch (const dynamics::StateBlowUp& e) {
    EXPECT_EQ(e.step(), s.steps);
    return e.what();
  }
  return "";
}

}  // namespace

// One grain shot at 1e6 times any speed of the lattice: it crosses the cell in a step, and the
// step that moves it says so, naming it (the next rebuild would bin it far outside).
TEST(StateGuard, GrainThatCrossesTheCellInOneStepStopsTheLoop) {
  for (bool walls : {false, true}) {
    auto s = lattice(walls);
    s.time_step = 1e-3;
    s.particles.v[0][5] = 1e7;
    const std::string what = blow_up_message(s, 10);
    ASSERT_FALSE(what.empty()) << "walls " << walls;
    EXPECT_NE(what.find("at step 1:"), std::string::npos) << what;
    EXPECT_NE(what.find("grain 5"), std::string::npos) << what;
    EXPECT_NE(what.find("more than the cell"), std::string::npos) << what;
  }
}

TEST(StateGuard, PositionThatIsNotFiniteStopsTheLoop) {
  auto s = lattice(false);
  s.time_step = 1e-3;
  s.particles.v[1][3] = std::numeric_limits<double>::quiet_NaN();
  const std::string what = blow_up_message(s, 10);
  EXPECT_NE(what.find("grain 3 has a position that is not finite"), std::string::npos) << what;
}

// A time step 50 times the contact period: the lattice explodes within a few steps instead of
// integrating NaN for the whole budget.
TEST(StateGuard, UnstableTimeStepEndsWithinAFewSteps) {
  auto s = lattice(true);
  s.time_step = 50.0 * dynamics::shortest_contact_period(s, 0.02);
  s.particles.v[0][0] = 1e-3;  // break the lattice's symmetry
  const std::string what = blow_up_message(s, 1000);
  ASSERT_FALSE(what.empty());
  EXPECT_LT(s.steps, 100) << what;
  EXPECT_NE(what.find("time step"), std::string::npos) << what;
}

TEST(StateGuard, WallThatRunsAwayStopsTheLoop) {
  auto s = lattice(true);
  s.time_step = 1e-3;
  s.cell.driver[1].control = geometry::AxisControl::strain_rate;
  s.cell.driver[1].strain_rate = std::numeric_limits<double>::infinity();
  const std::string what = blow_up_message(s, 10);
  EXPECT_NE(what.find("the cell length along axis 1"), std::string::npos) << what;
}

// std::max passes a NaN over: without the guard a NaN force reads as a grain in equilibrium.
TEST(StateGuard, EquilibriumCheckRefusesANanForce) {
  auto s = lattice(false);
  dynamics::EquilibriumCriterion c;
  c.reference_pressure = 1.0;
  EXPECT_NO_THROW(dynamics::check_equilibrium(s, c));
  s.particles.f[0][7] = std::numeric_limits<double>::quiet_NaN();
  try {
    dynamics::check_equilibrium(s, c);
    FAIL() << "a NaN force passed the equilibrium check";
  } catch (const dynamics::StateBlowUp& e) {
    EXPECT_NE(std::string(e.what()).find("grain 7 has a force that is not finite"), std::string::npos) << e.what();
  }
}

// The last check of a relaxation comes at its budget, not at the next multiple of the check interval.
TEST(StateGuard, RelaxationBudgetIsExactWhateverTheCheckInterval) {
  auto s = lattice(true);
  s.particles.v[0][0] = 1.0;  // never at rest within the budget
  s.time_step = 1e-3;
  dynamics::RelaxationDef def;
  def.method = dynamics::Relaxation::dynamics;
  def.criterion.reference_pressure = 1.0;
  def.criterion.tolerance = 1e-12;
  def.max_steps = 300;
  def.check_interval = 100000;
  const long long before = s.steps;
  const dynamics::RelaxationOutcome out = dynamics::relax_to_equilibrium<2>(s, def, {});
  EXPECT_FALSE(out.converged);
  EXPECT_EQ(out.steps, 300);
  EXPECT_EQ(s.steps - before, 300);
}
