// The SUNDIALS runs of integrator_bench.cc written directly against the SUNDIALS
// 6.4.1 C API, without the project's wrapper (methods/sundials_*), on the same RHS:
// what the wrapper costs is BM_Run/<case> against BM_RawSundials/<case>.
//
//   BM_RawSundials/arkode-erk_rk4_h0.001         classic RK4 table, h = 0.001 (ARKStep,
//                                                explicit, as the wrapper; see RawErk)
//   BM_RawSundials/arkode-mri_MIS_KW3_H0.004_m4  MRIStep MIS_KW3 at H = 0.004 on the
//                                                `paper` split, inner ARKStep with
//                                                Kutta's RK3 at h = H/4
//   BM_RawSundials/cvode_1e-8                    CVODE BDF, rtol = atol = 1e-8, dense
//                                                linear solver, analytic Jacobian
// The settings are the wrapper's (same tables, fixed steps, step limits, stop time
// for ARKODE, CV_NORMAL without stop time for CVODE); per run: *ReInit, then one
// evolve call to t = 5.  The callbacks do what any user of this model must: copy the
// N_Vector into the model's Eigen state, evaluate, copy back; no finiteness check and
// no exception guard (the wrapper has both).  They count their calls (one integer
// increment), so the work is counted the way CountingRhs counts it.  Steps, linear
// setups and Newton iterations come from SUNDIALS' statistics; the counters are then the wrapper's
// (SetRunCounters), so the two rows compare directly, and the smoke test checks that
// their counts agree.

#include <arkode/arkode_arkstep.h>
#include <arkode/arkode_butcher.h>
#include <arkode/arkode_mristep.h>
#include <cvode/cvode.h>
#include <cvode/cvode_ls.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <stdexcept>
#include <string>

#include "bench/bench_common.h"

