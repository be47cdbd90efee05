// Preparation through the binary (theory 9.4): inputs a preparation cannot start from are refused
// with exit 2 and nothing written; a prepared sample brought to another pressure and back ends in
// equilibrium at each target.
#include "cli_harness.hpp"

namespace staircase::cli::testing {
namespace {

using CliPrepare = CliTest;

TEST_F(CliPrepare, ImpossibleGasDensityIsRefused) {
  EXPECT_BAD_INPUT(run("", {"sample.gas_fraction=0.95"}), *this / "out", "'sample.gas_fraction' = 0.95",
                   "too dense");
  EXPECT_BAD_INPUT(run("", {"sample.gas_fraction=0.65"}), *this / "out", "sample.gas_fraction = 0.65",
                   "lower the gas fraction");
}

TEST_F(CliPrepare, UnknownStateIsRefused) {
  EXPECT_BAD_INPUT(run("", {"sample.state=B"}), *this / "out", "'sample.state' = \"B\"", "frictionless, A, C, D");
}

TEST_F(CliPrepare, LowPressureAboveTheTargetIsRefused) {
  EXPECT_BAD_INPUT(run("", {"sample.state=A", "sample.low_pressure=2"}), *this / "out", "sample.low_pressure = 2",
                   "must not exceed sample.pressure");
}

TEST_F(CliPrepare, PressureRatioOfOneIsRefused) {
  EXPECT_BAD_INPUT(run("", {"test.pressure_ratio=1"}), *this / "out", "test.pressure_ratio = 1", "greater than 1");
}

TEST_F(CliPrepare, SetPressureOnAGasIsRefused) {
  EXPECT_BAD_INPUT(run("", {"test.kind=set_pressure"}), *this / "out", "set_pressure", "carries no pressure");
}

// The preparation's stages take sample.preparation_max_steps when it is set, test.max_steps when
// it is 0: a test can keep its increments on a short budget without losing a long preparation.
TEST_F(CliPrepare, PreparationHasABudgetOfItsOwn) {
  const std::vector<std::string> small = {"sample.n=60", "contact.kappa=1e4", "output.vtk=false"};
  auto with = [&](std::vector<std::string> extra) {
    extra.insert(extra.begin(), small.begin(), small.end());
    return extra;
  };
  const auto full = run("", small, "full");
  ASSERT_EQ(full.code, 0) << full.err;
  const long long needed = summary("full")["steps"].get<long long>();
  ASSERT_GT(needed, 2000);
  const std::string short_budget = "=" + std::to_string(needed / 4);
  EXPECT_EQ(run("", with({"test.max_steps" + short_budget}), "short").code, 3);
  EXPECT_NE(summary("short")["reason"].get<std::string>().find("step budget"), std::string::npos);
  const auto own = run("", with({"test.max_steps" + short_budget, "sample.preparation_max_steps=4000000"}), "own");
  ASSERT_EQ(own.code, 0) << own.err;
  EXPECT_EQ(summary("own")["steps"].get<long long>(), needed);  // the same preparation, step for step
  EXPECT_EQ(run("", with({"sample.preparation_max_steps" + short_budget}), "capped").code, 3);
}

TEST_F(CliPrepare, PreparedSampleServesAPressureSeries) {
  const std::vector<std::string> small = {"sample.n=120", "contact.kappa=1e4", "output.vtk=false"};
  ASSERT_EQ(run("", small, "prep").code, 0);
  const auto prepared = summary("prep");
  EXPECT_TRUE(prepared["in_equilibrium"].get<bool>());
  EXPECT_EQ(prepared["state"], "frictionless");
  EXPECT_GT(prepared["phi_bulk"].get<double>(), 0.7);  // a dense packing, not a gas

  // Down by a factor 4 in two stages (test.pressure_ratio = 2), then back up. The experiment file
  // sets no contact key: the sample keeps its springs (a contact.kappa would redefine K_N at the
  // new pressure).
  write_text(*this / "series.toml", "[test]\nkind = \"set_pressure\"\n");
  auto series = [&](const std::string& from, const std::string& pressure, const std::string& out) {
    return run("series.toml", { "sample.from=" + from, "sample.pressure=" + pressure, "output.vtk=false"}, out);
  };
  ASSERT_EQ(series("prep/final.sample", "0.25", "low").code, 0);
  const auto low = summary("low");
  EXPECT_TRUE(low["in_equilibrium"].get<bool>());
  for (const auto& sigma : low["axis_stress"]) EXPECT_NEAR(sigma.get<double>(), 0.25, 0.25 * 1e-5);
  EXPECT_LT(low["phi"].get<double>(), prepared["phi"].get<double>());  // decompression dilates
  EXPECT_EQ(low["friction"].get<double>(), 0.25);                      // the sample keeps its friction
  ASSERT_EQ(series("low/final.sample", "1", "back").code, 0);
  const auto back = summary("back");
  EXPECT_TRUE(back["in_equilibrium"].get<bool>());
  for (const auto& sigma : back["axis_stress"]) EXPECT_NEAR(sigma.get<double>(), 1.0, 1e-5);
  EXPECT_GT(back["phi"].get<double>(), low["phi"].get<double>());
}

}  // namespace
}  // namespace staircase::cli::testing
