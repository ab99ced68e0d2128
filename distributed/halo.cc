#include "distributed/halo.h"

#include <algorithm>
#include <cstdint>
#include <stdexcept>
#include <time.h>

#include "models/swarm_block_kernel.h"

namespace quadmr::distributed {

namespace {
constexpr int kTag = 1617;

// The rank whose block holds vehicle j.
int Owner(const std::vector<int>& starts, int j) {
  return static_cast<int>(std::upper_bound(starts.begin(), starts.end(), j) - starts.begin()) - 1;
}

void Check(int code, const char* what) {
  if (code != MPI_SUCCESS) throw std::runtime_error(std::string("MPI: ") + what + " failed");
}
}  // namespace

double ThreadCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

std::vector<int> BlockStarts(int vehicles, int ranks) {
  std::vector<int> starts(static_cast<size_t>(ranks) + 1);
  for (int r = 0; r <= ranks; ++r)
    starts[static_cast<size_t>(r)] =
        static_cast<int>(static_cast<std::int64_t>(vehicles) * r / ranks);
  return starts;
}

Halo::Halo(const BlockSwarm& block, const std::vector<int>& starts, int rank, MPI_Comm comm)
    : comm_(comm), n_(block.vehicle_dim()), first_(starts[static_cast<size_t>(rank)]),
      last_(starts[static_cast<size_t>(rank) + 1]), ids_(block.halo_ids()) {
  if (block.first() != first_ || block.last() != last_)
    throw std::logic_error("Halo: the block is not this rank's");
  values_.assign(3 * ids_.size(), 0.0);
  // Owners grow with the index, so each peer's vehicles are one run of ids_.
  for (int k = 0; k < static_cast<int>(ids_.size()); ++k) {
    const int owner = Owner(starts, ids_[static_cast<size_t>(k)]);
    if (peers_.empty() || peers_.back().rank != owner) peers_.push_back({owner, k, 0, 0, 0});
    ++peers_.back().recv_count;
  }
  BuildSendLists(block, starts);
  requests_.resize(2 * peers_.size());
}

// By the ring's symmetry the ranks I receive from are the ranks I send to; peer q gets
// my vehicles with a neighbour in q's block, ascending (the order of q's ids_).
void Halo::BuildSendLists(const BlockSwarm& swarm, const std::vector<int>& starts) {
  for (Peer& p : peers_) {
    p.send_first = static_cast<int>(send_ids_.size());
    const int q_first = starts[static_cast<size_t>(p.rank)];
    const int q_last = starts[static_cast<size_t>(p.rank) + 1];
    for (int j = first_; j < last_; ++j) {
      const auto nbrs = swarm.Neighbours(j);
      if (std::any_of(nbrs.begin(), nbrs.end(), [&](int i) { return i >= q_first && i < q_last; }))
        send_ids_.push_back(j);
    }
    p.send_count = static_cast<int>(send_ids_.size()) - p.send_first;
  }
  send_values_.assign(3 * send_ids_.size(), 0.0);
}

void Halo::Exchange(const double* local) {
  ExchangeWith([&](int j, int a) { return local[static_cast<size_t>(n_) * static_cast<size_t>(j - first_) + static_cast<size_t>(a)]; });
}

// Vehicle k of the block, component a, in block layout: (k / W) n W + a W + k mod W.
void Halo::ExchangeBlocks(const double* soa) {
  constexpr int kW = kSwarmBlockLanes;
  ExchangeWith([&](int j, int a) {
    const int k = j - first_;
    return soa[(static_cast<size_t>(k / kW) * static_cast<size_t>(n_) + static_cast<size_t>(a)) * kW +
               static_cast<size_t>(k % kW)];
  });
}

template <class Pack>
void Halo::ExchangeWith(Pack pack) {
  const double start = MPI_Wtime(), cpu_start = ThreadCpuSeconds();
  MPI_Request* req = requests_.data();
  for (const Peer& p : peers_)
    Check(MPI_Irecv(values_.data() + 3 * p.recv_first, 3 * p.recv_count, MPI_DOUBLE, p.rank,
                    kTag, comm_, req++),
          "MPI_Irecv");
  for (size_t e = 0; e < send_ids_.size(); ++e)
    for (int a = 0; a < 3; ++a) send_values_[3 * e + static_cast<size_t>(a)] = pack(send_ids_[e], a);
  for (const Peer& p : peers_)
    Check(MPI_Isend(send_values_.data() + 3 * p.send_first, 3 * p.send_count, MPI_DOUBLE, p.rank,
                    kTag, comm_, req++),
          "MPI_Isend");
  Check(MPI_Waitall(static_cast<int>(requests_.size()), requests_.data(), MPI_STATUSES_IGNORE),
        "MPI_Waitall");
  seconds_ += MPI_Wtime() - start;
  cpu_seconds_ += ThreadCpuSeconds() - cpu_start;
  ++exchanges_;
}

const double* Halo::Position(int j, const double* local) const {
  if (j >= first_ && j < last_) return local + static_cast<size_t>(n_) * static_cast<size_t>(j - first_);
  const auto at = std::lower_bound(ids_.begin(), ids_.end(), j);
  return values_.data() + 3 * static_cast<size_t>(at - ids_.begin());
}

}  // namespace quadmr::distributed
