#pragma once
#include <bit>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/errors.h"
#include "methods/integrator.h"
#include "methods/integrator_registry.h"
#include "methods/phi1.h"

namespace quadmr {

// How the fast subsystem sees the slow states between macro mesh points.
enum class SlowCoupling {
  kBackward,  // slow value held at t_n
  kForward,   // slow value already advanced to t_n + H
  kInterp,    // slow value linearly interpolated between t_n and t_n + H
};

// The fast substep (SPEC 2, `fast_step`).
enum class FastStep {
  kExplicit,     // yF += h fF
  kExponential,  // yF += h phi1(h J_FF) fF, J_FF at the start of the macro step
};

// The exponential fast step keeps h phi1(h J_FF) per block of the fast group (dense
// where the block is); beyond this many fast states it is refused (a dense block's cost
// per macro step grows as n_F^3).
inline constexpr int kMaxExponentialFastStates = 512;

// How the exponential fast step gets h phi1(h J_FF).
enum class FastPhi1Path {
  // J_FF alone (the model's Jacobian block where it offers one, core/ode_system.h),
  // phi1 per block of J_FF's pattern (methods/phi1.h, StructuredPhi1), reused while
  // h J_FF is bitwise unchanged.
  kStructured,
  // The whole Jacobian, the dense phi1 of the whole fast block at every macro step: the
  // first implementation, kept as the reference (tests, bench) the structured one equals
  // to rounding.
  kDenseReference,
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
//
// fast_step = exponential (exponential Euler on the fast group; Hochbruck & Ostermann,
// "Exponential integrators", Acta Numerica 19 (2010) 209-286, section 2.1):
//   yF(n,k+1) = yF(n,k) + h phi1(h J_FF) fF(t_n + k h, yS~(k), yF(n,k)),
//   phi1(z) = (e^z - 1) / z,  J_FF = dfF/dyF at (t_n, y(n)), the analytic Jacobian's
//   fast block, evaluated once per macro step (one Jacobian evaluation, of the block
//   alone where the model offers it; once per run where the model states the block is
//   constant, OdeSystem::JacobianBlockIsConstant) and h phi1(h J_FF) computed once per
//   macro step and applied in all m substeps: the method freezes J_FF over the macro
//   step, and h does not change within it, so the m substeps share one phi1.  phi1 is taken per
//   block of J_FF's sparsity pattern (methods/phi1.h, StructuredPhi1): elementwise,
//   expm1(z)/z, for a diagonal J_FF (the rotor lags), per block for a block-diagonal
//   one, the dense Pade scaling and squaring only on a block that is dense; and it is
//   reused while h J_FF is bitwise that of the last macro step.  Work space is sized at
//   construction.
// Where fF is linear in yF with an input held over the substep, fF = J_FF (yF - yF*),
// the update is the exact solution of the substep: yF* + e^{h J_FF} (yF - yF*)
// (the rotor lag of SPEC 1.6 on `rotors`: w_cmd + (w - w_cmd) e^{-h / tau_m}).  With
// a dissipative J_FF (eigenvalues in the left half plane) |e^{h lambda}| < 1 for every
// h, so the fast substeps are stable at any H/m; as h -> 0, h phi1(h J) = h I + O(h^2),
// and the scheme tends to the explicit one (their difference per macro step is O(h H)).
template <int N>
class MultirateEuler final : public FixedStepIntegrator<N> {
 public:
  using typename Integrator<N>::State;
  MultirateEuler(const OdeSystem<N>& system, const Partition& partition, SlowCoupling coupling,
                 double H, int m, FastStep fast_step = FastStep::kExplicit,
                 FastPhi1Path phi1_path = FastPhi1Path::kStructured)
      : FixedStepIntegrator<N>(system, partition, H),
        coupling_(coupling), fast_step_(fast_step), phi1_path_(phi1_path), H_(H), m_(m), h_(H / m) {
    // Component-based: each state wholly fast or slow.  Refused here, not only in
    // MakeIntegrator, so that a direct construction cannot take a split either (on one,
    // is_fast() is false for every state and fS = f with the fast part left out).
    if (partition.is_additive_split()) throw InputError(AdditiveSplitRefusal(Name(coupling), partition));
    for (int i = 0; i < this->dim(); ++i)
      (partition.is_fast(i) ? fast_index_ : slow_index_).push_back(i);
    if (fast_step_ == FastStep::kExponential) {
      const int nf = static_cast<int>(fast_index_.size());
      if (nf > kMaxExponentialFastStates)
        throw InputError(
            "integrator.fast_step: exponential keeps a dense " + std::to_string(nf) + " x " +
            std::to_string(nf) + " phi1 matrix of the fast group; at most " +
            std::to_string(kMaxExponentialFastStates) + " fast states (use fast_step = explicit)");
      jac_.setZero(this->dim(), this->dim());
      jac_ff_.setZero(nf, nf);
      phi1_.emplace(FastBlockPattern(system), phi1_path == FastPhi1Path::kDenseReference,
                    /*reuse=*/phi1_path == FastPhi1Path::kStructured);
      fast_block_constant_ = phi1_path == FastPhi1Path::kStructured &&
                             system.JacobianBlockIsConstant(partition.fast);
    }
    // The buffers' entries outside the evaluated group are never written, so they
    // stay zero and y += H fS touches only the slow group.
    for (State* v : {&f_slow_, &f_fast_, &y_slow_start_, &w_, &held_}) v->setZero(this->dim());
    if (coupling != SlowCoupling::kInterp && !slow_index_.empty())
      held_slow_ = system.MakeHeldSlowEvaluator(partition.slow());
  }
  std::string name() const override { return Name(coupling_); }
  static std::string Name(SlowCoupling coupling) {
    switch (coupling) {
      case SlowCoupling::kBackward: return "mr-euler-backward";
      case SlowCoupling::kForward: return "mr-euler-forward";
      case SlowCoupling::kInterp: return "mr-euler-interp";
    }
    return "mr-euler";
  }
  int factor() const { return m_; }
  FastStep fast_step() const { return fast_step_; }
  // Whether the model's held-slow evaluator is in use (backward and forward on a model
  // that offers one).
  bool holds_slow_states() const { return held_slow_ != nullptr; }
  // The exponential step's phi1 (its structure, how often it was evaluated); nullptr for
  // explicit fast steps.
  const StructuredPhi1* fast_phi1() const { return phi1_ ? &*phi1_ : nullptr; }

