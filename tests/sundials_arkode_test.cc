// arkode-erk and arkode-mri: agreement with SUNDIALS' own ark_kpr_mri example (its
// published outputs), convergence orders, the hand-written RK4, dense against KLU,
// the counting wrapper against SUNDIALS' counters, re-runs after Reset, bad input.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <optional>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "methods/integrate.h"
#include "methods/integrator_registry.h"
#include "methods/sundials/arkode_erk.h"
#include "methods/sundials/arkode_mri.h"
#include "simulation/config.h"
#include "core/errors.h"
#include "simulation/registry.h"
#include "models/verification.h"
#include "kpr_setup.h"
#include "test_util.h"

namespace quadmr {
namespace {

using namespace kpr_setup;
using sunwrap::ArkodeErk;
using sunwrap::ArkodeMri;
using sunwrap::SundialsCounters;

// The run of ark_kpr_mri.c: outputs every 0.1 on (0, 5], and its error metric, the
// RMS over those outputs of each component's error and of both together.
struct KprErrors {
  double u = 0, v = 0, total = 0;
  SundialsCounters counters;
  RunStats stats;
  RunStatus status;
};
KprErrors RunKpr(Integrator<2>* integrator) {
  const OutputGrid grid = MakeOutputGrid(0.0, 5.0, 0.1, integrator->macro_step());
  KprErrors e;
  int outputs = 0;
  IntegrateOnGrid<2>(*integrator, Kpr().Exact(0.0), grid, [&](double t, const Vector<2>& y) {
    if (t == 0.0) return;
    const Vector<2> err = y - Kpr().Exact(t);
    e.u += err[0] * err[0];
    e.v += err[1] * err[1];
    ++outputs;
  });
  e.total = std::sqrt((e.u + e.v) / outputs / 2);
  e.u = std::sqrt(e.u / outputs);
  e.v = std::sqrt(e.v / outputs);
  e.counters = dynamic_cast<const sunwrap::SundialsIntegrator<2>&>(*integrator).sundials_counters();
  e.stats = integrator->stats();
  e.status = integrator->status();
  return e;
}
KprErrors RunKpr(const IntegratorOptions& options) {
  return RunKpr(MakeIntegrator<2>(options, Kpr(), KprSplit()).get());
}

// ---------------------------------------------------------------------------------
// SUNDIALS' published outputs of ark_kpr_mri.c, read as a new user would read them.

const char* kExampleDir = "/usr/share/doc/libsundials-dev/examples/arkode/C_serial";

struct PublishedRun {
  double hs = 0, hf = 0;
  long nsts = 0, nstf = 0;
  double u = 0, v = 0, total = 0;
  long fs = -1, fse = -1, fsi = -1, ff = -1;  // -1: not printed
  long newton = -1, jacobian = -1;
  long fast_newton = -1, fast_jacobian = -1;  // solve type 2: the DIRK fast stepper
};

std::optional<PublishedRun> ReadPublished(const std::string& file) {
  std::ifstream in(std::string(kExampleDir) + "/" + file);
  if (!in) return std::nullopt;
  std::stringstream buffer;
  buffer << in.rdbuf();
  const std::string text = buffer.str();
  auto number = [&](const std::string& pattern) -> std::optional<double> {
    std::smatch m;
    if (!std::regex_search(text, m, std::regex(pattern))) return std::nullopt;
    return std::stod(m[1]);
  };
  auto count = [&](const std::string& pattern) {
    const auto v = number(pattern);
    return v ? static_cast<long>(*v) : -1L;
  };
  const std::string real = "([-+0-9.eE]+)";
  PublishedRun p;
  p.hs = number("hs = " + real).value_or(0);
  p.hf = number("hf = " + real).value_or(0);
  p.nsts = count("nsts = " + real);
  p.nstf = count("nstf = " + real);
  p.u = number("u error = " + real).value_or(0);
  p.v = number("v error = " + real).value_or(0);
  p.total = number("total error = " + real).value_or(0);
  p.fs = count("Fs = " + real);
  p.fse = count("Fse = " + real);
  p.fsi = count("Fsi = " + real);
  p.ff = count("Ff = " + real);
  p.newton = count("Slow Newton iters = " + real);
  p.jacobian = count("Slow Jacobian evals = " + real);
  p.fast_newton = count("Fast Newton iters = " + real);
  p.fast_jacobian = count("Fast Jacobian evals = " + real);
  return p;
}

struct ExampleCase {
  const char* file;  // ark_kpr_mri_<solve_type>_<hs>.out
  const char* coupling;
  const char* inner_table;  // the example's ERK-3-3 / ERK-4-4
};

void PrintTo(const ExampleCase& c, std::ostream* os) { *os << c.file; }

class KprExample : public ::testing::TestWithParam<ExampleCase> {};

// The example runs ARK_NORMAL without a stop time, so at t = 5 it steps once past the
// end and interpolates back; here the stop time ends the run at t = 5.  Its counts
// are those of one more step; its errors agree to the printed digits (the ones that
// differ are interpolation and round-off in the last digit).
TEST_P(KprExample, MatchesSundialsPublishedOutput) {
  const ExampleCase& c = GetParam();
  const auto published = ReadPublished(c.file);
  if (!published) GTEST_SKIP() << "SUNDIALS example output " << c.file << " not installed";
  const PublishedRun& p = *published;
  const int m = static_cast<int>(std::lround(p.hs / p.hf));
  IntegratorOptions o = Mri(c.coupling, p.hs, m);
  o.inner_table = c.inner_table;
  const KprErrors e = RunKpr(o);
  ASSERT_TRUE(e.status.ok) << e.status.reason;

  EXPECT_NEAR(e.u / p.u, 1.0, 0.03) << e.u << " vs " << p.u;
  EXPECT_NEAR(e.v / p.v, 1.0, 0.03) << e.v << " vs " << p.v;
  EXPECT_NEAR(e.total / p.total, 1.0, 0.03) << e.total << " vs " << p.total;

  const long steps = std::lround(5.0 / p.hs);
  EXPECT_EQ(e.counters.steps, steps);
  const long extra = p.nsts - steps;
  EXPECT_TRUE(extra == 0 || extra == 1) << "published nsts " << p.nsts;
  // Inner steps per slow step, and per-step RHS counts, as published.
  EXPECT_EQ(e.counters.inner_steps * p.nsts, p.nstf * e.counters.steps);
  auto expect_count = [&](long ours, long theirs, const char* what) {
    if (theirs < 0) return;
    EXPECT_EQ(ours + extra * (ours / steps), theirs) << what;
  };
  const bool imex = p.fse >= 0;
  const bool implicit = p.newton >= 0;
  expect_count(imex ? e.counters.rhs_explicit : 0, p.fse, "Fse");
  expect_count(e.counters.rhs_implicit, p.fsi, "Fsi");
  expect_count(implicit ? e.counters.rhs_implicit : e.counters.rhs_explicit, p.fs, "Fs");
  expect_count(e.counters.rhs_inner, p.ff, "Ff");
  if (extra == 0 && implicit) {
    EXPECT_EQ(e.counters.nonlinear_iterations, p.newton);
    EXPECT_EQ(e.counters.jacobian_evals, p.jacobian);
  }
}

// Solve types 1-4 of the example have no slow or no fast part (not this split);
// the *_-100_100_0.5_1 files use MRIStepSetDeduceImplicitRhs, which is not exposed.
INSTANTIATE_TEST_SUITE_P(
    ArkKprMri, KprExample,
    ::testing::Values(ExampleCase{"ark_kpr_mri.out", "MIS_KW3", "rk3"},
                      ExampleCase{"ark_kpr_mri_0_0.002.out", "MIS_KW3", "rk3"},
                      ExampleCase{"ark_kpr_mri_5_0.002.out", "MRI_GARK_ERK45a", "rk4"},
                      ExampleCase{"ark_kpr_mri_6_0.005.out", "MRI_GARK_ERK45a", "rk3"},
                      ExampleCase{"ark_kpr_mri_7_0.001.out", "MRI_GARK_ESDIRK34a", "rk3"},
                      ExampleCase{"ark_kpr_mri_8_0.001.out", "IMEX_MRI_GARK3b", "rk3"},
                      ExampleCase{"ark_kpr_mri_9_0.001.out", "IMEX_MRI_GARK4", "rk4"}),
    [](const auto& info) { return testing::CaseName(info.param.file); });

// Solve type 2 of the example: no slow part, the whole problem on the DIRK fast
// stepper (its hand-built ESDIRK-3-3, our `esdirk3`) at hf = hs/100, Newton on the full
// Jacobian, reltol = hs^3, abstol = 1e-11.  Here: every state fast, so fS = 0 and fF =
// f, J_F = df/dy, and the default inner tolerances are the example's.  Not identical:
// its slow method is the MIS form of a hand-built 2-stage ERK (c = 0, 2/3, 1), which no
// coupling name reaches; with fS = 0 a coupling only places the stage ends where the
// inner stepper stops, and MIS_KW3 (c = 0, 1/3, 3/4, 1) stops at other ones.  Both give
// 101 inner steps per slow step (67 + 34 against 34 + 42 + 25, the last of each
// shortened), so the step counts match exactly; the trajectories differ within the
// Newton tolerance, and so may the Newton counts.
TEST(KprExampleDirkFast, SolveType2MatchesSundialsPublishedOutput) {
  const auto published = ReadPublished("ark_kpr_mri_2_0.005.out");
  if (!published) GTEST_SKIP() << "SUNDIALS example output ark_kpr_mri_2_0.005.out not installed";
  const PublishedRun& p = *published;
  ASSERT_EQ(p.hs, 0.005);
  IntegratorOptions o = Mri("MIS_KW3", p.hs, static_cast<int>(std::lround(p.hs / p.hf)));
  o.inner_table = "esdirk3";
  auto integrator = MakeIntegrator<2>(o, Kpr(), Partition{"all", 2, Bit(0) | Bit(1)});
  const auto& mri = dynamic_cast<const ArkodeMri<2>&>(*integrator);
  EXPECT_EQ(mri.settings().inner_rtol, 0.005 * 0.005 * 0.005);  // the example's 1.25e-7
  EXPECT_EQ(mri.settings().inner_atol, 1e-11);
  const KprErrors e = RunKpr(integrator.get());
  ASSERT_TRUE(e.status.ok) << e.status.reason;
  // The example steps once past t = 5 (see KprExample).
  ASSERT_EQ(p.nsts, 1001);
  EXPECT_EQ(e.counters.steps, 1000);
  EXPECT_EQ(e.counters.inner_steps * p.nsts, p.nstf * e.counters.steps);  // 101 per step
  // The example prints only the inner explicit calls (Ff = 0); ours are all implicit.
  EXPECT_EQ(p.ff, 0);
  EXPECT_EQ(e.stats.rhs_calls_fast, e.counters.rhs_inner);
  EXPECT_GT(e.counters.rhs_inner, 2 * e.counters.inner_steps);
  // Errors ~1e-11 are the Newton tolerance's, not the method's (order 3 at hf = 5e-5
  // would give ~1e-13): both runs sit at that floor, within a factor 2.
  for (auto [ours, theirs] : {std::pair{e.u, p.u}, {e.v, p.v}, {e.total, p.total}}) {
    EXPECT_GT(ours, theirs / 2);
    EXPECT_LT(ours, theirs * 2);
  }
  // Newton iterations per inner step (two implicit stages each) and Jacobian
  // evaluations per inner step: the example's 2.6 and 0.0165.
  const double ours_newton = double(e.counters.inner_nonlinear_iterations) / e.counters.inner_steps;
  const double theirs_newton = double(p.fast_newton) / p.nstf;
  EXPECT_NEAR(ours_newton / theirs_newton, 1.0, 0.05) << ours_newton << " vs " << theirs_newton;
  const double ours_jac = double(e.counters.inner_jacobian_evals) / e.counters.inner_steps;
  const double theirs_jac = double(p.fast_jacobian) / p.nstf;
  EXPECT_NEAR(ours_jac / theirs_jac, 1.0, 0.2) << ours_jac << " vs " << theirs_jac;
  EXPECT_EQ(e.counters.inner_nonlinear_conv_fails, 0);
  EXPECT_EQ(e.counters.nonlinear_iterations, 0);  // explicit coupling: no slow Newton
}

// ---------------------------------------------------------------------------------
// Convergence orders on kpr (the example's metric), H halved with m fixed, so the
// slow error O(H^q) and the inner rk3/rk4 error O((H/m)^p) shrink together.

struct OrderCase {
  const char* coupling;
  double order;
  double H0;  // largest slow step; then H0/2, H0/4
  int m;
  double rtol, atol;  // 0: the default Newton tolerances
};
void PrintTo(const OrderCase& c, std::ostream* os) { *os << c.coupling; }

class KprOrder : public ::testing::TestWithParam<OrderCase> {};

TEST_P(KprOrder, ConvergesAtTheCouplingsOrder) {
  const OrderCase& c = GetParam();
  std::vector<double> steps, errors;
  for (double H = c.H0; H > c.H0 / 5; H /= 2) {
    IntegratorOptions o = Mri(c.coupling, H, c.m);
    if (c.rtol > 0) {
      o.rtol = c.rtol;
      o.atol = c.atol;
    }
    const KprErrors e = RunKpr(o);
    ASSERT_TRUE(e.status.ok) << e.status.reason;
    steps.push_back(H);
    errors.push_back(e.total);
  }
  EXPECT_NEAR(testing::LogLogSlope(steps, errors), c.order, 0.3)
      << errors[0] << " " << errors[1] << " " << errors[2];
}

// Explicit couplings need H < 1/|G| = 0.01.  IRK21a's default Newton tolerance H^2
// would dominate its error, so it runs with a fixed tight one (and small H: with a
// fixed step one Newton failure ends the run, and tight tolerances fail at larger H).
INSTANTIATE_TEST_SUITE_P(Couplings, KprOrder,
                         ::testing::Values(OrderCase{"MIS_KW3", 3, 0.005, 10, 0, 0},
                                           OrderCase{"MRI_GARK_ERK33a", 3, 0.005, 10, 0, 0},
                                           OrderCase{"MRI_GARK_ERK45a", 4, 0.005, 10, 0, 0},
                                           OrderCase{"MRI_GARK_IRK21a", 2, 0.00125, 4, 1e-10,
                                                     1e-12},
                                           OrderCase{"MRI_GARK_ESDIRK34a", 3, 0.0025, 10, 0, 0},
                                           OrderCase{"MRI_GARK_ESDIRK46a", 4, 0.01, 10, 0, 0},
                                           OrderCase{"IMEX_MRI_GARK3a", 3, 0.005, 10, 0, 0},
                                           OrderCase{"IMEX_MRI_GARK3b", 3, 0.005, 10, 0, 0},
                                           OrderCase{"IMEX_MRI_GARK4", 4, 0.01, 10, 0, 0}),
                         [](const auto& info) { return testing::CaseName(info.param.coupling); });

// ---------------------------------------------------------------------------------
// The closed-loop quadrotor through the registry and a config, as the CLI builds it.

struct Quadrotor {
  Registry registry = Registry::BuiltIn();
  Config config;
  std::unique_ptr<Problem> problem;
  Partition partition;
  explicit Quadrotor(const std::vector<std::string>& sets) {
    std::vector<std::string> all = {"model=quadrotor", "scenario=step"};
    all.insert(all.end(), sets.begin(), sets.end());
    config = ParseConfig(registry, LoadConfigTable(std::nullopt, all));
    problem = BuildProblem(registry, config);
    partition = ResolvePartition(registry, config);
  }
  RunResult Run(const IntegratorOptions& o) const {
    return problem->Simulate(o, partition, problem->output_dt());
  }
};

double MaxRelativeDifference(const RunResult& a, const RunResult& b) {
  EXPECT_EQ(a.y.rows(), b.y.rows());
  return (a.y - b.y).cwiseAbs().maxCoeff() / b.y.cwiseAbs().maxCoeff();
}

TEST(ArkodeErk, Rk4TableAgreesWithHandWrittenRk4ToRoundOff) {
  const Quadrotor quad({});
  IntegratorOptions sundials_rk4;
  sundials_rk4.name = "arkode-erk";
  sundials_rk4.table = "rk4";
  sundials_rk4.h = 0.001;
  IntegratorOptions hand_rk4;
  hand_rk4.name = "rk4";
  hand_rk4.h = 0.001;
  const RunResult a = quad.Run(sundials_rk4), b = quad.Run(hand_rk4);
  ASSERT_TRUE(a.status.ok) << a.status.reason;
  EXPECT_LT(MaxRelativeDifference(a, b), 1e-13);
  EXPECT_EQ(a.stats.steps_slow, 5000);
  // Four evaluations per step; ARKStep adds one of f(t0, y0) at the start.
  EXPECT_NEAR(a.stats.rhs_calls_full, b.stats.rhs_calls_full, 1);
}

TEST(ArkodeErk, FixedStepTablesConvergeAtTheirOrders) {
  const Linear2System linear2{Linear2Params{}};
  const Partition none{"none", 2, 0};
  const Vector<2> y0(1.0, 1.0);
  // Tables that SUNDIALS 6.4.1's ERKStep mishandles (they run with ARKStep) and two
  // that it handles, each at steps where its error is well above round-off.
  struct Case {
    std::string table;
    double order, h0;
  };
  for (const Case& c :
       {Case{"rk3", 3, 0.01}, Case{"rk4", 4, 0.01}, Case{"HEUN_EULER_2_1_2", 2, 0.004},
        Case{"ARKODE_VERNER_8_5_6", 6, 0.04}, Case{"ZONNEVELD_5_3_4", 4, 0.01},
        Case{"ARKODE_DORMAND_PRINCE_7_4_5", 5, 0.02}}) {
    const std::string& table = c.table;
    const double order = c.order;
    std::vector<double> steps, errors;
    for (double h : {c.h0, c.h0 / 2, c.h0 / 4}) {
      IntegratorOptions o;
      o.name = "arkode-erk";
      o.table = table;
      o.h = h;
      auto integrator = MakeIntegrator<2>(o, linear2, none);
      integrator->Reset(0.0, y0);
      ASSERT_TRUE(integrator->AdvanceTo(0.4)) << integrator->status().reason;
      steps.push_back(h);
      errors.push_back((integrator->y() - linear2.Exact(0.4, 0.0, y0)).norm());
    }
    EXPECT_NEAR(testing::LogLogSlope(steps, errors), order, 0.4)
        << table << " " << errors[0] << " " << errors[1] << " " << errors[2];
  }
}

TEST(ArkodeErk, AdaptiveRunMeetsItsToleranceAtExactOutputTimes) {
  std::vector<double> error_at;
  for (double rtol : {1e-6, 1e-9}) {
    IntegratorOptions o;
    o.name = "arkode-erk";
    o.rtol = rtol;
    o.atol = 1e-3 * rtol;
    auto integrator = MakeIntegrator<2>(o, Kpr(), KprSplit());
    EXPECT_FALSE(integrator->macro_step().has_value());
    integrator->Reset(0.0, Kpr().Exact(0.0));
    double worst = 0;
    for (int k = 1; k <= 50; ++k) {
      const double tout = 0.1 * k;
      ASSERT_TRUE(integrator->AdvanceTo(tout)) << integrator->status().reason;
      EXPECT_EQ(integrator->t(), tout);
      worst = std::max(worst, (integrator->y() - Kpr().Exact(tout)).cwiseAbs().maxCoeff());
    }
    EXPECT_LT(worst, 100 * rtol);
    error_at.push_back(worst);
  }
  EXPECT_LT(error_at[1], 1e-2 * error_at[0]);
}

TEST(ArkodeErk, CountingWrapperEqualsSundialsCounters) {
  const Quadrotor quad({});
  for (const bool adaptive : {false, true}) {
    IntegratorOptions o;
    o.name = "arkode-erk";
    if (!adaptive) o.h = 0.002;
    auto run = quad.problem->Prepare(o, quad.partition);
    const RunResult r = run->Run(quad.problem->Grid(0.01, run->macro_step()));
    ASSERT_TRUE(r.status.ok);
    auto integrator = MakeIntegrator<12>(o, AsTyped<12>(*quad.problem)->system(), quad.partition);
    IntegrateOnGrid<12>(*integrator, AsTyped<12>(*quad.problem)->y0(),
                        MakeOutputGrid(0.0, 5.0, 0.01, integrator->macro_step()),
                        [](double, const Vector<12>&) {});
    const auto& c = dynamic_cast<const ArkodeErk<12>&>(*integrator).sundials_counters();
    const RunStats& s = integrator->stats();
    EXPECT_EQ(s.rhs_calls_full, c.rhs_explicit);
    EXPECT_EQ(s.rhs_calls_slow + s.rhs_calls_fast, 0);
    EXPECT_EQ(s.rhs_components(), 12 * c.rhs_explicit);
    EXPECT_EQ(s.steps_slow, c.steps);
    EXPECT_EQ(s.steps_fast, c.steps);
    EXPECT_EQ(s.error_test_failures, c.error_test_fails);
    EXPECT_EQ(r.stats.rhs_calls_full, s.rhs_calls_full);  // the Problem path counts alike
    if (!adaptive) {
      EXPECT_EQ(c.steps, 2500);
    }
  }
}

TEST(ArkodeErk, RejectsToleranceOnFixedStepAndUnknownOrEmbeddingFreeTables) {
  IntegratorOptions o;
  o.name = "arkode-erk";
  o.h = 0.01;
  o.rtol = 1e-6;
  try {
    MakeIntegrator<2>(o, Kpr(), KprSplit());
    FAIL() << "tolerances with h accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("tolerances on a fixed-step method"), std::string::npos)
        << e.what();
  }
  o.rtol.reset();
  o.table = "RK45";
  try {
    MakeIntegrator<2>(o, Kpr(), KprSplit());
    FAIL() << "unknown table accepted";
  } catch (const InputError& e) {
    const std::string msg = e.what();
    for (const char* name : {"integrator.table", "RK45", "rk3", "rk4",
                             "ARKODE_DORMAND_PRINCE_7_4_5", "ARKODE_ARK548L2SAb_ERK_8_4_5"})
      EXPECT_NE(msg.find(name), std::string::npos) << msg;
  }
  o.h.reset();
  o.table = "rk4";
  EXPECT_THROW(MakeIntegrator<2>(o, Kpr(), KprSplit()), InputError);  // no embedding
  o.table = "DORMAND_PRINCE_7_4_5";
  const auto erk = MakeIntegrator<2>(o, Kpr(), KprSplit());
  EXPECT_EQ(dynamic_cast<const ArkodeErk<2>&>(*erk).settings().table,
            "ARKODE_DORMAND_PRINCE_7_4_5");
  o.table.reset();
  o.h = -0.1;
  EXPECT_THROW(MakeIntegrator<2>(o, Kpr(), KprSplit()), InputError);
}

TEST(ArkodeErk, NonFiniteRightHandSideIsAFailedRunNamingTheFlag) {
  IntegratorOptions o;
  o.name = "arkode-erk";
  o.h = 0.01;
  auto integrator = MakeIntegrator<2>(o, Kpr(), KprSplit());
  integrator->Reset(0.0, Vector<2>(0.0, 1.0));  // u = 0: kpr divides by u
  EXPECT_FALSE(integrator->AdvanceTo(0.1));
  const RunStatus& s = integrator->status();
  EXPECT_FALSE(s.ok);
  EXPECT_NE(s.reason.find("non-finite right-hand side at t = 0"), std::string::npos) << s.reason;
  EXPECT_NE(s.reason.find("Evolve failed with flag -8 (ARK_RHSFUNC_FAIL)"), std::string::npos)
      << s.reason;
  EXPECT_EQ(s.t_fail, 0.0);
  EXPECT_FALSE(integrator->AdvanceTo(0.2));  // stays failed
}

// ---------------------------------------------------------------------------------

TEST(ArkodeMri, DenseAndKluGiveTheSameTrajectoryToRoundOff) {
  const Quadrotor quad({});
  // Implicit slow, then a DIRK inner table (the inner Newton's solver), then both.
  struct Case {
    const char* coupling;
    const char* inner;
  };
  for (const Case& c : {Case{"MRI_GARK_ESDIRK34a", "rk3"}, Case{"MIS_KW3", "ARKODE_SDIRK_2_1_2"},
                        Case{"MRI_GARK_IRK21a", "ESDIRK324L2SA_4_2_3"}}) {
    const std::string coupling = std::string(c.coupling) + " / " + c.inner;
    IntegratorOptions o = Mri(c.coupling, 0.01, 4);
    o.inner_table = c.inner;
    o.linear_solver = "dense";
    const RunResult dense = quad.Run(o);
    o.linear_solver = "klu";
    const RunResult klu = quad.Run(o);
    ASSERT_TRUE(dense.status.ok && klu.status.ok) << dense.status.reason << klu.status.reason;
    EXPECT_LT(MaxRelativeDifference(klu, dense), 1e-12) << coupling;
    EXPECT_EQ(klu.stats.linear_solves, dense.stats.linear_solves) << coupling;
    EXPECT_GT(dense.stats.jacobian_evals, 0);
  }
}

TEST(ArkodeMri, CountingWrapperEqualsSundialsCounters) {
  const Quadrotor quad({});
  const auto& system = AsTyped<12>(*quad.problem)->system();
  const Partition& p = quad.partition;  // paper: fast {vx, vy, q, r}
  struct Case {
    const char* coupling;
    const char* inner;
  };
  for (const Case& k : {Case{"MIS_KW3", "rk3"}, Case{"MRI_GARK_ESDIRK34a", "rk3"},
                        Case{"MIS_KW3", "ARKODE_SDIRK_2_1_2"},
                        Case{"MRI_GARK_ESDIRK46a", "ARKODE_ESDIRK436L2SA_6_3_4"}}) {
    const std::string coupling = std::string(k.coupling) + " / " + k.inner;
    IntegratorOptions o = Mri(k.coupling, 0.01, 4);
    o.inner_table = k.inner;
    auto integrator = MakeIntegrator<12>(o, system, p);
    IntegrateOnGrid<12>(*integrator, AsTyped<12>(*quad.problem)->y0(),
                        MakeOutputGrid(0.0, 5.0, 0.01, integrator->macro_step()),
                        [](double, const Vector<12>&) {});
    ASSERT_TRUE(integrator->status().ok) << integrator->status().reason;
    const auto& mri = dynamic_cast<const ArkodeMri<12>&>(*integrator);
    const SundialsCounters& c = mri.sundials_counters();
    const RunStats& s = integrator->stats();
    const bool explicit_slow = mri.settings().kind == sunwrap::MriCouplingKind::kExplicit;
    // Explicit: fS is MRIStep's fse.  Implicit: its fsi.  The inner fF: ARKStep's fe
    // (explicit table) or fi (DIRK), rhs_inner their sum.
    EXPECT_EQ(s.rhs_calls_slow, explicit_slow ? c.rhs_explicit : c.rhs_implicit) << coupling;
    EXPECT_EQ(s.rhs_calls_fast, c.rhs_inner) << coupling;
    EXPECT_EQ(s.rhs_calls_full, 0);
    EXPECT_EQ(s.rhs_components_slow, s.rhs_calls_slow * p.slow_count());
    EXPECT_EQ(s.rhs_components_fast, s.rhs_calls_fast * p.fast_count());
    EXPECT_EQ(s.steps_slow, 500);
    EXPECT_EQ(c.steps, 500);
    EXPECT_EQ(s.steps_fast, c.inner_steps);
    // Both Newton levels: MRIStep's (implicit coupling) and the inner ARKStep's (DIRK).
    EXPECT_EQ(s.jacobian_evals, c.jacobian_evals + c.inner_jacobian_evals) << coupling;
    EXPECT_EQ(s.linear_setups, c.linear_setups + c.inner_linear_setups) << coupling;
    EXPECT_EQ(s.linear_solves, c.nonlinear_iterations + c.inner_nonlinear_iterations)
        << coupling;
    EXPECT_EQ(s.convergence_failures, c.nonlinear_conv_fails + c.inner_nonlinear_conv_fails);
    EXPECT_EQ(c.nonlinear_iterations > 0, !explicit_slow) << coupling;
    EXPECT_EQ(c.inner_nonlinear_iterations > 0, mri.settings().inner_implicit) << coupling;
    EXPECT_EQ(c.inner_jacobian_evals > 0, mri.settings().inner_implicit) << coupling;
    EXPECT_FALSE(mri.has_imex_explicit_part());
  }
}

TEST(ArkodeMri, ImexCouplingIsRefusedWhereTheModelHasNoImexSplit) {
  const Quadrotor quad({});
  const auto& system = AsTyped<12>(*quad.problem)->system();
  auto refusal = [](auto make) -> std::string {
    try {
      make();
    } catch (const InputError& e) {
      return e.what();
    }
    return "(no error)";
  };
  const std::string quadrotor = refusal(
      [&] { MakeIntegrator<12>(Mri("IMEX_MRI_GARK3b", 0.01, 4), system, quad.partition); });
  for (const char* s : {"integrator.coupling: ARKODE_IMEX_MRI_GARK3b is an IMEX coupling",
                        "this model supplies no IMEX split", "valid here: ARKODE_MIS_KW3",
                        "ARKODE_MRI_GARK_ESDIRK46a (the explicit and implicit couplings)"})
    EXPECT_NE(quadrotor.find(s), std::string::npos) << quadrotor;
  EXPECT_EQ(quadrotor.find("IMEX_MRI_GARK4"), std::string::npos) << quadrotor;
  EXPECT_EQ(quadrotor.find('\n'), std::string::npos);
  // kpr has a split, but its fSE = r'/(2u) is the u row: with u fast it is not slow.
  const std::string u_fast = refusal(
      [&] { MakeIntegrator<2>(Mri("IMEX_MRI_GARK4", 0.01, 4), Kpr(), Partition{"u", 2, Bit(0)}); });
  EXPECT_NE(u_fast.find("fSE has fast components in partition 'u'"), std::string::npos) << u_fast;
  // Through the CLI's path: one line, exit 2 (InputError) before any work.
  const Quadrotor cli({"integrator.name=arkode-mri", "integrator.H=0.01",
                       "integrator.coupling=IMEX_MRI_GARK3a"});
  EXPECT_THROW(cli.problem->Prepare(cli.config.integrator, cli.partition), InputError);
}

TEST(ArkodeMri, ImexSplitOnKprTreatsTheForcingTermExplicitly) {
  auto integrator = MakeIntegrator<2>(Mri("IMEX_MRI_GARK3b", 0.01, 10), Kpr(), KprSplit());
  const auto& mri = dynamic_cast<const ArkodeMri<2>&>(*integrator);
  EXPECT_TRUE(mri.has_imex_explicit_part());
  IntegrateOnGrid<2>(*integrator, Kpr().Exact(0.0), MakeOutputGrid(0.0, 1.0, 0.1, 0.01),
                     [](double, const Vector<2>&) {});
  ASSERT_TRUE(integrator->status().ok);
  // fSI goes through the counting wrapper; fSE = r'/(2u) is not the model's RHS.
  EXPECT_EQ(integrator->stats().rhs_calls_slow, mri.sundials_counters().rhs_implicit);
  EXPECT_GT(mri.sundials_counters().rhs_explicit, 0);
}

TEST(ArkodeMri, ResetRepeatsARunWithoutRecreatingSundialsObjects) {
  for (const char* coupling : {"MIS_KW3", "IMEX_MRI_GARK4"}) {
    auto integrator = MakeIntegrator<2>(Mri(coupling, 0.005, 4), Kpr(), KprSplit());
    const OutputGrid grid = MakeOutputGrid(0.0, 1.0, 0.1, integrator->macro_step());
    std::vector<Vector<2>> first, second;
    IntegrateOnGrid<2>(*integrator, Kpr().Exact(0.0), grid,
                       [&](double, const Vector<2>& y) { first.push_back(y); });
    const RunStats stats = integrator->stats();
    IntegrateOnGrid<2>(*integrator, Kpr().Exact(0.0), grid,
                       [&](double, const Vector<2>& y) { second.push_back(y); });
    ASSERT_EQ(first.size(), second.size());
    for (size_t k = 0; k < first.size(); ++k) EXPECT_EQ(first[k], second[k]) << coupling;
    const RunStats& again = integrator->stats();
    EXPECT_EQ(again.steps_slow, stats.steps_slow);
    EXPECT_EQ(again.steps_fast, stats.steps_fast);
    EXPECT_EQ(again.rhs_calls_slow, stats.rhs_calls_slow);
    EXPECT_EQ(again.rhs_calls_fast, stats.rhs_calls_fast);
    EXPECT_EQ(again.jacobian_evals, stats.jacobian_evals);
    EXPECT_EQ(again.steps_slow, 200);
  }
}

TEST(ArkodeMri, RejectsUnknownCouplingsMissingStepAndToleranceOnExplicitCouplings) {
  const std::string unknown = InputErrorOf(Mri("MIS_KW4", 0.01, 4));
  for (const char* s : {"integrator.coupling", "MIS_KW4", "ARKODE_MIS_KW3",
                        "ARKODE_MRI_GARK_ERK45a", "ARKODE_IMEX_MRI_GARK4", "prefix is optional"})
    EXPECT_NE(unknown.find(s), std::string::npos) << unknown;

  IntegratorOptions no_step = Mri("MIS_KW3", 0.01, 4);
  no_step.H.reset();
  EXPECT_NE(InputErrorOf(no_step).find("integrator.H: required"), std::string::npos);

  IntegratorOptions tol = Mri("MRI_GARK_ERK33a", 0.01, 4);
  tol.atol = 1e-8;
  EXPECT_NE(InputErrorOf(tol).find("tolerances on a fixed-step method"), std::string::npos)
      << InputErrorOf(tol);

  IntegratorOptions inner = Mri("MIS_KW3", 0.01, 4);
  inner.inner_table = "euler";
  EXPECT_NE(InputErrorOf(inner).find("integrator.inner_table: unknown value 'euler'"),
            std::string::npos);

  IntegratorOptions solver = Mri("MRI_GARK_IRK21a", 0.01, 4);
  solver.linear_solver = "lapack";
  EXPECT_NE(InputErrorOf(solver).find("valid: dense, klu"), std::string::npos)
      << InputErrorOf(solver);

  EXPECT_NE(InputErrorOf(Mri("MIS_KW3", 0.01, 0)).find("integrator.m"), std::string::npos);

  // With or without the ARKODE_ prefix.
  auto prefixed = MakeIntegrator<2>(Mri("ARKODE_MRI_GARK_ESDIRK46a", 0.01, 4), Kpr(), KprSplit());
  const auto& mri = dynamic_cast<const ArkodeMri<2>&>(*prefixed);
  EXPECT_EQ(mri.settings().coupling, "ARKODE_MRI_GARK_ESDIRK46a");
  EXPECT_EQ(mri.settings().kind, sunwrap::MriCouplingKind::kImplicit);
  EXPECT_EQ(mri.settings().inner_table, "rk4");  // order-4 coupling
  EXPECT_EQ(prefixed->macro_step(), 0.01);
}

// x' = -1000 x (slow, stiff), z' = -z (fast), whose Jacobian claims d(x')/dx = +1000:
// Newton's matrix I - gamma J then has the wrong sign and the iteration diverges.
class WrongJacobian final : public OdeSystem<2> {
 public:
  void Evaluate(double, const State& y, const ComponentSet& which, State& dydt) const override {
    if (which.has(0)) dydt[0] = -1000.0 * y[0];
    if (which.has(1)) dydt[1] = -y[1];
  }
  void EvaluateJacobian(double, const State&, Jacobian& jac) const override {
    jac << 1000.0, 0.0, 0.0, -1.0;
  }
};

TEST(ArkodeMri, NewtonFailureAtFixedStepIsAFailedRunNamingTheFlag) {
  // With a fixed step MRIStep cannot retry with a smaller one.  (Newton converges on
  // kpr at any tolerance SUNDIALS accepts with its 10 iterations; it takes a wrong
  // Jacobian to make it fail.)
  const WrongJacobian system;
  auto integrator = MakeIntegrator<2>(Mri("MRI_GARK_IRK21a", 0.01, 10), system,
                                      Partition{"z", 2, Bit(1)});
  IntegrateOnGrid<2>(*integrator, Vector<2>(1.0, 1.0), MakeOutputGrid(0.0, 1.0, 0.1, 0.01),
                     [](double, const Vector<2>&) {});
  const RunStatus& s = integrator->status();
  EXPECT_FALSE(s.ok);
  EXPECT_NE(s.reason.find("MRIStepEvolve failed with flag -4 (ARK_CONV_FAILURE)"),
            std::string::npos)
      << s.reason;
  EXPECT_GE(s.t_fail, 0.0);
  EXPECT_LT(s.t_fail, 0.02);
}

TEST(ArkodeMri, OutputTimeOffTheStepGridIsAFailedRun) {
  auto integrator = MakeIntegrator<2>(Mri("MIS_KW3", 0.01, 4), Kpr(), KprSplit());
  integrator->Reset(0.0, Kpr().Exact(0.0));
  ASSERT_TRUE(integrator->AdvanceTo(0.02));
  EXPECT_FALSE(integrator->AdvanceTo(0.025));
  EXPECT_NE(integrator->status().reason.find("not on the step grid"), std::string::npos)
      << integrator->status().reason;
  EXPECT_EQ(integrator->t(), 0.02);
}

TEST(ArkodeMri, BlowUpIsCaughtAtTheOutputWithTheModelsReason) {
  const Linear2System unstable{Linear2Params{40.0, 1.0, 1.0, -1.0}};
  auto integrator = MakeIntegrator<2>(Mri("MIS_KW3", 0.01, 4), unstable, Partition{"s", 2, Bit(0)});
  IntegrateOnGrid<2>(*integrator, Vector<2>(1.0, 1.0), MakeOutputGrid(0.0, 5.0, 0.1, 0.01),
                     [](double, const Vector<2>&) {});
  const RunStatus& s = integrator->status();
  EXPECT_FALSE(s.ok);
  EXPECT_NE(s.reason.find("blow-up"), std::string::npos) << s.reason;
  EXPECT_LT(s.t_fail, 1.0);
}

}  // namespace
}  // namespace quadmr
