#pragma once
// Heun's method, the explicit trapezoidal rule: order 2, fixed step, two full RHS
// evaluations per step.
//   k1 = f(t_n, y_n),  k2 = f(t_n + h, y_n + h k1),  y_{n+1} = y_n + (h/2) (k1 + k2)
// Butcher tableau c = (0, 1), a21 = 1, b = (1/2, 1/2).  Step size control and dense
// output are not provided.
#include "methods/integrator.h"

namespace quadmr {

template <int N>
class Heun final : public FixedStepIntegrator<N> {
 public:
  using typename Integrator<N>::State;
  Heun(const OdeSystem<N>& system, const Partition& partition, double h)
      : FixedStepIntegrator<N>(system, partition, h), h_(h) {
    for (State* v : {&k1_, &k2_, &stage_}) v->setZero(this->dim());
  }
  std::string name() const override { return "heun"; }

 private:
  void DoStep(double t, State& y) override {
    const auto& f = this->rhs();
    f.Full(t, y, k1_);
    stage_ = y + h_ * k1_;
    f.Full(t + h_, stage_, k2_);
    y += (0.5 * h_) * (k1_ + k2_);
    ++this->mutable_stats().steps_slow;
    ++this->mutable_stats().steps_fast;
  }
  double h_;
  State k1_, k2_, stage_;
};

}  // namespace quadmr
