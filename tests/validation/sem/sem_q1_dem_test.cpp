// The end of regime I: the SEM path's q1 against the first stair of the SIC DEM test on the same
// sample (docs/theory.md 10.3.3, the DEM the arbiter), the strains before it, the independence of
// q1 from rounding-level perturbations of the positions, and no recorded state beyond q1.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "staircase/analysis/stair_detection.hpp"
#include "staircase/dynamics/integrator.hpp"
#include "staircase/experiment/protocol_config.hpp"
#include "staircase/io/config.hpp"
#include "staircase/io/system_builder.hpp"
#include "staircase/loading/biaxial_sic.hpp"
#include "staircase/prep/protocol.hpp"
#include "staircase/sem/path_following.hpp"

namespace staircase {
namespace {

constexpr int kDisks = 100;
constexpr int kSeed = 4;

dynamics::System<2> prepared() {
  const auto config = io::Config::parse("", "test", {"sample.n=" + std::to_string(kDisks), "sample.seed=" + std::to_string(kSeed)});
  auto s = io::build_system<2>(config);
  const auto outcome = prep::run_protocol<2>(s, experiment::protocol_from<2>(config, s));
  if (!outcome.converged) throw std::runtime_error("preparation failed: " + outcome.reason);
  s.cell.h_start = s.cell.h;
  return s;
}

const dynamics::System<2>& sample() {
  static const dynamics::System<2> s = prepared();
  return s;
}

struct Path {
  sem::SemOutcome outcome;
  std::vector<double> q, eps_1;
};

Path sem_path(dynamics::System<2> s) {
  sem::SemDef def;
  def.pressure = 1.0;
  def.max_q = 2.0;
  def.record_dq = 0.01;
  def.gap_pairs = 0.01;
  def.wedged_rattlers = true;  // as the CLI's default
  Path p;
  p.outcome = sem::follow_path(s, def, [&](dynamics::System<2>& sys, const sem::SemPoint& point) {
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

TEST(SemQ1, EndsWhereSicDemMeetsItsFirstStair) {
  const Path path = sem_path(sample());
  ASSERT_FALSE(path.outcome.reached_max_q) << path.outcome.reason;
  const double q1 = path.outcome.q1;
  // No recorded state beyond q1: the last record is the last stable equilibrium.
  for (double q : path.q) EXPECT_LE(q, q1 + 1e-12);

  auto dem = sample();
  loading::SicDef sic;
  sic.pressure = 1.0;
  sic.dq = 1e-3;
  sic.max_q = q1 + 0.06;
  sic.relaxation.criterion.tolerance = 1e-5;
  sic.relaxation.criterion.reference_pressure = 1.0;
  sic.relaxation.max_steps = 1000000;
  std::vector<double> q, eps_1;
  loading::run_sic_test<2>(dem, sic, [&](dynamics::System<2>& s, const loading::SicPoint& p, const dynamics::EquilibriumReport&) {
    if (p.unloading) return;
    q.push_back(p.q);
    eps_1.push_back(s.cell.strain()[1]);
  });
  const auto stair = analysis::first_stair(q, eps_1);
  ASSERT_TRUE(stair.found) << "no stair of SIC DEM up to q/P = " << sic.max_q;
  std::printf("SEM q1/P %.4f, SIC DEM first stair within (%.4f, %.4f] (step %.3g times the median)\n", q1, stair.q_before,
              stair.q, stair.strain_step / stair.typical_step);
  EXPECT_NEAR(stair.q_before, q1, 0.03);
  // Regime I: eps_1 agrees at 0.8 q1 (the DEM's tolerance 1e-5 P a leaves about 1e-4).
  const double x = 0.8 * q1;
  const double e_sem = at(path.q, path.eps_1, x), e_dem = at(q, eps_1, x);
  EXPECT_NEAR(e_sem / e_dem, 1.0, 5e-3) << "eps_1 at q/P = " << x;
}

TEST(SemQ1, DoesNotMoveWithRoundingLevelPerturbations) {
  const double q1 = sem_path(sample()).outcome.q1;
  for (std::uint64_t seed : {11u, 12u}) {
    auto s = sample();
    std::mt19937_64 random(seed);
    std::uniform_real_distribution<double> unit(-1.0, 1.0);
    const double amplitude = 1e-12 * 2.0 * s.particles.largest_radius();
    for (int a = 0; a < 2; ++a)
      for (double& x : s.particles.x[a]) x += amplitude * unit(random);
    EXPECT_NEAR(sem_path(s).outcome.q1, q1, 0.01) << "positions moved by 1e-12 a, seed " << seed;
  }
}

}  // namespace
}  // namespace staircase
