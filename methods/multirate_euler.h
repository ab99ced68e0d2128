#pragma once
#include <bit>
#include <cstdint>
#include <memory>
#include <vector>

#include "methods/integrator.h"

namespace quadmr {

// How the fast subsystem sees the slow states between macro mesh points.
enum class SlowCoupling {
  kBackward,  // slow value held at t_n
  kForward,   // slow value already advanced to t_n + H
  kInterp,    // slow value linearly interpolated between t_n and t_n + H
};

// Multirate explicit Euler, slowest first (SPEC 2).  Slow step H, factor m, h = H/m:
//   yS(n+1) = yS(n) + H fS(t_n, yS(n), yF(n))
//   for k = 0 .. m-1:
//     yF(n,k+1) = yF(n,k) + h fF(t_n + k h, yS~(k), yF(n,k))
//   backward: yS~(k) = yS(n)
//   forward:  yS~(k) = yS(n+1)
//   interp:   yS~(k) = yS(n) + (k/m) (yS(n+1) - yS(n))
// Order 1 in H for fixed m.  Per macro step: one slow evaluation (slow components
// only) and m fast evaluations (fast components only).  With m = 1, backward is
// explicit Euler bit for bit; with partition `none` every strategy is explicit Euler
// with step H.
//
// Backward and forward hold the slow value fixed over the substeps, and forward's
// next slow evaluation starts from the same yS(n+1).  When the model offers a
// HeldSlowEvaluator (core/ode_system.h), these two hold the slow states once per macro
// step and make all m + 1 calls through it, so what depends on the slow states only
// is computed once (SPEC 1.5); the result is bit for bit that of plain calls.
template <int N>
class MultirateEuler final : public FixedStepIntegrator<N> {
 public:
  using typename Integrator<N>::State;
  MultirateEuler(const OdeSystem<N>& system, const Partition& partition, SlowCoupling coupling,
                 double H, int m)
      : FixedStepIntegrator<N>(system, partition, H),
        coupling_(coupling), H_(H), m_(m), h_(H / m) {
    for (int i = 0; i < this->dim(); ++i)
      (partition.is_fast(i) ? fast_index_ : slow_index_).push_back(i);
    // The buffers' entries outside the evaluated group are never written, so they
    // stay zero and y += H fS touches only the slow group.
    for (State* v : {&f_slow_, &f_fast_, &y_slow_start_, &w_, &held_}) v->setZero(this->dim());
    if (coupling != SlowCoupling::kInterp && !slow_index_.empty())
      held_slow_ = system.MakeHeldSlowEvaluator(partition.slow());
  }
  std::string name() const override {
    switch (coupling_) {
      case SlowCoupling::kBackward: return "mr-euler-backward";
      case SlowCoupling::kForward: return "mr-euler-forward";
      case SlowCoupling::kInterp: return "mr-euler-interp";
    }
    return "mr-euler";
  }
  int factor() const { return m_; }
  // Whether the model's held-slow evaluator is in use (backward and forward on a model
  // that offers one).
  bool holds_slow_states() const { return held_slow_ != nullptr; }

 private:
  void DoStep(double t, State& y) override {
    const auto& f = this->rhs();
    // Slow step from (t_n, yS(n), yF(n)); forward holds yS(n) already (last step's
    // yS(n+1)), so it holds again only after a Reset.
    if (held_slow_) {
      HoldSlow(t, y);
      f.Slow(t, y, f_slow_, *held_slow_);
    } else {
      f.Slow(t, y, f_slow_);
    }
    if (coupling_ == SlowCoupling::kInterp) y_slow_start_ = y;
    w_ = y;                   // w_ = [yS(n), yF(n)]: backward's substep state
    y += H_ * f_slow_;        // y now holds yS(n+1) and yF(n)
    if (coupling_ == SlowCoupling::kForward) {
      for (int i : slow_index_) w_[i] = y[i];
      if (held_slow_) HoldSlow(t, w_);
    }
    for (int k = 0; k < m_; ++k) {
      if (coupling_ == SlowCoupling::kInterp) SetInterpolatedSlowValues(k, y);
      if (held_slow_) f.Fast(t + k * h_, w_, f_fast_, *held_slow_);
      else f.Fast(t + k * h_, w_, f_fast_);
      // Fast entries only: adding h 0 to a slow entry would turn -0.0 into +0.0, and
      // the held states must stay bitwise what was held.
      for (int i : fast_index_) w_[i] += h_ * f_fast_[i];
    }
    for (int i : fast_index_) y[i] = w_[i];  // y = [yS(n+1), yF(n, m)]
    auto& s = this->mutable_stats();
    ++s.steps_slow;
    s.steps_fast += m_;
  }

  // Tells the evaluator that the slow states are those of y, unless they are bitwise
  // those it holds already (forward: every step but the first after a Reset).
  void HoldSlow(double t, const State& y) {
    bool same = has_held_;
    for (int i : slow_index_)
      same = same && std::bit_cast<std::uint64_t>(y[i]) == std::bit_cast<std::uint64_t>(held_[i]);
    if (same) return;
    for (int i : slow_index_) held_[i] = y[i];
    held_slow_->Hold(t, y);
    has_held_ = true;
  }

  // yS~(k) = yS(n) + (k/m) (yS(n+1) - yS(n)) into the slow entries of w_; y holds yS(n+1).
  void SetInterpolatedSlowValues(int k, const State& y) {
    const double theta = static_cast<double>(k) / m_;
    for (int i : slow_index_) w_[i] = y_slow_start_[i] + theta * (y[i] - y_slow_start_[i]);
  }

  SlowCoupling coupling_;
  double H_;
  int m_;
  double h_;
  // The slow and fast components, listed once at construction.
  std::vector<int> slow_index_, fast_index_;
  State f_slow_, f_fast_, y_slow_start_, w_;
  std::unique_ptr<HeldSlowEvaluator<N>> held_slow_;  // null: plain calls
  State held_;            // the slow entries last held
  bool has_held_ = false;
};

}  // namespace quadmr
