#pragma once
// End-to-end tests of the staircase binary: each test gets a fresh temporary folder, runs the CLI
// there (std::system, stdout and stderr captured to files) and looks at the exit code, the messages
// and the files left behind.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "../unit/io/temp_folder.hpp"

namespace staircase::cli::testing {

inline const std::filesystem::path kSourceDir = STAIRCASE_SOURCE_DIR;
inline const std::filesystem::path kBeads20 = kSourceDir / "tests" / "data" / "beads20.data";
inline const std::filesystem::path kPack4000 = kSourceDir / "bench" / "data" / "pack3d_N4000.data";

struct CliResult {
  int code = -1;
  std::string out;  // stdout
  std::string err;  // stderr
};

inline std::string read_text(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

inline void write_text(const std::filesystem::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

inline std::string shell_quote(const std::string& arg) {
  std::string q = "'";
  for (char c : arg) {
    if (c == '\'') q.append("'\\''");
    else q.push_back(c);
  }
  q.push_back('\'');
  return q;
}

class CliTest : public ::testing::Test {
 protected:
  const std::filesystem::path& dir() const { return folder_.path(); }
  std::filesystem::path operator/(const std::string& name) const { return folder_ / name; }

  // Runs `staircase args...` in the test's folder.
  CliResult cli(const std::vector<std::string>& args) const {
    const auto out = folder_ / ".stdout";
    const auto err = folder_ / ".stderr";
    std::string command = "cd ";
    command.append(shell_quote(dir().string())).append(" && ").append(shell_quote(STAIRCASE_CLI_PATH));
    for (const auto& a : args) command.append(" ").append(shell_quote(a));
    command.append(" >").append(shell_quote(out.string())).append(" 2>").append(shell_quote(err.string()));
    const int status = std::system(command.c_str());
    CliResult r;
    r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    r.out = read_text(out);
    r.err = read_text(err);
    std::filesystem::remove(out);
    std::filesystem::remove(err);
    return r;
  }

  // `staircase run [experiment] --out out --set ...` with a tiny measured sample unless told otherwise.
  CliResult run(const std::string& experiment, std::vector<std::string> sets, const std::string& out = "out") const {
    std::vector<std::string> args = {"run"};
    if (!experiment.empty()) args.push_back(experiment);
    args.insert(args.end(), {"--out", out});
    for (const auto& s : sets) args.insert(args.end(), {"--set", s});
    return cli(args);
  }

  nlohmann::json summary(const std::string& out = "out") const {
    return nlohmann::json::parse(read_text(dir() / out / "summary.json"));
  }

 private:
  io::testing::TempFolder folder_;
};

// Bad input: exit 2, one error line naming every fragment, and nothing left behind in --out.
#define EXPECT_BAD_INPUT(result, out_folder, ...)                                                         \
  do {                                                                                                    \
    const ::staircase::cli::testing::CliResult& r_ = (result);                                            \
    EXPECT_EQ(r_.code, 2) << "stderr: " << r_.err << "\nstdout: " << r_.out;                              \
    EXPECT_NE(r_.err.find("staircase: error: "), std::string::npos) << r_.err;                            \
    for (const std::string& f_ : std::initializer_list<std::string>{__VA_ARGS__})                       \
      EXPECT_NE(r_.err.find(f_), std::string::npos) << "expected '" << f_ << "' in: " << r_.err;          \
    const std::filesystem::path o_ = (out_folder);                                                        \
    EXPECT_FALSE(std::filesystem::exists(o_ / "summary.json")) << o_;                                     \
    EXPECT_FALSE(std::filesystem::exists(o_ / "curve.csv")) << o_;                                        \
    EXPECT_FALSE(std::filesystem::exists(o_ / "config.resolved.toml")) << o_;                            \
    EXPECT_FALSE(std::filesystem::exists(o_)) << "bad input must write nothing, not even " << o_;         \
  } while (false)

}  // namespace staircase::cli::testing
