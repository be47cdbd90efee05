#include "study_files.hpp"

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <system_error>
#include <vector>

#include <fmt/format.h>

#include "sample_process.hpp"
#include "staircase/core/errors.hpp"

namespace staircase::cli {

namespace fs = std::filesystem;

fs::path find_project_file(const std::string& relative) {
  std::vector<fs::path> candidates;
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path bin = exe.parent_path();
    candidates.push_back(bin / ".." / ".." / ".." / relative);  // build/apps/staircase/staircase
    candidates.push_back(bin / ".." / "share" / "staircase" / relative);  // an installed bin/staircase
  }
#ifdef STAIRCASE_SOURCE_TREE
  candidates.push_back(fs::path(STAIRCASE_SOURCE_TREE) / relative);
#endif
  std::string tried;
  for (const auto& c : candidates) {
    if (fs::exists(c, ec)) return fs::weakly_canonical(c);
    tried += (tried.empty() ? "" : ", ") + c.lexically_normal().string();
  }
  throw core::InputError(fmt::format("cannot find {} of the staircase source tree (looked at: {})", relative, tried));
}

int run_self(const std::vector<std::string>& argv) { return run_program(self_executable(), argv); }

int run_program(const std::string& exe, const std::vector<std::string>& argv, bool quiet) {
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  const pid_t pid = ::fork();
  if (pid < 0) throw std::system_error(errno, std::generic_category(), "fork");
  if (pid == 0) {
    if (quiet) {
      const int null = ::open("/dev/null", O_WRONLY);
      if (null >= 0) {
        ::dup2(null, 1);
        ::dup2(null, 2);
      }
    }
    ::execv(exe.c_str(), args.data());
    ::_exit(127);
  }
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) throw std::system_error(errno, std::generic_category(), "waitpid");
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

}  // namespace staircase::cli
