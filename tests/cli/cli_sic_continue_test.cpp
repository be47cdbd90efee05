// A SIC test continued from a state saved under load (test.start_q_over_p): the increments go on
// from the load the sample carries, along the same path as one test run through (the use: a finer
// test.dq_over_p near q1); a load that does not match the sample's is refused.
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli_harness.hpp"

namespace staircase::cli::testing {
namespace {

// The columns q_over_p and eps_1 of a curve.csv.
struct Curve {
  std::vector<double> q, eps_1;
};
Curve read_curve(const std::filesystem::path& path) {
  std::istringstream in(read_text(path));
  std::string line;
  std::getline(in, line);
  std::vector<std::string> header;
  for (std::istringstream h(line); std::getline(h, line, ',');) header.push_back(line);
  const auto column = [&](const std::string& name) {
    return static_cast<std::size_t>(std::find(header.begin(), header.end(), name) - header.begin());
  };
  const std::size_t q_column = column("q_over_p"), e_column = column("eps_1");
  Curve c;
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    for (std::istringstream r(line); std::getline(r, line, ',');) f.push_back(line);
    if (f.size() != header.size()) continue;
    c.q.push_back(std::stod(f[q_column]));
    c.eps_1.push_back(std::stod(f[e_column]));
  }
  return c;
}

const char* kSic = "[test]\nkind = \"biaxial_sic\"\ndq_over_p = 0.05\n[output]\nvtk = false\n";

class CliSicContinue : public CliTest {
 protected:
  void SetUp() override {
    write_text(*this / "sic.toml", kSic);
    ASSERT_EQ(run("", {"sample.n=60", "contact.kappa=1e4", "output.vtk=false"}, "prep").code, 0);
  }
};

TEST_F(CliSicContinue, GoesOnFromTheLoadOfTheSampleAlongThePathOfOneRun) {
  ASSERT_EQ(run("sic.toml", {"sample.from=prep/final.sample", "test.max_q_over_p=0.2"}, "whole").code, 0);
  ASSERT_EQ(run("sic.toml", {"sample.from=prep/final.sample", "test.max_q_over_p=0.1"}, "first").code, 0);
  const CliResult r =
      run("sic.toml", {"sample.from=first/final.sample", "test.start_q_over_p=0.1", "test.max_q_over_p=0.2"}, "rest");
  ASSERT_EQ(r.code, 0) << r.err;
  const Curve whole = read_curve(*this / "whole" / "curve.csv"), rest = read_curve(*this / "rest" / "curve.csv");
  ASSERT_EQ(whole.q.size(), 5u);  // q/P = 0, 0.05, 0.1, 0.15, 0.2
  ASSERT_EQ(rest.q.size(), 3u);   // 0.1, 0.15, 0.2
  const auto summary = nlohmann::json::parse(read_text(*this / "rest" / "summary.json"));
  EXPECT_EQ(summary.at("increments").get<int>(), 2);
  for (std::size_t k = 0; k < rest.q.size(); ++k) {
    EXPECT_NEAR(rest.q[k], whole.q[k + 2], 1e-4) << "row " << k;
    // Strains from the start of each test: the continued one's increments are the whole one's.
    const double whole_step = whole.eps_1[k + 2] - whole.eps_1[2];
    EXPECT_NEAR(rest.eps_1[k], whole_step, 1e-3 * std::abs(whole.eps_1[4] - whole.eps_1[2])) << "row " << k;
  }
  EXPECT_GT(rest.eps_1.back(), 0.0);  // compression positive: the axial strain grows with q
}

TEST_F(CliSicContinue, ALoadThatIsNotTheSamplesIsRefused) {
  ASSERT_EQ(run("sic.toml", {"sample.from=prep/final.sample", "test.max_q_over_p=0.1"}, "first").code, 0);
  const CliResult r =
      run("sic.toml", {"sample.from=first/final.sample", "test.start_q_over_p=0.3", "test.max_q_over_p=0.5"}, "rest");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("test.start_q_over_p"), std::string::npos) << r.err;
  // The load it carries, 0.1 to the equilibrium tolerance (1e-5 P).
  const std::size_t at = r.err.find("carries q/P = ");
  ASSERT_NE(at, std::string::npos) << r.err;
  EXPECT_NEAR(std::stod(r.err.substr(at + 14)), 0.1, 1e-4) << r.err;
  EXPECT_FALSE(std::filesystem::exists(*this / "rest"));
  const CliResult fresh = run("sic.toml", {"test.start_q_over_p=0.1"}, "gas");
  EXPECT_EQ(fresh.code, 2);
  EXPECT_NE(fresh.err.find("needs sample.from"), std::string::npos) << fresh.err;
}

}  // namespace
}  // namespace staircase::cli::testing
