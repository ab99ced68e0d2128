#pragma once
// `mri-adaptive` (SPEC 2): a hand-written explicit MRI-GARK method with an embedded slow
// error estimate, an adaptive slow step and an adaptive inner (fast) method.
//
// Split.  The component partition becomes an additive split, as for arkode-mri:
//   fS = f with the fast entries zeroed (CountingRhs::Slow: only slow components),
//   fF = f with the slow entries zeroed (CountingRhs::Fast: only fast components).
//
// Slow method: an explicit MRI-GARK coupling (Sandu, "A class of multirate
// infinitesimal GARK methods", SIAM J. Numer. Anal. 57 (2019) 2300-2327) with s stages,
// abscissae c_0 = 0 <= ... <= c_{s-1} = 1 and coupling matrices W^k (tables in
// methods/mri_adaptive_tables.h; coefficients as published with SUNDIALS 7.2):
//   z_0 = y_n,  F_j = fS(t_n + c_j H, z_j),
//   stage i = 1 .. s-1, dc_i = c_i - c_{i-1} > 0: solve on [t_n + c_{i-1} H, t_n + c_i H]
//     v' = fF(t, v) + r_i(t),  v(t_n + c_{i-1} H) = z_{i-1},  z_i = v(t_n + c_i H),
//     r_i(t) = sum_k theta^k R_{i,k},  R_{i,k} = (1/dc_i) sum_{j<i} W^k_ij F_j,
//     theta = (t - t_n - c_{i-1} H) / (dc_i H) in [0, 1]
//   (MRIStep 6.4.1's inner forcing, mriStep_ComputeInnerForcing: the polynomial in the
//   normalised time that the inner ARKStep adds to fF);
//   stage i with dc_i = 0: z_i = z_{i-1} + H sum_{j<i} (sum_k W^k_ij / (k + 1)) F_j
//   (MRIStep's explicit "no fast" stage: the exact integral of the same polynomial);
//   y_{n+1} = z_{s-1}  (order q: ERK22b 2, ERK33a 3, ERK45a 4).
// Embedding: row s of W taken as a stage from z_{s-2} over [c_{s-2}, 1], giving y^_{n+1}
// (order p = q - 1); it costs one more fast solve over the last stage interval (none for
// ERK22b, whose embedding is z_1).  The slow error estimate is
//   e = || y_{n+1} - y^_{n+1} ||,  || x || = sqrt( (1/n) sum_i (x_i / (rtol |y_n,i| + atol))^2 )
// (the weighted RMS norm of SUNDIALS, weights from the step's start).
// Limitation (measured, tests/mri_adaptive_test.cc Erk45a*): on a fast group that is
// stiff relative to the stage intervals (quadrotor-rotors at tau_m = 0.5 ms, H of a few
// tau_m and up) ERK45a's estimate misses most of its local error: its global error over
// rtol grows from 12 at rtol 1e-4 to 490 at 1e-10 (ERK33a's 7 to 35, as on non-stiff
// problems; README).  Not a transcription error: the method rows equal SUNDIALS 6.4.1's,
// the embedding row SUNDIALS 7.x's arkode_mri_tables.def, and both converge with orders
// 4 and 3 on kpr and on the non-stiff rotors (tau_m = 20 ms).  The cause is the
// embedding's design.  A stiff fast state w' = (h(x) - w) / tau lags its quasi-steady
// value by tau dh/dt, so at a stage's end its error is tau h'(x) times the error of the
// slow path's end slope, the forcing's end value r(theta = 1), not its integral.  For
// F_j = F(t_n + c_j H), ERK45a's last method row and its embedding row both end at
// F - 0.60 H F' + O(H^2) (the true slope is F + H F'), so y_{n+1} and y^_{n+1} carry the
// same O(tau H) error in the fast group and their difference sees only O(tau H^2) of it
// (one step of H = 4 tau_m from the exact state: true / estimate 11 to 27, the missed
// part all in the rotor speeds).  ERK33a's two rows end at F + H F' / 3 and
// F + 5 H F' / 6, so its difference sees the O(tau H) term (true / estimate 0.8 to 1.4).
// Tried and not adopted: an extra check that solves the last interval again with the
// forcing's end value moved to fS(t_{n+1}, y_{n+1}) (same integral) and compares the
// fast entries.  It makes ERK45a follow rtol on the stiff rotors (error / rtol 11 to
// 28) but then ERK45a needs ERK33a's slow steps (9562 against 2582 at 1e-10: the true
// local error is O(tau H) there, order reduction), and on the non-stiff rotors, where
// the embedding was right, it takes 2.4x more slow steps (error / rtol 12 -> 2.7).  So
// on a stiff fast group ERK45a has no gain over ERK33a:
// use ERK33a (the default) there; ERK45a's points in the studies stand at their
// measured error, not at their tolerance.
//
// Other slow methods (`coupling`, issue 33; tables, families and their math in
// methods/mri_adaptive_tables.h, stage loops in SlowStepMerk / SlowStepRestart, read from
// SUNDIALS 7.2's mriStep_TakeStepMERK and mriStep_TakeStepMRISR):
//   MERK21, MERK32, MERK43, MERK54 (multirate exponential RK, orders 2-5, embeddings
//     1-4): per stage group one fast solve from (t_n, y_n) through the group's
//     abscissae, forced by r(theta) = F_0 + the polynomial interpolating F_j - F_0 at
//     theta = c_j, theta = (t - t_n) / H; the inner step carries over inside a group.
//   IMEX_MRI_SR21, SR32, SR43 (stage restart, orders 2-4, embeddings 1-3): every stage
//     a fresh fast solve from (t_n, y_n) over [t_n, t_n + c_i H].  `slow_implicit`
//     none (default): the explicit form, the whole fS explicit.  split / all: the
//     published IMEX form (issue 33 item 3), fS = fSE + fSI with fSI implicit:
//       z_i = v_i + H sum_{j<i} G_ij Fsi_j + H G_ii fSI(t_n + c_i H, z_i)
//     (mriStep_TakeStepMRISR of SUNDIALS 7.2; the forcing keeps F_j = fS_j whole).
//     split: fSE the model's IMEX split (OdeSystem::imex_explicit_part on a component
//     partition, its components all slow, fSI = fS - fSE; or a three-way additive
//     split's SlowExplicit / SlowImplicit); all: fSE = 0, fSI = fS.  A stage with
//     G_ii != 0 is solved by modified Newton on the whole state,
//       (I - H G_ii J_SI) d = -(z - data - H G_ii fSI(t_i, z)),  z += d,
//     J_SI = dfSI/dy (component partition: the slow rows of df/dy, less dfSE/dy for
//     split; an additive split: dfSI/dy, or df/dy - dfF/dy for all), dense (at most
//     kMaxDirkFastStates states), the predictor data + H G_ii Fsi_{i-1}.  Adaptive:
//     J_SI once per slow attempt (at its first implicit stage), ARKODE's Newton test
//     (weighted RMS of d at the slow tolerances, crate, at most 3 iterations,
//     divergence 2.3); a failure refreshes J_SI at the stage and retries once, then
//     the attempt fails as an inner failure does (H / 4).  Control off: J_SI fresh at every stage, up to 10
//     iterations at rtol 1e-10 / atol 1e-12 (the published tableau's result to
//     rounding, tests/mri_merk_sr_test.cc).  Counted: Newton iterations as
//     linear_solves, factorisations as linear_setups, J_SI as jacobian_evals, each
//     fSI evaluation as a slow call.
//   The embedding's fast solve is one more solve per attempt (MERK: a group's last
//   stage; SR: row s), skipped with control off.  MERK54 uses dp54 as its inner table
//   (adaptive and fixed): SUNDIALS' order-5 ERK default (Cash-Karp) is not among ours.
//
// Slow step control (Fish & Reynolds, "Adaptive time step control for multirate
// infinitesimal methods", SIAM J. Sci. Comput. 45 (2023) A958-A984), as SUNDIALS 7.3+
// MRIStep runs it (issue 33; constants in mri_adaptive.cc, from arkode_adapt_impl.h,
// arkode.c, erkStep_SetDefaults): `controller`
//   decoupled: the slow step by an I controller on e,
//     H' = H clamp(0.9 e^(-1/(p+1)), 0.1, etamax), etamax = 1e4 on the first step, 1
//     right after a rejection, 20 otherwise; accepted when e <= 1; from the second
//     rejection in a row H' <= 0.3 H, the seventh ends the run.  The fast method keeps
//     its own control at fast_rtol/atol.  The two levels do not exchange anything.
//   htol: as decoupled for H, and the fast tolerances are tolfac * (fast_rtol, atol)
//     (SUNAdaptController_MRIHTol of SUNDIALS 7.5.0 with I controllers, bias 1): after
//     every slow attempt dsm = tolfac (fast_rtol / rtol) max_k e_k over its accepted
//     inner estimates (ARKODE's default maximum accumulation, in units of the slow
//     tolerance), tolfac' = tolfac / dsm, kept within [tolfac / 20, 20 tolfac] and
//     [1e-5, 1].  Acceptance is on the slow estimate alone; tolfac starts at 1 at Reset.
//   off: fixed slow step H (`H`; output times on its grid), no estimate computed.
// The first slow step is ARKODE's estimate (arkHin) on the full RHS, at most the
// distance to the first output.  An inner solve that fails (too many rejections or
// inner steps, a step at roundoff, a non-finite state) is recoverable: the attempt is
// cut to H / 4 and retried, ten failures in a row end the run (arkCheckConvergence).
// limits.max_steps (settings.max_steps) bounds the slow plus fast attempts of a run.
//
// Fast method (`inner` = erk): an explicit Runge-Kutta table (`inner_table`) on
// v' = fF + r_i.  Adaptive (no `m`): an embedded FSAL pair, by default SUNDIALS 7's
// ERKStep default of the coupling's order (ralston21, bs32, ss43; or dp54), as a
// fresh ERKStep per stage interval: ARKODE's initial step estimate, then
// h' = h clamp(0.99 e_f^(-1/(p_f+1)), 0.1, etamax) with etamax 1e4 on the first step, 1
// after a rejection, 25 otherwise (<= 0.3 from the second rejection in a row, seven end
// the solve), e_f the weighted RMS over the whole state at tolfac (fast_rtol, atol);
// the last step is shortened into the stage end.
// Fixed (`m` given): steps h = H/m from each stage start, the last one shortened into
// the stage end, ceil(dc_i m) steps per stage: with control off this is what MRIStep
// 6.4.1 does with an ARKStep inner stepper at fixed step H/m, so (coupling, H, m,
// inner_table) reproduce arkode-mri to rounding (tests/mri_adaptive_test.cc).
// Fast method (`inner` = dirk), for a stiff fast group: a diagonally implicit table
// (`inner_table` esdirk32: Kennedy & Carpenter's ESDIRK 3(2) of ARK3(2)4L[2]SA; esdirk43:
// the ESDIRK 4(3) of ARK4(3)6L[2]SA; both L-stable and stiffly accurate, first stage
// explicit, so FSAL as above) on v' = g(t, v) = fF(t, v) + r(t), adaptive with the same I
// controller or fixed (m), exactly as erk otherwise.  A stage with A_ii = gamma != 0:
//   Y_i = b_i + h gamma g(t_k + c_i h, Y_i),  b_i = v + h sum_{j<i} A_ij K_j,
//   K_i = (Y_i - b_i) / (h gamma)
// (Shampine's choice for stiff problems: no extra evaluation, no amplified Newton error).
// On a component partition fF is zero on the slow entries, so their Y_i = b_i + h gamma
// r(t_i) is explicit; the fast entries are found by modified Newton,
//   (I - h gamma J_FF) d = -(Y_F - b_F - h gamma g_F(t_i, Y)),  Y_F += d,
// J_FF the fast block of the model's analytic Jacobian (on an additive split: dfF/dy
// of the split over the whole state), dense (at most kMaxDirkFastStates fast states).
// Convergence as ARKODE's Newton: del = || d || in the fast norm, rate
// crate = max(0.3 crate, del / del_prev), converged when del min(1, crate) <= 0.1,
// divergence when del > 2.3 del_prev, at most 3 iterations (10 with fixed steps, whose
// Newton norm is rtol = 1e-10, atol = 1e-12 so that its error stays below the method's).
// J_FF is refreshed every 20 accepted inner steps and after a failed Newton solve
// (then the step is retried with the new J_FF, and with h / 4 if it fails again:
// a convergence failure); I - h gamma J_FF is refactored when h gamma has moved by
// more than 20 % (ARKODE's msbp and dgmax).  With a dissipative J_FF the step is
// stable for any h (L-stable), so the inner step follows accuracy, not the 2 tau_m
// bound of the explicit tables on the rotor lag.  Without fast states (partition
// `none`) g = r(t) does not depend on v and every stage is explicit (no Newton).
//
// Counters: steps_slow / steps_slow_rejected, steps_fast / steps_fast_rejected (accepted
// and rejected steps of each level), error_test_failures = both rejections; slow calls:
// F_0 once per accepted step (kept across a rejection) and F_1 .. F_{s-2} per attempt
// (plus two for the starting-step estimate); fast calls one per inner stage (FSAL
// saves one per accepted adaptive step), dirk: one per Newton iteration.  dirk also
// counts jacobian_evals, linear_setups (LU factorisations), linear_solves (Newton
// iterations, as SUNDIALS' nonlinear iterations) and convergence_failures.
// Nothing is allocated per step: every vector is sized at construction.

