// The 3D SEM triaxial path (docs/theory.md 10.5) against the strain-rate-controlled triaxial DEM
// test at a small inertial number on the same packing of glass beads (state A, and one of state C):
// the two must give the same eps_1(q) and eps_v(q) in regime I, every state of the path must be
// an equilibrium at the applied stresses, and the path's energy ledger must close.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "prepared_sample.hpp"
#include "triaxial_3d.hpp"
#include "staircase/dynamics/integrator.hpp"
#include "staircase/experiment/loading_config.hpp"
#include "staircase/experiment/system_builder.hpp"
#include "staircase/loading/triaxial_src.hpp"
#include "staircase/sem/elastic_moduli.hpp"
#include "staircase/sem/path_following_3d.hpp"

namespace staircase {
namespace {

constexpr double kPressure = 1.0e5;
constexpr double kMaxQ = 0.25;  // over P: well inside regime I of such a packing

const std::vector<std::string>& settings() {
  static const std::vector<std::string> s = {
      "sample.dim=3",         "sample.n=100",          "sample.seed=1",           "sample.state=A",
      "sample.boundary=periodic", "sample.pressure=1e5",   "sample.low_pressure=1e4", "sample.diameter=1e-3",
      "sample.density=2500",  "contact.law=hertz_mindlin", "contact.young_modulus=7e10",
      "contact.poisson_ratio=0.3", "contact.friction=0.3", "contact.damping=0.1",   "test.tolerance=1e-4",
      "test.kind=triaxial_src", "test.inertial_number=1e-5"};
  return s;
}

const state::System<3>& sample() {
  static const state::System<3> s = scenarios::prepared_sample<3>(settings());
  return s;
}

using scenarios::add_row;
using scenarios::at;
using scenarios::Curve;

Curve dem_triaxial(const state::System<3>& prepared, const std::vector<std::string>& config_settings,
                   double max_axial_strain, double record_interval) {
  return scenarios::dem_triaxial(prepared, config_settings, kPressure, max_axial_strain, record_interval);
}

// The path of s up to max_q (over P), a row every 0.01 P, at the tests' tolerance.
sem::SemDef path_def(double max_q) {
  sem::SemDef def;
  def.pressure = kPressure;
  def.max_q = max_q * kPressure;
  def.record_dq = 0.01 * kPressure;
  def.tolerance = 1e-4;
  return def;
}

sem::SemOutcome sem_path(state::System<3>& s, double max_q, Curve& curve) {
  return sem::follow_path_3d(s, path_def(max_q), [&](state::System<3>& sys, const sem::SemPoint& point) {
    add_row(curve, sys, point.q / kPressure);
  });
}

TEST(SemPath3d, FollowsTheTriaxialDemTestInRegimeI) {
  state::System<3> s = sample();
  const sem::SemDef def = path_def(kMaxQ);
  Curve sem_curve;
  double worst_stress_error = 0.0, worst_residual = 0.0;
  const sem::SemOutcome outcome = sem::follow_path_3d(s, def, [&](state::System<3>& sys, const sem::SemPoint& point) {
    add_row(sem_curve, sys, point.q / kPressure);
    const Vec<3> stress = dynamics::axis_stress(sys);
    const Vec<3> applied(kPressure, kPressure, kPressure + point.q);
    worst_stress_error = std::max(worst_stress_error, (stress - applied).cwiseAbs().maxCoeff() / kPressure);
    worst_residual = std::max(worst_residual, point.residual);
  });
  ASSERT_TRUE(outcome.reached_max_q) << outcome.reason;
  ASSERT_GT(outcome.events, 20);  // contacts reach their cones on the way: not an elastic path
  EXPECT_LT(worst_stress_error, 1e-4);  // the tolerance, in P
  EXPECT_LT(worst_residual, 1e-4);

  // The DEM at I = 1e-5.
  const double strain = 1.1 * sem_curve.eps_1.back();
  const Curve dem_curve = dem_triaxial(sample(), settings(), strain, strain / 60.0);
  ASSERT_GT(dem_curve.q.back(), kMaxQ);
  // Measured: within 6e-4 relative on this packing, where the DEM moves by 2e-5 to 1e-4 when I is
  // halved; the bound is 1 %.
  for (double q : {0.05, 0.1, 0.15, 0.2}) {
    const double sem_e1 = at(sem_curve, sem_curve.eps_1, q), dem_e1 = at(dem_curve, dem_curve.eps_1, q);
    const double sem_ev = at(sem_curve, sem_curve.eps_v, q), dem_ev = at(dem_curve, dem_curve.eps_v, q);
    EXPECT_NEAR(sem_e1 / dem_e1, 1.0, 3e-3) << "q/P = " << q << ": eps_1 SEM " << sem_e1 << " DEM " << dem_e1;
    EXPECT_NEAR(sem_ev / dem_ev, 1.0, 3e-3) << "q/P = " << q << ": eps_v SEM " << sem_ev << " DEM " << dem_ev;
  }
}

// The path's end against the DEM's first rearrangement: the SEM follows the network to where it has
// no equilibrium, which the DEM at a small inertial number meets as the first fall of q below its
// running maximum (on this packing a smooth peak, with no burst of kinetic energy).
TEST(SemPath3d, EndsWhereTheTriaxialDemTestFirstLosesLoad) {
  state::System<3> s = sample();
  Curve sem_curve;
  const sem::SemOutcome outcome = sem_path(s, 3.0, sem_curve);
  ASSERT_FALSE(outcome.reached_max_q) << outcome.reason;
  const double q1 = outcome.q1 / kPressure;

  double first_loss = std::nan("");
  const Curve dem_curve = scenarios::dem_triaxial(sample(), settings(), kPressure, 2e-3, 5e-6, &first_loss);
  ASSERT_FALSE(std::isnan(first_loss)) << "the DEM test did not lose load by eps_1 = 2e-3";
  // Measured: q1 0.89378 against 0.89382, eps_1 at 0.8 q1 within 3.4e-4 relative; the bound asked of
  // the 3D path is 0.05 P.
  EXPECT_NEAR(q1, first_loss, 0.05) << outcome.reason;
  const double q = 0.8 * q1;
  EXPECT_NEAR(at(sem_curve, sem_curve.eps_1, q) / at(dem_curve, dem_curve.eps_1, q), 1.0, 1e-2);
}

// Unloading (theory 10.5): at the reversal every sliding contact sticks, so the unloading branch
// starts at the slope of the network's elastic response, the Young modulus of its stiffness matrix
// (theory 10.4), stiffer than the loading branch before it; reloading retraces the branch up to the
// reversal and the path goes on from there.
TEST(SemPath3d, UnloadsElasticallyAndRetracesTheBranchOnReloading) {
  state::System<3> s = sample();
  sem::SemDef def = path_def(0.6);
  def.unload_at = {0.5 * kPressure};
  def.unload_by = 0.1 * kPressure;
  struct Row {
    double q, eps_1;
    bool unloading;
  };
  std::vector<Row> rows;
  double young_at_reversal = 0.0;
  const sem::SemOutcome outcome = sem::follow_path_3d(s, def, [&](state::System<3>& sys, const sem::SemPoint& point) {
    rows.push_back({point.q / kPressure, sys.cell.strain()[2], point.unloading});
    if (!point.unloading && std::abs(point.q / kPressure - 0.5) < 1e-9 && young_at_reversal == 0.0)
      young_at_reversal = sem::elastic_moduli(sys).young_modulus / kPressure;
  });
  ASSERT_TRUE(outcome.reached_max_q) << outcome.reason;
  ASSERT_GT(young_at_reversal, 0.0) << "no row at the reversal";
  std::size_t first = 0;  // the first row of the unloading branch
  while (first < rows.size() && !rows[first].unloading) ++first;
  ASSERT_GT(first, 1u);
  ASSERT_LT(first + 1, rows.size());
  const Row& reversal = rows[first - 1];
  ASSERT_NEAR(reversal.q, 0.5, 1e-9);
  auto chord = [](const Row& a, const Row& b) { return (b.q - a.q) / (b.eps_1 - a.eps_1); };
  const double loading = chord(rows[first - 2], reversal), unloading = chord(reversal, rows[first]);
  EXPECT_GT(unloading, 1.5 * loading) << "contacts slid on the loading branch: unloading must be stiffer";
  // The stiffness matrix leaves out the geometric and load terms and relaxes the cell's shears, which
  // the path holds; the Hertz-Mindlin rescaling of the unloading contacts' F_T is in the path only.
  EXPECT_NEAR(unloading / young_at_reversal, 1.0, 0.05) << "E/P " << young_at_reversal;
  // Reloading: back at q = 0.5 P, the strain of the reversal but for a small offset, the
  // dissipation of the loop: a few contacts slide back on unloading, and the Hertz-Mindlin law scales
  // F_T down with K_T where the overlap falls and not up where it rises. Measured against the plastic
  // part of the loading strain (measured: 1 %; 4.9e-7 against 4.7e-5).
  double back = std::nan("");
  for (std::size_t k = first; k < rows.size(); ++k)
    if (!rows[k].unloading && std::abs(rows[k].q - 0.5) < 1e-9) back = rows[k].eps_1;
  ASSERT_FALSE(std::isnan(back)) << "no row back at the reversal";
  const double plastic = reversal.eps_1 - reversal.q / young_at_reversal;
  ASSERT_GT(plastic, 0.0);
  EXPECT_GE(back - reversal.eps_1, 0.0) << "a loop that gives energy back";
  EXPECT_LT((back - reversal.eps_1) / plastic, 0.03);
  EXPECT_NEAR(rows.back().q, 0.6, 1e-9);
}

// The energy ledger of the path (theory 13.5): the work of the applied stresses on the cell equals
// the change of the springs' elastic energy plus the kernel's dissipation, to the out-of-balance
// forces' work that the tolerance leaves (measured: 3e-4 and 7e-5 of the work on 150 beads to
// 0.8 P). Under the associated rule the flow does no plastic work, only the Mindlin rescaling
// dissipates: a small fraction of the non-associated dissipation (measured: 0.04).
TEST(SemPath3d, TheEnergyLedgerClosesUnderBothSlidingRules) {
  double dissipation[2] = {0.0, 0.0};
  for (const auto rule : {sem::SlidingRule::non_associated, sem::SlidingRule::associated}) {
    state::System<3> s = sample();
    sem::SemDef def = path_def(0.6);
    def.parts.sliding_rule = rule;
    double last_dissipation = 0.0;
    bool dissipation_fell = false;
    const sem::SemOutcome outcome = sem::follow_path_3d(s, def, [&](state::System<3>&, const sem::SemPoint& point) {
      dissipation_fell = dissipation_fell || point.energy.friction_dissipation < last_dissipation - 1e-15;
      last_dissipation = point.energy.friction_dissipation;
    });
    const bool associated = rule == sem::SlidingRule::associated;
    ASSERT_TRUE(outcome.reached_max_q) << outcome.reason;
    const sem::EnergyBalance& e = outcome.energy;
    std::printf("%s: work %.4g, elastic change %.4g, dissipation %.4g, residual %.3g\n",
                associated ? "associated" : "non-associated", e.boundary_work, e.elastic_change, e.friction_dissipation,
                e.residual);
    EXPECT_GT(e.boundary_work, 0.0);
    EXPECT_GT(e.elastic_change, 0.0);
    EXPECT_GT(e.friction_dissipation, 0.0);
    EXPECT_FALSE(dissipation_fell) << "dissipation is not given back";
    EXPECT_LT(std::abs(e.residual), 2e-3 * e.boundary_work);
    dissipation[associated ? 1 : 0] = e.friction_dissipation;
  }
  EXPECT_LT(dissipation[1], 0.25 * dissipation[0]);
}

// A rattler that the network's motion presses moves away in the dynamics and carries no force. On
// this 500-bead packing (the first sample of study 7) the network presses a few: held to the cell,
// they pushed back like springs fixed to it and made the path stiffer than the DEM, by 2e-3 in
// eps_1 at q = 0.05 P and 3e-3 at 0.1 P (1.9e-2 at 0.85 P); moved off their contact, 1e-5 and 2e-4.
TEST(SemPath3d, RattlersThatTheNetworkPressesGiveWayAsInTheDem) {
  std::vector<std::string> settings = {
      "sample.dim=3",         "sample.n=500",          "sample.seed=5225608189600411232", "sample.state=A",
      "sample.boundary=periodic", "sample.pressure=1e5",   "sample.low_pressure=1e4", "sample.diameter=1e-3",
      "sample.density=2500",  "contact.law=hertz_mindlin", "contact.young_modulus=7e10",
      "contact.poisson_ratio=0.3", "contact.friction=0.3", "contact.damping=0.1",   "test.tolerance=1e-4",
      "test.kind=triaxial_src", "test.inertial_number=1e-5", "integration.threads=1"};  // as study 7
  const state::System<3> prepared = scenarios::prepared_sample<3>(settings);
  state::System<3> s = prepared;
  Curve sem_curve;
  const sem::SemOutcome outcome = sem_path(s, 0.12, sem_curve);
  ASSERT_TRUE(outcome.reached_max_q) << outcome.reason;

  const double strain = 1.1 * sem_curve.eps_1.back();
  const Curve dem_curve = dem_triaxial(prepared, settings, strain, strain / 40.0);
  for (double q : {0.05, 0.1}) {
    const double sem_e1 = at(sem_curve, sem_curve.eps_1, q), dem_e1 = at(dem_curve, dem_curve.eps_1, q);
    EXPECT_NEAR(sem_e1 / dem_e1, 1.0, 1e-3) << "q/P = " << q << ": eps_1 SEM " << sem_e1 << " DEM " << dem_e1;
  }
}

// State C (theory 9.4): as dense as A but loosely coordinated (z about 4, a tenth rattlers), with
// many grains held by two or three contacts, on their cone. The Newton corrections cannot settle
// those grains; the dynamics' relaxation finds the equilibria where they fail (theory 10.5), and
// the path follows the DEM. Its end is checked in the slow suite (tests/slow/sem).
TEST(SemPath3d, StateCFollowsTheDemWhereTheCorrectionsNeedTheRelaxation) {
  const state::System<3> prepared = scenarios::prepared_sample<3>(scenarios::state_c_100());
  state::System<3> s = prepared;
  Curve sem_curve;
  const sem::SemOutcome outcome = sem_path(s, 0.12, sem_curve);
  ASSERT_TRUE(outcome.reached_max_q) << outcome.reason;
  EXPECT_GT(outcome.relaxations, 0);

  const double strain = 1.2 * sem_curve.eps_1.back();
  const Curve dem_curve = dem_triaxial(prepared, scenarios::state_c_100(), strain, strain / 60.0);
  // Measured through the CLI on this packing read back from its file: eps_1 within 9.2e-3 relative
  // and eps_v within 3.5e-2 (the DEM at I = 1e-6 moves them by 4.7e-3 and 2.5e-2).
  for (double q : {0.02, 0.04, 0.06, 0.08, 0.1}) {
    const double sem_e1 = at(sem_curve, sem_curve.eps_1, q), dem_e1 = at(dem_curve, dem_curve.eps_1, q);
    const double sem_ev = at(sem_curve, sem_curve.eps_v, q), dem_ev = at(dem_curve, dem_curve.eps_v, q);
    EXPECT_NEAR(sem_e1 / dem_e1, 1.0, 1.5e-2) << "q/P = " << q << ": eps_1 SEM " << sem_e1 << " DEM " << dem_e1;
    EXPECT_NEAR(sem_ev / dem_ev, 1.0, 5e-2) << "q/P = " << q << ": eps_v SEM " << sem_ev << " DEM " << dem_ev;
  }
}

}  // namespace
}  // namespace staircase
