// Additive splits f = fS + fF over the whole state (SPEC 1.4, issue 28;
// core/additive_split.h): SUNDIALS' ark_brusselator_mri and ark_twowaycouple_mri
// reproduced from their shipped .out files under arkode-mri on `split:example`, the
// splits' check, their selection and refusal, their counting, and implicit MRI on a
// split (Newton on dfS/dy = df/dy - dfF/dy and on dfF/dy).

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <optional>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "core/additive_split.h"
#include "core/errors.h"
#include "methods/multirate_euler.h"
#include "simulation/additive_splits.h"
#include "simulation/config.h"
#include "simulation/problem.h"
#include "simulation/registry.h"
#include "analysis/split_coupling.h"
#include "test_util.h"

namespace quadmr {
namespace {

const char* kExampleDir = "/usr/share/doc/libsundials-dev/examples/arkode/C_serial";

// An example's .out: hs, hf, the printed rows (t u v w) and the final counters.
struct ShippedOutput {
  double hs = 0, hf = 0;
  std::vector<std::vector<double>> rows;
  long nsts = -1, nstf = -1, fs = -1, ff = -1;
};

std::optional<ShippedOutput> ReadShipped(const std::string& file) {
  std::ifstream in(std::string(kExampleDir) + "/" + file);
  if (!in) return std::nullopt;
  std::stringstream buffer;
  buffer << in.rdbuf();
  const std::string text = buffer.str();
  ShippedOutput out;
  std::smatch m;
  const std::string real = "([-+0-9.eE]+)";
  auto number = [&](const std::string& pattern) {
    return std::regex_search(text, m, std::regex(pattern)) ? std::stod(m[1]) : -1.0;
  };
  out.hs = number("hs = " + real);
  out.hf = number("hf = " + real);
  out.nsts = std::lround(number("nsts = " + real));
  out.nstf = std::lround(number("nstf = " + real));
  out.fs = std::lround(number("Fs = " + real));
  out.ff = std::lround(number("Ff = " + real));
  const std::regex row("^\\s+([-0-9.]+)\\s+([-0-9.]+)\\s+([-0-9.]+)\\s+([-0-9.]+)\\s*$");
  std::istringstream lines(text);
  for (std::string line; std::getline(lines, line);)
    if (std::regex_match(line, m, row))
      out.rows.push_back({std::stod(m[1]), std::stod(m[2]), std::stod(m[3]), std::stod(m[4])});
  return out;
}

std::unique_ptr<Problem> Build(const Registry& registry, const std::vector<std::string>& sets) {
  return BuildProblem(registry, ParseConfig(registry, LoadConfigTable(std::nullopt, sets)));
}

// arkode-mri as the examples set MRIStep up: MIS_KW3 (MRIStep's default explicit
// coupling of order 3, which the examples keep), inner ERK ARKODE_KNOTH_WOLKE_3_3 at
// hf = hs / m.
IntegratorOptions AsTheExample(const ShippedOutput& shipped) {
  IntegratorOptions o;
  o.name = "arkode-mri";
  o.coupling = "MIS_KW3";
  o.inner_table = "ARKODE_KNOTH_WOLKE_3_3";
  o.H = shipped.hs;
  o.m = static_cast<int>(std::lround(shipped.hs / shipped.hf));
  return o;
}

struct ExampleCase {
  const char* model;
  const char* file;
};
void PrintTo(const ExampleCase& c, std::ostream* os) { *os << c.model; }

class SundialsSplitExample : public ::testing::TestWithParam<ExampleCase> {
 protected:
  Registry registry = Registry::BuiltIn();
};

// Every printed row (t = 0, 0.1, ..., 2) to the printed digits: the example's outputs
// fall on its step grid (0.1 = 4 steps of 0.025, 100 of 0.001), where its ARK_NORMAL
// interpolation returns the step's own value up to round-off.
TEST_P(SundialsSplitExample, TrajectoryEqualsTheShippedOutput) {
  const auto shipped = ReadShipped(GetParam().file);
  if (!shipped) GTEST_SKIP() << GetParam().file << " not installed";
  ASSERT_EQ(shipped->rows.size(), 21u);
  const auto problem = Build(registry, {std::string("model=") + GetParam().model,
                                        "partition=split:example"});
  const Partition split = registry.partition(GetParam().model, "split:example");
  const RunResult r = problem->Simulate(AsTheExample(*shipped), split, 0.1);
  ASSERT_TRUE(r.status.ok) << r.status.reason;
  ASSERT_EQ(r.y.rows(), 21);
  for (size_t k = 0; k < shipped->rows.size(); ++k) {
    const auto& row = shipped->rows[k];
    EXPECT_NEAR(r.t[k], row[0], 1e-12);
    for (int i = 0; i < 3; ++i)  // %10.6f: half a unit of the sixth decimal
      EXPECT_NEAR(r.y(static_cast<Eigen::Index>(k), i), row[static_cast<size_t>(i) + 1], 5.01e-7)
          << "t = " << row[0] << ", " << problem->state_names()[static_cast<size_t>(i)];
  }
}

// The counters: the example evolves with ARK_NORMAL and no stop time, so for t = 2 it
// takes one step past the end (t_n accumulates just below 2) and interpolates back.
// Here the stop time ends the run at t = 2 on the step grid; at fixed steps every
// step costs the same, so the run's counters plus one step's (the run to 2 less the
// run to 1.9, divided by its steps) equal the shipped ones exactly: slow and inner
// steps, fS calls (MRIStep's nfse) and fF calls (the inner ARKStep's nfe), counted by
// CountingRhs as slow and fast calls.
TEST_P(SundialsSplitExample, CountersEqualTheShippedOutput) {
  const auto shipped = ReadShipped(GetParam().file);
  if (!shipped) GTEST_SKIP() << GetParam().file << " not installed";
  const auto problem = Build(registry, {std::string("model=") + GetParam().model});
  const Partition split = registry.partition(GetParam().model, "split:example");
  auto run = problem->Prepare(AsTheExample(*shipped), split);
  const long steps = std::lround(2.0 / shipped->hs);
  ASSERT_EQ(shipped->nsts, steps + 1);
  const RunResult end = run->Run(problem->Grid(0.1, run->macro_step()), false);
  ASSERT_TRUE(end.status.ok) << end.status.reason;
  const RunResult before = run->Run(OutputGrid{0.0, 1.9, 0.1, 19}, false);
  ASSERT_TRUE(before.status.ok) << before.status.reason;
  EXPECT_EQ(end.stats.steps_slow, steps);
  const std::int64_t last = end.stats.steps_slow - before.stats.steps_slow;  // 0.1 / hs
  ASSERT_EQ(last, std::lround(0.1 / shipped->hs));
  auto plus_one_step = [&](std::int64_t at_end, std::int64_t at_before, const char* what) {
    const std::int64_t per_step = (at_end - at_before) / last;
    EXPECT_EQ(per_step * last, at_end - at_before) << what << ": not the same every step";
    return at_end + per_step;
  };
  EXPECT_EQ(plus_one_step(end.stats.steps_slow, before.stats.steps_slow, "nsts"), shipped->nsts);
  EXPECT_EQ(plus_one_step(end.stats.steps_fast, before.stats.steps_fast, "nstf"), shipped->nstf);
  EXPECT_EQ(plus_one_step(end.stats.rhs_calls_slow, before.stats.rhs_calls_slow, "Fs"),
            shipped->fs);
  EXPECT_EQ(plus_one_step(end.stats.rhs_calls_fast, before.stats.rhs_calls_fast, "Ff"),
            shipped->ff);
  EXPECT_EQ(end.stats.rhs_calls_full, 0);
  // Each call of fS or fF covers the whole state.
  EXPECT_EQ(end.stats.rhs_components_slow, 3 * end.stats.rhs_calls_slow);
  EXPECT_EQ(end.stats.rhs_components_fast, 3 * end.stats.rhs_calls_fast);
}

INSTANTIATE_TEST_SUITE_P(Examples, SundialsSplitExample,
                         ::testing::Values(ExampleCase{"brusselator", "ark_brusselator_mri.out"},
                                           ExampleCase{"twowaycouple",
                                                       "ark_twowaycouple_mri.out"}),
                         [](const auto& info) { return testing::CaseName(info.param.model); });

// Why the split matters: the shipped brusselator state carries MIS_KW3's own error
// (about 1e-4 against a converged solution), which only the same split reproduces;
// the component partition {w} fast (all of w' fast) lands elsewhere.
TEST(SundialsSplitExample, TheComponentPartitionDoesNotReproduceTheBrusselator) {
  const auto shipped = ReadShipped("ark_brusselator_mri.out");
  if (!shipped) GTEST_SKIP() << "ark_brusselator_mri.out not installed";
  const Registry registry = Registry::BuiltIn();
  const auto problem = Build(registry, {"model=brusselator"});
  const RunResult r =
      problem->Simulate(AsTheExample(*shipped), registry.partition("brusselator", "w"), 2.0);
  ASSERT_TRUE(r.status.ok) << r.status.reason;
  const auto& last = shipped->rows.back();
  double far = 0;
  for (int i = 0; i < 3; ++i)
    far = std::max(far, std::abs(r.y(r.y.rows() - 1, i) - last[static_cast<size_t>(i) + 1]));
  EXPECT_GT(far, 1e-5);
}

// The two-way coupling is linear: the shipped trajectory against exp(A t) y0 is
// MIS_KW3's error, small at these steps.
TEST(SundialsSplitExample, TwoWayCoupleExactSolutionIsNearTheShippedOutput) {
  const auto shipped = ReadShipped("ark_twowaycouple_mri.out");
  if (!shipped) GTEST_SKIP() << "ark_twowaycouple_mri.out not installed";
  const auto problem = Build(Registry::BuiltIn(), {"model=twowaycouple"});
  for (const auto& row : shipped->rows) {
    const Eigen::VectorXd exact = *problem->Exact(row[0]);
    for (int i = 0; i < 3; ++i)
      EXPECT_NEAR(exact[i], row[static_cast<size_t>(i) + 1], 1e-5 * std::max(1.0, std::abs(exact[i])))
          << "t = " << row[0];
  }
}

// --- the check, selection and refusal -----------------------------------------------

TEST(AdditiveSplits, EveryRegisteredModelPassesTheCheck) {
  const Registry registry = Registry::BuiltIn();
  int with_splits = 0;
  for (const auto& model : registry.model_names()) {
    for (const auto& failure : CheckAdditiveSplits(registry, model)) ADD_FAILURE() << failure;
    with_splits += registry.model(model).splits.empty() ? 0 : 1;
  }
  EXPECT_GE(with_splits, 2);
}

// A wrong split (fF forgets a term) is found by the check; a split the entry lists
// under another name is refused at registration.
class WrongSplit final : public OdeSystem<3> {
 public:
  explicit WrongSplit(bool wrong) : wrong_(wrong) {}
  void Evaluate(double, const State& y, const ComponentSet& which, State& dydt) const override {
    if (which.has(0)) dydt[0] = -y[0] + y[1];
    if (which.has(1)) dydt[1] = -10 * y[1];
    if (which.has(2)) dydt[2] = y[0] * y[1] - y[2];
  }
  void EvaluateJacobian(double, const State& y, Jacobian& jac) const override {
    jac << -1, 1, 0, 0, -10, 0, y[1], y[0], -1;
  }
  std::vector<const AdditiveSplit<3>*> additive_splits() const override { return {&split_}; }

