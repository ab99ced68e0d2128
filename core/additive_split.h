#pragma once
// Capability of a model (SPEC 1.4, issue 28): additive splits f = fS + fF over the
// whole state, as a SUNDIALS user writes a multirate problem for MRIStep.  Unlike a
// component partition (SPEC 1.5: each state wholly fast or wholly slow), both
// functions are full-length: ark_brusselator_mri.c puts only (b - w)/eps in fF and
// keeps the rest of w' in fS; ark_twowaycouple_mri.c splits u' = 100 v + w between
// the two.  A model may register any number of named splits; `partition =
// "split:NAME"` selects one.
//
// Who takes a split (methods/integrator_registry.h, IntegratorTraits::additive_split):
//   arkode-mri       fS -> MRIStep's slow function, fF -> the inner ARKStep's
//   single-rate ones evaluate f = fS + fF as the model's full RHS (the split is moot)
//   mr-euler family  refuses (its fast substeps update the fast states only)
// How an integrator takes a split (arkode-imex and mri-adaptive are wired this way):
//   1. its registry entry sets IntegratorTraits::additive_split = true (otherwise
//      MakeIntegrator refuses a split for a multirate integrator, AdditiveSplitRefusal);
//   2. it evaluates through CountingRhs (methods/integrator.h) as for a component
//      partition: on partition "split:NAME" rhs().Slow(t, y, out) is fS and
//      rhs().Fast(t, y, out) is fF, every entry written, counted as slow / fast calls
//      (a SUNDIALS wrapper: RhsCallback<Group::kSlow> / <Group::kFast>);
//   3. rhs().additive_split() is the split (nullptr for a component partition), and
//      Newton on the fast part takes rhs().FastJacobian(t, y, jac) = dfF/dy (counted),
//      on the slow part df/dy - dfF/dy, when split->has_fast_jacobian(); without it, or
//      for an IMEX coupling on a two-way split (or a three-way one without dfSI/dy:
//      has_slow_parts, SlowExplicit, SlowImplicit), refuse in one line as arkode-mri does
//      (ArkodeMri::RequireSplitSupports).  arkode-imex: fe = fS, fi = fF (the split's
//      fast function is its implicit part where that is stiff).
// FindAdditiveSplit(system, name) finds a split outside an integrator.
//
// Counting (CountingRhs): a call of fS counts as one slow call, a call of fF as one
// fast call; each covers the whole state (dim components), since a split's functions
// are whole-state functions.
//
// The relation to the IMEX split (ImexExplicitPart, kpr's fSE): that one splits the
// slow function of a component partition further, fS = fSE + fSI, for IMEX MRI
// couplings: a third function, not a second pair over the whole state, so it stays
// its own capability.  An additive split may be three-way itself (has_slow_parts():
// fS = fSE + fSI over the whole state, issue 36), and then arkode-mri runs IMEX
// couplings on it: fse = fSE, fsi = fSI, Newton on dfSI/dy (SlowImplicitJacobian).

#include <algorithm>
#include <cmath>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/errors.h"
#include "core/ode_system.h"
#include "core/partition.h"
#include "core/sparse_jacobian_check.h"

namespace quadmr {

template <int N>
class AdditiveSplit {
 public:
  using State = Vector<N>;
  virtual ~AdditiveSplit() = default;
  // The split's name: partition "split:<name>".
  virtual std::string name() const = 0;
  // One line for `quadmr list`.
  virtual std::string description() const { return {}; }

