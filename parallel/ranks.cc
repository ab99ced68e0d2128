#include "parallel/ranks.h"

#include <algorithm>
#include <cstdlib>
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
#endif
}

MpiSession::~MpiSession() {
#ifdef QUADMR_HAVE_MPI
  if (TheWorld().initialised) MPI_Finalize();
#endif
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
