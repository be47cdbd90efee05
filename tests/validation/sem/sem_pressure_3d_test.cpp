// The 3D SEM triaxial path (docs/theory.md 10.5) at the two ends of the pressure series of the study
// (10 kPa and 1 MPa, state A packings prepared at each pressure from a frictionless packing at
// 1 kPa): between them the Hertz-Mindlin stiffness grows as P^(1/3) and every strain of regime I by
// a factor 10^(4/3), while the force ratios that decide the statuses keep their scale. The SEM must
// follow the strain-rate DEM at I = 1e-5 on the same packing within 1 % in eps_1 and eps_v below
// 0.8 q1, end within 0.05 P of where the DEM's q first stalls (the criteria), and the strains
// divided by (P / 100 kPa)^(2/3) start on the same slope at both pressures (kappa^-1 scaling).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "prepared_sample.hpp"
#include "triaxial_3d.hpp"
#include "staircase/sem/path_following_3d.hpp"

namespace staircase {
namespace {

using scenarios::add_row;
using scenarios::at;
using scenarios::Curve;

std::vector<std::string> settings(double pressure) {
  return {"sample.dim=3",          "sample.n=100",           "sample.seed=1",
          "sample.state=A",        "sample.boundary=periodic", "sample.pressure=" + std::to_string(pressure),
          "sample.low_pressure=1e3", "sample.diameter=1e-3",  "sample.density=2500",
          "contact.law=hertz_mindlin", "contact.young_modulus=7e10", "contact.poisson_ratio=0.3",
          "contact.friction=0.3",  "contact.damping=0.1",    "test.tolerance=1e-4",
          "test.kind=triaxial_src", "test.inertial_number=1e-5", "integration.threads=1"};
}

struct Comparison {
  double q1 = 0.0, dem_stall = 0.0;            // over P; dem_stall: first_stall() of the DEM's curve
  double worst_eps_1 = 0.0, worst_eps_v = 0.0;  // relative, below 0.8 q1
  double slope = 0.0;                           // eps_1 / (q/P) at 0.1 P, rescaled by (P / 100 kPa)^(-2/3)
  std::string reason;
};

// The DEM's first stall of q: the first running maximum that the next 5 % of axial strain (10 rows
// at least) does not raise by 2e-3 P (the rows' noise is about 1e-4 P). A peak, and also a plateau
// where the DEM rearranges and then hardens again on the new network (at 1 MPa here, at 1.064 P).
// The largest q if none.
double first_stall(const Curve& dem) {
  for (std::size_t k = 1; k < dem.q.size(); ++k) {
    if (dem.q[k] < *std::max_element(dem.q.begin(), dem.q.begin() + k)) continue;  // not a running maximum
    if (k + 10 >= dem.q.size()) break;  // the curve ends before the window does
    const double until = std::max(1.05 * dem.eps_1[k], dem.eps_1[k + 10]);  // and at least 10 rows
    if (dem.eps_1.back() < until) break;
    bool rises = false;
    for (std::size_t m = k + 1; m < dem.q.size() && dem.eps_1[m] <= until && !rises; ++m) rises = dem.q[m] > dem.q[k] + 2e-3;
    if (!rises) return dem.q[k];
  }
  return *std::max_element(dem.q.begin(), dem.q.end());
}

Comparison compare(double pressure) {
  const auto prepared = scenarios::prepared_sample<3>(settings(pressure));
  state::System<3> s = prepared;
  sem::SemDef def;
  def.pressure = pressure;
  def.max_q = 3.0 * pressure;
  def.record_dq = 0.01 * pressure;
  def.tolerance = 1e-4;
  Curve sem_curve;
  const auto outcome = sem::follow_path_3d(s, def, [&](state::System<3>& sys, const sem::SemPoint& point) {
    add_row(sem_curve, sys, point.q / pressure);
  });
  Comparison out;
  out.q1 = outcome.q1 / pressure;
  out.reason = outcome.reason;
  if (outcome.reached_max_q || sem_curve.q.size() < 10) return out;
  // The DEM to a third again of the SEM's last axial strain, past its first stall.
  const double last = sem_curve.eps_1.back();
  const Curve dem = scenarios::dem_triaxial(prepared, settings(pressure), pressure, 1.3 * last, last / 400.0);
  out.dem_stall = first_stall(dem);
  for (double q = 0.05; q <= 0.8 * out.q1; q += 0.05) {
    out.worst_eps_1 = std::max(out.worst_eps_1, std::abs(at(sem_curve, sem_curve.eps_1, q) / at(dem, dem.eps_1, q) - 1.0));
    out.worst_eps_v = std::max(out.worst_eps_v, std::abs(at(sem_curve, sem_curve.eps_v, q) / at(dem, dem.eps_v, q) - 1.0));
  }
  out.slope = at(sem_curve, sem_curve.eps_1, 0.1) / 0.1 * std::pow(pressure / 1.0e5, -2.0 / 3.0);
  return out;
}

TEST(SemPath3dPressure, FollowsTheDemAndEndsWhereItStallsFrom10kPaTo1MPa) {
  const Comparison low = compare(1.0e4), high = compare(1.0e6);
  for (const Comparison* c : {&low, &high}) {
    std::printf("q1/P %.4f (DEM's first stall of q %.4f), eps_1 within %.2e, eps_v within %.2e, rescaled slope %.4e: %s\n", c->q1,
                c->dem_stall, c->worst_eps_1, c->worst_eps_v, c->slope, c->reason.c_str());
    ASSERT_GT(c->dem_stall, 0.0) << c->reason;
    EXPECT_LT(c->worst_eps_1, 1e-2);
    EXPECT_LT(c->worst_eps_v, 1e-2);
    EXPECT_NEAR(c->q1, c->dem_stall, 0.05);
  }
  // kappa^-1 scaling: the same slope in rescaled strain within the spread of two packings prepared
  // apart (the networks differ: z rises with the pressure).
  EXPECT_NEAR(low.slope / high.slope, 1.0, 0.15);
}

}  // namespace
}  // namespace staircase
