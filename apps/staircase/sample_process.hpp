#pragma once
// One sample of an ensemble run as a child process: `staircase run ...` with its output (stdout and
// stderr) appended to a log file, an environment of our choosing, and the death signal SIGKILL so
// that a child never outlives an ensemble that was killed (a later run would otherwise race it for
// the same folder).
#include <sys/types.h>

#include <chrono>
#include <optional>
#include <string>
#include <vector>

namespace staircase::cli {

struct ProcessEnd {
  int exit_code = -1;  // -1 when killed by a signal
  int signal = 0;      // the signal that ended it, 0 if it exited
};

class SampleProcess {
 public:
  // Starts this executable (/proc/self/exe; argv[0] is only its name) with argv and environment env
  // (NAME=VALUE), output appended to log_path.
  // Throws std::system_error when fork fails.
  SampleProcess(const std::vector<std::string>& argv, const std::vector<std::string>& env, const std::string& log_path);
  // Not yet ended: nothing; ended: how (reaped, so asked once).
  std::optional<ProcessEnd> poll();
  ProcessEnd wait();
  void terminate() const;  // SIGTERM
  double seconds() const;
  pid_t pid() const { return pid_; }

 private:
  pid_t pid_ = -1;
  std::chrono::steady_clock::time_point start_;
};

// The path of the running executable (/proc/self/exe), to start the children with.
std::string self_executable();

// The environment of this process without the variables of an MPI launcher (OMPI_*, PMIX_*, PMI_*),
// so that a child `staircase run` never takes itself for a rank; `extra` (NAME=VALUE) added or replacing.
std::vector<std::string> child_environment(const std::vector<std::string>& extra);

}  // namespace staircase::cli
