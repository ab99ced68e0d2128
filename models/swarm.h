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

#include <array>
#include <mutex>
#include <string>
#include <vector>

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
};

inline constexpr int kMaxSwarmVehicles = 1000000;
inline constexpr int kMaxDenseVehicles = 400;  // dense Jacobian forms only up to here

// Empty when the parameters are admissible, else a one-line message naming the field
// ("params.K: must be an even whole number >= 0 (got 3)").
std::string CheckSwarmParams(double N, double K, double k_c, double d);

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

class Swarm final : public OdeSystem<kDynamic> {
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

 private:
  void BuildNeighbours();
  void RequireDenseSize(const char* what) const;
  // The pattern and its slot tables, built at the first Jacobian request: explicit
  // methods never pay for them (at N = 1e6 they are about 1 GB).
  const SparsityPattern& Pattern() const;
  void BuildPattern() const;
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
  mutable std::once_flag pattern_once_;
  mutable SparsityPattern pattern_;
  // Slot of own-block entry (r, c) of vehicle i at own_slots_[n^2 i + n r + c] (-1: not
  // structural); of neighbour entry m (in nbr_ order), row r, position column c at
  // nbr_slots_[3 n m + 3 r + c].
  mutable std::vector<int> own_slots_, nbr_slots_;
};

}  // namespace quadmr
