#pragma once
// One interface for every integrator (odeint's stepper/loop separation, Drake's
// non-virtual interface and statistics).  An Integrator is bound to one system and
// one partition at construction, allocates its work space then, and can be Reset and
// run again without re-allocation (so runs can be timed on their own).

#include <chrono>
#include <cmath>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/errors.h"
#include "methods/run_record.h"
#include "core/additive_split.h"
#include "core/errors.h"
#include "core/interrupt.h"
#include "core/ode_system.h"
#include "core/partition.h"

namespace quadmr {

// out(a, b) = jac(index[a], index[b]): a block of a whole Jacobian (out sized by the caller).
template <int N>
void GatherBlock(const Matrix<N>& jac, const std::vector<int>& index, Eigen::MatrixXd& out) {
  const auto n = static_cast<int>(index.size());
  for (int b = 0; b < n; ++b)
    for (int a = 0; a < n; ++a) out(a, b) = jac(index[static_cast<size_t>(a)], index[static_cast<size_t>(b)]);
}

// The one place where RHS evaluations are counted, for hand-written schemes and
// SUNDIALS wrappers alike.  On an additive-split partition ("split:NAME",
// core/additive_split.h) Slow and Fast evaluate the split's fS and fF over the whole
// state (every entry written), counted as slow and fast calls of dim components each.
template <int N>
class CountingRhs {
 public:
  using State = Vector<N>;
  CountingRhs(const OdeSystem<N>& system, const Partition& partition, RunStats& stats)
      : system_(system),
        all_(partition.all()),
        fast_(partition.fast),
        slow_(partition.slow()),
        n_fast_(partition.fast_count()),
        n_slow_(partition.slow_count()),
        stats_(stats) {
    if (partition.is_additive_split()) {
      split_ = FindAdditiveSplit(system, partition.split);
      if (split_ == nullptr) {
        const std::vector<std::string> names = AdditiveSplitNames(system);
        std::string valid;
        for (const auto& n : names) valid += (valid.empty() ? "" : ", ") + std::string(kSplitPrefix) + n;
        throw InputError("partition: the model has no additive split '" + partition.split +
                         "' (valid: " + (valid.empty() ? "none, the model registers no split" : valid) +
                         ")");
      }
      n_fast_ = n_slow_ = partition.dim;
    }
  }

