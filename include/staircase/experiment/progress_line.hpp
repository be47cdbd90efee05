#pragma once
// A single self-overwriting status line on a terminal (stderr), at most a few updates a second;
// silent when stderr is a file or a pipe (logs and CI stay clean) unless forced on. When the
// environment names a file in STAIRCASE_PROGRESS_FILE (set by `staircase ensemble` for each sample
// it runs), the latest line is also kept there (replaced by rename, about once a second) for the
// ensemble to show, whatever stderr is, unless the mode is "off".
#include <chrono>
#include <string>

namespace staircase::experiment {

class ProgressLine {
 public:
  // mode: "auto" (only on a terminal), "on", "off".
  explicit ProgressLine(const std::string& mode);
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
};

}  // namespace staircase::experiment
