#pragma once
#include "methods/integrator.h"

namespace quadmr {

// Explicit Euler, y_{n+1} = y_n + h f(t_n, y_n).  Order 1, fixed step, one full RHS
// evaluation per step.  No error estimate, no dense output.
template <int N>
class ExplicitEuler final : public FixedStepIntegrator<N> {
 public:
  using typename Integrator<N>::State;
  ExplicitEuler(const OdeSystem<N>& system, const Partition& partition, double h)
      : FixedStepIntegrator<N>(system, partition, h), h_(h) {
    k_.setZero(this->dim());
  }
  std::string name() const override { return "euler"; }

 private:
  void DoStep(double t, State& y) override {
    this->rhs().Full(t, y, k_);
    y += h_ * k_;
    ++this->mutable_stats().steps_slow;
    ++this->mutable_stats().steps_fast;
  }
  double h_;
  State k_;
};

}  // namespace quadmr