 private:
  bool wrong_;
  FunctionSplit<3> split_{
      "mine", "",
      [](double, const State& y, State& fs) { fs << -y[0], 0, y[0] * y[1]; },
      [this](double, const State& y, State& ff) { ff << y[1], -10 * y[1], wrong_ ? 0.0 : -y[2]; },
      [this](double, const State&, Matrix<3>& j) { j << 0, 1, 0, 0, -10, 0, 0, 0, wrong_ ? 0 : -1; }};
};

ModelInfo WrongSplitModel(bool wrong, const std::string& listed) {
  ModelInfo m;
  m.name = "wrong-split";
  m.state_names = {"a", "b", "c"};
  m.partitions = {{"none", {}}};
  m.default_partition = "none";
  m.splits = {{listed, ""}};
  m.scenarios = {{"one", "", 0.0, 1.0, 0.1, {{"a", 1.0}, {"b", 2.0}}, {}}};
  m.default_scenario = "one";
  m.build = [wrong](const ProblemSpec& s) -> std::unique_ptr<Problem> {
    return std::make_unique<TypedProblem<3>>("wrong-split", std::vector<std::string>{"a", "b", "c"},
                                             std::make_shared<WrongSplit>(wrong), Vector<3>(s.y0),
                                             s.t0, s.t_final, s.output_dt);
  };
  return m;
}

TEST(AdditiveSplits, TheCheckFindsAWrongSplitAndRegistrationAnUnlistedOne) {
  {
    Registry registry = Registry::BuiltIn();
    registry.AddModel(WrongSplitModel(false, "mine"));
    EXPECT_TRUE(CheckAdditiveSplits(registry, "wrong-split").empty());
  }
  {
    Registry registry = Registry::BuiltIn();
    registry.AddModel(WrongSplitModel(true, "mine"));
    const auto failures = CheckAdditiveSplits(registry, "wrong-split");
    ASSERT_FALSE(failures.empty());
    EXPECT_NE(failures[0].find("fS + fF != f in component 2"), std::string::npos) << failures[0];
  }
  {
    // A split the entry lists by another name is refused at registration (issue 36).
    Registry registry = Registry::BuiltIn();
    try {
      registry.AddModel(WrongSplitModel(false, "other"));
      ADD_FAILURE() << "accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("models.wrong-split.splits: 'other' is not an additive split"),
                std::string::npos)
          << e.what();
    }
  }
}

// The mr-euler family needs each state wholly fast or slow: one line saying so.
TEST(AdditiveSplits, ComponentBasedSchemesRefuseASplitInOneLine) {
  const Registry registry = Registry::BuiltIn();
  const auto problem = Build(registry, {"model=brusselator"});
  const Partition split = registry.partition("brusselator", "split:example");
  int refused = 0;
  for (const auto& info : IntegratorCatalog()) {
    if (!info.traits.multirate || info.traits.additive_split) continue;
    IntegratorOptions o;
    o.name = info.name;
    try {
      problem->Prepare(o, split);
      ADD_FAILURE() << info.name << " accepted an additive split";
    } catch (const InputError& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find("needs each state wholly fast or slow"), std::string::npos) << msg;
      EXPECT_NE(msg.find("'split:example'"), std::string::npos) << msg;
      EXPECT_NE(msg.find("arkode-mri"), std::string::npos) << msg;
      EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
      ++refused;
    }
  }
  EXPECT_GE(refused, 3);  // mr-euler-backward, -forward, -interp
}

