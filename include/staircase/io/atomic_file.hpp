#pragma once
// Every file we write appears whole or not at all: a run killed while writing (or a full disk) must
// never leave a half-written sample that a later run would load. Content goes to "<path>.staircase-tmp-<pid>"
// in the target's folder (same file system, so the rename is atomic), is flushed and fsync'ed, and
// only then renamed over the target. If anything throws before commit(), the temporary is removed
// and the target is untouched. Errors of the machine throw std::system_error naming the path.
#include <filesystem>
#include <string>
#include <string_view>

namespace staircase::io {

class AtomicFileWriter {
 public:
  explicit AtomicFileWriter(std::filesystem::path target);
  AtomicFileWriter(const AtomicFileWriter&) = delete;
  AtomicFileWriter& operator=(const AtomicFileWriter&) = delete;
  ~AtomicFileWriter();  // removes the temporary unless commit() succeeded

  void write(std::string_view text);
  // Flushes, fsyncs and renames the temporary over the target; the writer is then closed.
  void commit();

  const std::filesystem::path& target() const { return target_; }
  const std::filesystem::path& temporary() const { return temporary_; }

 private:
  void flush_buffer();
  void discard() noexcept;

  std::filesystem::path target_;
  std::filesystem::path temporary_;
  std::string buffer_;
  int fd_ = -1;
  bool committed_ = false;
};

// Writes content to path through an AtomicFileWriter.
void write_file_atomically(const std::filesystem::path& path, std::string_view content);

// Removes, anywhere under folder, the temporaries ("NAME.staircase-tmp-PID", a name only
// AtomicFileWriter and the report script make) of writers whose process no longer exists: a run
// killed while writing leaves one behind, and a rerun in the same folder must not keep it.
// Temporaries of live processes and every other file are left alone. Returns how many were removed.
int remove_stale_temporaries(const std::filesystem::path& folder);

}  // namespace staircase::io
