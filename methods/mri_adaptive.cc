#include "methods/mri_adaptive.h"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>

#include "core/errors.h"

namespace quadmr {

namespace {

constexpr const char* kDefaultCoupling = "ERK33a";
constexpr int kDefaultFixedFactor = 4;  // as arkode-mri
// Slow I controller (Fish & Reynolds' decoupled controller, slow level).
constexpr double kSlowSafety = 0.85, kSlowMaxGrowth = 10.0, kSlowMinShrink = 0.2;
// Inner I controller.
constexpr double kFastSafety = 0.9, kFastMaxGrowth = 5.0, kFastMinShrink = 0.2;
constexpr int kMaxRejections = 30;  // in a row, either level: then the run fails
constexpr std::int64_t kMaxInnerSteps = 10'000'000;  // per stage interval

std::vector<std::string> CouplingNames() {
  std::vector<std::string> v;
  for (const auto& c : MriGarkCouplings()) v.push_back(c.name);
  return v;
}

std::vector<std::string> InnerTableNames(bool embedded_only) {
  std::vector<std::string> v;
  for (const auto& t : InnerRkTables())
    if (!embedded_only || t.embedding_order > 0) v.push_back(t.name);
  return v;
}

// A controller's step factor from a weighted error e (1 = the tolerance).
double StepFactor(double err, int embedding_order, double safety, double min_shrink,
                  double max_growth) {
  if (!std::isfinite(err)) return min_shrink;
  if (err <= 0.0) return max_growth;
  return std::clamp(safety * std::pow(err, -1.0 / (embedding_order + 1)), min_shrink, max_growth);
}

}  // namespace

MriAdaptiveSettings ParseMriAdaptive(const IntegratorOptions& o) {
  MriAdaptiveSettings s;
  const std::string coupling = o.coupling.value_or(kDefaultCoupling);
  s.coupling = FindMriGarkCoupling(coupling);
  if (s.coupling == nullptr) ThrowUnknownChoice("integrator.coupling", coupling, CouplingNames());
  const std::string inner = o.inner.value_or("erk");
  if (inner != "erk") ThrowUnknownChoice("integrator.inner", inner, {"erk"});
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
  if (s.controller == MriController::kOff && s.m > 0 && (o.rtol || o.atol))
    throw InputError(fmt::format(
        "integrator.{}: tolerances on a fixed-step run (controller = off with fixed inner "
        "steps m: nothing is controlled; leave out H for the adaptive method)",
        o.rtol ? "rtol" : "atol"));
  s.rtol = o.rtol.value_or(s.rtol);
  s.atol = o.atol.value_or(s.atol);
  const bool low_order = s.coupling->order <= 3;
  const std::string table =
      o.inner_table.value_or(s.m > 0 ? (low_order ? "rk3" : "rk4") : (low_order ? "bs32" : "dp54"));
  s.inner = FindInnerRkTable(table);
  if (s.inner == nullptr) ThrowUnknownChoice("integrator.inner_table", table, InnerTableNames(false));
  if (s.m == 0 && s.inner->embedding_order == 0)
    throw InputError(fmt::format(
        "integrator.inner_table: {} has no embedded error estimate, so it cannot control the "
        "adaptive inner step; valid here: {} (or give m for fixed inner steps H/m)",
        table, fmt::join(InnerTableNames(true), ", ")));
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
  for (State* v : {&y_new_, &y_hat_, &v_new_, &v_err_, &stage_, &f_fast_, &w_}) v->setZero(n);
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
}

template <int N>
bool MriAdaptive<N>::DoAdvanceTo(double tout) {
  if (tout == this->t()) return true;
  if (!(tout > this->t()))
    return this->Fail(this->t(), this->y(),
                      fmt::format("output time {} is before the current time {}", tout, this->t()));
  return settings_.controller == MriController::kOff ? AdvanceFixed(tout) : AdvanceAdaptive(tout);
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
    this->set_point(t_next, y_new_);
  }
  return true;
}

