#pragma once
// A single self-overwriting status line on a terminal (stderr), at most a few updates a second;
// silent when stderr is a file or a pipe (logs and CI stay clean) unless forced on. When the
// environment names a file in STAIRCASE_PROGRESS_FILE (set by `staircase ensemble` for each sample
// it runs), the latest line is also kept there (replaced by rename, about once a second) for the
// ensemble to show, whatever stderr is, unless the mode is "off". An observer (a caller that runs
// experiments in-process, the Python module) gets the latest line about ten times a second, and
// may throw to stop the run there.
#include <chrono>
#include <functional>
#include <string>

namespace staircase::experiment {

class ProgressLine {
 public:
  // mode: "auto" (only on a terminal), "on", "off".
  using Observer = std::function<void(const std::string& line)>;
  explicit ProgressLine(const std::string& mode, Observer observer = {});
  ~ProgressLine();
  void update(const std::string& text);
  void finish();
  bool enabled() const { return enabled_; }

 private:
  bool enabled_ = false;
  std::string file_;  // STAIRCASE_PROGRESS_FILE, empty if none
  std::chrono::steady_clock::time_point last_file_;
  bool dirty_ = false;
  std::chrono::steady_clock::time_point last_;
  Observer observer_;
  std::chrono::steady_clock::time_point last_observed_;
};

}  // namespace staircase::experiment
