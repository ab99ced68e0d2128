#include "distributed/steppers.h"

#include <arkode/arkode_arkstep.h>
#include <arkode/arkode_erkstep.h>
#include <cvode/cvode.h>
#include <cvode/cvode_ls.h>
#include <fmt/format.h>
#include <nvector/nvector_parallel.h>
#include <sunlinsol/sunlinsol_spgmr.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>

#include "methods/sundials/arkode_erk.h"
#include "methods/sundials/cvode.h"
#include "methods/sundials/flags.h"
#include "methods/sundials/holders.h"
#include "methods/sundials/linear_solver.h"
#include "methods/sundials/tables.h"
#include "models/swarm_block_kernel.h"

namespace quadmr::distributed {

namespace {

using Vec = Eigen::VectorXd;
// As the serial wrappers: a bound on the steps of one output interval (adaptive).
constexpr long kMaxStepsPerOutput = 1000000;

// --- rk4 -------------------------------------------------------------------------------
// The fixed-step loop of both rk4 steppers: t_n = t0 + n h (multiplied, never
// accumulated), as FixedStepIntegrator; the output grid was checked against h
// (MakeOutputGrid) before the run.  step(t) takes one step from t; check() gives "" or
// why the new state is not admissible.  Every rank takes every step (the halo needs
// them): after this rank's first failure it keeps stepping without checking.
template <class StepFn, class CheckFn>
bool AdvanceFixed(double t0, double h, double tout, std::int64_t& n, bool& failed, StepFn step,
                  CheckFn check, double* t_fail, std::string* why) {
  const auto target = static_cast<std::int64_t>(std::llround((tout - t0) / h));
  bool ok = true;
  while (n < target) {
    step(t0 + static_cast<double>(n) * h);
    ++n;
    if (failed || !ok) continue;
    std::string reason = check();
    if (reason.empty()) continue;
    *t_fail = t0 + static_cast<double>(n) * h;
    *why = std::move(reason);
    ok = false;
  }
  if (!ok) failed = true;
  return ok && !failed;
}

// k1 = f(t, y), k2 = f(t + h/2, y + h/2 k1), k3 = f(t + h/2, y + h/2 k2),
// k4 = f(t + h, y + h k3),  y_{n+1} = y_n + h/6 (k1 + 2 k2 + 2 k3 + k4): methods/rk4.h,
// the same expressions entry by entry, so the local block matches the serial run.
class Rk4Stepper final : public Stepper {
 public:
  Rk4Stepper(LocalSwarm& local, double h) : local_(local), h_(h) {
    for (Vec* v : {&y_, &k1_, &k2_, &k3_, &k4_, &stage_}) v->setZero(local.local_dim());
  }
  void Reset(double t0, const double* y0) override {
    t0_ = t0;
    n_ = 0;
    y_ = Eigen::Map<const Vec>(y0, local_.local_dim());
    counts_ = {};
    failed_ = false;
  }
  bool AdvanceTo(double tout, double* t_fail, std::string* why) override;
  const double* y() const override { return y_.data(); }
  StepperCounts counts() const override { return counts_; }
  std::string name() const override { return "rk4"; }