namespace quadmr::bench {

namespace {

constexpr double kErkStep = 0.001;
constexpr double kMriSlowStep = 0.004;
constexpr int kMriFactor = 4;
constexpr double kCvodeTolerance = 1e-8;
constexpr long kCvodeMaxSteps = 1000000;  // the wrapper's bound per output

void Check(int flag, const char* function) {
  if (flag < 0) throw std::runtime_error(std::string(function) + " failed with flag " +
                                         std::to_string(flag));
}
template <class P>
P Created(P p, const char* function) {
  if (p == nullptr) throw std::runtime_error(std::string(function) + " returned NULL");
  return p;
}

// What the callbacks see: the model and work vectors (the slow and fast outputs keep
// zero entries outside their group, as SPEC 2's additive split needs).
struct UserData {
  const OdeSystem<kDim>* system = nullptr;
  ComponentMask slow = 0, fast = 0;
  State y = State::Zero(), f_full = State::Zero(), f_slow = State::Zero(),
        f_fast = State::Zero();
  Matrix<kDim> jac = Matrix<kDim>::Zero();
  std::int64_t calls_full = 0, calls_slow = 0, calls_fast = 0, calls_jacobian = 0;
  void ClearCounts() { calls_full = calls_slow = calls_fast = calls_jacobian = 0; }
};

template <ComponentMask UserData::*kMask, State UserData::*kOut, std::int64_t UserData::*kCalls>
int Group(realtype t, N_Vector y, N_Vector ydot, void* user) {
  auto* u = static_cast<UserData*>(user);
  u->y = Eigen::Map<const State>(N_VGetArrayPointer(y));
  u->system->Evaluate(t, u->y, u->*kMask, u->*kOut);
  Eigen::Map<State>(N_VGetArrayPointer(ydot)) = u->*kOut;
  ++(u->*kCalls);
  return 0;
}
int Full(realtype t, N_Vector y, N_Vector ydot, void* user) {
  auto* u = static_cast<UserData*>(user);
  u->y = Eigen::Map<const State>(N_VGetArrayPointer(y));
  u->system->Evaluate(t, u->y, AllComponents(kDim), u->f_full);
  Eigen::Map<State>(N_VGetArrayPointer(ydot)) = u->f_full;
  ++u->calls_full;
  return 0;
}
constexpr ARKRhsFn kSlow = &Group<&UserData::slow, &UserData::f_slow, &UserData::calls_slow>;
constexpr ARKRhsFn kFast = &Group<&UserData::fast, &UserData::f_fast, &UserData::calls_fast>;

int Jacobian(realtype t, N_Vector y, N_Vector, SUNMatrix jac, void* user, N_Vector, N_Vector,
             N_Vector) {
  auto* u = static_cast<UserData*>(user);
  u->y = Eigen::Map<const State>(N_VGetArrayPointer(y));
  u->system->EvaluateJacobian(t, u->y, u->jac);
  ++u->calls_jacobian;
  // Both column-major, n x n.
  std::copy(u->jac.data(), u->jac.data() + kDim * kDim, SUNDenseMatrix_Data(jac));
  return 0;
}

// Classic RK4 and Kutta's RK3 (with its order-2 embedding), as ark_kpr_mri.c builds
// them and as the wrapper's tables `rk4` and `rk3` are.
ARKodeButcherTable ClassicRk4() {
  realtype c[4] = {0.0, 0.5, 0.5, 1.0};
  realtype A[16] = {0.0, 0.0, 0.0, 0.0, 0.5, 0.0, 0.0, 0.0, 0.0, 0.5, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0};
  realtype b[4] = {1.0 / 6, 1.0 / 3, 1.0 / 3, 1.0 / 6};
  return Created(ARKodeButcherTable_Create(4, 4, 0, c, A, b, nullptr), "ARKodeButcherTable_Create");
}
ARKodeButcherTable Kutta3() {
  realtype c[3] = {0.0, 0.5, 1.0};
  realtype A[9] = {0.0, 0.0, 0.0, 0.5, 0.0, 0.0, -1.0, 2.0, 0.0};
  realtype b[3] = {1.0 / 6, 2.0 / 3, 1.0 / 6};
  realtype d[3] = {0.0, 1.0, 0.0};
  return Created(ARKodeButcherTable_Create(3, 3, 2, c, A, b, d), "ARKodeButcherTable_Create");
}

// Context, state vector and user data of one raw integrator; freed in reverse order.
class RawBase {
 public:
  RawBase() {
    Check(SUNContext_Create(nullptr, &ctx_), "SUNContext_Create");
    y_ = Created(N_VNew_Serial(kDim, ctx_), "N_VNew_Serial");
    user_.system = &Quadrotor().system();
  }
  virtual ~RawBase() {
    N_VDestroy(y_);
    SUNContext_Free(&ctx_);
  }
  RawBase(const RawBase&) = delete;
  RawBase& operator=(const RawBase&) = delete;

  // One run from the scenario's initial state to t_final; false on a SUNDIALS failure.
  virtual bool Run() = 0;
  void KeepFinalState() { final_ = Eigen::Map<const State>(N_VGetArrayPointer(y_)); }
  const State& final_state() const { return final_; }
  // SUNDIALS' statistics of the last run, in the project's terms.
  virtual RunStats Stats() const = 0;
  const Partition& partition() const { return partition_; }

