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
  void DoStep(double t, State& y) override {
    const auto& f = this->rhs();
    const double half = 0.5 * h_;
    f.Full(t, y, k1_);
    stage_ = y + half * k1_;
    f.Full(t + half, stage_, k2_);
    stage_ = y + half * k2_;
    f.Full(t + half, stage_, k3_);
    stage_ = y + h_ * k3_;
    f.Full(t + h_, stage_, k4_);
    y += (h_ / 6.0) * (k1_ + 2.0 * k2_ + 2.0 * k3_ + k4_);
    ++this->mutable_stats().steps_slow;
    ++this->mutable_stats().steps_fast;
  }
  double h_;
  State k1_, k2_, k3_, k4_, stage_;
};

}  // namespace quadmr