// The refusal sits in MultirateEuler's constructor, so a direct construction (a user's
// program, not through MakeIntegrator) cannot take a split either.
TEST(AdditiveSplits, ConstructingMultirateEulerDirectlyOnASplitIsRefused) {
  const Registry registry = Registry::BuiltIn();
  const auto problem = Build(registry, {"model=brusselator"});
  const Partition split = registry.partition("brusselator", "split:example");
  const auto system = problem->DynamicSystem();
  for (const SlowCoupling c : {SlowCoupling::kBackward, SlowCoupling::kForward, SlowCoupling::kInterp}) {
    try {
      MultirateEuler<kDynamic> mr(*system, split, c, 0.01, 2);
      ADD_FAILURE() << mr.name() << " constructed on an additive split";
    } catch (const InputError& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find("'split:example'"), std::string::npos) << msg;
      EXPECT_NE(msg.find(MultirateEuler<kDynamic>::Name(c) + " is component-based"), std::string::npos) << msg;
    }
  }
}

TEST(AdditiveSplits, TheCliRefusesASplitForMrEulerWithExitTwo) {
  const testing::CommandResult r = testing::RunCli(
      "simulate --set model=brusselator --set partition=split:example --set "
      "integrator.name=mr-euler-forward --set integrator.H=0.01 --out /dev/null");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("needs each state wholly fast or slow"), std::string::npos) << r.output;
  EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
}

