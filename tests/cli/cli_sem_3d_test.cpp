// test.kind = "sem" in 3D through the binary (examples/sem-3d.toml): a prepared state A packing in
// a periodic cell loaded along its triaxial path, its rows at the applied stresses; a path stopped by
// its event budget reported incomplete; the associated rule's dilation, kept by its final sample.
#include <cmath>
#include <cstdlib>
#include <map>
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

// The last row of a curve.csv, by column name (a field that is not a number reads as NaN).
std::map<std::string, double> last_row(const std::filesystem::path& csv_path) {
  std::istringstream csv(read_text(csv_path));
  std::string header, line, last;
  std::getline(csv, header);
  while (std::getline(csv, line)) last = line;
  std::map<std::string, double> row;
  std::istringstream names(header), fields(last);
  for (std::string name, field; std::getline(names, name, ',') && std::getline(fields, field, ',');) {
    char* end = nullptr;
    const double value = std::strtod(field.c_str(), &end);
    row[name] = end != field.c_str() && *end == '\0' ? value : std::nan("");
  }
  return row;
}

// The associated rule: sliding contacts dilate, so that at the same q the packing has contracted
// less than under the non-associated rule (40 beads to 0.3 P: measured eps_v 4.48e-5 against
// 4.89e-5); its final.sample keeps the dilation and the rule, so that the state it reloads is the
// same (the same coordination in the limit analysis of it).
TEST_F(CliSem3d, TheAssociatedRuleDilatesAndItsSampleKeepsTheDilation) {
  const std::string example = (kSourceDir / "examples" / "sem-3d.toml").string();
  const auto a = run(example, {"sample.n=40", "output.progress=off", "test.max_q_over_p=0.3",
                               "test.sliding_rule=associated"}, "associated");
  ASSERT_EQ(a.code, 0) << a.err;
  EXPECT_EQ(summary("associated")["sliding_rule"].get<std::string>(), "associated");
  const auto na = run(example, {"sample.from=associated/prepared.sample", "output.progress=off",
                                "test.max_q_over_p=0.3", "test.sliding_rule=non-associated"}, "non-associated");
  ASSERT_EQ(na.code, 0) << na.err;
  const auto dilated = last_row(dir() / "associated" / "curve.csv");
  const auto plain = last_row(dir() / "non-associated" / "curve.csv");
  ASSERT_NEAR(dilated.at("q_over_p"), 0.3, 1e-6);
  ASSERT_NEAR(plain.at("q_over_p"), 0.3, 1e-6);
  EXPECT_LT(dilated.at("eps_v"), 0.98 * plain.at("eps_v"));
  EXPECT_NE(read_text(dir() / "associated" / "final.sample").find("\nassociated_sliding 1\n"), std::string::npos);
  const auto y = run(example, {"sample.from=associated/final.sample", "output.progress=off", "test.kind=yield",
                               "test.orthogonal_cell=true"}, "yield");
  ASSERT_EQ(y.code, 0) << y.err;
  EXPECT_EQ(summary("yield")["z"].get<double>(), summary("associated")["z"].get<double>());
  EXPECT_GT(summary("yield")["qu_over_p_upper"].get<double>(), 0.3);
}

}  // namespace
}  // namespace staircase::cli::testing
