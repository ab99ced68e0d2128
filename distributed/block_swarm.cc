#include "distributed/block_swarm.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/errors.h"

namespace quadmr::distributed {

namespace {
// The per-vehicle closed loop: the swarm's vehicle and rotors, one vehicle, no fleet.
SwarmParams OneVehicle(SwarmParams p) {
  p.N = 1;
  p.K = 0;
  p.active = 0.0;
  return p;
}
}  // namespace

BlockSwarm::BlockSwarm(const SwarmSetup& setup, int first, int last)
    : setup_(setup), params_(setup.params),
      vehicle_(setup.airframe, setup.gains, setup.reference, OneVehicle(setup.params)),
      first_(first), last_(last) {
  // The checks the whole Swarm's constructor makes (InputError on bad parameters).
  if (const std::string bad = CheckSwarmParams(params_.N, params_.K, params_.k_c, params_.d); !bad.empty())
    throw InputError(bad);
  if (const std::string bad = CheckFleetParams(params_.active, params_.seed); !bad.empty())
    throw InputError(bad);
  const int N = params_.N;
  nbr_start_.assign(1, 0);
  for (int i = first_; i < last_; ++i) {
    const std::vector<int> mine = RingNeighbours(i, N, params_.K);
    nbr_.insert(nbr_.end(), mine.begin(), mine.end());
    nbr_start_.push_back(static_cast<int>(nbr_.size()));
    for (int j : mine)
      if (j < first_ || j >= last_) halo_ids_.push_back(j);
  }
  std::sort(halo_ids_.begin(), halo_ids_.end());
  halo_ids_.erase(std::unique(halo_ids_.begin(), halo_ids_.end()), halo_ids_.end());
  const int width = SwarmGridWidth(N);
  offsets_.reserve(3 * static_cast<size_t>(held_vehicles()));
  const auto add_offset = [&](int j) {
    const std::array<double, 3> o = SwarmSlotOffset(params_.d, width, j);
    offsets_.insert(offsets_.end(), o.begin(), o.end());
  };
  for (int i = first_; i < last_; ++i) add_offset(i);
  for (int j : halo_ids_) add_offset(j);
  nbr_slot_.reserve(nbr_.size());
  for (int j : nbr_) nbr_slot_.push_back(SlotOf(j));
  if (!fleet()) return;
  // As Swarm::BuildFleet, kept for the local vehicles only.
  if (!std::isfinite(params_.span) || !(params_.span > 0.0) || !std::isfinite(params_.t0))
    throw InputError("params.active: the fleet needs the scenario's time span");
  const int active = FleetActiveCount(params_.active, N);
  const FleetDraws d = DrawFleet(N, active, static_cast<std::uint64_t>(params_.seed), params_.t0,
                                 params_.span);
  start_.assign(static_cast<size_t>(count()), std::numeric_limits<double>::infinity());
  for (int r = 0; r < active; ++r) {
    const int i = d.permutation[static_cast<size_t>(r)];
    if (i >= first_ && i < last_) start_[static_cast<size_t>(Local(i))] = d.start[static_cast<size_t>(r)];
  }
  for (size_t k = 3 * static_cast<size_t>(first_); k < 3 * static_cast<size_t>(last_); ++k) {
    cos_phase_.push_back(std::cos(d.phase[k]));
    sin_phase_.push_back(std::sin(d.phase[k]));
  }
}

int BlockSwarm::SlotOf(int j) const {
  if (j >= first_ && j < last_) return Local(j);
  const auto at = std::lower_bound(halo_ids_.begin(), halo_ids_.end(), j);
  return count() + static_cast<int>(at - halo_ids_.begin());
}

std::vector<int> BlockSwarm::Neighbours(int i) const {
  return {nbr_.begin() + nbr_start_[static_cast<size_t>(Local(i))],
          nbr_.begin() + nbr_start_[static_cast<size_t>(Local(i)) + 1]};
}

Reference::Value BlockSwarm::VehicleC(double t, const Reference::Value& c, int i) const {
  if (!fleet()) return c;
  return Swarm::FleetC(setup_.reference, params_.t0, start_[static_cast<size_t>(Local(i))], t);
}

double BlockSwarm::Disturbance(const Swarm::DisturbanceClock& clock, int i) const {
  if (!fleet()) return 0.0;
  const auto k = 3 * static_cast<size_t>(Local(i));
  return Swarm::DisturbanceFrom(clock, &cos_phase_[k], &sin_phase_[k]);
}

std::vector<double> BlockSwarm::InitialState() const {
  const int n = vehicle_dim();
  std::vector<double> y(static_cast<size_t>(n) * static_cast<size_t>(count()), 0.0);
  const double hover = HoverRotorSpeed(setup_.airframe, params_.rotors);
  for (int i = first_; i < last_; ++i) {
    const double* o = SlotOffset(Local(i));
    Swarm::InitialVehicleState(fleet(), n, hover, {o[0], o[1], o[2]}, i,
                               y.data() + static_cast<size_t>(n) * static_cast<size_t>(Local(i)));
  }
  return y;
}

SwarmSummary BlockSwarm::Summarise(double t, const Reference::Value& c, const double* y_block) const {
  SwarmSummary s{0, 0, 0, 0, 0, 0};
  const auto n = static_cast<size_t>(vehicle_dim());
  for (int i = first_; i < last_; ++i) {
    const double* o = SlotOffset(Local(i));
    Swarm::AddToSummary(y_block + n * static_cast<size_t>(Local(i)), {o[0], o[1], o[2]},
                        VehicleC(t, c, i), s);
  }
  return s;
}

}  // namespace quadmr::distributed