  // Sparse Jacobians of the split (issue 36: a model at PDE size), in the slots of a
  // CSC SparsityPattern as OdeSystem's sparse Jacobian (EvaluateJacobianValues), never
  // as n x n.  Newton on the split then goes through the same NewtonLinearSystem path
  // (KLU on the pattern + diagonal, or gmres with block Jacobi), and a model with a
  // sparse Jacobian takes implicit methods on its splits only this way.
  //   dfF/dy: FastJacobianSparsity() + FastJacobianValues (an implicit inner stepper,
  //           arkode-imex's implicit part);
  //   dfS/dy: SlowJacobianSparsity() + SlowJacobianValues, optional: without it an
  //           implicit slow coupling takes df/dy - dfF/dy on the union of the model's
  //           pattern and dfF/dy's (methods/sundials/arkode_mri.cc).
  // CheckAdditiveSplitAt checks the values against central differences, and AddModel
  // probes the patterns at the initial state (core/sparse_jacobian_check.h).
  virtual bool has_sparse_fast_jacobian() const { return false; }
  virtual SparsityPattern FastJacobianSparsity() const {
    throw std::logic_error("AdditiveSplit " + name() + ": no sparse fast Jacobian");
  }
  virtual void FastJacobianValues(double /*t*/, const State& /*y*/, double* /*values*/) const {
    throw std::logic_error("AdditiveSplit " + name() + ": no sparse fast Jacobian");
  }
  virtual bool has_sparse_slow_jacobian() const { return false; }
  virtual SparsityPattern SlowJacobianSparsity() const {
    throw std::logic_error("AdditiveSplit " + name() + ": no sparse slow Jacobian");
  }
  virtual void SlowJacobianValues(double /*t*/, const State& /*y*/, double* /*values*/) const {
    throw std::logic_error("AdditiveSplit " + name() + ": no sparse slow Jacobian");
  }
  // fS(t, y), fF(t, y): every entry written.  They must allocate nothing.
  virtual void Slow(double t, const State& y, State& fs) const = 0;
  virtual void Fast(double t, const State& y, State& ff) const = 0;
  // dfF/dy, where the split supplies it (an implicit inner stepper on fF, an implicit
  // slow coupling on dfS/dy = df/dy - dfF/dy, the eigen study's coupling norms).
  virtual bool has_fast_jacobian() const { return false; }
  virtual void FastJacobian(double /*t*/, const State& /*y*/, Matrix<N>& /*jac*/) const {
    throw std::logic_error("AdditiveSplit " + name() + ": no fast Jacobian");
  }