TEST(AdditiveSplits, AnUnknownSplitNamesTheValidPartitions) {
  const Registry registry = Registry::BuiltIn();
  try {
    ParseConfig(registry, LoadConfigTable(std::nullopt, {"model=brusselator", "partition=split:nope"}));
    ADD_FAILURE() << "accepted split:nope";
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("split:example"), std::string::npos) << msg;
    EXPECT_NE(msg.find("partition"), std::string::npos) << msg;
  }
  EXPECT_THROW(registry.partition("kpr", "split:example"), InputError);
}

// A single-rate method evaluates f = fS + fF as the model's full RHS: the split is moot.
TEST(AdditiveSplits, ASingleRateMethodRunsTheFullRhsOnASplit) {
  const Registry registry = Registry::BuiltIn();
  const auto problem = Build(registry, {"model=brusselator"});
  IntegratorOptions rk4;
  rk4.name = "rk4";
  rk4.h = 1e-3;
  const RunResult a = problem->Simulate(rk4, registry.partition("brusselator", "split:example"), 0.5);
  const RunResult b = problem->Simulate(rk4, registry.partition("brusselator", "none"), 0.5);
  ASSERT_TRUE(a.status.ok && b.status.ok);
  EXPECT_EQ(a.y, b.y);
  EXPECT_EQ(a.stats.rhs_calls_full, b.stats.rhs_calls_full);
}

