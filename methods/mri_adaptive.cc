#include "methods/mri_adaptive.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <fmt/format.h>

#include "core/errors.h"

namespace quadmr {

namespace {

constexpr const char* kDefaultCoupling = "ERK33a";
constexpr int kDefaultFixedFactor = 4;  // as arkode-mri
// Step control as SUNDIALS 7.3+ runs an MRIStep with an ERKStep inner stepper and I
// controllers (SUNAdaptController_I: k1 = 1, error bias 1, sunadaptcontroller_
// soderlind.c), read from arkode_adapt.c / arkode_adapt_impl.h (arkAdapt), arkode.c
// (arkCheckTemporalError, arkCheckConvergence, arkHin) and erkStep_SetDefaults:
//   eta = clamp(safety (bias e)^(-1/(p+1)), min_cut, etamax),  h' = eta h,
//   etamax = first_growth on a level's first step, 1 right after an error-test failure,
//   growth otherwise; from the small_nef-th failure in a row eta <= cut_after_failures;
//   max_failures failures in a row: the level fails.
struct StepControl {
  double safety, growth, first_growth, min_cut, cut_after_failures;
  int small_nef, max_failures;
};
// Slow level: ARKODE's defaults (SAFETY 0.9, GROWTH 20, ETAMX1 1e4, ETAMIN 0.1, ETAMXF
// 0.3, SMALL_NEF 2, MAXNEF 7); MRIStep keeps them.
constexpr StepControl kSlowControl{0.9, 20.0, 1e4, 0.1, 0.3, 2, 7};
// Inner ERK: erkStep_SetDefaults' safety 0.99, growth 25 (etamxf 0.3), the rest ARKODE's.
constexpr StepControl kFastControl{0.99, 25.0, 1e4, 0.1, 0.3, 2, 7};
// inner = dirk keeps the controller it was built and measured with (safety 0.9,
// growth 5, no first-step growth, cut >= 0.2, 30 rejections in a row).
constexpr StepControl kDirkControl{0.9, 5.0, 5.0, 0.2, 1.0, 1 << 30, 31};
constexpr double kErrorBias = 1.0;  // SUNAdaptController_I's default
// An inner failure is recoverable (arkCheckConvergence): the slow step is cut by
// ETACF = 0.25 and retried, at most MAXNCF = 10 times in a row.
constexpr double kInnerFailureCut = 0.25;
constexpr int kMaxInnerFailures = 10;
constexpr int kMaxRejections = 30;  // dirk's Newton failures in a row
// Inner steps of one stage solve (ark_test_kpr_mriadapt's ARKodeSetMaxNumSteps on the
// inner stepper): past it the solve fails, which the slow level retries with H / 4.
constexpr std::int64_t kMaxInnerSteps = 1'000'000;

std::vector<std::string> CouplingNames() {
  std::vector<std::string> v;
  for (const auto* family : {&MriGarkCouplings(), &MerkAndStageRestartCouplings()})
    for (const auto& c : *family) v.push_back(c.name);
  return v;
}

std::vector<std::string> InnerTableNames(bool embedded_only, bool implicit) {
  std::vector<std::string> v;
  for (const auto& t : InnerRkTables())
    if ((!embedded_only || t.embedding_order > 0) && t.implicit == implicit) v.push_back(t.name);
  return v;
}

// inner = dirk: ARKODE's Newton constants (arkode_impl.h: crdown, rdiv, maxcor, msbp,
// dgmax) and its step cut after a convergence failure (etacf).
constexpr double kNewtonCoef = 0.1, kRateDown = 0.3, kDivergence = 2.3;
constexpr int kMaxNewtonIters = 3, kMaxNewtonItersFixed = 10, kJacobianAge = 20;
constexpr double kRefactorChange = 0.2, kConvergenceCut = 0.25;
constexpr double kFixedNewtonRtol = 1e-10, kFixedNewtonAtol = 1e-12;

// A controller's step factor from a weighted error e (1 = the tolerance).
double StepFactor(double err, int embedding_order, double safety, double min_shrink,
                  double max_growth) {
  if (!std::isfinite(err)) return min_shrink;
  if (err <= 0.0) return max_growth;
  return std::clamp(safety * std::pow(err, -1.0 / (embedding_order + 1)), min_shrink, max_growth);
}

// SUNDIALS' step factor (see StepControl) from the weighted error of an attempt.
double Eta(double err, int embedding_order, const StepControl& c, double etamax) {
  return StepFactor(kErrorBias * err, embedding_order, c.safety, c.min_cut, etamax);
}

// ARKODE's first step (arkode.c arkHin, arkUpperBoundH0, arkYddNorm; H0_LBFACTOR 100,
// H0_UBFACTOR 0.1, H0_BIAS 0.5, H0_ITERS 4) from (t0, y0) with f0 = f(t0, y0) toward
// tout; `tol` holds rtol |y0_i| + atol_i, `rhs(t, y, f)` the ODE's full RHS:
//   hub = min(0.1 |tout - t0|, 1 / max_i |f0_i| / (0.1 |y0_i| + tol_i)),
//   hlb = 100 u max(|t0|, |tout|),  hg = sqrt(hlb hub),
//   repeat (<= 4): ydd = || (f(t0 + hg, y0 + hg f0) - f0) / hg ||_WRMS,
//     hnew = sqrt(2 / ydd) if ydd hub^2 > 2 else sqrt(hg hub); stop when hnew / hg is
//     in (1/2, 2) (or fall back to hg when it grows past 2 after the first pass),
//   h0 = clamp(hnew / 2, hlb, hub).
template <class State, class Rhs>
double ArkodeInitialStep(double t0, double tout, const State& y0, const State& f0,
                         const State& tol, Rhs&& rhs, State& y_work, State& f_work) {
  const double tdist = std::abs(tout - t0);
  const double tround = std::numeric_limits<double>::epsilon() * std::max(std::abs(t0), std::abs(tout));
  if (tdist < 2.0 * tround) return tdist;
  const double hlb = 100.0 * tround;
  double hub_inv = 0.0;
  for (Eigen::Index i = 0; i < y0.size(); ++i)
    hub_inv = std::max(hub_inv, std::abs(f0[i]) / (0.1 * std::abs(y0[i]) + tol[i]));
  double hub = 0.1 * tdist;
  if (hub * hub_inv > 1.0) hub = 1.0 / hub_inv;
  double hg = std::sqrt(hlb * hub);
  if (hub < hlb) return hg;
  double hnew = hg;
  for (int pass = 1; pass <= 4; ++pass) {
    y_work = y0 + hg * f0;
    rhs(t0 + hg, y_work, f_work);
    double sum = 0.0;
    for (Eigen::Index i = 0; i < y0.size(); ++i) {
      const double d = (f_work[i] - f0[i]) / hg / tol[i];
      sum += d * d;
    }
    const double ydd = std::sqrt(sum / static_cast<double>(y0.size()));
    hnew = ydd * hub * hub > 2.0 ? std::sqrt(2.0 / ydd) : std::sqrt(hg * hub);
    if (pass == 4) break;
    const double hrat = hnew / hg;
    if (hrat > 0.5 && hrat < 2.0) break;
    if (pass > 1 && hrat > 2.0) {
      hnew = hg;
      break;
    }
    hg = hnew;
  }
  return std::clamp(0.5 * hnew, hlb, hub);
}

}  // namespace

MriAdaptiveSettings ParseMriAdaptive(const IntegratorOptions& o) {
  MriAdaptiveSettings s;
  const std::string coupling = o.coupling.value_or(kDefaultCoupling);
  s.coupling = FindMriGarkCoupling(coupling);
  if (s.coupling == nullptr) ThrowUnknownChoice("integrator.coupling", coupling, CouplingNames());
  const std::string inner = o.inner.value_or("erk");
  if (inner != "erk" && inner != "dirk") ThrowUnknownChoice("integrator.inner", inner, {"erk", "dirk"});
  const bool implicit = inner == "dirk";
  if (o.controller) {
    if (*o.controller == "decoupled") s.controller = MriController::kDecoupled;
    else if (*o.controller == "htol") s.controller = MriController::kHtol;
    else if (*o.controller == "off") s.controller = MriController::kOff;
    else ThrowUnknownChoice("integrator.controller", *o.controller, {"decoupled", "htol", "off"});
  } else {
    s.controller = o.H ? MriController::kOff : MriController::kDecoupled;
  }
  if (s.controller == MriController::kOff) {
    if (!o.H)
      throw InputError("integrator.H: required with controller = off (the fixed slow step)");
    s.H = RequirePositive("integrator.H", o.H);
  } else if (o.H) {
    RequirePositive("integrator.H", o.H);
    throw InputError(
        "integrator.H: a fixed slow step needs controller = off (controller = decoupled or "
        "htol chooses the slow step itself from rtol/atol)");
  }
  if (o.m) s.m = RequireFactor("integrator.m", o.m, 1);
  else if (s.controller == MriController::kOff) s.m = kDefaultFixedFactor;
  if (o.rtol && !(std::isfinite(*o.rtol) && *o.rtol > 0.0 && *o.rtol < 1.0))
    throw InputError(fmt::format("integrator.rtol: must be in (0, 1) (got {})", *o.rtol));
  if (o.atol) RequirePositive("integrator.atol", o.atol);
  if (o.fast_rtol && !(std::isfinite(*o.fast_rtol) && *o.fast_rtol > 0.0 && *o.fast_rtol < 1.0))
    throw InputError(fmt::format("integrator.fast_rtol: must be in (0, 1) (got {})", *o.fast_rtol));
  if (s.controller == MriController::kOff && s.m > 0 && (o.rtol || o.atol || o.fast_rtol))
    throw InputError(fmt::format(
        "integrator.{}: tolerances on a fixed-step run (controller = off with fixed inner "
        "steps m: nothing is controlled; leave out H for the adaptive method)",
        o.rtol ? "rtol" : (o.atol ? "atol" : "fast_rtol")));
  s.rtol = o.rtol.value_or(s.rtol);
  s.atol = o.atol.value_or(s.atol);
  s.fast_rtol = o.fast_rtol.value_or(s.rtol);
  s.max_steps = o.max_steps;
  const bool low_order = s.coupling->order <= 3;
  // Adaptive erk: SUNDIALS 7.x's default ERK table of the coupling's order (ERKStep
  // with ARKodeSetOrder(q), as ark_test_kpr_mriadapt runs it): ralston21, bs32, ss43.
  // Order 5 (MERK54): dp54 (SUNDIALS' order-5 default, Cash-Karp, is not among the
  // inner tables), also for fixed inner steps, where rk4 would cap the order at 4.
  const int q = s.coupling->order;
  const char* adaptive_erk = q <= 2 ? "ralston21" : q == 3 ? "bs32" : q == 4 ? "ss43" : "dp54";
  const char* fixed_erk = low_order ? "rk3" : q == 4 ? "rk4" : "dp54";
  const std::string table = o.inner_table.value_or(
      implicit ? (low_order ? "esdirk32" : "esdirk43") : (s.m > 0 ? fixed_erk : adaptive_erk));
  s.inner = FindInnerRkTable(table);
  if (s.inner == nullptr || s.inner->implicit != implicit)
    ThrowUnknownChoice(fmt::format("integrator.inner_table (inner = {})", inner), table,
                       InnerTableNames(false, implicit));
  if (o.slow_implicit) {
    const std::string& v = *o.slow_implicit;
    if (v == "none") s.slow_implicit = MriSlowImplicit::kNone;
    else if (v == "split") s.slow_implicit = MriSlowImplicit::kSplit;
    else if (v == "all") s.slow_implicit = MriSlowImplicit::kAll;
    else ThrowUnknownChoice("integrator.slow_implicit", v, {"none", "split", "all"});
    if (s.slow_implicit != MriSlowImplicit::kNone &&
        s.coupling->family != MriCouplingFamily::kStageRestart)
      throw InputError(fmt::format(
          "integrator.slow_implicit: only the IMEX-MRI-SR couplings (IMEX_MRI_SR21, "
          "IMEX_MRI_SR32, IMEX_MRI_SR43) have an implicit slow part; coupling {} is explicit "
          "(use slow_implicit = none)", s.coupling->name));
  }
  if (s.m == 0 && s.inner->embedding_order == 0)
    throw InputError(fmt::format(
        "integrator.inner_table: {} has no embedded error estimate, so it cannot control the "
        "adaptive inner step; valid here: {} (or give m for fixed inner steps H/m)",
        table, fmt::join(InnerTableNames(true, implicit), ", ")));
  return s;
}

template <int N>
MriAdaptive<N>::MriAdaptive(const OdeSystem<N>& system, const Partition& partition,
                            const MriAdaptiveSettings& settings)
    : Integrator<N>(system, partition),
      settings_(settings),
      cp_(*settings.coupling),
      tab_(*settings.inner) {
  const int n = this->dim();
  // On an additive split fF acts on the whole state, so the inner error norm does too.
  for (int i = 0; i < n; ++i)
    if (partition.is_additive_split() || partition.is_fast(i)) fast_index_.push_back(i);
  // F_ and f_fast_ are written only on one group's entries (CountingRhs), so the other
  // entries stay zero: F_j is fS with zero fast entries, f_fast_ is fF with zero slow ones.
  F_.assign(static_cast<size_t>(cp_.stages), State::Zero(n));
  z_.assign(static_cast<size_t>(cp_.stages), State::Zero(n));
  K_.assign(static_cast<size_t>(tab_.stages), State::Zero(n));
  R_.assign(static_cast<size_t>(cp_.nmat), State::Zero(n));
  for (State* v : {&y_new_, &y_hat_, &v_new_, &v_err_, &stage_, &f_fast_, &w_, &group_state_})
    v->setZero(n);
  // With no fast state (partition `none`) there is nothing for Newton to solve.
  implicit_ = tab_.implicit && !fast_index_.empty();
  if (implicit_) {
    const int nf = static_cast<int>(fast_index_.size());
    if (nf > kMaxDirkFastStates)
      throw InputError(fmt::format(
          "integrator.inner: dirk keeps a dense {0} x {0} Newton matrix of the fast group; at "
          "most {1} fast states (use inner = erk)", nf, kMaxDirkFastStates));
    if (partition.is_additive_split() && !this->rhs().additive_split()->has_fast_jacobian())
      throw InputError(fmt::format(
          "integrator.inner: dirk needs dfF/dy, and the additive split '{}' supplies none (use "
          "inner = erk, or a component partition)", partition.name));
    for (int i = 0; i < n; ++i)
      if (!(partition.is_additive_split() || partition.is_fast(i))) other_index_.push_back(i);
    jac_.setZero(n, n);
    jff_.setZero(nf, nf);
    newton_.setZero(nf, nf);
    lu_ = Eigen::PartialPivLU<Eigen::MatrixXd>(nf);
    res_.setZero(nf);
    delta_.setZero(nf);
    r_now_.setZero(n);
    predictor_.setZero(n);
  }
  slow_implicit_ = settings_.slow_implicit != MriSlowImplicit::kNone;
  if (slow_implicit_) {
    const AdditiveSplit<N>* split = this->rhs().additive_split();
    if (n > kMaxDirkFastStates)
      throw InputError(fmt::format(
          "integrator.slow_implicit: the slow implicit solve keeps a dense {0} x {0} Newton "
          "matrix; at most {1} states (use slow_implicit = none)", n, kMaxDirkFastStates));
    if (settings_.slow_implicit == MriSlowImplicit::kSplit) {
      if (split != nullptr) {
        if (!split->has_slow_parts() || !split->has_slow_implicit_jacobian())
          throw InputError(fmt::format(
              "integrator.slow_implicit: split needs a three-way additive split with dfSI/dy, "
              "and partition '{}' {} (use slow_implicit = all or none)", partition.name,
              split->has_slow_parts() ? "supplies no dfSI/dy" : "is a two-way split"));
      } else {
        explicit_part_ = system.imex_explicit_part();
        if (explicit_part_ == nullptr || !(explicit_part_->components() & partition.fast).empty())
          throw InputError(fmt::format(
              "integrator.slow_implicit: split needs the model's IMEX split with every "
              "explicit component slow, and {} (use slow_implicit = all or none)",
              explicit_part_ == nullptr ? "this model supplies none"
                                        : "partition '" + partition.name +
                                              "' makes some of them fast"));
      }
    } else if (split != nullptr && !split->has_fast_jacobian()) {
      throw InputError(fmt::format(
          "integrator.slow_implicit: all on an additive split needs dfS/dy = df/dy - dfF/dy, "
          "and partition '{}' supplies no dfF/dy (use slow_implicit = none)", partition.name));
    }
    Fsi_.assign(static_cast<size_t>(cp_.stages), State::Zero(n));
    for (State* v : {&slow_data_, &slow_f_, &slow_d_, &slow_ewt_}) v->setZero(n);
    slow_jac_.setZero(n, n);
    slow_work_.setZero(n, n);
    slow_newton_.setZero(n, n);
    slow_lu_ = Eigen::PartialPivLU<Eigen::MatrixXd>(n);
  }
}

template <int N>
void MriAdaptive<N>::DoReset(double t0, const State&) {
  t0_ = t0;
  n_ = 0;
  H_next_ = 0.0;
  h_fast_ = 0.0;
  have_F0_ = false;
  k0_valid_ = false;
  tolfac_ = 1.0;
  slow_etamax_ = kSlowControl.first_growth;
  fatal_ = false;
  inner_failures_ = 0;
  lu_hg_ = 0.0;
  have_jac_ = jac_fresh_ = newton_failed_ = false;
  steps_since_jac_ = 0;
  slow_lu_hg_ = 0.0;
  slow_jac_fresh_ = false;
}

template <int N>
bool MriAdaptive<N>::DoAdvanceTo(double tout) {
  if (tout == this->t()) return true;
  if (!(tout > this->t()))
    return this->Fail(this->t(), this->y(),
                      fmt::format("output time {} is before the current time {}", tout, this->t()));
  if (settings_.single_rate) return AdvanceSingleRate(tout);
  return settings_.controller == MriController::kOff ? AdvanceFixed(tout) : AdvanceAdaptive(tout);
}

// settings_.single_rate: the inner method over [t, tout] on v' = fF(t, v) (the forcing
// R_ stays zero: no slow stage ever sets it), the whole state fast.
template <int N>
bool MriAdaptive<N>::AdvanceSingleRate(double tout) {
  y_hat_ = this->y();
  if (!FastSolve(this->t(), tout, settings_.H, y_hat_)) return this->Fail(this->t(), this->y(), reason_);
  std::string reason = this->system().CheckState(tout, y_hat_);
  if (!reason.empty()) return this->Fail(tout, y_hat_, std::move(reason));
  this->set_point(tout, y_hat_);
  return true;
}

// Control off: t_n = t0 + n H (multiplied, never accumulated), as FixedStepIntegrator.
template <int N>
bool MriAdaptive<N>::AdvanceFixed(double tout) {
  const double H = settings_.H;
  const double steps = (tout - t0_) / H;
  const auto target = static_cast<std::int64_t>(std::llround(steps));
  if (std::abs(steps - static_cast<double>(target)) > 1e-9 * std::max(1.0, steps))
    return this->Fail(this->t(), this->y(),
                      fmt::format("output time {} is not on the macro step grid (H = {})", tout, H));
  while (n_ < target) {
    const double t = t0_ + static_cast<double>(n_) * H;
    double err = 0.0;
    if (!SlowStep(t, H, this->y(), settings_.propagate_embedding, err))
      return this->Fail(t, this->y(), reason_);
    ++n_;
    const double t_next = t0_ + static_cast<double>(n_) * H;
    if (settings_.propagate_embedding) y_new_ = y_hat_;
    std::string reason = this->system().CheckState(t_next, y_new_);
    if (!reason.empty()) return this->Fail(t_next, y_new_, std::move(reason));
    ++this->mutable_stats().steps_slow;
    have_F0_ = false;
    if (observer_) observer_(t, this->y(), t_next, y_new_);
    this->set_point(t_next, y_new_);
  }
  return true;
}

// The slow level as ARKODE's step loop (arkode.c): an attempt whose inner solve fails
// is cut by kInnerFailureCut and retried (arkCheckConvergence), one whose estimate
// exceeds 1 is rejected with the controller's cut (arkCheckTemporalError).
template <int N>
bool MriAdaptive<N>::AdvanceAdaptive(double tout) {
  const int p = cp_.embedding_order;
  auto& stats = this->mutable_stats();
  int error_failures = 0, inner_failures = 0;
  while (this->t() < tout) {
    const double t = this->t();
    if (H_next_ <= 0.0) {
      H_next_ = InitialSlowStep(t, this->y(), tout);
      slow_etamax_ = kSlowControl.first_growth;
    }
    // Land on tout exactly; stretch by up to 1 % rather than leave a sliver.
    const bool to_end = t + 1.01 * H_next_ >= tout;
    const double H = to_end ? tout - t : H_next_;
    double err = 0.0;
    if (!SlowStep(t, H, this->y(), true, err)) {
      if (fatal_) return this->Fail(t, this->y(), reason_);
      ++inner_failures_;
      ++stats.convergence_failures;
      slow_etamax_ = 1.0;
      if (++inner_failures >= kMaxInnerFailures)
        return this->Fail(t, this->y(),
                          fmt::format("the inner solve failed {} times in a row (SUNDIALS' "
                                      "MAXNCF) down to H = {:.3g}; last: {}",
                                      inner_failures, H, reason_));
      H_next_ = kInnerFailureCut * H;
      continue;
    }
    if (settings_.controller == MriController::kHtol) UpdateToleranceFactor();
    if (err <= 1.0) {
      const double t_next = to_end ? tout : t + H;
      if (settings_.propagate_embedding) y_new_ = y_hat_;
      std::string reason = this->system().CheckState(t_next, y_new_);
      if (!reason.empty()) return this->Fail(t_next, y_new_, std::move(reason));
      const double factor = Eta(err, p, kSlowControl, slow_etamax_);
      // A step cut short to reach tout does not shrink the next proposal.
      H_next_ = to_end && factor >= 1.0 ? std::max(H_next_, H * factor) : H * factor;
      slow_etamax_ = kSlowControl.growth;
      ++stats.steps_slow;
      have_F0_ = false;
      error_failures = inner_failures = 0;
      if (observer_) observer_(t, this->y(), t_next, y_new_);
      this->set_point(t_next, y_new_);
    } else {
      ++stats.steps_slow_rejected;
      ++stats.error_test_failures;
      slow_etamax_ = 1.0;
      if (++error_failures >= kSlowControl.max_failures)
        return this->Fail(t, this->y(),
                          fmt::format("slow step control failed: {} error test failures in a "
                                      "row (SUNDIALS' MAXNEF), error estimate {:.3g} at H = {:.3g}",
                                      error_failures, err, H));
      double factor = Eta(err, p, kSlowControl, 1.0);
      if (error_failures >= kSlowControl.small_nef)
        factor = std::min(factor, kSlowControl.cut_after_failures);
      H_next_ = H * factor;
      if (H_next_ < 1e-14 * std::max(1.0, std::abs(t)))
        return this->Fail(t, this->y(),
                          fmt::format("slow step control failed: H = {:.3g} at the roundoff of t "
                                      "(error estimate {:.3g})", H_next_, err));
    }
  }
  return true;
}

// Past limits.max_steps (slow and fast attempts of the run) the run stops: a failure
// the slow level may not retry.
template <int N>
bool MriAdaptive<N>::WithinStepLimit(double t) {
  const auto& st = this->stats();
  const double attempts = static_cast<double>(st.steps_slow + st.steps_slow_rejected +
                                              st.steps_fast + st.steps_fast_rejected);
  if (attempts < settings_.max_steps) return true;
  fatal_ = true;
  reason_ = fmt::format("limits.max_steps = {:.3g} reached at t = {} ({} fast and {} slow "
                        "step attempts; raise [limits] max_steps or loosen the tolerances)",
                        settings_.max_steps, t, st.steps_fast + st.steps_fast_rejected,
                        st.steps_slow + st.steps_slow_rejected);
  return false;
}

// HTol (SUNAdaptController_MRIHTol as SUNDIALS 7.5.0 has it, sunadaptcontroller_
// mrihtol.c, with an I controller for the tolerance): the fast error of the slow
// attempt, accumulated as ARKODE's default ARK_ACCUMERROR_MAX (the largest accepted
// inner estimate) and put in units of the slow tolerance (times the inner rtol over the
// slow one, ARKodeGetAccumulatedError's scaling), dsm = tolfac (fast_rtol / rtol) max_k e_k,
// steers the factor as an order-0 I controller, tolfac' = tolfac / (bias dsm) (bias 1),
// kept within [tolfac / 20, 20 tolfac] and [1e-5, 1] (inner_max_relch, inner_min_tolfac,
// inner_max_tolfac defaults).
template <int N>
void MriAdaptive<N>::UpdateToleranceFactor() {
  constexpr double kMaxRelativeChange = 20.0, kMinFactor = 1e-5, kMaxFactor = 1.0;
  const double dsm = tolfac_ * (settings_.fast_rtol / settings_.rtol) * fast_err_max_;
  double next = dsm > 0.0 && std::isfinite(dsm) ? tolfac_ / (kErrorBias * std::max(dsm, 1e-10))
                                                 : tolfac_ * kMaxRelativeChange;
  next = std::clamp(next, tolfac_ / kMaxRelativeChange, tolfac_ * kMaxRelativeChange);
  tolfac_ = std::clamp(next, kMinFactor, kMaxFactor);
}

// ARKODE's first slow step (arkHin on MRIStep's full RHS fS + fF, rtol/atol).
template <int N>
double MriAdaptive<N>::InitialSlowStep(double t, const State& y, double tout) {
  const auto& f = this->rhs();
  f.Slow(t, y, F_[0]);
  have_F0_ = true;
  // F_ is zero on the fast entries and f_fast_ on the slow ones (component partition);
  // on an additive split both cover the state and add.
  f.Fast(t, y, f_fast_);
  v_new_ = F_[0] + f_fast_;
  for (int i = 0; i < this->dim(); ++i) w_[i] = settings_.rtol * std::abs(y[i]) + settings_.atol;
  auto full = [&](double tt, const State& yy, State& out) {
    out.setZero();  // Slow writes the slow entries only
    f.Slow(tt, yy, out);
    f.Fast(tt, yy, f_fast_);
    out += f_fast_;
  };
  return std::min(ArkodeInitialStep(t, tout, y, v_new_, w_, full, stage_, y_hat_), tout - t);
}

// ARKODE's first inner step (arkHin on the forced fast ODE, the inner tolerances).
template <int N>
double MriAdaptive<N>::InitialFastStep(double ta, double tb, double shift, double scale,
                                       const State& v) {
  for (int i = 0; i < this->dim(); ++i)
    w_[i] = tolfac_ * (settings_.fast_rtol * std::abs(v[i]) + settings_.atol);
  auto forced = [&](double tt, const State& vv, State& out) { Forced(tt, shift, scale, vv, out); };
  return ArkodeInitialStep(ta, tb, v, K_[0], w_, forced, stage_, v_err_);
}

template <int N>
double MriAdaptive<N>::SlowNorm(const State& x, const State& scale_from) const {
  double sum = 0.0;
  const int n = this->dim();
  for (int i = 0; i < n; ++i) {
    const double e = x[i] / (settings_.rtol * std::abs(scale_from[i]) + settings_.atol);
    sum += e * e;
  }
  return std::sqrt(sum / n);
}

template <int N>
bool MriAdaptive<N>::SlowStep(double t, double H, const State& y, bool estimate, double& err) {
  const auto& f = this->rhs();
  const int s = cp_.stages;
  fast_err_sum_ = 0.0;
  fast_err_max_ = 0.0;
  accumulate_ = true;
  z_[0] = y;
  if (!have_F0_) {
    f.Slow(t, y, F_[0]);
    have_F0_ = true;  // kept across a rejection: same (t, y)
  }
  if (cp_.family == MriCouplingFamily::kMerk) return SlowStepMerk(t, H, y, estimate, err);
  if (cp_.family == MriCouplingFamily::kStageRestart)
    return SlowStepRestart(t, H, y, estimate, err);
  for (int i = 1; i < s; ++i) {
    if (!Stage(i, i, t, H, cp_.c[static_cast<size_t>(i - 1)], cp_.c[static_cast<size_t>(i)],
               z_[static_cast<size_t>(i - 1)], z_[static_cast<size_t>(i)]))
      return false;
    // The last stage's fS is not used by any row (it is the next step's F_0).
    if (i < s - 1) f.Slow(t + cp_.c[static_cast<size_t>(i)] * H, z_[static_cast<size_t>(i)],
                          F_[static_cast<size_t>(i)]);
  }
  y_new_ = z_[static_cast<size_t>(s - 1)];
  if (!estimate) return true;
  accumulate_ = false;  // the embedding's fast solve is not part of y_{n+1}
  if (!Stage(s, s - 1, t, H, cp_.c[static_cast<size_t>(s - 2)], cp_.c[static_cast<size_t>(s - 1)],
             z_[static_cast<size_t>(s - 2)], y_hat_))
    return false;
  v_err_ = y_new_ - y_hat_;
  err = SlowNorm(v_err_, y);
  return true;
}

template <int N>
bool MriAdaptive<N>::Stage(int row, int ncols, double t, double H, double ca, double cb,
                           const State& start, State& out) {
  const auto r = static_cast<size_t>(row);
  const double dc = cb - ca;
  out = start;
  if (std::abs(dc) < 1e-14) {
    // No fast interval: z = start + H sum_j (sum_k W^k_ij / (k+1)) F_j.
    for (int j = 0; j < ncols; ++j) {
      double a = 0.0;
      for (int k = 0; k < cp_.nmat; ++k)
        a += cp_.W[static_cast<size_t>(k)][r][static_cast<size_t>(j)] / (k + 1);
      if (a != 0.0) out += (H * a) * F_[static_cast<size_t>(j)];
    }
    return true;
  }
  SetForcing(row, ncols, dc);
  return FastSolve(t + ca * H, t + cb * H, H, out);
}

template <int N>
void MriAdaptive<N>::SetForcing(int row, int ncols, double dc) {
  const auto r = static_cast<size_t>(row);
  for (int k = 0; k < cp_.nmat; ++k) {
    State& Rk = R_[static_cast<size_t>(k)];
    Rk.setZero();
    // Zero coefficients are skipped: F_j of a later stage may still hold the last step's.
    for (int j = 0; j < ncols; ++j) {
      const double w = cp_.W[static_cast<size_t>(k)][r][static_cast<size_t>(j)];
      if (w != 0.0) Rk += (w / dc) * F_[static_cast<size_t>(j)];
    }
  }
}

// The end of a MERK or MRI-SR step: err = || y_{n+1} - y^_{n+1} || (weights from y_n).
template <int N>
bool MriAdaptive<N>::EstimateFromEmbedding(const State& y, bool estimate, double& err) {
  accumulate_ = true;
  if (!estimate) return true;
  v_err_ = y_new_ - y_hat_;
  err = SlowNorm(v_err_, y);
  return true;
}

// MERK (mri_adaptive_tables.h), as SUNDIALS 7.2's mriStep_TakeStepMERK orders it: per
// stage group g, the forcing of its first row, r(theta) = sum_k theta^k sum_j W^k_ij F_j
// with theta = (t - t_n) / H (the rows of a group share it), and one fast solve from
// (t_n, y_n) through the group's abscissae c_i H in turn; each stage's end value is z_i
// and F_i = fS(t_n + c_i H, z_i) for the later groups, except the embedding (last stage
// of group ngroup-2: y^_{n+1}, skipped without an estimate) and the solution (last stage
// of the last group: y_{n+1}).  The embedding's inner errors are not accumulated (htol).
template <int N>
bool MriAdaptive<N>::SlowStepMerk(double t, double H, const State& y, bool estimate, double& err) {
  const auto& f = this->rhs();
  const int s = cp_.stages;
  for (int g = 0; g < cp_.ngroup; ++g) {
    const auto& members = cp_.group[static_cast<size_t>(g)];
    SetForcing(members[0], std::min(members[0], s), 1.0);
    group_state_ = y;
    double ta = t;
    for (size_t k = 0; k < members.size() && members[k] >= 0; ++k) {
      const int stage = members[k];
      const bool last = k + 1 == members.size() || members[k + 1] < 0;
      const bool embedding = last && g == cp_.ngroup - 2;
      const bool solution = last && g == cp_.ngroup - 1;
      if (embedding && !estimate) break;
      const double tb = t + (stage >= s ? 1.0 : cp_.c[static_cast<size_t>(stage)]) * H;
      accumulate_ = !embedding;
      if (!FastSolveForced(ta, tb, H, group_state_, t, H, k > 0)) return false;
      ta = tb;
      if (embedding) y_hat_ = group_state_;
      else if (solution) y_new_ = group_state_;
      else f.Slow(tb, group_state_, F_[static_cast<size_t>(stage)]);
    }
  }
  return EstimateFromEmbedding(y, estimate, err);
}

// MRI-SR (mri_adaptive_tables.h), as SUNDIALS 7.2's mriStep_TakeStepMRISR: stage
// i = 1 .. s (s: the embedding, abscissa 1; skipped without an estimate) solves from
// (t_n, y_n) over [t_n, t_n + c_i H] with r(theta) = (1 / c_i) sum_k theta^k
// sum_{j<i} W^k_ij F_j, theta = (t - t_n) / (c_i H), each solve a fresh inner start;
// F_i = fS at its end for i < s-1; z_{s-1} = y_{n+1}, z_s = y^_{n+1}.  With slow_implicit each stage's end
// value is corrected by SlowCorrection (the implicit slow part, G) before F_i and
// Fsi_i = F_i - fSE are formed; without it the explicit form (fSI = 0).
template <int N>
bool MriAdaptive<N>::SlowStepRestart(double t, double H, const State& y, bool estimate,
                                     double& err) {
  const auto& f = this->rhs();
  const int s = cp_.stages;
  if (slow_implicit_) {
    // Fsi_0 = F_0 - fSE(t_n, y_n); the Newton weights from y_n (control off: tight).
    SlowExplicitPart(t, y, slow_f_);
    Fsi_[0] = F_[0] - slow_f_;
    const bool fixed = settings_.controller == MriController::kOff;
    const double rtol = fixed ? kFixedNewtonRtol : settings_.rtol;
    const double atol = fixed ? kFixedNewtonAtol : settings_.atol;
    slow_ewt_ = (rtol * y.cwiseAbs()).array() + atol;
    slow_jac_fresh_ = false;
  }
  for (int i = 1; i <= s; ++i) {
    const bool solution = i == s - 1, embedding = i == s;
    if (embedding && !estimate) break;
    const double ci = embedding ? 1.0 : cp_.c[static_cast<size_t>(i)];
    SetForcing(i, std::min(i, s), ci);
    group_state_ = y;
    accumulate_ = !embedding;
    if (!FastSolveForced(t, t + ci * H, H, group_state_, t, ci * H, false)) return false;
    if (slow_implicit_ && !SlowCorrection(i, t + ci * H, H, group_state_)) return false;
    if (embedding) {
      y_hat_ = group_state_;
    } else if (solution) {
      y_new_ = group_state_;
    } else {
      f.Slow(t + ci * H, group_state_, F_[static_cast<size_t>(i)]);
      if (slow_implicit_) {
        SlowExplicitPart(t + ci * H, group_state_, slow_f_);
        Fsi_[static_cast<size_t>(i)] = F_[static_cast<size_t>(i)] - slow_f_;
      }
    }
  }
  return EstimateFromEmbedding(y, estimate, err);
}

template <int N>
void MriAdaptive<N>::SlowExplicitPart(double t, const State& z, State& out) const {
  if (settings_.slow_implicit == MriSlowImplicit::kAll) out.setZero();
  else if (explicit_part_ != nullptr) explicit_part_->Evaluate(t, z, out);
  else this->rhs().SlowExplicit(t, z, out);  // a three-way split
}

template <int N>
void MriAdaptive<N>::SlowImplicitPart(double t, const State& z, State& out) {
  if (settings_.slow_implicit == MriSlowImplicit::kSplit && explicit_part_ == nullptr) {
    this->rhs().SlowImplicit(t, z, out);  // a three-way split
    return;
  }
  out.setZero();  // on a component partition Slow writes the slow entries only
  this->rhs().Slow(t, z, out);
  if (explicit_part_ != nullptr) {
    explicit_part_->Evaluate(t, z, slow_d_);
    out -= slow_d_;
  }
}

// J_SI = dfSI/dy at (t, z): see mri_adaptive.h.
template <int N>
void MriAdaptive<N>::RefreshSlowJacobian(double t, const State& z) {
  const auto& f = this->rhs();
  const int n = this->dim();
  if (f.additive_split() != nullptr) {
    if (settings_.slow_implicit == MriSlowImplicit::kSplit) {
      f.SlowImplicitJacobian(t, z, slow_jac_);
    } else {
      f.Jacobian(t, z, slow_jac_);
      f.FastJacobian(t, z, slow_work_);
      slow_jac_ -= slow_work_;
    }
  } else {
    f.Jacobian(t, z, slow_jac_);
    for (int i = 0; i < n; ++i)
      if (f.fast_set().has(i)) slow_jac_.row(i).setZero();
    if (explicit_part_ != nullptr) {
      slow_work_.setZero();
      explicit_part_->Jacobian(t, z, slow_work_);
      slow_jac_ -= slow_work_;
    }
  }
  slow_jac_fresh_ = true;
  slow_lu_hg_ = 0.0;  // refactor with the new J_SI
}

template <int N>
double MriAdaptive<N>::SlowNewtonNorm(const State& d) const {
  return std::sqrt((d.array() / slow_ewt_.array()).square().mean());
}

// The implicit slow correction of MRI-SR stage i (mri_adaptive.h): z holds v_i on entry.
template <int N>
bool MriAdaptive<N>::SlowCorrection(int i, double ti, double H, State& z) {
  const auto ui = static_cast<size_t>(i);
  const int s = cp_.stages;
  slow_data_ = z;
  // Fsi_{s-1} (the solution's) is never formed; no row uses it.
  for (int j = 0; j < std::min(i, s - 1); ++j) {
    const double g = cp_.G[ui][static_cast<size_t>(j)];
    if (g != 0.0) slow_data_ += (H * g) * Fsi_[static_cast<size_t>(j)];
  }
  const double gii = i < s ? cp_.G[ui][ui] : 0.0;
  if (std::abs(gii) <= 100.0 * std::numeric_limits<double>::epsilon()) {
    z = slow_data_;
    return true;
  }
  auto& stats = this->mutable_stats();
  const bool fixed = settings_.controller == MriController::kOff;
  const double hg = H * gii;
  const int max_iters = fixed ? kMaxNewtonItersFixed : kMaxNewtonIters;
  z = slow_data_ + hg * Fsi_[ui - 1];  // predictor
  const State start = z;
  for (int attempt = 0; attempt < 2; ++attempt) {
    if (fixed || !slow_jac_fresh_ || attempt > 0) RefreshSlowJacobian(ti, z);
    if (slow_lu_hg_ == 0.0 || std::abs(hg / slow_lu_hg_ - 1.0) > kRefactorChange) {
      slow_newton_ = -hg * slow_jac_;
      slow_newton_.diagonal().array() += 1.0;
      slow_lu_.compute(slow_newton_);
      slow_lu_hg_ = hg;
      ++stats.linear_setups;
    }
    double crate = 1.0, del_prev = 0.0;
    for (int it = 0; it < max_iters; ++it) {
      SlowImplicitPart(ti, z, slow_f_);
      slow_d_ = slow_lu_.solve((slow_data_ + hg * slow_f_ - z).eval());
      ++stats.linear_solves;
      z += slow_d_;
      const double del = SlowNewtonNorm(slow_d_);
      if (!std::isfinite(del)) break;
      if (it > 0) {
        crate = std::max(kRateDown * crate, del / del_prev);
        if (del > kDivergence * del_prev) break;
      }
      if (del * std::min(1.0, crate) <= kNewtonCoef) return true;
      del_prev = del;
    }
    z = start;
  }
  ++stats.convergence_failures;
  reason_ = fmt::format("Newton on the implicit slow part did not converge at t = {} (stage {} "
                        "of {}, H = {:.3g})", ti, i, cp_.name, H);
  return false;
}

// fF(t, v) + r(t), r(t) = sum_k theta^k R_k, theta = (t - ta) / span.
template <int N>
void MriAdaptive<N>::Forced(double t, double ta, double span, const State& v, State& k) {
  this->rhs().Fast(t, v, f_fast_);
  const double theta = (t - ta) / span;
  k = f_fast_ + R_[0];
  double power = 1.0;
  for (int j = 1; j < cp_.nmat; ++j) {
    power *= theta;
    k += power * R_[static_cast<size_t>(j)];
  }
}

template <int N>
void MriAdaptive<N>::Forcing(double t, double ta, double span, State& r) const {
  const double theta = (t - ta) / span;
  r = R_[0];
  double power = 1.0;
  for (int j = 1; j < cp_.nmat; ++j) {
    power *= theta;
    r += power * R_[static_cast<size_t>(j)];
  }
}

template <int N>
void MriAdaptive<N>::RefreshJacobian(double t, const State& v) {
  if (this->rhs().additive_split() != nullptr) this->rhs().FastJacobian(t, v, jac_);
  else this->rhs().Jacobian(t, v, jac_);
  const int nf = static_cast<int>(fast_index_.size());
  for (int b = 0; b < nf; ++b)
    for (int a = 0; a < nf; ++a)
      jff_(a, b) = jac_(fast_index_[static_cast<size_t>(a)], fast_index_[static_cast<size_t>(b)]);
  have_jac_ = jac_fresh_ = true;
  steps_since_jac_ = 0;
  lu_hg_ = 0.0;  // refactor with the new J_FF
}

template <int N>
void MriAdaptive<N>::Factor(double hg) {
  newton_ = -hg * jff_;
  newton_.diagonal().array() += 1.0;
  lu_.compute(newton_);
  lu_hg_ = hg;
  ++this->mutable_stats().linear_setups;
}

// Weighted RMS over the fast entries: the inner tolerances (adaptive) or the fixed
// steps' tight Newton tolerances, weights from the inner step's start.
template <int N>
double MriAdaptive<N>::NewtonNorm(const Eigen::VectorXd& d, const State& v) const {
  const bool fixed = settings_.m > 0;
  const double rtol = fixed ? kFixedNewtonRtol : tolfac_ * settings_.fast_rtol;
  const double atol = fixed ? kFixedNewtonAtol : tolfac_ * settings_.atol;
  double sum = 0.0;
  for (Eigen::Index a = 0; a < d.size(); ++a) {
    const double e = d[a] / (rtol * std::abs(v[fast_index_[static_cast<size_t>(a)]]) + atol);
    sum += e * e;
  }
  return d.size() == 0 ? 0.0 : std::sqrt(sum / static_cast<double>(d.size()));
}

template <int N>
bool MriAdaptive<N>::ImplicitStage(int i, double ti, double h, double ta, double span,
                                   const State& v) {
  auto& stats = this->mutable_stats();
  const auto ui = static_cast<size_t>(i);
  const double hg = h * tab_.A[ui][ui];
  const int nf = static_cast<int>(fast_index_.size());
  const int max_iters = settings_.m > 0 ? kMaxNewtonItersFixed : kMaxNewtonIters;
  Forcing(ti, ta, span, r_now_);
  // Predictor: the previous stage's derivative; the entries outside the fast group are
  // exact (g = r there).
  predictor_ = stage_ + hg * K_[ui - 1];
  for (int j : other_index_) predictor_[j] = stage_[j] + hg * r_now_[j];
  for (int attempt = 0; attempt < 2; ++attempt) {
    if (lu_hg_ == 0.0 || std::abs(hg / lu_hg_ - 1.0) > kRefactorChange) Factor(hg);
    w_ = predictor_;  // the iterate Y
    double crate = 1.0, del_prev = 0.0;
    bool converged = false;
    for (int it = 0; it < max_iters; ++it) {
      this->rhs().Fast(ti, w_, f_fast_);
      for (int a = 0; a < nf; ++a) {
        const int j = fast_index_[static_cast<size_t>(a)];
        res_[a] = -(w_[j] - stage_[j] - hg * (f_fast_[j] + r_now_[j]));
      }
      delta_ = lu_.solve(res_);
      ++stats.linear_solves;
      for (int a = 0; a < nf; ++a) w_[fast_index_[static_cast<size_t>(a)]] += delta_[a];
      const double del = NewtonNorm(delta_, v);
      if (!std::isfinite(del)) break;
      if (it > 0) {
        crate = std::max(kRateDown * crate, del / del_prev);
        if (del > kDivergence * del_prev) break;
      }
      if (del * std::min(1.0, crate) <= kNewtonCoef) {
        converged = true;
        break;
      }
      del_prev = del;
    }
    if (converged) {
      K_[ui] = (w_ - stage_) / hg;
      stage_ = w_;
      return true;
    }
    // A stale J_FF first: refresh it at the step's start and try once more.
    if (jac_fresh_) break;
    RefreshJacobian(ti - tab_.c[ui] * h, v);
  }
  newton_failed_ = true;
  return false;
}

template <int N>
double MriAdaptive<N>::InnerStep(double tk, double h, double ta, double span, const State& v,
                                 bool estimate) {
  const int S = tab_.stages;
  newton_failed_ = false;
  if (implicit_) {
    jac_fresh_ = false;
    if (!have_jac_ || steps_since_jac_ >= kJacobianAge) RefreshJacobian(tk, v);
  }
  if (!k0_valid_) {
    Forced(tk, ta, span, v, K_[0]);  // the tables' first stage is explicit (A_00 = 0)
    k0_valid_ = true;
  }
  for (int i = 1; i < S; ++i) {
    const auto ui = static_cast<size_t>(i);
    stage_ = v;
    for (int j = 0; j < i; ++j) {
      const double a = tab_.A[ui][static_cast<size_t>(j)];
      if (a != 0.0) stage_ += (h * a) * K_[static_cast<size_t>(j)];
    }
    if (implicit_ && tab_.A[ui][ui] != 0.0) {
      if (!ImplicitStage(i, tk + tab_.c[ui] * h, h, ta, span, v))
        return std::numeric_limits<double>::infinity();
    } else {
      Forced(tk + tab_.c[ui] * h, ta, span, stage_, K_[ui]);
      // An implicit table without fast states: g = r(t) does not depend on v, so the
      // stage is explicit, Y_i = b_i + h A_ii r(t_i) (no Newton, no Jacobian).
      if (tab_.A[ui][ui] != 0.0) stage_ += (h * tab_.A[ui][ui]) * K_[ui];
    }
  }
  if (tab_.fsal) {
    v_new_ = stage_;  // the last stage is the solution (A's last row = b)
  } else {
    v_new_ = v;
    for (int j = 0; j < S; ++j) {
      const double b = tab_.b[static_cast<size_t>(j)];
      if (b != 0.0) v_new_ += (h * b) * K_[static_cast<size_t>(j)];
    }
  }
  if (!estimate) return 0.0;
  // Weighted RMS of h sum_j (b_j - bhat_j) K_j, over the whole state for erk (the inner
  // ERKStep's norm: its state is the full vector, the slow entries following the
  // forcing), over the fast components for dirk (as it was built and measured).
  const double rtol = tolfac_ * settings_.fast_rtol, atol = tolfac_ * settings_.atol;
  auto term = [&](int i) {
    double e = 0.0;
    for (int j = 0; j < S; ++j)
      e += (tab_.b[static_cast<size_t>(j)] - tab_.bhat[static_cast<size_t>(j)]) * K_[static_cast<size_t>(j)][i];
    e *= h / (rtol * std::abs(v[i]) + atol);
    return e * e;
  };
  double sum = 0.0;
  if (implicit_) {
    for (int i : fast_index_) sum += term(i);
    return std::sqrt(sum / static_cast<double>(fast_index_.size()));
  }
  const int n = this->dim();
  for (int i = 0; i < n; ++i) sum += term(i);
  return std::sqrt(sum / n);
}

template <int N>
bool MriAdaptive<N>::FastSolve(double ta, double tb, double H, State& v) {
  return FastSolveForced(ta, tb, H, v, ta, tb - ta, false);
}

template <int N>
bool MriAdaptive<N>::FastSolveForced(double ta, double tb, double H, State& v, double shift,
                                     double scale, bool resume) {
  auto& stats = this->mutable_stats();
  const double span = tb - ta;
  if (!resume) k0_valid_ = false;  // a new forcing polynomial
  if (settings_.m > 0) {
    // Fixed steps h = H/m from ta, the last one shortened into tb (as ARKStep at a
    // fixed step with a stop time).
    if (!WithinStepLimit(ta)) return false;
    const double h = H / settings_.m;
    const auto steps = static_cast<std::int64_t>(std::ceil(span / h * (1.0 - 1e-12)));
    for (std::int64_t k = 0; k < steps; ++k) {
      const double tk = ta + static_cast<double>(k) * h;
      const double hk = k + 1 < steps ? h : tb - tk;
      k0_valid_ = false;
      InnerStep(tk, hk, shift, scale, v, false);
      if (newton_failed_) {
        stats.steps_fast += k;
        ++stats.convergence_failures;
        reason_ = fmt::format("Newton did not converge in the inner step at t = {} (fixed "
                              "inner step h = {:.3g}, {} iterations)",
                              tk, hk, kMaxNewtonItersFixed);
        return false;
      }
      if (implicit_) ++steps_since_jac_;
      v = v_new_;
    }
    stats.steps_fast += steps;
    if (!v.allFinite()) {
      reason_ = fmt::format("non-finite fast solution at t = {} (fixed inner step H/m = {:.3g})", tb, h);
      return false;
    }
    return true;
  }
  // Adaptive.  erk: as SUNDIALS' inner ERKStep, reset at every stage solve (ARKodeReset):
  // a fresh first step (arkHin), first-step growth, kFastControl.  dirk: the proposal
  // carries over from the previous solve, kDirkControl.
  const int p = tab_.embedding_order;
  const StepControl& control = implicit_ ? kDirkControl : kFastControl;
  double t = ta;
  double etamax = control.first_growth;
  if (!implicit_) {
    const bool carry = (settings_.single_rate || resume) && h_fast_ > 0.0;
    // Continuing a solve with an FSAL table: K_[0] is already the derivative at ta.
    if (!(resume && k0_valid_)) Forced(ta, shift, scale, v, K_[0]);
    k0_valid_ = true;
    if (carry) {
      // Single-rate (erk-adaptive): one solve per output interval continues the last,
      // as ERKStep does across output times (no reset, no first-step estimate); a MERK
      // group's later stages continue the group's solve the same way.
      etamax = control.growth;
    } else {
      h_fast_ = InitialFastStep(ta, tb, shift, scale, v);
    }
  } else if (h_fast_ <= 0.0) {
    h_fast_ = 0.1 * span;
  }
  int rejections = 0;
  std::int64_t steps = 0;
  while (t < tb) {
    if (!WithinStepLimit(t)) return false;
    const bool to_end = t + 1.01 * h_fast_ >= tb;
    const double h = to_end ? tb - t : h_fast_;
    const double err = InnerStep(t, h, shift, scale, v, true);
    if (newton_failed_) {
      // Newton failed with a fresh J_FF: a convergence failure, h / 4 (K_[0] stays).
      ++stats.convergence_failures;
      h_fast_ = kConvergenceCut * h;
      if (++rejections > kMaxRejections || h_fast_ < 1e-14 * std::max(1.0, std::abs(t))) {
        reason_ = fmt::format("inner Newton failed at t = {}: {} failures in a row, h = {:.3g}",
                              t, rejections, h);
        return false;
      }
      continue;
    }
    if (err <= 1.0 && v_new_.allFinite()) {
      if (implicit_) ++steps_since_jac_;
      t = to_end ? tb : t + h;
      v = v_new_;
      if (tab_.fsal) std::swap(K_[0], K_[static_cast<size_t>(tab_.stages - 1)]);
      else k0_valid_ = false;
      const double factor = Eta(err, p, control, etamax);
      etamax = control.growth;
      h_fast_ = to_end && factor >= 1.0 ? std::max(h_fast_, h * factor) : h * factor;
      ++stats.steps_fast;
      if (accumulate_) {
        fast_err_sum_ += err;
        fast_err_max_ = std::max(fast_err_max_, err);
      }
      rejections = 0;
      if (++steps > kMaxInnerSteps) {
        reason_ = fmt::format("more than {} inner steps in one stage interval at t = {}",
                              kMaxInnerSteps, t);
        return false;
      }
    } else {
      ++stats.steps_fast_rejected;
      ++stats.error_test_failures;
      etamax = 1.0;
      if (++rejections >= control.max_failures) {
        reason_ = fmt::format("inner step control failed at t = {}: {} error test failures in "
                              "a row, error estimate {:.3g} at h = {:.3g}",
                              t, rejections, err, h);
        return false;
      }
      double factor = Eta(std::isfinite(err) ? err : 1e10, p, control, 1.0);
      if (rejections >= control.small_nef) factor = std::min(factor, control.cut_after_failures);
      h_fast_ = h * factor;
      if (h_fast_ < 1e-14 * std::max(1.0, std::abs(t))) {
        reason_ = fmt::format("inner step h = {:.3g} at the roundoff of t = {} (error "
                              "estimate {:.3g})", h_fast_, t, err);
        return false;
      }
    }
  }
  return true;
}

template class MriAdaptive<2>;
template class MriAdaptive<12>;
template class MriAdaptive<16>;
template class MriAdaptive<kDynamic>;

}  // namespace quadmr
