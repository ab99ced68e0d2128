#include "parallel/ranks.h"

#include <poll.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <stdexcept>

#ifdef QUADMR_HAVE_MPI
#include <mpi.h>
#endif

namespace quadmr::parallel {

namespace {

struct World {
  int rank = 0;
  int size = 1;
  bool initialised = false;
};
World& TheWorld() {
  static World w;
  return w;
}

// Rank 0's process id on a rank other than 0 on rank 0's machine, else 0 (written
// once by MpiSession, read by LetRootEndFirst from the signal thread).
std::atomic<int> root_pid_here{0};

int EnvInt(const char* name, int fallback) {
  const char* v = std::getenv(name);
  return v ? std::max(1, std::atoi(v)) : fallback;
}

#ifdef QUADMR_HAVE_MPI
void Check(int code, const char* what) {
  if (code != MPI_SUCCESS) throw std::runtime_error(std::string("MPI: ") + what + " failed");
}

// Length-prefixed concatenation of outcomes: [error flag][length][bytes]...
std::string Pack(const std::vector<RunOutcome>& outcomes) {
  std::string out;
  for (const auto& o : outcomes) {
    const std::string& body = o.error.empty() ? o.bytes : o.error;
    const char failed = o.error.empty() ? 0 : 1;
    const std::uint64_t n = body.size();
    out.push_back(failed);
    out.append(reinterpret_cast<const char*>(&n), sizeof n);
    out.append(body);
  }
  return out;
}

std::vector<RunOutcome> Unpack(const char* data, size_t size) {
  std::vector<RunOutcome> outcomes;
  for (size_t at = 0; at < size;) {
    const bool failed = data[at++] != 0;
    std::uint64_t n = 0;
    std::copy(data + at, data + at + sizeof n, reinterpret_cast<char*>(&n));
    at += sizeof n;
    RunOutcome o;
    (failed ? o.error : o.bytes).assign(data + at, n);
    at += n;
    outcomes.push_back(std::move(o));
  }
  return outcomes;
}
#endif

}  // namespace

int Rank() { return TheWorld().rank; }
int Size() { return TheWorld().size; }
int LocalSize() {
  return TheWorld().initialised ? EnvInt("OMPI_COMM_WORLD_LOCAL_SIZE", 1) : 1;
}

MpiSession::MpiSession([[maybe_unused]] int* argc, [[maybe_unused]] char*** argv) {
#ifdef QUADMR_HAVE_MPI
  // Only under mpirun: a plain run must not need an MPI runtime (SPEC 6.4).
  if (std::getenv("OMPI_COMM_WORLD_SIZE") == nullptr) return;
  int provided = 0;
  // Studies run their share on threads, but only the main thread calls MPI.
  Check(MPI_Init_thread(argc, argv, MPI_THREAD_FUNNELED, &provided), "MPI_Init_thread");
  World& w = TheWorld();
  w.initialised = true;
  MPI_Comm_rank(MPI_COMM_WORLD, &w.rank);
  MPI_Comm_size(MPI_COMM_WORLD, &w.size);
  // Rank 0's process id and host name to every rank (for LetRootEndFirst).
  struct {
    std::int64_t pid;
    char host[256];
  } root{}, here{};
  here.pid = static_cast<std::int64_t>(::getpid());
  if (::gethostname(here.host, sizeof here.host - 1) != 0) here.host[0] = '\0';
  if (w.rank == 0) root = here;
  Check(MPI_Bcast(&root, static_cast<int>(sizeof root), MPI_BYTE, 0, MPI_COMM_WORLD), "MPI_Bcast");
  if (w.rank != 0 && here.host[0] != '\0' && std::strcmp(root.host, here.host) == 0)
    root_pid_here.store(static_cast<int>(root.pid), std::memory_order_release);
#endif
}

MpiSession::~MpiSession() {
#ifdef QUADMR_HAVE_MPI
  if (TheWorld().initialised) MPI_Finalize();
#endif
}

void LetRootEndFirst(int signal_number, double timeout_s) noexcept {
  const int pid = root_pid_here.load(std::memory_order_acquire);
  if (pid <= 0) return;
  // A pidfd names this process, not whatever reuses its id later; it polls readable
  // once rank 0 has exited.  (By syscall: glibc 2.36's <sys/pidfd.h> lacks extern "C".)
  const int fd = static_cast<int>(::syscall(SYS_pidfd_open, pid, 0));
  if (fd < 0) return;  // ended already
  ::syscall(SYS_pidfd_send_signal, fd, signal_number, nullptr, 0);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  for (;;) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
                          deadline - std::chrono::steady_clock::now()).count();
    if (left <= 0) break;
    pollfd ended{fd, POLLIN, 0};
    const int n = ::poll(&ended, 1, static_cast<int>(left));
    if (n < 0 && errno == EINTR) continue;
    break;  // ended, timed out or failed
  }
  ::close(fd);
}

std::vector<std::int64_t> LocalRuns(std::int64_t total) {
  std::vector<std::int64_t> runs;
  for (std::int64_t j = Rank(); j < total; j += Size()) runs.push_back(j);
  return runs;
}

std::vector<RunOutcome> GatherRuns(std::int64_t total, const std::vector<RunOutcome>& mine) {
  if (static_cast<std::int64_t>(mine.size()) != static_cast<std::int64_t>(LocalRuns(total).size()))
    throw std::logic_error("GatherRuns: one outcome per local run");
  if (Size() == 1) return mine;
#ifdef QUADMR_HAVE_MPI
  const std::string packed = Pack(mine);
  const int p = Size();
  // Byte counts first (each rank's share), then the bytes themselves.
  long long my_bytes = static_cast<long long>(packed.size());
  std::vector<long long> bytes(static_cast<size_t>(p));
  Check(MPI_Allgather(&my_bytes, 1, MPI_LONG_LONG, bytes.data(), 1, MPI_LONG_LONG,
                      MPI_COMM_WORLD), "MPI_Allgather");
  std::vector<int> counts(static_cast<size_t>(p)), offsets(static_cast<size_t>(p));
  long long sum = 0;
  for (int r = 0; r < p; ++r) {
    if (bytes[static_cast<size_t>(r)] > (1LL << 31) - 1 || sum > (1LL << 31) - 1)
      throw std::runtime_error("MPI: a gather of more than 2 GiB");
    counts[static_cast<size_t>(r)] = static_cast<int>(bytes[static_cast<size_t>(r)]);
    offsets[static_cast<size_t>(r)] = static_cast<int>(sum);
    sum += bytes[static_cast<size_t>(r)];
  }
  std::string all(static_cast<size_t>(sum), '\0');
  Check(MPI_Allgatherv(packed.data(), counts[static_cast<size_t>(Rank())], MPI_CHAR, all.data(),
                       counts.data(), offsets.data(), MPI_CHAR, MPI_COMM_WORLD),
        "MPI_Allgatherv");
  // Rank r did runs r, r + p, ...: interleave back into run order.
  std::vector<RunOutcome> outcomes(static_cast<size_t>(total));
  for (int r = 0; r < p; ++r) {
    const auto share = Unpack(all.data() + offsets[static_cast<size_t>(r)],
                              static_cast<size_t>(counts[static_cast<size_t>(r)]));
    for (size_t k = 0; k < share.size(); ++k)
      outcomes[static_cast<size_t>(r) + k * static_cast<size_t>(p)] = share[k];
  }
  return outcomes;
#else
  return mine;
#endif
}

}  // namespace quadmr::parallel