  // Three-way splits (issue 36): fS = fSE + fSI, an explicit and an implicit slow part,
  // as ark_brusselator1D_imexmri.c writes advection (fse) and diffusion (fsi) beside the
  // reaction (ff), so IMEX MRI couplings (IMEX_MRI_GARK3a/3b/4) run on the split:
  // MRIStep's fse = fSE, fsi = fSI, Newton on dfSI/dy.  Slow() stays fS = fSE + fSI, so
  // everything that takes a two-way split takes a three-way one unchanged.
  virtual bool has_slow_parts() const { return false; }
  virtual void SlowExplicit(double /*t*/, const State& /*y*/, State& /*fse*/) const {
    throw std::logic_error("AdditiveSplit " + name() + ": no explicit slow part fSE");
  }
  virtual void SlowImplicit(double /*t*/, const State& /*y*/, State& /*fsi*/) const {
    throw std::logic_error("AdditiveSplit " + name() + ": no implicit slow part fSI");
  }
  // dfSI/dy, where the split supplies it (the Newton matrix of an IMEX coupling).
  virtual bool has_slow_implicit_jacobian() const { return false; }
  virtual void SlowImplicitJacobian(double /*t*/, const State& /*y*/, Matrix<N>& /*jac*/) const {
    throw std::logic_error("AdditiveSplit " + name() + ": no slow implicit Jacobian");
  }
  // A sparse dfSI/dy (a three-way split of a model at PDE size): the pattern and its
  // values in the slots, as the sparse dfF/dy above, so an IMEX coupling's slow Newton
  // goes through KLU (or gmres) on it; the only way a model with a sparse Jacobian takes
  // an IMEX coupling on its split (the dense dfSI/dy is n x n).
  virtual bool has_sparse_slow_implicit_jacobian() const { return false; }
  virtual SparsityPattern SlowImplicitJacobianSparsity() const {
    throw std::logic_error("AdditiveSplit " + name() + ": no sparse slow implicit Jacobian");
  }
  virtual void SlowImplicitJacobianValues(double /*t*/, const State& /*y*/, double* /*values*/) const {
    throw std::logic_error("AdditiveSplit " + name() + ": no sparse slow implicit Jacobian");
  }
};

// A split made of callables (a user's program, or a model that keeps fS and fF as
// lambdas over its parameters).  `fast_jacobian` may be empty.
template <int N>
class FunctionSplit final : public AdditiveSplit<N> {
 public:
  using State = Vector<N>;
  using Fn = std::function<void(double, const State&, State&)>;
  using JacobianFn = std::function<void(double, const State&, Matrix<N>&)>;
  // values[k] = the Jacobian entry in slot k of the given pattern.
  using ValuesFn = std::function<void(double, const State&, double*)>;
  // A sparse dfF/dy (and optionally dfS/dy): the pattern and the callable writing its
  // values (AdditiveSplit's sparse Jacobians above).  Returns *this.
  FunctionSplit& SetSparseFastJacobian(SparsityPattern pattern, ValuesFn values) {
    sparse_fast_ = {std::move(pattern), std::move(values)};
    return *this;
  }
  FunctionSplit& SetSparseSlowJacobian(SparsityPattern pattern, ValuesFn values) {
    sparse_slow_ = {std::move(pattern), std::move(values)};
    return *this;
  }
  bool has_sparse_fast_jacobian() const override { return static_cast<bool>(sparse_fast_.values); }
  SparsityPattern FastJacobianSparsity() const override {
    if (!sparse_fast_.values) return AdditiveSplit<N>::FastJacobianSparsity();
    return sparse_fast_.pattern;
  }
  void FastJacobianValues(double t, const State& y, double* values) const override {
    if (!sparse_fast_.values) AdditiveSplit<N>::FastJacobianValues(t, y, values);
    sparse_fast_.values(t, y, values);
  }
  // A three-way split's sparse dfSI/dy.
  FunctionSplit& SetSparseSlowImplicitJacobian(SparsityPattern pattern, ValuesFn values) {
    sparse_slow_implicit_ = {std::move(pattern), std::move(values)};
    return *this;
  }
  bool has_sparse_slow_implicit_jacobian() const override {
    return static_cast<bool>(sparse_slow_implicit_.values);
  }
  SparsityPattern SlowImplicitJacobianSparsity() const override {
    if (!sparse_slow_implicit_.values) return AdditiveSplit<N>::SlowImplicitJacobianSparsity();
    return sparse_slow_implicit_.pattern;
  }
  void SlowImplicitJacobianValues(double t, const State& y, double* values) const override {
    if (!sparse_slow_implicit_.values) AdditiveSplit<N>::SlowImplicitJacobianValues(t, y, values);
    sparse_slow_implicit_.values(t, y, values);
  }
  bool has_sparse_slow_jacobian() const override { return static_cast<bool>(sparse_slow_.values); }
  SparsityPattern SlowJacobianSparsity() const override {
    if (!sparse_slow_.values) return AdditiveSplit<N>::SlowJacobianSparsity();
    return sparse_slow_.pattern;
  }
  void SlowJacobianValues(double t, const State& y, double* values) const override {
    if (!sparse_slow_.values) AdditiveSplit<N>::SlowJacobianValues(t, y, values);
    sparse_slow_.values(t, y, values);
  }
  FunctionSplit(std::string name, std::string description, Fn slow, Fn fast,
                JacobianFn fast_jacobian = {})
      : name_(std::move(name)), description_(std::move(description)), slow_(std::move(slow)),
        fast_(std::move(fast)), fast_jacobian_(std::move(fast_jacobian)) {}
  // A three-way split fS = fSE + fSI, fF: the parts of ThreeWay (fSE, fSI, fF required;
  // the Jacobians may be empty).  A missing part is an InputError naming it.
  struct ThreeWay {
    Fn slow_explicit, slow_implicit, fast;
    JacobianFn fast_jacobian, slow_implicit_jacobian;
  };
  FunctionSplit(std::string name, std::string description, ThreeWay parts)
      : name_(std::move(name)), description_(std::move(description)),
        fast_(std::move(parts.fast)), fast_jacobian_(std::move(parts.fast_jacobian)),
        slow_explicit_(std::move(parts.slow_explicit)),
        slow_implicit_(std::move(parts.slow_implicit)),
        slow_implicit_jacobian_(std::move(parts.slow_implicit_jacobian)) {
    const char* missing = !slow_explicit_ ? "fSE (the explicit slow part)"
                          : !slow_implicit_ ? "fSI (the implicit slow part)"
                          : !fast_ ? "fF (the fast part)"
                                   : nullptr;
    if (missing != nullptr)
      throw InputError("split " + name_ + ": a three-way split needs fSE, fSI and fF; " +
                       missing + " is missing");
  }
  std::string name() const override { return name_; }
  std::string description() const override { return description_; }
  void Slow(double t, const State& y, State& fs) const override {
    if (slow_) return slow_(t, y, fs);
    // fS = fSE + fSI: fSI into a per-thread work vector (sized once per thread, so a
    // call allocates nothing after the first, and threads never share it).
    thread_local State fsi;
    fsi.resize(y.size());
    slow_explicit_(t, y, fs);
    slow_implicit_(t, y, fsi);
    fs += fsi;
  }
  void Fast(double t, const State& y, State& ff) const override { fast_(t, y, ff); }
  bool has_fast_jacobian() const override { return static_cast<bool>(fast_jacobian_); }
  void FastJacobian(double t, const State& y, Matrix<N>& jac) const override {
    if (!fast_jacobian_) AdditiveSplit<N>::FastJacobian(t, y, jac);
    fast_jacobian_(t, y, jac);
  }
  bool has_slow_parts() const override { return static_cast<bool>(slow_explicit_); }
  void SlowExplicit(double t, const State& y, State& fse) const override {
    if (!slow_explicit_) AdditiveSplit<N>::SlowExplicit(t, y, fse);
    slow_explicit_(t, y, fse);
  }
  void SlowImplicit(double t, const State& y, State& fsi) const override {
    if (!slow_implicit_) AdditiveSplit<N>::SlowImplicit(t, y, fsi);
    slow_implicit_(t, y, fsi);
  }
  bool has_slow_implicit_jacobian() const override {
    return static_cast<bool>(slow_implicit_jacobian_);
  }
  void SlowImplicitJacobian(double t, const State& y, Matrix<N>& jac) const override {
    if (!slow_implicit_jacobian_) AdditiveSplit<N>::SlowImplicitJacobian(t, y, jac);
    slow_implicit_jacobian_(t, y, jac);
  }

