// `staircase report` on a hand-made results folder (an ensemble of two samples and a single run) and
// `staircase reproduce --scale smoke` end to end (studies/reproduce.toml), run twice: the second run
// recomputes no sample. The report needs Debian's matplotlib: without it the report tests are skipped.
#include <sys/stat.h>

#include <cstdlib>
#include <map>

#include "cli_harness.hpp"

namespace staircase::cli::testing {
namespace {

namespace fs = std::filesystem;

bool have_matplotlib() { return std::system("/usr/bin/python3 -c 'import matplotlib' >/dev/null 2>&1") == 0; }

long long mtime_ns(const fs::path& path) {
  struct stat s {};
  ::stat(path.c_str(), &s);
  return static_cast<long long>(s.st_mtim.tv_sec) * 1000000000LL + s.st_mtim.tv_nsec;
}

bool is_png(const fs::path& path) { return read_text(path).rfind("\x89PNG\r\n\x1a\n", 0) == 0; }

class CliStudies : public CliTest {
 protected:
  // A sample (or run) folder: a straight q(eps_1) of the given slope and its summary.
  void write_run(const fs::path& folder, double slope, double q1) const {
    fs::create_directories(folder);
    std::string curve = "eps_1,q_over_p,eps_v,stage\n";
    for (int i = 0; i <= 10; ++i) {
      const double e = 1e-4 * i;
      curve += std::to_string(e) + "," + std::to_string(slope * e) + "," + std::to_string(-0.3 * e) + ",loading\n";
    }
    write_text(folder / "curve.csv", curve);
    write_text(folder / "summary.json", "{\"complete\": true, \"q1_over_p\": " + std::to_string(q1) +
                                            ", \"phi\": 0.8, \"n\": 30}");
    write_text(folder / "config.resolved.toml",
               "[sample]\ndim = 2\nn = 30\npressure = 1.0\n[contact]\nlaw = \"linear\"\nkappa = 1.0e4\n"
               "friction = 0.25\n[test]\nkind = \"sem\"\nsliding_rule = \"associated\"\n");
  }
};

TEST_F(CliStudies, ReportOfAHandMadeFolderHasPagesFiguresAndTables) {
  if (!have_matplotlib()) GTEST_SKIP() << "/usr/bin/python3 lacks matplotlib (python3-matplotlib)";
  const fs::path root = dir() / "results";
  write_run(root / "ens" / "samples" / "0000", 1000.0, 0.5);
  write_run(root / "ens" / "samples" / "0001", 1200.0, 0.7);
  write_text(root / "ens" / "ensemble.json", "{\"format\": \"staircase ensemble 1\"}");
  fs::copy_file(root / "ens" / "samples" / "0000" / "config.resolved.toml", root / "ens" / "config.resolved.toml");
  write_run(root / "single", 800.0, 0.4);
  ASSERT_EQ(cli({"statistics", "results/ens"}).code, 0);

  const auto r = cli({"report", "results"});
  ASSERT_EQ(r.code, 0) << r.err << r.out;
  const std::string md = read_text(root / "report.md");
  const std::string page = read_text(root / "report.html");
  // The scalar table: q1 over the two samples, mean 0.6 and sample standard deviation sqrt(0.02).
  EXPECT_NE(md.find("| ens | q1_over_p | 2 | 0.6 | 0.1414 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| single | q1_over_p | 1 | 0.4 | - |"), std::string::npos) << md;
  EXPECT_NE(page.find("<td>0.1414</td>"), std::string::npos);
  // One figure per result (no plan), each a PNG named by the page, captioned with N and the sample count.
  int pngs = 0;
  for (const auto& e : fs::directory_iterator(root / "figures")) {
    ASSERT_EQ(e.path().extension(), ".png") << e.path();  // no temporary left behind
    EXPECT_TRUE(is_png(e.path())) << e.path();
    EXPECT_NE(md.find("figures/" + e.path().filename().string()), std::string::npos);
    EXPECT_NE(page.find("figures/" + e.path().filename().string()), std::string::npos);
    ++pngs;
  }
  EXPECT_EQ(pngs, 2);
  EXPECT_NE(md.find("ens: 2D, N = 30, test sem, kappa = 1e+04, mu = 0.25, associated sliding, 2 samples"),
            std::string::npos) << md;
  // Readable offline: no external style sheet, script or address.
  for (const char* external : {"http://", "https://", "<script", "<link"})
    EXPECT_EQ(page.find(external), std::string::npos) << external;
  for (const auto& e : fs::directory_iterator(root)) EXPECT_EQ(e.path().string().find(".staircase-tmp-"), std::string::npos);
}

TEST_F(CliStudies, ReportOfAFolderWithoutResultsIsBadInput) {
  if (!have_matplotlib()) GTEST_SKIP() << "/usr/bin/python3 lacks matplotlib (python3-matplotlib)";
  fs::create_directories(dir() / "empty");
  const auto r = cli({"report", "empty"});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("no results in empty"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir() / "empty" / "report.md"));
  const auto missing = cli({"report", "nowhere"});
  EXPECT_EQ(missing.code, 2);
  EXPECT_NE(missing.err.find("nowhere is not a folder"), std::string::npos) << missing.err;
}

TEST_F(CliStudies, ReproduceSmokeRunsThePipelineAndResumes) {
  const auto listed = cli({"reproduce", "--scale", "smoke", "--out", "res", "--list"});
  ASSERT_EQ(listed.code, 0) << listed.err;
  EXPECT_NE(listed.out.find("s01-sic/samples/{sample}/prepared.sample"), std::string::npos) << listed.out;
  EXPECT_FALSE(fs::exists(dir() / "res"));

  const auto first = cli({"reproduce", "--scale", "smoke", "--out", "res", "--jobs", "2"});
  const bool report = have_matplotlib();
  ASSERT_EQ(first.code, report ? 0 : 2) << first.err << first.out;
  const auto manifest = nlohmann::json::parse(read_text(dir() / "res" / "reproduce.json"));
  EXPECT_EQ(manifest.at("scale"), "smoke");
  ASSERT_GE(manifest.at("runs").size(), 4u);
  std::map<fs::path, long long> summaries;
  for (const auto& run : manifest.at("runs")) {
    EXPECT_EQ(run.at("exit_code"), 0) << run.dump();
    const auto ensemble = nlohmann::json::parse(read_text(dir() / "res" / run.at("folder").get<std::string>() / "ensemble.json"));
    EXPECT_EQ(ensemble.at("counts").at("complete"), run.at("samples")) << run.dump();
    for (const auto& e : fs::directory_iterator(dir() / "res" / run.at("folder").get<std::string>() / "samples"))
      summaries[e.path() / "summary.json"] = mtime_ns(e.path() / "summary.json");
  }
  // The SEM path of study 1 starts from the very sample the SIC test prepared.
  const std::string sem_config = read_text(dir() / "res" / "s01-sem" / "samples" / "0000" / "config.resolved.toml");
  EXPECT_NE(sem_config.find("s01-sic/samples/0000/prepared.sample"), std::string::npos) << sem_config;
  // The fit of study 3 over its two N.
  const auto scaling = nlohmann::json::parse(read_text(dir() / "res" / "s03-scaling.json"));
  EXPECT_EQ(scaling.at("points").size(), 2u);
  EXPECT_TRUE(scaling.at("q_over_p").at("exponent").is_number());
  if (report) {
    EXPECT_TRUE(fs::exists(dir() / "res" / "report.html"));
    EXPECT_TRUE(is_png(dir() / "res" / "figures" / "03-mean-curves.png"));
    EXPECT_TRUE(is_png(dir() / "res" / "figures" / "01-sem-vs-sic.png"));
  } else {
    EXPECT_NE(first.err.find("python3-matplotlib"), std::string::npos) << first.err;
  }

  // Again: every sample was finished, none is run again.
  const auto second = cli({"reproduce", "--scale", "smoke", "--out", "res", "--jobs", "2"});
  ASSERT_EQ(second.code, first.code) << second.err << second.out;
  for (const auto& [path, ns] : summaries) EXPECT_EQ(mtime_ns(path), ns) << path << " was recomputed";
  EXPECT_EQ(second.out.find("started (seed"), std::string::npos) << second.out;
}

TEST_F(CliStudies, ReproduceRefusesAnUnknownScale) {
  const auto r = cli({"reproduce", "--scale", "huge", "--out", "res"});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("no run at scale \"huge\""), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir() / "res"));
}

}  // namespace
}  // namespace staircase::cli::testing
