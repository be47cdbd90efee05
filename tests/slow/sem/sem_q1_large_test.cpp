// SEM's q1 against the first stair of SIC DEM on a sample of the study's middle size: 3025 disks,
// seed 21, prepared by cell steps (the gas following the walls, theory 9.1). The SEM ends near
// q/P = 0.743, where its axial compliance diverges; the DEM's increment after 0.747 is a rearrangement
// so slow that it does not reach equilibrium within its budget, its strain 75 times the steps
// before when the budget runs out: the stair, unfinished (analysis/stair_detection.hpp). Slow
// (about a quarter of an hour on two threads: the preparation and the DEM), not in CI.
#include <gtest/gtest.h>

#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include "staircase/analysis/stair_detection.hpp"
#include "staircase/experiment/protocol_config.hpp"
#include "staircase/experiment/system_builder.hpp"
#include "staircase/io/config.hpp"
#include "staircase/loading/biaxial_sic.hpp"
#include "staircase/prep/protocol.hpp"
#include "staircase/sem/path_following.hpp"

namespace staircase {
namespace {

TEST(SemQ1Large, EndsWhereSicDemMeetsItsFirstStairOn3025Disks) {
  const auto config = io::Config::parse("", "test", {"sample.n=3025", "sample.seed=21", "sample.pressure_control=cell_steps"});
  auto sample = experiment::build_system<2>(config);
  const auto prepared = prep::run_protocol<2>(sample, experiment::protocol_from<2>(config, sample));
  ASSERT_TRUE(prepared.converged) << prepared.reason;
  sample.cell.h_start = sample.cell.h;

  sem::SemDef def;
  def.pressure = 1.0;
  def.max_q = 2.0;
  def.record_dq = 0.01;
  def.gap_pairs = 0.01;
  def.wedged_rattlers = true;  // the CLI's defaults (test.sem_gap_pairs, test.sem_wedged_rattlers)
  auto s = sample;
  const auto path = sem::follow_path(s, def, [](state::System<2>&, const sem::SemPoint&) {});
  ASSERT_FALSE(path.reached_max_q) << path.reason;

  loading::SicDef sic;
  sic.pressure = 1.0;
  sic.dq = 1e-3;
  sic.max_q = path.q1 + 0.03;
  sic.relaxation.criterion.tolerance = 1e-5;
  sic.relaxation.criterion.reference_pressure = 1.0;
  sic.relaxation.max_steps = 1000000;
  std::vector<double> q, eps_1;
  auto dem = sample;
  const auto outcome = loading::run_sic_test<2>(
      dem, sic, [&](state::System<2>& d, const loading::SicPoint& point, const dynamics::EquilibriumReport&) {
        if (point.unloading) return;
        q.push_back(point.q);
        eps_1.push_back(d.cell.strain()[1]);
      });
  std::optional<analysis::UnfinishedIncrement> unfinished;
  if (outcome.stalled) unfinished = analysis::UnfinishedIncrement{outcome.stalled_q, outcome.stalled_axial_strain};
  const auto stair = analysis::first_stair(q, eps_1, 5.0, 10, unfinished);
  ASSERT_TRUE(stair.found) << "no stair of SIC DEM up to q/P = " << sic.max_q;
  std::printf("3025 disks, seed 21: SEM q1/P %.4f (%s), SIC DEM first stair within (%.4f, %.4f]%s\n", path.q1,
              path.reason.c_str(), stair.q_before, stair.q, stair.unfinished ? " (unfinished)" : "");
  EXPECT_NEAR(stair.q_before, path.q1, 0.03);
  EXPECT_LE(path.q1, stair.q + 1e-12);  // never beyond the DEM's own end
}

}  // namespace
}  // namespace staircase
