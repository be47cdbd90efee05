// Limit analysis (theory 12) on prepared samples: the optimum's forces checked independently of the LP
// (grain by grain, from the positions alone), q_u against friction, the SEM path against q_u
// (associated rule: it ends at the limit load of its geometry; non-associated: clearly below; in 2D
// and along the 3D triaxial path), and the 3D pyramid bounds.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>

#include "prepared_sample.hpp"
#include "staircase/experiment/protocol_config.hpp"
#include "staircase/io/config.hpp"
#include "staircase/experiment/system_builder.hpp"
#include "staircase/prep/protocol.hpp"
#include "staircase/limit/limit_analysis.hpp"
#include "staircase/sem/path_following.hpp"
#include "staircase/sem/path_following_3d.hpp"

namespace staircase {
namespace {

const state::System<2>& sample_100() {
  static const auto s = scenarios::prepared_sample<2>({"sample.n=100", "contact.kappa=1e5", "sample.seed=2"});
  return s;
}

limit::LimitDef limit_definition() {
  limit::LimitDef def;
  def.pressure = 1.0;
  return def;
}

TEST(LimitAnalysisSample, OptimumBalancesEveryGrainAndRespectsCoulomb) {
  const auto& s = sample_100();
  const auto r = limit::limit_analysis<2>(s, limit_definition());
  ASSERT_EQ(r.status, limit::LimitStatus::optimal) << r.reason;
  EXPECT_GT(r.q_u, 0.0);
  const auto& net = r.network;
  const auto& p = s.particles;
  const double a = 2.0 * p.largest_radius();
  // Net force and moment of every grain, from the positions (not from the LP's matrix).
  std::vector<Vec<2>> force(p.size(), Vec<2>::Zero());
  std::vector<double> moment(p.size(), 0.0);
  Vec<2> wall_load = Vec<2>::Zero();  // the contacts' push on the two mobile walls
  std::size_t at_limit = 0;
  for (std::size_t c = 0; c < net.size(); ++c) {
    const auto i = net.grain_i[c];
    const double f_n = r.normal_force[c], f_t = r.tangential_force[c];
    EXPECT_GE(f_n, -1e-12) << "contact " << c;
    EXPECT_LE(std::abs(f_t), net.friction[c] * f_n * (1.0 + 1e-9) + 1e-12) << "contact " << c;
    if (r.at_limit[c]) {
      ++at_limit;
      EXPECT_NEAR(std::abs(f_t), net.friction[c] * f_n, 1e-9 * f_n) << "contact " << c;
    }
    Vec<2> n;
    double lever_i, lever_j = 0.0;
    if (net.is_wall(c)) {
      const int axis = net.wall[c] / 2;
      const bool upper = net.wall[c] % 2 == 1;
      n = Vec<2>::Unit(axis) * (upper ? 1.0 : -1.0);
      lever_i = p.radius[i];
    } else {
      const auto j = net.grain_j[c];
      const Vec<2> l = p.position(j) - p.position(i);
      n = l.normalized();
      const double h = p.radius[i] + p.radius[j] - l.norm();
      lever_i = p.radius[i] - 0.5 * h;
      lever_j = p.radius[j] - 0.5 * h;
    }
    const Vec<2> f = f_n * n + f_t * Vec<2>(-n[1], n[0]);  // on j, or on the wall
    EXPECT_NEAR((f - r.force[c]).norm(), 0.0, 1e-12 * f.norm() + 1e-15);
    force[i] -= f;
    moment[i] -= lever_i * f_t;  // (lever_i n) x (-f)
    if (net.is_wall(c)) {
      if (net.wall[c] % 2 == 1) wall_load[net.wall[c] / 2] += f.dot(n);
    } else {
      force[net.grain_j[c]] += f;
      moment[net.grain_j[c]] -= lever_j * f_t;  // (-lever_j n) x f
    }
  }
  EXPECT_EQ(at_limit, r.limit_contacts);
  EXPECT_GT(r.limit_contacts, 0u);
  std::size_t checked = 0;
  for (std::size_t g = 0; g < p.size(); ++g) {
    if (!net.in_network[g]) continue;
    ++checked;
    EXPECT_LT(force[g].norm(), 1e-9 * a) << "grain " << g;      // units of P a, P = 1
    EXPECT_LT(std::abs(moment[g]), 1e-9 * a * a) << "grain " << g;
  }
  EXPECT_GT(checked, 80u);
  EXPECT_NEAR(wall_load[0], 1.0 * s.cell.face_area(0), 1e-9 * s.cell.face_area(0));
  EXPECT_NEAR(wall_load[1], (1.0 + r.q_u) * s.cell.face_area(1), 1e-9 * s.cell.face_area(1));
}

// More friction, a larger cone at every contact: the admissible set grows, q_u with it.
TEST(LimitAnalysisSample, LimitLoadRisesWithFriction) {
  double previous = -1.0;
  for (double mu : {0.1, 0.2, 0.3, 0.5}) {
    auto s = sample_100();
    s.contact.friction_coefficient = mu;
    const auto r = limit::limit_analysis<2>(s, limit_definition());
    ASSERT_EQ(r.status, limit::LimitStatus::optimal) << r.reason;
    EXPECT_GT(r.q_u, previous * 1.01) << "mu = " << mu;
    previous = r.q_u;
  }
}

// The SEM path of a sample under the given sliding rule, recorded every 0.01 P, until it fails
// (the cap of 5 P is never reached on these samples).
sem::SemOutcome path_to_failure(state::System<2>& sample, sem::SlidingRule rule) {
  sem::SemDef def;
  def.pressure = 1.0;
  def.max_q = 5.0;
  def.record_dq = 0.01;
  def.parts.sliding_rule = rule;
  return sem::follow_path(sample, def, {});
}

// theory 12: with the associated rule the SEM path fails at q_u. On this sample (60 disks, kappa 1e5)
// it ends at q1 = 0.9927 q_u (measured): the gap is geometric. The LP on the geometry where the path
// ended (same contacts, grains moved by the path) gives q1 to 4e-5 (measured), and the gap shrinks
// with the strains, like 1 / kappa (docs/performance.md: 0.2 % at kappa = 1e6). With the non-associated rule
// the path ends well below (measured 0.843 q_u): the lower-bound theorem holds, the limit is not
// reached.
TEST(LimitAnalysisSem, AssociatedPathEndsAtTheLimitLoadOfItsGeometry) {
  const auto sample = scenarios::prepared_sample<2>({"sample.n=60", "contact.kappa=1e5", "sample.seed=3"});
  const auto limit = limit::limit_analysis<2>(sample, limit_definition());
  ASSERT_EQ(limit.status, limit::LimitStatus::optimal) << limit.reason;
  auto associated = sample;
  const auto a = path_to_failure(associated, sem::SlidingRule::associated);
  ASSERT_FALSE(a.reached_max_q);
  EXPECT_LE(a.q1, limit.q_u);
  EXPECT_GT(a.q1, 0.985 * limit.q_u) << a.reason;
  const auto moved = limit::limit_analysis<2>(associated, limit.network, limit_definition());
  ASSERT_EQ(moved.status, limit::LimitStatus::optimal) << moved.reason;
  EXPECT_NEAR(a.q1 / moved.q_u, 1.0, 1e-3);

  auto non_associated = sample;
  const auto na = path_to_failure(non_associated, sem::SlidingRule::non_associated);
  ASSERT_FALSE(na.reached_max_q);
  EXPECT_LT(na.q1, 0.95 * limit.q_u);
  EXPECT_LT(na.q1, a.q1);
}

// theory 12 again, on a sample where the associated path used to stop at half of q_u (0.505 q_u): a
// contact closing at the apex of its cone found no consistent status (open and closing, sticking
// outside the cone, sliding and dilating open again) and the path ended with a cascade of events.
// With the apex treated as the vertex of a standard material (open iff du lies in the dual cone,
// docs/theory.md 10.3) the associated path ends at q_u but for the geometric gap, of order the
// strains (about q_u / kappa times the network's geometric amplification): measured 1.1 % here,
// 0.7 to 1.8 % on other samples at kappa = 1e5, shrinking like 1 / kappa (slow test). Bound: 2 %.
// The non-associated path, with the same statuses up to the first sliding, ends strictly below.
TEST(LimitAnalysisSem, AssociatedPathReachesTheLimitLoadThroughContactsAtTheApex) {
  const auto sample = scenarios::prepared_sample<2>({"sample.n=100", "contact.kappa=1e5", "sample.seed=2"});
  const auto limit = limit::limit_analysis<2>(sample, limit_definition());
  ASSERT_EQ(limit.status, limit::LimitStatus::optimal) << limit.reason;
  auto associated = sample;
  const auto a = path_to_failure(associated, sem::SlidingRule::associated);
  ASSERT_FALSE(a.reached_max_q);
  std::printf("associated q1 / q_u = %.5f (%s)\n", a.q1 / limit.q_u, a.reason.c_str());
  EXPECT_LE(a.q1, limit.q_u * (1.0 + 1e-9));
  EXPECT_GT(a.q1, 0.98 * limit.q_u) << a.reason;
  auto non_associated = sample;
  const auto na = path_to_failure(non_associated, sem::SlidingRule::non_associated);
  std::printf("non-associated q1 / q_u = %.5f (%s)\n", na.q1 / limit.q_u, na.reason.c_str());
  ASSERT_FALSE(na.reached_max_q);
  EXPECT_LT(na.q1, 0.95 * limit.q_u);
}

// 3D periodic (triaxial load, zero shear stresses): the inscribed pyramid's q_u rises as the number
// of faces doubles (nested pyramids) and stays below the circumscribed pyramid's, which brackets
// the cone's q_u; the bracket closes like 1 - cos(pi / M).
TEST(LimitAnalysis3D, PyramidBoundRisesWithFacesBelowTheCone) {
  const auto s = scenarios::prepared_sample<3>({"sample.dim=3", "sample.n=60", "sample.seed=2", "sample.boundary=periodic"});
  double previous_lower = -1e300, previous_upper = 1e300, first_gap = 0.0, gap = 0.0;
  for (int faces : {4, 8, 16, 32}) {
    limit::LimitDef def;
    def.pressure = 1.0e5;  // sample.pressure, its 3D default
    def.pyramid_faces = faces;
    const auto lower = limit::limit_analysis<3>(s, def);
    def.circumscribed = true;
    const auto upper = limit::limit_analysis<3>(s, def);
    ASSERT_EQ(lower.status, limit::LimitStatus::optimal) << lower.reason;
    ASSERT_EQ(upper.status, limit::LimitStatus::optimal) << upper.reason;
    EXPECT_LT(lower.residual, 1e-8);
    EXPECT_GE(lower.q_u, previous_lower - 1e-9 * std::abs(previous_lower)) << faces;
    EXPECT_LE(upper.q_u, previous_upper + 1e-9 * std::abs(previous_upper)) << faces;
    EXPECT_LT(lower.q_u, upper.q_u) << faces;
    gap = upper.q_u - lower.q_u;
    if (faces == 4) first_gap = gap;
    previous_lower = lower.q_u;
    previous_upper = upper.q_u;
  }
  EXPECT_LT(gap, 0.05 * first_gap);  // 1 - cos(pi/32) = 0.016 (1 - cos(pi/4))
}


// The 3D triaxial path (theory 10.5) to its end, under the given sliding rule.
sem::SemOutcome path_to_failure_3d(state::System<3>& sample, sem::SlidingRule rule) {
  sem::SemDef def;
  def.pressure = 1.0e5;
  def.max_q = 5.0e5;
  def.record_dq = 0.01e5;
  def.tolerance = 1e-4;
  def.parts.sliding_rule = rule;
  return sem::follow_path_3d(sample, def, {});
}

// q_u of the Coulomb cone bracketed by the pyramids of 64 faces inscribed in it and circumscribed
// about it (0.12 % apart), in a cell that keeps its right angles as the path's does.
std::pair<double, double> cone_bracket(const state::System<3>& s) {
  limit::LimitDef def;
  def.pressure = 1.0e5;
  def.pyramid_faces = 64;
  def.orthogonal_cell = true;
  const auto lower = limit::limit_analysis<3>(s, def);
  def.circumscribed = true;
  const auto upper = limit::limit_analysis<3>(s, def);
  EXPECT_EQ(lower.status, limit::LimitStatus::optimal) << lower.reason;
  EXPECT_EQ(upper.status, limit::LimitStatus::optimal) << upper.reason;
  return {lower.q_u, upper.q_u};
}

// theory 12 in 3D: every state of the associated path is an equilibrium with forces in the cones,
// so its q stays below q_u of its own geometry (lower-bound theorem), and it ends at that q_u but
// for the geometric gap (the grains move by strains of order 1 / kappa, the limit is that of the
// frozen geometry). 60 beads of state A at 100 kPa with beads 100 times stiffer than glass (kappa
// about 2e5, as the 2D tests' 1e5): measured q1 = 0.9970 of the end's q_u (0.990 with glass on 60
// and 100 beads); the initial geometry's q_u is 0.4 % higher than the end's here, 4 % lower on
// 100 glass beads, whose network hardens on the way. The non-associated path ends clearly below
// (measured 0.845 q_u): without dilatancy the contacts cannot develop the limit force field.
TEST(LimitAnalysisSem3D, AssociatedPathEndsAtTheLimitLoadOfItsGeometry) {
  const auto sample = scenarios::prepared_sample<3>(
      {"sample.dim=3", "sample.n=60", "sample.seed=1", "sample.state=A", "sample.boundary=periodic",
       "sample.pressure=1e5", "sample.low_pressure=1e4", "contact.law=hertz_mindlin", "contact.young_modulus=7e12",
       "contact.poisson_ratio=0.3", "contact.friction=0.3", "contact.damping=0.1"});
  const auto [lower, upper] = cone_bracket(sample);
  auto associated = sample;
  const auto a = path_to_failure_3d(associated, sem::SlidingRule::associated);
  ASSERT_FALSE(a.reached_max_q) << a.reason;
  ASSERT_FALSE(a.events_spent) << a.reason;
  const auto [end_lower, end_upper] = cone_bracket(associated);
  std::printf("q_u initial [%.5f, %.5f], end [%.5f, %.5f]; associated q1 %.5f (%s)\n", lower / 1e5, upper / 1e5,
              end_lower / 1e5, end_upper / 1e5, a.q1 / 1e5, a.reason.c_str());
  EXPECT_LE(a.q1, end_upper * (1.0 + 1e-3));  // the out-of-balance forces allow 1e-4 P
  EXPECT_GT(a.q1, 0.99 * end_lower) << a.reason;
  auto non_associated = sample;
  const auto na = path_to_failure_3d(non_associated, sem::SlidingRule::non_associated);
  std::printf("non-associated q1 %.5f (%s)\n", na.q1 / 1e5, na.reason.c_str());
  ASSERT_FALSE(na.reached_max_q) << na.reason;
  EXPECT_LT(na.q1, 0.95 * lower);
  EXPECT_LT(na.q1, a.q1);
}

}  // namespace
}  // namespace staircase
