#pragma once
#include "methods/integrator.h"

namespace quadmr {

// Classic fourth-order Runge-Kutta (the paper's baseline at h = 0.001):
//   k1 = f(t, y), k2 = f(t + h/2, y + h/2 k1), k3 = f(t + h/2, y + h/2 k2),
//   k4 = f(t + h, y + h k3),  y_{n+1} = y_n + h/6 (k1 + 2 k2 + 2 k3 + k4).
// Tableau c = (0, 1/2, 1/2, 1), b = (1/6, 1/3, 1/3, 1/6).  Order 4, fixed step, four
// full RHS evaluations per step.  No error estimate, no dense output.
template <int N>
class Rk4 final : public FixedStepIntegrator<N> {
 public:
  using typename Integrator<N>::State;
  Rk4(const OdeSystem<N>& system, const Partition& partition, double h)
      : FixedStepIntegrator<N>(system, partition, h), h_(h) {
    for (State* v : {&k1_, &k2_, &k3_, &k4_, &stage_}) v->setZero(this->dim());
  }
  std::string name() const override { return "rk4"; }

 private:
  // The vector operations as plain loops over the entries, with the operations in the
  // order the Eigen expressions had (bit for bit the same: IEEE, no contraction), so
  // that the fixed-size step is four RHS calls and these loops (issue 27: GCC had left
  // the final update's Eigen kernel out of line, one call per packet).
  void DoStep(double t, State& y) override {
    const auto& f = this->rhs();
    const double half = 0.5 * h_;
    const double sixth = h_ / 6.0;
    const int n = N == kDynamic ? this->dim() : N;
    f.Full(t, y, k1_);
    for (int i = 0; i < n; ++i) stage_[i] = y[i] + half * k1_[i];
    f.Full(t + half, stage_, k2_);
    for (int i = 0; i < n; ++i) stage_[i] = y[i] + half * k2_[i];
    f.Full(t + half, stage_, k3_);
    for (int i = 0; i < n; ++i) stage_[i] = y[i] + h_ * k3_[i];
    f.Full(t + h_, stage_, k4_);
    for (int i = 0; i < n; ++i)
      y[i] += sixth * (((k1_[i] + 2.0 * k2_[i]) + 2.0 * k3_[i]) + k4_[i]);
    ++this->mutable_stats().steps_slow;
    ++this->mutable_stats().steps_fast;
  }
  double h_;
  State k1_, k2_, k3_, k4_, stage_;
};

}  // namespace quadmr
