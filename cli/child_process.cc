#include "child_process.h"

#include <pthread.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <ctime>
#include <fmt/format.h>
#include <stdexcept>

extern char** environ;

namespace quadmr {
namespace {

// posix_spawnattr_t released on every path.
class SpawnAttributes {
 public:
  SpawnAttributes() { posix_spawnattr_init(&attr_); }
  ~SpawnAttributes() { posix_spawnattr_destroy(&attr_); }
  SpawnAttributes(const SpawnAttributes&) = delete;
  SpawnAttributes& operator=(const SpawnAttributes&) = delete;
  posix_spawnattr_t* get() { return &attr_; }

 private:
  posix_spawnattr_t attr_;
};

// The calling thread's signal mask for the life of the object.
class BlockedSignals {
 public:
  explicit BlockedSignals(const sigset_t& set) { pthread_sigmask(SIG_BLOCK, &set, &old_); }
  ~BlockedSignals() { pthread_sigmask(SIG_SETMASK, &old_, nullptr); }
  BlockedSignals(const BlockedSignals&) = delete;
  BlockedSignals& operator=(const BlockedSignals&) = delete;

 private:
  sigset_t old_;
};

}  // namespace

int RunChildForwardingSignals(const std::vector<std::string>& args, double grace_s) {
  // The signals are blocked and taken with sigtimedwait (SIGCHLD wakes the loop when
  // the child ends): the waiting is ordinary code, not a signal handler.
  sigset_t waited;
  sigemptyset(&waited);
  for (const int s : {SIGINT, SIGTERM, SIGHUP, SIGQUIT, SIGCHLD}) sigaddset(&waited, s);
  const BlockedSignals blocked(waited);

  // The child starts with nothing blocked and the default actions: it inherits neither
  // this mask nor a mask some other thread set (a blocked SIGTERM would be ignored).
  SpawnAttributes attr;
  sigset_t none, defaults;
  sigemptyset(&none);
  sigemptyset(&defaults);
  for (const int s : {SIGINT, SIGTERM, SIGHUP, SIGQUIT, SIGPIPE}) sigaddset(&defaults, s);
  posix_spawnattr_setsigmask(attr.get(), &none);
  posix_spawnattr_setsigdefault(attr.get(), &defaults);
  posix_spawnattr_setflags(attr.get(), POSIX_SPAWN_SETSIGMASK | POSIX_SPAWN_SETSIGDEF);

  std::vector<std::string> copy = args;
  std::vector<char*> argv;
  for (auto& a : copy) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  if (const int error = posix_spawn(&pid, argv[0], nullptr, attr.get(), argv.data(), environ))
    throw std::runtime_error(fmt::format("cannot run {}: {}", args[0], std::strerror(error)));

  int received = 0;  // the first ending signal quadmr got (SIGINT or SIGTERM)
  std::chrono::steady_clock::time_point forwarded_at;
  bool killed = false;
  int status = 0;
  for (;;) {
    const pid_t done = waitpid(pid, &status, WNOHANG);
    if (done == pid) break;
    if (done < 0 && errno != EINTR) throw std::runtime_error("waitpid failed for the report");
    // SIGCHLD ends the wait at once; the timeout is a backstop (and times the grace).
    const timespec tick{0, 100'000'000};
    const int s = sigtimedwait(&waited, nullptr, &tick);
    if (s == SIGINT || s == SIGTERM || s == SIGHUP || s == SIGQUIT) {
      const int forward = s == SIGINT ? SIGINT : SIGTERM;
      if (received == 0) {
        received = forward;
        forwarded_at = std::chrono::steady_clock::now();
      }
      kill(pid, forward);  // (the child is not reaped yet: its pid is still its own)
    }
    if (received != 0 && !killed &&
        std::chrono::steady_clock::now() - forwarded_at > std::chrono::duration<double>(grace_s)) {
      kill(pid, SIGKILL);
      killed = true;
    }
  }
  if (received != 0) return 128 + received;
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  if (WIFSIGNALED(status)) return 128 + WTERMSIG(status);
  return 1;
}

}  // namespace quadmr
