// `quadmr advise` and quadmr::Advise (SPEC 4.10): a user's model registered in the
// program, the answer at equal accuracy from SPEC 3's rule, the budget, the files, and
// the CLI's bad input (one line, exit 2).

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "evaluation/metrics.h"
#include "evaluation/references.h"
#include "simulation/config.h"
#include "studies/advise.h"
#include "studies/study.h"
#include "test_util.h"

namespace quadmr {
namespace {

using testing::ReadCsv;
using testing::RunCli;
using testing::TempDir;

// A user's model: a fast damped oscillator driving a slow lag (no position states).
class DrivenLag final : public OdeSystem<3> {
 public:
  void Evaluate(double, const State& y, const ComponentSet& which, State& dydt) const override {
    if (which.has(0)) dydt[0] = y[1];
    if (which.has(1)) dydt[1] = -100 * y[0] - 2 * y[1];
    if (which.has(2)) dydt[2] = (y[0] - y[2]) / 2;
  }
  void EvaluateJacobian(double, const State&, Jacobian& jac) const override {
    jac << 0, 1, 0, -100, -2, 0, 0.5, 0, -0.5;
  }
};

ModelInfo DrivenLagModel() {
  ModelInfo m;
  m.name = "driven-lag";
  m.description = "damped oscillator driving a slow lag (a user's model)";
  m.state_names = {"x", "v", "w"};
  m.partitions = {{"none", {}}, {"oscillator", {"x", "v"}}};
  m.default_partition = "oscillator";
  m.scenarios = {{"kick", "from x = 1 at rest, t in [0, 2]", 0.0, 2.0, 0.01, {{"x", 1.0}}, {}}};
  m.default_scenario = "kick";
  m.build = [](const ProblemSpec& s) -> std::unique_ptr<Problem> {
    return std::make_unique<TypedProblem<3>>("driven-lag", std::vector<std::string>{"x", "v", "w"},
                                             std::make_shared<DrivenLag>(), Vector<3>(s.y0), s.t0,
                                             s.t_final, s.output_dt);
  };
  return m;
}

// SPEC 3's cost to reach error <= `target`, written out here from a line's own points
// (not through comparison/): the lower envelope of its ok runs (by increasing cost, each
// more accurate than every cheaper one), the cheapest envelope run with error <= target
// and the envelope run just cheaper, interpolated log-log (log cost linear in log error);
// that run's own cost when no cheaper envelope run exists.  nan: not reached.
double OwnCostToReach(const std::vector<SweepMeasurement>& points, double target, bool e_pos,
                      double per_unit) {
  std::vector<std::pair<double, double>> runs;  // (cost, error)
  for (const auto& p : points) {
    const double e = e_pos ? p.e_pos : p.error;
    if (p.status == "ok" && std::isfinite(e) && e > 0)
      runs.emplace_back(static_cast<double>(p.stats.rhs_components()) / per_unit, e);
  }
  std::sort(runs.begin(), runs.end());
  std::vector<std::pair<double, double>> envelope;
  for (const auto& r : runs)
    if (envelope.empty() || r.second < envelope.back().second) envelope.push_back(r);
  for (size_t k = 0; k < envelope.size(); ++k) {
    if (envelope[k].second > target) continue;
    if (k == 0) return envelope[k].first;
    const auto [c0, e0] = envelope[k - 1];
    const auto [c1, e1] = envelope[k];
    const double s = (std::log(target) - std::log(e0)) / (std::log(e1) - std::log(e0));
    return std::exp(std::log(c0) + s * (std::log(c1) - std::log(c0)));
  }
  return std::nan("");
}

TEST(Advise, AUsersModelGetsTheCheapestIntegratorAtEqualAccuracyWithItsInterval) {
  Registry registry = Registry::BuiltIn();
  registry.AddModel(DrivenLagModel());
  TempDir dir;
  AdviseOptions o;
  o.model = "driven-lag";
  o.error = 1e-3;
  o.budget_s = 10;
  o.out_dir = dir.path();
  o.quiet = true;
  const Advice a = Advise(registry, o);
  EXPECT_EQ(a.metric, "global");  // no position states
  const AdviceLine* best = a.best();
  ASSERT_NE(best, nullptr) << a.answer;
  EXPECT_NE(a.answer.find("use " + best->label), std::string::npos) << a.answer;
  // Its cost is interpolated between two of its own points bracketing the target and
  // lies in its interval; every other reached line costs at least as much (median).
  // (Or, when the cheapest in wall time is a line whose first adequate run is already
  // more accurate than the target, that run's own cost: which line is cheapest in wall
  // time can change with the machine's load.)
  EXPECT_TRUE(best->ranked.line.basis == kBasisInterpolated || best->ranked.line.basis == kBasisRun)
      << best->ranked.line.basis;
  EXPECT_LE(best->ranked.line.cost.low, best->ranked.line.cost.value);
  EXPECT_GE(best->ranked.line.cost.high, best->ranked.line.cost.value);
  bool multirate_line = false, reached_other = false;
  for (const auto& l : a.lines) {
    multirate_line = multirate_line || (l.multirate && l.partition == "oscillator");
    if (&l == best || !l.ranked.line.reached) continue;
    reached_other = true;
    EXPECT_GE(l.ranked.line.cost.value, best->ranked.line.cost.value);
    EXPECT_TRUE(l.ranked.verdict == "tie" || l.ranked.verdict == "slower") << l.ranked.verdict;
  }
  EXPECT_TRUE(multirate_line);  // multirate integrators on the model's partition, by traits
  EXPECT_TRUE(reached_other);
  // The verdict follows the rule: a winner only with the factor interval above 1.1.
  if (best->ranked.verdict == "winner" && std::isfinite(best->ranked.factor.value)) {
    EXPECT_GT(best->ranked.factor.low, 1.1);
  }
  EXPECT_GE(a.timed_runs, 5);
  // The files: one row per line, and meta.json like every study.
  const auto csv = ReadCsv((dir.path() / "advise" / "advice.csv").string());
  EXPECT_EQ(csv.rows.size(), a.lines.size());
  EXPECT_EQ(csv.rows.front()[static_cast<size_t>(csv.column("rank"))], "1");
  std::ifstream in(dir.path() / "advise" / "meta.json");
  const nlohmann::json meta = nlohmann::json::parse(in);
  EXPECT_EQ(meta["status"], "ok");
  EXPECT_EQ(meta["settings"]["answer"], a.answer);

  // Issue 32 item 2: the verdict in full-RHS equivalents as well.  Each line's cost at the
  // target in that measure is SPEC 3's, recomputed here from its own swept points
  // (components / the dimension 3), and esdirk's factor over every line is the ratio of
  // the two so computed; the CSV carries the same numbers and the answer says them.
  EXPECT_EQ(a.dim, 3);
  const AdviceLine* esdirk = nullptr;
  for (const auto& l : a.lines)
    if (l.method == "esdirk") esdirk = &l;
  ASSERT_NE(esdirk, nullptr);
  ASSERT_TRUE(esdirk->ranked_rhs.line.reached) << esdirk->note;
  const double esdirk_rhs = OwnCostToReach(esdirk->swept, o.error, false, 3);
  EXPECT_NEAR(esdirk->ranked_rhs.line.cost.value, esdirk_rhs, 1e-9 * esdirk_rhs);
  int compared = 0;
  for (const auto& l : a.lines) {
    const double own = OwnCostToReach(l.swept, o.error, false, 3);
    EXPECT_EQ(l.ranked_rhs.line.reached, std::isfinite(own)) << l.label;
    if (!std::isfinite(own)) continue;
    EXPECT_NEAR(l.ranked_rhs.line.cost.value, own, 1e-9 * own) << l.label;
    const Factor f = FactorOverSameCodeBaseline(a, l, /*rhs=*/true);
    EXPECT_NEAR(f.value, esdirk_rhs / own, 1e-9 * esdirk_rhs / own) << l.label;
    compared += &l != esdirk;
  }
  EXPECT_GE(compared, 3);
  ASSERT_NE(a.best_in_rhs(), nullptr);
  for (const auto& l : a.lines) {
    if (l.ranked_rhs.line.reached) {
      EXPECT_GE(l.ranked_rhs.line.cost.value, a.best_in_rhs()->ranked_rhs.line.cost.value);
    }
  }
  const size_t rank_column = static_cast<size_t>(csv.column("rhs_factor_over_esdirk"));
  const double csv_factor = std::stod(csv.rows.front()[rank_column]);
  EXPECT_NEAR(csv_factor, FactorOverSameCodeBaseline(a, *best, true).value, 1e-6 * csv_factor);
  EXPECT_NEAR(std::stod(csv.rows.front()[static_cast<size_t>(csv.column("rhs_equivalents"))]),
              best->ranked_rhs.line.cost.value, 1e-6 * best->ranked_rhs.line.cost.value);
  EXPECT_NE(a.answer.find("In full-RHS equivalents (RHS components / 3"), std::string::npos)
      << a.answer;
  // The verdict against esdirk is the multirate line's (a loss when esdirk is cheaper),
  // never a loss named for esdirk, the side that won.
  EXPECT_EQ(a.answer.find("for esdirk."), std::string::npos) << a.answer;
  if (best->confirmed.status == "confirmed" || best->confirmed.status == "fallback") {
    EXPECT_GT(best->confirmed.rhs_equivalents, 0);
  }
}

TEST(AdviseCli, QuadrotorRotorsEndsWithinAShortBudgetWithARecommendation) {
  TempDir dir;
  const auto r = RunCli("advise --model quadrotor-rotors --error 1e-3 --budget 8 --out " +
                        dir.path().string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("quadrotor-rotors at e_pos = 0.001: use "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("[advise] sweep round 1"), std::string::npos) << r.output;  // progress
  std::ifstream in(dir.path() / "advise" / "meta.json");
  const nlohmann::json meta = nlohmann::json::parse(in);
  EXPECT_EQ(meta["status"], "ok");
  // The budget bounds the plan (a point predicted past it is not started); the slack is
  // for one point already running on a loaded machine.
  EXPECT_LT(meta["settings"]["elapsed_s"].get<double>(), 8 + 5.0);
  const auto csv = ReadCsv((dir.path() / "advise" / "advice.csv").string());
  ASSERT_FALSE(csv.rows.empty());
  // Every row by SPEC 3's rule, the cost to reach error <= the target: a reached line's
  // cost is interpolated or a run's own (then that run's error is <= the target); a line is
  // not reached only when no run is that accurate (or the runs that are have no cost, or
  // were not run); rank 1 is the cheapest reached line, and a line reached at a run more
  // accurate than the target is ranked like any other: never "not reached", never a loss
  // to a dearer line.
  const auto cell = [&](const std::vector<std::string>& row, const char* c) {
    return row[static_cast<size_t>(csv.column(c))];
  };
  const std::string first = cell(csv.rows.front(), "basis");
  EXPECT_TRUE(first == kBasisInterpolated || first == kBasisRun) << first;
  const double best = std::stod(cell(csv.rows.front(), "cost"));
  EXPECT_EQ(cell(csv.rows.front(), "rank"), "1");
  int previous_rank = 0;
  for (const auto& row : csv.rows) {
    const std::string basis = cell(row, "basis"), verdict = cell(row, "verdict");
    EXPECT_TRUE(basis == kBasisInterpolated || basis == kBasisRun || basis == "not reached" ||
                basis == "not run") << basis;
    if (basis == "not reached" || basis == "not run") {
      EXPECT_EQ(verdict, "not reached");
      EXPECT_TRUE(cell(row, "rank").empty());
      const std::string kind = cell(row, "not_reached_kind");
      EXPECT_TRUE(kind.empty() || kind == kMissNeverAccurate || kind == kMissNoPoints) << kind;
      EXPECT_TRUE(cell(row, "loosest_error").empty() || cell(row, "loosest_error") == "nan");
      continue;
    }
    const int rank = std::stoi(cell(row, "rank"));
    EXPECT_EQ(rank, previous_rank + 1) << cell(row, "method");  // ranked by cost, none skipped
    previous_rank = rank;
    const double cost = std::stod(cell(row, "cost"));
    EXPECT_GE(cost, best);
    EXPECT_TRUE(verdict == "winner" || verdict == "tie" || verdict == "slower") << verdict;
    if (rank > 1) {
      // "slower" only beyond the tie rule: its factor over rank 1.
      EXPECT_NEAR(std::stod(cell(row, "factor")), cost / best, 1e-9 * cost / best);
    }
    if (!cell(row, "loosest_error").empty() && cell(row, "loosest_error") != "nan") {
      // Reached at a run more accurate than the target: that run's cost is the line's.
      EXPECT_EQ(basis, kBasisRun);
      EXPECT_LT(std::stod(cell(row, "loosest_error")), 1e-3) << cell(row, "method");
      EXPECT_EQ(std::stod(cell(row, "loosest_cost")), cost);
    }
    if (std::isfinite(std::stod(cell(row, "dominance_factor")))) {
      EXPECT_EQ(rank, 1);
      EXPECT_EQ(verdict, "winner");
      EXPECT_EQ(basis, kBasisRun);
    }
  }
  // mri-adaptive's higher-order couplings are lines of their own (issue 33 item 4), on
  // the rotor partitions, beside its default line.
  for (const char* label : {"mri-adaptive/MERK43/dirk", "mri-adaptive/IMEX_MRI_SR32/dirk"}) {
    int rows = 0;
    for (const auto& row : csv.rows) rows += cell(row, "method") == label;
    EXPECT_GE(rows, 1) << label << " is no line of the advice";
  }
}

TEST(AdviseCli, ATightTargetOnATinyBudgetStopsCleanlyAndSaysWhatWasNotRun) {
  TempDir dir;
  const auto r = RunCli("advise --model quadrotor-rotors --error 1e-7 --budget 2 --out " +
                        dir.path().string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto csv = ReadCsv((dir.path() / "advise" / "advice.csv").string());
  int stopped = 0;
  for (const auto& row : csv.rows)
    stopped += row[static_cast<size_t>(csv.column("note"))].find("past the budget") != std::string::npos;
  EXPECT_GT(stopped, 0);
}

TEST(AdviseCli, KprsRecommendationIsRunnableAsPrintedAndItsCommandGivesTheConfirmedError) {
  // Issue 32, item 6: the advice is a setting runnable as printed (a step that divides
  // output_dt, SPEC 6.2, or a tolerance), run once more by advise; the printed command,
  // run as a user would paste it, gives the confirmed error to rounding.
  TempDir dir;
  const auto r = RunCli("advise --model kpr --error 1e-3 --budget 6 --set t_final=1 --out " +
                        dir.path().string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto csv = ReadCsv((dir.path() / "advise" / "advice.csv").string());
  ASSERT_FALSE(csv.rows.empty());
  const auto& best = csv.rows.front();
  const auto cell = [&](const char* c) { return best[static_cast<size_t>(csv.column(c))]; };
  ASSERT_EQ(cell("rank"), "1") << r.output;
  const std::string status = cell("confirmed_status");
  ASSERT_TRUE(status == "confirmed" || status == "fallback") << status << ": " << cell("confirmed_note");
  const double error = std::stod(cell("confirmed_error"));
  EXPECT_LE(error, 1e-3);  // confirmed or fallen back: a measured run that reaches the target
  EXPECT_GT(std::stod(cell("confirmed_cost")), 0);
  // The command is printed in the answer and in advice.csv, the same.
  const std::string command = cell("command");
  // Its output grid: advise's (meta.json), or the step's own mesh for a step beyond it.
  std::ifstream in(dir.path() / "advise" / "meta.json");
  const nlohmann::json meta = nlohmann::json::parse(in);
  const double grid = meta["settings"]["output_dt"].get<double>();
  const size_t at = command.find("--set output_dt=");
  ASSERT_NE(at, std::string::npos) << command;
  const double output_dt = std::stod(command.substr(at + 16));
  const double value = std::stod(cell("confirmed_parameter"));
  if (cell("parameter_name") != "rtol") {
    const double n = output_dt / value;
    EXPECT_NEAR(n, std::round(n), 1e-9) << "h = " << value << ", output_dt = " << output_dt;
    EXPECT_TRUE(output_dt == grid || output_dt == value) << command;
  }
  // The other rows carry no confirmation (one recommendation).
  for (size_t i = 1; i < csv.rows.size(); ++i)
    EXPECT_TRUE(csv.rows[i][static_cast<size_t>(csv.column("command"))].empty());
  ASSERT_TRUE(command.starts_with("quadmr simulate ")) << command;
  EXPECT_NE(r.output.find("Run it: " + command), std::string::npos) << r.output;
  const std::string tail = " --out advice_run.csv";
  ASSERT_TRUE(command.ends_with(tail)) << command;
  const std::string out = (dir.path() / "advice_run.csv").string();
  const auto run = RunCli(command.substr(std::string("quadmr ").size(),
                                         command.size() - tail.size() - 7) + " --out " + out);
  ASSERT_EQ(run.exit_code, 0) << command << "\n" << run.output;
  // Its error against CVODE at 1e-12 on the same grid (the metric advise used: kpr has
  // no position states, so the global state error).
  EXPECT_EQ(cell("metric"), "global");
  const auto traj = ReadCsv(out);
  const Registry registry = Registry::BuiltIn();
  const Config config = ParseStudyConfig(
      registry, LoadConfigTable(std::nullopt, {"model=kpr", "t_final=1"}));
  const auto problem = BuildProblem(registry, config);
  const RunResult ref = ExactReference(*problem, output_dt);
  ASSERT_TRUE(ref.status.ok);
  ASSERT_EQ(traj.rows.size(), static_cast<size_t>(ref.y.rows()));
  Eigen::MatrixXd y(ref.y.rows(), ref.y.cols());
  for (Eigen::Index i = 0; i < y.rows(); ++i)
    for (Eigen::Index j = 0; j < y.cols(); ++j)
      y(i, j) = std::stod(traj.rows[static_cast<size_t>(i)][static_cast<size_t>(j + 1)]);
  EXPECT_NEAR(GlobalStateError(y, ref.y), error, 1e-9 * error + 1e-15) << command;
}

TEST(AdviseCli, BadInputIsOneLineNamingTheFieldWithExitTwo) {
  for (const auto& [args, field] : std::vector<std::pair<std::string, std::string>>{
           {"--model nope --error 1e-3", "nope"},
           {"--model quadrotor --error -1", "--error"},
           {"--model quadrotor --error 1e-3 --metric foo", "e_pos, global"},
           {"--model linear2 --error 1e-3 --metric e_pos", "--metric"},
           {"--model quadrotor --error 1e-3 --budget 0", "--budget"}}) {
    TempDir dir;
    const auto r = RunCli("advise " + args + " --out " + dir.path().string());
    EXPECT_EQ(r.exit_code, 2) << args << ": " << r.output;
    EXPECT_NE(r.output.find(field), std::string::npos) << args << ": " << r.output;
    EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << args << ": " << r.output;
    EXPECT_FALSE(std::filesystem::exists(dir.path() / "advise")) << args;
  }
  const auto help = RunCli("advise --help");
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_NE(help.output.find("--budget"), std::string::npos);
}

TEST(AdviseStudy, StudyAdviseReadsItsTableAndNamesItsSettingsInErrors) {
  TempDir dir;
  const auto r = RunCli("study advise --quick --set advise.model=linear2 --set advise.error=1e-4 "
                        "--set advise.budget=3 --out " + dir.path().string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto csv = ReadCsv((dir.path() / "advise" / "advice.csv").string());
  ASSERT_FALSE(csv.rows.empty());
  EXPECT_EQ(csv.rows.front()[static_cast<size_t>(csv.column("model"))], "linear2");
  EXPECT_EQ(csv.rows.front()[static_cast<size_t>(csv.column("metric"))], "global");
  const auto bad = RunCli("study advise --set advise.metric=foo --out " + dir.path().string());
  EXPECT_EQ(bad.exit_code, 2) << bad.output;
  EXPECT_NE(bad.output.find("advise.metric: unknown value 'foo' (valid: e_pos, global)"),
            std::string::npos) << bad.output;
}

}  // namespace
}  // namespace quadmr
