#pragma once
// Internal to models/swarm_batched.cc: the arguments of the vector kernels (compiled
// once per instruction set by Highway, chosen at run time).

#include <cstddef>

#include "core/ode_system.h"
#include "models/quadrotor.h"
#include "models/quadrotor_rotors.h"

namespace quadmr::batched {

inline constexpr int kLanes = 8;  // W: vehicles per block (one AVX-512 vector of doubles)

// Rows of the per-vehicle work arrays (row r of vehicle v at rows[r * stride + v], v in
// block order b W + l): the vehicle references and the held terms of SPEC 1.5.
enum Row : int {
  kRefX = 0, kRefY, kRefZ, kRefPsi,               // kRefPsi: read with psi_row only
  kSphi, kCphi, kSth, kCth, kSpsi, kCpsi, kTth,   // trig
  kU1, kAccX, kAccY, kAccZ,                       // thrust command, its acceleration
  kPhiD, kThetaD,                                 // tilt commands
  kWr1, kWr2, kWr3, kWr4,                         // the rotors' wrench u1..u4
  kWc1, kWc2, kWc3, kWc4,                         // w_i,cmd
  kDist,                                          // the fleet's disturbance (SPEC 1.8)
  kRows
};

// What a held evaluator keeps (each where all its inputs are held; see swarm_batched.cc).
struct HeldTerms {
  bool trig = false, thrust = false, accel = false, tilt = false, wrench = false,
       commands = false;
};

struct KernelArgs {
  const double* y = nullptr;  // block layout
  double* f = nullptr;        // block layout
  double* rows = nullptr;     // kRows x stride: references (read) and held terms
  std::size_t stride = 0;     // blocks x kLanes
  int blocks = 0;
  int n = 12;                 // 12 or 16
  ComponentMask which = 0;
  double psi_r = 0.0;
  // SPEC 1.8: psi_r per vehicle (row ref + 3, kRefPsi) instead of psi_r, and the
  // disturbance row kDist added to vx', vy', vz'.  Both off: the swarm of 1.7 bit for bit.
  bool psi_row = false, disturbance = false;
  HeldTerms use;              // Evaluate: the held terms to reuse; Hold: those to compute
  Airframe af;
  CascadeGains k;
  RotorParams rp;
  double mixer[4][4] = {};    // MixerMatrix(rp), row-major
  // Fused stage update (core/batched_system.h, StageUpdate) instead of storing f.
  bool fused = false, first = false;
  const double* base = nullptr;
  double* acc = nullptr;
  double* stage = nullptr;
  double a_coef = 0.0, c_coef = 0.0;
};

}  // namespace quadmr::batched
