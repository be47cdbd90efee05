// Ensemble statistics against values computed by hand: resampling of curves (first passage, linear
// interpolation; the stairs of stress-controlled curves), mean and sample standard deviation per
// grid point, the flattened scalar table, the averaged fluctuations, and the power-law fit with its
// standard error.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <set>

#include "staircase/core/errors.hpp"
#include "staircase/study/curve_statistics.hpp"
#include "staircase/study/power_law_fit.hpp"
#include "staircase/study/running_statistics.hpp"
#include "staircase/study/sample_seed.hpp"
#include "staircase/study/scalar_statistics.hpp"

namespace staircase::study {
namespace {

Curve curve(const std::vector<double>& eps_1, const std::vector<double>& q, const std::vector<double>& eps_v = {}) {
  Curve c;
  c.columns = {"eps_1", "q_over_p", "eps_v"};
  c.values = {eps_1, q, eps_v.empty() ? std::vector<double>(eps_1.size(), 0.0) : eps_v};
  return c;
}

TEST(RunningStatistics, MeanAndSampleStandardDeviationOfOneTwoFour) {
  RunningStatistics s;
  for (double x : {1.0, 2.0, 4.0}) s.add(x);
  EXPECT_EQ(s.count(), 3);
  EXPECT_NEAR(s.mean(), 7.0 / 3.0, 1e-15);
  EXPECT_NEAR(s.standard_deviation(), std::sqrt(7.0 / 3.0), 1e-15);  // sum of squares 42/9 over n - 1 = 2
  EXPECT_EQ(s.min(), 1.0);
  EXPECT_EQ(s.max(), 4.0);
  RunningStatistics one;
  one.add(5.0);
  EXPECT_TRUE(std::isnan(one.standard_deviation()));
}

TEST(CurveCsv, KeepsNumericColumnsAndDropsTheStage) {
  const Curve c = parse_curve_csv("eps_1,q_over_p,stage\n0,0,loading\n0.01,0.2,loading\n0.02,nan,unloading\n", "test");
  ASSERT_EQ(c.columns, (std::vector<std::string>{"eps_1", "q_over_p"}));
  ASSERT_EQ(c.rows(), 3u);
  EXPECT_EQ(c.values[1][1], 0.2);
  EXPECT_TRUE(std::isnan(c.values[1][2]));
  EXPECT_THROW(parse_curve_csv("a,b\n1,2\n3\n", "short"), core::InputError);
}

TEST(Resample, LinearInterpolationAndNothingBeyondTheCurve) {
  const Curve b = curve({0.0, 0.005, 0.02}, {0.0, 0.1, 0.25});
  const auto v = resample(b, "eps_1", {0.0, 0.01, 0.02, 0.03});
  EXPECT_NEAR(v[1][0], 0.0, 1e-15);
  EXPECT_NEAR(v[1][1], 0.1 + (0.005 / 0.015) * 0.15, 1e-15);  // 0.15
  EXPECT_NEAR(v[1][2], 0.25, 1e-15);
  EXPECT_TRUE(std::isnan(v[1][3]));
  EXPECT_NEAR(v[0][1], 0.01, 1e-15);  // the grid column itself
}

TEST(Resample, FirstPassageOfANonMonotoneCurve) {
  // eps_1 goes 0 -> 0.01, back to 0.006 (unloading), on to 0.02.
  const Curve d = curve({0.0, 0.01, 0.006, 0.02}, {0.0, 0.1, 0.05, 0.3});
  const auto v = resample(d, "eps_1", {0.008, 0.015});
  EXPECT_NEAR(v[1][0], 0.08, 1e-15);                            // loading branch, not the return
  EXPECT_NEAR(v[1][1], 0.05 + (0.009 / 0.014) * 0.25, 1e-15);  // reloading past the old maximum
}

TEST(CurveStatistics, MeanStdAndCountPerGridPoint) {
  const std::vector<Curve> curves = {curve({0.0, 0.01, 0.02}, {0.0, 0.2, 0.3}), curve({0.0, 0.005, 0.02}, {0.0, 0.1, 0.25}),
                                     curve({0.0, 0.008}, {0.0, 0.16})};
  const auto s = curve_statistics(curves, "eps_1", uniform_grid(0.0, 0.02, 0.01));
  ASSERT_EQ(s.grid.size(), 3u);
  ASSERT_EQ(s.columns, (std::vector<std::string>{"q_over_p", "eps_v"}));
  EXPECT_EQ(s.count, (std::vector<long long>{3, 2, 2}));
  EXPECT_NEAR(s.mean[0][1], 0.175, 1e-15);
  EXPECT_NEAR(s.std[0][1], 0.05 / std::sqrt(2.0), 1e-15);
  EXPECT_NEAR(s.mean[0][2], 0.275, 1e-15);
  EXPECT_NEAR(s.std[0][0], 0.0, 1e-15);
  const std::string csv = format_curve_statistics_csv(s);
  EXPECT_EQ(csv.substr(0, csv.find('\n')), "eps_1,count,q_over_p_mean,q_over_p_std,eps_v_mean,eps_v_std");
}

TEST(CurveStatistics, DefaultGridSpansTheCurves) {
  const std::vector<Curve> curves = {curve({0.001, 0.01}, {0.0, 0.1}), curve({0.0, 0.04}, {0.0, 0.2})};
  const auto grid = grid_for(curves, GridChoice{});
  ASSERT_EQ(grid.size(), 201u);
  EXPECT_EQ(grid.front(), 0.0);
  EXPECT_NEAR(grid.back(), 0.04, 1e-15);
  GridChoice fixed;
  fixed.from = 0.0;
  fixed.to = 0.01;
  fixed.step = 0.0025;
  EXPECT_EQ(grid_for(curves, fixed).size(), 5u);
}

TEST(Fluctuations, StandardDeviationAveragedOverTheStrainRange) {
  // q/P = 10 eps_1 and 20 eps_1: std = sqrt(50) eps_1; eps_v = -0.1 eps_1 and 0.1 eps_1: std =
  // sqrt(0.02) eps_1; the mean of eps_1 over a uniform grid of [0, 0.02] is 0.01.
  const std::vector<Curve> curves = {curve({0.0, 0.04}, {0.0, 0.4}, {0.0, -0.004}),
                                     curve({0.0, 0.04}, {0.0, 0.8}, {0.0, 0.004})};
  const Fluctuations f = fluctuations(curves, 0.02, 200);
  EXPECT_EQ(f.points, 201);
  EXPECT_EQ(f.min_count, 2);
  EXPECT_NEAR(f.covered_eps_1, 0.02, 1e-15);
  EXPECT_NEAR(f.std_q_over_p, std::sqrt(50.0) * 0.01, 1e-12);
  EXPECT_NEAR(f.std_eps_v, std::sqrt(0.02) * 0.01, 1e-14);
}

// SIC curves (stress steps): rows at q = 0, 0.1, 0.2, 0.3 with eps_1 = 0, 0.001, 0.002 (regime I,
// small steps) and then a stair to 0.012 at q = 0.3. On an eps_1 grid the load is the later row's
// (q = 0.3 along the stair, not a ramp from 0.2), eps_v linear, and a grid point on a row takes it.
TEST(Resample, StressStepsOfASicCurveOnAStrainGrid) {
  const Curve c = curve({0.0, 0.001, 0.002, 0.012}, {0.0, 0.1, 0.2, 0.3}, {0.0, 0.0005, 0.001, -0.004});
  ASSERT_EQ(stress_columns(c), (std::vector<std::string>{"q_over_p"}));
  const std::vector<double> grid = {0.0, 0.0005, 0.002, 0.003, 0.007, 0.012, 0.013};
  const auto held = resample(c, "eps_1", grid, stress_columns(c));
  const std::vector<double> q = {0.0, 0.1, 0.2, 0.3, 0.3, 0.3};
  for (std::size_t i = 0; i < q.size(); ++i) EXPECT_NEAR(held[1][i], q[i], 1e-15) << "grid point " << i;
  EXPECT_TRUE(std::isnan(held[1][6]));  // beyond the curve
  EXPECT_NEAR(held[2][3], 0.001 - 0.1 * 0.005, 1e-15);  // eps_v linear along the stair: a tenth of it
  EXPECT_NEAR(held[2][4], 0.001 - 0.5 * 0.005, 1e-15);
  EXPECT_NEAR(held[0][4], 0.007, 1e-15);  // the grid column itself
  const auto linear = resample(c, "eps_1", grid);  // the strain-controlled reading, unchanged
  EXPECT_NEAR(linear[1][4], 0.25, 1e-15);
  EXPECT_NEAR(linear[1][1], 0.05, 1e-15);
  // Two samples with their stairs at different strains: the mean and std of the staircases, and
  // the fluctuations over 0 <= eps_1 <= 0.01 read them the same way.
  const Curve d = curve({0.0, 0.001, 0.0065}, {0.0, 0.1, 0.2}, {0.0, 0.0005, 0.0});
  const auto s = curve_statistics({c, d}, "eps_1", {0.0005, 0.004, 0.008}, stress_columns(c));
  EXPECT_NEAR(s.mean[0][1], 0.5 * (0.3 + 0.2), 1e-15);  // q at 0.004: 0.3 and 0.2
  EXPECT_NEAR(s.std[0][1], std::sqrt(0.005), 1e-12);
  EXPECT_EQ(s.count[2], 1);  // d ends at 0.0065
  EXPECT_NEAR(s.mean[0][0], 0.1, 1e-15);
  const auto f = fluctuations({c, d}, 0.01, 10, stress_columns(c));
  EXPECT_EQ(f.points, 7);  // grid points 0 ... 0.006 that both reach
  EXPECT_NEAR(f.covered_eps_1, 0.006, 1e-12);
}

TEST(ScalarStatistics, FlattensNumbersAndCountsPerKey) {
  const auto flat = flatten_numbers(nlohmann::json::parse(
      R"({"a": 1, "b": true, "c": {"d": 2}, "s": "x", "v": [1, 2], "h": [{"x": 1}], "m": [[1, 2], [3, 4]]})"));
  const std::map<std::string, double> expected = {{"a", 1.0},   {"b", 1.0},   {"c.d", 2.0},   {"v.0", 1.0},
                                                  {"v.1", 2.0}, {"m.0.0", 1}, {"m.0.1", 2.0}, {"m.1.0", 3.0},
                                                  {"m.1.1", 4}};
  EXPECT_EQ(flat, expected);
  const auto s = scalar_statistics({{{"phi", 1.0}, {"q1_over_p", 0.3}}, {{"phi", 2.0}}, {{"phi", 4.0}, {"q1_over_p", 0.5}}});
  EXPECT_EQ(s.samples, 3);
  EXPECT_EQ(s.keys.at("phi").count(), 3);
  EXPECT_NEAR(s.keys.at("phi").standard_deviation(), std::sqrt(7.0 / 3.0), 1e-15);
  EXPECT_EQ(s.keys.at("q1_over_p").count(), 2);
  EXPECT_NEAR(s.keys.at("q1_over_p").mean(), 0.4, 1e-15);
  const std::string csv = format_scalars_csv(s);
  EXPECT_NE(csv.find("phi,3,2.333333333,1.527525232,1,4\n"), std::string::npos) << csv;
}

TEST(PowerLawFit, ThreePointsByHand) {
  // log2 x = 0, 1, 2 and log y = 0, -L/2 + d, -L (L = ln 2): the middle point has no leverage, so
  // b = -1/2 exactly; residuals -d/3, 2d/3, -d/3, so s^2 = 2 d^2 / 3 and se(b) = d / (L sqrt 3).
  const double d = 0.1, L = std::log(2.0);
  const auto fit = fit_power_law({1.0, 2.0, 4.0}, {1.0, std::exp(-L / 2 + d), 0.5});
  EXPECT_NEAR(fit.exponent, -0.5, 1e-14);
  EXPECT_NEAR(fit.exponent_error, d / (L * std::sqrt(3.0)), 1e-14);
  EXPECT_NEAR(fit.prefactor, std::exp(d / 3.0), 1e-14);
  EXPECT_TRUE(std::isnan(fit_power_law({1.0, 4.0}, {1.0, 0.5}).exponent_error));
  EXPECT_THROW(fit_power_law({2.0, 2.0}, {1.0, 0.5}), core::InputError);
  EXPECT_THROW(fit_power_law({1.0, 2.0}, {1.0, 0.0}), core::InputError);
}

TEST(PowerLawFit, RecoversInverseSquareRootDecayUnderNoise) {
  // y = 0.3 N^-1/2 (1 + noise), 5% log-normal noise, N from 256 to 65536; seed printed.
  const unsigned seed = 12345;
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, 0.05);
  std::vector<double> n, y;
  for (double N = 256; N <= 65536; N *= 2)
    for (int r = 0; r < 3; ++r) {
      n.push_back(N);
      y.push_back(0.3 / std::sqrt(N) * std::exp(noise(rng)));
    }
  const auto fit = fit_power_law(n, y);
  SCOPED_TRACE("seed " + std::to_string(seed));
  // se(b) = sigma / sqrt(Sxx), Sxx = 3 sum (ln N_i - mean)^2 = 3 (ln 2)^2 * 60 for 9 doublings.
  const double expected_error = 0.05 / (std::log(2.0) * std::sqrt(3.0 * 60.0));
  EXPECT_NEAR(fit.exponent_error, expected_error, 0.4 * expected_error);
  EXPECT_NEAR(fit.exponent, -0.5, 3.0 * fit.exponent_error);
  EXPECT_NEAR(fit.prefactor, 0.3, 0.03);
}

TEST(SampleSeed, FollowsTheDocumentedSplitMix64Rule) {
  // Values of the formula of docs/formats.md, computed independently (Python, big integers).
  EXPECT_EQ(sample_seed(1, 0), 5225608189600411232ULL);
  EXPECT_EQ(sample_seed(1, 1), 6878622605533214259ULL);
  EXPECT_EQ(sample_seed(7, 3), 5376582964150736101ULL);
  std::set<std::uint64_t> seen;
  for (std::uint64_t k = 0; k < 10000; ++k) {
    const auto s = sample_seed(1, k);
    EXPECT_LT(s, 1ULL << 63);
    seen.insert(s);
  }
  EXPECT_EQ(seen.size(), 10000u);
}

}  // namespace
}  // namespace staircase::study