 private:
  void Step(double t) {
    const double half = 0.5 * h_;
    local_.Rhs(t, y_.data(), k1_.data());
    stage_ = y_ + half * k1_;
    local_.Rhs(t + half, stage_.data(), k2_.data());
    stage_ = y_ + half * k2_;
    local_.Rhs(t + half, stage_.data(), k3_.data());
    stage_ = y_ + h_ * k3_;
    local_.Rhs(t + h_, stage_.data(), k4_.data());
    y_ += (h_ / 6.0) * (k1_ + 2.0 * k2_ + 2.0 * k3_ + k4_);
    ++counts_.steps;
  }
  LocalSwarm& local_;
  double h_, t0_ = 0.0;
  std::int64_t n_ = 0;
  Vec y_, k1_, k2_, k3_, k4_, stage_;
  StepperCounts counts_;
  bool failed_ = false;  // this rank's first failure was reported; keep stepping
};

bool Rk4Stepper::AdvanceTo(double tout, double* t_fail, std::string* why) {
  return AdvanceFixed(
      t0_, h_, tout, n_, failed_, [this](double t) { Step(t); },
      [this] { return local_.CheckState(y_.data()); }, t_fail, why);
}

// --- rk4 on the batched path (integrator.path = batched) ---------------------------------
// The block in block layout (core/batched_system.h), each stage through the swarm's
// vector kernel (models/swarm_block_kernel.h) with its update fused, as
// BatchedFixedStep's rk4 (methods/batched_integrators.cc):
//   out = y + h/6 k1 + h/3 k2 + h/3 k3 + h/6 k4,
// the references as Swarm::BlockReferences computes them (rel = s - o once per vehicle,
// then the same sums), the halo's positions exchanged before every stage.  So the block
// is the serial batched run's, bit for bit.
class BatchedRk4Stepper final : public Stepper {
 public:
  BatchedRk4Stepper(LocalSwarm& local, double h)
      : local_(local), block_(local.swarm()), h_(h),
        kernel_(block_.setup().airframe, block_.setup().gains, block_.params().rotors,
                block_.vehicle_dim(), block_.count()) {
    const size_t size = kernel_.stride() * static_cast<size_t>(block_.vehicle_dim());
    for (std::vector<double>* v : {&cur_, &next_, &s1_, &s2_}) v->assign(size, 0.0);
    flat_.assign(static_cast<size_t>(local.local_dim()), 0.0);
    rel_.assign(3 * static_cast<size_t>(block_.held_vehicles()), 0.0);
  }
  void Reset(double t0, const double* y0) override {
    t0_ = t0;
    n_ = 0;
    counts_ = {};
    failed_ = false;
    // The padding lanes get vehicle 0's state (Swarm::ToBlocks).
    const int n = block_.vehicle_dim();
    for (size_t k = 0; k < kernel_.stride(); ++k) {
      const size_t v = k < static_cast<size_t>(block_.count()) ? k : 0;
      for (int s = 0; s < n; ++s) cur_[Index(k, s)] = y0[static_cast<size_t>(n) * v + static_cast<size_t>(s)];
    }
    std::copy(y0, y0 + local_.local_dim(), flat_.begin());
  }
  bool AdvanceTo(double tout, double* t_fail, std::string* why) override;
  const double* y() const override { return flat_.data(); }
  StepperCounts counts() const override { return counts_; }
  std::string name() const override { return "rk4 (batched)"; }

 private:
  size_t Index(size_t k, int s) const {
    return ((k / kSwarmBlockLanes) * static_cast<size_t>(block_.vehicle_dim()) + static_cast<size_t>(s)) *
               kSwarmBlockLanes + k % kSwarmBlockLanes;
  }
  void ToFlat(const std::vector<double>& soa) {
    const int n = block_.vehicle_dim();
    for (size_t k = 0; k < static_cast<size_t>(block_.count()); ++k)
      for (int s = 0; s < n; ++s) flat_[static_cast<size_t>(n) * k + static_cast<size_t>(s)] = soa[Index(k, s)];
  }
  // One stage: the halo, the references and the fleet's rows, then the kernel.
  void Stage(double t, const double* y, const StageUpdate& update) {
    local_.halo().ExchangeBlocks(y);
    local_.CountRhs();
    const Reference::Value c = block_.reference().At(t);
    const int count = block_.count(), held = block_.held_vehicles();
    const auto slots = static_cast<size_t>(held);
    for (int k = 0; k < count; ++k)
      for (int a = 0; a < 3; ++a)
        rel_[static_cast<size_t>(a) * slots + static_cast<size_t>(k)] =
            y[Index(static_cast<size_t>(k), a)] - block_.SlotOffset(k)[a];
    for (int h = count; h < held; ++h)
      for (int a = 0; a < 3; ++a)
        rel_[static_cast<size_t>(a) * slots + static_cast<size_t>(h)] =
            local_.halo().HaloPosition(h - count)[a] - block_.SlotOffset(h)[a];
    const bool fleet = block_.fleet();
    double* rows[4] = {kernel_.reference_row(0), kernel_.reference_row(1), kernel_.reference_row(2),
                       kernel_.reference_row(3)};
    for (int k = 0; k < count; ++k) {
      const int i = block_.first() + k;
      const double* oi = block_.SlotOffset(k);
      const int* nbr = block_.neighbour_slots(i);
      double sum[3] = {0, 0, 0};
      for (int m = 0; m < block_.neighbour_count(i); ++m)
        for (int a = 0; a < 3; ++a) {
          const double* ra = rel_.data() + static_cast<size_t>(a) * slots;
          sum[a] += ra[nbr[m]] - ra[k];
        }
      const Reference::Value ci = fleet ? block_.VehicleC(t, c, i) : c;
      double r[4] = {ci.x, ci.y, ci.z, ci.psi};
      r[0] += oi[0] + block_.params().k_c * sum[0];
      r[1] += oi[1] + block_.params().k_c * sum[1];
      r[2] += oi[2] + block_.params().k_c * sum[2];
      for (int a = 0; a < (fleet ? 4 : 3); ++a) rows[a][k] = r[a];
    }
    for (size_t k = static_cast<size_t>(count); k < kernel_.stride(); ++k)
      for (int a = 0; a < (fleet ? 4 : 3); ++a) rows[a][k] = rows[a][0];
    if (fleet) {
      const Swarm::DisturbanceClock clock = Swarm::ClockAt(t);
      double* row = kernel_.disturbance_row();
      for (int k = 0; k < count; ++k) row[k] = block_.Disturbance(clock, block_.first() + k);
      for (size_t k = static_cast<size_t>(count); k < kernel_.stride(); ++k) row[k] = row[0];
    }
    kernel_.EvaluateUpdate(y, c.psi, fleet, fleet, update);
  }
  void Step(double t) {
    const double half = 0.5 * h_, h6 = h_ / 6.0, h3 = h_ / 3.0;
    const double* y = cur_.data();
    double* out = next_.data();
    Stage(t, y, {y, h6, out, true, half, s1_.data()});
    Stage(t + half, s1_.data(), {y, h3, out, false, half, s2_.data()});
    Stage(t + half, s2_.data(), {y, h3, out, false, h_, s1_.data()});
    Stage(t + h_, s1_.data(), {y, h6, out, false, 0.0, nullptr});
    ++counts_.steps;
  }

