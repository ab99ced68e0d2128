#pragma once
// mr-fleet (SPEC 2, issue 34): multirate by vehicle for fleets (SPEC 1.8), hand-written
// on the batched path (core/batched_system.h: a model of coupled items with a gathered
// evaluation; the swarm).  An explicit embedded Runge-Kutta pair (bs32 or dp54 of
// methods/mri_adaptive_tables.h: c, A, b, bhat) with, per macro step [t, t + H]:
//
//  1. Trial: one step of the pair over H for every item at once (the batched RHS of all
//     items, neighbours from the same stages: the global single-rate step).  Item i's
//     error estimate e_i = WRMS over its n components of h sum_j (b_j - bhat_j) k_j,
//     weights 1 / (atol + rtol max(|y_i|, |y_i+|)) (SUNDIALS' norm, per item).
//  2. Classes: item i goes to the least k in 0 .. max_classes - 1 with
//     e_i 2^(-k p) <= 1, p = the embedding's order + 1 (the estimate's order in h):
//     the step H / 2^k its own estimate predicts to pass.  An item that fits no class goes
//     alone (5.); when more than N / 64 do, the macro step is rejected and H shrinks to
//     fit the worst one in the finest class.
//  3. Class 0 (the calm items) keeps the trial result: the step of the coupled system's
//     RK method, whose estimate they passed.  H for the next macro step comes from them
//     alone (e_0 = max over class 0; the least e_i when class 0 is empty):
//       H+ = H min(5, max(0.2, 0.9 e_0^(-1/p)))   (after a rejection at most H).
//  4. Classes k = 1, 2, ... in increasing order (slowest first): the items of class k,
//     gathered into compact blocks so that the SIMD lanes stay full, take 2^k steps of
//     the pair at h = H / 2^k together (FSAL within the class where the table has it).
//     A neighbour in the same class is read from the same stage; any other neighbour's
//     coupled components (the swarm's positions) come from a Hermite cubic in its
//     coupled components and their derivatives (the velocities) at its step points:
//     a coarser class's own steps (class 0: the trial step), a finer class's trial step
//     (it has not moved yet).  The interpolation error is O(h^4) in the neighbour's step.
//     Each substep has its own estimate: an item that misses the tolerance there (its
//     error not scaling as h^p, e.g. a set point's jump inside the step) moves to class
//     k + 1 and is stepped again; in the finest class it goes alone (5.).  Same-class
//     neighbours keep the values they saw.
//  5. Alone (class -1), last, one vehicle in one block: a vehicle whose own RHS jumps
//     inside the step (ItemCoupling::jump_time: the fleet's start time t_i, where its set
//     point steps, SPEC 1.8), t < t_i <= t + H, and a vehicle that fits no class (from
//     its trial estimate, or missing the finest class's substeps), at most N / 64 of
//     these a macro step (beyond: the macro step is rejected and H shrinks to fit the
//     worst in the finest class, as before).  It takes the pair with its own step
//     control from y(t): over [t, t_i^-] and [t_i, t + H] (t_i^- the double below t_i,
//     so the first segment's last stage sees the set point before the jump, as the
//     study's reference does), else over [t, t + H]; per step
//       h+ = h min(5, max(0.2, 0.9 e^(-1/p)))   (at most h after a rejection),
//     clipped to the segment's end, FSAL within a segment, neighbours from their dense
//     output at their final levels (a neighbour alone already stepped: the Hermite cubic
//     from y(t) to its new y(t + H)).  A vehicle across its jump sets neither H nor a
//     class: its trial estimate measures the jump (O(H) in the components the set point
//     drives: no h^p law), not the step.  Why: without this every start time rejected
//     the macro step and shrank H for the whole fleet (313 to 2060 steps per vehicle over
//     0.04 s at N = 10^4, README).  Only with the step control on and max_classes > 1;
//     with a fixed H or one class it stays the plain scheme.  Limit: the class-0
//     neighbours of a vehicle across its jump keep their trial result, in which they saw
//     that vehicle's trial stages (through its position only, k_c = 0.2).
//  6. FSAL: the trial's last stage is f(t + H, y+) for every vehicle whose y+ and whose
//     neighbours' y+ are the trial's; the others (refined, alone, and their neighbours)
//     are evaluated again at (t + H, y+) with the gathered evaluation (PatchFsal), so the
//     next trial starts from a complete f(t + H, y+).
//
// With max_classes = 1 it is the single-rate adaptive pair on the whole fleet with the
// controller above and the norm max_i e_i: the same-code baseline with one global step
// (erk-global).  Under the step control it lands on the start times, as an adaptive
// integrator given them as stop times would: a global step that would pass the next t_i
// (ItemCoupling::jump_time, sorted) is clipped to end at t_i^- (the double below t_i, so
// its last stage sees the set point before the jump, as the study's reference), the
// state there is taken as the state at t_i (one ulp skipped) and the next step starts at
// t_i without FSAL (f jumps there); H after a clipped step is kept (max(H+, H)), as for
// an output time.  Why: stepping across t_i its estimate measured the jump (no h^p law)
// and rejected the step for the whole fleet at every start time (10244 steps per vehicle
// over 0.04 s at N = 10^4, active 1).  The transient after t_i still sets the global
// step (every vehicle pays for it): that is the single-rate baseline's inherent cost.
// Accuracy: class 0 is exact to the pair's order; a refined item sees its neighbours to
// the Hermite cubic's O(h^4) and a finer neighbour only through its trial step, so with
// several classes the order is min(q, 3) at most (measured in tests/mr_fleet_test.cc).
// No allocation per step: every array is sized at construction for the worst case.
//
// Counters: steps_slow = accepted macro steps, steps_fast = the sum over macro steps of
// max(2^(finest class present), the most steps of a vehicle alone); RHS components: the trial's in the slow group, the refined
// classes' in the fast group (components actually evaluated; the trial work of a
// refined item is counted, it is spent; a vehicle alone counts its own n per stage, the
// FSAL patch its n per vehicle evaluated again).
// RunStats::item_steps[i] = vehicle i's accepted steps (2^k per macro step in class k,
// its own count when alone), class_histogram[k] = (vehicle, macro step) pairs in class
// k; the pairs alone are in no class (items_alone(), their accepted steps
// item_steps_alone(); RunStats is shared by every method, so they stay here).

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/batched_system.h"
#include "methods/integrator.h"
#include "methods/mri_adaptive_tables.h"

