#pragma once
// euler, heun, rk4 and the mr-euler family (explicit fast steps) over a model's batched
// path (core/batched_system.h; the swarm, issue 24): one vector step for all items,
// the state kept in block layout across steps and converted to the flat state only at
// output times (and to name a failure).  The schemes are those of explicit_euler.h,
// heun.h, rk4.h and multirate_euler.h, written on block-layout arrays:
//   euler  y+ = y + h f(t, y)
//   heun   k1 = f(t, y), k2 = f(t + h, y + h k1), y+ = y + (h/2) (k1 + k2)
//   rk4    k1..k4 of rk4.h, y+ = y + (h/6) (k1 + 2 k2 + 2 k3 + k4)
// (each stage's update fused into its evaluation, core/batched_system.h StageUpdate: y+
// is accumulated as y + h/6 k1 + h/3 k2 + ..., the same sum in another order)
//   mr-euler (H, m, h = H/m; slow first):
//     yS+ = yS + H fS(t, yS, yF);  yF(k+1) = yF(k) + h fF(t + k h, yS~(k), yF(k))
//     yS~ = yS (backward), yS+ (forward), yS + (k/m)(yS+ - yS) (interp)
// with the held-slow evaluation of SPEC 1.5 per item for backward and forward (the
// slow states held once per macro step).  The same steps, RHS calls and component
// counts as the scalar integrators; the values agree with theirs to rounding (the
// batched RHS is not bitwise the scalar one: vector sin, cos, tanh).
//
// Selected by `integrator.path = "batched"` (MakeIntegrator); `scalar` (the default) is
// the reference path.

#include <memory>
#include <string>
#include <vector>

#include "core/batched_system.h"
#include "methods/integrator.h"
#include "methods/multirate_euler.h"

namespace quadmr {

enum class BatchedScheme { kEuler, kHeun, kRk4, kMultirateEuler };

class BatchedFixedStep final : public Integrator<kDynamic> {
 public:
  // step: h (single rate) or H (mr-euler, with m and coupling).  Throws InputError when
  // the partition is not the same on every item or is an additive split.
  BatchedFixedStep(const OdeSystem<kDynamic>& system, const BatchedSystem& batch,
                   const Partition& partition, BatchedScheme scheme, double step, int m = 1,
                   SlowCoupling coupling = SlowCoupling::kBackward);
  std::optional<double> macro_step() const override { return H_; }
  std::string name() const override;
  // "batched (Highway AVX3, 8 vehicles per block)": what ran.
  std::string path() const { return batch_.batched_path(); }
  bool holds_slow_states() const { return eval_->holds_anything() && hold_; }

 private:
  void DoReset(double t0, const State& y0) override;
  bool DoAdvanceTo(double tout) override;
  void Step(double t);  // cur_ -> next_
  void StepMultirate(double t);
  void FullUpdate(double t, const double* y, const StageUpdate& update);
  void Slow(double t, const double* y, double* f);
  void Fast(double t, const double* y, double* f);
  void HoldSlow(double t, const double* y);

  const BatchedSystem& batch_;
  BatchedScheme scheme_;
  SlowCoupling coupling_;
  double H_, h_;
  int m_;
  ComponentMask all_ = 0, fast_ = 0, slow_ = 0;  // item-level groups
  int n_fast_ = 0, n_slow_ = 0;                   // state-level counts (as CountingRhs)
  // Block-layout runs of the slow and fast components: (offset, length) in doubles,
  // over every block.
  std::vector<std::pair<std::size_t, std::size_t>> slow_runs_, fast_runs_;
  bool hold_ = false;
  std::unique_ptr<BatchedEvaluator> eval_;
  // cur_ -> next_ per step; stage_, k2_: rk4's two stage states (heun: stage_), the
  // mr-euler's substep state and fF; k1_: its fS.
  std::vector<double> cur_, next_, k1_, k2_, stage_, held_;
  bool has_held_ = false;
  State flat_;
  double t0_ = 0.0;
  std::int64_t n_ = 0;
};

}  // namespace quadmr
