// The table of bad-input cases: each row a command line, the exit code it must end with, the
// fragments its message must hold (the key, option or file at fault), and that it leaves no result
// behind. Exit 2 is a refusal before any work; exit 3 a run that ended early with its reason.
#include <ostream>

#include "cli_harness.hpp"

namespace staircase::cli::testing {
namespace {

struct BadInput {
  const char* name;
  std::vector<std::string> args;  // after `staircase`; "DIR" is a folder the test makes
  int code;
  std::vector<std::string> fragments;
};

std::ostream& operator<<(std::ostream& os, const BadInput& b) { return os << b.name; }

// A 30-disk frictionless compression: small enough for every row to run in well under a second.
std::vector<std::string> run_with(std::initializer_list<std::string> sets) {
  std::vector<std::string> args = {"run", "--out", "out", "--set", "sample.n=30", "--set", "test.kind=compress"};
  for (const auto& s : sets) args.insert(args.end(), {"--set", s});
  return args;
}

const std::vector<BadInput> kCases = {
    // Plausibility limits of the experiment keys (docs/config.md "Limits").
    {"TimeStepFarBeyondStability", run_with({"integration.time_step=1000"}), 2,
     {"'integration.time_step'", "shortest contact period", "stable"}},
    {"TimeStepFractionBeyondStability", run_with({"integration.time_step_fraction=50"}), 2,
     {"'integration.time_step_fraction'", "0.1"}},
    {"FireStepBeyondStability", run_with({"test.fire_time_step_factor=100"}), 2,
     {"'test.fire_time_step_factor'", "FIRE"}},
    {"DensityThatOverflows", run_with({"sample.density=1e300"}), 2, {"'sample.density'", "magnitudes"}},
    {"StiffnessTooSmallToRepresent", run_with({"contact.normal_stiffness=1e-300"}), 2, {"'contact.normal_stiffness'"}},
    {"LinearLawTooSoftForThePressure", run_with({"contact.kappa=1"}), 2, {"'contact.kappa'", "too soft", "deflected"}},
    {"HertzLawTooSoftForThePressure", run_with({"contact.law=hertz_mindlin", "contact.young_modulus=1e-50"}), 2,
     {"'contact.young_modulus'", "too soft"}},
    {"StrainRateOfADenseFlow",
     run_with({"test.kind=triaxial_src", "test.strain_rate=1e50", "test.max_axial_strain=0.001"}), 2,
     {"'test.strain_rate'", "inertial number", "quasistatic"}},
    {"InertialNumberOfADenseFlow", run_with({"test.kind=triaxial_src", "test.inertial_number=1e6"}), 2,
     {"'test.inertial_number'", "quasistatic"}},
    {"CompressionFasterThanGrainsFollow", run_with({"sample.compression_inertial_number=10"}), 2,
     {"'sample.compression_inertial_number'"}},
    {"UnloadByBeyondAnyMagnitude", run_with({"test.kind=biaxial_sic", "test.unload_at=0.2", "test.unload_by=1e300"}), 2,
     {"'test.unload_by'"}},
    // Counts beyond the machine or the file, refused before anything is allocated.
    {"MoreGrainsThanTheMachineHolds", run_with({"sample.n=2000000000"}), 2, {"'sample.n'", "grains"}},
    {"GasTooDiluteToCompress", run_with({"sample.gas_fraction=1e-12"}), 2, {"'sample.gas_fraction'"}},
    {"LammpsHeaderCountBeyondTheFile", run_with({"sample.from=big.data", "sample.dim=3"}), 2,
     {"big.data:3", "400000000 atoms", "bytes"}},
    // Malformed or empty samples, nonsense accepted before.
    {"LammpsSecondBoxLine", run_with({"sample.from=box2.data", "sample.dim=3", "test.kind=measure"}), 2,
     {"box2.data:8", "a second 'xlo xhi' line"}},
    {"LammpsWithNoAtoms", run_with({"sample.from=none.data", "test.kind=measure"}), 2,
     {"none.data", "0 grains", "at least 2"}},
    {"UnloadAtTrailingComma", run_with({"test.kind=biaxial_sic", "test.unload_at=0.2,0.4,"}), 2,
     {"test.unload_at", "a comma with no number after it"}},
    {"DiameterBeyondAnyMagnitude", run_with({"sample.diameter=1e-300"}), 2, {"'sample.diameter'"}},
    {"ResumeAFile", {"run", "--resume", "big.data", "--set", "test.kind=biaxial_sic"}, 2,
     {"--resume big.data", "is a file, not the folder of a run"}},
    {"UnknownSubcommand", {"frobnicate"}, 2, {"unknown subcommand 'frobnicate'", "run, bench"}},
    // Folders where files are expected.
    {"FolderAsTheExperiment", {"run", "DIR", "--out", "out"}, 2, {"DIR", "is a folder"}},
    {"FolderAsTheSample", run_with({"sample.from=DIR"}), 2, {"DIR", "is a folder"}},
    // Negative or zero counts and sizes on the command line.
    {"BenchNegativeSteps", {"bench", "dem", "--sample", kBeads20.string(), "--steps", "-5"}, 2, {"--steps"}},
    {"BenchNegativeThreads", {"bench", "dem", "--sample", kBeads20.string(), "--threads", "-1"}, 2, {"--threads"}},
    {"BenchNegativeTimeStep", {"bench", "dem", "--sample", kBeads20.string(), "--dt", "-1"}, 2, {"--dt"}},
    {"EnsembleNegativeJobs", {"ensemble", "--samples", "2", "--out", "out", "--jobs", "-2"}, 2, {"--jobs"}},
    {"EnsembleNoSamples", {"ensemble", "--samples", "0", "--out", "out"}, 2, {"--samples"}},
    {"DisplacementsNegativeBin", {"displacements", "a.sample", "b.sample", "--out", "out", "--bin", "-1"}, 2, {"--bin"}},
    {"StatisticsNegativeGridStep", {"statistics", "DIR", "--grid-step", "-0.01"}, 2, {"--grid-step"}},
    // Runs that go bad end early, with the reason.
    {"BenchTimeStepThatBlowsUp", {"bench", "dem", "--sample", kBeads20.string(), "--steps", "200", "--dt", "1"}, 3,
     {"the state blew up at step", "grain", "time step"}},
};

class CliBadInputTable : public CliTest, public ::testing::WithParamInterface<BadInput> {};

TEST_P(CliBadInputTable, EndsWithItsCodeNamingTheCulpritAndWritesNothing) {
  const BadInput& row = GetParam();
  std::filesystem::create_directory(*this / "DIR");
  // A real data file with a one-digit typo in its atom count (it zeroed about 20 GB before finding
  // the file short).
  std::string data = read_text(kBeads20);
  data.replace(data.find("20 atoms"), 8, "400000000 atoms");
  write_text(*this / "big.data", data);
  std::string box = read_text(kBeads20);
  box.replace(box.find("-1.0 4.0 xlo xhi\n"), 17, "-1.0 4.0 xlo xhi\n-2.0 4.0 xlo xhi\n");
  write_text(*this / "box2.data", box);
  std::string none = read_text(kBeads20);
  none = none.substr(0, none.find("Masses"));
  none.replace(none.find("20 atoms"), 8, "0 atoms");
  write_text(*this / "none.data", none);
  const CliResult r = cli(row.args);
  EXPECT_EQ(r.code, row.code) << "stderr: " << r.err << "\nstdout: " << r.out;
  for (const auto& f : row.fragments) EXPECT_NE(r.err.find(f), std::string::npos) << "expected '" << f << "' in: " << r.err;
  EXPECT_FALSE(std::filesystem::exists(*this / "out")) << r.err;
}

INSTANTIATE_TEST_SUITE_P(Rows, CliBadInputTable, ::testing::ValuesIn(kCases),
                         [](const ::testing::TestParamInfo<BadInput>& info) { return std::string(info.param.name); });

// The step budget is exact however long the check interval (it was checked only at check points,
// and a check interval of 1e18 never ended): the stage stops at test.max_steps, incomplete.
TEST_F(CliBadInputTable, StepBudgetIsExactWithACheckIntervalBeyondIt) {
  const CliResult r = run("", {"sample.n=30", "test.kind=compress", "test.check_interval=100000", "test.max_steps=1000"});
  EXPECT_EQ(r.code, 3) << r.err;
  const auto s = summary();
  EXPECT_FALSE(s.at("complete").get<bool>());
  EXPECT_NE(s.at("reason").get<std::string>().find("step budget of 1000"), std::string::npos) << s.dump();
  EXPECT_EQ(s.at("steps").get<long long>(), 1000) << s.dump();
}

}  // namespace
}  // namespace staircase::cli::testing
