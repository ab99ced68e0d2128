#pragma once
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
template <int N>
class MultirateEuler final : public FixedStepIntegrator<N> {
 public:
  using typename Integrator<N>::State;
  MultirateEuler(const OdeSystem<N>& system, const Partition& partition, SlowCoupling coupling,
                 double H, int m)
      : FixedStepIntegrator<N>(system, partition, H),
        coupling_(coupling), H_(H), m_(m), h_(H / m) {
    for (int i = 0; i < this->dim(); ++i)
      if (!partition.is_fast(i)) slow_index_.push_back(i);
    // The buffers' entries outside the evaluated group are never written, so they
    // stay zero and the updates y += H fS, w += h fF touch only their own group.
    for (State* v : {&f_slow_, &f_fast_, &y_slow_start_, &w_}) v->setZero(this->dim());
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

 private:
  void DoStep(double t, State& y) override {
    const auto& f = this->rhs();
    // Slow step from (t_n, yS(n), yF(n)).
    f.Slow(t, y, f_slow_);
    y_slow_start_ = y;        // keeps yS(n) for backward / interp
    w_ = y;                   // fast entries evolve in w_; slow entries set per k
    y += H_ * f_slow_;        // y now holds yS(n+1) and yF(n)
    for (int k = 0; k < m_; ++k) {
      SetSlowValues(k, y);
      f.Fast(t + k * h_, w_, f_fast_);
      w_ += h_ * f_fast_;
    }
    // y = [yS(n+1), yF(n, m)]
    for (int i : slow_index_) w_[i] = y[i];
    y = w_;
    auto& s = this->mutable_stats();
    ++s.steps_slow;
    s.steps_fast += m_;
  }

  // yS~(k) into the slow entries of w_; y holds yS(n+1).
  void SetSlowValues(int k, const State& y) {
    switch (coupling_) {
      case SlowCoupling::kBackward:
        for (int i : slow_index_) w_[i] = y_slow_start_[i];
        break;
      case SlowCoupling::kForward:
        for (int i : slow_index_) w_[i] = y[i];
        break;
      case SlowCoupling::kInterp: {
        const double theta = static_cast<double>(k) / m_;
        for (int i : slow_index_) w_[i] = y_slow_start_[i] + theta * (y[i] - y_slow_start_[i]);
        break;
      }
    }
  }

  SlowCoupling coupling_;
  double H_;
  int m_;
  double h_;
  std::vector<int> slow_index_;  // the slow components, listed once at construction
  State f_slow_, f_fast_, y_slow_start_, w_;
};

}  // namespace quadmr
