// A user's 3-state oscillatory model with an analytic solution, registered from
// outside through the installed package (issue 23): SUNDIALS' ark_onewaycouple_mri
// (u, v rotate at +/-50i and drive w, which decays at -1), run through CheckModel, an
// integrator checked against the analytic solution, and the eigen, work-precision and
// stability studies.  Returns 0 when every check holds, printing one line per check.
#include "onewaycouple.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "evaluation/check_model.h"
#include "simulation/config.h"
#include "simulation/problem.h"
#include "simulation/registry.h"
#include "studies/study.h"

namespace {

class OneWayCouple final : public quadmr::OdeSystem<3> {
 public:
  void Evaluate(double, const State& y, const quadmr::ComponentSet& which,
                State& dydt) const override {
    if (which.has(0)) dydt[0] = -50.0 * y[1];
    if (which.has(1)) dydt[1] = 50.0 * y[0];
    if (which.has(2)) dydt[2] = -y[2] + y[0] + y[1];
  }
  void EvaluateJacobian(double, const State&, Jacobian& jac) const override {
    jac << 0, -50, 0, 50, 0, 0, 1, 1, -1;
  }
  // From (u, v, w) = (1, 0, 2) at t = 0 (the example's initial condition).
  static State Exact(double t) {
    return State(std::cos(50 * t), std::sin(50 * t),
                 5051.0 / 2501.0 * std::exp(-t) - 49.0 / 2501.0 * std::cos(50 * t) +
                     51.0 / 2501.0 * std::sin(50 * t));
  }
};

// The registration: states named once, a scenario by named fields, the analytic
// solution given to the problem (that is the capability).
quadmr::ModelInfo OneWayCoupleModel() {
  quadmr::ModelInfo m;
  m.name = "onewaycouple";
  m.description = "SUNDIALS ark_onewaycouple_mri (a user's model)";
  m.state_names = {"u", "v", "w"};
  m.partitions = {{"none", {}}, {"rotation", {"u", "v"}}};
  m.default_partition = "rotation";
  m.scenarios = {{.name = "example",
                  .description = "from (1, 0, 2), t in [0, 1]",
                  .t_final = 1.0,
                  .output_dt = 0.1,
                  .initial = {{"u", 1.0}, {"w", 2.0}}}};
  m.default_scenario = "example";
  m.build = [](const quadmr::ProblemSpec& s) -> std::unique_ptr<quadmr::Problem> {
    return std::make_unique<quadmr::TypedProblem<3>>(s, std::make_shared<OneWayCouple>(),
                                                     [](double t) { return OneWayCouple::Exact(t); });
  };
  return m;
}

bool Fail(const std::string& what) {
  std::cerr << "consumer FAILED: onewaycouple: " << what << "\n";
  return false;
}

const quadmr::StudyInfo& Study(const std::string& name) {
  for (const auto& s : quadmr::StudyCatalog())
    if (s.name == name) return s;
  throw std::logic_error("no study " + name);
}

}  // namespace

bool CheckOneWayCouple(quadmr::Registry& registry) {
  registry.AddModel(OneWayCoupleModel());

  // The contract checks, in one line.
  const quadmr::ModelCheckReport report = quadmr::CheckModel(registry, "onewaycouple");
  std::cout << quadmr::FormatModelChecks(report);
  if (!report.passed()) return Fail("CheckModel");

  // arkode-mri on the rotation against the analytic solution, at H and H / 2: the error
  // is small and falls at the method's order (3 for the default coupling).
  auto max_error = [&](const char* H) {
    const quadmr::Config config = quadmr::ParseConfig(
        registry, quadmr::LoadConfigTable(std::nullopt, {"model=onewaycouple", "integrator.name=arkode-mri",
                                                         std::string("integrator.H=") + H}));
    const auto problem = quadmr::BuildProblem(registry, config);
    if (!problem->has_exact_solution()) return -1.0;
    const auto run = problem->Simulate(config.integrator, quadmr::ResolvePartition(registry, config), 0.1);
    if (!run.status.ok || run.y.rows() != 11) return -1.0;
    double error = 0;
    for (Eigen::Index k = 0; k < run.y.rows(); ++k)
      error = std::max(error, (run.y.row(k).transpose() - *problem->Exact(run.t[static_cast<size_t>(k)]))
                                  .cwiseAbs()
                                  .maxCoeff());
    return error;
  };
  const double coarse = max_error("0.002"), fine = max_error("0.001");
  const double order = std::log2(coarse / fine);
  std::cout << "consumer ok: onewaycouple arkode-mri max error against the exact solution " << coarse
            << " at H = 0.002, " << fine << " at H = 0.001 (order " << order << ")\n";
  if (!(fine > 0 && fine < 1e-5 && order > 2.5)) return Fail("arkode-mri against the exact solution");

  // The studies that apply to a model without positions.
  const auto dir = std::filesystem::temp_directory_path() / "quadmr_consumer_onewaycouple";
  std::filesystem::remove_all(dir);
  quadmr::Progress quiet(/*quiet=*/true);
  const quadmr::Config study_config = quadmr::ParseConfig(
      registry, quadmr::LoadConfigTable(std::nullopt, {"model=onewaycouple", "work-precision.scenarios=[example]",
                                                       "work-precision.output_dt=0.1"}));
  for (const char* name : {"eigen", "work-precision", "stability"})
    if (!quadmr::RunStudy(Study(name), registry, study_config, dir, /*quick=*/true, quiet))
      return Fail(std::string("study ") + name);
  nlohmann::json suggested;
  std::ifstream(dir / "eigen" / "suggested.json") >> suggested;
  if (suggested["fast_states"] != nlohmann::json::array({"u", "v"}))
    return Fail("eigen suggested " + suggested["fast_states"].dump() + ", expected [\"u\",\"v\"]");
  int stability_rows = 0;
  std::ifstream hmax(dir / "stability" / "hmax.csv");
  for (std::string line; std::getline(hmax, line);) stability_rows += line.find(",rotation,") != std::string::npos;
  std::filesystem::remove_all(dir);
  if (stability_rows != 12) return Fail("stability hmax.csv rows of the rotation: " + std::to_string(stability_rows));
  std::cout << "consumer ok: onewaycouple eigen suggests {u, v}, work-precision and stability ran\n";
  return true;
}
