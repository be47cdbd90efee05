// DEM loading tests (theory 9.8) on a small prepared 2D sample: every SIC state is an
// equilibrium state with the lateral stress at P; the SRC lateral stress stays close to P; an
// unloading branch is stiffer than the loading just before it; NCC and full runs coincide at very
// small strains.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "prepared_sample.hpp"
#include "staircase/dynamics/integrator.hpp"
#include "staircase/experiment/protocol_config.hpp"
#include "staircase/experiment/system_builder.hpp"
#include "staircase/io/config.hpp"
#include "staircase/loading/biaxial_sic.hpp"
#include "staircase/loading/triaxial_src.hpp"
#include "staircase/prep/protocol.hpp"
#include "square_lattice.hpp"

namespace staircase {
namespace {

// 200 frictionless-prepared disks at kappa = 1e4, friction 0.25: prepared once for the whole file.
const state::System<2>& prepared_disks() {
  static const state::System<2> sample =
      scenarios::prepared_sample<2>({"sample.n=200", "contact.kappa=1e4", "sample.seed=11"});
  return sample;
}

loading::SicDef sic_definition(double max_q) {
  loading::SicDef def;
  def.pressure = 1.0;
  def.dq = 1e-3;
  def.max_q = max_q;
  def.relaxation.criterion.tolerance = 1e-5;
  def.relaxation.max_steps = 400000;
  def.relaxation.check_interval = 200;
  return def;
}

struct Row {
  double axial_strain, q, lateral;
  bool unloading;
};

TEST(SicBiaxial, EveryRecordedStateIsAnEquilibriumWithTheLateralStressAtP) {
  auto s = prepared_disks();
  std::vector<dynamics::EquilibriumReport> reports;
  std::vector<double> lateral;
  const auto outcome = loading::run_sic_test<2>(
      s, sic_definition(0.05), [&](state::System<2>& sys, const loading::SicPoint&, const dynamics::EquilibriumReport& r) {
        reports.push_back(r);
        lateral.push_back(dynamics::axis_stress(sys)[0]);
      });
  ASSERT_TRUE(outcome.complete) << outcome.reason;
  ASSERT_EQ(reports.size(), 51u);  // the initial state and 50 increments
  for (std::size_t k = 0; k < reports.size(); ++k) {
    EXPECT_TRUE(reports[k].satisfied) << "state " << k;
    EXPECT_NEAR(lateral[k], 1.0, 1e-5) << "state " << k;
  }
  EXPECT_NEAR(dynamics::axis_stress(s)[1], 1.05, 1e-5);
}

// The unloading branch starts stiffer than the loading just before it: friction has mobilised
// sliding contacts while loading, and they stick when the load is reversed.
TEST(SicBiaxial, UnloadingStartsSteeperThanTheLoadingBeforeIt) {
  auto s = prepared_disks();
  loading::SicDef def = sic_definition(0.32);
  def.unload_at = {0.3};
  def.unload_by = 0.01;
  std::vector<Row> rows;
  const auto outcome = loading::run_sic_test<2>(
      s, def, [&](state::System<2>& sys, const loading::SicPoint& p, const dynamics::EquilibriumReport&) {
        rows.push_back({sys.cell.strain()[1], p.q, 0.0, p.unloading});
      });
  ASSERT_TRUE(outcome.complete) << outcome.reason;
  std::size_t first_unloading = 0;
  while (first_unloading < rows.size() && !rows[first_unloading].unloading) ++first_unloading;
  ASSERT_GT(first_unloading, 5u);
  ASSERT_LT(first_unloading + 5, rows.size());
  const Row& peak = rows[first_unloading - 1];
  const Row& before = rows[first_unloading - 6];
  const Row& after = rows[first_unloading + 4];  // five increments down
  const double loading_slope = (peak.q - before.q) / (peak.axial_strain - before.axial_strain);
  const double unloading_slope = (peak.q - after.q) / (peak.axial_strain - after.axial_strain);
  EXPECT_GT(loading_slope, 0.0);
  EXPECT_GT(unloading_slope, 1.2 * loading_slope) << "loading " << loading_slope << ", unloading " << unloading_slope;
}

// A square lattice of n x n equal disks between walls, each contact (n - 1 between grains and 2 with
// the walls per column) a linear spring K_N: an axial stress increment dq shortens each column by
// (n + 1) dq (L_x / n) / K_N and leaves the lateral walls where they are. The SIC path reproduces
// it to the accuracy of the equilibrium tolerance (1e-5 P a on the forces, 1e-3 of the strain).
TEST(SicBiaxial, SquareLatticeFollowsTheSpringsInSeries) {
  constexpr int n = 4;
  constexpr double kn = 1e4;
  contact::ContactModel model;
  model.elastic = contact::LinearSpring{kn, 0.5 * kn};
  model.friction_coefficient = 0.25;
  model.damping_ratio = 0.1;
  auto s = scenarios::square_lattice<2>({n, 0.5, 1e-4, 1.0, 0.0, true}, model);
  dynamics::prepare(s);
  const double pressure = dynamics::axis_stress(s)[1];
  for (int a = 0; a < 2; ++a) {
    s.cell.driver[a].mass = 4.0;
    s.cell.driver[a].damping = 2.0 * 0.5 * std::sqrt(4.0 * kn);
  }
  s.time_step = 0.02 * 2.0 * 3.14159265358979 * std::sqrt(0.5 * s.particles.mass[0] / kn);
  loading::SicDef def = sic_definition(0.01 * pressure);
  def.pressure = pressure;
  def.dq = 1e-3 * pressure;
  def.relaxation.criterion.tolerance = 1e-6;
  const double width = s.cell.h(0, 0), height = s.cell.h(1, 1);
  double axial = 0.0, lateral = 0.0;
  const auto outcome = loading::run_sic_test<2>(
      s, def, [&](state::System<2>& sys, const loading::SicPoint&, const dynamics::EquilibriumReport&) {
        axial = sys.cell.strain()[1];
        lateral = sys.cell.strain()[0];
      });
  ASSERT_TRUE(outcome.complete) << outcome.reason;
  const double expected = (n + 1) * (def.max_q * width / n) / kn / height;
  EXPECT_NEAR(axial, expected, 1e-3 * expected);
  EXPECT_NEAR(lateral, 0.0, 1e-3 * expected);
}

std::vector<Row> src_rows(state::System<2> s, bool ncc, double max_strain, double rate) {
  if (ncc) {
    dynamics::prepare(s);
    s.neighbors.freeze(s.pairs, s.wall_contacts);
  }
  experiment::set_boundary_inertia(s, 0.01, 0.1, 1.0);
  loading::SrcDef def;
  def.pressure = 1.0;
  def.strain_rate = rate;
  def.max_axial_strain = max_strain;
  def.record_interval = max_strain / 20.0;
  def.criterion.tolerance = 1e-5;
  std::vector<Row> rows;
  const auto outcome = loading::run_src_test<2>(
      s, def, [&](state::System<2>& sys, const loading::SrcPoint& p, const dynamics::EquilibriumReport&) {
        const auto sigma = dynamics::axis_stress(sys);
        rows.push_back({p.axial_strain, sigma[1] - sigma[0], sigma[0], p.unloading});
      });
  EXPECT_TRUE(outcome.complete);
  return rows;
}

// I = rate sqrt(m / P); with m of order 0.5 (mean disk mass) the rate 1e-3 gives I of about 7e-4.
constexpr double kSlowRate = 1e-3;

// The light, lightly damped lateral walls follow the dilatancy: the lateral stress stays within 1 %
// of P (it lags by about the wall damping times the lateral strain rate, 0.1 to 0.5 % here).
TEST(SrcTriaxial, LateralStressStaysCloseToP) {
  const auto rows = src_rows(prepared_disks(), false, 2e-3, kSlowRate);
  ASSERT_GE(rows.size(), 20u);
  for (std::size_t k = 1; k < rows.size(); ++k) EXPECT_NEAR(rows[k].lateral, 1.0, 0.01) << "row " << k;
  EXPECT_GT(rows.back().q, 0.1);  // the sample carries a deviator
}

// At a strain of 0.05 / kappa NCC changes nothing (to 1e-3); at 0.2 / kappa the full run may already
// carry 1 to 2 % more deviator, and 0.5 % at 1 / kappa: a frictionless-prepared packing has many
// gaps that close that early (measured on two preparations of these 200 disks).
TEST(SrcTriaxial, NccAndFullCoincideAtVerySmallStrains) {
  const auto full = src_rows(prepared_disks(), false, 5e-6, 0.0025 * kSlowRate);
  const auto ncc = src_rows(prepared_disks(), true, 5e-6, 0.0025 * kSlowRate);
  ASSERT_EQ(full.size(), ncc.size());
  for (std::size_t k = 0; k < full.size(); ++k) EXPECT_NEAR(full[k].q, ncc[k].q, 1e-3 * (1.0 + std::abs(full[k].q))) << k;
}

// Quasistatic limit (theory 9.2): halving the inertial number changes the deviator by little up to a
// small strain: within 0.02 P at each recorded strain up to 2e-3 for I about 7e-5 and 3.5e-5
// (measured 0.012 P). At I = 7e-4 and 3.5e-4 the curves differ by 0.4 P: a wall moving at
// v = epsdot L into a packing of kappa = 1e4 adds a stress of order rho c v = I sqrt(kappa) L / a P.
TEST(SrcTriaxial, CurveConvergesAsTheInertialNumberDecreases) {
  const auto fast = src_rows(prepared_disks(), false, 2e-3, 0.1 * kSlowRate);
  const auto slow = src_rows(prepared_disks(), false, 2e-3, 0.05 * kSlowRate);
  ASSERT_EQ(fast.size(), slow.size());
  double worst = 0.0;
  for (std::size_t k = 1; k < fast.size(); ++k) worst = std::max(worst, std::abs(fast[k].q - slow[k].q));
  RecordProperty("largest_q_difference", std::to_string(worst));
  EXPECT_LT(worst, 0.02);
}

}  // namespace
}  // namespace staircase
