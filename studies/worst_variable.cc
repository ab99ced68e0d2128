// Study `worst-variable` (paper Fig. 3, SPEC 4.3): the MAE per state of min-max
// normalised trajectories of the best multirate configuration against the baseline
// RK4 h = 0.001, and the worst state's two trajectories.
//
// The best configuration is the paper's: forward information at m = 2 and the H the
// Table 2 rule chooses for it (largest H of the paper's set with e_pos < 10 %).  In the
// paper's Table 2 this is case 7, (0.05, 2): its case 5, (0.10, 2), has e_pos = 15.97 %
// and so breaks the paper's own rule.  The H is taken from table2's meta.json in the same
// results directory when table2 ran there, ok, on the same configuration, partition, m,
// H set and threshold; otherwise it is recomputed with the function table2 uses
// (SearchLargestH; deterministic, five short runs), so either way it is the H
// table2/search.csv marks.  [worst-variable] H = ... fixes it.
//
// The paper's own Fig. 3 is at its seventh test, H = 0.05 (setting paper_H): where our
// rule picks another H, the same files are written for paper_H too (suffix _paper_H, meta
// "paper_H"), so the report compares Fig. 3 with the paper at the paper's H.
//
// Both trajectories on the multirate run's own macro mesh t_n (output_dt = H).
// Files: mae.csv `state,mae,ref_min,ref_max,mae_units,worst` (mae normalised by the
// reference's min and max; mae_units the plain MAE in the state's units, since the
// paper quotes 0.0108 rad/s for r), trajectory.csv `t,state,baseline,multirate`.

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <fstream>

#include "comparison/table2_rule.h"
#include "evaluation/metrics.h"
#include "studies/studies.h"

namespace quadmr {

namespace {

// The H table2 chose for `strategy` in the results directory, when its meta.json shows
// a successful run of the same rule on the same configuration.
std::optional<double> ChosenHOfTable2(const StudyContext& ctx, const std::string& strategy,
                                      const Partition& partition, int m,
                                      const std::vector<double>& H_set, double threshold) {
  const auto path = ctx.out_dir.parent_path() / "table2" / "meta.json";
  std::ifstream in(path);
  if (!in) return std::nullopt;
  const nlohmann::json meta = nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/false);
  if (meta.is_discarded() || meta.value("status", "") != "ok" ||
      meta.value("configuration", nlohmann::json()) != ConfigToJson(ctx.config))
    return std::nullopt;
  const nlohmann::json& t = meta["settings"];
  const nlohmann::json expected = {{"m", m}, {"H_paper", H_set}, {"threshold", threshold}};
  for (const auto& [key, value] : expected.items())
    if (!t.contains("settings") || t["settings"].value(key, nlohmann::json()) != value)
      return std::nullopt;
  if (t.value("partition", nlohmann::json()).value("name", "") != partition.name)
    return std::nullopt;
  const auto chosen = t.value("chosen_H", nlohmann::json())
                          .value("paper", nlohmann::json())
                          .value(StrategyShortName(strategy), nlohmann::json());
  if (!chosen.is_object() || !chosen.contains("H")) return std::nullopt;
  return chosen["H"].get<double>();
}

}  // namespace

const std::vector<std::string>& WorstVariableSettingsKeys() {
  static const std::vector<std::string> keys = {"H", "H_set", "m", "paper_H", "partition", "strategy",
                                                "threshold"};
  return keys;
}

namespace {

// The H of the Table 2 rule for this configuration: table2's chosen H when table2 ran
// on the same configuration and rule, else the rule recomputed on H_set.
struct RuleInputs {
  std::string integrator;
  Partition partition;
  int m;
  std::vector<double> H_set;
  double threshold;
};

double TheTable2H(StudyContext& ctx, const Problem& problem, const References& refs,
                  const RuleInputs& r) {
  if (const auto from_table2 =
          ChosenHOfTable2(ctx, r.integrator, r.partition, r.m, r.H_set, r.threshold)) {
    ctx.meta["H_source"] = "table2/meta.json chosen_H (same configuration and rule)";
    return *from_table2;
  }
  ctx.progress.Stage("worst-variable", "Table 2 rule: largest H with e_pos below threshold");
  const SearchResult sr = SearchLargestH(problem, r.partition, r.integrator, "paper", r.H_set,
                                         r.m, r.threshold, refs);
  ctx.meta["H_source"] = sr.met_threshold
                             ? "Table 2 rule recomputed on H_set (no matching table2 run)"
                             : "Table 2 rule found no H below threshold: smallest of H_set";
  return sr.chosen_H;
}

// mae.csv (every state), trajectory.csv (the worst one) and the worst state in meta.
void WriteWorstVariable(StudyContext& ctx, const Problem& problem, const RunResult& run,
                        const Eigen::MatrixXd& base, const std::string& suffix = "",
                        const std::string& meta_key = "worst") {
  const Eigen::VectorXd mae = NormalisedMae(run.y, base);
  const Eigen::VectorXd mae_units = (run.y - base).cwiseAbs().colwise().mean().transpose();
  Eigen::Index worst = 0;
  mae.maxCoeff(&worst);

  const auto& names = problem.state_names();
  CsvWriter mae_csv(ctx.out_dir / ("mae" + suffix + ".csv"),
                    {"state", "mae", "ref_min", "ref_max", "mae_units", "worst"});
  for (Eigen::Index i = 0; i < mae.size(); ++i)
    mae_csv.Row({names[static_cast<size_t>(i)], mae[i], base.col(i).minCoeff(),
                 base.col(i).maxCoeff(), mae_units[i], std::int64_t{i == worst ? 1 : 0}});

  CsvWriter traj(ctx.out_dir / ("trajectory" + suffix + ".csv"), {"t", "state", "baseline", "multirate"});
  for (Eigen::Index k = 0; k < run.y.rows(); ++k)
    traj.Row({run.t[static_cast<size_t>(k)], names[static_cast<size_t>(worst)], base(k, worst),
              run.y(k, worst)});
  ctx.meta[meta_key] = {{"state", names[static_cast<size_t>(worst)]},
                       {"mae", mae[worst]},
                       {"mae_units", mae_units[worst]},
                       {"e_pos_paper", MaxPositionRelativeError(run.y, base)}};
}

}  // namespace

