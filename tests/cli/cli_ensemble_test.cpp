// `staircase ensemble` end to end on tiny biaxial SIC samples (60 disks, prepared first): seeds by
// the documented rule, a second run recomputes nothing, a failing sample is reported with its log,
// another configuration in the same folder is refused, mpirun -np 2 gives the table of one process,
// and a SIGKILL of the whole ensemble loses no finished sample and leaves no corrupt file.
#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <tuple>
#include <cstdlib>
#include <map>
#include <set>
#include <thread>

#include "cli_harness.hpp"
#include "staircase/study/curve_statistics.hpp"
#include "staircase/study/sample_seed.hpp"

namespace staircase::cli::testing {
namespace {

namespace fs = std::filesystem;

const char* kSic =
    "[sample]\nn = 60\n[contact]\nkappa = 1.0e4\n[test]\nkind = \"biaxial_sic\"\ndq_over_p = 0.02\n"
    "max_q_over_p = 0.5\n[output]\nvtk = false\n[integration]\nthreads = 1\n";

class CliEnsemble : public CliTest {
 protected:
  void SetUp() override { write_text(*this / "sic.toml", kSic); }
  CliResult ensemble(int samples, std::vector<std::string> extra = {}, const std::string& out = "ens") const {
    std::vector<std::string> args = {"ensemble", "sic.toml", "--samples", std::to_string(samples), "--out", out};
    args.insert(args.end(), extra.begin(), extra.end());
    return cli(args);
  }
  nlohmann::json json(const fs::path& relative) const { return nlohmann::json::parse(read_text(dir() / relative)); }
  static long long mtime_ns(const fs::path& path) {
    struct stat s {};
    ::stat(path.c_str(), &s);
    return static_cast<long long>(s.st_mtim.tv_sec) * 1000000000LL + s.st_mtim.tv_nsec;
  }
  // The scalar table without the rows that measure the machine (wall times, threads).
  std::string physical_scalars(const std::string& out) const {
    std::istringstream in(read_text(dir() / out / "statistics" / "scalars.csv"));
    std::string line, kept;
    while (std::getline(in, line))
      if (line.find("seconds") == std::string::npos && line.rfind("threads,", 0) != 0) kept += line + "\n";
    return kept;
  }
};

TEST_F(CliEnsemble, SamplesGetTheirSeedsAndStatisticsAreWritten) {
  const auto r = ensemble(3, {"--jobs", "2"});
  ASSERT_EQ(r.code, 0) << r.err << r.out;
  const auto manifest = json("ens/ensemble.json");
  EXPECT_EQ(manifest.at("format"), "staircase ensemble 1");
  EXPECT_EQ(manifest.at("counts").at("complete"), 3);
  for (int k = 0; k < 3; ++k) {
    const std::string folder = "ens/samples/000" + std::to_string(k);
    const auto status = json(folder + "/status.json");
    EXPECT_EQ(status.at("seed").get<std::uint64_t>(), study::sample_seed(1, static_cast<std::uint64_t>(k)));
    EXPECT_EQ(status.at("exit_code"), 0);
    EXPECT_NE(read_text(dir() / folder / "config.resolved.toml")
                  .find("seed = " + std::to_string(study::sample_seed(1, static_cast<std::uint64_t>(k)))),
              std::string::npos);
    EXPECT_TRUE(json(folder + "/summary.json").at("complete").get<bool>());
    EXPECT_FALSE(fs::exists(dir() / folder / "progress.txt"));
  }
  // The scalar table: phi over the three samples, recomputed from their summaries.
  const auto scalars = json("ens/statistics/scalars.json");
  EXPECT_EQ(scalars.at("samples"), 3);
  double sum = 0.0;
  for (int k = 0; k < 3; ++k) sum += json("ens/samples/000" + std::to_string(k) + "/summary.json").at("phi").get<double>();
  EXPECT_NEAR(scalars.at("keys").at("phi").at("mean").get<double>(), sum / 3.0, 1e-12);
  EXPECT_EQ(scalars.at("keys").at("phi").at("count"), 3);
  EXPECT_NE(read_text(dir() / "ens" / "statistics" / "samples.csv").find("\n0001," + std::to_string(study::sample_seed(1, 1)) + ","),
            std::string::npos);
  // Curves on the grid start with all three samples at eps_1 = 0.
  const auto curves = study::read_curve_csv(dir() / "ens" / "statistics" / "curve_statistics.csv");
  EXPECT_EQ(curves.values[static_cast<std::size_t>(curves.column("count"))].front(), 3.0);
  const auto fluctuations = json("ens/statistics/fluctuations.json");
  EXPECT_EQ(fluctuations.at("n"), 60.0);
  EXPECT_GT(fluctuations.at("std_q_over_p").get<double>(), 0.0);
}

TEST_F(CliEnsemble, SecondRunRecomputesNothingAndMoreSamplesAddOnlyTheNewOnes) {
  ASSERT_EQ(ensemble(2, {"--jobs", "2"}).code, 0);
  const auto summary0 = dir() / "ens" / "samples" / "0000" / "summary.json";
  const auto before = mtime_ns(summary0);
  const auto text = read_text(summary0);
  const auto again = ensemble(2);
  ASSERT_EQ(again.code, 0) << again.err;
  EXPECT_NE(again.err.find("2 finished before, 0 to run"), std::string::npos) << again.err;
  EXPECT_EQ(mtime_ns(summary0), before);
  const auto more = ensemble(3);
  ASSERT_EQ(more.code, 0) << more.err;
  EXPECT_NE(more.err.find("2 finished before, 1 to run"), std::string::npos) << more.err;
  EXPECT_EQ(mtime_ns(summary0), before);
  EXPECT_EQ(read_text(summary0), text);
  EXPECT_EQ(json("ens/statistics/scalars.json").at("samples"), 3);
}

// Without integration.threads, a sample's threads are the cores over the samples that run at once:
// --jobs slots that no sample fills give their cores to those that run.
TEST_F(CliEnsemble, SlotsLeftEmptyGiveTheirCoresToTheSamplesThatRun) {
  if (std::getenv("OMP_NUM_THREADS") != nullptr) GTEST_SKIP() << "OMP_NUM_THREADS fixes every sample's threads";
  const int cores = static_cast<int>(std::thread::hardware_concurrency());
  if (cores < 2) GTEST_SKIP() << "one core";
  std::string free_threads = kSic;
  free_threads.erase(free_threads.find("[integration]"));
  write_text(*this / "free.toml", free_threads);
  auto threads_of = [&](const std::string& out, int k) {
    return json(out + "/samples/000" + std::to_string(k) + "/summary.json").at("threads").get<int>();
  };
  const auto one = cli({"ensemble", "free.toml", "--samples", "1", "--jobs", "2", "--out", "one"});
  ASSERT_EQ(one.code, 0) << one.err;
  EXPECT_EQ(threads_of("one", 0), cores);
  const auto two = cli({"ensemble", "free.toml", "--samples", "2", "--jobs", "2", "--out", "two"});
  ASSERT_EQ(two.code, 0) << two.err;
  for (int k = 0; k < 2; ++k) EXPECT_EQ(threads_of("two", k), cores / 2);
}

TEST_F(CliEnsemble, FailedSamplesAreReportedWithTheirLogs) {
  // 2D biaxial_sic needs walls: every run stops with exit code 2.
  const auto r = ensemble(2, {"--set", "sample.boundary=periodic"});
  EXPECT_EQ(r.code, 4) << r.err;
  EXPECT_NE(r.err.find("sample 0000 FAILED"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("2 failed (0000 0001)"), std::string::npos) << r.err;
  const auto status = json("ens/samples/0001/status.json");
  EXPECT_EQ(status.at("exit_code"), 2);
  EXPECT_NE(read_text(dir() / "ens" / "samples" / "0001" / "log.txt").find("needs walls"), std::string::npos);
  EXPECT_EQ(json("ens/ensemble.json").at("counts").at("failed"), 2);
  EXPECT_FALSE(fs::exists(dir() / "ens" / "samples" / "0001" / "summary.json"));
}

TEST_F(CliEnsemble, AnotherConfigurationInTheSameFolderIsRefused) {
  ASSERT_EQ(ensemble(1).code, 0);
  const auto r = ensemble(1, {"--set", "contact.friction=0.5"});
  EXPECT_BAD_INPUT(r, dir() / "nowhere", "--out ens", "another configuration", "contact.friction = 0.5 (ensemble: 0.25)");
  const auto from = ensemble(1, {"--set", "sample.from=x.sample"}, "other");
  EXPECT_BAD_INPUT(from, dir() / "other", "sample.from", "from seeds");
}

TEST_F(CliEnsemble, TestsTheSamplesOfAnotherEnsembleOneByOne) {
  ASSERT_EQ(cli({"ensemble", "--samples", "2", "--out", "prep", "--set", "sample.n=60", "--set", "contact.kappa=1e4",
                 "--set", "output.vtk=false"})
                .code,
            0);
  const auto r = ensemble(2, {"--set", "sample.from=prep/samples/{sample}/final.sample"});
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* k : {"0000", "0001"}) {
    // No preparation: the test started from that sample's packing, at its solid fraction.
    const auto summary = json(std::string("ens/samples/") + k + "/summary.json");
    EXPECT_FALSE(summary.contains("preparation"));
    const auto status = json(std::string("ens/samples/") + k + "/status.json");
    EXPECT_NE(status.at("command").dump().find(std::string("sample.from=prep/samples/") + k + "/final.sample"),
              std::string::npos);
  }
  EXPECT_NE(json("ens/samples/0000/summary.json").at("phi"), json("ens/samples/0001/summary.json").at("phi"));
}

TEST_F(CliEnsemble, TwoMpiRanksGiveTheTableOfOneProcess) {
  // (Leak checks off for the ranks: OpenMPI keeps memory it never frees.)
  if (std::system("command -v mpirun >/dev/null 2>&1") != 0) GTEST_SKIP() << "mpirun not installed";
  ASSERT_EQ(ensemble(2, {"--jobs", "1"}, "one").code, 0);
  std::string command = "cd " + shell_quote(dir().string()) + " && ASAN_OPTIONS=\"${ASAN_OPTIONS:-}:detect_leaks=0\" timeout 120 mpirun -np 2 --allow-run-as-root --oversubscribe " +
                        shell_quote(STAIRCASE_CLI_PATH) + " ensemble sic.toml --samples 2 --out two >mpi.out 2>&1";
  const int status = std::system(command.c_str());
  const std::string log = read_text(dir() / "mpi.out");
  if (log.find("built without MPI") != std::string::npos) GTEST_SKIP() << "staircase built without MPI";
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << log;
  EXPECT_NE(log.find("on each of 2 MPI ranks"), std::string::npos) << log;
  const auto manifest = json("two/ensemble.json");
  std::set<int> ranks;
  for (const auto& s : manifest.at("samples")) ranks.insert(s.at("rank").get<int>());
  EXPECT_EQ(ranks, (std::set<int>{0, 1})) << "both ranks ran samples";
  EXPECT_EQ(manifest.at("counts").at("complete"), 2);
  EXPECT_EQ(physical_scalars("two"), physical_scalars("one"));
  EXPECT_EQ(read_text(dir() / "two" / "statistics" / "curve_statistics.csv"),
            read_text(dir() / "one" / "statistics" / "curve_statistics.csv"));
}

TEST_F(CliEnsemble, KilledEnsembleLosesNoFinishedSampleAndResumes) {
  // Its own process group, so that one kill takes the ensemble and its children at once.
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    setpgid(0, 0);
    if (chdir(dir().c_str()) != 0) _exit(126);
    const int null = ::open("/dev/null", O_WRONLY);
    dup2(null, STDOUT_FILENO);
    dup2(null, STDERR_FILENO);
    execl(STAIRCASE_CLI_PATH, STAIRCASE_CLI_PATH, "ensemble", "sic.toml", "--samples", "6", "--out", "ens", "--jobs", "2",
          "--set", "test.dq_over_p=0.01", static_cast<char*>(nullptr));
    _exit(127);
  }
  setpgid(pid, pid);
  const auto samples = dir() / "ens" / "samples";
  auto finished = [&] {
    int n = 0;
    for (int k = 0; k < 6; ++k) n += fs::exists(samples / ("000" + std::to_string(k)) / "summary.json");
    return n;
  };
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (finished() < 1 && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  ASSERT_GE(finished(), 1);
  kill(-pid, SIGKILL);
  int status = 0;
  waitpid(pid, &status, 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));  // the children die by PDEATHSIG too
  const int kept = finished();
  ASSERT_LT(kept, 6) << "the ensemble ended before the kill; nothing tested";
  std::map<fs::path, std::string> summaries;
  for (const auto& entry : fs::recursive_directory_iterator(dir() / "ens")) {
    const auto& p = entry.path();
    const std::string name = p.filename().string();
    if (name.find(".tmp") != std::string::npos || !entry.is_regular_file()) continue;  // never read
    if (p.extension() == ".json") {
      EXPECT_NO_THROW(nlohmann::json::parse(read_text(p))) << p;
    }
    if (name == "curve.csv") {
      EXPECT_NO_THROW(study::read_curve_csv(p)) << p;
    }
    if (name == "summary.json") summaries[p] = read_text(p);
  }
  EXPECT_EQ(static_cast<int>(summaries.size()), kept);
  const auto rerun = ensemble(6, {"--jobs", "2", "--set", "test.dq_over_p=0.01"});
  ASSERT_EQ(rerun.code, 0) << rerun.err;
  EXPECT_NE(rerun.err.find(std::to_string(kept) + " finished before"), std::string::npos) << rerun.err;
  EXPECT_EQ(finished(), 6);
  for (const auto& [path, text] : summaries) EXPECT_EQ(read_text(path), text) << path;
  for (const auto& entry : fs::recursive_directory_iterator(dir() / "ens"))
    EXPECT_EQ(entry.path().filename().string().find(".tmp"), std::string::npos) << entry.path();
}

TEST_F(CliEnsemble, StatisticsAgainOnAQGridFromTheFolder) {
  // A hand-made ensemble folder: two complete samples and one incomplete, no runs.
  auto sample = [&](const std::string& k, const std::string& curve, bool complete, double phi) {
    fs::create_directories(dir() / "ens" / "samples" / k);
    write_text(dir() / "ens" / "samples" / k / "curve.csv", curve);
    write_text(dir() / "ens" / "samples" / k / "summary.json",
               nlohmann::json({{"complete", complete}, {"phi", phi}, {"n", 10}}).dump());
  };
  sample("0000", "eps_1,eps_v,q_over_p,stage\n0,0,0,loading\n0.01,0.001,0.2,loading\n", true, 0.80);
  sample("0001", "eps_1,eps_v,q_over_p,stage\n0,0,0,loading\n0.02,0.004,0.2,loading\n", true, 0.82);
  sample("0002", "eps_1,eps_v,q_over_p,stage\n0,0,0,loading\n0.02,0.004,0.9,loading\n", false, 0.5);
  const auto r = cli({"statistics", "ens", "--grid", "q_over_p", "--grid-from", "0", "--grid-step", "0.1"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("over 2 samples (1 incomplete left out"), std::string::npos) << r.out;
  const auto c = study::read_curve_csv(dir() / "ens" / "statistics" / "curve_statistics.csv");
  ASSERT_EQ(c.columns.front(), "q_over_p");
  ASSERT_EQ(c.rows(), 3u);  // 0, 0.1, 0.2
  // At q/P = 0.1: eps_1 = 0.005 and 0.01, mean 0.0075, std 0.005 / sqrt 2.
  EXPECT_NEAR(c.values[static_cast<std::size_t>(c.column("eps_1_mean"))][1], 0.0075, 1e-12);
  EXPECT_NEAR(c.values[static_cast<std::size_t>(c.column("eps_1_std"))][1], 0.005 / std::sqrt(2.0), 1e-11);
  const auto scalars = json("ens/statistics/scalars.json");
  EXPECT_NEAR(scalars.at("keys").at("phi").at("mean").get<double>(), 0.81, 1e-12);
  EXPECT_EQ(read_text(dir() / "ens" / "statistics" / "samples.csv"), "sample,seed,complete,n,phi\n0000,,1,10,0.8\n0001,,1,10,0.82\n");
}

// A SIC test that ends at its peak is incomplete, but its curve is a chain of equilibrium states:
// the curve statistics count it up to there (the weaker samples peak first; left out whole, they
// would bias the mean at every strain), the scalars leave it out. An incomplete sample of another
// test kind stays out of both.
TEST_F(CliEnsemble, SicSamplesEndedAtTheirPeakCountInTheCurvesUpToIt) {
  auto sample = [&](const std::string& k, const std::string& kind, const std::string& curve, bool complete) {
    fs::create_directories(dir() / "ens" / "samples" / k);
    write_text(dir() / "ens" / "samples" / k / "config.resolved.toml", "[test]\nkind = \"" + kind + "\"\n");
    write_text(dir() / "ens" / "samples" / k / "curve.csv", curve);
    write_text(dir() / "ens" / "samples" / k / "summary.json",
               nlohmann::json({{"complete", complete}, {"phi", complete ? 0.8 : 0.5}, {"n", 10}}).dump());
  };
  sample("0000", "biaxial_sic", "eps_1,eps_v,q_over_p\n0,0,0\n0.02,0.004,0.4\n", true);
  sample("0001", "biaxial_sic", "eps_1,eps_v,q_over_p\n0,0,0\n0.01,0.001,0.3\n", false);  // its peak
  sample("0002", "triaxial_src", "eps_1,eps_v,q_over_p\n0,0,0\n0.02,0.009,0.1\n", false);
  sample("0003", "biaxial_sic", "eps_1,eps_v,q_over_p\n", false);  // its preparation ran out of time steps
  const auto r = cli({"statistics", "ens", "--grid", "eps_1", "--grid-from", "0", "--grid-step", "0.005", "--grid-to", "0.02"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("over 1 samples (3 incomplete left out, 2 curves, 1 of them of SIC tests ended at their peak)"),
            std::string::npos)
      << r.out;
  const auto c = study::read_curve_csv(dir() / "ens" / "statistics" / "curve_statistics.csv");
  ASSERT_EQ(c.rows(), 5u);  // eps_1 = 0, 0.005 ... 0.02
  const auto& count = c.values[static_cast<std::size_t>(c.column("count"))];
  const auto& eps_v = c.values[static_cast<std::size_t>(c.column("eps_v_mean"))];
  EXPECT_EQ(count[1], 2.0);
  EXPECT_EQ(count[2], 2.0);  // the peaked sample's last state, eps_1 = 0.01
  EXPECT_EQ(count[3], 1.0);
  // At eps_1 = 0.005: eps_v 0.001 and 0.0005 (both linear in eps_1 between their rows).
  EXPECT_NEAR(eps_v[1], 0.00075, 1e-12);
  EXPECT_NEAR(eps_v[3], 0.003, 1e-12);
  EXPECT_NEAR(json("ens/statistics/scalars.json").at("keys").at("phi").at("mean").get<double>(), 0.8, 1e-12);
}

TEST_F(CliEnsemble, ScalingFitsTheExponentOfTheFluctuations) {
  // std(q/P) = 0.2 N^-1/2 exactly, std(eps_v) = 0.01 N^-1 with one point off by 10 %.
  const std::vector<std::tuple<double, double, double>> points = {{100, 0.02, 1e-4}, {400, 0.01, 2.5e-5 * 1.1}, {1600, 0.005, 6.25e-6}};
  std::vector<std::string> args = {"scaling"};
  for (std::size_t i = 0; i < points.size(); ++i) {
    const std::string name = "e" + std::to_string(i);
    fs::create_directories(dir() / name / "statistics");
    const auto& [n, q, v] = points[i];
    write_text(dir() / name / "statistics" / "fluctuations.json",
               nlohmann::json({{"n", n}, {"std_q_over_p", q}, {"std_eps_v", v}, {"samples", 5}}).dump());
    args.push_back(name);
  }
  args.insert(args.end(), {"--out", "scaling.json"});
  const auto r = cli(args);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto fit = json("scaling.json");
  EXPECT_NEAR(fit.at("q_over_p").at("exponent").get<double>(), -0.5, 1e-12);
  EXPECT_NEAR(fit.at("q_over_p").at("exponent_error").get<double>(), 0.0, 1e-12);
  EXPECT_NEAR(fit.at("q_over_p").at("prefactor").get<double>(), 0.2, 1e-12);
  // Three points at log4 spacing with the middle one off by d = ln 1.1: the slope stays -1,
  // se = d / (ln 4 sqrt 3) (statistics_test, PowerLawFit.ThreePointsByHand).
  EXPECT_NEAR(fit.at("eps_v").at("exponent").get<double>(), -1.0, 1e-12);
  EXPECT_NEAR(fit.at("eps_v").at("exponent_error").get<double>(), std::log(1.1) / (std::log(4.0) * std::sqrt(3.0)), 1e-12);
  EXPECT_EQ(cli({"scaling", "nowhere", "--out", "x.json"}).code, 2);
}

}  // namespace
}  // namespace staircase::cli::testing