  LocalSwarm& local_;
  const BlockSwarm& block_;
  double h_, t0_ = 0.0;
  std::int64_t n_ = 0;
  SwarmBlockKernel kernel_;
  std::vector<double> cur_, next_, s1_, s2_, flat_, rel_;
  StepperCounts counts_;
  bool failed_ = false;
};

// AdvanceFixed with the quick check on the blocks, the exact one (LocalSwarm::CheckState,
// for the verdict and the message) when it fails; the flat block written at tout.
bool BatchedRk4Stepper::AdvanceTo(double tout, double* t_fail, std::string* why) {
  const bool ok = AdvanceFixed(
      t0_, h_, tout, n_, failed_,
      [this](double t) {
        Step(t);
        cur_.swap(next_);
      },
      [this] {
        if (QuickCheckSwarmBlocks(cur_.data(), kernel_.blocks(), block_.vehicle_dim())) return std::string();
        ToFlat(cur_);
        return local_.CheckState(flat_.data());
      },
      t_fail, why);
  ToFlat(cur_);
  return ok;
}

// --- SUNDIALS on N_Vector_Parallel ------------------------------------------------------
class SundialsStepper : public Stepper {
 public:
  const double* y() const override { return N_VGetArrayPointer(y_.get()); }

 protected:
  SundialsStepper(LocalSwarm& local, MPI_Comm comm) : local_(local), comm_(comm) {
    SUNContext ctx = nullptr;
    if (SUNContext_Create(static_cast<void*>(&comm_), &ctx) != 0 || ctx == nullptr)
      throw sunwrap::SundialsError("SUNContext_Create failed");
    ctx_.reset(ctx);
    const int global = local.vehicle_dim() * local.swarm().vehicles();
    y_.reset(sunwrap::CheckCreated(N_VNew_Parallel(comm_, local.local_dim(), global, ctx_.get()),
                                   "N_VNew_Parallel"));
  }
  void Load(const double* y0) {
    std::copy(y0, y0 + local_.local_dim(), N_VGetArrayPointer(y_.get()));
    rhs_failure_.clear();
    log_.last.clear();
  }
  // The RHS of the local block.  Never an error code: that would end the integration
  // on this rank only.  A throw fills NaN, which the global norm carries to every rank.
  static int RhsCallback(realtype t, N_Vector y, N_Vector ydot, void* self_data) {
    auto* self = static_cast<SundialsStepper*>(self_data);
    try {
      self->local_.Rhs(t, N_VGetArrayPointer(y), N_VGetArrayPointer(ydot));
    } catch (const std::exception& e) {
      if (self->rhs_failure_.empty())
        self->rhs_failure_ = fmt::format("right-hand side threw at t = {}: {}", t, e.what());
      N_VConst(std::numeric_limits<double>::quiet_NaN(), ydot);
    }
    return 0;
  }
  // After Evolve / CVode: the failure (flag < 0) or the state check at tout.
  bool Finish(int flag, const std::string& flag_name, const char* function, double t_reached,
              double tout, double* t_fail, std::string* why) {
    if (flag < 0) {
      *t_fail = t_reached;
      *why = fmt::format("{} failed with flag {} ({})", function, flag, flag_name);
      if (!log_.last.empty()) *why += ": " + log_.last;
      if (!rhs_failure_.empty()) *why = rhs_failure_ + "; " + *why;
      return false;
    }
    std::string bad = local_.CheckState(y());
    if (bad.empty()) return true;
    *t_fail = tout;
    *why = std::move(bad);
    return false;
  }

