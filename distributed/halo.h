#pragma once
// The halo of one rank's block of a distributed swarm (SPEC 6.4): the x, y, z of the
// vehicles in other ranks' blocks that a local vehicle's ring neighbourhood reaches,
// exchanged with nonblocking point-to-point messages before every RHS evaluation.
//
// Rank r owns vehicles [N r / P, N (r + 1) / P).  The ring is symmetric (j in N(i) iff
// i in N(j)), so rank q needs my vehicle j exactly when a neighbour of j lies in q's
// block; both sides list those vehicles in increasing index order, so a message is
// the bare positions, 3 doubles per vehicle, without indices.  Per exchange a rank
// sends and receives at most K vehicles' positions per neighbouring rank (K/2 at
// each end of its block), independent of N.

#include <mpi.h>

#include <vector>

#include "distributed/block_swarm.h"

namespace quadmr::distributed {

// This thread's CPU time (CLOCK_THREAD_CPUTIME_ID): on a shared machine a rank's
// compute, unlike its wall time, does not grow while the rank waits to be scheduled.
double ThreadCpuSeconds();

// First vehicle of each rank's block and N at the end: starts[r] = N r / P.
std::vector<int> BlockStarts(int vehicles, int ranks);

class Halo {
 public:
  // The halo of `block` (its halo_ids), the blocks starting at `starts`.
  Halo(const BlockSwarm& block, const std::vector<int>& starts, int rank, MPI_Comm comm);
  Halo(const Halo&) = delete;
  Halo& operator=(const Halo&) = delete;

  // Posts the receives, packs and sends this rank's positions, waits for all
  // (`local` holds the block's states, vehicle_dim() per vehicle).  Timed with MPI_Wtime.
  void Exchange(const double* local);
  // The same from the block in block layout (core/batched_system.h, W vehicles per block).
  void ExchangeBlocks(const double* soa);
  // x, y, z of halo vehicle h (halo_ids' order).
  const double* HaloPosition(int h) const { return values_.data() + 3 * static_cast<size_t>(h); }
  // Bytes this rank sends per exchange (the positions; MPI's envelopes not counted).
  long bytes_sent() const { return static_cast<long>(sizeof(double) * send_values_.size()); }
  // Vehicle j's x, y, z: from `local` when j is in the block, else from the halo
  // (j must be a neighbour of a local vehicle).
  const double* Position(int j, const double* local) const;

  int first() const { return first_; }
  int last() const { return last_; }
  int vehicles() const { return static_cast<int>(ids_.size()); }
  int peers() const { return static_cast<int>(peers_.size()); }
  long exchanges() const { return exchanges_; }
  double seconds() const { return seconds_; }
  double cpu_seconds() const { return cpu_seconds_; }
  void ResetTiming() {
    exchanges_ = 0;
    seconds_ = 0.0;
    cpu_seconds_ = 0.0;
  }

 private:
  struct Peer {
    int rank;
    int recv_first, recv_count;  // in ids_ / values_
    int send_first, send_count;  // in send_ids_ / send_values_
  };
  void BuildSendLists(const BlockSwarm& block, const std::vector<int>& starts);
  // Packs send_values_ (pos(e, a): the a-th position of send_ids_[e]), then exchanges.
  template <class Pack>
  void ExchangeWith(Pack pack);

  MPI_Comm comm_;
  int n_;  // states per vehicle: the stride of `local`
  int first_, last_;
  std::vector<int> ids_;          // halo vehicles, ascending
  std::vector<double> values_;    // their x, y, z
  std::vector<int> send_ids_;     // local vehicles each peer needs, peer after peer
  std::vector<double> send_values_;
  std::vector<Peer> peers_;
  std::vector<MPI_Request> requests_;
  long exchanges_ = 0;
  double seconds_ = 0.0;
  double cpu_seconds_ = 0.0;  // includes OpenMPI's busy wait for the messages
};

}  // namespace quadmr::distributed
