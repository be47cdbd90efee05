// test.kind = "yield" through the binary: a tiny prepared 2D sample gives a limit load, a summary
// with the documented keys and one limit_forces.csv row per network contact; bad cells and pyramids
// are refused before anything is written; test.limit_check adds the kinematic bound.
#include "cli_harness.hpp"

namespace staircase::cli::testing {
namespace {

using CliYield = CliTest;

TEST_F(CliYield, TinySampleWritesLimitLoadAndForces) {
  const auto r = run((kSourceDir / "examples" / "yield-2d.toml").string(), {"sample.n=40", "output.progress=off"});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto s = summary();
  EXPECT_EQ(s["test"], "yield");
  EXPECT_EQ(s["limit_status"], "optimal");
  EXPECT_TRUE(s["complete"].get<bool>());
  EXPECT_GT(s["qu_over_p"].get<double>(), 0.0);
  EXPECT_LT(s["limit_residual"].get<double>(), 1e-8);
  for (const char* key : {"limit_sliding_contacts", "limit_seconds", "limit_cpu_seconds", "limit_network_contacts"})
    EXPECT_TRUE(s.contains(key)) << key;
  std::istringstream csv(read_text(dir() / "out" / "limit_forces.csv"));
  std::string line;
  std::getline(csv, line);
  EXPECT_EQ(line, "i,j,wall,f_n,f_t,at_limit");
  std::size_t rows = 0, at_limit = 0;
  while (std::getline(csv, line)) {
    ++rows;
    if (line.back() == '1') ++at_limit;
  }
  EXPECT_EQ(rows, s["limit_network_contacts"].get<std::size_t>());
  EXPECT_EQ(at_limit, s["limit_sliding_contacts"].get<std::size_t>());
}

// test.limit_check: the kinematic LP on the same network, its bound equal to q_u, and the mechanism
// with one row per grain of the network.
TEST_F(CliYield, LimitCheckReportsTheKinematicBoundAndTheMechanism) {
  const auto r = run((kSourceDir / "examples" / "yield-2d.toml").string(),
                     {"sample.n=40", "output.progress=off", "test.limit_check=true"});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto s = summary();
  EXPECT_EQ(s["limit_kinematic_status"], "optimal");
  EXPECT_NEAR(s["qu_over_p_kinematic"].get<double>() / s["qu_over_p"].get<double>(), 1.0, 1e-7);
  EXPECT_LT(s["qu_duality_gap"].get<double>(), 1e-7);
  for (const char* key : {"limit_kinematic_seconds", "limit_kinematic_solve_seconds", "limit_kinematic_lp_rows"})
    EXPECT_TRUE(s.contains(key)) << key;
  std::istringstream csv(read_text(dir() / "out" / "limit_mechanism.csv"));
  std::string line;
  std::getline(csv, line);
  EXPECT_EQ(line, "grain,v_x,v_y,w");
  std::size_t rows = 0;
  while (std::getline(csv, line)) ++rows;
  EXPECT_EQ(rows, s["limit_network_grains"].get<std::size_t>());
}

TEST_F(CliYield, DefaultRunHasNoKinematicCheck) {
  const auto r = run((kSourceDir / "examples" / "yield-2d.toml").string(), {"sample.n=30", "output.progress=off"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_FALSE(summary().contains("qu_over_p_kinematic"));
  EXPECT_FALSE(std::filesystem::exists(dir() / "out" / "limit_mechanism.csv"));
}

TEST_F(CliYield, RefusesA3DWalledCell) {
  EXPECT_BAD_INPUT(run("", {"test.kind=yield", "sample.dim=3", "sample.boundary=walls", "sample.n=100", "sample.gas_fraction=0.1"}), *this / "out",
                   "test.kind = \"yield\"", "periodic");
}

TEST_F(CliYield, RefusesAPyramidOfTwoFaces) {
  EXPECT_BAD_INPUT(run("", {"test.kind=yield", "sample.dim=3", "sample.boundary=periodic", "sample.n=100",
                            "test.pyramid_faces=2"}),
                   *this / "out", "test.pyramid_faces = 2", "at least 3");
}

}  // namespace
}  // namespace staircase::cli::testing
