#pragma once
// The swarm of SPEC 1.7: N vehicles, each the closed loop of eq. (1) + the cascade
// controller of SPEC 1.2 (ClosedLoopQuadrotor, called per vehicle, not copied) or, with
// `params.vehicle = "rotors"`, of SPEC 1.6 (ClosedLoopQuadrotorRotors), in one flat
// vehicle-major state (vehicle i holds entries n i ... n i + n - 1, n = 12 or 16, named
// `x.i, y.i, ..., r.i` and `w1.i, ..., w4.i`), coupled through a ring-graph formation
// reference:
//
//   offset      o_i = d (i mod W, floor(i / W), 0),  W = ceil(sqrt N)
//   neighbours  N(i) = {i +- 1, ..., i +- K/2} mod N, without i and without repeats
//   reference   s_r,i = c(t) + o_i + k_c sum_{j in N(i)} ((s_j - o_j) - (s_i - o_i)),
//               psi_r,i = the scenario's psi_r,
//
// c(t) the scenario's position reference.  The Jacobian is sparse: vehicle i's own
// n x n block (the single vehicle's closed-loop Jacobian J_i at reference s_r,i,
// its position columns scaled by 1 + k_c |N(i)|) and, for each neighbour j, the n x 3
// block -k_c J_i(:, x..z) in j's position columns (s enters f_i only through s_r - s,
// so df_i/ds_r = -J_i(:, x..z)).  It is supplied as a CSC pattern with values; the
// dense forms exist for small N (tests, the dense linear solver).
//
// The fleet of SPEC 1.8 (`params.active` > 0; 0 is the swarm above, bit for bit): a
// seeded set of ceil(active N) vehicles flies the scenario's manoeuvre from its slot,
// each from its own start time t_i; the rest hover at their slots.  Vehicle i's
// reference is that of 1.7 with c(t) replaced by its own c_i(t):
//   c_i(t) = c(t0 + t - t_i)  (x, y, z and psi)  for an active vehicle at t >= t_i,
//   c_i(t) = (0, 0, 0), psi 0                    otherwise (its slot, in hover),
// so the coupling term still reaches every vehicle; and every vehicle's vx', vy', vz'
// get the disturbance
//   d_i(t) = 0.05 sum_{k=1..3} sin(w_k t + phi_ik),  w = (0.7, 1.9, 3.1) rad/s,
// evaluated as 0.05 sum_k (sin(w_k t) cos phi_ik + cos(w_k t) sin phi_ik) (the trig of
// w_k t once per call, not per vehicle; the same expression on both paths).  One phase
// per vehicle and k, the same d_i on the three axes (SPEC 1.8 as written).  The
// initial state: every vehicle at its slot in hover.  The seeded draws (FleetDraws):
// one splitmix64 stream (Steele, Lea, Flood 2014; the generator of Java's
// SplittableRandom) started at `seed`, u = (z >> 11) 2^-53 in [0, 1), read in this
// order: a Fisher-Yates shuffle of 0..N-1 (i = N-1 down to 1, swap i with
// floor(u (i + 1))), whose first ceil(active N) entries are the active set; then t_i =
// t0 + u T/2 for the active vehicles in that order; then phi_ik = 2 pi u for i = 0..N-1,
// k = 1..3.  Integer and IEEE double arithmetic only: the same on every machine.

#include <array>
#include <cstdint>
#include <mutex>
#include <string>
#include <vector>

#include "core/batched_system.h"
#include "core/ode_system.h"
#include "models/quadrotor.h"
#include "models/quadrotor_rotors.h"

