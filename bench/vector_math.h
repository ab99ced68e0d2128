#pragma once
// The lower bound of the swarm's batched RHS per vehicle (bench/README.md, "A lower
// bound for the batched swarm RHS"), from measured throughputs on this CPU:
//   bound = 3 t_sincos + 2 t_tanh + divisions t_div + other flops t_flop,
// t_* per element (per lane) at the dispatched Highway target, measured once in-process
// (the fastest of many batches); the operation counts are those of the 12-state
// vehicle's full RHS in models/swarm_batched.cc (and its reference), counted by hand.
#include <string>

namespace quadmr::bench {

// Per vehicle, full RHS, 12 states (models/swarm_batched.cc, EvaluateBlocks, and
// Swarm::BlockReferences with K = 2):
//   divisions: tan theta 1, u1 1, the tilt arguments 4 (/g, /A twice), u1/m 1,
//              psi' 1, p' q' r' 3                                              = 11
//   other:     reference 33 (2 neighbours x 3 axes x 4, then 3 x 3), thrust 7,
//              tilt 16, rate commands 12, thrust acceleration 12, eq. (1) 28    = 108
inline constexpr int kSwarmRhsDivisions = 11;
inline constexpr int kSwarmRhsOtherFlops = 108;

struct RhsBound {
  double sincos_ns = 0, tanh_ns = 0, div_ns = 0, flop_ns = 0;  // per element
  double math_ns = 0;   // 3 sincos + 2 tanh
  double total_ns = 0;  // the bound per vehicle
  std::string target;   // the Highway target measured
};
const RhsBound& SwarmRhsBound();
void RegisterVectorMathBenchmarks();

}  // namespace quadmr::bench
