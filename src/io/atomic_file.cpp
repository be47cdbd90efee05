#include "staircase/io/atomic_file.hpp"

#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <system_error>
#include <vector>

namespace staircase::io {
namespace {

constexpr std::size_t kBufferLimit = 1 << 20;
// The mark of our temporaries: the clean-up removes nothing a user could have named.
constexpr std::string_view kTemporaryMark = ".staircase-tmp-";

[[noreturn]] void fail(int error, const std::string& what) {
  throw std::system_error(error, std::generic_category(), what);
}

// Makes the rename itself durable; best effort, a folder that cannot be opened is not an error.
void sync_folder(const std::filesystem::path& folder) noexcept {
  const int dir = ::open(folder.empty() ? "." : folder.c_str(), O_RDONLY | O_DIRECTORY);
  if (dir < 0) return;
  ::fsync(dir);
  ::close(dir);
}

}  // namespace

AtomicFileWriter::AtomicFileWriter(std::filesystem::path target) : target_(std::move(target)) {
  temporary_ = target_;
  temporary_ += std::string(kTemporaryMark) + std::to_string(::getpid());
  fd_ = ::open(temporary_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd_ < 0) fail(errno, "cannot create '" + temporary_.string() + "' to write '" + target_.string() + "'");
}

AtomicFileWriter::~AtomicFileWriter() {
  if (!committed_) discard();
}

void AtomicFileWriter::write(std::string_view text) {
  if (fd_ < 0) throw std::logic_error("AtomicFileWriter: write after commit of '" + target_.string() + "'");
  buffer_.append(text);
  if (buffer_.size() >= kBufferLimit) flush_buffer();
}

void AtomicFileWriter::flush_buffer() {
  std::size_t done = 0;
  while (done < buffer_.size()) {
    const ssize_t n = ::write(fd_, buffer_.data() + done, buffer_.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      fail(errno, "cannot write '" + temporary_.string() + "'");
    }
    done += static_cast<std::size_t>(n);
  }
  buffer_.clear();
}

void AtomicFileWriter::commit() {
  if (fd_ < 0) throw std::logic_error("AtomicFileWriter: commit twice of '" + target_.string() + "'");
  flush_buffer();
  if (::fsync(fd_) != 0) fail(errno, "cannot sync '" + temporary_.string() + "'");
  const int fd = fd_;
  fd_ = -1;
  if (::close(fd) != 0) fail(errno, "cannot close '" + temporary_.string() + "'");
  std::error_code ec;
  std::filesystem::rename(temporary_, target_, ec);
  if (ec) fail(ec.value(), "cannot rename '" + temporary_.string() + "' to '" + target_.string() + "'");
  committed_ = true;
  sync_folder(target_.parent_path());
}

void AtomicFileWriter::discard() noexcept {
  if (fd_ >= 0) {
    ::close(fd_);
    fd_ = -1;
  }
  std::error_code ignored;
  std::filesystem::remove(temporary_, ignored);
}

void write_file_atomically(const std::filesystem::path& path, std::string_view content) {
  AtomicFileWriter writer(path);
  writer.write(content);
  writer.commit();
}

int remove_stale_temporaries(const std::filesystem::path& folder) {
  std::vector<std::filesystem::path> stale;  // collected first: no removal while iterating
  std::error_code ec;
  if (!std::filesystem::is_directory(folder, ec)) return 0;
  for (auto it = std::filesystem::recursive_directory_iterator(folder, ec); !ec && it != std::filesystem::end(it);
       it.increment(ec)) {
    if (!it->is_regular_file(ec)) continue;
    const std::string name = it->path().filename().string();
    const auto mark = name.rfind(kTemporaryMark);
    if (mark == std::string::npos || mark == 0) continue;
    const std::string pid_text = name.substr(mark + kTemporaryMark.size());
    if (pid_text.empty() || pid_text.size() > 9 || pid_text.find_first_not_of("0123456789") != std::string::npos) continue;
    const long pid = std::stol(pid_text);
    if (pid > 0 && (::kill(static_cast<pid_t>(pid), 0) == 0 || errno == EPERM)) continue;  // its writer lives
    stale.push_back(it->path());
  }
  int removed = 0;
  for (const auto& path : stale) {
    std::error_code ignored;
    if (std::filesystem::remove(path, ignored)) ++removed;
  }
  return removed;
}

}  // namespace staircase::io
