#pragma once
// `quadmr simulate --set model=swarm` under mpirun -np P > 1 (SPEC 6.4): the vehicles
// in contiguous blocks (rank r owns [N r / P, N (r + 1) / P)) on N_Vector_Parallel,
// the neighbours' positions exchanged before every RHS evaluation (distributed/halo.h),
// integrated by rk4 (with integrator.path = batched on the swarm's vector kernels),
// arkode-erk or cvode + gmres + block Jacobi (distributed/steppers.h).  Each rank
// builds only its block (distributed/block_swarm.h): its vehicles' states, slots,
// neighbour lists and fleet data and the halo's ids, never the whole swarm (issue 34).
// Rank 0 receives what the output grid needs: every state (a gather per output row)
// or the summary of SPEC 1.7 (sums and maxima reduced over the ranks).
//
// Agreement with the serial run: rk4 (and arkode-erk with h) to 1e-12 relative (the
// same arithmetic per entry; only the centroid's sum runs in another order);
// adaptive runs within their tolerance (global norms sum in another order, and the
// preconditioner blocks keep the round-off entries the serial pattern drops).

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "methods/integrate.h"
#include "methods/integrator_registry.h"
#include "distributed/block_swarm.h"

namespace quadmr::distributed {

// The integrators that run distributed: arkode-erk, cvode, rk4.
std::vector<std::string> DistributedIntegratorNames();

// InputError, one line naming the field and the valid choices, unless `options` run
// distributed (cvode only with linear_solver = gmres) and every rank gets a vehicle.
// Validates the integrator's own options too.  The macro step (rk4, arkode-erk with
// h) for the output grid, else nullopt.
std::optional<double> CheckDistributable(const IntegratorOptions& options, int vehicles,
                                         int ranks);

enum class Rows { kStates, kSummary };

struct DistributedStats {
  long steps = 0;
  long rhs_evals = 0;         // of the local block, the same count on every rank
  long error_test_fails = 0;
  long prec_setups = 0;
  long linear_iterations = 0;
  long nonlinear_iterations = 0;
  long exchanges = 0;         // halo exchanges per rank
  int halo_vehicles = 0;      // max over ranks
  double wall_time_s = 0.0;   // max over ranks of the time in the integrator
  double exchange_s = 0.0;    // max over ranks of the time in the halo exchange
  double exchange_s_min = 0.0;
  // CPU time of the integrating thread outside the halo exchange, max over ranks: the
  // compute (with cvode also the busy wait in the global reductions).
  double compute_cpu_s = 0.0;
  // The block each rank holds (on rank 0: one entry per rank): its state's doubles and
  // the vehicles it keeps per-vehicle data of (its own and the halo's).
  std::vector<long> rank_states, rank_held_vehicles;
  long halo_bytes_per_exchange = 0;  // sent, summed over the ranks
  double setup_s = 0.0;              // max over ranks: the block, the halo, the stepper
  double peak_rss_mb = 0.0, peak_rss_mb_min = 0.0;  // max and min over ranks (getrusage)
};

struct DistributedRun {
  std::string integrator;
  bool ok = true;
  std::string reason;        // on failure: "t = ..., vehicle i: ..." (every rank)
  std::vector<double> t;     // on rank 0: the output times reached; elsewhere empty
  Eigen::MatrixXd rows;      // on rank 0: states (n N columns, n = 12 or 16) or the 6 summary columns
  DistributedStats stats;
};

// Whether simulate with model = swarm runs distributed: under mpirun with P > 1 ranks,
// or with P = 1 when QUADMR_DISTRIBUTED_SWARM=1 is set (the weak-scaling baseline of
// bench/README: the same code, without peers).
bool RunsDistributed(int ranks);

// Rank 0's value on every rank (MPI_Bcast): for an outcome only rank 0 knows.
int BroadcastFromRoot(int value);

// Collective: every rank calls it with the same arguments; each builds its own block
// and its initial state (SPEC 1.7 / 1.8).
DistributedRun RunDistributedSwarm(const SwarmSetup& setup, const IntegratorOptions& options,
                                   const OutputGrid& grid, Rows rows);

}  // namespace quadmr::distributed