  void Full(double t, const State& y, State& dydt) const {
    PollStop();  // a stop request or the deadline (core/interrupt.h)
    system_.Evaluate(t, y, all_, dydt);
    ++stats_.rhs_calls_full;
    stats_.rhs_components_slow += n_slow_;
    stats_.rhs_components_fast += n_fast_;
  }
  // Only the slow components; fast entries of dydt are left as they are.  A call on an
  // empty group still counts as a call (SUNDIALS counts it too) but evaluates nothing:
  // the model would otherwise compute its shared terms (trig, controller) for no entry.
  void Slow(double t, const State& y, State& dydt) const {
    PollStop();  // a stop request or the deadline (core/interrupt.h)
    if (split_ != nullptr) split_->Slow(t, y, dydt);
    else if (n_slow_ > 0) system_.Evaluate(t, y, slow_, dydt);
    ++stats_.rhs_calls_slow;
    stats_.rhs_components_slow += n_slow_;
  }
  // Only the fast components; slow entries of dydt are left as they are.
  void Fast(double t, const State& y, State& dydt) const {
    PollStop();  // a stop request or the deadline (core/interrupt.h)
    if (split_ != nullptr) split_->Fast(t, y, dydt);
    else if (n_fast_ > 0) system_.Evaluate(t, y, fast_, dydt);
    ++stats_.rhs_calls_fast;
    stats_.rhs_components_fast += n_fast_;
  }
  // The same two calls through a model's held-slow evaluator (core/ode_system.h), for
  // a scheme that has held the slow states: counted alike, the same values.  (Only
  // component-based schemes hold slow states, and they refuse a split.)
  void Slow(double t, const State& y, State& dydt, const HeldSlowEvaluator<N>& held) const {
    PollStop();  // a stop request or the deadline (core/interrupt.h)
    if (n_slow_ > 0) held.Evaluate(t, y, slow_, dydt);
    ++stats_.rhs_calls_slow;
    stats_.rhs_components_slow += n_slow_;
  }
  void Fast(double t, const State& y, State& dydt, const HeldSlowEvaluator<N>& held) const {
    PollStop();  // a stop request or the deadline (core/interrupt.h)
    if (n_fast_ > 0) held.Evaluate(t, y, fast_, dydt);
    ++stats_.rhs_calls_fast;
    stats_.rhs_components_fast += n_fast_;
  }
  void Jacobian(double t, const State& y, Matrix<N>& jac) const {
    system_.EvaluateJacobian(t, y, jac);
    ++stats_.jacobian_evals;
  }
  // The block of df/dy on the components `block` (listed increasing in `index`), rows and
  // columns, into `out` (|block| x |block|): the model's own block where it offers one
  // (OdeSystem::EvaluateJacobianBlock), else the whole Jacobian into `work` (dim x dim)
  // and the block read out of it.  One Jacobian evaluation either way.
  void JacobianBlock(double t, const State& y, const ComponentSet& block, const std::vector<int>& index,
                     Matrix<N>& work, Eigen::MatrixXd& out) const {
    if (!system_.EvaluateJacobianBlock(t, y, block, out)) {
      system_.EvaluateJacobian(t, y, work);
      GatherBlock<N>(work, index, out);
    }
    ++stats_.jacobian_evals;
  }
  // The Jacobian as values in the slots of the model's JacobianSparsity() (any dimension).
  void JacobianValues(double t, const State& y, double* values) const {
    system_.EvaluateJacobianValues(t, y, values);
    ++stats_.jacobian_evals;
  }
  const OdeSystem<N>& system() const { return system_; }
  const ComponentSet& fast_set() const { return fast_; }
  const ComponentSet& slow_set() const { return slow_; }
  // The additive split of a "split:NAME" partition (owned by the model), else nullptr.
  const AdditiveSplit<N>* additive_split() const { return split_; }
  // d fF/dy of the split (counted as a Jacobian evaluation); the split must supply it.
  void FastJacobian(double t, const State& y, Matrix<N>& jac) const {
    split_->FastJacobian(t, y, jac);
    ++stats_.jacobian_evals;
  }
  // The split's sparse dfF/dy and dfS/dy in the slots of its patterns (counted).
  void FastJacobianValues(double t, const State& y, double* values) const {
    split_->FastJacobianValues(t, y, values);
    ++stats_.jacobian_evals;
  }
  void SlowJacobianValues(double t, const State& y, double* values) const {
    split_->SlowJacobianValues(t, y, values);
    ++stats_.jacobian_evals;
  }
  // A three-way split's slow parts (AdditiveSplit::has_slow_parts, an IMEX coupling):
  // fSI counts as a slow call (it is what the implicit stages solve with, as MRIStep's
  // nfsi), fSE as none (MRIStep's nfse of an IMEX coupling, as for kpr's fSE); dfSI/dy
  // as a Jacobian evaluation.
  void SlowExplicit(double t, const State& y, State& dydt) const {
    PollStop();
    split_->SlowExplicit(t, y, dydt);
  }
  void SlowImplicit(double t, const State& y, State& dydt) const {
    PollStop();
    split_->SlowImplicit(t, y, dydt);
    ++stats_.rhs_calls_slow;
    stats_.rhs_components_slow += n_slow_;
  }
  void SlowImplicitJacobian(double t, const State& y, Matrix<N>& jac) const {
    split_->SlowImplicitJacobian(t, y, jac);
    ++stats_.jacobian_evals;
  }
  void SlowImplicitJacobianValues(double t, const State& y, double* values) const {
    split_->SlowImplicitJacobianValues(t, y, values);
    ++stats_.jacobian_evals;
  }

 private:
  const OdeSystem<N>& system_;
  // The groups, made once: a call passes them by reference and allocates nothing.
  ComponentSet all_, fast_, slow_;
  int n_fast_, n_slow_;
  RunStats& stats_;
  const AdditiveSplit<N>* split_ = nullptr;
};

template <int N>
class Integrator {
 public:
  using State = Vector<N>;
  virtual ~Integrator() = default;
  Integrator(const Integrator&) = delete;
  Integrator& operator=(const Integrator&) = delete;

  // Starts a new run at (t0, y0); statistics and status are cleared.
  void Reset(double t0, const State& y0) {
    stats_ = RunStats{};
    status_ = RunStatus{};
    t_ = t0;
    y_ = y0;
    DoReset(t0, y0);
  }

