#pragma once
// What `staircase ensemble` shows while it runs. Events (a sample started, ended, failed; the
// summary) go to the plain log DIR/ensemble.log and to stderr; on a terminal, below them, one line
// per running sample with the child's own progress line (stage, step, q/P or eps_1, time left),
// redrawn in place twice a second. Off a terminal only the events are printed.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

namespace staircase::cli {

class EnsembleDisplay {
 public:
  explicit EnsembleDisplay(const std::filesystem::path& log_path);
  ~EnsembleDisplay();
  void event(const std::string& line, bool on_screen = true);
  // The running samples' lines (terminal only; at most twice a second unless forced).
  void running(const std::vector<std::string>& lines, bool force = false);
  bool terminal() const { return terminal_; }

 private:
  void clear_block();
  std::FILE* log_ = nullptr;
  bool terminal_ = false;
  int block_lines_ = 0;
  std::chrono::steady_clock::time_point last_;
};

}  // namespace staircase::cli
