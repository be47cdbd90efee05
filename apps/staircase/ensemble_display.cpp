#include "ensemble_display.hpp"

#include <sys/ioctl.h>
#include <unistd.h>

#include <ctime>

namespace staircase::cli {
namespace {

std::string timestamp() {
  const std::time_t now = std::time(nullptr);
  std::tm utc{};
  gmtime_r(&now, &utc);
  char text[32];
  std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%SZ", &utc);
  return text;
}

std::size_t terminal_width() {
  winsize w{};
  if (ioctl(STDERR_FILENO, TIOCGWINSZ, &w) == 0 && w.ws_col > 10) return w.ws_col;
  return 100;
}

}  // namespace

EnsembleDisplay::EnsembleDisplay(const std::filesystem::path& log_path)
    : log_(std::fopen(log_path.c_str(), "a")), terminal_(isatty(STDERR_FILENO) != 0) {}

EnsembleDisplay::~EnsembleDisplay() {
  clear_block();
  if (log_) std::fclose(log_);
}

void EnsembleDisplay::clear_block() {
  if (!terminal_ || block_lines_ == 0) return;
  for (int i = 0; i < block_lines_; ++i) std::fputs("\033[1A\r\033[K", stderr);
  block_lines_ = 0;
}

void EnsembleDisplay::event(const std::string& line, bool on_screen) {
  if (log_) {
    std::fprintf(log_, "%s %s\n", timestamp().c_str(), line.c_str());
    std::fflush(log_);
  }
  if (!on_screen) return;
  clear_block();
  std::fprintf(stderr, "%s\n", line.c_str());
  std::fflush(stderr);
}

void EnsembleDisplay::running(const std::vector<std::string>& lines, bool force) {
  if (!terminal_) return;
  const auto now = std::chrono::steady_clock::now();
  if (!force && now - last_ < std::chrono::milliseconds(500)) return;
  last_ = now;
  clear_block();
  const std::size_t width = terminal_width() - 1;  // never wrap: the cursor moves by lines
  for (const auto& line : lines) std::fprintf(stderr, "%s\n", line.substr(0, width).c_str());
  block_lines_ = static_cast<int>(lines.size());
  std::fflush(stderr);
}

}  // namespace staircase::cli
