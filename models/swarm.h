#pragma once
// The swarm of SPEC 1.7: N vehicles, each the closed loop of eq. (1) + the cascade
// controller of SPEC 1.2 (ClosedLoopQuadrotor, called per vehicle, not copied), in one
// flat vehicle-major state (vehicle i holds entries 12 i ... 12 i + 11, named
// `x.i, y.i, ..., r.i`), coupled through a ring-graph formation reference:
//
//   offset      o_i = d (i mod W, floor(i / W), 0),  W = ceil(sqrt N)
//   neighbours  N(i) = {i +- 1, ..., i +- K/2} mod N, without i and without repeats
//   reference   s_r,i = c(t) + o_i + k_c sum_{j in N(i)} ((s_j - o_j) - (s_i - o_i)),
//               psi_r,i = the scenario's psi_r,
//
// c(t) the scenario's position reference.  The Jacobian is sparse: vehicle i's own
// 12 x 12 block (the single vehicle's closed-loop Jacobian J_i at reference s_r,i,
// its position columns scaled by 1 + k_c |N(i)|) and, for each neighbour j, the 12 x 3
// block -k_c J_i(:, x..z) in j's position columns (s enters f_i only through s_r - s,
// so df_i/ds_r = -J_i(:, x..z)).  It is supplied as a CSC pattern with values; the
// dense forms exist for small N (tests, the dense linear solver).

#include <array>
#include <mutex>
#include <string>
#include <vector>

#include "core/ode_system.h"
#include "models/quadrotor.h"

namespace quadmr {

struct SwarmParams {
  int N = 16;         // vehicles
  int K = 2;          // ring neighbours (even)
  double k_c = 0.2;   // formation coupling gain
  double d = 2.0;     // m, formation spacing
};

inline constexpr int kMaxSwarmVehicles = 1000000;
inline constexpr int kMaxDenseVehicles = 400;  // dense Jacobian forms only up to here

// Empty when the parameters are admissible, else a one-line message naming the field
// ("params.K: must be an even whole number >= 0 (got 3)").
std::string CheckSwarmParams(double N, double K, double k_c, double d);

// The state names of a swarm of n vehicles: "x.0", ..., "r.0", "x.1", ...
std::vector<std::string> SwarmStateNames(int vehicles);

// The summary row of SPEC 1.7 at one time.
struct SwarmSummary {
  double cx, cy, cz;        // centroid of the positions
  double formation_error;   // max_i |s_i - o_i - c(t)|
  double max_abs_phi, max_abs_theta;
};

class Swarm final : public OdeSystem<kDynamic> {
 public:
  static constexpr int kVehicleDim = kQuadrotorDim;

  // `reference` gives c(t) (its position) and psi_r.  Throws InputError on bad params.
  Swarm(const Airframe& af, const CascadeGains& gains, const Reference& reference,
        const SwarmParams& params);

  int dim() const override { return kVehicleDim * params_.N; }
  void Evaluate(double t, const State& y, const ComponentSet& which,
                State& dydt) const override;
  // Dense forms, scattered from the sparse values: small N only (n^2 doubles).
  void EvaluateJacobian(double t, const State& y, Jacobian& jac) const override;
  Eigen::Matrix<bool, kDynamic, kDynamic> JacobianPattern() const override;

  bool has_sparse_jacobian() const override { return true; }
  SparsityPattern JacobianSparsity() const override { return Pattern(); }
  void EvaluateJacobianValues(double t, const State& y, double* values) const override;
  int jacobian_block_size() const override { return kVehicleDim; }
  std::string CheckState(double t, const State& y) const override;

  int vehicles() const { return params_.N; }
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

  // --- The per-vehicle pieces on a state held elsewhere (a rank's block and its halo in
  // the distributed swarm, SPEC 6.4); Evaluate and Summarise use the same ones.
  const Reference& reference() const { return reference_; }
  // Vehicle i's reference given c(t), with `position_of(j)` -> a pointer to vehicle j's
  // x, y, z (called for i and its neighbours only).
  template <class PositionOf>
  Reference::Value VehicleReferenceWith(const Reference::Value& c, int i,
                                        PositionOf position_of) const;
  // The single vehicle as ClosedLoopQuadrotor at its reference (VehicleReference's value).
  ClosedLoopQuadrotor VehicleAt(const Reference::Value& r) const;
  // 1 + k_c |N(i)|: the factor of the position columns of vehicle i's own Jacobian block.
  double OwnPositionScale(int i) const;
  // Summarise over vehicles [first, last) of a block whose vehicle `first` starts at
  // y_block[0], before the centroid's division by N: cx, cy, cz are sums.
  SwarmSummary SummariseVehicles(const Reference::Value& c, const double* y_block, int first,
                                 int last) const;

 private:
  void BuildNeighbours();
  void RequireDenseSize(const char* what) const;
  // The pattern and its slot tables, built at the first Jacobian request: explicit
  // methods never pay for them (at N = 1e6 they are about 1 GB).
  const SparsityPattern& Pattern() const;
  void BuildPattern() const;
  // The single vehicle i as ClosedLoopQuadrotor with its reference at y, given c(t).
  ClosedLoopQuadrotor Vehicle(const Reference::Value& c, const State& y, int i) const;

  Airframe airframe_;
  CascadeGains gains_;
  Reference reference_;
  SwarmParams params_;
  std::vector<double> offsets_;       // o_i, three per vehicle
  std::vector<int> nbr_start_, nbr_;  // neighbours of i: nbr_[nbr_start_[i] .. nbr_start_[i+1])
  mutable std::once_flag pattern_once_;
  mutable SparsityPattern pattern_;
  // Slot of own-block entry (r, c) of vehicle i at own_slots_[144 i + 12 r + c] (-1: not
  // structural); of neighbour entry m (in nbr_ order), row r, position column c at
  // nbr_slots_[36 m + 3 r + c].
  mutable std::vector<int> own_slots_, nbr_slots_;
};

// s_r,i = c(t) + o_i + k_c sum_{j in N(i)} ((s_j - o_j) - (s_i - o_i))
template <class PositionOf>
Reference::Value Swarm::VehicleReferenceWith(const Reference::Value& c, int i,
                                             PositionOf position_of) const {
  Reference::Value ref = c;
  const double* oi = &offsets_[static_cast<size_t>(3 * i)];
  const double* si = position_of(i);
  double sum[3] = {0, 0, 0};
  for (int m = nbr_start_[static_cast<size_t>(i)]; m < nbr_start_[static_cast<size_t>(i) + 1]; ++m) {
    const int j = nbr_[static_cast<size_t>(m)];
    const double* oj = &offsets_[static_cast<size_t>(3 * j)];
    const double* sj = position_of(j);
    for (int a = 0; a < 3; ++a) sum[a] += (sj[a] - oj[a]) - (si[a] - oi[a]);
  }
  ref.x += oi[0] + params_.k_c * sum[0];
  ref.y += oi[1] + params_.k_c * sum[1];
  ref.z += oi[2] + params_.k_c * sum[2];
  return ref;
}

}  // namespace quadmr