namespace quadmr {

struct MrFleetOptions {
  std::string table = "bs32";  // bs32 or dp54
  double rtol = 1e-6, atol = 1e-10;
  int max_classes = 4;  // classes 0 .. max_classes - 1, steps H .. H / 2^(max_classes - 1)
  // Not keys of [integrator] (tests): a fixed macro step H with the classes given per
  // item (empty: all class 0) instead of chosen: the step control off.
  std::optional<double> fixed_H;
  std::vector<int> fixed_classes;
  // Not a key of [integrator] (tests): record the end time of every accepted macro step
  // (MrFleet::step_ends()).
  bool record_step_ends = false;
};

inline constexpr int kMrFleetMaxClasses = 12;

class MrFleet final : public Integrator<kDynamic> {
 public:
  // Throws InputError on bad options, or when the model has no coupled batched items.
  MrFleet(const OdeSystem<kDynamic>& system, const BatchedSystem& batch, const Partition& partition,
          const MrFleetOptions& options);
  std::optional<double> macro_step() const override { return options_.fixed_H; }
  std::string name() const override { return "mr-fleet"; }
  std::string path() const { return batch_.batched_path(); }
  // Since the last Reset: (vehicle, macro step) pairs stepped alone (class -1, not in
  // RunStats::class_histogram) and their accepted steps (in RunStats::item_steps).
  std::int64_t items_alone() const { return items_alone_; }
  std::int64_t item_steps_alone() const { return item_steps_alone_; }
  // Since the last Reset: rejected macro-step attempts [t, t + H] with a start time t_i in
  // (t, t + H] (stepping across a jump), and those starting at a t_i (the transient after
  // the jump); the accepted macro steps' end times when options.record_step_ends.
  std::int64_t rejected_across_jumps() const { return rejected_across_jumps_; }
  std::int64_t rejected_from_jumps() const { return rejected_from_jumps_; }
  const std::vector<double>& step_ends() const { return step_ends_; }

