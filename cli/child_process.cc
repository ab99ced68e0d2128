#include "child_process.h"

#include <pthread.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <iterator>
#include <chrono>
#include <cstring>
#include <ctime>
#include <fmt/format.h>
#include <stdexcept>

extern char** environ;

namespace quadmr {
namespace {

// Handlers, not a blocked mask: under mpirun OpenMPI has threads of its own, and a
// process-directed signal goes to any thread that does not block it.  A handler runs
// whichever thread takes the signal; kill() is async-signal-safe.
volatile sig_atomic_t g_child = 0;     // the child's pid once started
volatile sig_atomic_t g_received = 0;  // the signal forwarded, or 0

// The signal itself goes to the child, so each ends with its own code (130, 143, 129,
// 131; issue 37: SIGHUP and SIGQUIT were forwarded as SIGTERM and ended with 143).
extern "C" void ForwardToChild(int signal_number) {
  if (g_received == 0) g_received = signal_number;
  if (g_child > 0) kill(static_cast<pid_t>(g_child), signal_number);
}

constexpr int kForwarded[] = {SIGINT, SIGTERM, SIGHUP, SIGQUIT};

// The forwarding handlers for the life of the object, the previous actions restored.
class ForwardingHandlers {
 public:
  // A signal quadmr was started ignoring (nohup, a background job's SIGINT) stays
  // ignored, by quadmr and by the child.
  ForwardingHandlers() {
    struct sigaction action {};
    action.sa_handler = ForwardToChild;
    sigemptyset(&action.sa_mask);
    sigemptyset(&defaults_);
    sigaddset(&defaults_, SIGPIPE);
    for (size_t i = 0; i < std::size(kForwarded); ++i) {
      sigaction(kForwarded[i], nullptr, &old_[i]);
      if (old_[i].sa_handler == SIG_IGN) continue;
      sigaction(kForwarded[i], &action, nullptr);
      sigaddset(&defaults_, kForwarded[i]);
    }
  }
  // The signals the child starts with at their default action.
  const sigset_t& defaults() const { return defaults_; }
  ~ForwardingHandlers() {
    for (size_t i = 0; i < std::size(kForwarded); ++i) sigaction(kForwarded[i], &old_[i], nullptr);
  }
  ForwardingHandlers(const ForwardingHandlers&) = delete;
  ForwardingHandlers& operator=(const ForwardingHandlers&) = delete;

 private:
  struct sigaction old_[std::size(kForwarded)];
  sigset_t defaults_;
};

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

}  // namespace

int RunChildForwardingSignals(const std::vector<std::string>& args, double grace_s) {
  g_child = 0;
  g_received = 0;
  const ForwardingHandlers handlers;

  // The child starts with nothing blocked and the default actions: it inherits no mask
  // some thread of quadmr set (a blocked SIGTERM would be ignored).
  SpawnAttributes attr;
  sigset_t none;
  sigemptyset(&none);
  posix_spawnattr_setsigmask(attr.get(), &none);
  posix_spawnattr_setsigdefault(attr.get(), &handlers.defaults());
  posix_spawnattr_setflags(attr.get(), POSIX_SPAWN_SETSIGMASK | POSIX_SPAWN_SETSIGDEF);

  std::vector<std::string> copy = args;
  std::vector<char*> argv;
  for (auto& a : copy) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  if (const int error = posix_spawn(&pid, argv[0], nullptr, attr.get(), argv.data(), environ))
    throw std::runtime_error(fmt::format("cannot run {}: {}", args[0], std::strerror(error)));
  g_child = pid;
  if (g_received != 0) kill(pid, g_received);  // a signal while it was being started

  // Polled, so that the grace period can be timed; 20 ms is nothing beside the report.
  std::chrono::steady_clock::time_point forwarded_at;
  bool timing = false, killed = false;
  int status = 0;
  for (;;) {
    const pid_t done = waitpid(pid, &status, WNOHANG);
    if (done == pid) break;
    if (done < 0 && errno != EINTR) throw std::runtime_error("waitpid failed for the report");
    if (g_received != 0 && !timing) {
      timing = true;
      forwarded_at = std::chrono::steady_clock::now();
    }
    if (timing && !killed &&
        std::chrono::steady_clock::now() - forwarded_at > std::chrono::duration<double>(grace_s)) {
      kill(pid, SIGKILL);  // the report did not end: it must not write after quadmr
      killed = true;
    }
    const timespec tick{0, 20'000'000};
    nanosleep(&tick, nullptr);
  }
  g_child = 0;
  if (g_received != 0) return 128 + g_received;
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  if (WIFSIGNALED(status)) return 128 + WTERMSIG(status);
  return 1;
}

}  // namespace quadmr