  LocalSwarm& local_;
  MPI_Comm comm_;  // SUNContext_Create keeps its address: a member, declared first
  sunwrap::ContextPtr ctx_;
  sunwrap::VectorPtr y_;
  sunwrap::ErrorLog log_;
  std::string rhs_failure_;
};

// --- arkode-erk --------------------------------------------------------------------------
// ERKStep, or ARKStep with the explicit table alone for a table ERKStep mistakes for
// FSAL (methods/sundials/arkode_erk.h): the serial wrapper's choice, so that both take
// the same steps up to the order of the global sums.
class ArkStepper final : public SundialsStepper {
 public:
  ArkStepper(LocalSwarm& local, MPI_Comm comm, const sunwrap::ArkodeErkSettings& s)
      : SundialsStepper(local, comm) {
    const sunwrap::ButcherTablePtr table = sunwrap::LoadErkTable("integrator.table", s.table);
    arkstep_ = sunwrap::ErkStepMistakesForFsal(*table);
    void* mem = nullptr;
    if (arkstep_) {
      mem = sunwrap::CheckCreated(ARKStepCreate(&RhsCallback, nullptr, 0.0, y_.get(), ctx_.get()),
                                  "ARKStepCreate");
      mem_ = MemPtr(mem, &sunwrap::FreeArkStep);
      Check(ARKStepSetTables(mem, table->q, table->p, nullptr, table.get()), "SetTables");
    } else {
      mem = sunwrap::CheckCreated(ERKStepCreate(&RhsCallback, 0.0, y_.get(), ctx_.get()),
                                  "ERKStepCreate");
      mem_ = MemPtr(mem, &sunwrap::FreeErkStep);
      Check(ERKStepSetTable(mem, table.get()), "SetTable");
    }
    Check(arkstep_ ? ARKStepSetErrHandlerFn(mem, &sunwrap::ErrorLog::Handler, &log_)
                   : ERKStepSetErrHandlerFn(mem, &sunwrap::ErrorLog::Handler, &log_),
          "SetErrHandlerFn");
    void* self = static_cast<SundialsStepper*>(this);
    Check(arkstep_ ? ARKStepSetUserData(mem, self) : ERKStepSetUserData(mem, self), "SetUserData");
    const long max_steps = s.h ? -1 : kMaxStepsPerOutput;
    Check(arkstep_ ? ARKStepSetMaxNumSteps(mem, max_steps) : ERKStepSetMaxNumSteps(mem, max_steps),
          "SetMaxNumSteps");
    if (s.h)
      Check(arkstep_ ? ARKStepSetFixedStep(mem, *s.h) : ERKStepSetFixedStep(mem, *s.h),
            "SetFixedStep");
    else
      Check(arkstep_ ? ARKStepSStolerances(mem, s.rtol, s.atol)
                     : ERKStepSStolerances(mem, s.rtol, s.atol),
            "SStolerances");
  }
  void Reset(double t0, const double* y0) override {
    Load(y0);
    t_ = t0;
    Check(arkstep_ ? ARKStepReInit(mem_.get(), &RhsCallback, nullptr, t0, y_.get())
                   : ERKStepReInit(mem_.get(), &RhsCallback, t0, y_.get()),
          "ReInit");
  }
  bool AdvanceTo(double tout, double* t_fail, std::string* why) override {
    if (tout == t_) return true;
    void* mem = mem_.get();
    realtype t_reached = t_;
    int flag = arkstep_ ? ARKStepSetStopTime(mem, tout) : ERKStepSetStopTime(mem, tout);
    if (flag >= 0)
      flag = arkstep_ ? ARKStepEvolve(mem, tout, y_.get(), &t_reached, ARK_NORMAL)
                      : ERKStepEvolve(mem, tout, y_.get(), &t_reached, ARK_NORMAL);
    t_ = t_reached;
    return Finish(flag, sunwrap::ArkodeFlagName(flag), arkstep_ ? "ARKStepEvolve" : "ERKStepEvolve",
                  t_reached, tout, t_fail, why);
  }
  StepperCounts counts() const override {
    StepperCounts c;
    void* mem = mem_.get();
    if (arkstep_) {
      ARKStepGetNumSteps(mem, &c.steps);
      ARKStepGetNumErrTestFails(mem, &c.error_test_fails);
    } else {
      ERKStepGetNumSteps(mem, &c.steps);
      ERKStepGetNumErrTestFails(mem, &c.error_test_fails);
    }
    return c;
  }
  std::string name() const override { return "arkode-erk"; }

