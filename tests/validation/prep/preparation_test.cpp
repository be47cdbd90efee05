// Preparation (theory 9.4) checked against physical facts: a frictionless packing at large
// stiffness is isostatic; the saved state really is in equilibrium when reloaded; a seed gives the
// same sample bit for bit; a spent budget is reported, not accepted; a pressure change ends in
// equilibrium at the new target; a loose frictionless stage of state A still ends in a well
// coordinated equilibrium at the test's tolerance.
#include <gtest/gtest.h>
#include <omp.h>

#include <string>
#include <vector>

#include "staircase/analysis/coordination.hpp"
#include "staircase/dynamics/equilibrium.hpp"
#include "staircase/dynamics/integrator.hpp"
#include "staircase/experiment/protocol_config.hpp"
#include "staircase/experiment/system_builder.hpp"
#include "staircase/io/config.hpp"
#include "staircase/io/sample_file.hpp"
#include "staircase/prep/protocol.hpp"

namespace staircase {
namespace {

struct Prepared {
  state::System<2> system;
  prep::ProtocolDef def;
  prep::ProtocolOutcome outcome;
};

Prepared prepare_disks(std::vector<std::string> overrides) {
  const auto config = io::Config::parse("", "test", overrides);
  Prepared p{experiment::build_system<2>(config), {}, {}};
  p.def = experiment::protocol_from<2>(config, p.system);
  p.outcome = prep::run_protocol<2>(p.system, p.def);
  return p;
}

struct PreparedBeads {
  state::System<3> system;
  prep::ProtocolOutcome outcome;
};

PreparedBeads prepare_beads(const std::string& example, std::vector<std::string> overrides) {
  const auto config = io::Config::from_file(std::string(STAIRCASE_SOURCE_DIR) + "/examples/" + example, overrides);
  PreparedBeads p{experiment::build_system<3>(config), {}};
  p.outcome = prep::run_protocol<3>(p.system, experiment::protocol_from<3>(config, p.system));
  return p;
}

dynamics::EquilibriumCriterion criterion_at(double pressure, double tolerance) {
  dynamics::EquilibriumCriterion c;
  c.reference_pressure = pressure;
  c.tolerance = tolerance;
  return c;
}

// Frictionless disks between walls at kappa = 1e5: the backbone (rattlers removed) has as many
// force-carrying contacts as equations, 2 per grain plus one per mobile wall (Maxwell counting
// with neither mechanisms nor self-stresses). At finite stiffness a packing is slightly
// hyperstatic: the excess coordination grows like kappa^(-1/2) (about 3e-3 here, under 1
// contact in 300 grains), and the few grains at the threshold of the rattler rule make the count
// fluctuate by a couple of contacts; 1 % of the equations covers both and still rejects
// the 5 to 15 % excess of a frictional or a loosely relaxed packing.
TEST(Preparation, FrictionlessDisksAreIsostatic) {
  const Prepared p = prepare_disks({"sample.n=300", "contact.kappa=1e5", "contact.friction=0", "sample.seed=4"});
  ASSERT_TRUE(p.outcome.converged) << p.outcome.reason;
  const auto c = analysis::coordination(p.system);
  const double backbone = static_cast<double>(p.system.particles.size()) * (1.0 - c.rattler_fraction);
  // Maxwell counts the backbone's contacts, grain-grain and grain-wall alike.
  std::size_t gg = 0, gw = 0;
  for (std::size_t k = 0; k < p.system.pairs.size(); ++k) {
    const bool carries = p.system.pairs.history.normal_force[k] > 0.0;
    if (carries && !c.rattler[p.system.pairs.i[k]] && !c.rattler[p.system.pairs.j[k]]) ++gg;
  }
  for (std::size_t k = 0; k < p.system.wall_contacts.size(); ++k)
    if (p.system.wall_contacts.history.normal_force[k] > 0.0 && !c.rattler[p.system.wall_contacts.particle[k]]) ++gw;
  const double equations = 2.0 * backbone + 2.0;
  const double unknowns = static_cast<double>(gg + gw);
  RecordProperty("excess_contacts", std::to_string(unknowns - equations));
  EXPECT_NEAR(unknowns, equations, 0.01 * equations) << "contacts " << gg << " + " << gw << ", grains " << backbone;
  EXPECT_GT(c.z_star, 3.7);  // 4 less the wall contacts counted once
  EXPECT_LT(c.z_star, 4.05);
}

// Reloaded from its file, the saved state is measured in equilibrium to the tolerance of the run.
TEST(Preparation, SavedSampleIsInEquilibriumWhenReloaded) {
  const Prepared p = prepare_disks({"sample.n=200", "contact.kappa=1e4", "sample.seed=2"});
  ASSERT_TRUE(p.outcome.converged) << p.outcome.reason;
  auto reloaded = io::parse_sample<2>(io::format_sample(p.system), "saved.sample");
  dynamics::prepare(reloaded);
  const auto report = dynamics::check_equilibrium(reloaded, criterion_at(1.0, 1e-5));
  EXPECT_TRUE(report.satisfied) << "max force " << report.max_force << ", stress error " << report.stress_error;
  EXPECT_LT(report.max_force, 1e-5);
  EXPECT_EQ(reloaded.contact.friction_coefficient, 0.25);  // the test friction, set after compression
  double tangential = 0.0;
  for (const auto& component : reloaded.pairs.history.tangential_force)
    for (double f : component) tangential += std::abs(f);
  EXPECT_EQ(tangential, 0.0);  // with every spring unloaded (theory 9.4)
}

// One thread: the same seed gives the same sample, bit for bit; another seed another sample.
TEST(Preparation, SameSeedSameSampleBitForBit) {
  const int threads = omp_get_max_threads();
  omp_set_num_threads(1);
  const std::vector<std::string> keys = {"sample.n=120", "contact.kappa=1e4", "sample.seed=7"};
  const Prepared first = prepare_disks(keys);
  const Prepared second = prepare_disks(keys);
  const Prepared other = prepare_disks({"sample.n=120", "contact.kappa=1e4", "sample.seed=8"});
  omp_set_num_threads(threads);
  ASSERT_TRUE(first.outcome.converged);
  EXPECT_EQ(io::format_sample(first.system), io::format_sample(second.system));
  EXPECT_NE(io::format_sample(first.system), io::format_sample(other.system));
}

// A budget too small for equilibrium ends the preparation with the reason, never silently.
TEST(Preparation, SpentBudgetIsReported) {
  const Prepared p = prepare_disks({"sample.n=120", "contact.kappa=1e4", "test.max_steps=2000"});
  EXPECT_FALSE(p.outcome.converged);
  EXPECT_NE(p.outcome.reason.find("step budget of 2000 exhausted"), std::string::npos) << p.outcome.reason;
  EXPECT_FALSE(p.outcome.last.satisfied);
}

// A frictional packing decompressed by a factor 3 (two stages at ratio 2) is in equilibrium at the
// new pressure with each wall within tol P of it, and has dilated.
TEST(Preparation, PressureChangeEndsInEquilibriumAtTheNewTarget) {
  Prepared p = prepare_disks({"sample.n=150", "contact.kappa=1e4", "sample.seed=3"});
  ASSERT_TRUE(p.outcome.converged) << p.outcome.reason;
  const double volume_before = p.system.cell.volume();
  prep::ProtocolDef down = p.def;
  down.pressure = 1.0 / 3.0;
  const auto outcome = prep::change_pressure<2>(p.system, 1.0, down);
  ASSERT_TRUE(outcome.converged) << outcome.reason;
  const auto sigma = dynamics::axis_stress(p.system);
  for (int a = 0; a < 2; ++a) EXPECT_NEAR(sigma[a], down.pressure, 1e-5 * down.pressure);
  EXPECT_TRUE(dynamics::check_equilibrium(p.system, criterion_at(down.pressure, 1e-5)).satisfied);
  EXPECT_GT(p.system.cell.volume(), volume_before);
  EXPECT_EQ(p.system.contact.friction_coefficient, 0.25);
}

// State A with its frictionless stage stopped at 1e-2 (sample.frictionless_tolerance): friction
// then freezes a packing that is not quite relaxed, and the frictional compression to P must still
// end in equilibrium at the test's 1e-4, every axis within 1e-4 P, and keep the high coordination
// of A (z* near 6; a packing compressed with friction from the gas, state D, has about 4.6).
TEST(Preparation, LooseFrictionlessStageOfStateAStillEndsInEquilibrium) {
  PreparedBeads p = prepare_beads("prepare-3d-A.toml", {"sample.n=150", "sample.seed=3", "sample.frictionless_tolerance=1e-2"});
  ASSERT_TRUE(p.outcome.converged) << p.outcome.reason;
  auto reloaded = io::parse_sample<3>(io::format_sample(p.system), "saved.sample");
  dynamics::prepare(reloaded);
  const auto report = dynamics::check_equilibrium(reloaded, criterion_at(1e5, 1e-4));
  EXPECT_TRUE(report.satisfied) << "max force " << report.max_force << ", stress error " << report.stress_error;
  const auto sigma = dynamics::axis_stress(reloaded);
  for (int a = 0; a < 3; ++a) EXPECT_NEAR(sigma[a], 1e5, 1e-4 * 1e5);
  EXPECT_GT(analysis::coordination(reloaded).z_star, 5.6);
  EXPECT_EQ(reloaded.contact.friction_coefficient, 0.3);
}

// Cell steps (sample.pressure_control = cell_steps): the frictionless compression of 1024 disks at
// kappa = 1e5 reaches the equilibrium criterion within a fixed budget on every seed (the
// stress-driven walls need 0.6 M to 1.2 M steps at 3025 disks and a number that varies by a factor
// two between seeds), each axis within tol P of P, and the packing it leaves is the isostatic one of
// the stress-driven route (z* between 3.7 and 4.05, as above).
TEST(Preparation, CellStepsBringFrictionlessDisksToEquilibriumWithinABudget) {
  constexpr long long kBudget = 1'000'000;
  for (int seed = 1; seed <= 5; ++seed) {
    Prepared p = prepare_disks({"sample.n=1024", "contact.kappa=1e5", "sample.seed=" + std::to_string(seed),
                                "sample.pressure_control=cell_steps", "test.max_steps=" + std::to_string(kBudget)});
    ASSERT_TRUE(p.outcome.converged) << "seed " << seed << ": " << p.outcome.reason;
    RecordProperty("steps_seed_" + std::to_string(seed), std::to_string(p.system.steps));
    EXPECT_LT(p.system.steps, kBudget) << "seed " << seed;
    auto reloaded = io::parse_sample<2>(io::format_sample(p.system), "saved.sample");
    dynamics::prepare(reloaded);
    const auto sigma = dynamics::axis_stress(reloaded);
    for (int a = 0; a < 2; ++a) EXPECT_NEAR(sigma[a], 1.0, 1e-5) << "seed " << seed << ", axis " << a;
    EXPECT_TRUE(dynamics::check_equilibrium(reloaded, criterion_at(1.0, 1e-5)).satisfied) << "seed " << seed;
    const double z_star = analysis::coordination(reloaded).z_star;
    EXPECT_GT(z_star, 3.7) << "seed " << seed;
    EXPECT_LT(z_star, 4.05) << "seed " << seed;
  }
}

}  // namespace
}  // namespace staircase
