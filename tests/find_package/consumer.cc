// A user's own program against the installed package: registers a partition of the
// quadrotor and a model of its own (3 states, any dimension works), integrates both,
// and runs a study on the new model (SPEC 1.5; README "Extending"); then a 3-state
// oscillatory model with an analytic solution through CheckModel and the studies that
// apply (onewaycouple.cc, issue 23).
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>

#include "onewaycouple.h"
#include "simulation/config.h"
#include "simulation/problem.h"
#include "simulation/registry.h"
#include "studies/advise.h"
#include "studies/study.h"

namespace {

// A damped oscillator driving a slow lag: x' = v, v' = -k x - c v, w' = (x - w) / tau.
class DrivenLag final : public quadmr::OdeSystem<3> {
 public:
  DrivenLag(double k, double c, double tau) : k_(k), c_(c), tau_(tau) {}
  void Evaluate(double, const State& y, const quadmr::ComponentSet& which,
                State& dydt) const override {
    if (which.has(0)) dydt[0] = y[1];
    if (which.has(1)) dydt[1] = -k_ * y[0] - c_ * y[1];
    if (which.has(2)) dydt[2] = (y[0] - y[2]) / tau_;
  }
  void EvaluateJacobian(double, const State&, Jacobian& jac) const override {
    jac << 0, 1, 0, -k_, -c_, 0, 1 / tau_, 0, -1 / tau_;
  }

 private:
  double k_, c_, tau_;
};

quadmr::ModelInfo DrivenLagModel() {
  quadmr::ModelInfo m;
  m.name = "driven-lag";
  m.description = "damped oscillator driving a slow first-order lag (a user's model)";
  m.state_names = {"x", "v", "w"};
  m.params = {{"k", 100.0}, {"c", 2.0}, {"tau", 2.0}};
  m.partitions = {{"none", {}}, {"oscillator", {"x", "v"}}};
  m.default_partition = "oscillator";
  m.scenarios = {{.name = "kick",
                  .description = "from x = 1 at rest, t in [0, 2]",
                  .t_final = 2.0,
                  .initial = {{"x", 1.0}}}};
  m.default_scenario = "kick";
  m.build = [](const quadmr::ProblemSpec& s) -> std::unique_ptr<quadmr::Problem> {
    auto sys = std::make_shared<DrivenLag>(s.params.at("k"), s.params.at("c"), s.params.at("tau"));
    return std::make_unique<quadmr::TypedProblem<3>>(s, sys);  // names, y0, span from s
  };
  return m;
}

int CheckQuadrotorPartition(quadmr::Registry& registry) {
  registry.AddPartition("quadrotor", "velocities", {"vx", "vy", "vz"});
  const quadmr::Config config = quadmr::ParseConfig(registry, toml::table{});
  const auto problem = quadmr::BuildProblem(registry, config);
  quadmr::IntegratorOptions options;
  options.name = "mr-euler-forward";
  options.H = 0.01;
  options.m = 4;
  const auto result =
      problem->Simulate(options, registry.partition("quadrotor", "velocities"), 0.01);
  if (!result.status.ok || result.stats.rhs_components_fast != 3 * 4 * 500) return 1;
  std::cout << "consumer ok: quadrotor x(5) = " << result.y(result.y.rows() - 1, 0) << "\n";
  return 0;
}

int CheckOwnModel(quadmr::Registry& registry) {
  registry.AddModel(DrivenLagModel());
  const quadmr::Config config =
      quadmr::ParseConfig(registry, quadmr::LoadConfigTable(std::nullopt, {
          "model=driven-lag", "integrator.name=mr-euler-interp", "integrator.H=0.01",
          "integrator.m=10", "work-precision.scenarios=[kick]", "work-precision.output_dt=0.1"}));
  const auto problem = quadmr::BuildProblem(registry, config);
  const auto result = problem->Simulate(config.integrator,
                                        quadmr::ResolvePartition(registry, config), 0.01);
  if (!result.status.ok || std::abs(result.y(0, 0) - 1.0) > 0) return 1;
  // A study on it: work-precision measures every registered integrator.
  const auto dir = std::filesystem::temp_directory_path() / "quadmr_consumer_results";
  std::filesystem::remove_all(dir);
  quadmr::Progress quiet(/*quiet=*/true);
  for (const auto& study : quadmr::StudyCatalog())
    if (study.name == "work-precision" &&
        !quadmr::RunStudy(study, registry, config, dir, /*quick=*/true, quiet))
      return 1;
  // kpr's orders are for the built-in models, not a user's (issue 36).
  if (std::filesystem::exists(dir / "work-precision" / "kpr_orders.csv")) return 1;
  std::ifstream points(dir / "work-precision" / "points.csv");
  int rows = 0;
  for (std::string line; std::getline(points, line);) ++rows;
  std::filesystem::remove_all(dir);
  if (rows < 10) return 1;
  std::cout << "consumer ok: driven-lag w(2) = " << result.y(result.y.rows() - 1, 2)
            << ", work-precision wrote " << rows - 1 << " points\n";
  return 0;
}

// quadmr::Advise on the user's model (SPEC 4.10): the cheapest integrator at 1e-3.
int CheckAdvise(const quadmr::Registry& registry) {
  quadmr::AdviseOptions o;
  o.model = "driven-lag";
  o.error = 1e-3;
  o.budget_s = 5;
  o.quiet = true;
  const quadmr::Advice advice = quadmr::Advise(registry, o);
  if (!advice.best()) return 1;
  std::cout << "consumer ok: " << advice.answer << "\n";
  return 0;
}

}  // namespace

int main() {
  quadmr::Registry registry = quadmr::Registry::BuiltIn();
  if (CheckQuadrotorPartition(registry) != 0) return 1;
  if (CheckOwnModel(registry) != 0) return 1;
  if (CheckAdvise(registry) != 0) return 1;
  return CheckOneWayCouple(registry) ? 0 : 1;
}
