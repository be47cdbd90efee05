// The end of regime I: the SEM path's q1 against the first stair of the SIC DEM test on the same
// sample (docs/theory.md 10.3.3, the DEM the arbiter), the strains before it, the independence of
// q1 from rounding-level perturbations of the positions, and no recorded state beyond q1.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "prepared_sample.hpp"
#include "staircase/analysis/stair_detection.hpp"
#include "staircase/dynamics/integrator.hpp"
#include "staircase/experiment/protocol_config.hpp"
#include "staircase/experiment/system_builder.hpp"
#include "staircase/io/config.hpp"
#include "staircase/loading/biaxial_sic.hpp"
#include "staircase/prep/protocol.hpp"
#include "staircase/sem/path_following.hpp"

namespace staircase {
namespace {

constexpr int kDisks = 100;
constexpr int kSeed = 4;

state::System<2> prepared(int disks, int seed) {
  return scenarios::prepared_sample<2>({"sample.n=" + std::to_string(disks), "sample.seed=" + std::to_string(seed)});
}

const state::System<2>& sample() {
  static const state::System<2> s = prepared(kDisks, kSeed);
  return s;
}

struct Path {
  sem::SemOutcome outcome;
  std::vector<double> q, eps_1;
  std::vector<double> peak_kinetic_energy;  // SIC DEM: of each increment's relaxation
};

Path sem_path(state::System<2> s, bool wedged_rattlers = true, bool warm_lcp = true) {
  sem::SemDef def;
  def.warm_lcp = warm_lcp;
  def.pressure = 1.0;
  def.max_q = 2.0;
  def.record_dq = 0.01;
  def.gap_pairs = 0.01;
  def.wedged_rattlers = wedged_rattlers;  // the CLI's default: true
  Path p;
  p.outcome = sem::follow_path(s, def, [&](state::System<2>& sys, const sem::SemPoint& point) {
    p.q.push_back(point.q);
    p.eps_1.push_back(sys.cell.strain()[1]);
  });
  return p;
}

double at(const std::vector<double>& q, const std::vector<double>& e, double x) {
  for (std::size_t k = 1; k < q.size(); ++k)
    if (q[k - 1] <= x && x <= q[k]) return e[k - 1] + (e[k] - e[k - 1]) * (x - q[k - 1]) / (q[k] - q[k - 1]);
  return std::nan("");
}

// The SIC DEM test (dq = 1e-3 P, tol = 1e-5) from the sample to max_q, its loading points.
Path sic_path(state::System<2> dem, double max_q) {
  loading::SicDef sic;
  sic.pressure = 1.0;
  sic.dq = 1e-3;
  sic.max_q = max_q;
  sic.relaxation.criterion.tolerance = 1e-5;
  sic.relaxation.criterion.reference_pressure = 1.0;
  sic.relaxation.max_steps = 1000000;
  Path p;
  loading::run_sic_test<2>(dem, sic, [&](state::System<2>& s, const loading::SicPoint& point, const dynamics::EquilibriumReport&) {
    if (point.unloading) return;
    p.q.push_back(point.q);
    p.eps_1.push_back(s.cell.strain()[1]);
    p.peak_kinetic_energy.push_back(point.peak_kinetic_energy);
  });
  return p;
}

// The first burst of kinetic energy of the DEM, a rearrangement too small for the strain step,
// is no earlier than the SEM's end either (within the same 0.03 P).
void expect_no_earlier_burst(const Path& dem, double q1) {
  const auto burst = analysis::first_burst(dem.q, dem.peak_kinetic_energy);
  if (!burst.found) return;
  std::printf("SIC DEM first burst within (%.4f, %.4f] (peak %.3g times the median)\n", burst.q_before, burst.q,
              burst.peak_energy / burst.typical_energy);
  EXPECT_GT(burst.q_before, q1 - 0.03);
}

TEST(SemQ1, EndsWhereSicDemMeetsItsFirstStair) {
  const Path path = sem_path(sample());
  ASSERT_FALSE(path.outcome.reached_max_q) << path.outcome.reason;
  const double q1 = path.outcome.q1;
  // No recorded state beyond q1: the last record is the last stable equilibrium.
  for (double q : path.q) EXPECT_LE(q, q1 + 1e-12);

  const Path dem = sic_path(sample(), q1 + 0.06);
  const auto& q = dem.q;
  const auto& eps_1 = dem.eps_1;
  const auto stair = analysis::first_stair(q, eps_1);
  ASSERT_TRUE(stair.found) << "no stair of SIC DEM up to q/P = " << q1 + 0.06;
  std::printf("SEM q1/P %.4f, SIC DEM first stair within (%.4f, %.4f] (step %.3g times the median)\n", q1, stair.q_before,
              stair.q, stair.strain_step / stair.typical_step);
  EXPECT_NEAR(stair.q_before, q1, 0.03);
  expect_no_earlier_burst(dem, q1);
  // Regime I: eps_1 agrees at 0.8 q1 (the DEM's tolerance 1e-5 P a leaves about 1e-4).
  const double x = 0.8 * q1;
  const double e_sem = at(path.q, path.eps_1, x), e_dem = at(q, eps_1, x);
  EXPECT_NEAR(e_sem / e_dem, 1.0, 5e-3) << "eps_1 at q/P = " << x;
}

// 256 disks, seed 2: near q/P = 0.43 the network closes on a rattler, and the DEM stiffens by the
// contacts it then carries. Followed (wedged rattlers rejoining the network), the SEM ends where the
// DEM stairs; with rattlers pinned out of the network it ends more than 0.03 P before.
TEST(SemQ1, FollowsARattlerThatTheNetworkWedges) {
  const auto s = prepared(256, 2);
  const Path path = sem_path(s);
  ASSERT_FALSE(path.outcome.reached_max_q) << path.outcome.reason;
  const double q1 = path.outcome.q1;
  const Path dem = sic_path(s, q1 + 0.06);
  const auto stair = analysis::first_stair(dem.q, dem.eps_1);
  ASSERT_TRUE(stair.found) << "no stair of SIC DEM up to q/P = " << q1 + 0.06;
  std::printf("256 disks: SEM q1/P %.4f, SIC DEM first stair within (%.4f, %.4f]\n", q1, stair.q_before, stair.q);
  EXPECT_NEAR(stair.q_before, q1, 0.03);
  EXPECT_LE(q1, stair.q + 1e-12);  // never beyond the DEM's own end
  expect_no_earlier_burst(dem, q1);
  const double x = 0.8 * q1;
  EXPECT_NEAR(at(path.q, path.eps_1, x) / at(dem.q, dem.eps_1, x), 1.0, 2e-2) << "eps_1 at q/P = " << x;
  const double pinned = sem_path(s, false).outcome.q1;
  EXPECT_LT(pinned, stair.q_before - 0.03) << "rattlers pinned: q1/P " << pinned;
}

// Every position moved by up to `size` a, at random.
state::System<2> jittered(state::System<2> s, double size, std::uint64_t seed) {
  std::mt19937_64 random(seed);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  const double amplitude = size * 2.0 * s.particles.largest_radius();
  for (int a = 0; a < 2; ++a)
    for (double& x : s.particles.x[a]) x += amplitude * unit(random);
  return s;
}

TEST(SemQ1, DoesNotMoveWithRoundingLevelPerturbations) {
  const double q1 = sem_path(sample()).outcome.q1;
  for (std::uint64_t seed : {11u, 12u})
    EXPECT_NEAR(sem_path(jittered(sample(), 1e-12, seed)).outcome.q1, q1, 0.01) << "positions moved by 1e-12 a, seed " << seed;
}

// 256 disks, seed 5: near q/P = 0.76 a grain whose contacts carry almost no force has no
// consistent status, and rounding decided whether the path ended there (a local mechanism of that
// grain, or a singular system) or went on to the network's own end near 0.79. The grain leaves the
// network instead, and q1 is the same for every perturbation.
TEST(SemQ1, DoesNotMoveWithRoundingOnAFewHundredDisks) {
  const auto s = prepared(256, 5);
  const auto path = sem_path(s);
  ASSERT_FALSE(path.outcome.reached_max_q) << path.outcome.reason;
  std::printf("256 disks, seed 5: SEM q1/P %.4f (%s)\n", path.outcome.q1, path.outcome.reason.c_str());
  for (double size : {1e-12, 3e-12})
    for (std::uint64_t seed : {11u, 12u})
      EXPECT_NEAR(sem_path(jittered(s, size, seed)).outcome.q1, path.outcome.q1, 0.01)
          << "positions moved by " << size << " a, seed " << seed;
}

// The status LCPs started from the iteration's statuses: on a path whose statuses need them, the
// warm starts solve some and the path is that of cold starts to the bit (the same solutions, so the
// same statuses), up to the same q1.
TEST(SemQ1, WarmStartedStatusProblemsFollowTheColdPath) {
  const auto s = prepared(256, 2);
  const Path warm = sem_path(s), cold = sem_path(s, true, false);
  std::printf("256 disks, seed 2: %lld status LCPs, %lld warm\n", warm.outcome.lcp_solves, warm.outcome.lcp_warm_solves);
  EXPECT_GT(warm.outcome.lcp_warm_solves, 0);
  EXPECT_EQ(cold.outcome.lcp_warm_solves, 0);
  EXPECT_EQ(warm.outcome.lcp_solves, cold.outcome.lcp_solves);
  EXPECT_EQ(warm.outcome.q1, cold.outcome.q1);
  EXPECT_EQ(warm.q, cold.q);
  EXPECT_EQ(warm.eps_1, cold.eps_1);
}

}  // namespace
}  // namespace staircase
