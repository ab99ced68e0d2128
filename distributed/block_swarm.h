#pragma once
// One rank's block of the swarm of SPEC 1.7 / 1.8 (SPEC 6.4, issue 34 item 4): what the
// rank needs for vehicles [first, last) and nothing of the others, so that a rank's
// memory and set-up scale with its block, not with N:
//   its vehicles' slots o_i, neighbour lists (global ids, ascending), fleet start times
//   and disturbance phases; the halo's ids (the other ranks' vehicles a local
//   neighbourhood reaches, ascending) and their slots;
//   one vehicle's closed loop (a Swarm of N = 1, its reference unused) for the
//   per-vehicle right-hand side, Jacobian and state check.
// Every formula is the Swarm's own (Swarm::FormationReference, FleetC, DisturbanceFrom,
// InitialVehicleState, AddToSummary; SwarmSlotOffset, RingNeighbours), so a block gives
// the serial swarm's numbers bit for bit.  (A fleet's active set is a permutation of all
// N, drawn once at set-up by DrawFleet and dropped: 28 bytes per vehicle, transient.)

#include <array>
#include <string>
#include <vector>

#include "models/swarm.h"

namespace quadmr::distributed {

// The swarm's configuration: what the model's factory builds a Swarm from.
struct SwarmSetup {
  Airframe airframe;
  CascadeGains gains;
  Reference reference;
  SwarmParams params;
};

class BlockSwarm {
 public:
  BlockSwarm(const SwarmSetup& setup, int first, int last);

  int vehicles() const { return params_.N; }  // N, of the whole swarm
  int vehicle_dim() const { return vehicle_.vehicle_dim(); }
  int first() const { return first_; }
  int last() const { return last_; }
  int count() const { return last_ - first_; }
  const SwarmParams& params() const { return params_; }
  const SwarmSetup& setup() const { return setup_; }
  const Reference& reference() const { return setup_.reference; }
  bool fleet() const { return params_.active > 0.0; }
  // The other ranks' vehicles a local vehicle's neighbourhood reaches, ascending.
  const std::vector<int>& halo_ids() const { return halo_ids_; }
  // Vehicles whose per-vehicle data this block holds (its own and the halo's).
  int held_vehicles() const { return count() + static_cast<int>(halo_ids_.size()); }

  // --- Local vehicles i in [first, last) (global ids).
  std::vector<int> Neighbours(int i) const;
  // Slots (0 .. count(): local vehicle first + s; count() + h: halo vehicle h) of
  // vehicle i's neighbours, in Neighbours(i)'s order.
  const int* neighbour_slots(int i) const { return nbr_slot_.data() + NbrStart(i); }
  int neighbour_count(int i) const {
    return nbr_start_[static_cast<size_t>(Local(i)) + 1] - NbrStart(i);
  }
  Reference::Value VehicleC(double t, const Reference::Value& c, int i) const;
  double Disturbance(const Swarm::DisturbanceClock& clock, int i) const;
  double OwnPositionScale(int i) const { return 1.0 + params_.k_c * neighbour_count(i); }
  // s_r,i with position_of(j) -> vehicle j's x, y, z (i and its neighbours).
  template <class PositionOf>
  Reference::Value VehicleReferenceWith(const Reference::Value& c, int i, PositionOf position_of) const {
    const int* nbr = nbr_.data() + NbrStart(i);
    return Swarm::FormationReference(c, params_.k_c, i, nbr, neighbour_count(i),
                                     [this](int j) { return SlotOffset(SlotOf(j)); }, position_of);
  }
  // o of slot s (a local or a halo vehicle).
  const double* SlotOffset(int s) const { return &offsets_[3 * static_cast<size_t>(s)]; }
  // The slot of vehicle j: local, or a halo id.
  int SlotOf(int j) const;

  // --- One vehicle's closed loop (the Swarm's per-vehicle calls).
  void EvaluateVehicleAt(const Reference::Value& r, const double* yi, double* fi) const {
    vehicle_.EvaluateVehicleAt(r, yi, fi);
  }
  void VehicleJacobianAt(const Reference::Value& r, const double* yi, double* J) const {
    vehicle_.VehicleJacobianAt(r, yi, J);
  }
  std::string CheckVehicle(double t, const double* yi) const { return vehicle_.CheckVehicle(t, yi); }

  // The block's initial state (SPEC 1.7 / 1.8), n count() doubles, flat.
  std::vector<double> InitialState() const;
  // Sums and maxima of the summary over the block (y_block flat, vehicle first at 0).
  SwarmSummary Summarise(double t, const Reference::Value& c, const double* y_block) const;

 private:
  int Local(int i) const { return i - first_; }
  int NbrStart(int i) const { return nbr_start_[static_cast<size_t>(Local(i))]; }

  SwarmSetup setup_;
  SwarmParams params_;
  Swarm vehicle_;  // N = 1: the closed loop of one vehicle
  int first_, last_;
  std::vector<int> halo_ids_;
  std::vector<double> offsets_;  // o per slot: the block's vehicles, then the halo's
  std::vector<int> nbr_start_, nbr_, nbr_slot_;
  std::vector<double> start_, cos_phase_, sin_phase_;  // the fleet's, per local vehicle
};

}  // namespace quadmr::distributed
