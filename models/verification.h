#pragma once
// Verification problems with analytic solutions (SPEC 1.4).

#include <array>
#include <string_view>

#include "core/additive_split.h"
#include "core/ode_system.h"

namespace quadmr {

// Kvaerno-Prothero-Robinson multirate test problem, exactly as SUNDIALS' example
// ark_kpr_mri.c:
//   r = 0.5 cos t,  s = cos(omega t),
//   a = (-1 + u^2 - r)/(2u),  b = (-2 + v^2 - s)/(2v)
//   slow: u' = G a + e b + r'(t)/(2u)
//   fast: v' = e a - b + s'(t)/(2 v_true(t))      (the example uses the true v here)
// Analytic solution u = sqrt(1 + r), v = sqrt(2 + s).  States (u, v), fast = {v}.
struct KprParams {
  double G = -100.0;
  double e = 0.5;
  double omega = 100.0;
};

inline constexpr std::array<std::string_view, 2> kKprStateNames = {"u", "v"};

// kpr's non-stiff slow forcing term fSE = r'(t)/(2u), r = 0.5 cos t (ark_kpr_mri.c's
// fse), the explicit part of its IMEX split; the rest of f is implicit.
class KprExplicitPart final : public ImexExplicitPart<2> {
 public:
  ComponentSet components() const override { return Bit(0); }
  void Evaluate(double t, const Vector<2>& y, Vector<2>& g) const override;
  void Jacobian(double t, const Vector<2>& y, Matrix<2>& jac) const override;
};

class KprSystem final : public OdeSystem<2> {
 public:
  explicit KprSystem(const KprParams& p) : p_(p) {}
  const ImexExplicitPart<2>* imex_explicit_part() const override { return &explicit_part_; }
  void Evaluate(double t, const State& y, const ComponentSet& which,
                State& dydt) const override;
  void EvaluateJacobian(double t, const State& y, Jacobian& jac) const override;
  State Exact(double t) const;
  const KprParams& params() const { return p_; }

 private:
  KprParams p_;
  KprExplicitPart explicit_part_;
};

// The KPR adaptivity test of SUNDIALS' MRI-adaptivity work, exactly as
// test/unit_tests/arkode/CXX_serial/ark_test_kpr_mriadapt.cpp (SUNDIALS 7.2+):
//   r = cos t,  s = cos(omega t (1 + exp(-(t - 2)^2)))  (a chirp: the fast frequency
//   rises to 2 omega around t = 2),
//   a = (-2 + u^2 - r)/(2u),  b = (-2 + v^2 - s)/(2v),
//   slow: u' = G a + e b + r'(t)/(2u)
//   fast: v' = e a - b + s'(t)/(2v),
//   s'(t) = -omega sin(omega t (1 + E)) (1 + E (1 - 2 t (t - 2))),  E = exp(-(t - 2)^2).
// Analytic solution u = sqrt(2 + r), v = sqrt(2 + s) (a = b = 0 on it).  The example
// runs t in [0, 5] with G = -100 and e = 5 (its script's es = ef = 5), omega = 50 and
// 500.  States (u, v), fast = {v}.
struct KprChirpParams {
  double G = -100.0;
  double e = 5.0;
  double omega = 50.0;
};

inline constexpr std::array<std::string_view, 2> kKprChirpStateNames = {"u", "v"};

// The example's fse = r'(t)/(2u): the explicit part of its IMEX split.
class KprChirpExplicitPart final : public ImexExplicitPart<2> {
 public:
  ComponentSet components() const override { return Bit(0); }
  void Evaluate(double t, const Vector<2>& y, Vector<2>& g) const override;
  void Jacobian(double t, const Vector<2>& y, Matrix<2>& jac) const override;
};

class KprChirpSystem final : public OdeSystem<2> {
 public:
  explicit KprChirpSystem(const KprChirpParams& p) : p_(p) {}
  const ImexExplicitPart<2>* imex_explicit_part() const override { return &explicit_part_; }
  void Evaluate(double t, const State& y, const ComponentSet& which,
                State& dydt) const override;
  void EvaluateJacobian(double t, const State& y, Jacobian& jac) const override;
  State Exact(double t) const;
  const KprChirpParams& params() const { return p_; }

