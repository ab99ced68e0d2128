// The main job's time budget (issue 35): scripts/main-job-budget.toml holds, per study
// of `quadmr study all`, its budget (the full run's wall time, README "What the main job
// runs") and the estimated work the budget was set at.  A change that makes a full run's
// work grow by more than 25 % fails here until the budget file is updated with it (and
// the budget re-measured), so that the main job's time does not creep up unseen.
//
// The estimated work of a study is the largest work product it bounds by
// limits.max_steps before it runs (SPEC 6.5: points x repetitions x span / step, per
// study as its own check states it, e.g. work-precision's "sum over the fixed-step
// points of (t_final - t0) / step x m x (runs + warmup + 1) x scenarios", control's
// "runs x control.t_final / control.vehicle_h"), from the configuration alone: the
// study runs in check-only mode (no run, nothing written), and the product is found by
// bisecting limits.max_steps between a value the check refuses and one it accepts.

#include <gtest/gtest.h>

#include <fmt/format.h>

#include <cmath>
#include <string>
#include <vector>
#include <toml++/toml.h>

#include "core/errors.h"
#include "simulation/config.h"
#include "simulation/registry.h"
#include "studies/studies.h"
#include "test_util.h"

namespace quadmr {
namespace {

std::string BudgetFile() { return testing::SourceDir() + "/scripts/main-job-budget.toml"; }
// Growth the budget absorbs before it must be re-set.
constexpr double kTolerance = 1.25;

// The configuration of `quadmr study all` with --set `sets` (and no file).
Config MainJobConfig(const Registry& registry, std::vector<std::string> sets) {
  return ParseStudyConfig(registry, LoadConfigTable(std::nullopt, sets));
}

// Does the full run's check (not --quick) refuse at limits.max_steps = max_steps?  Set
// as `--set limits.max_steps=...` is: a study that builds its own configurations from
// the table (crossover's per tau_m) sees it too.
bool Refused(const Registry& registry, std::vector<std::string> sets, const StudyInfo& study,
             double max_steps) {
  sets.push_back(fmt::format("limits.max_steps={:.17g}", max_steps));
  const Config config = MainJobConfig(registry, sets);
  Progress quiet(/*quiet=*/true);
  StudyContext ctx{registry, config, {}, {}, /*quick=*/false, quiet};
  ctx.check_only = true;
  // (a part skipped past the bound, as stability's mr-euler part, counts as refused)
  ctx.refuse_skipped_parts = true;
  try {
    study.run(ctx);
    return false;
  } catch (const InputError& e) {
    // Only the step bound may refuse; any other refusal is a broken default config.
    if (std::string(e.what()).find("limits.max_steps") == std::string::npos) throw;
    return true;
  }
}

// The largest product the study bounds, to 0.5 % (geometric bisection between 1 step and
// 1e15); 0 when it bounds none.
double EstimatedWork(const Registry& registry, const std::vector<std::string>& sets,
                     const StudyInfo& study) {
  double lo = 1.0, hi = 1e15;
  if (Refused(registry, sets, study, hi)) return INFINITY;
  if (!Refused(registry, sets, study, lo)) return 0.0;
  while (hi / lo > 1.005) {
    const double mid = std::sqrt(lo * hi);
    (Refused(registry, sets, study, mid) ? lo : hi) = mid;
  }
  return hi;
}

TEST(MainJobBudget, EveryStudysEstimatedWorkIsWithin25PercentOfItsBudgetedWork) {
  const toml::table budget = toml::parse_file(BudgetFile());
  const Registry registry = Registry::BuiltIn();
  const Config config = MainJobConfig(registry, {});
  for (const StudyInfo& study : StudyCatalog()) {
    SCOPED_TRACE(study.name);
    const toml::table* entry = budget[study.name].as_table();
    const double work = EstimatedWork(registry, {}, study);
    // The full run passes its own default limits.
    EXPECT_LE(work, config.limits.max_steps);
    if (entry == nullptr) {
      ADD_FAILURE() << BudgetFile() << " has no [" << study.name
                    << "]: give the study a budget (budget_s, measured) and work = " << work;
      continue;
    }
    const auto budget_s = (*entry)["budget_s"].value<double>();
    const auto budgeted = (*entry)["work"].value<double>();
    if (!budget_s || !(*budget_s > 0) || !budgeted || !(*budgeted >= 0)) {
      ADD_FAILURE() << "[" << study.name << "]: budget_s must be a number > 0 and work one >= 0"
                    << " (estimated now: " << work << ")";
      continue;
    }
    EXPECT_LE(work, kTolerance * *budgeted)
        << study.name << ": a full run's estimated work is " << work << " steps, "
        << (*budgeted > 0 ? 100.0 * (work / *budgeted - 1.0) : INFINITY)
        << " % above the " << *budgeted << " its budget of " << *budget_s
        << " s was set at (" << BudgetFile()
        << "): time the full run, then update budget_s, work and README's main-job table";
    // A budget far above the work is one nobody re-set: it would hide the next growth.
    EXPECT_GE(work, *budgeted / kTolerance)
        << study.name << ": estimated work " << work << " steps is well below the budgeted "
        << *budgeted << ": update work (and budget_s) in " << BudgetFile();
  }
}

// The estimate moves with the configuration: more seeds, more work, in proportion.
TEST(MainJobBudget, EstimatedWorkGrowsWithTheStudysRepetitions) {
  const Registry registry = Registry::BuiltIn();
  const std::vector<std::string> more = {"control.seeds=60", "control.predictor_seeds=40",
                                          "control.cost_seeds=12"};
  const StudyInfo* control = nullptr;
  for (const StudyInfo& s : StudyCatalog())
    if (s.name == "control") control = &s;
  ASSERT_NE(control, nullptr);
  const double w1 = EstimatedWork(registry, {}, *control);
  const double w2 = EstimatedWork(registry, more, *control);
  EXPECT_NEAR(w2 / w1, 2.0, 0.02) << w1 << " -> " << w2;
}

}  // namespace
}  // namespace quadmr
