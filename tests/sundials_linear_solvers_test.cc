// The Newton linear solvers of cvode and arkode-mri (methods/sundials/linear_solver.h):
// klu and gmres (block Jacobi) against dense on the swarm at N = 5 and on the single
// quadrotor, SUNDIALS' counters, the pattern handed to KLU, and the dense refusal.

#include <gtest/gtest.h>

#include <fmt/format.h>
#include <string>
#include <sunlinsol/sunlinsol_klu.h>
#include <vector>

#include "core/errors.h"
#include "methods/sundials/arkode_mri.h"
#include "methods/sundials/cvode.h"
#include "models/swarm.h"
#include "simulation/config.h"
#include "simulation/registry.h"
#include "test_util.h"

namespace quadmr {
namespace {

using sunwrap::Cvode;
using sunwrap::CvodeSettings;
using sunwrap::LinearSolverKind;

struct Built {
  Registry registry = Registry::BuiltIn();
  Config config;
  std::unique_ptr<Problem> problem;
  Partition partition;
  explicit Built(const std::vector<std::string>& sets)
      : config(ParseConfig(registry, LoadConfigTable(std::nullopt, sets))),
        problem(BuildProblem(registry, config)),
        partition(ResolvePartition(registry, config)) {}
  const OdeSystem<kDynamic>& system() const { return AsTyped<kDynamic>(*problem)->system(); }
};

// cvode BDF with `kind` at rtol = atol = 1e-8 from the swarm's initial state to t = 2.
struct CvodeRun {
  Eigen::VectorXd y;
  sunwrap::SundialsCounters counters;
  RunStats stats;
  long matrix_nnz = 0;
};
CvodeRun RunCvode(const Built& b, LinearSolverKind kind, double t_end = 2.0) {
  CvodeSettings s;
  s.rtol = s.atol = 1e-8;
  s.linear_solver = kind;
  const Partition none{"none", b.problem->dim(), 0};
  Cvode<kDynamic> cvode(b.system(), none, s);
  cvode.Reset(0.0, b.problem->initial_state());
  EXPECT_TRUE(cvode.AdvanceTo(t_end)) << cvode.status().reason;
  return {cvode.y(), cvode.sundials_counters(), cvode.stats(), cvode.linear_system()->matrix_nnz()};
}

TEST(SwarmLinearSolvers, KluAndGmresAgreeWithDenseAtFiveVehicles) {
  const Built b({"model=swarm", "params.N=5", "params.K=4"});
  const CvodeRun dense = RunCvode(b, LinearSolverKind::kDense);
  const CvodeRun klu = RunCvode(b, LinearSolverKind::kKlu);
  const CvodeRun gmres = RunCvode(b, LinearSolverKind::kGmres);
  const double scale = dense.y.cwiseAbs().maxCoeff();
  // Same method, same tolerance: the solutions agree to a small multiple of it.
  EXPECT_LT((klu.y - dense.y).cwiseAbs().maxCoeff() / scale, 1e-7);
  EXPECT_LT((gmres.y - dense.y).cwiseAbs().maxCoeff() / scale, 1e-6);
  // KLU factors the exact same Newton matrices as dense: the same steps.
  EXPECT_NEAR(static_cast<double>(klu.counters.steps), static_cast<double>(dense.counters.steps),
              0.02 * static_cast<double>(dense.counters.steps) + 2);
  // KLU's matrix is the pattern plus the diagonal, far below 60^2.
  const int nnz = b.system().JacobianSparsity().nnz();
  EXPECT_GE(klu.matrix_nnz, nnz);
  EXPECT_LE(klu.matrix_nnz, nnz + b.problem->dim());
  EXPECT_LT(klu.matrix_nnz, 60 * 60 / 2);
}

// The swarm of SPEC 1.6 vehicles (16 states, rotor lag tau_m = 20 ms): the Newton
// matrices of every solver come from the same sparse Jacobian of 16 x 16 blocks.
TEST(SwarmLinearSolvers, KluAndGmresAgreeWithDenseOnRotorVehiclesAtFiveVehicles) {
  const Built b({"model=swarm", "params.N=5", "params.vehicle=rotors"});
  ASSERT_EQ(b.problem->dim(), 80);
  const CvodeRun dense = RunCvode(b, LinearSolverKind::kDense);
  const CvodeRun klu = RunCvode(b, LinearSolverKind::kKlu);
  const CvodeRun gmres = RunCvode(b, LinearSolverKind::kGmres);
  // Per state, relative to max(1, |y|): the rotor speeds are about 600 rad/s.
  const Eigen::ArrayXd scale = dense.y.cwiseAbs().array().max(1.0);
  EXPECT_LT(((klu.y - dense.y).cwiseAbs().array() / scale).maxCoeff(), 1e-6);
  EXPECT_LT(((gmres.y - dense.y).cwiseAbs().array() / scale).maxCoeff(), 1e-5);
  EXPECT_NEAR(static_cast<double>(klu.counters.steps), static_cast<double>(dense.counters.steps),
              0.02 * static_cast<double>(dense.counters.steps) + 2);
  EXPECT_LT(klu.matrix_nnz, 80 * 80 / 2);
}

// KLU factors the swarm's Newton matrix with AMD (not SUNDIALS' default COLAMD): its
// L + U holds the same number of entries per vehicle at every N (the symbolic
// factorisation is O(N), done once), and fewer than COLAMD's 206 per vehicle.
TEST(SwarmLinearSolvers, KluFactorFillPerVehicleIsFlatInN) {
  std::vector<double> fill;
  for (int n : {100, 1000}) {  // below ~100 the ring's closure is a visible share
    const Built b({"model=swarm", fmt::format("params.N={}", n)});
    CvodeSettings s;
    s.rtol = s.atol = 1e-6;
    s.linear_solver = LinearSolverKind::kKlu;
    Cvode<kDynamic> cvode(b.system(), Partition{"none", b.problem->dim(), 0}, s);
    cvode.Reset(0.0, b.problem->initial_state());
    ASSERT_TRUE(cvode.AdvanceTo(0.2)) << cvode.status().reason;
    SUNLinearSolver klu = cvode.linear_system()->solver();
    EXPECT_EQ(SUNLinSol_KLUGetCommon(klu)->ordering, 0);  // AMD
    const sun_klu_numeric* numeric = SUNLinSol_KLUGetNumeric(klu);
    fill.push_back(static_cast<double>(numeric->lnz + numeric->unz) / n);
    // Refactored at each set-up, analysed once: one symbolic object, its fill fixed.
    EXPECT_GT(cvode.sundials_counters().linear_setups, 1);
  }
  EXPECT_NEAR(fill[1], fill[0], 0.02 * fill[0]);
  EXPECT_LT(fill[1], 180.0);
}

TEST(SwarmLinearSolvers, CountersAreConsistentWithTheWorkDone) {
  const Built b({"model=swarm", "params.N=5"});
  const CvodeRun klu = RunCvode(b, LinearSolverKind::kKlu);
  // Direct solver: every Jacobian SUNDIALS asked for went through CountingRhs; no
  // difference quotients; one linear solve per Newton iteration.
  EXPECT_GT(klu.counters.jacobian_evals, 0);
  EXPECT_EQ(klu.stats.jacobian_evals, klu.counters.jacobian_evals);
  EXPECT_LE(klu.counters.jacobian_evals, klu.counters.linear_setups);
  EXPECT_EQ(klu.counters.rhs_linear_solver, 0);
  EXPECT_EQ(klu.stats.rhs_calls_full, klu.counters.rhs_explicit);
  EXPECT_EQ(klu.counters.linear_iterations, 0);

  const CvodeRun gmres = RunCvode(b, LinearSolverKind::kGmres);
  // Matrix-free: CVODE forms no Jacobian; the preconditioner's set-ups evaluate the
  // model's Jacobian (when CVODE does not let them reuse it) and each Krylov
  // iteration costs one difference-quotient RHS call (J v).
  EXPECT_EQ(gmres.counters.jacobian_evals, 0);
  EXPECT_GT(gmres.counters.prec_evals, 0);
  EXPECT_GE(gmres.counters.prec_evals, gmres.stats.jacobian_evals);
  EXPECT_GT(gmres.stats.jacobian_evals, 0);
  EXPECT_GT(gmres.counters.linear_iterations, 0);
  EXPECT_EQ(gmres.counters.jtimes_evals, gmres.counters.linear_iterations);
  EXPECT_EQ(gmres.counters.rhs_linear_solver, gmres.counters.jtimes_evals);
  EXPECT_EQ(gmres.stats.rhs_calls_full, gmres.counters.rhs_explicit + gmres.counters.rhs_linear_solver);
  EXPECT_GE(gmres.counters.prec_solves, gmres.counters.linear_iterations);
  // A good preconditioner: few Krylov iterations per Newton iteration.
  EXPECT_LT(gmres.counters.linear_iterations, 3 * gmres.counters.nonlinear_iterations);
}

TEST(SwarmLinearSolvers, SmallModelsRunKluAndGmresToo) {
  const Built b({"model=quadrotor"});
  IntegratorOptions o;
  o.name = "cvode";
  o.rtol = o.atol = 1e-9;
  std::vector<Eigen::VectorXd> finals;
  for (const char* ls : {"dense", "klu", "gmres"}) {
    o.linear_solver = ls;
    const RunResult r = b.problem->Simulate(o, Partition{"none", 12, 0}, 1.0);
    ASSERT_TRUE(r.status.ok) << ls << ": " << r.status.reason;
    finals.push_back(r.y.bottomRows(1).transpose());
  }
  EXPECT_LT((finals[1] - finals[0]).cwiseAbs().maxCoeff(), 1e-8);
  EXPECT_LT((finals[2] - finals[0]).cwiseAbs().maxCoeff(), 1e-7);
}

TEST(SwarmLinearSolvers, ImplicitMriCouplingRunsOnTheSwarmWithKlu) {
  const Built b({"model=swarm", "params.N=3", "partition=attitude"});
  IntegratorOptions o;
  o.name = "arkode-mri";
  o.coupling = "MRI_GARK_ESDIRK34a";
  o.H = 0.01;
  o.m = 2;
  std::vector<Eigen::VectorXd> finals;
  for (const char* ls : {"dense", "klu", "gmres"}) {
    o.linear_solver = ls;
    const RunResult r = b.problem->Simulate(o, b.partition, 0.5);
    ASSERT_TRUE(r.status.ok) << ls << ": " << r.status.reason;
    finals.push_back(r.y.bottomRows(1).transpose());
  }
  EXPECT_LT((finals[1] - finals[0]).cwiseAbs().maxCoeff(), 1e-8);
  EXPECT_LT((finals[2] - finals[0]).cwiseAbs().maxCoeff(), 1e-6);
}

TEST(SwarmLinearSolvers, DenseAboveTheMemoryBudgetIsRefusedNamingTheMatrixSize) {
  const Built big({"model=swarm", "params.N=10000", "integrator.name=cvode",
                   "integrator.linear_solver=dense"});
  try {
    big.problem->Prepare(big.config.integrator, big.partition);
    FAIL() << "dense at N = 10000 was not refused";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("120000 x 120000"), std::string::npos) << what;
    EXPECT_NE(what.find("limits.max_dense_jacobian"), std::string::npos) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos);
  }
  // The budget is configurable: 60 x 60 x 8 bytes = 28800 > 1e4.
  const Built small({"model=swarm", "params.N=5", "integrator.name=cvode",
                     "limits.max_dense_jacobian=1e4"});
  EXPECT_THROW(small.problem->Prepare(small.config.integrator, small.partition), InputError);
  const Built klu({"model=swarm", "params.N=10000", "integrator.name=cvode",
                   "integrator.linear_solver=klu"});
  EXPECT_NO_THROW(klu.problem->Prepare(klu.config.integrator, klu.partition));
}

TEST(SwarmLinearSolvers, UnknownLinearSolverListsTheValidNames) {
  const auto r = testing::RunCli("simulate --set integrator.name=cvode --set integrator.linear_solver=lu");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("integrator.linear_solver: unknown value 'lu' (valid: dense, klu, gmres)"),
            std::string::npos)
      << r.output;
}

}  // namespace
}  // namespace quadmr