#include <Eigen/Dense>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "methods/integrator.h"
#include "methods/integrator_registry.h"
#include "methods/mri_adaptive_tables.h"

namespace quadmr {

enum class MriController { kDecoupled, kHtol, kOff };
// The slow group's implicit part for an IMEX-MRI-SR coupling (`slow_implicit`).
enum class MriSlowImplicit { kNone, kSplit, kAll };

// inner = dirk keeps I - h gamma J_FF dense; beyond this many fast states it is refused.
inline constexpr int kMaxDirkFastStates = 512;

struct MriAdaptiveSettings {
  const MriGarkCoupling* coupling = nullptr;
  const InnerRkTable* inner = nullptr;  // explicit: inner = erk; implicit: inner = dirk
  MriController controller = MriController::kDecoupled;
  double H = 0.0;  // controller off: the fixed slow step
  int m = 0;       // > 0: fixed inner steps h = H/m; 0: adaptive inner method
  double rtol = 1e-6, atol = 1e-10;
  double fast_rtol = 1e-6;  // the fast level's rtol (`fast_rtol`, default rtol)
  double max_steps = 1e9;   // limits.max_steps: slow plus fast step attempts of a run
  // Tests only: advance with the embedded solution instead of y_{n+1}, to measure the
  // embedding's order at a fixed step.
  bool propagate_embedding = false;
  // The single-rate baselines esdirk and erk-adaptive (methods/esdirk.h): no slow level,
  // the inner method alone over [t, tout] with zero forcing, on a partition whose fast
  // group is the whole state (adaptive, or fixed steps h = H / m with controller off).
  bool single_rate = false;
  // IMEX-MRI-SR couplings only: none (explicit form), split, all (see above).
  MriSlowImplicit slow_implicit = MriSlowImplicit::kNone;
};

// Validates IntegratorOptions (coupling, H, m, rtol, atol, inner, inner_table,
// controller); throws InputError with a one-line message naming the field and the valid
// choices.
MriAdaptiveSettings ParseMriAdaptive(const IntegratorOptions& options);

template <int N>
class MriAdaptive final : public Integrator<N> {
 public:
  using typename Integrator<N>::State;
  MriAdaptive(const OdeSystem<N>& system, const Partition& partition,
              const MriAdaptiveSettings& settings);
  std::optional<double> macro_step() const override {
    if (settings_.controller == MriController::kOff) return settings_.H;
    return std::nullopt;
  }
  std::string name() const override { return "mri-adaptive"; }
  const MriAdaptiveSettings& settings() const { return settings_; }
  // The fast tolerance factor (htol; 1 otherwise).
  double tolerance_factor() const { return tolfac_; }
  // Slow step attempts given up because the inner solve failed (then retried with
  // H / 4, as SUNDIALS' MRIStep; also counted in stats().convergence_failures).
  std::int64_t inner_failures() const { return inner_failures_; }
  // Why the last failed slow attempt failed (empty before any failure).
  const std::string& last_failure_reason() const { return reason_; }
  // Called after every accepted slow step with its start (t_n, y_n) and end
  // (t_{n+1}, y_{n+1}): SUNDIALS' local accuracy (tests/kpr_chirp_test.cc restarts a
  // tight reference solve at each step's start).  Empty by default.
  using StepObserver = std::function<void(double, const State&, double, const State&)>;
  void set_step_observer(StepObserver observer) { observer_ = std::move(observer); }

