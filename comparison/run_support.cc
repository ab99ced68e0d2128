#include "comparison/run_support.h"

#include <cmath>
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <limits>
#include <stdexcept>

#include "core/errors.h"
#include "evaluation/metrics.h"
#include "evaluation/references.h"

namespace quadmr {

namespace {

Eigen::MatrixXd ReferenceRows(const RunResult& r, const char* which) {
  if (!r.status.ok)
    throw std::runtime_error(fmt::format("the {} reference failed: {}", which, r.status.reason));
  return r.y;
}

}  // namespace

void RequireWholeMultiple(const std::string& field, double step, double span,
                          const std::string& of_what) {
  if (!std::isfinite(step) || !(step > 0))
    throw InputError(fmt::format("{}: must be finite and > 0 (got {})", field, step));
  if (WholeNumber(span / step) < 0)
    throw InputError(fmt::format("{}: {} does not divide {} {} into whole steps", field, step,
                                 of_what, span));
}

void RequireSampleable(const std::string& field, double dt, const Problem& problem,
                       double fine_dt) {
  RequireWholeMultiple(field, dt, problem.t_final() - problem.t0(), "the time span");
  if (WholeNumber(dt / fine_dt) < 0)
    throw InputError(fmt::format(
        "{}: {} is not a whole multiple of the reference step {} (RK4, h = {})", field, dt,
        fine_dt, fine_dt));
}

References::References(const Problem& problem, bool with_exact, double fine_dt)
    : fine_dt_(fine_dt), t0_(problem.t0()) {
  paper_ = ReferenceRows(PaperReference(problem, fine_dt), "paper (RK4, h = 0.001)");
  if (with_exact)
    exact_ = ReferenceRows(ExactReference(problem, fine_dt), "exact (CVODE, 1e-12)");
}

Eigen::MatrixXd References::Exact(double dt) const {
  if (!has_exact()) throw std::logic_error("References: built without the exact reference");
  return Sample(exact_, dt);
}

Eigen::MatrixXd References::Exact(double dt, double t_end) const {
  if (!has_exact()) throw std::logic_error("References: built without the exact reference");
  return Sample(exact_, dt, t_end);
}

Eigen::MatrixXd References::Sample(const Eigen::MatrixXd& fine, double dt) const {
  const std::int64_t stride = WholeNumber(dt / fine_dt_);
  if (stride < 0 || (fine.rows() - 1) % stride != 0)
    throw std::logic_error(fmt::format("References: dt = {} is not on the {} grid", dt, fine_dt_));
  return SampleRows(fine, fine_dt_, dt, (fine.rows() - 1) / stride + 1);
}

Eigen::MatrixXd References::Sample(const Eigen::MatrixXd& fine, double dt, double t_end) const {
  const std::int64_t steps = WholeNumber((t_end - t0_) / dt);
  if (steps < 0)
    throw std::logic_error(fmt::format("References: {} is not a whole number of steps {}",
                                       t_end - t0_, dt));
  return SampleRows(fine, fine_dt_, dt, steps + 1);
}

Eigen::MatrixXd SampleRows(const Eigen::MatrixXd& fine, double fine_dt, double dt,
                           Eigen::Index rows) {
  const std::int64_t stride = WholeNumber(dt / fine_dt);
  if (stride < 0 || rows < 1 || (rows - 1) * stride > fine.rows() - 1)
    throw std::logic_error(fmt::format("SampleRows: {} rows at dt = {} are not on the {} grid of "
                                       "{} rows", rows, dt, fine_dt, fine.rows()));
  Eigen::MatrixXd out(rows, fine.cols());
  for (Eigen::Index k = 0; k < rows; ++k) out.row(k) = fine.row(k * stride);
  return out;
}

Measured Measure(const Problem& problem, const IntegratorOptions& options,
                 const Partition& partition, double output_dt, int runs, int warmup) {
  auto prepared = problem.Prepare(options, partition);
  Measured m;
  m.run = prepared->Run(problem.Grid(output_dt, prepared->macro_step()), /*record=*/true);
  if (m.run.status.ok && runs > 0)
    m.timing = TimeRuns(*prepared, problem.Grid(0.0, prepared->macro_step()), runs, warmup);
  return m;
}

double PositionErrorOrInf(const RunResult& run, const Eigen::MatrixXd& reference) {
  if (!run.status.ok) return std::numeric_limits<double>::infinity();
  return MaxPositionRelativeError(run.y, reference);
}

double StateErrorOrInf(const RunResult& run, const Eigen::MatrixXd& reference) {
  if (!run.status.ok) return std::numeric_limits<double>::infinity();
  return GlobalStateError(run.y, reference);
}

const std::vector<std::string>& StrategyNames() {
  static const std::vector<std::string> names = {"interp", "forward", "backward"};
  return names;
}

std::string StrategyIntegrator(const std::string& field, const std::string& strategy) {
  for (const auto& s : StrategyNames())
    if (strategy == s || strategy == "mr-euler-" + s) return "mr-euler-" + s;
  std::vector<std::string> valid = StrategyNames();
  for (const auto& s : StrategyNames()) valid.push_back("mr-euler-" + s);
  ThrowUnknownChoice(field, strategy, valid);
}

std::string StrategyShortName(const std::string& integrator) {
  const std::string prefix = "mr-euler-";
  return integrator.rfind(prefix, 0) == 0 ? integrator.substr(prefix.size()) : integrator;
}

IntegratorOptions MultirateOptions(const std::string& integrator, double H, int m) {
  IntegratorOptions o;
  o.name = integrator;
  o.H = H;
  o.m = m;
  return o;
}

IntegratorOptions SingleStepOptions(const std::string& integrator, double h) {
  IntegratorOptions o;
  o.name = integrator;
  o.h = h;
  return o;
}

void RequireCapability(const Registry& registry, const Config& config, const std::string& study,
                       const std::string& needs, const std::function<bool(const ModelInfo&)>& has) {
  if (has(registry.model(config.model))) return;
  std::vector<std::string> with;
  for (const auto& name : registry.model_names())
    if (has(registry.model(name))) with.push_back(name);
  throw InputError(fmt::format("model: study {} {} (got '{}'; valid: {})", study, needs,
                               config.model, fmt::join(with, ", ")));
}

void RequirePosition(const Registry& registry, const Config& config, const std::string& study) {
  RequireCapability(registry, config, study,
                    "measures positions (e_pos) and needs a model with x, y, z states",
                    [](const ModelInfo& m) { return m.capabilities.position; });
}

void RequireAirframe(const Registry& registry, const Config& config, const std::string& study) {
  RequireCapability(registry, config, study, "flies an airframe and needs a model that has one",
                    [](const ModelInfo& m) { return m.uses_airframe; });
}

}  // namespace quadmr
