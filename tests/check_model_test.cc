// quadmr::CheckModel (issue 23): passes a correct user's model, and fails, naming the
// check and where, on a model broken in one way each.  The built-in models pass it in
// tests/contract_test.cc; `quadmr check-model NAME` prints the same table.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>

#include "core/errors.h"
#include "evaluation/check_model.h"
#include "onewaycouple.h"
#include "test_util.h"

namespace quadmr {
namespace {

using testing::OneWayCouple;
using testing::OneWayCoupleModel;
using Result = ModelCheck::Result;
using quadmr::testing::RunCli;

// OneWayCouple with one fault, chosen by `fault`.
enum class Fault { kJacobian, kPattern, kSplit, kNonFinite };
class Broken final : public OdeSystem<3> {
 public:
  explicit Broken(Fault f) : fault_(f) {}
  void Evaluate(double t, const State& y, const ComponentSet& which, State& dydt) const override {
    base_.Evaluate(t, y, which, dydt);
    // A slow group's w' that forgets the fast states when they are not evaluated with it.
    if (fault_ == Fault::kSplit && which.has(2) && !which.has(0)) dydt[2] = -y[2];
    if (fault_ == Fault::kNonFinite && which.has(2)) dydt[2] += std::log(y[2] - 2.0);
  }
  void EvaluateJacobian(double t, const State& y, Jacobian& jac) const override {
    base_.EvaluateJacobian(t, y, jac);
    if (fault_ == Fault::kJacobian) jac(2, 0) *= 1.01;  // dw'/du off by 1 %
    if (fault_ == Fault::kNonFinite) jac(2, 2) += 1.0 / (y[2] - 2.0);
  }
  Eigen::Matrix<bool, 3, 3> JacobianPattern() const override {
    Eigen::Matrix<bool, 3, 3> p = Eigen::Matrix<bool, 3, 3>::Constant(true);
    if (fault_ == Fault::kPattern) p(2, 1) = false;  // dw'/dv = 1 is structural
    return p;
  }

 private:
  OneWayCouple base_;
  Fault fault_;
};

Registry WithBroken(Fault fault) {
  Registry registry = Registry::BuiltIn();
  ModelInfo m = OneWayCoupleModel();
  m.name = "broken";
  m.build = [fault](const ProblemSpec& s) -> std::unique_ptr<Problem> {
    return std::make_unique<TypedProblem<3>>(s, std::make_shared<Broken>(fault));
  };
  registry.AddModel(m);
  return registry;
}

// Every check but `failing` passes (or is skipped); `failing` fails with a detail
// containing `where`.
void ExpectOnlyFailure(Fault fault, const std::string& failing, const std::string& where) {
  const ModelCheckReport report = CheckModel(WithBroken(fault), "broken");
  EXPECT_FALSE(report.passed());
  for (const auto& c : report.checks) {
    SCOPED_TRACE(c.name);
    if (c.name == failing) {
      EXPECT_EQ(c.result, Result::kFail) << FormatModelChecks(report);
      EXPECT_NE(c.detail.find(where), std::string::npos) << c.detail;
    } else {
      EXPECT_NE(c.result, Result::kFail) << FormatModelChecks(report);
    }
  }
}

TEST(CheckModel, AUsersCorrectModelPassesEveryCheck) {
  Registry registry = Registry::BuiltIn();
  registry.AddModel(OneWayCoupleModel());
  const ModelCheckReport report = CheckModel(registry, "onewaycouple");
  EXPECT_TRUE(report.passed()) << FormatModelChecks(report);
  for (const char* name : {"rhs", "jacobian", "pattern", "partitions"})
    EXPECT_EQ(report.check(name).result, Result::kPass) << name;
  EXPECT_EQ(report.check("partitions").detail, "none, rotation");
  EXPECT_EQ(report.check("imex").result, Result::kSkip);
  EXPECT_EQ(report.check("splits").result, Result::kSkip);
}

TEST(CheckModel, FailsAWrongJacobianNamingTheEntry) {
  ExpectOnlyFailure(Fault::kJacobian, "jacobian", "worst dw/du");
}

TEST(CheckModel, FailsAPatternThatMissesAnEntry) {
  ExpectOnlyFailure(Fault::kPattern, "pattern", "dw/dv = 1 outside JacobianPattern()");
}

TEST(CheckModel, FailsASlowGroupThatDropsTheFastStates) {
  ExpectOnlyFailure(Fault::kSplit, "partitions", "partition rotation: w after one step");
}

TEST(CheckModel, FailsANonFiniteRhsNamingScenarioAndState) {
  const ModelCheckReport report = CheckModel(WithBroken(Fault::kNonFinite), "broken");
  EXPECT_EQ(report.check("rhs").result, Result::kFail);
  EXPECT_NE(report.check("rhs").detail.find("scenario example: dw/dt = -inf"), std::string::npos)
      << report.check("rhs").detail;
}

TEST(CheckModel, ChecksTheImexPartOfKpr) {
  const ModelCheckReport report = CheckModel(Registry::BuiltIn(), "kpr");
  EXPECT_EQ(report.check("imex").result, Result::kPass) << FormatModelChecks(report);
}

TEST(CheckModel, UnknownModelIsAnInputErrorListingTheModels) {
  try {
    CheckModel(Registry::BuiltIn(), "nope");
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("model: unknown value 'nope' (valid: "), std::string::npos)
        << e.what();
  }
}

TEST(CheckModelCli, PrintsATableOfEveryCheckAndExitsZero) {
  const auto r = RunCli("check-model linear2");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  for (const char* row : {"  rhs ", "  jacobian ", "  pattern ", "  partitions ", "  imex ", "  splits "})
    EXPECT_NE(r.output.find(row), std::string::npos) << row << "\n" << r.output;
  EXPECT_NE(r.output.find("linear2: 4 passed, 0 failed, 2 skipped"), std::string::npos) << r.output;
}

TEST(CheckModelCli, UnknownModelExitsTwoWithOneLine) {
  const auto r = RunCli("check-model nope");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("model: unknown value 'nope'"), std::string::npos) << r.output;
  EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
}

}  // namespace
}  // namespace quadmr
