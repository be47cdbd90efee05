// The associated SEM path against the limit load (docs/performance.md, table "SEM against q_u"): for 60 and
// 150 disks prepared at kappa = 1e5 and 1e6 (same seed), q1 of the associated path over q_u of the
// initial network. The gap is geometric, so it must shrink as the springs stiffen (measured: from
// 0.73 % to 0.21 % on 60 disks, 0.74 % to 0.35 % on 150); the non-associated path ends well below.
// It needs the contacts at the apex of the cone treated as the vertex of a standard material
// (path_following.cpp, status_check): with a plain gap the 60 disks at 1e6 ended at 0.95 q_u.
// Slow (tens of seconds: the stiff preparations), not in CI.
#include <gtest/gtest.h>

#include <cstdio>

#include <fmt/format.h>

#include "prepared_sample.hpp"
#include "staircase/experiment/protocol_config.hpp"
#include "staircase/io/config.hpp"
#include "staircase/experiment/system_builder.hpp"
#include "staircase/prep/protocol.hpp"
#include "staircase/limit/limit_analysis.hpp"
#include "staircase/sem/path_following.hpp"

namespace staircase {
namespace {

state::System<2> prepared(int n, double kappa) {
  return scenarios::prepared_sample<2>({"sample.n=" + std::to_string(n), fmt::format("contact.kappa={}", kappa), "sample.seed=3"});
}

double q1_over_qu(const state::System<2>& sample, double q_u, sem::SlidingRule rule) {
  sem::SemDef def;
  def.pressure = 1.0;
  def.max_q = 5.0;
  def.record_dq = 0.01;
  def.parts.sliding_rule = rule;
  auto s = sample;
  const auto outcome = sem::follow_path(s, def, {});
  std::printf("  %s: q1/q_u %.5f (%s, %lld events)\n", rule == sem::SlidingRule::associated ? "associated" : "non-associated",
              outcome.q1 / q_u, outcome.reason.c_str(), outcome.events);
  return outcome.q1 / q_u;
}

TEST(LimitSemKappa, AssociatedGapShrinksWithStiffness) {
  for (int n : {60, 150}) {
    double gap_soft = 0.0;
    for (double kappa : {1e5, 1e6}) {
      const auto s = prepared(n, kappa);
      limit::LimitDef def;
      def.pressure = 1.0;
      const auto limit = limit::limit_analysis<2>(s, def);
      ASSERT_EQ(limit.status, limit::LimitStatus::optimal);
      const double associated = q1_over_qu(s, limit.q_u, sem::SlidingRule::associated);
      const double non_associated = q1_over_qu(s, limit.q_u, sem::SlidingRule::non_associated);
      fmt::print("n {} kappa {:g}: q_u/P {:.5f}, associated q1/q_u {:.5f}, non-associated {:.4f}\n", n, kappa,
                 limit.q_u, associated, non_associated);
      EXPECT_LE(associated, 1.0);
      EXPECT_LT(non_associated, 0.95);
      const double gap = 1.0 - associated;
      if (kappa == 1e5) gap_soft = gap;
      else EXPECT_LT(gap, 0.5 * gap_soft) << n;
    }
  }
}

}  // namespace
}  // namespace staircase