 private:
  using MemPtr = std::unique_ptr<void, void (*)(void*)>;
  void Check(int flag, const char* what) const {
    sunwrap::CheckArkode(flag, ((arkstep_ ? "ARKStep" : "ERKStep") + std::string(what)).c_str());
  }
  bool arkstep_ = false;
  MemPtr mem_{nullptr, &sunwrap::FreeArkStep};
  double t_ = 0.0;
};

}  // namespace

namespace {

// --- cvode + gmres + block Jacobi --------------------------------------------------------
// The pattern of the local block-diagonal part: dense n x n blocks (n = 12 or 16), so
// that the slot order of BlockJacobi::Load is the blocks one after another, each
// column-major.
SparsityPattern LocalBlockPattern(int vehicles, int n) {
  SparsityPattern p;
  p.n = n * vehicles;
  for (int j = 0; j < p.n; ++j) {
    for (int r = 0; r < n; ++r) p.row_index.push_back(n * (j / n) + r);
    p.col_start.push_back(p.nnz());
  }
  return p;
}

class CvodeStepper final : public SundialsStepper {
 public:
  CvodeStepper(LocalSwarm& local, MPI_Comm comm, const sunwrap::CvodeSettings& s)
      : SundialsStepper(local, comm),
        blocks_(static_cast<size_t>(local.local_dim()) * static_cast<size_t>(local.vehicle_dim()), 0.0),
        block_jacobi_(LocalBlockPattern(local.last() - local.first(), local.vehicle_dim()),
                      local.vehicle_dim()) {
    mem_.reset(sunwrap::CheckCreated(
        CVodeCreate(s.method == sunwrap::CvodeMethod::kBdf ? CV_BDF : CV_ADAMS, ctx_.get()),
        "CVodeCreate"));
    void* mem = mem_.get();
    sunwrap::CheckCvode(CVodeSetErrHandlerFn(mem, &sunwrap::ErrorLog::Handler, &log_),
                        "CVodeSetErrHandlerFn");
    sunwrap::CheckCvode(CVodeInit(mem, &RhsCallback, 0.0, y_.get()), "CVodeInit");
    sunwrap::CheckCvode(CVodeSetUserData(mem, static_cast<SundialsStepper*>(this)),
                        "CVodeSetUserData");
    sunwrap::CheckCvode(CVodeSStolerances(mem, s.rtol, s.atol), "CVodeSStolerances");
    sunwrap::CheckCvode(CVodeSetMaxNumSteps(mem, kMaxStepsPerOutput), "CVodeSetMaxNumSteps");
    // maxl = 0: SUNDIALS' default Krylov dimension (5), as the serial gmres.
    solver_.reset(sunwrap::CheckCreated(SUNLinSol_SPGMR(y_.get(), SUN_PREC_LEFT, 0, ctx_.get()),
                                        "SUNLinSol_SPGMR"));
    sunwrap::CheckCvode(CVodeSetLinearSolver(mem, solver_.get(), nullptr), "CVodeSetLinearSolver");
    sunwrap::CheckCvode(CVodeSetPreconditioner(mem, &PrecSetup, &PrecSolve),
                        "CVodeSetPreconditioner");
  }
  void Reset(double t0, const double* y0) override {
    Load(y0);
    t_ = t0;
    prec_setups_ = 0;
    sunwrap::CheckCvode(CVodeReInit(mem_.get(), t0, y_.get()), "CVodeReInit");
  }
  // CVode(tout, CV_NORMAL) without a stop time: the serial cvode's dense output.
  bool AdvanceTo(double tout, double* t_fail, std::string* why) override {
    if (tout == t_) return true;
    realtype t_reached = t_;
    const int flag = CVode(mem_.get(), tout, y_.get(), &t_reached, CV_NORMAL);
    t_ = tout;
    return Finish(flag, sunwrap::CvodeFlagName(flag), "CVode", t_reached, tout, t_fail, why);
  }
  StepperCounts counts() const override {
    StepperCounts c;
    long fails = 0;
    CVodeGetNumSteps(mem_.get(), &c.steps);
    CVodeGetNumErrTestFails(mem_.get(), &c.error_test_fails);
    CVodeGetNumLinIters(mem_.get(), &c.linear_iterations);
    CVodeGetNonlinSolvStats(mem_.get(), &c.nonlinear_iterations, &fails);
    c.prec_setups = prec_setups_;
    return c;
  }
  std::string name() const override { return "cvode"; }