 private:
  void DoReset(double t0, const State& y0) override;
  bool DoAdvanceTo(double tout) override;
  bool AdvanceFixed(double tout);
  bool AdvanceAdaptive(double tout);
  bool AdvanceSingleRate(double tout);

  // One slow step from (t, y) of size H into y_new_; with `estimate` also the
  // embedded solution and err = its weighted RMS distance.  False on an inner failure
  // (reason_ says why).
  bool SlowStep(double t, double H, const State& y, bool estimate, double& err);
  // Row `row` of the coupling taken as a stage from `start` over [t + ca H, t + cb H]
  // into `out`, with the slow RHS values F_0 .. F_{ncols-1}.
  bool Stage(int row, int ncols, double t, double H, double ca, double cb, const State& start,
             State& out);
  // The MERK and MRI-SR steps (SlowStep for those families; mri_adaptive_tables.h).
  bool SlowStepMerk(double t, double H, const State& y, bool estimate, double& err);
  bool SlowStepRestart(double t, double H, const State& y, bool estimate, double& err);
  bool EstimateFromEmbedding(const State& y, bool estimate, double& err);
  // slow_implicit: the implicit correction of MRI-SR stage i at ti on z (in: the fast
  // solve's end value v_i; out: z_i), with Fsi_[0 .. i-1] known.
  bool SlowCorrection(int i, double ti, double H, State& z);
  // fSE(t, z) into `out` (zero for slow_implicit = all) and fSI(t, z) (counted).
  void SlowExplicitPart(double t, const State& z, State& out) const;
  void SlowImplicitPart(double t, const State& z, State& out);
  void RefreshSlowJacobian(double t, const State& z);
  double SlowNewtonNorm(const State& d) const;
  // R_k = (1 / dc) sum_{j < ncols} W^k_{row,j} F_j.
  void SetForcing(int row, int ncols, double dc);
  // The fast ODE v' = fF + r on [ta, tb] in place (forcing R_ in normalised time over
  // [ta, tb]).
  bool FastSolve(double ta, double tb, double H, State& v);
  // The same with the forcing's normalised time theta = (t - shift) / scale, and, with
  // `resume`, continuing the previous solve (same forcing, v its end state): the inner
  // step proposal carries over (a MERK group's later stages, as SUNDIALS' inner stepper
  // without a reset).
  bool FastSolveForced(double ta, double tb, double H, State& v, double shift, double scale,
                       bool resume);
  // One explicit RK step of the inner table from (tk, v) of size h into v_new_, with
  // the embedded error estimate (weighted RMS over the fast components) when `estimate`.
  double InnerStep(double tk, double h, double ta, double span, const State& v, bool estimate);
  void Forced(double t, double ta, double span, const State& v, State& k);
  // r(t) = sum_k theta^k R_k into `r`.
  void Forcing(double t, double ta, double span, State& r) const;
  // DIRK stage i (A_ii != 0) at t_i: stage_ holds b_i on entry and Y_i on return, K_[i]
  // its derivative.  False when Newton does not converge (newton_failed_ set).
  bool ImplicitStage(int i, double ti, double h, double ta, double span, const State& v);
  void RefreshJacobian(double t, const State& v);
  void Factor(double hg);
  double NewtonNorm(const Eigen::VectorXd& d, const State& v) const;
  double InitialSlowStep(double t, const State& y, double tout);
  // ARKODE's first inner step (arkHin) on the forced fast ODE over [ta, tb] from v
  // (K_[0] holds its derivative there).
  double InitialFastStep(double ta, double tb, double shift, double scale, const State& v);
  // Stops the run (not recoverable) when the run's step attempts pass limits.max_steps.
  bool WithinStepLimit(double t);
  void UpdateToleranceFactor();
  double SlowNorm(const State& x, const State& scale_from) const;

