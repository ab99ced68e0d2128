// A user's own program against the installed package (issue 28): registers a model
// with an additive split f = fS + fF over the whole state, as a SUNDIALS user writes
// one for MRIStep, checks it (CheckAdditiveSplits) and runs it under arkode-mri on
// partition "split:stiff"; the mr-euler family refuses the split in one line.
#include <cmath>
#include <iostream>
#include <memory>

#include "core/additive_split.h"
#include "core/errors.h"
#include "simulation/additive_splits.h"
#include "simulation/config.h"
#include "simulation/problem.h"
#include "simulation/registry.h"

namespace {

// A slow oscillator forced by a fast relaxation, the relaxation's stiff term alone fast:
//   x' = y,   y' = -x + 0.1 z,   z' = (cos t - z) / eps - 0.5 x
// split `stiff`: fF = (0, 0, (cos t - z) / eps), fS = the rest.
class ForcedRelaxation final : public quadmr::OdeSystem<3> {
 public:
  explicit ForcedRelaxation(double eps)
      : eps_(eps),
        stiff_("stiff", "the relaxation (cos t - z)/eps fast, the rest slow",
               [](double, const State& y, State& fs) { fs << y[1], -y[0] + 0.1 * y[2], -0.5 * y[0]; },
               [eps](double t, const State& y, State& ff) { ff << 0.0, 0.0, (std::cos(t) - y[2]) / eps; }) {}
  void Evaluate(double t, const State& y, const quadmr::ComponentSet& which,
                State& dydt) const override {
    if (which.has(0)) dydt[0] = y[1];
    if (which.has(1)) dydt[1] = -y[0] + 0.1 * y[2];
    if (which.has(2)) dydt[2] = -0.5 * y[0] + (std::cos(t) - y[2]) / eps_;
  }
  void EvaluateJacobian(double, const State&, Jacobian& jac) const override {
    jac << 0, 1, 0, -1, 0, 0.1, -0.5, 0, -1 / eps_;
  }
  std::vector<const quadmr::AdditiveSplit<3>*> additive_splits() const override { return {&stiff_}; }

 private:
  double eps_;
  quadmr::FunctionSplit<3> stiff_;
};

quadmr::ModelInfo ForcedRelaxationModel() {
  quadmr::ModelInfo m;
  m.name = "forced-relaxation";
  m.description = "slow oscillator forced by a stiff relaxation (a user's model with a split)";
  m.state_names = {"x", "y", "z"};
  m.params = {{"eps", 1e-3}};
  m.partitions = {{"none", {}}};
  m.splits = {{"stiff", "the relaxation (cos t - z)/eps fast, the rest slow"}};
  m.default_partition = "split:stiff";
  m.scenarios = {{"start", "from x = 1, t in [0, 1]", 0.0, 1.0, 0.1, {{"x", 1.0}}, {}}};
  m.default_scenario = "start";
  m.build = [](const quadmr::ProblemSpec& s) -> std::unique_ptr<quadmr::Problem> {
    return std::make_unique<quadmr::TypedProblem<3>>(
        "forced-relaxation", std::vector<std::string>{"x", "y", "z"},
        std::make_shared<ForcedRelaxation>(s.params.at("eps")), quadmr::Vector<3>(s.y0), s.t0,
        s.t_final, s.output_dt);
  };
  return m;
}

}  // namespace

int main() {
  quadmr::Registry registry = quadmr::Registry::BuiltIn();
  registry.AddModel(ForcedRelaxationModel());
  for (const auto& failure : quadmr::CheckAdditiveSplits(registry, "forced-relaxation")) {
    std::cerr << failure << "\n";
    return 1;
  }
  const quadmr::Config config = quadmr::ParseConfig(
      registry, quadmr::LoadConfigTable(std::nullopt, {"model=forced-relaxation",
                                                       "integrator.name=arkode-mri",
                                                       "integrator.H=0.01", "integrator.m=20"}));
  const auto problem = quadmr::BuildProblem(registry, config);
  const quadmr::Partition split = quadmr::ResolvePartition(registry, config);
  const auto mri = problem->Simulate(config.integrator, split, 0.1);
  // fS once per slow stage (MIS_KW3: 3 per step + 1), fF on the inner steps.
  if (!mri.status.ok || mri.stats.steps_slow != 100 || mri.stats.rhs_calls_slow != 301 ||
      mri.stats.rhs_calls_fast <= mri.stats.rhs_calls_slow)
    return 1;
  // Against CVODE at 1e-10: MIS_KW3's error at H = 0.01.
  quadmr::IntegratorOptions cvode;
  cvode.name = "cvode";
  cvode.rtol = cvode.atol = 1e-10;
  const auto ref = problem->Simulate(cvode, registry.partition("forced-relaxation", "none"), 0.1);
  const double error = (mri.y - ref.y).cwiseAbs().maxCoeff();
  if (!ref.status.ok || !(error < 1e-3)) return 1;
  // Halving H (m kept) shrinks the error: by 4.1 here, second order rather than MIS_KW3's
  // third (the stiff relaxation, h / eps = 0.5, reduces it); ask for a factor 3.
  quadmr::IntegratorOptions half = config.integrator;
  half.H = 0.005;
  const auto fine = problem->Simulate(half, split, 0.1);
  const double fine_error = (fine.y - ref.y).cwiseAbs().maxCoeff();
  if (!fine.status.ok || !(fine_error < error / 3)) return 1;
  quadmr::IntegratorOptions mr;
  mr.name = "mr-euler-backward";
  try {
    problem->Prepare(mr, split);
    return 1;
  } catch (const quadmr::InputError& e) {
    std::cout << "split consumer ok: arkode-mri on split:stiff, error " << error << " (H = 0.01), "
              << fine_error << " (H = 0.005) against cvode; mr-euler refuses: " << e.what()
              << "\n";
  }
  return 0;
}