 protected:
  // Before each run: y0 into the state vector, call counts cleared.
  void LoadInitialState() {
    Eigen::Map<State>(N_VGetArrayPointer(y_)) = Quadrotor().y0;
    user_.ClearCounts();
  }
  // The project's counters from the callbacks' counts (components as CountingRhs
  // counts them) and SUNDIALS' step counts.
  RunStats CountedStats(long steps_slow, long steps_fast) const {
    RunStats s;
    s.steps_slow = steps_slow;
    s.steps_fast = steps_fast;
    s.rhs_calls_full = user_.calls_full;
    s.rhs_calls_slow = user_.calls_slow;
    s.rhs_calls_fast = user_.calls_fast;
    s.rhs_components_slow =
        (user_.calls_full + user_.calls_slow) * partition_.slow_count();
    s.rhs_components_fast =
        (user_.calls_full + user_.calls_fast) * partition_.fast_count();
    s.jacobian_evals = user_.calls_jacobian;
    return s;
  }
  void SetPartition(const Partition& p) {
    partition_ = p;
    user_.slow = p.slow().low();
    user_.fast = p.fast.low();
  }
  SUNContext ctx_ = nullptr;
  N_Vector y_ = nullptr;
  UserData user_;
  State final_ = State::Zero();
  Partition partition_ = Quadrotor().partition("none");
};

// Classic RK4 runs with ARKStep (explicit only), as the wrapper runs it: SUNDIALS
// 6.4.1's ERKStep takes any table with c_s = 1 for first-same-as-last
// (llnl/sundials#311, fixed after 6.4.1) and turns RK4 into a third-order method that
// skips one evaluation per step.
class RawErk final : public RawBase {
 public:
  RawErk() {
    LoadInitialState();
    mem_ = Created(ARKStepCreate(&Full, nullptr, 0.0, y_, ctx_), "ARKStepCreate");
    ARKodeButcherTable table = ClassicRk4();
    Check(ARKStepSetTables(mem_, table->q, table->p, nullptr, table), "ARKStepSetTables");
    ARKodeButcherTable_Free(table);
    Check(ARKStepSetUserData(mem_, &user_), "ARKStepSetUserData");
    Check(ARKStepSetMaxNumSteps(mem_, -1), "ARKStepSetMaxNumSteps");
    Check(ARKStepSetFixedStep(mem_, kErkStep), "ARKStepSetFixedStep");
  }
  ~RawErk() override { ARKStepFree(&mem_); }
  bool Run() override {
    const QuadrotorCase& q = Quadrotor();
    LoadInitialState();
    Check(ARKStepReInit(mem_, &Full, nullptr, q.t0, y_), "ARKStepReInit");
    realtype t = q.t0;
    if (ARKStepSetStopTime(mem_, q.t_final) < 0) return false;
    return ARKStepEvolve(mem_, q.t_final, y_, &t, ARK_NORMAL) >= 0;
  }
  RunStats Stats() const override {
    long steps = 0;
    Check(ARKStepGetNumSteps(mem_, &steps), "ARKStepGetNumSteps");
    return CountedStats(steps, steps);
  }

 private:
  void* mem_ = nullptr;
};

class RawMri final : public RawBase {
 public:
  RawMri() {
    SetPartition(Quadrotor().partition("paper"));
    LoadInitialState();
    inner_ = Created(ARKStepCreate(kFast, nullptr, 0.0, y_, ctx_), "ARKStepCreate");
    Check(ARKStepSetUserData(inner_, &user_), "ARKStepSetUserData");
    ARKodeButcherTable table = Kutta3();
    Check(ARKStepSetTables(inner_, table->q, table->p, nullptr, table), "ARKStepSetTables");
    ARKodeButcherTable_Free(table);
    Check(ARKStepSetFixedStep(inner_, kMriSlowStep / kMriFactor), "ARKStepSetFixedStep");
    Check(ARKStepSetMaxNumSteps(inner_, -1), "ARKStepSetMaxNumSteps");
    Check(ARKStepCreateMRIStepInnerStepper(inner_, &stepper_), "ARKStepCreateMRIStepInnerStepper");
    mem_ = Created(MRIStepCreate(kSlow, nullptr, 0.0, y_, stepper_, ctx_), "MRIStepCreate");
    Check(MRIStepSetUserData(mem_, &user_), "MRIStepSetUserData");
    MRIStepCoupling coupling = Created(MRIStepCoupling_LoadTable(ARKODE_MIS_KW3),
                                       "MRIStepCoupling_LoadTable");
    Check(MRIStepSetCoupling(mem_, coupling), "MRIStepSetCoupling");
    MRIStepCoupling_Free(coupling);
    Check(MRIStepSetFixedStep(mem_, kMriSlowStep), "MRIStepSetFixedStep");
    Check(MRIStepSetMaxNumSteps(mem_, -1), "MRIStepSetMaxNumSteps");
  }
  ~RawMri() override {
    MRIStepFree(&mem_);
    MRIStepInnerStepper_Free(&stepper_);
    ARKStepFree(&inner_);
  }
  bool Run() override {
    const QuadrotorCase& q = Quadrotor();
    LoadInitialState();
    Check(ARKStepReInit(inner_, kFast, nullptr, q.t0, y_), "ARKStepReInit");
    Check(MRIStepReInit(mem_, kSlow, nullptr, q.t0, y_), "MRIStepReInit");
    realtype t = q.t0;
    if (MRIStepSetStopTime(mem_, q.t_final) < 0) return false;
    return MRIStepEvolve(mem_, q.t_final, y_, &t, ARK_NORMAL) >= 0;
  }
  RunStats Stats() const override {
    long steps = 0, inner_steps = 0;
    Check(MRIStepGetNumSteps(mem_, &steps), "MRIStepGetNumSteps");
    Check(ARKStepGetNumSteps(inner_, &inner_steps), "ARKStepGetNumSteps");
    return CountedStats(steps, inner_steps);
  }

