// Registry::AddModel validates a model completely before accepting it (issue 23): each
// registration mistake is one InputError line naming the field and the valid choices,
// the registry is left unchanged, and nothing is undefined (run this target under the
// ASan build too: the unknown initial state used to write y0[size()]).

#include <gtest/gtest.h>

#include <algorithm>
#include <functional>
#include <string>

#include "core/errors.h"
#include "onewaycouple.h"
#include "simulation/config.h"
#include "simulation/indexed_names.h"
#include "simulation/problem.h"
#include "simulation/registry.h"

namespace quadmr {
namespace {

using testing::OneWayCouple;
using testing::OneWayCoupleModel;

// AddModel of `info` fails with one line containing every piece of `expected`, and
// leaves the registry's models as they were.
void ExpectRefused(ModelInfo info, const std::vector<std::string>& expected) {
  Registry registry = Registry::BuiltIn();
  const std::vector<std::string> before = registry.model_names();
  try {
    registry.AddModel(std::move(info));
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
    for (const auto& piece : expected) EXPECT_NE(msg.find(piece), std::string::npos) << msg;
  }
  EXPECT_EQ(registry.model_names(), before);
}

TEST(AddModel, AcceptsAUsersThreeStateModelAndBuildsIt) {
  Registry registry = Registry::BuiltIn();
  registry.AddModel(OneWayCoupleModel());
  const auto problem = BuildProblem(registry, ParseConfig(registry, toml::table{{"model", "onewaycouple"}}));
  EXPECT_EQ(problem->state_names(), (std::vector<std::string>{"u", "v", "w"}));
  EXPECT_EQ(problem->initial_state(), Eigen::Vector3d(1.0, 0.0, 2.0));
  ASSERT_TRUE(problem->has_exact_solution());
  EXPECT_LT((*problem->Exact(0.0) - problem->initial_state()).norm(), 1e-15);
  // The model without an ExactFn has no exact solution: that is the capability.
  ModelInfo plain = OneWayCoupleModel();
  plain.name = "onewaycouple-plain";
  plain.build = [](const ProblemSpec& s) -> std::unique_ptr<Problem> {
    return std::make_unique<TypedProblem<3>>(s, std::make_shared<OneWayCouple>());
  };
  registry.AddModel(plain);
  EXPECT_FALSE(BuildProblem(registry, ParseConfig(registry, toml::table{{"model", "onewaycouple-plain"}}))
                   ->has_exact_solution());
}

TEST(AddModel, RefusesADuplicateName) {
  ModelInfo m = OneWayCoupleModel();
  m.name = "quadrotor";
  std::string registered;
  for (const auto& name : Registry::BuiltIn().model_names())
    registered += (registered.empty() ? "" : ", ") + name;
  ExpectRefused(m, {"models.name", "'quadrotor' is already registered", "(registered: " + registered + ")"});
}

TEST(AddModel, RefusesAnEmptyName) {
  ModelInfo m = OneWayCoupleModel();
  m.name = "";
  ExpectRefused(m, {"models.name: empty"});
}

TEST(AddModel, RefusesAStateNamedTwice) {
  ModelInfo m = OneWayCoupleModel();
  m.state_names = {"u", "v", "u"};
  ExpectRefused(m, {"models.onewaycouple.state_names", "'u' listed twice"});
}

TEST(AddModel, RefusesAnUnknownStateInAPartition) {
  ModelInfo m = OneWayCoupleModel();
  m.partitions.push_back({"bad", {"u", "q"}});
  ExpectRefused(m, {"models.onewaycouple.partitions.bad", "'q'", "valid: u, v, w"});
}

TEST(AddModel, RefusesAnUnknownStateInAScenarioWithoutTouchingMemory) {
  ModelInfo m = OneWayCoupleModel();
  m.scenarios[0].initial.push_back({"q", 1.0});
  ExpectRefused(m, {"models.onewaycouple.scenarios.example.initial", "'q'", "valid: u, v, w"});
}

TEST(AddModel, RefusesAnUnknownDefaultPartitionOrScenario) {
  ModelInfo m = OneWayCoupleModel();
  m.default_partition = "paper";
  ExpectRefused(m, {"models.onewaycouple.default_partition", "'paper'", "valid: none, rotation"});
  m = OneWayCoupleModel();
  m.default_scenario = "";
  ExpectRefused(m, {"models.onewaycouple.default_scenario", "valid: example"});
}

TEST(AddModel, RefusesAMissingFactory) {
  ModelInfo m = OneWayCoupleModel();
  m.build = nullptr;
  ExpectRefused(m, {"models.onewaycouple.build: missing"});
}

TEST(AddModel, RefusesStateNamesThatDisagreeWithTheDimension) {
  ModelInfo m = OneWayCoupleModel();
  m.state_names = {"u", "v"};
  m.partitions = {{"none", {}}};
  m.default_partition = "none";
  m.scenarios[0].initial = {{"u", 1.0}};
  ExpectRefused(m, {"models.onewaycouple.state_names", "2 state names (u, v)", "TypedProblem<3>"});
}

TEST(AddModel, RefusesAFactoryWhoseProblemNamesOtherStates) {
  ModelInfo m = OneWayCoupleModel();
  m.build = [](const ProblemSpec& s) -> std::unique_ptr<Problem> {
    return std::make_unique<TypedProblem<3>>("onewaycouple", std::vector<std::string>{"a", "b", "c"},
                                             std::make_shared<OneWayCouple>(), Vector<3>(s.y0), s.t0,
                                             s.t_final, s.output_dt);
  };
  ExpectRefused(m, {"models.onewaycouple.state_names: (u, v, w)", "(a, b, c)"});
}

TEST(AddModel, RefusesAPositiveKeyThatIsNoParameter) {
  ModelInfo m = OneWayCoupleModel();
  m.params = {{"k", 1.0}};
  m.positive = {"kk"};
  ExpectRefused(m, {"models.onewaycouple.positive", "'kk'", "valid: k"});
}

TEST(AddModel, RefusesBadScenarioTimes) {
  ModelInfo m = OneWayCoupleModel();
  m.scenarios[0].t_final = 0.0;
  ExpectRefused(m, {"models.onewaycouple.scenarios.example.t_final: must be > t0"});
  m = OneWayCoupleModel();
  m.scenarios[0].output_dt = 0.0;
  ExpectRefused(m, {"models.onewaycouple.scenarios.example.output_dt: must be > 0"});
}

TEST(AddModel, RefusesAReferenceWithoutTheCapabilityAndTheCapabilityWithoutOne) {
  ModelInfo m = OneWayCoupleModel();
  m.scenarios[0].reference = Reference{};
  ExpectRefused(m, {"models.onewaycouple.scenarios.example.reference", "capability reference"});
  m = OneWayCoupleModel();
  m.capabilities.reference = true;
  ExpectRefused(m, {"models.onewaycouple.scenarios.example.reference: missing"});
}

TEST(AddModel, RefusesAFactoryThatThrowsAtTheDefaults) {
  ModelInfo m = OneWayCoupleModel();
  m.build = [](const ProblemSpec&) -> std::unique_ptr<Problem> {
    throw std::runtime_error("no such file: table.csv");
  };
  ExpectRefused(m, {"models.onewaycouple: at the defaults: no such file: table.csv"});
}

// Issue 36: what the entry declares is checked against the system its trial build
// makes: the additive splits by name both ways, and the capabilities a solver is
// chosen by (sparse_jacobian, imex_split) both ways.
ModelInfo BuiltInCopy(const std::string& name) {
  ModelInfo m = Registry::BuiltIn().model(name);
  m.name = name + "-copy";
  return m;
}

TEST(AddModel, RefusesASplitNameTheSystemDoesNotHave) {
  ModelInfo m = OneWayCoupleModel();
  m.splits = {{"rotation", "fF the rotation"}};
  ExpectRefused(m, {"models.onewaycouple.splits", "'rotation' is not an additive split of the built system",
                    "(its additive_splits(): none)"});
  m = BuiltInCopy("brusselator");
  m.splits.push_back({"other", ""});
  ExpectRefused(m, {"models.brusselator-copy.splits", "'other'", "(its additive_splits(): example)"});
  m = BuiltInCopy("brusselator");
  m.splits.push_back(m.splits[0]);
  ExpectRefused(m, {"models.brusselator-copy.splits: 'example' listed twice"});
}

TEST(AddModel, RefusesASplitOfTheSystemTheEntryDoesNotList) {
  ModelInfo m = BuiltInCopy("twowaycouple");
  m.splits.clear();
  ExpectRefused(m, {"models.twowaycouple-copy.splits",
                    "the built system's additive split 'example' is not listed"});
}

// A dense system of any dimension (TypedProblem<kDynamic>): y' = -y on two states.
class DynamicDecay final : public OdeSystem<kDynamic> {
 public:
  int dim() const override { return 2; }
  void Evaluate(double, const State& y, const ComponentSet& which, State& dydt) const override {
    for (int i = 0; i < 2; ++i)
      if (which.has(i)) dydt[i] = -y[i];
  }
  void EvaluateJacobian(double, const State&, Jacobian& jac) const override {
    jac = -Eigen::MatrixXd::Identity(2, 2);
  }
};

TEST(AddModel, RefusesASparseCapabilityTheSystemDoesNotHaveAndASparseSystemNotDeclared) {
  ModelInfo m = OneWayCoupleModel();
  m.name = "decay";
  m.state_names = {"a", "b"};
  m.partitions = {{"none", {}}};
  m.default_partition = "none";
  m.scenarios[0].initial = {{"a", 1.0}};
  m.build = [](const ProblemSpec& s) -> std::unique_ptr<Problem> {
    return std::make_unique<TypedProblem<kDynamic>>(s, std::make_shared<DynamicDecay>());
  };
  {
    Registry registry = Registry::BuiltIn();
    EXPECT_NO_THROW(registry.AddModel(m));  // as declared: dense
  }
  m.capabilities.sparse_jacobian = true;
  ExpectRefused(m, {"models.decay.capabilities.sparse_jacobian: declared true",
                    "has_sparse_jacobian() is false"});
  m = BuiltInCopy("swarm");
  m.capabilities.sparse_jacobian = false;
  ExpectRefused(m, {"models.swarm-copy.capabilities.sparse_jacobian: declared false",
                    "has_sparse_jacobian() is true", "set capabilities.sparse_jacobian = true"});
}

TEST(AddModel, RefusesAnImexCapabilityThatDisagreesWithTheSystem) {
  ModelInfo m = OneWayCoupleModel();
  m.capabilities.imex_split = true;
  ExpectRefused(m, {"models.onewaycouple.capabilities.imex_split: declared true"});
  m = BuiltInCopy("kpr");
  m.capabilities.imex_split = false;
  ExpectRefused(m, {"models.kpr-copy.capabilities.imex_split: declared false"});
}

TEST(AddModel, AcceptsCopiesOfTheBuiltInsAsDeclared) {
  // The checks above refuse only the broken field: the built-ins' own declarations pass.
  Registry registry = Registry::BuiltIn();
  for (const char* name : {"brusselator", "kpr", "swarm", "twowaycouple"}) {
    SCOPED_TRACE(name);
    EXPECT_NO_THROW(registry.AddModel(BuiltInCopy(name)));
  }
}

// State names in bulk (issue 36): an array name with an index range.
TEST(IndexedNames, NamesAnIndexRangeAndRefusesAnEmptyOne) {
  EXPECT_EQ(IndexedNames("u", 0, 3), (std::vector<std::string>{"u0", "u1", "u2"}));
  EXPECT_EQ(IndexedNames("T", 998, 1001), (std::vector<std::string>{"T998", "T999", "T1000"}));
  EXPECT_TRUE(IndexedNames("u", 5, 5).empty());
  EXPECT_THROW(IndexedNames("u", 5, 4), InputError);
  EXPECT_THROW(IndexedNames("", 0, 4), InputError);
}

TEST(AddModel, EveryBuiltInModelDeclaresItsStatesOnce) {
  // The built-ins went through the same checks; their problems' names are the
  // registry's (a block model's lifted to its blocks).
  const Registry registry = Registry::BuiltIn();
  for (const auto& name : registry.model_names()) {
    SCOPED_TRACE(name);
    const ModelInfo& info = registry.model(name);
    const auto problem = BuildProblem(registry, ParseConfig(registry, toml::table{{"model", name}}));
    EXPECT_EQ(problem->state_names(), ModelStateNames(info, {}));
  }
}

}  // namespace
}  // namespace quadmr