namespace quadmr {

// The vehicle of SPEC 1.7: the 12-state closed loop (1.1 + 1.2) or the 16-state one
// with rotors (1.6).
enum class SwarmVehicle { kQuadrotor, kRotors };

struct SwarmParams {
  int N = 16;         // vehicles
  int K = 2;          // ring neighbours (even)
  double k_c = 0.2;   // formation coupling gain
  double d = 2.0;     // m, formation spacing
  SwarmVehicle vehicle = SwarmVehicle::kQuadrotor;
  RotorParams rotors{};  // the vehicle's rotors (vehicle == kRotors only)
  // SPEC 1.8: the active fraction (0: the swarm of 1.7), the seed of its draws, and the
  // scenario's start t0 and span T (needed when active > 0: t_i in [t0, t0 + T/2]).
  double active = 0.0;
  double seed = 1.0;  // a whole number in [0, 2^53)
  double t0 = 0.0, span = 0.0;
};

// Empty when the fleet parameters are admissible, else a one-line message naming the
// field ("params.active: must be in [0, 1] (got 2)").
std::string CheckFleetParams(double active, double seed);

// The seeded draws of SPEC 1.8 (the generator above): the permutation, the start times
// of its first `active_count` entries, and the phases phi_ik (3 per vehicle).
struct FleetDraws {
  std::vector<int> permutation;
  std::vector<double> start;   // t_i of permutation[0 .. active_count)
  std::vector<double> phase;   // phi_ik at 3 i + k
};
// One output of splitmix64, advancing `state`.
std::uint64_t SplitMix64Next(std::uint64_t& state);
FleetDraws DrawFleet(int N, int active_count, std::uint64_t seed, double t0, double span);
// ceil(active N), with active N rounded to whole numbers first where it is within 1e-9
// of one (0.1 * 1000 is 100.00000000000001 in doubles).
int FleetActiveCount(double active, int N);

inline constexpr int kMaxSwarmVehicles = 1000000;
inline constexpr int kMaxDenseVehicles = 400;  // dense Jacobian forms only up to here

// Empty when the parameters are admissible, else a one-line message naming the field
// ("params.K: must be an even whole number >= 0 (got 3)").
std::string CheckSwarmParams(double N, double K, double k_c, double d);

// The pieces of SPEC 1.7 by vehicle index, for a swarm held in parts (a rank's block in
// the distributed swarm, SPEC 6.4; distributed/block_swarm.h): the Swarm builds its
// tables from these, so both give the same numbers bit for bit.
// W = ceil(sqrt N), in integers.
int SwarmGridWidth(int N);
// o_i = d (i mod W, floor(i / W), 0).
std::array<double, 3> SwarmSlotOffset(double d, int width, int i);
// N(i) = {i +- 1, ..., i +- K/2} mod N without i and repeats, ascending.
std::vector<int> RingNeighbours(int i, int N, int K);

// The state names of a swarm of n vehicles: "x.0", ..., "r.0", "x.1", ... (with rotors
// "x.0", ..., "r.0", "w1.0", ..., "w4.0", "x.1", ...).
std::vector<std::string> SwarmStateNames(int vehicles,
                                         SwarmVehicle vehicle = SwarmVehicle::kQuadrotor);

// The summary row of SPEC 1.7 at one time.
struct SwarmSummary {
  double cx, cy, cz;        // centroid of the positions
  double formation_error;   // max_i |s_i - o_i - c(t)|
  double max_abs_phi, max_abs_theta;
};

// It also offers the batched path (core/batched_system.h, models/swarm_batched.cc): all
// vehicles at once in blocks of 8, sin, cos and tanh through Highway, dispatched at run
// time; the scalar Evaluate above stays the reference.
class Swarm final : public OdeSystem<kDynamic>, public BatchedSystem {
 public:
  // `reference` gives c(t) (its position) and psi_r.  Throws InputError on bad params.
  Swarm(const Airframe& af, const CascadeGains& gains, const Reference& reference,
        const SwarmParams& params);

  int dim() const override { return n_ * params_.N; }
  void Evaluate(double t, const State& y, const ComponentSet& which,
                State& dydt) const override;
  // Dense forms, scattered from the sparse values: small N only (n^2 doubles).
  void EvaluateJacobian(double t, const State& y, Jacobian& jac) const override;
  Eigen::Matrix<bool, kDynamic, kDynamic> JacobianPattern() const override;

  bool has_sparse_jacobian() const override { return true; }
  SparsityPattern JacobianSparsity() const override { return Pattern(); }
  void EvaluateJacobianValues(double t, const State& y, double* values) const override;
  int jacobian_block_size() const override { return n_; }
  std::string CheckState(double t, const State& y) const override;

  int vehicles() const { return params_.N; }
  int vehicle_dim() const { return n_; }  // n: 12, or 16 with rotors
  const SwarmParams& params() const { return params_; }
  // Neighbours of vehicle i, in increasing index order.
  std::vector<int> Neighbours(int i) const;
  std::array<double, 3> Offset(int i) const;
  // The initial state of SPEC 1.7.
  State InitialState() const;
  // Vehicle i's reference at (t, y).
  Reference::Value VehicleReference(double t, const State& y, int i) const;
  // The same with c(t) given (the RHS computes it once for all vehicles).
  Reference::Value VehicleReference(const Reference::Value& c, const State& y, int i) const;
  SwarmSummary Summarise(double t, const State& y) const;