template <int N>
bool MriAdaptive<N>::AdvanceAdaptive(double tout) {
  const int p = cp_.embedding_order;
  auto& stats = this->mutable_stats();
  bool last_rejected = false;
  int rejections = 0;
  while (this->t() < tout) {
    const double t = this->t();
    if (H_next_ <= 0.0) H_next_ = InitialSlowStep(t, this->y(), tout);
    // Land on tout exactly; stretch by up to 1 % rather than leave a sliver.
    const bool to_end = t + 1.01 * H_next_ >= tout;
    const double H = to_end ? tout - t : H_next_;
    double err = 0.0;
    if (!SlowStep(t, H, this->y(), true, err)) return this->Fail(t, this->y(), reason_);
    if (settings_.controller == MriController::kHtol) UpdateToleranceFactor();
    if (err <= 1.0) {
      const double t_next = to_end ? tout : t + H;
      if (settings_.propagate_embedding) y_new_ = y_hat_;
      std::string reason = this->system().CheckState(t_next, y_new_);
      if (!reason.empty()) return this->Fail(t_next, y_new_, std::move(reason));
      double factor = StepFactor(err, p, kSlowSafety, kSlowMinShrink, kSlowMaxGrowth);
      if (last_rejected) factor = std::min(factor, 1.0);
      // A step cut short to reach tout does not shrink the next proposal.
      H_next_ = to_end && factor >= 1.0 ? std::max(H_next_, H * factor) : H * factor;
      ++stats.steps_slow;
      have_F0_ = false;
      last_rejected = false;
      rejections = 0;
      this->set_point(t_next, y_new_);
    } else {
      ++stats.steps_slow_rejected;
      ++stats.error_test_failures;
      last_rejected = true;
      H_next_ = H * StepFactor(err, p, kSlowSafety, kSlowMinShrink, 1.0);
      if (++rejections > kMaxRejections || H_next_ < 1e-14 * std::max(1.0, std::abs(t)))
        return this->Fail(t, this->y(),
                          fmt::format("slow step control failed: {} rejections in a row, "
                                      "error estimate {:.3g} at H = {:.3g}",
                                      rejections, err, H));
    }
  }
  return true;
}

// HTol: the fast error accumulated over the slow attempt, in units of the slow
// tolerance, steers the fast tolerance factor (I controller of order 0, bias 1.5).
template <int N>
void MriAdaptive<N>::UpdateToleranceFactor() {
  constexpr double kBias = 1.5, kMaxRelativeChange = 20.0, kMinFactor = 1e-5, kMaxFactor = 1.0;
  const double dsm = tolfac_ * fast_err_sum_;
  double next = dsm > 0.0 && std::isfinite(dsm) ? tolfac_ / (kBias * dsm)
                                                 : tolfac_ * kMaxRelativeChange;
  next = std::clamp(next, tolfac_ / kMaxRelativeChange, tolfac_ * kMaxRelativeChange);
  tolfac_ = std::clamp(next, kMinFactor, kMaxFactor);
}