// The brusselator over [0, 0.5] by CVODE at 1e-12 on the full RHS: the reference of
// the convergence tests on its split.
static RunResult BrusselatorReference(const Registry& registry, const Problem& problem) {
  IntegratorOptions cvode;
  cvode.name = "cvode";
  cvode.rtol = cvode.atol = 1e-12;
  return problem.Simulate(cvode, registry.partition("brusselator", "none"), 0.5);
}

// mri-adaptive takes a split as arkode-mri does: control off, the same coupling, H, m
// and inner table, it is MRIStep 6.4.1 on the brusselator's split:example to rounding;
// adaptive, it meets its tolerance against CVODE at 1e-12.
TEST(AdditiveSplits, MriAdaptiveOnASplitEqualsArkodeMriAndMeetsItsTolerance) {
  const Registry registry = Registry::BuiltIn();
  const auto problem = Build(registry, {"model=brusselator"});
  const Partition split = registry.partition("brusselator", "split:example");
  IntegratorOptions ours, theirs;
  ours.name = "mri-adaptive";
  ours.coupling = "ERK33a";
  theirs.name = "arkode-mri";
  theirs.coupling = "MRI_GARK_ERK33a";
  for (IntegratorOptions* o : {&ours, &theirs}) {
    o->H = 0.025;
    o->m = 25;
    o->inner_table = "rk3";
  }
  const RunResult a = problem->Simulate(ours, split, 0.5);
  const RunResult b = problem->Simulate(theirs, split, 0.5);
  ASSERT_TRUE(a.status.ok && b.status.ok) << a.status.reason << " / " << b.status.reason;
  EXPECT_LT((a.y - b.y).cwiseAbs().maxCoeff() / b.y.cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_EQ(a.stats.steps_slow, b.stats.steps_slow);

  IntegratorOptions adaptive;
  adaptive.name = "mri-adaptive";
  adaptive.rtol = adaptive.atol = 1e-6;
  const RunResult exact = BrusselatorReference(registry, *problem);
  const RunResult r = problem->Simulate(adaptive, split, 0.5);
  ASSERT_TRUE(r.status.ok) << r.status.reason;
  const double error = (r.y - exact.y).cwiseAbs().maxCoeff();
  EXPECT_LT(error, 1e-3);  // the global error of a 1e-6 local tolerance over [0, 2]
  EXPECT_GT(r.stats.rhs_calls_fast, r.stats.rhs_calls_slow);  // fF on the inner steps
}

// arkode-imex takes a split as its authors write it: fE = fS explicit, fI = fF implicit
// with Newton on dfF/dy.  At fixed steps ARK324L2SA converges at order 3 against CVODE
// at 1e-12; a linear solver other than dense is refused in one line.
TEST(AdditiveSplits, ArkodeImexOnASplitConvergesAtItsOrder) {
  const Registry registry = Registry::BuiltIn();
  const auto problem = Build(registry, {"model=brusselator"});
  const Partition split = registry.partition("brusselator", "split:example");
  const RunResult exact = BrusselatorReference(registry, *problem);
  std::vector<double> errors;
  for (double h : {0.01, 0.005}) {
    IntegratorOptions o;
    o.name = "arkode-imex";
    o.h = h;
    const RunResult r = problem->Simulate(o, split, 0.5);
    ASSERT_TRUE(r.status.ok) << r.status.reason;
    EXPECT_GT(r.stats.rhs_calls_fast, 0);
    EXPECT_GT(r.stats.rhs_calls_slow, 0);
    errors.push_back((r.y - exact.y).cwiseAbs().maxCoeff());
  }
  EXPECT_GT(std::log2(errors[0] / errors[1]), 2.5) << errors[0] << " " << errors[1];
  IntegratorOptions klu;
  klu.name = "arkode-imex";
  klu.linear_solver = "klu";
  try {
    problem->Prepare(klu, split);
    ADD_FAILURE() << "klu accepted on a split";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("integrator.linear_solver"), std::string::npos) << e.what();
  }
}