 private:
  KprChirpParams p_;
  KprChirpExplicitPart explicit_part_;
};

// Linear 2x2 test problem x' = a x + b z, z' = c x + d z (fast = {x}), solved exactly
// by the matrix exponential.  Defaults give a stiff-ish fast x (a = -20) weakly
// coupled to a slow z (d = -1).
struct Linear2Params {
  double a = -20.0, b = 1.0, c = 1.0, d = -1.0;
};

inline constexpr std::array<std::string_view, 2> kLinear2StateNames = {"x", "z"};

class Linear2System final : public OdeSystem<2> {
 public:
  explicit Linear2System(const Linear2Params& p) : p_(p) {}
  void Evaluate(double t, const State& y, const ComponentSet& which,
                State& dydt) const override;
  void EvaluateJacobian(double t, const State& y, Jacobian& jac) const override;
  Matrix<2> A() const;
  // exp(A (t - t0)) y0
  State Exact(double t, double t0, const State& y0) const;
  const Linear2Params& params() const { return p_; }

 private:
  Linear2Params p_;
};

// --- SUNDIALS' MRI examples written as additive splits (SPEC 1.4, issue 28) ----------
// Both are the examples' problems exactly, with the example's fS and fF as the
// additive split `example` (partition "split:example"), which no component partition
// reproduces: the brusselator's w' and the two-way coupling's u' have terms in both.

// ark_brusselator_mri.c (a = 1, b = 3.5, eps = 1e-2; y0 = (1.2, 3.1, 3), t in [0, 2]):
//   u' = a - (w + 1) u + v u^2
//   v' = w u - v u^2
//   w' = (b - w)/eps - w u
// split `example`: fF = (0, 0, (b - w)/eps), fS = the rest (the example's ff and fs).
struct BrusselatorParams {
  double a = 1.0, b = 3.5, eps = 1.0e-2;
};

inline constexpr std::array<std::string_view, 3> kBrusselatorStateNames = {"u", "v", "w"};

class BrusselatorSystem final : public OdeSystem<3> {
 public:
  explicit BrusselatorSystem(const BrusselatorParams& p);
  void Evaluate(double t, const State& y, const ComponentSet& which,
                State& dydt) const override;
  void EvaluateJacobian(double t, const State& y, Jacobian& jac) const override;
  std::vector<const AdditiveSplit<3>*> additive_splits() const override { return {&example_}; }
  const BrusselatorParams& params() const { return p_; }

 private:
  BrusselatorParams p_;
  FunctionSplit<3> example_;
};

// ark_twowaycouple_mri.c (y0 = (9001/10001, -1e5/10001, 1000), t in [0, 2]; its header
// comment says v(0) = -1e-5/10001, its code and output -1e5/10001 = -9.999):
//   u' = c v + w,   v' = -c u,   w' = -w + u          (c = 100)
// split `example`: fF = (c v, -c u, u), fS = (w, 0, -w) (the example's ff and fs).
// Linear, y' = A y: solved exactly by the matrix exponential.
struct TwoWayCoupleParams {
  double c = 100.0;
};

inline constexpr std::array<std::string_view, 3> kTwoWayCoupleStateNames = {"u", "v", "w"};

class TwoWayCoupleSystem final : public OdeSystem<3> {
 public:
  explicit TwoWayCoupleSystem(const TwoWayCoupleParams& p);
  void Evaluate(double t, const State& y, const ComponentSet& which,
                State& dydt) const override;
  void EvaluateJacobian(double t, const State& y, Jacobian& jac) const override;
  std::vector<const AdditiveSplit<3>*> additive_splits() const override { return {&example_}; }
  Matrix<3> A() const;
  // exp(A (t - t0)) y0
  State Exact(double t, double t0, const State& y0) const;

 private:
  TwoWayCoupleParams p_;
  FunctionSplit<3> example_;
};

}  // namespace quadmr
