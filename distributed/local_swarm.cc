#include "distributed/local_swarm.h"

#include <fmt/format.h>

namespace quadmr::distributed {

LocalSwarm::LocalSwarm(const Swarm& swarm, const std::vector<int>& starts, int rank,
                       MPI_Comm comm)
    : swarm_(swarm), halo_(swarm, starts, rank, comm), all_(ComponentSet::All(kN)) {}

// As Swarm::Evaluate, vehicle by vehicle: c(t) once, then f_i = the closed loop of
// vehicle i at its reference s_r,i (which reads the neighbours' positions).
void LocalSwarm::Rhs(double t, const double* y, double* f) {
  halo_.Exchange(y);
  ++rhs_evals_;
  const Reference::Value c = swarm_.reference().At(t);
  const auto position_of = [this, y](int j) { return halo_.Position(j, y); };
  for (int i = first(); i < last(); ++i) {
    const auto offset = static_cast<size_t>(kN) * static_cast<size_t>(i - first());
    const QuadState yi = Eigen::Map<const QuadState>(y + offset);
    QuadState fi = QuadState::Zero();
    swarm_.VehicleAt(swarm_.VehicleReferenceWith(c, i, position_of)).Evaluate(t, yi, all_, fi);
    Eigen::Map<QuadState>(f + offset) = fi;
  }
}

// As Swarm::EvaluateJacobianValues' own block: J_i at s_r,i, its position columns
// scaled by 1 + k_c |N(i)| (s_i enters s_r,i with -k_c |N(i)| and s_r - s_i).
void LocalSwarm::OwnBlocks(double t, const double* y, double* blocks) {
  halo_.Exchange(y);
  const Reference::Value c = swarm_.reference().At(t);
  const auto position_of = [this, y](int j) { return halo_.Position(j, y); };
  for (int i = first(); i < last(); ++i) {
    const auto offset = static_cast<size_t>(kN) * static_cast<size_t>(i - first());
    const QuadState yi = Eigen::Map<const QuadState>(y + offset);
    QuadJacobian J;
    swarm_.VehicleAt(swarm_.VehicleReferenceWith(c, i, position_of)).EvaluateJacobian(t, yi, J);
    J.leftCols<3>() *= swarm_.OwnPositionScale(i);
    Eigen::Map<QuadJacobian>(blocks + offset * kN) = J;
  }
}

std::string LocalSwarm::CheckState(const double* y) const {
  for (int i = first(); i < last(); ++i) {
    const auto offset = static_cast<size_t>(kN) * static_cast<size_t>(i - first());
    std::string reason =
        CheckQuadrotorState(Eigen::Map<const QuadState>(y + offset), /*closed_loop=*/true);
    if (reason.empty()) continue;
    // The time comes from the caller; the state is this vehicle's (the failing one).
    std::string state;
    for (int k = 0; k < kN; ++k)
      state += fmt::format("{}{}.{}={:.6g}", k ? " " : "", kQuadrotorStateNames[static_cast<size_t>(k)], i,
                           y[offset + static_cast<size_t>(k)]);
    return fmt::format("vehicle {}: {}; state: {}", i, reason, state);
  }
  return {};
}

SwarmSummary LocalSwarm::Summary(double t, const double* y) const {
  return swarm_.SummariseVehicles(swarm_.reference().At(t), y, first(), last());
}

}  // namespace quadmr::distributed
