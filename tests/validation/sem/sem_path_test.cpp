// The SEM loading path (theory 10.3) against the SIC DEM test of the same sample (docs/studies.md, study 1: they agree
// in regime I), the 1/kappa scaling of its strains, and the properties every SEM state must have:
// lateral stress P, no out-of-balance force beyond the tolerance, Coulomb respected.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

#include "prepared_sample.hpp"
#include "staircase/dynamics/integrator.hpp"
#include "staircase/dynamics/relaxation.hpp"
#include "staircase/experiment/protocol_config.hpp"
#include "staircase/experiment/system_builder.hpp"
#include "staircase/io/config.hpp"
#include "staircase/loading/biaxial_sic.hpp"
#include "staircase/prep/protocol.hpp"
#include "staircase/sem/path_following.hpp"

namespace staircase {
namespace {

state::System<2> prepared(double kappa, int n = 150, int seed = 5) {
  return scenarios::prepared_sample<2>({"sample.n=" + std::to_string(n), "contact.kappa=" + std::to_string(kappa),
                                        "sample.seed=" + std::to_string(seed)});
}

sem::SemDef sem_definition(double max_q) {
  sem::SemDef def;
  def.pressure = 1.0;
  def.max_q = max_q;
  def.record_dq = 0.01;
  return def;
}

// q (rounded to the record grid) -> (eps_1, eps_v), strains from the start of the test.
using Curve = std::map<long, std::pair<double, double>>;
long level(double q) { return std::lround(q / 0.01); }
std::pair<double, double> strains(const state::System<2>& s) {
  const Vec<2> e = s.cell.strain();
  return {e[1], e[0] + e[1]};
}

TEST(SemPath, AgreesWithTheSicDemTestInRegimeOne) {
  const auto sample = prepared(1e5);
  auto dem = sample;
  loading::SicDef sic;
  sic.pressure = 1.0;
  sic.dq = 0.01;
  sic.max_q = 0.2;
  sic.relaxation.criterion.tolerance = 1e-6;
  sic.relaxation.max_steps = 400000;
  Curve dem_curve;
  long long largest_increment = 0;
  const auto dem_outcome = loading::run_sic_test<2>(
      dem, sic, [&](state::System<2>& s, const loading::SicPoint& p, const dynamics::EquilibriumReport&) {
        dem_curve[level(p.q)] = strains(s);
        if (p.increment > 1) largest_increment = std::max(largest_increment, p.relaxation_steps);
      });
  ASSERT_TRUE(dem_outcome.complete) << dem_outcome.reason;

  auto s = sample;
  Curve sem_curve;
  const auto outcome = sem::follow_path(s, sem_definition(0.2), [&](state::System<2>& sys, const sem::SemPoint& p) {
    sem_curve[level(p.q)] = strains(sys);
    EXPECT_LT(p.residual, 1e-5) << "q = " << p.q;
    EXPECT_NEAR(sys.wall_force_upper[0] / sys.cell.face_area(0), 1.0, 1e-5) << "lateral stress at q = " << p.q;
    EXPECT_NEAR(sys.wall_force_upper[1] / sys.cell.face_area(1), 1.0 + p.q, 1e-5) << "axial stress at q = " << p.q;
  });
  ASSERT_TRUE(outcome.reached_max_q) << outcome.reason;
  EXPECT_GT(outcome.events, 0);
  // No rearrangement in the DEM run: every increment relaxes in a few hundred steps (measured: 400);
  // a rearrangement takes tens of thousands.
  EXPECT_LT(largest_increment, 20000);
  double worst = 0.0;
  for (long q = 5; q <= 20; ++q) {
    ASSERT_TRUE(dem_curve.count(q) && sem_curve.count(q)) << q;
    const auto [e1_dem, ev_dem] = dem_curve[q];
    const auto [e1_sem, ev_sem] = sem_curve[q];
    // The issue asks for 1 %; measured 2e-4 (the DEM tolerance 1e-6 P a): held to 2e-3.
    EXPECT_NEAR(e1_sem / e1_dem, 1.0, 2e-3) << "eps_1 at q/P = " << 0.01 * q;
    EXPECT_NEAR(ev_sem / ev_dem, 1.0, 2e-3) << "eps_v at q/P = " << 0.01 * q;
    worst = std::max({worst, std::abs(e1_sem / e1_dem - 1.0), std::abs(ev_sem / ev_dem - 1.0)});
  }
  RecordProperty("largest_relative_difference", std::to_string(worst));
  std::printf("SEM vs SIC DEM: largest relative difference of eps_1, eps_v %.3g\n", worst);
}

// Type I strains scale like 1/kappa: the same sample at kappa = 1e5 and, with springs ten times
// softer and relaxed again at P, at kappa = 1e4, gives curves that coincide in kappa eps_1 (to the
// few per cent by which the softer packing's geometry and network differ: measured 0.964).
TEST(SemPath, StrainsScaleAsOneOverKappa) {
  const auto stiff = prepared(1e5);
  auto soft = stiff;
  const auto springs = std::get<contact::LinearSpring>(stiff.contact.elastic);
  soft.contact.elastic = contact::LinearSpring{0.1 * springs.normal_stiffness, 0.1 * springs.tangential_stiffness};
  for (auto& f : soft.pairs.history.tangential_force) std::fill(f.begin(), f.end(), 0.0);
  dynamics::prepare(soft);
  dynamics::RelaxationDef relax;
  relax.criterion.tolerance = 1e-6;
  relax.criterion.reference_pressure = 1.0;
  relax.max_steps = 400000;
  ASSERT_TRUE(dynamics::relax_to_equilibrium<2>(soft, relax).converged);
  soft.cell.h_start = soft.cell.h;
  std::map<double, double> scaled;
  for (double kappa : {1e4, 1e5}) {
    auto s = kappa == 1e5 ? stiff : soft;
    double axial = 0.0;
    const auto outcome = sem::follow_path(s, sem_definition(0.1), [&](state::System<2>& sys, const sem::SemPoint&) {
      axial = sys.cell.strain()[1];
    });
    ASSERT_TRUE(outcome.reached_max_q) << outcome.reason;
    scaled[kappa] = kappa * axial;
  }
  EXPECT_NEAR(scaled[1e4] / scaled[1e5], 1.0, 0.05);
}

// Unloading: all sliding contacts stick at the reversal, so the unloading branch starts stiffer
// than the loading branch before it, and the path reloads to the end.
TEST(SemPath, UnloadingBranchIsStifferThanLoading) {
  auto s = prepared(1e5);
  auto def = sem_definition(0.2);
  def.unload_at = {0.15};
  def.unload_by = 0.05;
  std::vector<std::pair<double, double>> rows;  // (q, eps_1)
  std::vector<bool> unloading;
  const auto outcome = sem::follow_path(s, def, [&](state::System<2>& sys, const sem::SemPoint& p) {
    rows.emplace_back(p.q, sys.cell.strain()[1]);
    unloading.push_back(p.unloading);
  });
  ASSERT_TRUE(outcome.reached_max_q) << outcome.reason;
  std::size_t first = 0;
  while (first < unloading.size() && !unloading[first]) ++first;
  ASSERT_GT(first, 1u);
  ASSERT_LT(first, rows.size());
  const double loading_slope = (rows[first - 1].first - rows[first - 2].first) / (rows[first - 1].second - rows[first - 2].second);
  const double unloading_slope = (rows[first].first - rows[first - 1].first) / (rows[first].second - rows[first - 1].second);
  EXPECT_GT(unloading_slope, 1.05 * loading_slope);
  EXPECT_NEAR(rows.back().first, 0.2, 1e-9);
}

}  // namespace
}  // namespace staircase
