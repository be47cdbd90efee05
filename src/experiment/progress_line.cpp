#include "staircase/experiment/progress_line.hpp"

#include <unistd.h>

#include <cstdio>

namespace staircase::experiment {

ProgressLine::ProgressLine(const std::string& mode) {
  enabled_ = mode == "on" || (mode == "auto" && isatty(STDERR_FILENO));
}

ProgressLine::~ProgressLine() { finish(); }

void ProgressLine::update(const std::string& text) {
  if (!enabled_) return;
  const auto now = std::chrono::steady_clock::now();
  if (dirty_ && now - last_ < std::chrono::milliseconds(250)) return;
  last_ = now;
  std::fprintf(stderr, "\r\033[K%s", text.c_str());
  std::fflush(stderr);
  dirty_ = true;
}

void ProgressLine::finish() {
  if (enabled_ && dirty_) std::fputc('\n', stderr);
  dirty_ = false;
}

}  // namespace staircase::experiment
