#include "evaluation/check_model.h"

#include "simulation/additive_splits.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <stdexcept>

#include "core/errors.h"
#include "simulation/config.h"
#include "simulation/problem.h"

namespace quadmr {

namespace {

using Result = ModelCheck::Result;

// The model at its defaults and one scenario.
std::unique_ptr<Problem> Build(const Registry& registry, const std::string& model,
                               const std::string& scenario = "") {
  toml::table t{{"model", model}};
  if (!scenario.empty()) t.insert("scenario", scenario);
  return BuildProblem(registry, ParseConfig(registry, t));
}

// A state off the scenario's start, where every term of the model is active (the
// start is often an equilibrium or has zero velocities).
Eigen::VectorXd Perturbed(const Eigen::VectorXd& y0) {
  Eigen::VectorXd y = y0;
  for (Eigen::Index i = 0; i < y.size(); ++i)
    y[i] += 0.05 * std::sin(1.7 * static_cast<double>(i) + 0.3);
  return y;
}

// A time inside the default scenario's span, away from t0.
double CheckTime(const Problem& p) { return std::min(p.t0() + 0.3, 0.5 * (p.t0() + p.t_final())); }

// Central differences of `f` at y (step 1e-6 max(1, |y_j|)) against `jac`; the worst
// |jac - fd| / (1e-5 max(1, |fd|)) (<= 1 passes, the tolerance of the contract tests)
// and where.
struct FdResult {
  double worst = 0;
  Eigen::Index row = 0, col = 0;
  double jac = 0, fd = 0;
};
FdResult CompareWithCentralDifferences(
    const std::function<Eigen::VectorXd(const Eigen::VectorXd&)>& f, const Eigen::VectorXd& y,
    const Eigen::MatrixXd& jac) {
  FdResult r;
  for (Eigen::Index j = 0; j < y.size(); ++j) {
    const double step = 1e-6 * std::max(1.0, std::abs(y[j]));
    Eigen::VectorXd yp = y, ym = y;
    yp[j] += step;
    ym[j] -= step;
    const Eigen::VectorXd fd = (f(yp) - f(ym)) / (2 * step);
    for (Eigen::Index i = 0; i < y.size(); ++i) {
      const double e = std::abs(jac(i, j) - fd[i]) / (1e-5 * std::max(1.0, std::abs(fd[i])));
      if (!(e <= r.worst)) r = {e, i, j, jac(i, j), fd[i]};  // NaN counts as worst
    }
  }
  return r;
}

std::string Name(const Problem& p, Eigen::Index i) {
  return p.state_names()[static_cast<size_t>(i)];
}

ModelCheck CheckRhs(const Registry& registry, const std::string& model) {
  ModelCheck c{"rhs", "finite RHS at every scenario's start (and a perturbed state)", Result::kPass, ""};
  const auto scenarios = registry.scenario_names(model);
  for (const auto& sc : scenarios) {
    const auto p = Build(registry, model, sc);
    for (const Eigen::VectorXd& y : {p->initial_state(), Perturbed(p->initial_state())}) {
      const Eigen::VectorXd f = p->Rhs(p->t0(), y);
      for (Eigen::Index i = 0; i < f.size(); ++i)
        if (!std::isfinite(f[i])) {
          c.result = Result::kFail;
          c.detail = fmt::format("scenario {}: d{}/dt = {} at t = {}", sc, Name(*p, i), f[i], p->t0());
          return c;
        }
    }
  }
  c.detail = fmt::format("{} scenario(s): {}", scenarios.size(), fmt::join(scenarios, ", "));
  return c;
}

ModelCheck CheckJacobian(const Problem& p) {
  ModelCheck c{"jacobian", "Jacobian against central differences (rel. 1e-5)", Result::kPass, ""};
  const double t = CheckTime(p);
  const Eigen::VectorXd y = Perturbed(p.initial_state());
  const FdResult r = CompareWithCentralDifferences([&](const Eigen::VectorXd& v) { return p.Rhs(t, v); },
                                                   y, p.Jacobian(t, y));
  c.result = r.worst <= 1.0 ? Result::kPass : Result::kFail;
  c.detail = fmt::format("{} x {} at t = {}; worst d{}/d{}: {:.6g} vs {:.6g} ({:.2g} of the tolerance)",
                         y.size(), y.size(), t, Name(p, r.row), Name(p, r.col), r.jac, r.fd, r.worst);
  return c;
}

ModelCheck CheckPattern(const Problem& p) {
  ModelCheck c{"pattern", "Jacobian pattern covering the Jacobian (sparse values = dense)",
               Result::kPass, ""};
  const auto sys = p.DynamicSystem();
  const double t = CheckTime(p);
  const auto pattern = sys->JacobianPattern();
  int entries = 0;
  for (const Eigen::VectorXd& y : {p.initial_state(), Perturbed(p.initial_state())}) {
    const Eigen::MatrixXd jac = p.Jacobian(t, y);
    for (Eigen::Index j = 0; j < jac.cols(); ++j)
      for (Eigen::Index i = 0; i < jac.rows(); ++i)
        if (jac(i, j) != 0 && !pattern(i, j)) {
          c.result = Result::kFail;
          c.detail = fmt::format("d{}/d{} = {} outside JacobianPattern()", Name(p, i), Name(p, j),
                                 jac(i, j));
          return c;
        }
    if (!sys->has_sparse_jacobian()) continue;
    const SparsityPattern sparse = sys->JacobianSparsity();
    std::vector<double> values(static_cast<size_t>(sparse.nnz()));
    sys->EvaluateJacobianValues(t, y, values.data());
    for (int j = 0; j < sparse.n; ++j)
      for (int k = sparse.col_start[static_cast<size_t>(j)]; k < sparse.col_start[static_cast<size_t>(j) + 1];
           ++k) {
        const int i = sparse.row_index[static_cast<size_t>(k)];
        const double v = values[static_cast<size_t>(k)];
        if (std::abs(v - jac(i, j)) > 1e-12 * std::max(1.0, std::abs(jac(i, j)))) {
          c.result = Result::kFail;
          c.detail = fmt::format("sparse value d{}/d{} = {} but the Jacobian has {}", Name(p, i),
                                 Name(p, j), v, jac(i, j));
          return c;
        }
      }
    Eigen::MatrixXd covered = Eigen::MatrixXd::Zero(jac.rows(), jac.cols());
    for (int j = 0; j < sparse.n; ++j)
      for (int k = sparse.col_start[static_cast<size_t>(j)]; k < sparse.col_start[static_cast<size_t>(j) + 1]; ++k)
        covered(sparse.row_index[static_cast<size_t>(k)], j) = 1;
    for (Eigen::Index j = 0; j < jac.cols(); ++j)
      for (Eigen::Index i = 0; i < jac.rows(); ++i)
        if (jac(i, j) != 0 && covered(i, j) == 0) {
          c.result = Result::kFail;
          c.detail = fmt::format("d{}/d{} = {} outside JacobianSparsity()", Name(p, i), Name(p, j),
                                 jac(i, j));
          return c;
        }
    entries = sparse.nnz();
  }
  const auto n = pattern.rows();
  c.detail = sys->has_sparse_jacobian()
                 ? fmt::format("sparse, {} of {} entries; values match the dense Jacobian", entries, n * n)
                 : fmt::format("{} of {} entries structural", pattern.count(), n * n);
  return c;
}

// With m = 1, mr-euler-backward is explicit Euler (SPEC 2), y1 = y0 + H (fS + fF), so
// one step of it equals one step of euler bit for bit exactly when slow + fast = the
// full RHS; and it evaluates each component once (the split really splits the work).
ModelCheck CheckPartitions(const Registry& registry, const std::string& model, const Problem& p) {
  ModelCheck c{"partitions", "slow + fast = full RHS (bit for bit) for every partition",
               Result::kPass, ""};
  IntegratorOptions plain;
  plain.name = "euler";
  plain.h = 1e-3;
  const OutputGrid grid = MakeOutputGrid(p.t0(), p.t0() + 1e-3, 1e-3, 1e-3);
  const RunResult full = p.Prepare(plain, Partition{"none", p.dim(), {}})->Run(grid, true);
  std::vector<std::string> checked;
  for (const auto& name : registry.partition_names(model)) {
    if (name.starts_with("split:")) continue;  // an additive split: CheckAdditiveSplits
    const Partition part = registry.partition(model, name);
    IntegratorOptions euler;
    euler.name = "mr-euler-backward";
    euler.H = 1e-3;
    euler.m = 1;
    const RunResult split = p.Prepare(euler, part)->Run(grid, true);
    if (!split.status.ok || !full.status.ok || split.y.rows() < 2 || full.y.rows() < 2) {
      c.result = Result::kFail;
      c.detail = fmt::format("partition {}: the step failed ({}{})", name, split.status.reason,
                             full.status.reason);
      return c;
    }
    for (Eigen::Index i = 0; i < p.dim(); ++i)
      if (split.y(1, i) != full.y(1, i)) {
        c.result = Result::kFail;
        c.detail = fmt::format("partition {}: {} after one step: slow + fast gives {:.17g}, the "
                               "full RHS {:.17g}", name, Name(p, i), split.y(1, i), full.y(1, i));
        return c;
      }
    if (split.stats.rhs_components() != p.dim()) {
      c.result = Result::kFail;
      c.detail = fmt::format("partition {}: {} component evaluations for {} states in one step",
                             name, split.stats.rhs_components(), p.dim());
      return c;
    }
    checked.push_back(name);
  }
  c.detail = fmt::format("{}", fmt::join(checked, ", "));
  return c;
}

ModelCheck CheckImex(const Problem& p) {
  ModelCheck c{"imex", "IMEX explicit part: zero off its components, Jacobian vs differences",
               Result::kSkip, "no IMEX split (OdeSystem::imex_explicit_part)"};
  const auto sys = p.DynamicSystem();
  const ImexExplicitPart<kDynamic>* part = sys->imex_explicit_part();
  if (!part) return c;
  const double t = CheckTime(p);
  const Eigen::VectorXd y = Perturbed(p.initial_state());
  const ComponentSet on = part->components();
  auto g = [&](const Eigen::VectorXd& v) {
    Eigen::VectorXd out = Eigen::VectorXd::Zero(v.size());
    part->Evaluate(t, v, out);
    return out;
  };
  const Eigen::VectorXd g0 = g(y);
  for (Eigen::Index i = 0; i < y.size(); ++i)
    if (!on.has(static_cast<int>(i)) && g0[i] != 0) {
      c.result = Result::kFail;
      c.detail = fmt::format("fSE writes {} = {}, outside its components", Name(p, i), g0[i]);
      return c;
    }
  Eigen::MatrixXd jac = Eigen::MatrixXd::Zero(y.size(), y.size());
  part->Jacobian(t, y, jac);
  const FdResult r = CompareWithCentralDifferences(g, y, jac);
  c.result = r.worst <= 1.0 ? Result::kPass : Result::kFail;
  c.detail = fmt::format("{} explicit component(s); worst d{}/d{}: {:.6g} vs {:.6g}", on.count(),
                         Name(p, r.row), Name(p, r.col), r.jac, r.fd);
  return c;
}

// Additive splits f = fS + fF over the whole state (SPEC 1.4, `partition =
// "split:NAME"`): simulation/additive_splits.h's check, the one the contract tests run
// (fS + fF = f at every scenario, off the initial state too, and dfF/dy against central
// differences where the split supplies it).
ModelCheck CheckSplitsRow(const Registry& registry, const std::string& model) {
  ModelCheck c{"splits", "additive splits fS + fF = f", Result::kSkip, "no additive splits"};
  const std::vector<std::string> splits = SplitPartitionNames(registry.model(model));
  if (splits.empty()) return c;
  const std::vector<std::string> failures = CheckAdditiveSplits(registry, model);
  c.result = failures.empty() ? Result::kPass : Result::kFail;
  c.detail = failures.empty() ? fmt::format("{}: fS + fF = f at every scenario", fmt::join(splits, ", "))
                              : fmt::format("{}", fmt::join(failures, "; "));
  return c;
}

// Runs `check`; a check that throws fails with the message.
ModelCheck Guarded(const char* name, const std::function<ModelCheck()>& check) {
  try {
    return check();
  } catch (const std::exception& e) {
    return ModelCheck{name, "", Result::kFail, e.what()};
  }
}

}  // namespace

bool ModelCheckReport::passed() const {
  return std::none_of(checks.begin(), checks.end(),
                      [](const ModelCheck& c) { return c.result == Result::kFail; });
}

const ModelCheck& ModelCheckReport::check(const std::string& name) const {
  for (const auto& c : checks)
    if (c.name == name) return c;
  throw std::out_of_range("ModelCheckReport: no check " + name);
}

ModelCheckReport CheckModel(const Registry& registry, const std::string& model) {
  registry.model(model);  // an unknown name: InputError listing the models
  ModelCheckReport report{model, {}};
  std::unique_ptr<Problem> problem;
  report.checks.push_back(Guarded("rhs", [&] { return CheckRhs(registry, model); }));
  try {
    problem = Build(registry, model);
  } catch (const std::exception& e) {
    report.checks.push_back({"build", "the model at its defaults", Result::kFail, e.what()});
    return report;
  }
  const Problem& p = *problem;
  report.checks.push_back(Guarded("jacobian", [&] { return CheckJacobian(p); }));
  report.checks.push_back(Guarded("pattern", [&] { return CheckPattern(p); }));
  report.checks.push_back(Guarded("partitions", [&] { return CheckPartitions(registry, model, p); }));
  report.checks.push_back(Guarded("imex", [&] { return CheckImex(p); }));
  report.checks.push_back(Guarded("splits", [&] { return CheckSplitsRow(registry, model); }));
  return report;
}

std::string FormatModelChecks(const ModelCheckReport& report) {
  std::string out = fmt::format("check-model {}\n", report.model);
  out += fmt::format("  {:<11} {:<6} {}\n", "check", "result", "detail");
  int failed = 0, passed = 0;
  for (const auto& c : report.checks) {
    const char* r = c.result == Result::kPass ? "pass" : c.result == Result::kFail ? "FAIL" : "skip";
    failed += c.result == Result::kFail;
    passed += c.result == Result::kPass;
    out += fmt::format("  {:<11} {:<6} {}: {}\n", c.name, r, c.description, EscapeControl(c.detail));
  }
  out += fmt::format("{}: {} passed, {} failed, {} skipped\n", report.model, passed, failed,
                     report.checks.size() - static_cast<size_t>(passed + failed));
  return out;
}

}  // namespace quadmr