 private:
  void DoReset(double t0, const State& y0) override;
  bool DoAdvanceTo(double tout) override;
  // One attempt at [t, t + H]: false when rejected (H then shrunk).
  bool MacroStep(double t, double H, bool after_reject, double& H_next);
  void Trial(double t, double H);
  bool Refine(double t, double H, int k, double& e_fail);
  // Item i alone over [t, t + H] at its own adaptive steps, in two segments when its RHS
  // jumps inside (t, t + H]; the result into y1_.  False when it fails (too many steps,
  // non-finite): the macro step is rejected.
  bool StepAlone(int i, double t, double H, std::int64_t& substeps);
  bool JumpsInside(int i, double t, double H) const;
  void PatchFsal(double t1);
  // May vehicle i go alone for missing the finest class (at most alone_cap_ a macro step)?
  bool AloneForAccuracy(int i);
  // Item j's coupled component a at time tau in [t, t + H] (Hermite cubic).
  double Coupled(int j, int a, double t, double H, double tau) const;
  bool CheckAfterStep(double t_prev, double t_next);
  bool FailAt(double t, std::string reason);
  std::size_t Index(int item, int comp) const;

  const BatchedSystem& batch_;
  const ItemCoupling& coupling_;
  MrFleetOptions options_;
  InnerRkTable table_;
  int n_, N_, W_, p_;  // item dim, items, lanes, estimate order (embedding order + 1)
  std::unique_ptr<BatchedEvaluator> eval_;
  std::unique_ptr<GatheredEvaluator> gathered_;
  // Full block layout: y_ (t), y1_ (t + H: trial, then refined), stage_, k_[stage].
  std::vector<double> y_, y1_, stage_;
  std::vector<std::vector<double>> k_;
  bool k0_valid_ = false;  // k_[0] = f(t, y_) (FSAL from the last step)
  // Compact block layout of one class: cy_, cstage_, ck_[stage].
  std::vector<double> cy_, cstage_;
  std::vector<std::vector<double>> ck_;
  // Per item: error estimate, class, its dense-output level (0: y_ and y1_; k: nodes_),
  // the nodes (coupled components and derivatives, 6 per node, 2^k + 1 nodes).
  std::vector<double> err_, err_acc_, sub_err_;
  std::vector<int> class_, level_;
  std::vector<double> nodes_;
  std::size_t node_stride_ = 0;
  std::vector<int> members_, needed_, mark_;
  // The vehicles stepped alone this macro step (class -1), how many of them for missing
  // the finest class, and the most allowed (0: the macro step is rejected instead).
  std::vector<int> alone_;
  std::vector<std::int64_t> alone_steps_;
  int alone_for_accuracy_ = 0, alone_cap_ = 0;
  bool handle_jumps_ = false;
  // erk-global under the step control: its global steps land on the start times.
  bool land_on_jumps_ = false;
  std::vector<double> jumps_;  // the finite jump times, sorted
  std::int64_t rejected_across_jumps_ = 0, rejected_from_jumps_ = 0;
  std::vector<double> step_ends_;
  std::int64_t items_alone_ = 0, item_steps_alone_ = 0;
  std::vector<double> coupled_;  // 3 per item: positions as seen at one stage time
  int mark_id_ = 0;
  double H_ = 0.0, t0_ = 0.0;
  std::int64_t n_fixed_ = 0;
  State flat_;
};

}  // namespace quadmr
