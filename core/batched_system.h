#pragma once
// A system made of many identical items (the swarm's vehicles, SPEC 1.7) that can be
// evaluated for all items at once on a structure-of-arrays state: the batched path of
// issue 24.  A model offers it by deriving from BatchedSystem beside OdeSystem; the
// batched integrators (methods/batched_integrators.h) find it by dynamic_cast, so the
// scalar interface stays the reference and nothing else changes.
//
// Layout ("blocks"): items in blocks of lanes() (W); block b holds, for each item
// component s, the W items b W ... b W + W - 1 side by side:
//   soa[(b n + s) W + l] = component s of item b W + l,   n = item_dim().
// The last block is padded with copies of item 0 (finite, harmless, never read back).
// Item-level groups are a ComponentMask over the item's n components; the same group
// applies to every item (a vehicle partition of the swarm).

#include <array>
#include <cstddef>
#include <vector>
#include <memory>
#include <string>

#include "core/ode_system.h"

namespace quadmr {

// A Runge-Kutta stage's update fused into the evaluation, so that f never goes to
// memory (at N = 10,000 the step's arrays do not fit in cache, and the separate update
// pass cost as much as the RHS; bench/README.md):
//   acc = (first ? base : acc) + a f,   stage = base + c f  (stage == nullptr: skipped)
// stage, acc and base must not be the state evaluated.
struct StageUpdate {
  const double* base = nullptr;
  double a = 0.0;
  double* acc = nullptr;
  bool first = false;
  double c = 0.0;
  double* stage = nullptr;
};

// Evaluation work space and, optionally, the held-slow terms of SPEC 1.5 per item.
// One per integrator (it holds scratch), not shared between threads.
class BatchedEvaluator {
 public:
  virtual ~BatchedEvaluator() = default;
  // f = the components `which` of every item at (t, y), both in block layout; entries
  // outside `which` stay as they are.
  virtual void Evaluate(double t, const double* y, ComponentMask which, double* f) = 0;
  // Every component of every item at (t, y), f applied as `update` says instead of
  // stored (without Hold's terms).
  virtual void EvaluateUpdate(double t, const double* y, const StageUpdate& update) = 0;
  // SPEC 1.5: the held components (MakeBatchedEvaluator's `held`) of y are those of
  // every later Evaluate until the next Hold; what depends on them only is computed here
  // once per item.  The results are those of Evaluate without Hold to rounding of the
  // same operations (bitwise the same, as the scalar held evaluator).
  virtual void Hold(double t, const double* y) = 0;
  virtual bool holds_anything() const = 0;
};

// Items coupled to their neighbours through three of their components only (the
// swarm's positions, SPEC 1.7), for a method that steps items at their own rates
// (mr-fleet, methods/mr_fleet.h): it must supply the neighbours' coupled components at
// times between their steps (from dense output), and evaluate a subset of the items.
struct ItemCoupling {
  // Neighbours of item i: neighbours[start[i] .. start[i + 1]).
  std::vector<int> start, neighbours;
  std::array<int, 3> coupled{};     // the components a neighbour reads (x, y, z)
  std::array<int, 3> derivative{};  // the components that are their time derivatives (vx, vy, vz)
  // Per item, the time where its own RHS jumps (the fleet's start time t_i, where an
  // active vehicle's set point steps, SPEC 1.8); +inf or empty: none.  mr-fleet steps
  // such an item to the jump and on from it (methods/mr_fleet.h).
  std::vector<double> jump_time;
};

class GatheredEvaluator {
 public:
  virtual ~GatheredEvaluator() = default;
  // f at time t of the `count` items items[0 .. count), item items[k] in lane k of the
  // compact block-layout state y (ceil(count / W) blocks; padding lanes finite) and of
  // f; the coupled components of every item and of its neighbours are read from
  // coupled[3 j + a] (j the item's index, a = 0, 1, 2), not from y.
  virtual void Evaluate(double t, const int* items, int count, const double* y,
                        const double* coupled, double* f) = 0;
};

class BatchedSystem {
 public:
  virtual ~BatchedSystem() = default;
  virtual int batch_items() const = 0;  // N
  virtual int item_dim() const = 0;     // n
  virtual int lanes() const = 0;        // W
  int batch_blocks() const { return (batch_items() + lanes() - 1) / lanes(); }
  // Doubles of one state in block layout.
  std::size_t batch_size() const {
    return static_cast<std::size_t>(batch_blocks()) * static_cast<std::size_t>(item_dim()) *
           static_cast<std::size_t>(lanes());
  }
  // Flat (item-major, OdeSystem's) <-> block layout.
  virtual void ToBlocks(const double* flat, double* soa) const = 0;
  virtual void FromBlocks(const double* soa, double* flat) const = 0;
  // held == 0: no held terms (Hold does nothing).
  virtual std::unique_ptr<BatchedEvaluator> MakeBatchedEvaluator(ComponentMask held) const = 0;
  // True when every item passes the fast admissibility test (finite, bounded, attitude
  // well away from singular); false sends the caller to OdeSystem::CheckState for the
  // exact verdict and message.
  virtual bool QuickCheckBlocks(const double* soa) const = 0;
  // Which code ran: the library and the instruction set chosen at run time.
  virtual std::string batched_path() const = 0;
  // The coupling structure and the gathered evaluation (nullptr: not offered).
  virtual const ItemCoupling* item_coupling() const { return nullptr; }
  virtual std::unique_ptr<GatheredEvaluator> MakeGatheredEvaluator() const { return nullptr; }
};

}  // namespace quadmr