 private:
  // P = I - gamma J_ii per local vehicle (re-evaluated unless CVODE allows reuse).  A
  // singular block on any rank is a recoverable failure on every rank (one reduction
  // per set-up), so that all ranks retry alike.
  static int PrecSetup(realtype t, N_Vector y, N_Vector, booleantype jok, booleantype* jcur,
                       realtype gamma, void* self_data) {
    auto* self = static_cast<CvodeStepper*>(static_cast<SundialsStepper*>(self_data));
    int ok = 1;
    try {
      if (!jok) {
        self->local_.OwnBlocks(t, N_VGetArrayPointer(y), self->blocks_.data());
        self->block_jacobi_.Load(self->blocks_.data());
        ++self->prec_setups_;
      }
      *jcur = jok ? SUNFALSE : SUNTRUE;
      ok = self->block_jacobi_.Factor(gamma) ? 1 : 0;
    } catch (const std::exception& e) {
      if (self->rhs_failure_.empty())
        self->rhs_failure_ = fmt::format("preconditioner set-up threw at t = {}: {}", t, e.what());
      ok = 0;
    }
    int all_ok = 0;
    MPI_Allreduce(&ok, &all_ok, 1, MPI_INT, MPI_MIN, self->comm_);
    return all_ok ? 0 : 1;
  }
  static int PrecSolve(realtype, N_Vector, N_Vector, N_Vector r, N_Vector z, realtype, realtype,
                       int, void* self_data) {
    auto* self = static_cast<CvodeStepper*>(static_cast<SundialsStepper*>(self_data));
    self->block_jacobi_.Solve(N_VGetArrayPointer(r), N_VGetArrayPointer(z));
    return 0;
  }

  std::vector<double> blocks_;  // J_ii of the local vehicles, n^2 each
  sunwrap::BlockJacobi block_jacobi_;
  sunwrap::LinearSolverPtr solver_;  // declared before mem_: CVODE is freed first
  sunwrap::CvodePtr mem_;
  long prec_setups_ = 0;
  double t_ = 0.0;
};

}  // namespace

std::unique_ptr<Stepper> MakeStepper(const IntegratorOptions& options, LocalSwarm& local,
                                     MPI_Comm comm) {
  if (options.name == "rk4" && ParsePath(options) == "batched")
    return std::make_unique<BatchedRk4Stepper>(local, RequirePositive("integrator.h", options.h, 0.001));
  if (options.name == "rk4")
    return std::make_unique<Rk4Stepper>(local, RequirePositive("integrator.h", options.h, 0.001));
  if (options.name == "arkode-erk")
    return std::make_unique<ArkStepper>(local, comm, sunwrap::ParseArkodeErk(options));
  return std::make_unique<CvodeStepper>(local, comm, sunwrap::ParseCvode(options));
}

}  // namespace quadmr::distributed