  MriAdaptiveSettings settings_;
  const MriGarkCoupling& cp_;
  const InnerRkTable& tab_;
  std::vector<int> fast_index_;
  // Work space (sized once).
  std::vector<State> F_, z_, K_;
  std::vector<State> R_;  // forcing coefficients, one per coupling matrix
  State y_new_, y_hat_, v_new_, v_err_, stage_, f_fast_, w_;
  State group_state_;  // MERK / MRI-SR: the state of the current stage solve
  std::string reason_;
  double t0_ = 0.0;
  std::int64_t n_ = 0;      // fixed mode: steps taken since Reset
  double H_next_ = 0.0;     // adaptive: the proposed slow step (0: not yet estimated)
  double h_fast_ = 0.0;     // adaptive inner: the proposed fast step (0: none yet)
  bool have_F0_ = false;    // F_[0] holds fS at the current (t, y)
  bool k0_valid_ = false;   // K_[0] holds the forced fF at the inner step's start
  double tolfac_ = 1.0;     // fast tolerances = tolfac_ * (rtol, atol)
  double fast_err_sum_ = 0.0;  // accepted inner estimates of the current slow attempt
  double fast_err_max_ = 0.0;  // their maximum (SUNDIALS' ARK_ACCUMERROR_MAX, htol)
  double slow_etamax_ = 0.0;   // the slow step's growth bound for the next update
  bool fatal_ = false;         // the last failure may not be retried (max_steps)
  std::int64_t inner_failures_ = 0;
  bool accumulate_ = true;     // false during the embedding's extra fast solve
  // inner = dirk: the Jacobian, its fast block, the Newton matrix and its LU, the
  // residual and update on the fast entries (sized at construction), the entries
  // outside the fast group, and the Newton bookkeeping.
  bool implicit_ = false;
  std::vector<int> other_index_;
  Matrix<N> jac_;
  Eigen::MatrixXd jff_, newton_;
  Eigen::PartialPivLU<Eigen::MatrixXd> lu_;
  Eigen::VectorXd res_, delta_;
  State r_now_, predictor_;
  double lu_hg_ = 0.0;        // h gamma of the factorisation (0: none)
  bool have_jac_ = false;
  bool jac_fresh_ = false;    // J_FF evaluated at the current inner step's start
  int steps_since_jac_ = 0;
  bool newton_failed_ = false;
  // slow_implicit: fSI at the stages, the explicit part's value, the Newton data and
  // iterate, J_SI and its LU (sized at construction when slow_implicit != none).
  bool slow_implicit_ = false;
  const ImexExplicitPart<N>* explicit_part_ = nullptr;  // component partition, split
  std::vector<State> Fsi_;
  State slow_data_, slow_f_, slow_d_, slow_ewt_;
  Matrix<N> slow_jac_, slow_work_;
  Eigen::MatrixXd slow_newton_;
  Eigen::PartialPivLU<Eigen::MatrixXd> slow_lu_;
  double slow_lu_hg_ = 0.0;     // H G_ii of the factorisation (0: none)
  bool slow_jac_fresh_ = false;  // J_SI evaluated in the current slow attempt
  StepObserver observer_;
};

// The registry's factory (integrator_registry.cc).
template <int N>
std::unique_ptr<Integrator<N>> MakeMriAdaptive(const IntegratorOptions& options,
                                               const OdeSystem<N>& system,
                                               const Partition& partition) {
  return std::make_unique<MriAdaptive<N>>(system, partition, ParseMriAdaptive(options));
}

}  // namespace quadmr
