// Bad experiment files and --set overrides: exit 2 before any work, a message naming the key (or
// the line) and what was expected, and no result folder.
#include "cli_harness.hpp"
#include "staircase/io/config.hpp"

namespace staircase::cli::testing {
namespace {

using CliConfigErrors = CliTest;

TEST_F(CliConfigErrors, UnknownKeyInFileNamesItWithAHint) {
  write_text(*this / "e.toml", "[sample]\nnn = 30\n\n[test]\nkind = \"measure\"\n");
  EXPECT_BAD_INPUT(run("e.toml", {}), *this / "out", "e.toml", "unknown key 'sample.nn'", "did you mean 'sample.n'?",
                   "staircase keys");
}

TEST_F(CliConfigErrors, UnknownSectionInFile) {
  write_text(*this / "e.toml", "[sampel]\nn = 30\n");
  EXPECT_BAD_INPUT(run("e.toml", {}), *this / "out", "unknown key 'sampel.n'", "did you mean 'sample.n'?");
}

TEST_F(CliConfigErrors, UnknownKeyViaSet) {
  EXPECT_BAD_INPUT(run("", {"test.kind=measure", "contact.fricton=0.3"}), *this / "out", "--set",
                   "unknown key 'contact.fricton'", "did you mean 'contact.friction'?");
}

TEST_F(CliConfigErrors, UnknownKeyFarFromAnyGivesNoHint) {
  const CliResult r = run("", {"zzz.qqqqqqqq=1"});
  EXPECT_BAD_INPUT(r, *this / "out", "unknown key 'zzz.qqqqqqqq'");
  EXPECT_EQ(r.err.find("did you mean"), std::string::npos) << r.err;
}

TEST_F(CliConfigErrors, SetWithoutEqualsSign) {
  EXPECT_BAD_INPUT(run("", {"sample.n"}), *this / "out", "--set 'sample.n'", "expected section.key=value");
}

TEST_F(CliConfigErrors, StringForANumberInFile) {
  write_text(*this / "e.toml", "[sample]\nn = 30\npressure = \"high\"\n");
  EXPECT_BAD_INPUT(run("e.toml", {}), *this / "out", "e.toml:3", "'sample.pressure'", "must be a number");
}

TEST_F(CliConfigErrors, StringForAnIntegerViaSet) {
  EXPECT_BAD_INPUT(run("", {"sample.n=many"}), *this / "out", "--set", "'sample.n'", "'many'", "must be an integer");
}

TEST_F(CliConfigErrors, NumberForAStringAndForABoolean) {
  write_text(*this / "e.toml", "[test]\nkind = 3\n");
  EXPECT_BAD_INPUT(run("e.toml", {}), *this / "out", "'test.kind'", "must be a string");
  // On the command line a text key takes the words as written (test.unload_at=0.2,0.4): checked as text.
  EXPECT_BAD_INPUT(run("", {"test.kind=3"}), *this / "out", "'test.kind' = \"3\"", "must be one of");
  EXPECT_BAD_INPUT(run("", {"output.vtk=1"}), *this / "out", "'output.vtk'", "must be true or false");
}

// A dq so small that the program would overflow an integer count (it ran as an empty program,
// reported complete) or fill the memory: refused before the preparation.
TEST_F(CliConfigErrors, SicProgramLongerThanAnyTestCanTake) {
  EXPECT_BAD_INPUT(run("", {"test.kind=biaxial_sic", "test.dq_over_p=1e-20"}), *this / "out", "'test.dq_over_p'",
                   "load increments", "more than the 1000000");
  EXPECT_BAD_INPUT(run("", {"test.kind=biaxial_sic", "test.dq_over_p=1e-9"}), *this / "out", "'test.dq_over_p'");
  EXPECT_BAD_INPUT(run("", {"test.kind=biaxial_sic", "test.dq_over_p=1.5e-6", "test.unload_at=0.2,0.4,0.6",
                            "test.unload_by=0.1"}),
                   *this / "out", "'test.dq_over_p'", "unloading branches");
}

TEST_F(CliConfigErrors, NegativePressure) {
  EXPECT_BAD_INPUT(run("", {"test.kind=measure", "sample.pressure=-1"}), *this / "out", "'sample.pressure'", "-1",
                   "must be positive");
}

TEST_F(CliConfigErrors, NegativePressureInFileNamesTheLine) {
  write_text(*this / "e.toml", "# comment\n[sample]\nn = 20\npressure = -2.5\n");
  EXPECT_BAD_INPUT(run("e.toml", {}), *this / "out", "e.toml:4", "'sample.pressure'", "must be positive");
}

TEST_F(CliConfigErrors, OneGrain) {
  EXPECT_BAD_INPUT(run("", {"test.kind=measure", "sample.n=1"}), *this / "out", "'sample.n'", "must be at least 2");
}

TEST_F(CliConfigErrors, DiameterRatioAboveOne) {
  EXPECT_BAD_INPUT(run("", {"test.kind=measure", "sample.diameter_ratio=1.5"}), *this / "out",
                   "'sample.diameter_ratio'", "1.5", "must not exceed 1");
}

TEST_F(CliConfigErrors, NanFriction) {
  EXPECT_BAD_INPUT(run("", {"test.kind=measure", "contact.friction=nan"}), *this / "out", "'contact.friction'",
                   "must be finite");
}

TEST_F(CliConfigErrors, InfiniteDiameter) {
  EXPECT_BAD_INPUT(run("", {"test.kind=measure", "sample.diameter=inf"}), *this / "out", "'sample.diameter'",
                   "must be finite");
}

TEST_F(CliConfigErrors, NegativeFriction) {
  EXPECT_BAD_INPUT(run("", {"test.kind=measure", "contact.friction=-0.1"}), *this / "out", "'contact.friction'",
                   "must not be negative");
}

TEST_F(CliConfigErrors, PoissonRatioOutOfRange) {
  EXPECT_BAD_INPUT(run("", {"test.kind=measure", "contact.poisson_ratio=0.5"}), *this / "out",
                   "'contact.poisson_ratio'", "(-1, 0.5)");
}

TEST_F(CliConfigErrors, DimensionFour) {
  EXPECT_BAD_INPUT(run("", {"test.kind=measure", "sample.dim=4"}), *this / "out", "'sample.dim'", "must be 2 or 3");
}

TEST_F(CliConfigErrors, UnknownChoice) {
  EXPECT_BAD_INPUT(run("", {"test.kind=foo"}), *this / "out", "'test.kind'", "\"foo\"",
                   "must be one of: measure, compress, set_pressure, biaxial_sic, triaxial_src, run");
}

TEST_F(CliConfigErrors, UnknownChoiceInFile) {
  write_text(*this / "e.toml", "[contact]\nlaw = \"hooke\"\n");
  EXPECT_BAD_INPUT(run("e.toml", {}), *this / "out", "e.toml:2", "'contact.law'", "linear, hertz_mindlin");
}

TEST_F(CliConfigErrors, MalformedTomlNamesTheLine) {
  write_text(*this / "e.toml", "[sample]\nn = 20\n\n[test\nkind = \"measure\"\n");
  EXPECT_BAD_INPUT(run("e.toml", {}), *this / "out", "e.toml:4:", "malformed TOML");
}

TEST_F(CliConfigErrors, MalformedTomlValueNamesTheLine) {
  write_text(*this / "e.toml", "[sample]\nn = 20\npressure = 1.0.0\n");
  EXPECT_BAD_INPUT(run("e.toml", {}), *this / "out", "e.toml:3:", "malformed TOML");
}

TEST_F(CliConfigErrors, MissingExperimentFile) {
  EXPECT_BAD_INPUT(run("no_such_experiment.toml", {}), *this / "out", "no_such_experiment.toml",
                   "cannot open the experiment file");
}

TEST_F(CliConfigErrors, SectionThatIsNotATable) {
  write_text(*this / "e.toml", "sample = 30\n");
  EXPECT_BAD_INPUT(run("e.toml", {}), *this / "out", "'sample' must be a [section]");
}

TEST_F(CliConfigErrors, MissingSampleFile) {
  EXPECT_BAD_INPUT(run("", {"test.kind=measure", "sample.from=nowhere.data"}), *this / "out", "nowhere.data");
}

TEST_F(CliConfigErrors, TooFewGrainsForACell) {
  // Valid keys, but the random gas cannot be built: rejected before anything is written.
  EXPECT_BAD_INPUT(run("", {"test.kind=measure", "sample.n=3"}), *this / "out", "sample.n = 3", "too few grains");
}

TEST_F(CliConfigErrors, OutIsAFile) {
  write_text(*this / "taken", "not a folder\n");
  const CliResult r = run("", {"test.kind=measure", "sample.n=20"}, "taken");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("--out taken"), std::string::npos) << r.err;
  EXPECT_EQ(read_text(*this / "taken"), "not a folder\n");
}

TEST_F(CliConfigErrors, UnknownOptionAndMissingSubcommand) {
  EXPECT_EQ(cli({"run", "--bogus"}).code, 2);
  EXPECT_EQ(cli({}).code, 2);
  EXPECT_EQ(cli({"bench", "dem"}).code, 2);  // --sample is required
  EXPECT_FALSE(std::filesystem::exists(*this / "results"));
}

TEST_F(CliConfigErrors, BadInputLeavesAnEarlierRunUntouched) {
  ASSERT_EQ(run("", {"test.kind=measure", "sample.n=20"}).code, 0);
  const std::string before = read_text(*this / "out" / "summary.json");
  const CliResult r = run("", {"test.kind=measure", "sample.n=20", "sample.pressure=-1"});
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_EQ(read_text(*this / "out" / "summary.json"), before);
}

// The CLI keeps references to text values (test.kind, sample.from) across later look-ups; a default
// must stay valid (it once lived in a holder that the next look-up overwrote: a crash of every run
// whose experiment left test.kind or sample.from at its default).
TEST(CliConfigApi, TextOfADefaultStaysValidAcrossLookups) {
  const io::Config c = io::Config::parse("[sample]\nn = 20\n", "<test>");
  const std::string& kind = c.text("test.kind");
  const std::string& from = c.text("sample.from");
  EXPECT_GT(c.real("sample.pressure"), 0.0);
  EXPECT_EQ(c.integer("sample.n"), 20);
  EXPECT_TRUE(c.boolean("output.vtk"));
  EXPECT_EQ(kind, "compress");
  EXPECT_EQ(from, "");
}

}  // namespace
}  // namespace staircase::cli::testing