void RunWorstVariableStudy(StudyContext& ctx) {
  RequirePosition(ctx.registry, ctx.config, "worst-variable");
  const auto problem = BuildProblem(ctx.registry, ctx.config);
  StudySettings s(ctx.config, "worst-variable", WorstVariableSettingsKeys());
  const std::string integrator =
      StrategyIntegrator("worst-variable.strategy", s.String("strategy", "forward"));
  const int m = s.Integer("m", 2);
  if (m < 1) throw InputError(fmt::format("worst-variable.m: must be >= 1 (got {})", m));
  const Partition partition = StudyPartition(
      ctx, s.Has("partition") ? std::optional(s.String("partition", "")) : std::nullopt);

  // Every setting read and checked before the references are computed.
  double H = 0;
  std::vector<double> H_set;
  double threshold = 0;
  if (s.Has("H")) {
    H = s.Number("H", 0);
    RequireSampleable("worst-variable.H", H, *problem);
  } else {
    H_set = s.Numbers("H_set", {0.10, 0.05, 0.04, 0.02, 0.01});
    RequireTable2Set("worst-variable.H_set", H_set, *problem);
    threshold = s.Number("threshold", 0.1);
  }
  const double paper_H = s.Number("paper_H", 0.05);
  RequireSampleable("worst-variable.paper_H", paper_H, *problem);
  const double H_min = std::min(paper_H, H > 0 ? H : *std::min_element(H_set.begin(), H_set.end()));
  ctx.config.limits.RequireSteps((problem->t_final() - problem->t0()) / H_min * m,
                                 "(t_final - t0) / worst-variable.H x worst-variable.m");
  if (ctx.check_only) return;

  ctx.progress.Stage("worst-variable", "baseline RK4 h = 0.001");
  const References refs(*problem, /*with_exact=*/false);

  if (H > 0) {
    ctx.meta["H_source"] = "worst-variable.H";
  } else {
    H = TheTable2H(ctx, *problem, refs, {integrator, partition, m, H_set, threshold});
  }
  ctx.meta["settings"] = s.resolved();
  ctx.meta["configuration"] = {{"integrator", integrator}, {"H", H}, {"m", m},
                               {"partition", partition.name}, {"scenario", ctx.config.scenario}};

  ctx.progress.Stage("worst-variable", fmt::format("{} H = {} m = {}", integrator, H, m));
  const RunResult run = problem->Simulate(MultirateOptions(integrator, H, m), partition, H);
  if (!run.status.ok)
    throw std::runtime_error(fmt::format("the multirate run failed: {}",
                                         run.status.Describe(problem->state_names())));
  WriteWorstVariable(ctx, *problem, run, refs.Paper(H));
  if (std::abs(paper_H - H) <= 1e-12 * paper_H) {
    ctx.meta["paper_H"] = ctx.meta["worst"];
    ctx.meta["paper_H"]["H"] = H;
    return;
  }
  ctx.progress.Stage("worst-variable", fmt::format("{} at the paper's H = {} m = {}", integrator, paper_H, m));
  const RunResult at_paper = problem->Simulate(MultirateOptions(integrator, paper_H, m), partition, paper_H);
  if (!at_paper.status.ok) {
    ctx.meta["paper_H"] = {{"H", paper_H}, {"status", at_paper.status.Describe(problem->state_names())}};
    return;
  }
  WriteWorstVariable(ctx, *problem, at_paper, refs.Paper(paper_H), "_paper_H", "paper_H");
  ctx.meta["paper_H"]["H"] = paper_H;
}

}  // namespace quadmr
