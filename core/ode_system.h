#pragma once
// The system side of odeint's system / stepper / loop separation: a model is a
// callable y' = f(t, y) whose components can be evaluated in groups, so that a
// multirate scheme pays only for the components it needs.

#include <Eigen/Core>
#include <bit>
#include <cmath>
#include <cstdint>
#include <string>

namespace quadmr {

// Bit i set <=> state component i is requested.  32 components are plenty for the
// models of this project (the quadrotor has 12).
using ComponentMask = std::uint32_t;

constexpr ComponentMask AllComponents(int dim) {
  return dim >= 32 ? ~ComponentMask{0} : ((ComponentMask{1} << dim) - 1u);
}
constexpr ComponentMask Bit(int i) { return ComponentMask{1} << i; }
constexpr int CountComponents(ComponentMask m) { return std::popcount(m); }

template <int N>
using Vector = Eigen::Matrix<double, N, 1>;
template <int N>
using Matrix = Eigen::Matrix<double, N, N>;

// Capability of a model: an additive split of its slow right-hand side into a
// non-stiff explicit term fSE and the rest, for IMEX multirate couplings (SUNDIALS
// MRIStep's fse/fsi, as ark_kpr_mri.c splits kpr).  A model without one leaves fSE = 0.
template <int N>
class ImexExplicitPart {
 public:
  virtual ~ImexExplicitPart() = default;
  // The components fSE writes (all others are zero); an integrator uses the split only
  // when all of them are slow.
  virtual ComponentMask components() const = 0;
  // fSE(t, y) into g (entries outside components() zero) and its Jacobian.
  virtual void Evaluate(double t, const Vector<N>& y, Vector<N>& g) const = 0;
  virtual void Jacobian(double t, const Vector<N>& y, Matrix<N>& jac) const = 0;
};

template <int N>
class OdeSystem {
 public:
  static constexpr int kDim = N;
  using State = Vector<N>;
  using Jacobian = Matrix<N>;

  virtual ~OdeSystem() = default;

  // Writes dydt[i] for every i in `which` and leaves the other entries untouched;
  // each component is computed by the same code whatever else is requested, so a
  // split evaluation is bit-for-bit equal to the full one.
  virtual void Evaluate(double t, const State& y, ComponentMask which,
                        State& dydt) const = 0;

  // Analytic df/dy.
  virtual void EvaluateJacobian(double t, const State& y, Jacobian& jac) const = 0;

  // Structural non-zeros of df/dy (true where an entry can be non-zero); used to
  // build the sparse matrix for KLU.  Default: dense.
  virtual Eigen::Matrix<bool, N, N> JacobianPattern() const {
    return Eigen::Matrix<bool, N, N>::Constant(true);
  }

  // The model's IMEX split, or nullptr when it has none (the default).
  virtual const ImexExplicitPart<N>* imex_explicit_part() const { return nullptr; }

  // Empty when y is admissible; otherwise why the model cannot be evaluated there
  // (non-finite entry, singular attitude, blow-up).  Integrators stop on it.
  virtual std::string CheckState(double t, const State& y) const;
};

// Common admissibility test: every entry finite and below a blow-up bound.
template <int N>
std::string CheckFiniteAndBounded(const Vector<N>& y, double bound = 1e8);

template <int N>
std::string OdeSystem<N>::CheckState(double /*t*/, const State& y) const {
  return CheckFiniteAndBounded<N>(y);
}

template <int N>
std::string CheckFiniteAndBounded(const Vector<N>& y, double bound) {
  // Fast path, taken after every step: NaN fails the comparison.
  if ((y.array().abs() <= bound).all()) return {};
  for (int i = 0; i < N; ++i) {
    if (!std::isfinite(y[i])) return "non-finite state component " + std::to_string(i);
    if (std::abs(y[i]) > bound)
      return "blow-up: |component " + std::to_string(i) + "| > " + std::to_string(bound);
  }
  return {};
}

}  // namespace quadmr