// Implicit MRI on a split: an implicit slow coupling (Newton on dfS/dy = df/dy -
// dfF/dy) and a DIRK inner table (Newton on dfF/dy) converge at their order against
// CVODE at 1e-12; an IMEX coupling is refused (a two-way split: its fS has no fSE + fSI).
TEST(AdditiveSplits, ImplicitMriOnASplitConvergesAtItsOrder) {
  const Registry registry = Registry::BuiltIn();
  const auto problem = Build(registry, {"model=brusselator"});
  const Partition split = registry.partition("brusselator", "split:example");
  const RunResult exact = BrusselatorReference(registry, *problem);
  ASSERT_TRUE(exact.status.ok) << exact.status.reason;
  struct Case {
    const char* coupling;
    const char* inner;
    int order;
  };
  for (const Case c : {Case{"MRI_GARK_ESDIRK34a", "ARKODE_KNOTH_WOLKE_3_3", 3},
                       Case{"MIS_KW3", "esdirk3", 3}}) {
    SCOPED_TRACE(std::string(c.coupling) + " / " + c.inner);
    double error[2];
    for (int k = 0; k < 2; ++k) {
      IntegratorOptions o;
      o.name = "arkode-mri";
      o.coupling = c.coupling;
      o.inner_table = c.inner;
      o.H = 0.01 / (1 << k);
      o.m = 10;
      o.rtol = 1e-12;
      o.atol = 1e-12;
      const RunResult r = problem->Simulate(o, split, 0.5);
      ASSERT_TRUE(r.status.ok) << r.status.reason;
      EXPECT_GT(r.stats.jacobian_evals, 0);
      error[k] = (r.y - exact.y).cwiseAbs().maxCoeff();
    }
    EXPECT_GT(std::log2(error[0] / error[1]), c.order - 0.5) << error[0] << ", " << error[1];
  }
  IntegratorOptions imex;
  imex.name = "arkode-mri";
  imex.coupling = "IMEX_MRI_GARK3b";
  imex.H = 0.05;
  try {
    problem->Prepare(imex, split);
    ADD_FAILURE() << "IMEX coupling accepted on a split";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("is a two-way additive split"), std::string::npos) << e.what();
  }
}

// The eigen study's split coupling (analysis/split_coupling.h) on the linear
// two-way coupling, where it is known in closed form: J_F = [0 c 0; -c 0 0; 1 0 0]
// (eigenvalues +-c i, 0: rate c = 100; ||J_F||_2 = sqrt(c^2 + 1)), J_S = [0 0 1;
// 0 0 0; 0 0 -1] (rate 1, ||J_S||_2 = sqrt 2), scale ratio c; the commutator
// J_S J_F - J_F J_S = [1 0 0; 0 0 c; -1 0 -1] has ||.||_2^2 = the largest eigenvalue
// of [2 1; 1 c^2 + 1].  On the brusselator, rate_fast = ||J_F|| = 1/eps = 100.
TEST(AdditiveSplits, TheEigenStudysCouplingIsTheClosedFormOne) {
  const Registry registry = Registry::BuiltIn();
  const auto twoway = Build(registry, {"model=twowaycouple"});
  const Eigen::VectorXd y = twoway->initial_state();
  const SplitCoupling c = MeasureSplit(*twoway, "example", 0.0, y, twoway->Jacobian(0.0, y));
  EXPECT_TRUE(c.analytic_fast_jacobian);
  EXPECT_NEAR(c.rate_fast, 100.0, 1e-9);
  EXPECT_NEAR(c.rate_slow, 1.0, 1e-12);
  EXPECT_NEAR(c.scale_ratio, 100.0, 1e-9);
  const double cc = 100.0 * 100.0;
  EXPECT_NEAR(c.norm_fast, std::sqrt(cc + 1.0), 1e-9);
  EXPECT_NEAR(c.norm_slow, std::sqrt(2.0), 1e-12);
  const double commutator_norm =
      std::sqrt((cc + 3.0 + std::sqrt((cc - 1.0) * (cc - 1.0) + 4.0)) / 2.0);
  EXPECT_NEAR(c.commutator, commutator_norm / (std::sqrt(cc + 1.0) * std::sqrt(2.0)), 1e-9);
  const auto bruss = Build(registry, {"model=brusselator"});
  const Eigen::VectorXd yb = bruss->initial_state();
  const SplitCoupling b = MeasureSplit(*bruss, "example", 0.0, yb, bruss->Jacobian(0.0, yb));
  EXPECT_NEAR(b.rate_fast, 100.0, 1e-9);
  EXPECT_NEAR(b.norm_fast, 100.0, 1e-9);
  EXPECT_THROW(MeasureSplit(*bruss, "nope", 0.0, yb, bruss->Jacobian(0.0, yb)),
               std::invalid_argument);
}

}  // namespace
}  // namespace quadmr
