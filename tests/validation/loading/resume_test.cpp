// A loading test killed mid-way (SIGKILL) and resumed with `staircase run --resume` gives
// the same curve.csv, byte for byte, as the same run without interruption (one thread). The runs
// are child processes of the staircase binary; the kill comes once a checkpoint has appeared.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <signal.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <functional>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "../../cli/cli_harness.hpp"

namespace staircase::cli::testing {
namespace {

class Resume : public CliTest {
 protected:
  // `staircase args...` started in the test's folder; killed with SIGKILL once DIR/checkpoint.json
  // exists and `ready` accepts it. Returns false if the run ended first.
  bool run_and_kill(const std::vector<std::string>& args, const std::string& out,
                    const std::function<bool(const nlohmann::json&)>& ready) const {
    const pid_t pid = ::fork();
    if (pid == 0) {
      if (::chdir(dir().c_str()) != 0) ::_exit(127);
      std::vector<std::string> all = {STAIRCASE_CLI_PATH};
      all.insert(all.end(), args.begin(), args.end());
      std::vector<char*> argv;
      for (auto& a : all) argv.push_back(a.data());
      argv.push_back(nullptr);
      const int null = ::open("/dev/null", O_WRONLY);
      ::dup2(null, 1);
      ::dup2(null, 2);
      ::execv(argv[0], argv.data());
      ::_exit(127);
    }
    const auto checkpoint = dir() / out / "checkpoint.json";
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    bool killed = false;
    while (std::chrono::steady_clock::now() < deadline) {
      int status = 0;
      if (::waitpid(pid, &status, WNOHANG) == pid) return false;  // ended before a checkpoint we wanted
      if (std::filesystem::exists(checkpoint)) {
        // Written by rename: the file is whole whenever it exists.
        const auto j = nlohmann::json::parse(read_text(checkpoint), nullptr, false);
        if (!j.is_discarded() && ready(j)) {
          ::kill(pid, SIGKILL);
          killed = true;
          break;
        }
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    if (!killed) ::kill(pid, SIGKILL);
    int status = 0;
    ::waitpid(pid, &status, 0);
    return killed && WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL;
  }

  void prepare_sample() const {
    ASSERT_EQ(run("", {"sample.n=300", "contact.kappa=1e4", "output.vtk=false"}, "prep").code, 0);
  }

  // Runs the experiment without interruption into "full", then killed and resumed into "killed", and
  // compares the curves.
  void check_resume(const std::string& experiment, const std::vector<std::string>& sets,
                    const std::function<bool(const nlohmann::json&)>& ready) const {
    ASSERT_EQ(run(experiment, sets, "full").code, 0) << read_text(dir() / "full" / "summary.json");
    EXPECT_FALSE(std::filesystem::exists(dir() / "full" / "checkpoint.json")) << "a finished run keeps no checkpoint";
    std::vector<std::string> args = {"run", experiment, "--out", "killed"};
    for (const auto& s : sets) args.insert(args.end(), {"--set", s});
    ASSERT_TRUE(run_and_kill(args, "killed", ready)) << "the run ended before it could be killed: make it longer";
    ASSERT_FALSE(std::filesystem::exists(dir() / "killed" / "summary.json"));
    const auto checkpoint = nlohmann::json::parse(read_text(dir() / "killed" / "checkpoint.json"));
    args.insert(args.end(), {"--resume", "killed"});
    const auto resumed = cli(args);
    ASSERT_EQ(resumed.code, 0) << resumed.err;
    EXPECT_EQ(summary("killed")["resumed_from_step"], checkpoint["steps"]);
    EXPECT_EQ(summary("killed")["steps"], summary("full")["steps"]);
    const std::string full = read_text(dir() / "full" / "curve.csv");
    EXPECT_GT(std::count(full.begin(), full.end(), '\n'), 20);
    EXPECT_TRUE(read_text(dir() / "killed" / "curve.csv") == full) << "the resumed curve differs from the full one";
    EXPECT_TRUE(read_text(dir() / "killed" / "final.sample") == read_text(dir() / "full" / "final.sample"));
    EXPECT_FALSE(std::filesystem::exists(dir() / "killed" / "checkpoint.json"));
  }
};

TEST_F(Resume, KilledSicTestResumesBitForBit) {
  prepare_sample();
  write_text(*this / "sic.toml",
             "[test]\nkind = \"biaxial_sic\"\ndq_over_p = 0.002\nmax_q_over_p = 0.3\nmax_steps = 200000\n"
             "[integration]\nthreads = 1\n[output]\nvtk = false\nprogress = \"off\"\ncheckpoint_interval = 5000\n");
  check_resume("sic.toml", {"sample.from=prep/final.sample"}, [](const nlohmann::json&) { return true; });
}

// SRC with an unloading branch, no contact creation and VTK snapshots, killed after the reversal
// (checkpoints every 500 steps, about three on the unloading branch): the checkpoint carries the
// reversal state and the frozen contact set; the VTK series continues.
TEST_F(Resume, KilledSrcTestResumesBitForBitAfterAReversal) {
  prepare_sample();
  write_text(*this / "src.toml",
             "[test]\nkind = \"triaxial_src\"\ninertial_number = 1e-3\nmax_axial_strain = 0.01\n"
             "record_interval = 2e-4\nunload_at = \"0.004\"\nunload_by = 0.001\nncc = true\n"
             "[integration]\nthreads = 1\n[output]\nvtk = true\nvtk_interval = 3000\nprogress = \"off\"\n"
             "checkpoint_interval = 500\n");
  check_resume("src.toml", {"sample.from=prep/final.sample"},
               [](const nlohmann::json& j) { return j["runner"]["next_unload"].get<int>() >= 1; });
  EXPECT_TRUE(read_text(dir() / "killed" / "vtk" / "snapshots.pvd") == read_text(dir() / "full" / "vtk" / "snapshots.pvd"));
  for (const auto& entry : std::filesystem::directory_iterator(dir() / "full" / "vtk"))
    EXPECT_TRUE(read_text(dir() / "killed" / "vtk" / entry.path().filename()) == read_text(entry.path()))
        << entry.path().filename();
}

}  // namespace
}  // namespace staircase::cli::testing
