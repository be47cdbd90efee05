// test.kind = "sem" in 3D through the binary (examples/sem-3d.toml): a prepared state A packing in
// a periodic cell loaded along its triaxial path, its rows at the applied stresses; a path stopped by
// its event budget reported incomplete; the associated rule, which the dynamics' contact law does
// not have, refused before anything is written.
#include <cmath>
#include <sstream>

#include "cli_harness.hpp"

namespace staircase::cli::testing {
namespace {

using CliSem3d = CliTest;

TEST_F(CliSem3d, FollowsTheTriaxialPathOfAPeriodicPacking) {
  const auto r = run((kSourceDir / "examples" / "sem-3d.toml").string(),
                     {"sample.n=40", "output.progress=off", "test.max_q_over_p=0.1", "test.dq_over_p=0.02"});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto s = summary();
  EXPECT_EQ(s["test"].get<std::string>(), "sem");
  EXPECT_EQ(s["q1_reason"].get<std::string>(), "max_q_over_p reached");
  EXPECT_NEAR(s["q1_over_p"].get<double>(), 0.1, 1e-12);
  EXPECT_GT(s["events"].get<long long>(), 0);
  std::istringstream csv(read_text(dir() / "out" / "curve.csv"));
  std::string line;
  std::getline(csv, line);
  std::vector<std::string> names;
  for (std::istringstream header(line); std::getline(header, line, ',');) names.push_back(line);
  int rows = 0;
  while (std::getline(csv, line)) {
    std::istringstream fields(line);
    std::string field;
    std::map<std::string, std::string> row;
    for (const auto& name : names) {
      std::getline(fields, field, ',');
      row[name] = field;
    }
    // The lateral stresses held at P = 1e5 Pa to the tolerance (1e-4 P), q/P on the record grid.
    EXPECT_NEAR(std::stod(row["sigma_xx"]), 1e5, 10.0) << line;
    EXPECT_NEAR(std::stod(row["sigma_yy"]), 1e5, 10.0) << line;
    EXPECT_NEAR(std::stod(row["sigma_zz"]) - 1e5, 1e5 * std::stod(row["q_over_p"]), 10.0) << line;
    ++rows;
  }
  EXPECT_EQ(rows, 6);  // q/P = 0, 0.02, ..., 0.1
}

// A path stopped by test.max_events has not reached q1: an incomplete run (exit code 3), whatever
// words its reason holds; one that ends at q1, by whatever check, is complete.
TEST_F(CliSem3d, ThePathStoppedByItsEventBudgetIsIncomplete) {
  const auto r = run((kSourceDir / "examples" / "sem-3d.toml").string(),
                     {"sample.n=40", "output.progress=off", "test.max_q_over_p=0.1", "test.max_events=1"});
  EXPECT_EQ(r.code, 3) << r.err;
  const auto s = summary();
  EXPECT_FALSE(s["complete"].get<bool>());
  EXPECT_NE(s["reason"].get<std::string>().find("event budget of 1 spent"), std::string::npos) << s.dump();
  EXPECT_LT(s["q_over_p"].get<double>(), 0.1);
}

TEST_F(CliSem3d, TheAssociatedRuleIsRefused) {
  const auto r = run((kSourceDir / "examples" / "sem-3d.toml").string(),
                     {"sample.n=40", "output.progress=off", "test.sliding_rule=associated"});
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("non-associated rule only"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir() / "out" / "summary.json"));
}

}  // namespace
}  // namespace staircase::cli::testing