 private:
  void DoStep(double t, State& y) override {
    const auto& f = this->rhs();
    // The exponential step's h phi1(h J_FF), J_FF at the start of the macro step.
    // Where the model states that J_FF is the same matrix at every (t, y)
    // (OdeSystem::JacobianBlockIsConstant: the rotor lags' -I / tau_m), J_FF at t_n is
    // that matrix at every macro step: evaluated at a run's first macro step only (the
    // statistics are cleared at Reset), its phi1 kept (StructuredPhi1 reuses it).
    if (fast_step_ == FastStep::kExponential && !fast_index_.empty() &&
        (!fast_block_constant_ || this->stats().steps_slow == 0))
      UpdatePhi(t, y);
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
    const bool exponential = fast_step_ == FastStep::kExponential && !fast_index_.empty();
    for (int k = 0; k < m_; ++k) {
      if (coupling_ == SlowCoupling::kInterp) SetInterpolatedSlowValues(k, y);
      if (held_slow_) f.Fast(t + k * h_, w_, f_fast_, *held_slow_);
      else f.Fast(t + k * h_, w_, f_fast_);
      // Fast entries only: adding h 0 to a slow entry would turn -0.0 into +0.0, and
      // the held states must stay bitwise what was held.
      if (exponential) {
        phi1_->AddAppliedAt(fast_index_, f_fast_, w_);  // yF += h phi1(h J_FF) fF
      } else {
        for (int i : fast_index_) w_[i] += h_ * f_fast_[i];
      }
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

  // h phi1(h J_FF) with J_FF the fast block of df/dy at (t, y).
  void UpdatePhi(double t, const State& y) {
    if (phi1_path_ == FastPhi1Path::kStructured) {
      this->rhs().JacobianBlock(t, y, this->rhs().fast_set(), fast_index_, jac_, jac_ff_);
    } else {
      this->rhs().Jacobian(t, y, jac_);
      GatherBlock<N>(jac_, fast_index_, jac_ff_);
    }
    phi1_->Compute(jac_ff_, h_);
  }

  // The pattern of J_FF, from the model's Jacobian pattern (at any dimension).
  StructuredPhi1::Pattern FastBlockPattern(const OdeSystem<N>& system) const {
    const int nf = static_cast<int>(fast_index_.size());
    std::vector<int> local(static_cast<size_t>(this->dim()), -1);
    for (int a = 0; a < nf; ++a) local[static_cast<size_t>(fast_index_[static_cast<size_t>(a)])] = a;
    const SparsityPattern sparsity = system.JacobianSparsity();
    StructuredPhi1::Pattern pattern = StructuredPhi1::Pattern::Constant(nf, nf, false);
    for (int b = 0; b < nf; ++b) {
      const auto j = static_cast<size_t>(fast_index_[static_cast<size_t>(b)]);
      for (int k = sparsity.col_start[j]; k < sparsity.col_start[j + 1]; ++k) {
        const int a = local[static_cast<size_t>(sparsity.row_index[static_cast<size_t>(k)])];
        if (a >= 0) pattern(a, b) = true;
      }
    }
    return pattern;
  }

  // yS~(k) = yS(n) + (k/m) (yS(n+1) - yS(n)) into the slow entries of w_; y holds yS(n+1).
  void SetInterpolatedSlowValues(int k, const State& y) {
    const double theta = static_cast<double>(k) / m_;
    for (int i : slow_index_) w_[i] = y_slow_start_[i] + theta * (y[i] - y_slow_start_[i]);
  }

  SlowCoupling coupling_;
  FastStep fast_step_;
  FastPhi1Path phi1_path_;
  double H_;
  int m_;
  double h_;
  // The slow and fast components, listed once at construction.
  std::vector<int> slow_index_, fast_index_;
  State f_slow_, f_fast_, y_slow_start_, w_;
  std::unique_ptr<HeldSlowEvaluator<N>> held_slow_;  // null: plain calls
  State held_;            // the slow entries last held
  bool has_held_ = false;
  // Exponential fast step: the whole Jacobian (where the model offers no fast block, and
  // on the reference path), J_FF, and phi1 with its work space (all sized at
  // construction; phi1 reads fF from and adds its update into the whole-state vectors).
  Matrix<N> jac_;
  Eigen::MatrixXd jac_ff_;
  std::optional<StructuredPhi1> phi1_;
  bool fast_block_constant_ = false;  // J_FF the same at every (t, y): evaluated once per run
};

}  // namespace quadmr
