#pragma once
// Results files that are complete or absent (SPEC 6.5).  A ResultFile is written
// under a temporary name beside its path and renamed over it by Commit, so a reader
// (or a rerun) never meets a half-written file under the real name; every write is
// checked, and a failure (a full disk) is a WriteError naming the file.  A file
// never committed (an exception, a signal) is removed.
//
// Test hook: QUADMR_FAIL_WRITE_AFTER_BYTES=N in the environment makes every write
// fail with ENOSPC once the process has written N bytes to results files, as a disk
// filling up would.

#include <filesystem>
#include <string>
#include <string_view>
#include <utility>

namespace quadmr {

class ResultFile {
 public:
  // A path that exists and is not a regular file (/dev/full, /dev/stdout, a FIFO)
  // is written in place: it cannot be replaced by a rename, and must not be.
  explicit ResultFile(std::filesystem::path path);
  // Standard output ("-"): written in place, checked the same way.
  static ResultFile StandardOutput();
  ResultFile(ResultFile&& other) noexcept;
  ResultFile& operator=(ResultFile&&) = delete;
  ResultFile(const ResultFile&) = delete;
  ~ResultFile();  // not committed: the temporary is removed

  // Buffered; WriteError on failure.
  void Write(std::string_view bytes);
  // Flushes, closes and renames the temporary over the path; WriteError on failure.
  void Commit();
  bool committed() const { return fd_ < 0; }
  const std::filesystem::path& path() const { return path_; }

 private:
  ResultFile(std::filesystem::path path, int fd);
  void FlushBuffer();
  [[noreturn]] void Fail(int error);
  void Discard() noexcept;

  std::filesystem::path path_;       // the real name
  std::filesystem::path temporary_;  // empty when written in place
  int fd_ = -1;
  bool owns_fd_ = true;
  std::string buffer_;
};

// `content` as the complete file `path` (ResultFile + Commit).
void WriteResultFile(const std::filesystem::path& path, std::string_view content);

// Removes every temporary not yet committed, and makes any later ResultFile
// creation or commit in this process wait for ever: for the signal path, which
// ends the process right after (SPEC 6.5: files complete or absent).
void AbandonPendingResultFiles() noexcept;

// A results folder for this process alone (SPEC 6.5, issue 26): `dir` created if
// absent and held under an exclusive flock(2) until the process ends (the descriptor
// is kept open on purpose; the kernel releases the lock on exit, also on a signal or a
// crash).  A second run into the same folder is InputError "--out DIR: another quadmr
// run is writing into it"; a path that is a file is InputError too, not a raw
// filesystem error.  Under mpirun only rank 0 writes, so only rank 0 locks.
// Within the process the folder is busy while the returned object lives (issue 37: two
// Python threads ran a study into one folder): a run in another thread is refused the
// same way, a later run after this one ends takes it again.
class ResultsDirectoryLock {
 public:
  explicit ResultsDirectoryLock(std::string key) : key_(std::move(key)) {}
  ~ResultsDirectoryLock();
  ResultsDirectoryLock(ResultsDirectoryLock&& other) noexcept : key_(std::move(other.key_)) {
    other.key_.clear();
  }
  ResultsDirectoryLock(const ResultsDirectoryLock&) = delete;
  ResultsDirectoryLock& operator=(const ResultsDirectoryLock&) = delete;
  ResultsDirectoryLock& operator=(ResultsDirectoryLock&&) = delete;

 private:
  std::string key_;  // empty: nothing held (not rank 0, or moved from)
};
[[nodiscard]] ResultsDirectoryLock LockResultsDirectory(const std::filesystem::path& dir);

}  // namespace quadmr