  // Advances to exactly tout (>= t()).  On a numerical failure returns false; status()
  // then holds the time, the state and the reason, and t(), y() the last good point.
  bool AdvanceTo(double tout) {
    if (!status_.ok) return false;
    const auto start = std::chrono::steady_clock::now();
    bool ok = false;
    try {
      ok = DoAdvanceTo(tout);
    } catch (const ModelEvaluationError& e) {  // (the SUNDIALS wrappers catch it themselves)
      ok = Fail(t_, y_, e.what());
    }
    stats_.wall_time_s +=
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    // A run stopped by a request or its deadline (core/interrupt.h) is no numerical
    // failure: thrown past the catches that keep failed runs as results.
    if (!ok) ThrowIfStopPending();
    return ok;
  }

  double t() const { return t_; }
  const State& y() const { return y_; }
  const RunStats& stats() const { return stats_; }
  const RunStatus& status() const { return status_; }
  const Partition& partition() const { return partition_; }
  const OdeSystem<N>& system() const { return rhs_.system(); }

  // Fixed-step methods: the macro step H (output times must lie on its grid).
  // Adaptive methods: nullopt.
  virtual std::optional<double> macro_step() const = 0;
  virtual std::string name() const = 0;

 protected:
  Integrator(const OdeSystem<N>& system, const Partition& partition)
      : partition_(partition), rhs_(system, partition_, stats_) {
    if (partition.dim != system.dim())
      throw std::logic_error("partition of dimension " + std::to_string(partition.dim) +
                             " for a system of dimension " + std::to_string(system.dim()));
    y_.setZero(system.dim());
  }
  // The state dimension (N, or the model's own when N = kDynamic).
  int dim() const { return partition_.dim; }

  // Records a numerical failure at (t, y).
  bool Fail(double t, const State& y, std::string reason) {
    status_.ok = false;
    status_.reason = std::move(reason);
    status_.t_fail = t;
    status_.y_fail = y;
    return false;
  }
  void set_point(double t, const State& y) {
    t_ = t;
    y_ = y;
  }
  RunStats& mutable_stats() { return stats_; }
  const CountingRhs<N>& rhs() const { return rhs_; }

 private:
  virtual void DoReset(double t0, const State& y0) = 0;
  // Must leave (t_, y_) at tout on success (set_point), or call Fail.
  virtual bool DoAdvanceTo(double tout) = 0;

  Partition partition_;
  RunStats stats_;
  RunStatus status_;
  CountingRhs<N> rhs_;
  double t_ = 0.0;
  State y_;
};

// Fixed-step methods: own the stepping loop to an output time on the macro grid,
// t_n = t0 + n H (multiplied, never accumulated), and check the state after every
// macro step so that a blow-up or a singular attitude is caught where it happens.
template <int N>
class FixedStepIntegrator : public Integrator<N> {
 public:
  using typename Integrator<N>::State;
  std::optional<double> macro_step() const override { return step_; }

 protected:
  FixedStepIntegrator(const OdeSystem<N>& system, const Partition& partition, double step)
      : Integrator<N>(system, partition), step_(step) {}

 private:
  // One macro step from (t, y) to t + H, in place.
  virtual void DoStep(double t, State& y) = 0;

  void DoReset(double t0, const State& y0) override {
    t0_ = t0;
    n_ = 0;
    work_ = y0;
  }

  bool DoAdvanceTo(double tout) override {
    const double steps = (tout - t0_) / step_;
    const auto target = static_cast<std::int64_t>(std::llround(steps));
    if (std::abs(steps - static_cast<double>(target)) > 1e-9 * std::max(1.0, steps))
      return this->Fail(this->t(), this->y(),
                        "output time " + std::to_string(tout) +
                            " is not on the macro step grid (H = " + std::to_string(step_) + ")");
    while (n_ < target) {
      const double t = t0_ + static_cast<double>(n_) * step_;
      DoStep(t, work_);
      ++n_;
      const double t_next = t0_ + static_cast<double>(n_) * step_;
      std::string reason = this->system().CheckState(t_next, work_);
      if (!reason.empty()) return this->Fail(t_next, work_, std::move(reason));
      this->set_point(t_next, work_);
    }
    return true;
  }

  double step_;
  double t0_ = 0.0;
  std::int64_t n_ = 0;
  State work_;  // sized at the first Reset
};

}  // namespace quadmr
