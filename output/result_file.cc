#include "output/result_file.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fmt/format.h>
#include <mutex>
#include <set>

#include "core/errors.h"
#include "parallel/ranks.h"

namespace quadmr {

namespace {

constexpr size_t kBufferBytes = 1 << 16;

// The temporaries not yet committed, for AbandonPendingResultFiles.
std::mutex& PendingMutex() {
  static std::mutex m;
  return m;
}
std::set<std::string>& Pending() {
  static std::set<std::string> files;
  return files;
}

// QUADMR_FAIL_WRITE_AFTER_BYTES (see the header); -1 when unset.
long long WriteBudget() {
  static const long long budget = [] {
    const char* v = std::getenv("QUADMR_FAIL_WRITE_AFTER_BYTES");
    return v ? std::atoll(v) : -1LL;
  }();
  return budget;
}
std::atomic<long long> bytes_written{0};

// write(2) of all of `bytes`, or the errno of the failure (0 on success).
int WriteAll(int fd, std::string_view bytes) {
  while (!bytes.empty()) {
    size_t chunk = bytes.size();
    if (WriteBudget() >= 0) {
      const long long left = WriteBudget() - bytes_written.load();
      if (left <= 0) return ENOSPC;
      chunk = std::min(chunk, static_cast<size_t>(left));
    }
    const ssize_t n = ::write(fd, bytes.data(), chunk);
    if (n < 0) {
      if (errno == EINTR) continue;
      return errno;
    }
    bytes_written += n;
    bytes.remove_prefix(static_cast<size_t>(n));
  }
  return 0;
}

std::filesystem::path TemporaryFor(const std::filesystem::path& path) {
  return path.parent_path() /
         fmt::format(".{}.partial-{}", path.filename().string(), static_cast<long>(::getpid()));
}

}  // namespace

ResultFile::ResultFile(std::filesystem::path path, int fd)
    : path_(std::move(path)), fd_(fd), owns_fd_(false) {}

ResultFile ResultFile::StandardOutput() {
  if (!parallel::IsRoot()) return ResultFile("-");
  return ResultFile("-", STDOUT_FILENO);
}

ResultFile::ResultFile(std::filesystem::path path) : path_(std::move(path)) {
  if (path_.empty()) throw InputError("output file: empty path");
  // Under mpirun rank 0 writes the files (SPEC 6.4); the other ranks compute the same
  // rows (or their share of them) and write them nowhere.
  if (!parallel::IsRoot()) {
    fd_ = ::open("/dev/null", O_WRONLY | O_CLOEXEC);
    if (fd_ < 0) Fail(errno);
    return;
  }
  struct stat info {};
  const bool special = ::stat(path_.c_str(), &info) == 0 && !S_ISREG(info.st_mode);
  if (special && S_ISDIR(info.st_mode))
    throw WriteError(fmt::format("cannot write {}: is a directory", EchoValue(path_.string())));
  const std::lock_guard lock(PendingMutex());
  if (special) {
    fd_ = ::open(path_.c_str(), O_WRONLY | O_CLOEXEC);
  } else {
    temporary_ = TemporaryFor(path_);
    fd_ = ::open(temporary_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd_ >= 0) Pending().insert(temporary_.string());
  }
  if (fd_ < 0) Fail(errno);
}

ResultFile::ResultFile(ResultFile&& other) noexcept
    : path_(std::move(other.path_)), temporary_(std::move(other.temporary_)), fd_(other.fd_),
      owns_fd_(other.owns_fd_), buffer_(std::move(other.buffer_)) {
  other.fd_ = -1;
  other.temporary_.clear();
}

ResultFile::~ResultFile() { Discard(); }

void ResultFile::Discard() noexcept {
  if (fd_ < 0) return;
  if (owns_fd_) ::close(fd_);
  fd_ = -1;
  if (temporary_.empty()) return;
  const std::lock_guard lock(PendingMutex());
  ::unlink(temporary_.c_str());
  Pending().erase(temporary_.string());
}

void ResultFile::Fail(int error) {
  const std::string message = fmt::format("cannot write {}: {}", EchoValue(path_.string()), std::strerror(error));
  Discard();
  throw WriteError(message);
}

void ResultFile::Write(std::string_view bytes) {
  if (fd_ < 0) throw std::logic_error("ResultFile::Write after Commit: " + path_.string());
  buffer_.append(bytes);
  if (buffer_.size() >= kBufferBytes) FlushBuffer();
}

void ResultFile::FlushBuffer() {
  if (const int error = WriteAll(fd_, buffer_)) Fail(error);
  buffer_.clear();
}

void ResultFile::Commit() {
  if (fd_ < 0) return;
  FlushBuffer();
  // close(2) can report a delayed write error (NFS, some quotas): checked too.
  const int fd = fd_;
  if (owns_fd_ && ::close(fd) != 0) {
    fd_ = -1;
    owns_fd_ = false;
    const int error = errno;
    const std::lock_guard lock(PendingMutex());
    if (!temporary_.empty()) ::unlink(temporary_.c_str());
    Pending().erase(temporary_.string());
    throw WriteError(fmt::format("cannot write {}: {}", EchoValue(path_.string()), std::strerror(error)));
  }
  fd_ = -1;
  if (temporary_.empty()) return;
  const std::lock_guard lock(PendingMutex());
  Pending().erase(temporary_.string());
  if (::rename(temporary_.c_str(), path_.c_str()) != 0) {
    const int error = errno;
    ::unlink(temporary_.c_str());
    throw WriteError(fmt::format("cannot write {}: {}", EchoValue(path_.string()), std::strerror(error)));
  }
}

void WriteResultFile(const std::filesystem::path& path, std::string_view content) {
  ResultFile file(path);
  file.Write(content);
  file.Commit();
}

void AbandonPendingResultFiles() noexcept {
  // Locked and never unlocked: the process ends right after, and no file may be
  // created or committed in between.
  PendingMutex().lock();
  for (const auto& file : Pending()) ::unlink(file.c_str());
  Pending().clear();
}

namespace {
// The folders this process holds under flock, and those a run of this process is
// writing into now (busy).
struct HeldDirectories {
  std::mutex mutex;
  std::set<std::string> held, busy;
};
HeldDirectories& Held() {
  static HeldDirectories* h = new HeldDirectories;  // (used until the process ends)
  return *h;
}

InputError Locked(const std::string& shown) {
  return InputError(fmt::format("--out {}: another quadmr run is writing into it (locked); "
                                "wait for it to end or choose another --out", shown));
}
}  // namespace

ResultsDirectoryLock::~ResultsDirectoryLock() {
  if (key_.empty()) return;
  HeldDirectories& h = Held();
  const std::lock_guard lock(h.mutex);
  h.busy.erase(key_);
}

ResultsDirectoryLock LockResultsDirectory(const std::filesystem::path& dir) {
  if (!parallel::IsRoot()) return ResultsDirectoryLock("");
  const std::string shown = EchoValue(dir.string());
  std::error_code error;
  if (std::filesystem::exists(dir, error) && !std::filesystem::is_directory(dir, error))
    throw InputError(fmt::format("--out {}: is a file, not a results directory", shown));
  std::filesystem::create_directories(dir, error);
  if (error)
    throw InputError(fmt::format("--out {}: cannot create the results directory ({})", shown,
                                 error.message()));
  // flock belongs to an open file description: a second open in this process (the
  // Python module runs study after study into one folder) would conflict with the
  // first, so a folder this process holds already is held once; between the threads
  // of the process, `busy` keeps runs apart.
  HeldDirectories& h = Held();
  const std::lock_guard lock(h.mutex);
  std::string key = std::filesystem::weakly_canonical(dir, error).string();
  if (h.busy.count(key) != 0) throw Locked(shown);
  if (h.held.count(key) == 0) {
    const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (fd < 0)
      throw InputError(fmt::format("--out {}: cannot open the results directory ({})", shown,
                                   std::strerror(errno)));
    if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
      const int why = errno;
      ::close(fd);
      if (why == EWOULDBLOCK) throw Locked(shown);
      throw InputError(fmt::format("--out {}: cannot lock the results directory ({})", shown,
                                   std::strerror(why)));
    }
    h.held.insert(key);
    // fd stays open: the lock lasts as long as the process.
  }
  h.busy.insert(key);
  return ResultsDirectoryLock(std::move(key));
}

}  // namespace quadmr
