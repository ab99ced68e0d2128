#pragma once
// One rank's block of the swarm: the right-hand side, the own Jacobian blocks, the
// state check and the summary of vehicles [first, last), each through the serial
// swarm's per-vehicle code (distributed/block_swarm.h: the block's data, the Swarm's
// formulas) with the neighbours' positions from the local block or the halo; n = 12 or
// 16 states per vehicle (SPEC 1.7).

#include <mpi.h>

#include <string>
#include <vector>

#include "distributed/halo.h"
#include "models/swarm.h"

namespace quadmr::distributed {

class LocalSwarm {
 public:
  LocalSwarm(const BlockSwarm& block, const std::vector<int>& starts, int rank, MPI_Comm comm);

  const BlockSwarm& swarm() const { return swarm_; }
  int first() const { return halo_.first(); }
  int last() const { return halo_.last(); }
  int vehicle_dim() const { return n_; }
  int local_dim() const { return n_ * (last() - first()); }
  Halo& halo() { return halo_; }
  const Halo& halo() const { return halo_; }

  // f = the RHS of the local vehicles at (t, y), y and f of local_dim(); exchanges the
  // halo first.  Counted in rhs_evals().
  void Rhs(double t, const double* y, double* f);
  // The own n x n blocks J_ii (position columns times 1 + k_c |N(i)|), column-major,
  // one after another; exchanges the halo first (the reference needs it).
  void OwnBlocks(double t, const double* y, double* blocks);
  // The first local vehicle whose state is not admissible ("vehicle i: ...; state:
  // x.i=... r.i=..."), or "".
  std::string CheckState(const double* y) const;
  // Sums and maxima of the summary over the local vehicles (SummariseVehicles).
  SwarmSummary Summary(double t, const double* y) const;
  long rhs_evals() const { return rhs_evals_; }
  // For a right-hand side evaluated elsewhere (the batched block, distributed/steppers.cc).
  void CountRhs() { ++rhs_evals_; }
  void ResetCounts() {
    rhs_evals_ = 0;
    halo_.ResetTiming();
  }

 private:
  const BlockSwarm& swarm_;
  Halo halo_;
  int n_;
  long rhs_evals_ = 0;
};

}  // namespace quadmr::distributed