// Hairer, Norsett & Wanner's starting step (Solving ODEs I, II.4) on fS, order q.
template <int N>
double MriAdaptive<N>::InitialSlowStep(double t, const State& y, double tout) {
  const auto& f = this->rhs();
  f.Slow(t, y, F_[0]);
  have_F0_ = true;
  const double d0 = SlowNorm(y, y), d1 = SlowNorm(F_[0], y);
  double h0 = (d0 < 1e-5 || d1 < 1e-5) ? 1e-6 : 0.01 * d0 / d1;
  h0 = std::min(h0, tout - t);
  stage_ = y + h0 * F_[0];
  f.Slow(t + h0, stage_, y_hat_);
  v_err_ = y_hat_ - F_[0];
  const double d2 = SlowNorm(v_err_, y) / h0;
  const double dmax = std::max(d1, d2);
  const double h1 = dmax <= 1e-15 ? std::max(1e-6, 1e-3 * h0)
                                  : std::pow(0.01 / dmax, 1.0 / cp_.order);
  return std::min({100.0 * h0, h1, tout - t});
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
  accumulate_ = true;
  z_[0] = y;
  if (!have_F0_) {
    f.Slow(t, y, F_[0]);
    have_F0_ = true;  // kept across a rejection: same (t, y)
  }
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
  for (int k = 0; k < cp_.nmat; ++k) {
    State& Rk = R_[static_cast<size_t>(k)];
    Rk.setZero();
    for (int j = 0; j < ncols; ++j) {
      const double w = cp_.W[static_cast<size_t>(k)][r][static_cast<size_t>(j)];
      if (w != 0.0) Rk += (w / dc) * F_[static_cast<size_t>(j)];
    }
  }
  return FastSolve(t + ca * H, t + cb * H, H, out);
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
double MriAdaptive<N>::InnerStep(double tk, double h, double ta, double span, const State& v,
                                 bool estimate) {
  const int S = tab_.stages;
  if (!k0_valid_) {
    Forced(tk, ta, span, v, K_[0]);
    k0_valid_ = true;
  }
  for (int i = 1; i < S; ++i) {
    const auto ui = static_cast<size_t>(i);
    stage_ = v;
    for (int j = 0; j < i; ++j) {
      const double a = tab_.A[ui][static_cast<size_t>(j)];
      if (a != 0.0) stage_ += (h * a) * K_[static_cast<size_t>(j)];
    }
    Forced(tk + tab_.c[ui] * h, ta, span, stage_, K_[ui]);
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
  // Weighted RMS of h sum_j (b_j - bhat_j) K_j over the fast components.
  if (fast_index_.empty()) return 0.0;
  double sum = 0.0;
  for (int i : fast_index_) {
    double e = 0.0;
    for (int j = 0; j < S; ++j)
      e += (tab_.b[static_cast<size_t>(j)] - tab_.bhat[static_cast<size_t>(j)]) * K_[static_cast<size_t>(j)][i];
    e *= h / (tolfac_ * (settings_.rtol * std::abs(v[i]) + settings_.atol));
    sum += e * e;
  }
  return std::sqrt(sum / static_cast<double>(fast_index_.size()));
}

template <int N>
bool MriAdaptive<N>::FastSolve(double ta, double tb, double H, State& v) {
  auto& stats = this->mutable_stats();
  const double span = tb - ta;
  k0_valid_ = false;  // a new forcing polynomial
  if (settings_.m > 0) {
    // Fixed steps h = H/m from ta, the last one shortened into tb (as ARKStep at a
    // fixed step with a stop time).
    const double h = H / settings_.m;
    const auto steps = static_cast<std::int64_t>(std::ceil(span / h * (1.0 - 1e-12)));
    for (std::int64_t k = 0; k < steps; ++k) {
      const double tk = ta + static_cast<double>(k) * h;
      const double hk = k + 1 < steps ? h : tb - tk;
      k0_valid_ = false;
      InnerStep(tk, hk, ta, span, v, false);
      v = v_new_;
    }
    stats.steps_fast += steps;
    if (!v.allFinite()) {
      reason_ = fmt::format("non-finite fast solution at t = {} (fixed inner step H/m = {:.3g})", tb, h);
      return false;
    }
    return true;
  }
  // Adaptive: the I controller on the embedded estimate; the proposal carries over.
  const int p = tab_.embedding_order;
  double t = ta;
  if (h_fast_ <= 0.0) h_fast_ = 0.1 * span;
  int rejections = 0;
  std::int64_t steps = 0;
  while (t < tb) {
    const bool to_end = t + 1.01 * h_fast_ >= tb;
    const double h = to_end ? tb - t : h_fast_;
    const double err = InnerStep(t, h, ta, span, v, true);
    if (err <= 1.0 && v_new_.allFinite()) {
      t = to_end ? tb : t + h;
      v = v_new_;
      if (tab_.fsal) std::swap(K_[0], K_[static_cast<size_t>(tab_.stages - 1)]);
      else k0_valid_ = false;
      const double factor = StepFactor(err, p, kFastSafety, kFastMinShrink,
                                       rejections > 0 ? 1.0 : kFastMaxGrowth);
      h_fast_ = to_end && factor >= 1.0 ? std::max(h_fast_, h * factor) : h * factor;
      ++stats.steps_fast;
      if (accumulate_) fast_err_sum_ += err;
      rejections = 0;
      if (++steps > kMaxInnerSteps) {
        reason_ = fmt::format("more than {} inner steps in one stage interval at t = {}",
                              kMaxInnerSteps, t);
        return false;
      }
    } else {
      ++stats.steps_fast_rejected;
      ++stats.error_test_failures;
      h_fast_ = h * StepFactor(std::isfinite(err) ? err : 1e10, p, kFastSafety, kFastMinShrink, 1.0);
      if (++rejections > kMaxRejections || h_fast_ < 1e-14 * std::max(1.0, std::abs(t))) {
        reason_ = fmt::format("inner step control failed at t = {}: {} rejections in a row, "
                              "error estimate {:.3g} at h = {:.3g}",
                              t, rejections, err, h);
        return false;
      }
    }
  }
  return true;
}

template class MriAdaptive<2>;
template class MriAdaptive<12>;
template class MriAdaptive<kDynamic>;

}  // namespace quadmr
