// Study 3's test (studies/03-macroscopic-limit/biaxial-sic.toml, the file the main job runs) is
// quasistatic on a small sample (80 disks, kappa = 1e4, to eps_1 = 2e-4): every state of curve.csv
// is an equilibrium state with the lateral stress within 1 % of P, the measured q/P is the applied
// load k dq from the first increments on (no overshoot at start-up: the strain-controlled test at
// I = 1e-3 this replaces had q/P = 3.7 and a lateral stress of 3 P at eps_1 = 1e-4), eps_1 grows
// along the path, and the test ends complete at its strain range (test.sic_max_axial_strain).
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "../../cli/cli_harness.hpp"
#include "staircase/study/curve_statistics.hpp"

namespace staircase::cli::testing {
namespace {

class StudyThree : public CliTest {};

TEST_F(StudyThree, SicTestHoldsTheLateralStressAndFollowsTheLoadFromTheStart) {
  const std::string file = std::string(STAIRCASE_SOURCE_DIR) + "/studies/03-macroscopic-limit/biaxial-sic.toml";
  const double range = 2.0e-4;
  const auto r = run(file, {"sample.n=80", "contact.kappa=1.0e4", "sample.seed=3", "integration.threads=1",
                            "test.sic_max_axial_strain=" + std::to_string(range)});
  ASSERT_EQ(r.code, 0) << r.err << read_text(dir() / "out" / "summary.json");
  EXPECT_EQ(summary()["reason"], "sic_max_axial_strain reached");
  const study::Curve c = study::read_curve_csv(dir() / "out" / "curve.csv");
  const int eps_1 = c.column("eps_1"), q = c.column("q_over_p"), lateral = c.column("sigma_xx"),
            axial = c.column("sigma_yy"), eq = c.column("in_equilibrium");
  ASSERT_TRUE(eps_1 >= 0 && q >= 0 && lateral >= 0 && axial >= 0 && eq >= 0);
  const auto& e = c.values[static_cast<std::size_t>(eps_1)];
  ASSERT_GE(c.rows(), 12u);
  const double dq = 5.0e-3;  // test.dq_over_p of the file, P = 1
  for (std::size_t k = 0; k < c.rows(); ++k) {
    const auto at = [&](int col) { return c.values[static_cast<std::size_t>(col)][k]; };
    EXPECT_EQ(at(eq), 1.0) << "state " << k << " is not an equilibrium state";
    EXPECT_NEAR(at(lateral), 1.0, 0.01) << "lateral stress of state " << k;
    EXPECT_NEAR(at(q), static_cast<double>(k) * dq, 0.01) << "q/P of state " << k << " against the applied load";
    if (k > 0) {
      EXPECT_GT(e[k], e[k - 1] - 1e-7) << "eps_1 went back at state " << k;
    }
  }
  // Start-up: the first states carry the applied load and the small elastic strain of regime I
  // (of order q / kappa), not a dynamic overshoot.
  for (std::size_t k = 1; k <= 5; ++k) {
    EXPECT_NEAR(c.values[static_cast<std::size_t>(q)][k], static_cast<double>(k) * dq, 1e-3) << "state " << k;
    EXPECT_LT(e[k], 20.0 * static_cast<double>(k) * dq / 1.0e4) << "state " << k;
  }
  EXPECT_GE(e.back(), range);
  EXPECT_LT(e[e.size() - 2], range);  // it ends at the first state past the range
}

}  // namespace
}  // namespace staircase::cli::testing
