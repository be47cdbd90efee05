// test.kind = "sem" through the binary: curve.csv carries the energy ledger of the path under the
// DEM's names (no viscous_dissipation in statics), each row balances its own columns, and
// summary.json's energy object and energy_residual are those of the last state.
#include <cmath>
#include <map>

#include "cli_harness.hpp"

namespace staircase::cli::testing {
namespace {

using CliSemEnergy = CliTest;

std::vector<std::map<std::string, double>> read_curve(const std::filesystem::path& path) {
  std::istringstream csv(read_text(path));
  std::string line;
  std::getline(csv, line);
  std::vector<std::string> names;
  for (std::istringstream header(line); std::getline(header, line, ',');) names.push_back(line);
  std::vector<std::map<std::string, double>> rows;
  while (std::getline(csv, line)) {
    std::map<std::string, double> row;
    std::istringstream fields(line);
    std::string field;
    for (const auto& name : names) {
      std::getline(fields, field, ',');
      if (name != "stage") row[name] = std::stod(field);
    }
    rows.push_back(row);
  }
  return rows;
}

TEST_F(CliSemEnergy, CurveAndSummaryCarryTheBalance) {
  const auto r = run((kSourceDir / "examples" / "sem-2d.toml").string(),
                     {"sample.n=40", "output.progress=off", "test.max_q_over_p=0.3", "test.dq_over_p=0.05"});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto rows = read_curve(dir() / "out" / "curve.csv");
  ASSERT_GE(rows.size(), 2u);
  for (const char* name : {"boundary_work", "friction_dissipation", "energy_residual", "elastic_energy"})
    ASSERT_TRUE(rows[0].count(name)) << name;
  EXPECT_FALSE(rows[0].count("viscous_dissipation"));
  const double start = rows[0].at("elastic_energy");
  EXPECT_EQ(rows[0].at("boundary_work"), 0.0);
  for (std::size_t k = 1; k < rows.size(); ++k) {
    const auto& row = rows[k];
    const double work = row.at("boundary_work");
    EXPECT_GT(work, 0.0) << "row " << k;
    EXPECT_GE(row.at("friction_dissipation"), 0.0) << "row " << k;
    // elastic_energy has 6 significant digits in curve.csv: the balance of the columns to that.
    const double balance = work - (row.at("elastic_energy") - start) - row.at("friction_dissipation");
    EXPECT_NEAR(row.at("energy_residual"), balance, 3e-6 * row.at("elastic_energy")) << "row " << k;
    EXPECT_LT(std::abs(row.at("energy_residual")), 1e-5 * work) << "row " << k;
  }
  const auto s = summary();
  const auto& last = rows.back();
  EXPECT_NEAR(s["energy"]["boundary_work"].get<double>(), last.at("boundary_work"), 1e-9 * last.at("boundary_work"));
  EXPECT_NEAR(s["energy"]["friction_dissipation"].get<double>(), last.at("friction_dissipation"),
              1e-9 * last.at("boundary_work"));
  EXPECT_NEAR(s["energy_residual"].get<double>(), last.at("energy_residual"), 1e-9 * last.at("boundary_work"));
  EXPECT_NEAR(s["elastic_energy"].get<double>(), last.at("elastic_energy"), 1e-5 * last.at("elastic_energy"));
  EXPECT_TRUE(s.contains("energy_released"));
}

// A path that ends at q1 writes no state beyond it: the DEM's view of every recorded state (the
// q_over_p of curve.csv, from the wall forces of a force evaluation) is the path's load, at most q1,
// and every row is in equilibrium by the DEM's criterion at the path's axial load.
TEST_F(CliSemEnergy, NoRowBeyondQ1) {
  const auto r = run((kSourceDir / "examples" / "sem-2d.toml").string(),
                     {"sample.n=60", "contact.kappa=1.0e4", "output.progress=off", "test.dq_over_p=0.02"});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto s = summary();
  ASSERT_TRUE(s["q1_reached"].get<bool>()) << s.dump();
  const double q1 = s["q1_over_p"].get<double>();
  const auto rows = read_curve(dir() / "out" / "curve.csv");
  ASSERT_GE(rows.size(), 3u);
  for (std::size_t k = 0; k < rows.size(); ++k) EXPECT_LE(rows[k].at("q_over_p"), q1 + 1e-6) << "row " << k;
  EXPECT_NEAR(rows.back().at("q_over_p"), q1, 0.02 + 1e-6);
  EXPECT_EQ(rows[1].at("in_equilibrium"), 1.0);
}

}  // namespace
}  // namespace staircase::cli::testing