  // --- The fleet of SPEC 1.8 (all trivial when active = 0).
  bool fleet() const { return params_.active > 0.0; }
  // The active vehicles in increasing index order, and vehicle i's start time (+inf
  // for a calm one).
  const std::vector<int>& active_vehicles() const { return active_; }
  double StartTime(int i) const;
  // c_i(t) above (c = c(t), the scenario's reference at t; returned as is without a fleet).
  Reference::Value VehicleC(double t, const Reference::Value& c, int i) const;
  // sin and cos of w_k t, the per-call part of the disturbance.
  struct DisturbanceClock {
    double s[3], c[3];
  };
  static DisturbanceClock ClockAt(double t);
  // d_i(t) from the clock (0 without a fleet).
  double Disturbance(const DisturbanceClock& clock, int i) const;

  // --- The per-vehicle pieces on a state held elsewhere (a rank's block and its halo in
  // the distributed swarm, SPEC 6.4); Evaluate, the Jacobian values, CheckState and
  // Summarise run the same ones, so both give the same numbers bit for bit.
  const Reference& reference() const { return reference_; }
  // Vehicle i's reference given c(t), with `position_of(j)` -> a pointer to vehicle j's
  // x, y, z (called for i and its neighbours only).
  template <class PositionOf>
  Reference::Value VehicleReferenceWith(const Reference::Value& c, int i,
                                        PositionOf position_of) const;
  // f_i = every component of one vehicle's closed loop at state y_i and reference r
  // (VehicleReference's value); y_i and f_i hold vehicle_dim() doubles.
  void EvaluateVehicleAt(const Reference::Value& r, const double* yi, double* fi) const;
  // J_i, the single vehicle's n x n closed-loop Jacobian at (r, y_i), column-major and
  // unscaled (the swarm's own block scales its position columns by OwnPositionScale).
  void VehicleJacobianAt(const Reference::Value& r, const double* yi, double* J) const;
  // 1 + k_c |N(i)|: the factor of the position columns of vehicle i's own Jacobian block.
  double OwnPositionScale(int i) const;
  // "" or why vehicle i's state y_i (vehicle_dim() doubles) is not admissible.
  std::string CheckVehicle(double t, const double* yi) const;
  // Summarise over vehicles [first, last) of a block whose vehicle `first` starts at
  // y_block[0], before the centroid's division by N: cx, cy, cz are sums.
  // In a fleet the formation error is |s_i - o_i - c_i(t)| (VehicleC).
  SwarmSummary SummariseVehicles(double t, const Reference::Value& c, const double* y_block, int first,
                                 int last) const;

  // --- The same per-vehicle formulas on data held elsewhere (distributed/block_swarm.h).
  // s_r,i from c (c_i(t) in a fleet): neighbours nbr[0 .. count), ascending; offset_of(j)
  // and position_of(j) give o_j and s_j (anything indexable by 0, 1, 2).
  template <class OffsetOf, class PositionOf>
  static Reference::Value FormationReference(const Reference::Value& c, double k_c, int i,
                                             const int* nbr, int count, OffsetOf offset_of,
                                             PositionOf position_of);
  // c_i(t) of an active vehicle with start time ti (+inf: calm) in a scenario from t0.
  static Reference::Value FleetC(const Reference& reference, double t0, double ti, double t);
  // d_i(t) from the clock and vehicle i's cos phi_ik, sin phi_ik (3 each).
  static double DisturbanceFrom(const DisturbanceClock& clock, const double* cos_phase,
                                const double* sin_phase);
  // Vehicle i's state y_i (n doubles) at its slot o_i (SPEC 1.7, or 1.8's hover at the slot).
  static void InitialVehicleState(bool fleet, int n, double hover_rotor_speed,
                                  const std::array<double, 3>& o, int i, double* yi);
  // Vehicle y_i (slot o_i, reference c_i) into the sums and maxima of the summary.
  static void AddToSummary(const double* yi, const std::array<double, 3>& o,
                           const Reference::Value& c, SwarmSummary& s);