 private:
  struct SparseJacobian {
    SparsityPattern pattern;
    ValuesFn values;
  };
  SparseJacobian sparse_fast_, sparse_slow_, sparse_slow_implicit_;
  std::string name_, description_;
  Fn slow_, fast_;
  JacobianFn fast_jacobian_;
  // Three-way only (slow_ empty then).
  Fn slow_explicit_, slow_implicit_;
  JacobianFn slow_implicit_jacobian_;
};

// The split of that name among the model's, or nullptr.
template <int N>
const AdditiveSplit<N>* FindAdditiveSplit(const OdeSystem<N>& system, const std::string& name) {
  for (const AdditiveSplit<N>* s : system.additive_splits())
    if (s != nullptr && s->name() == name) return s;
  return nullptr;
}

template <int N>
std::vector<std::string> AdditiveSplitNames(const OdeSystem<N>& system) {
  std::vector<std::string> names;
  for (const AdditiveSplit<N>* s : system.additive_splits())
    if (s != nullptr) names.push_back(s->name());
  return names;
}

// The union of two n x n patterns (the structure of dfS/dy = df/dy - dfF/dy), and for
// each slot of a and of b its slot in the union.
inline SparsityPattern UnionPattern(const SparsityPattern& a, const SparsityPattern& b,
                                    std::vector<int>& a_slot, std::vector<int>& b_slot) {
  if (a.n != b.n)
    throw std::logic_error("UnionPattern: " + std::to_string(a.n) + " x " + std::to_string(a.n) +
                           " and " + std::to_string(b.n) + " x " + std::to_string(b.n));
  SparsityPattern u;
  u.n = a.n;
  a_slot.assign(static_cast<size_t>(a.nnz()), -1);
  b_slot.assign(static_cast<size_t>(b.nnz()), -1);
  for (int j = 0; j < a.n; ++j) {
    int ka = a.col_start[static_cast<size_t>(j)], kb = b.col_start[static_cast<size_t>(j)];
    const int la = a.col_start[static_cast<size_t>(j) + 1], lb = b.col_start[static_cast<size_t>(j) + 1];
    while (ka < la || kb < lb) {
      const int ia = ka < la ? a.row_index[static_cast<size_t>(ka)] : a.n;
      const int ib = kb < lb ? b.row_index[static_cast<size_t>(kb)] : b.n;
      const int i = std::min(ia, ib);
      if (ia == i) a_slot[static_cast<size_t>(ka++)] = u.nnz();
      if (ib == i) b_slot[static_cast<size_t>(kb++)] = u.nnz();
      u.row_index.push_back(i);
    }
    u.col_start.push_back(u.nnz());
  }
  return u;
}

// Where fS + fF = f fails at (t, y): "" when every entry agrees to `rtol` relative
// to max(1, |f_i|, |fS_i|, |fF_i|) (round-off of the sum: a split that moves a term
// between the two is exact up to cancellation), else one line naming the component,
// the three values and the split; the same for dfF/dy against central differences of
// fF when the split supplies it (relative 1e-5), a sparse dfF/dy / dfS/dy's pattern
// and values (ProbeSparseJacobian, core/sparse_jacobian_check.h); for a three-way split
// also fSE + fSI = fS (to `rtol`) and dfSI/dy (dense, or sparse: pattern and values)
// against central differences of fSI where supplied.  The contract tests and CheckModel call it at every scenario's initial state
// and a state off it.
template <int N>
std::string CheckAdditiveSplitAt(const OdeSystem<N>& system, const AdditiveSplit<N>& split,
                                 double t, const Vector<N>& y, double rtol = 1e-12);

// --- implementation -------------------------------------------------------------------

namespace detail {
// d(part)/dy from `jacobian` against central differences of `part` at (t, y): "" or
// one line naming the entry (relative 1e-5).  `label` e.g. "dfF/dy".
template <int N, class Part, class Jac>
std::string CheckPartJacobianAt(const std::string& split, const char* label, int n, double t,
                                const Vector<N>& y, const Part& part, const Jac& jacobian) {
  Matrix<N> jac = Matrix<N>::Zero(n, n);
  jacobian(t, y, jac);
  Vector<N> fp = Vector<N>::Zero(n), fm = Vector<N>::Zero(n);
  for (int j = 0; j < n; ++j) {
    const double step = 1e-6 * std::max(1.0, std::abs(y[j]));
    Vector<N> yp = y, ym = y;
    yp[j] += step;
    ym[j] -= step;
    part(t, yp, fp);
    part(t, ym, fm);
    for (int i = 0; i < n; ++i) {
      const double fd = (fp[i] - fm[i]) / (2 * step);
      if (!(std::abs(jac(i, j) - fd) <= 1e-5 * std::max(1.0, std::abs(fd))))
        return "split:" + split + ": " + label + "(" + std::to_string(i) + ", " +
               std::to_string(j) + ") = " + std::to_string(jac(i, j)) +
               " but central differences give " + std::to_string(fd);
    }
  }
  return {};
}
}  // namespace detail

template <int N>
std::string CheckAdditiveSplitAt(const OdeSystem<N>& system, const AdditiveSplit<N>& split,
                                 double t, const Vector<N>& y, double rtol) {
  const int n = system.dim();
  Vector<N> f = Vector<N>::Zero(n), fs = Vector<N>::Constant(n, 0.0),
            ff = Vector<N>::Constant(n, 0.0);
  system.Evaluate(t, y, ComponentSet::All(n), f);
  split.Slow(t, y, fs);
  split.Fast(t, y, ff);
  for (int i = 0; i < n; ++i) {
    const double scale = std::max({1.0, std::abs(f[i]), std::abs(fs[i]), std::abs(ff[i])});
    if (!(std::abs(fs[i] + ff[i] - f[i]) <= rtol * scale))
      return "split:" + split.name() + ": fS + fF != f in component " + std::to_string(i) +
             " at t = " + std::to_string(t) + " (fS = " + std::to_string(fs[i]) +
             ", fF = " + std::to_string(ff[i]) + ", f = " + std::to_string(f[i]) + ")";
  }
  // Sparse dfF/dy and dfS/dy: pattern and values against central differences of fF, fS.
  auto probe = [&](const char* what, SparsityPattern pattern, auto values_fn, auto eval) {
    std::vector<double> values(static_cast<size_t>(pattern.nnz()), 0.0);
    if (pattern.n == n) values_fn(values.data());
    return ProbeSparseJacobian<N>("split:" + split.name() + ": " + what, pattern, values, eval, n,
                                  t, y, true);
  };
  if (split.has_sparse_fast_jacobian()) {
    const std::string why = probe(
        "sparse dfF/dy", split.FastJacobianSparsity(),
        [&](double* v) { split.FastJacobianValues(t, y, v); },
        [&](const Vector<N>& x, Vector<N>& out) { split.Fast(t, x, out); });
    if (!why.empty()) return why;
  }
  if (split.has_sparse_slow_jacobian()) {
    const std::string why = probe(
        "sparse dfS/dy", split.SlowJacobianSparsity(),
        [&](double* v) { split.SlowJacobianValues(t, y, v); },
        [&](const Vector<N>& x, Vector<N>& out) { split.Slow(t, x, out); });
    if (!why.empty()) return why;
  }
  if (split.has_slow_parts()) {  // a three-way split: fSE + fSI = fS
    Vector<N> fse = Vector<N>::Zero(n), fsi = Vector<N>::Zero(n);
    split.SlowExplicit(t, y, fse);
    split.SlowImplicit(t, y, fsi);
    for (int i = 0; i < n; ++i) {
      const double scale = std::max({1.0, std::abs(fs[i]), std::abs(fse[i]), std::abs(fsi[i])});
      if (!(std::abs(fse[i] + fsi[i] - fs[i]) <= rtol * scale))
        return "split:" + split.name() + ": fSE + fSI != fS in component " + std::to_string(i) +
               " at t = " + std::to_string(t) + " (fSE = " + std::to_string(fse[i]) +
               ", fSI = " + std::to_string(fsi[i]) + ", fS = " + std::to_string(fs[i]) + ")";
    }
    if (split.has_sparse_slow_implicit_jacobian()) {
      const std::string why = probe(
          "sparse dfSI/dy", split.SlowImplicitJacobianSparsity(),
          [&](double* v) { split.SlowImplicitJacobianValues(t, y, v); },
          [&](const Vector<N>& x, Vector<N>& out) { split.SlowImplicit(t, x, out); });
      if (!why.empty()) return why;
    }
    if (split.has_slow_implicit_jacobian()) {
      std::string why = detail::CheckPartJacobianAt<N>(
          split.name(), "dfSI/dy", n, t, y,
          [&](double tt, const Vector<N>& yy, Vector<N>& out) { split.SlowImplicit(tt, yy, out); },
          [&](double tt, const Vector<N>& yy, Matrix<N>& jac) {
            split.SlowImplicitJacobian(tt, yy, jac);
          });
      if (!why.empty()) return why;
    }
  }
  if (!split.has_fast_jacobian()) return {};
  return detail::CheckPartJacobianAt<N>(
      split.name(), "dfF/dy", n, t, y,
      [&](double tt, const Vector<N>& yy, Vector<N>& out) { split.Fast(tt, yy, out); },
      [&](double tt, const Vector<N>& yy, Matrix<N>& jac) { split.FastJacobian(tt, yy, jac); });
}

}  // namespace quadmr
