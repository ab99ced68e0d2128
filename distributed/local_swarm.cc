#include "distributed/local_swarm.h"

#include <fmt/format.h>

namespace quadmr::distributed {

LocalSwarm::LocalSwarm(const BlockSwarm& swarm, const std::vector<int>& starts, int rank,
                       MPI_Comm comm)
    : swarm_(swarm), halo_(swarm, starts, rank, comm), n_(swarm.vehicle_dim()) {}

// As Swarm::Evaluate, vehicle by vehicle: c(t) once, then f_i = the closed loop of
// vehicle i at its reference s_r,i (which reads the neighbours' positions).
void LocalSwarm::Rhs(double t, const double* y, double* f) {
  halo_.Exchange(y);
  ++rhs_evals_;
  const Reference::Value c = swarm_.reference().At(t);
  const auto position_of = [this, y](int j) { return halo_.Position(j, y); };
  // The fleet of SPEC 1.8: c_i(t) per vehicle and the disturbance on vx', vy', vz', as
  // Swarm::Evaluate adds them (VehicleC returns c and Disturbance 0 without a fleet).
  const bool fleet = swarm_.fleet();
  const Swarm::DisturbanceClock clock = Swarm::ClockAt(t);
  for (int i = first(); i < last(); ++i) {
    const auto offset = static_cast<size_t>(n_) * static_cast<size_t>(i - first());
    swarm_.EvaluateVehicleAt(swarm_.VehicleReferenceWith(swarm_.VehicleC(t, c, i), i, position_of),
                             y + offset, f + offset);
    if (fleet)
      for (int s : {kVx, kVy, kVz}) f[offset + static_cast<size_t>(s)] += swarm_.Disturbance(clock, i);
  }
}

// As Swarm::EvaluateJacobianValues' own block: J_i at s_r,i, its position columns
// scaled by 1 + k_c |N(i)| (s_i enters s_r,i with -k_c |N(i)| and s_r - s_i).  J_i is
// column-major, so its position columns are its first 3 n entries.
void LocalSwarm::OwnBlocks(double t, const double* y, double* blocks) {
  halo_.Exchange(y);
  const Reference::Value c = swarm_.reference().At(t);
  const auto position_of = [this, y](int j) { return halo_.Position(j, y); };
  for (int i = first(); i < last(); ++i) {
    const auto offset = static_cast<size_t>(n_) * static_cast<size_t>(i - first());
    double* J = blocks + offset * static_cast<size_t>(n_);
    swarm_.VehicleJacobianAt(swarm_.VehicleReferenceWith(swarm_.VehicleC(t, c, i), i, position_of),
                             y + offset, J);
    const double scale = swarm_.OwnPositionScale(i);
    for (int k = 0; k < 3 * n_; ++k) J[k] *= scale;
  }
}

std::string LocalSwarm::CheckState(const double* y) const {
  const bool rotors = n_ == kRotorsDim;
  for (int i = first(); i < last(); ++i) {
    const auto offset = static_cast<size_t>(n_) * static_cast<size_t>(i - first());
    // The time is unused by the vehicles' checks; the caller reports it.
    std::string reason = swarm_.CheckVehicle(0.0, y + offset);
    if (reason.empty()) continue;
    // The state is this vehicle's (the failing one).
    std::string state;
    for (int k = 0; k < n_; ++k) {
      const auto name = rotors ? kRotorsStateNames[static_cast<size_t>(k)]
                               : kQuadrotorStateNames[static_cast<size_t>(k)];
      state += fmt::format("{}{}.{}={:.6g}", k ? " " : "", name, i, y[offset + static_cast<size_t>(k)]);
    }
    return fmt::format("vehicle {}: {}; state: {}", i, reason, state);
  }
  return {};
}

SwarmSummary LocalSwarm::Summary(double t, const double* y) const {
  return swarm_.Summarise(t, swarm_.reference().At(t), y);
}

}  // namespace quadmr::distributed
