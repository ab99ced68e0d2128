#include "comparison/table2_rule.h"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <limits>

#include "core/errors.h"

namespace quadmr {

double WholeStepEnd(const Problem& problem, double H) {
  const double span = problem.t_final() - problem.t0();
  if (WholeNumber(span / H) >= 1) return problem.t_final();
  return problem.t0() + std::floor(span / H + 1e-9) * H;
}

SpanProblems::SpanProblems(const Registry& registry, Config config)
    : registry_(registry), config_(std::move(config)), full_(BuildProblem(registry_, config_)) {}

const Problem& SpanProblems::ForStep(double H) {
  const double t_end = WholeStepEnd(*full_, H);
  if (t_end == full_->t_final()) return *full_;
  auto& slot = shorter_[std::llround(t_end * 1e9)];
  if (!slot) {
    Config c = config_;
    c.t_final = t_end;
    slot = BuildProblem(registry_, c);
  }
  return *slot;
}

void RequireTable2Set(const std::string& field, const std::vector<double>& H_set,
                      const Problem& problem, bool whole_span_only) {
  if (H_set.empty()) throw InputError(field + ": must not be empty");
  const double span = problem.t_final() - problem.t0();
  for (double H : H_set) {
    if (whole_span_only) {
      RequireSampleable(field, H, problem);
      RequireSampleable(field + " (H/2 of the four cases)", 0.5 * H, problem);
      continue;
    }
    // H and H/2 on the reference grid, span / H >= 1 whole step (then H/2 divides the
    // shorter span [t0, t0 + floor(span / H) H] too).
    if (!std::isfinite(H) || !(H > 0))
      throw InputError(fmt::format("{}: must be finite and > 0 (got {})", field, H));
    if (WholeNumber(0.5 * H / kPaperReferenceStep) < 0)
      throw InputError(fmt::format("{}: {} and its half are not whole multiples of the reference "
                                   "step {} (RK4, h = {})", field, H, kPaperReferenceStep,
                                   kPaperReferenceStep));
    if (H > span * (1 + 1e-9))
      throw InputError(fmt::format("{}: {} is longer than the time span {}", field, H, span));
  }
}

SearchResult SearchLargestH(const Problem& problem, const Partition& partition,
                            const std::string& strategy, const std::string& set_name,
                            const std::vector<double>& H_set, int m, double threshold,
                            const References& refs) {
  return SearchLargestH([&problem](double) -> const Problem& { return problem; }, partition,
                        strategy, set_name, H_set, m, threshold, refs);
}

namespace {

SearchPoint RunSearchPoint(const Problem& problem, const Partition& partition,
                           const std::string& integrator, const std::string& set_name, double H,
                           int m, const References& refs) {
  const RunResult run = problem.Simulate(MultirateOptions(integrator, H, m), partition, H);
  SearchPoint p;
  p.strategy = StrategyShortName(integrator);
  p.set = set_name;
  p.H = H;
  p.m = m;
  p.e_pos = PositionErrorOrInf(run, refs.Paper(H, problem.t_final()));
  p.e_pos_exact = refs.has_exact() ? PositionErrorOrInf(run, refs.Exact(H, problem.t_final()))
                                   : std::numeric_limits<double>::quiet_NaN();
  p.status = run.status.ok ? "ok" : "failed";
  p.reason = run.status.ok ? "" : run.status.Describe(problem.state_names());
  return p;
}

}  // namespace

SearchResult SearchLargestH(const ProblemForStep& problem_for, const Partition& partition,
                            const std::string& strategy, const std::string& set_name,
                            const std::vector<double>& H_set, int m, double threshold,
                            const References& refs) {
  const std::string integrator = StrategyIntegrator("strategy", strategy);
  SearchResult result;
  for (double H : H_set)
    result.points.push_back(
        RunSearchPoint(problem_for(H), partition, integrator, set_name, H, m, refs));
  // The rule: the largest H whose run succeeded with e_pos < threshold (a failed run has
  // e_pos = inf and never qualifies).
  SearchPoint* best = nullptr;
  for (auto& p : result.points)
    if (p.status == "ok" && p.e_pos < threshold && (!best || p.H > best->H)) best = &p;
  result.met_threshold = best != nullptr;
  if (!best) {
    best = &*std::min_element(result.points.begin(), result.points.end(),
                              [](const auto& a, const auto& b) { return a.H < b.H; });
    best->reason += fmt::format("{}no H of the set has e_pos < {}; the smallest is used",
                                best->reason.empty() ? "" : "; ", threshold);
  }
  best->chosen = true;
  result.chosen_H = best->H;
  return result;
}

MatchedStep LargestStepWithin(const Problem& problem, const std::string& integrator, double H,
                              double target, double h_min, const References& refs) {
  const Partition single{"none", problem.dim(), 0};
  const Eigen::MatrixXd reference = refs.Paper(H, problem.t_final());
  MatchedStep out;
  for (int k = 1; H / k >= h_min * (1 - 1e-12); ++k) {
    const double h = H / k;
    const RunResult run = problem.Simulate(SingleStepOptions(integrator, h), single, H);
    ++out.tried;
    const double e = PositionErrorOrInf(run, reference);
    if (e <= target) return {true, h, k, e, out.tried};
  }
  return out;
}

}  // namespace quadmr
