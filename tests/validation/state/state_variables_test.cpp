// Micromechanical state variables (theory 13) on prepared packings: a frictionless packing at large
// stiffness has neither self-stresses nor mechanisms beyond the few contacts of finite stiffness;
// along a SIC test the energy ledger balances the work of the walls.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "prepared_sample.hpp"
#include "staircase/analysis/state_measures.hpp"
#include "staircase/dynamics/integrator.hpp"
#include "staircase/experiment/protocol_config.hpp"
#include "staircase/experiment/state_columns.hpp"
#include "staircase/io/config.hpp"
#include "staircase/experiment/system_builder.hpp"
#include "staircase/loading/biaxial_sic.hpp"
#include "staircase/prep/protocol.hpp"
#include "staircase/limit/indeterminacy.hpp"

namespace staircase {
namespace {

// Frictionless disks between two stress-controlled walls at kappa = 1e5 (as in
// Preparation.FrictionlessDisksAreIsostatic): isostatic, so h = k = 0 but for the excess contacts
// of a finite stiffness (Delta z ~ kappa^-1/2, under one contact in 150 grains) and the grains at
// the threshold of the rattler rule: a couple of units, well below the 5 to 15 % of the equations
// that a frictional packing has.
TEST(StateVariables, FrictionlessPackingIsIsostatic) {
  const auto s = scenarios::prepared_sample<2>({"sample.n=150", "contact.kappa=1e5", "contact.friction=0", "sample.seed=4"});
  const auto h = limit::indeterminacy(s);
  RecordProperty("indeterminacy", std::to_string(h.degree));
  RecordProperty("mechanisms", std::to_string(h.mechanisms));
  EXPECT_EQ(h.dofs, 2 * h.grains + 2);  // rotations dropped, the two mobile walls
  EXPECT_EQ(h.degree - h.mechanisms, h.unknowns - h.dofs);
  EXPECT_LE(h.degree, 3) << "contacts " << h.contacts << ", grains " << h.grains;
  EXPECT_LE(h.mechanisms, 3) << "contacts " << h.contacts << ", grains " << h.grains;
}

// The same sample with friction: strongly hyperstatic, and without mechanisms.
TEST(StateVariables, FrictionalPackingIsHyperstatic) {
  const auto s = scenarios::prepared_sample<2>({"sample.n=200", "contact.kappa=1e4", "sample.seed=11"});
  const auto h = limit::indeterminacy(s);
  EXPECT_GT(h.degree, 0.05 * static_cast<double>(h.dofs));
  EXPECT_EQ(h.mechanisms, 0);
}

// SIC to q = 0.2 P on 200 disks (friction 0.25, kappa 1e4): at every recorded equilibrium the work
// of the walls equals the elastic energy change plus the frictional and viscous dissipation and
// the kinetic energy to 1e-3 of the work; friction and damping dissipate, and loading has d2W > 0.
TEST(StateVariables, SicEnergyBalance) {
  auto s = scenarios::prepared_sample<2>({"sample.n=200", "contact.kappa=1e4", "sample.seed=11"});
  s.energy = {};
  dynamics::prepare(s);
  experiment::StateColumns<2> columns(false);
  columns.start(s);
  const auto names = columns.names();
  auto at = [&](const std::vector<double>& v, const std::string& name) {
    return v[static_cast<std::size_t>(std::find(names.begin(), names.end(), name) - names.begin())];
  };
  loading::SicDef def;
  def.pressure = 1.0;
  def.dq = 1e-2;
  def.max_q = 0.2;
  def.relaxation.criterion.tolerance = 1e-5;
  def.relaxation.criterion.reference_pressure = 1.0;
  def.relaxation.max_steps = 400000;
  def.relaxation.check_interval = 200;
  std::vector<std::vector<double>> rows;
  const auto outcome = loading::run_sic_test<2>(
      s, def, [&](state::System<2>& sys, const loading::SicPoint&, const dynamics::EquilibriumReport&) {
        rows.push_back(columns.values(sys, analysis::measure_state(sys, def.relaxation.criterion)));
      });
  ASSERT_TRUE(outcome.complete) << outcome.reason;
  ASSERT_EQ(rows.size(), 21u);
  double worst = 0.0;
  for (std::size_t k = 1; k < rows.size(); ++k) {
    const double work = at(rows[k], "boundary_work");
    ASSERT_GT(work, 0.0);
    worst = std::max(worst, std::abs(at(rows[k], "energy_residual")) / work);
    EXPECT_GT(at(rows[k], "macro_second_order_work"), 0.0) << "row " << k;
  }
  RecordProperty("worst_relative_residual", std::to_string(worst));
  EXPECT_LT(worst, 1e-3);
  EXPECT_GT(at(rows.back(), "friction_dissipation"), 0.0);
  EXPECT_GT(at(rows.back(), "viscous_dissipation"), 0.0);
}

}  // namespace
}  // namespace staircase