  // --- The batched path (core/batched_system.h; models/swarm_batched.cc).
  int batch_items() const override { return params_.N; }
  int item_dim() const override { return n_; }
  int lanes() const override;
  void ToBlocks(const double* flat, double* soa) const override;
  void FromBlocks(const double* soa, double* flat) const override;
  std::unique_ptr<BatchedEvaluator> MakeBatchedEvaluator(ComponentMask held) const override;
  bool QuickCheckBlocks(const double* soa) const override;
  std::string batched_path() const override;
  // s_r,i of every vehicle from a state in block layout, into rows x, y, z of
  // `ref_rows` (row a of vehicle i at ref_rows[a stride + i]; padding gets vehicle 0's);
  // `scratch`: unused since s_j - o_j is read where a sum needs it (kept for the callers).
  // In a fleet (SPEC 1.8) c is replaced by VehicleC(t, c, i) and a fourth row gets
  // vehicle i's psi_r.
  void BlockReferences(double t, const Reference::Value& c, const double* soa, double* ref_rows,
                       std::size_t stride, std::vector<double>& scratch) const;
  // d_i(t) of items[0 .. count) (nullptr: vehicles 0 .. count) into row, padded to stride.
  void DisturbanceRow(double t, const int* items, int count, double* row, std::size_t stride) const;
  // mr-fleet's view (core/batched_system.h): the ring, coupled through x, y, z whose
  // derivatives are vx, vy, vz; the gathered evaluation of a subset of the vehicles.
  const ItemCoupling* item_coupling() const override { return &coupling_; }
  std::unique_ptr<GatheredEvaluator> MakeGatheredEvaluator() const override;
  const Airframe& airframe() const { return airframe_; }
  const CascadeGains& gains() const { return gains_; }

 private:
  void BuildNeighbours();
  void RequireDenseSize(const char* what) const;
  // The pattern and its slot tables, built at the first Jacobian request: explicit
  // methods never pay for them (at N = 1e6 they are about 1 GB).
  const SparsityPattern& Pattern() const;
  void BuildPattern() const;
  void BuildFleet();
  // The per-vehicle loops, on the vehicle's closed loop V (ClosedLoopQuadrotor or
  // ClosedLoopQuadrotorRotors) with vehicle i's reference handed to V::EvaluateAt.
  template <class V>
  void EvaluateVehicles(const V& vehicle, double t, const State& y, const ComponentSet& which,
                        State& dydt) const;
  template <class V>
  void JacobianValuesOfVehicles(const V& vehicle, double t, const State& y,
                                double* values) const;
  // Vehicle i's Jacobian J_i scattered: own block (position columns scaled), -k_c J_i
  // in each neighbour's position columns.
  void ScatterVehicleJacobian(int i, const double* J, double* values) const;

  Airframe airframe_;
  CascadeGains gains_;
  Reference reference_;
  SwarmParams params_;
  int n_;  // states per vehicle
  // One vehicle, built once; its own reference is unused (EvaluateAt gets vehicle i's).
  ClosedLoopQuadrotor quad_;
  ClosedLoopQuadrotorRotors rotor_quad_;
  std::vector<double> offsets_;       // o_i, three per vehicle
  std::vector<int> nbr_start_, nbr_;  // neighbours of i: nbr_[nbr_start_[i] .. nbr_start_[i+1])
  // SPEC 1.8: the active set, t_i per vehicle (+inf: calm), cos and sin of phi_ik.
  std::vector<int> active_;
  std::vector<double> start_, cos_phase_, sin_phase_;
  ItemCoupling coupling_;
  mutable std::once_flag pattern_once_;
  mutable SparsityPattern pattern_;
  // Slot of own-block entry (r, c) of vehicle i at own_slots_[n^2 i + n r + c] (-1: not
  // structural); of neighbour entry m (in nbr_ order), row r, position column c at
  // nbr_slots_[3 n m + 3 r + c].
  mutable std::vector<int> own_slots_, nbr_slots_;
};

// s_r,i = c(t) + o_i + k_c sum_{j in N(i)} ((s_j - o_j) - (s_i - o_i))
template <class OffsetOf, class PositionOf>
Reference::Value Swarm::FormationReference(const Reference::Value& c, double k_c, int i,
                                           const int* nbr, int count, OffsetOf offset_of,
                                           PositionOf position_of) {
  Reference::Value ref = c;
  const auto oi = offset_of(i);
  const auto si = position_of(i);
  double sum[3] = {0, 0, 0};
  for (int m = 0; m < count; ++m) {
    const int j = nbr[m];
    const auto oj = offset_of(j);
    const auto sj = position_of(j);
    for (int a = 0; a < 3; ++a) sum[a] += (sj[a] - oj[a]) - (si[a] - oi[a]);
  }
  ref.x += oi[0] + k_c * sum[0];
  ref.y += oi[1] + k_c * sum[1];
  ref.z += oi[2] + k_c * sum[2];
  return ref;
}

template <class PositionOf>
Reference::Value Swarm::VehicleReferenceWith(const Reference::Value& c, int i,
                                             PositionOf position_of) const {
  const int first = nbr_start_[static_cast<size_t>(i)];
  return FormationReference(
      c, params_.k_c, i, nbr_.data() + first, nbr_start_[static_cast<size_t>(i) + 1] - first,
      [this](int j) { return &offsets_[static_cast<size_t>(3 * j)]; }, position_of);
}

}  // namespace quadmr
