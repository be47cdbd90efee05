#include "staircase/experiment/progress_line.hpp"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <string>
#include <utility>

namespace staircase::experiment {

ProgressLine::ProgressLine(const std::string& mode, Observer observer) : observer_(std::move(observer)) {
  enabled_ = mode == "on" || (mode == "auto" && isatty(STDERR_FILENO));
  if (const char* file = std::getenv("STAIRCASE_PROGRESS_FILE"); file && *file && mode != "off") file_ = file;
}

ProgressLine::~ProgressLine() { finish(); }

void ProgressLine::update(const std::string& text) {
  const auto now = std::chrono::steady_clock::now();
  if (observer_ && now - last_observed_ >= std::chrono::milliseconds(100)) {
    last_observed_ = now;
    observer_(text);
  }
  if (!file_.empty() && now - last_file_ >= std::chrono::seconds(1)) {
    // A whole line or the previous one, never a part: written beside, then renamed (no fsync: it
    // is a display, not a result).
    last_file_ = now;
    const std::string temporary = file_ + ".tmp";
    if (std::FILE* f = std::fopen(temporary.c_str(), "w")) {
      const bool ok = std::fputs((text + "\n").c_str(), f) >= 0;
      if (std::fclose(f) == 0 && ok) std::rename(temporary.c_str(), file_.c_str());
    }
  }
  if (!enabled_) return;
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
