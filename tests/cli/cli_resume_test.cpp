// `staircase run --resume DIR` refuses, with exit 2 and a message, what it cannot continue: a folder
// that does not exist, a folder without a checkpoint (never written, or a finished run), another
// configuration than the checkpoint's, a test kind without checkpoints, another --out. The
// checkpoint file keeps its fields exactly.
#include <cmath>

#include "cli_harness.hpp"
#include "staircase/experiment/checkpoint.hpp"

namespace staircase::cli::testing {
namespace {

#define EXPECT_REFUSED(result, ...)                                                              \
  do {                                                                                           \
    const ::staircase::cli::testing::CliResult& r_ = (result);                                   \
    EXPECT_EQ(r_.code, 2) << "stderr: " << r_.err << "\nstdout: " << r_.out;                     \
    for (const std::string& f_ : std::initializer_list<std::string>{__VA_ARGS__})                \
      EXPECT_NE(r_.err.find(f_), std::string::npos) << "expected '" << f_ << "' in: " << r_.err; \
  } while (false)

const char* kSic =
    "[test]\nkind = \"biaxial_sic\"\ndq_over_p = 0.05\nmax_q_over_p = 0.1\n[output]\nvtk = false\n"
    "checkpoint_interval = 100\n";

class CliResume : public CliTest {
 protected:
  // `staircase run sic.toml --resume FOLDER [--out OUT] --set ...`
  CliResult resume(const std::vector<std::string>& sets, const std::string& folder = "out",
                   const std::string& out = "") const {
    std::vector<std::string> args = {"run", "sic.toml", "--resume", folder};
    if (!out.empty()) args.insert(args.end(), {"--out", out});
    for (const auto& s : sets) args.insert(args.end(), {"--set", s});
    return cli(args);
  }
};

// A finished SIC run in "out", then a checkpoint written by hand beside it (a finished run removes
// its own) with that run's configuration.
class CliResumeFolder : public CliResume {
 protected:
  void SetUp() override {
    write_text(*this / "sic.toml", kSic);
    ASSERT_EQ(run("", {"sample.n=60", "contact.kappa=1e4", "output.vtk=false"}, "prep").code, 0);
    ASSERT_EQ(run("sic.toml", {"sample.from=prep/final.sample"}).code, 0);
    ASSERT_FALSE(std::filesystem::exists(*this / "out" / "checkpoint.json"));
  }
  void write_checkpoint() const {
    experiment::Checkpoint c;
    c.test = "biaxial_sic";
    c.config = read_text(*this / "out" / "config.resolved.toml");
    c.runner = {{"increment", 1}};
    c.sample = read_text(*this / "out" / "final.sample");
    c.curve = read_text(*this / "out" / "curve.csv");
    experiment::write_checkpoint(*this / "out", c);
  }
};

TEST_F(CliResume, MissingFolderIsRefused) {
  write_text(*this / "sic.toml", kSic);
  EXPECT_REFUSED(resume({}, "nowhere"), "--resume nowhere", "no such folder");
  EXPECT_FALSE(std::filesystem::exists(*this / "nowhere"));
}

TEST_F(CliResumeFolder, FinishedRunIsRefused) {
  EXPECT_REFUSED(resume({"sample.from=prep/final.sample"}), "no checkpoint", "finished run");
  EXPECT_TRUE(std::filesystem::exists(*this / "out" / "summary.json"));  // left as it was
}

TEST_F(CliResumeFolder, FolderWithoutCheckpointIsRefused) {
  std::filesystem::remove(*this / "out" / "summary.json");
  EXPECT_REFUSED(resume({"sample.from=prep/final.sample"}), "no checkpoint", "checkpoint_interval");
}

TEST_F(CliResumeFolder, OtherConfigurationIsRefused) {
  write_checkpoint();
  const std::string before = read_text(*this / "out" / "curve.csv");
  EXPECT_REFUSED(resume({"sample.from=prep/final.sample", "test.dq_over_p=0.02", "contact.friction=0.5"}),
                 "configuration differs", "test.dq_over_p = 0.02 (checkpoint: 0.05)", "contact.friction = 0.5");
  EXPECT_REFUSED(resume({"sample.from=prep/final.sample", "output.checkpoint_interval=200"}),
                 "output.checkpoint_interval = 200 (checkpoint: 100)");
  // Nothing was touched.
  EXPECT_TRUE(std::filesystem::exists(*this / "out" / "checkpoint.json"));
  EXPECT_TRUE(std::filesystem::exists(*this / "out" / "summary.json"));
  EXPECT_EQ(read_text(*this / "out" / "curve.csv"), before);
}

TEST_F(CliResumeFolder, OtherTestKindOrOutputFolderIsRefused) {
  write_checkpoint();
  EXPECT_REFUSED(resume({"sample.from=prep/final.sample", "test.kind=measure"}), "test.kind = \"measure\"",
                 "only biaxial_sic and triaxial_src");
  std::filesystem::create_directories(*this / "elsewhere");
  EXPECT_REFUSED(resume({"sample.from=prep/final.sample"}, "out", "elsewhere"), "its own folder");
}

TEST_F(CliResumeFolder, CorruptCheckpointIsRefused) {
  write_text(*this / "out" / "checkpoint.json", "{\"format\": \"staircase checkpoint 1\", \"test\": ");
  EXPECT_REFUSED(resume({"sample.from=prep/final.sample"}), "not a readable checkpoint");
}

TEST(Checkpoint, RoundTripIsExact) {
  io::testing::TempFolder folder;
  experiment::Checkpoint c;
  c.test = "triaxial_src";
  c.config = "[test]\nkind = \"triaxial_src\"  # [-] doc\n";
  c.steps = 123456789012LL;
  c.wall_seconds = 12.5;
  c.runner = {{"last_recorded", experiment::exact_double(std::nextafter(0.1, 1.0))}, {"next_unload", 2}};
  c.frozen = true;
  c.frozen_pairs = {1, (std::uint64_t{7} << 32) | 9, ~std::uint64_t{0}};
  c.frozen_walls = {3};
  c.vtk_times = {0.0, 1.0 / 3.0, 5e-300};
  c.next_vtk = 3000;
  c.last_vtk_step = 2999;
  c.preparation = {{"state", "A"}};
  c.curve = "time,steps\n0,0\n";
  c.sample = "sample\ttext\n\"quoted\"\n";
  experiment::write_checkpoint(folder.path(), c);
  const auto r = experiment::read_checkpoint(folder.path());
  EXPECT_EQ(r.test, c.test);
  EXPECT_EQ(r.config, c.config);
  EXPECT_EQ(r.steps, c.steps);
  EXPECT_EQ(r.wall_seconds, c.wall_seconds);
  EXPECT_EQ(experiment::parse_exact_double(r.runner["last_recorded"], "x"), std::nextafter(0.1, 1.0));
  EXPECT_EQ(r.runner["next_unload"], 2);
  EXPECT_TRUE(r.frozen);
  EXPECT_EQ(r.frozen_pairs, c.frozen_pairs);
  EXPECT_EQ(r.frozen_walls, c.frozen_walls);
  EXPECT_EQ(r.vtk_times, c.vtk_times);
  EXPECT_EQ(r.next_vtk, c.next_vtk);
  EXPECT_EQ(r.last_vtk_step, c.last_vtk_step);
  EXPECT_EQ(r.preparation, c.preparation);
  EXPECT_EQ(r.curve, c.curve);
  EXPECT_EQ(r.sample, c.sample);
}

}  // namespace
}  // namespace staircase::cli::testing