 private:
  void* inner_ = nullptr;
  MRIStepInnerStepper stepper_ = nullptr;
  void* mem_ = nullptr;
};

class RawCvode final : public RawBase {
 public:
  RawCvode() {
    LoadInitialState();
    mem_ = Created(CVodeCreate(CV_BDF, ctx_), "CVodeCreate");
    Check(CVodeInit(mem_, &Full, 0.0, y_), "CVodeInit");
    Check(CVodeSetUserData(mem_, &user_), "CVodeSetUserData");
    Check(CVodeSStolerances(mem_, kCvodeTolerance, kCvodeTolerance), "CVodeSStolerances");
    Check(CVodeSetMaxNumSteps(mem_, kCvodeMaxSteps), "CVodeSetMaxNumSteps");
    matrix_ = Created(SUNDenseMatrix(kDim, kDim, ctx_), "SUNDenseMatrix");
    solver_ = Created(SUNLinSol_Dense(y_, matrix_, ctx_), "SUNLinSol_Dense");
    Check(CVodeSetLinearSolver(mem_, solver_, matrix_), "CVodeSetLinearSolver");
    Check(CVodeSetJacFn(mem_, &Jacobian), "CVodeSetJacFn");
  }
  ~RawCvode() override {
    CVodeFree(&mem_);
    SUNLinSolFree(solver_);
    SUNMatDestroy(matrix_);
  }
  bool Run() override {
    const QuadrotorCase& q = Quadrotor();
    LoadInitialState();
    Check(CVodeReInit(mem_, q.t0, y_), "CVodeReInit");
    realtype t = q.t0;
    return CVode(mem_, q.t_final, y_, &t, CV_NORMAL) >= 0;
  }
  RunStats Stats() const override {
    long steps = 0, nsetups = 0, nni = 0;
    Check(CVodeGetNumSteps(mem_, &steps), "CVodeGetNumSteps");
    Check(CVodeGetNumLinSolvSetups(mem_, &nsetups), "CVodeGetNumLinSolvSetups");
    Check(CVodeGetNumNonlinSolvIters(mem_, &nni), "CVodeGetNumNonlinSolvIters");
    RunStats s = CountedStats(steps, steps);
    s.linear_setups = nsetups;
    s.linear_solves = nni;
    return s;
  }

 private:
  void* mem_ = nullptr;
  SUNMatrix matrix_ = nullptr;
  SUNLinearSolver solver_ = nullptr;
};

template <class Raw>
void RawBenchmark(benchmark::State& state) {
  Raw raw;
  bool ok = true;
  for (auto _ : state) {
    ok = raw.Run() && ok;
    benchmark::ClobberMemory();
  }
  if (!ok) {
    state.SkipWithError("a SUNDIALS evolve call failed");
    return;
  }
  SetRunCounters(state, raw.Stats(), raw.partition());
  raw.KeepFinalState();
  state.counters["final_error"] = FinalStateError(raw.final_state());
}

}  // namespace

void RegisterRawSundialsBenchmarks() {
  Register("BM_RawSundials/arkode-erk_rk4_h0.001", RawBenchmark<RawErk>);
  Register("BM_RawSundials/arkode-mri_MIS_KW3_H0.004_m4",
                               RawBenchmark<RawMri>);
  Register("BM_RawSundials/cvode_1e-8", RawBenchmark<RawCvode>);
}

}  // namespace quadmr::bench
