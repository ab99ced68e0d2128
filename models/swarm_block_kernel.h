#pragma once
// The batched closed-loop kernel of models/swarm_batched.cc (Highway, W = 8 vehicles per
// block) on vehicles whose references the caller computes: a rank's block of the
// distributed swarm (SPEC 6.4; distributed/block_swarm.h), whose references read the
// halo's positions, which the swarm's own evaluators cannot see.  The same kernel call
// as the swarm's batched evaluator, so a vehicle's derivative is the same bit for bit
// for the same state and reference (SIMD lanes are independent).

#include <cstddef>
#include <vector>

#include "core/batched_system.h"
#include "models/quadrotor.h"
#include "models/quadrotor_rotors.h"

namespace quadmr {

// W: vehicles per block of the layout (models/swarm_batched_kernel.h's kLanes).
inline constexpr int kSwarmBlockLanes = 8;

class SwarmBlockKernel {
 public:
  // `vehicles` vehicles of n = 12 or 16 states in block layout (core/batched_system.h).
  SwarmBlockKernel(const Airframe& af, const CascadeGains& gains, const RotorParams& rotors, int n,
                   int vehicles);
  int blocks() const { return blocks_; }
  std::size_t stride() const { return stride_; }  // blocks x W: a row's length
  // Row a of the references (0, 1, 2: x_r, y_r, z_r; 3: psi_r), vehicle k at [k]; the
  // caller fills the padding lanes too (with finite values).
  double* reference_row(int a);
  // d_i(t) of the fleet (SPEC 1.8), vehicle k at [k].
  double* disturbance_row();
  // Every component of every vehicle at y (block layout), applied as `update` says (the
  // fused Runge-Kutta stage update).  psi_row: psi_r from reference_row(3), else psi_r;
  // disturbance: disturbance_row() added to vx', vy', vz'.
  void EvaluateUpdate(const double* y, double psi_r, bool psi_row, bool disturbance,
                      const StageUpdate& update);

 private:
  Airframe af_;
  CascadeGains gains_;
  RotorParams rotors_;
  int n_, blocks_;
  std::size_t stride_;
  std::vector<double> rows_;
};

// Swarm::QuickCheckBlocks on `blocks` blocks of n-state vehicles: every entry within
// 1e8 (NaN fails) and phi, theta inside 1.5 rad.
bool QuickCheckSwarmBlocks(const double* soa, int blocks, int n);

}  // namespace quadmr
