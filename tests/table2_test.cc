// Study `table2` as a user checks it: the --quick run writes the SPEC 6.3 files, the
// H of each strategy's four cases is the one search.csv marks, and e_pos recomputed
// from two `quadmr simulate` runs (the multirate run on its own mesh, RK4 at h = 0.001
// on the same mesh) equals the table's.  The wide set's fill 0.11 ... 0.19 is searched,
// and the single-rate rows are the largest step of their grid within the case's error.

#include <gtest/gtest.h>

#include <fmt/format.h>
#include <cmath>
#include <map>
#include <set>

#include "evaluation/metrics.h"
#include "output/study_common.h"
#include "test_util.h"

namespace quadmr {
namespace {

using testing::Csv;
using testing::ReadCsv;
using testing::RunCli;
using testing::TempDir;

class Table2Quick : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir;
    const auto r = RunCli("study table2 --quick --out " + dir_->path().string());
    ASSERT_EQ(r.exit_code, 0) << r.output;
    table_ = ReadCsv(dir_->file("table2/table2.csv"));
    search_ = ReadCsv(dir_->file("table2/search.csv"));
    single_ = ReadCsv(dir_->file("table2/single_rate.csv"));
  }
  static void TearDownTestSuite() { delete dir_; }

  // Positions of a `quadmr simulate` run written at output_dt = H.
  static Eigen::MatrixXd Simulate(const std::string& sets, double H) {
    const std::string out = dir_->file("sim.csv");
    const auto r = RunCli(fmt::format("simulate {} --set output_dt={} --out {}", sets,
                                      FormatNumber(H), out));
    EXPECT_EQ(r.exit_code, 0) << r.output;
    const Eigen::MatrixXd all = ReadCsv(out).numbers();
    return all.rightCols(all.cols() - 1);  // drop t
  }

  static TempDir* dir_;
  static Csv table_, search_, single_;
};
TempDir* Table2Quick::dir_ = nullptr;
Csv Table2Quick::table_, Table2Quick::search_, Table2Quick::single_;

TEST_F(Table2Quick, WritesTwelveRowsWithTheSpecColumnsThenMedianAndMin) {
  const std::vector<std::string> header = {"strategy", "H", "m", "e_pos_paper", "e_pos_exact",
                                           "time_us_mean", "time_us_std", "runs", "rhs_slow",
                                           "rhs_fast", "time_us_median", "time_us_min",
                                           "t_final",
                                           // appended: the cost beyond wall time
                                           "rhs_full_equivalents", "jacobian_evals",
                                           "linear_setups", "linear_solves", "steps",
                                           "rejected_steps", "overhead_us_per_step",
                                           "rhs_time_us"};
  EXPECT_EQ(table_.header, header);
  ASSERT_EQ(table_.rows.size(), 12u);
  // The appended counts agree with the old columns: RHS equivalents = (slow + fast
  // components) / 12 states, and a macro step per H over the case's span.
  for (const auto& row : table_.rows) {
    const auto at = [&](const char* c) { return std::stod(row[static_cast<size_t>(table_.column(c))]); };
    EXPECT_DOUBLE_EQ(at("rhs_full_equivalents"), (at("rhs_slow") + at("rhs_fast")) / 12);
    EXPECT_NEAR(at("steps"), std::round(at("t_final") / at("H")), 1.0);
    EXPECT_GT(at("rhs_time_us"), 0.0);
  }
  for (const auto& row : table_.rows) {
    EXPECT_EQ(row[7], "2") << "--quick times 2 runs";
    // Of two runs the median is their mean, and the minimum is at most it.
    EXPECT_NEAR(std::stod(row[10]), std::stod(row[5]), 1e-9 * std::stod(row[5]));
    EXPECT_LE(std::stod(row[11]), std::stod(row[10]));
  }
  EXPECT_TRUE(std::filesystem::exists(dir_->file("table2/table2_wide.csv")));
  EXPECT_TRUE(std::filesystem::exists(dir_->file("table2/meta.json")));
  for (const char* col : {"strategy", "set", "H", "m", "e_pos", "chosen", "status"})
    EXPECT_GE(search_.column(col), 0) << col;
}

TEST_F(Table2Quick, FourCasesUseTheHSearchMarksForEachStrategyAndSet) {
  const int strategy = search_.column("strategy"), set = search_.column("set"),
            H = search_.column("H"), chosen = search_.column("chosen"),
            e_pos = search_.column("e_pos"), status = search_.column("status");
  std::map<std::string, double> chosen_paper;
  std::map<std::pair<std::string, std::string>, int> marks;
  std::map<std::pair<std::string, std::string>, double> largest_passing;
  for (const auto& row : search_.rows) {
    const auto key = std::make_pair(row[strategy], row[set]);
    const double h = std::stod(row[H]);
    if (row[status] == "ok" && std::stod(row[e_pos]) < 0.1)
      largest_passing[key] = std::max(largest_passing[key], h);
    if (row[chosen] != "1") continue;
    ++marks[key];
    if (row[set] == "paper") chosen_paper[row[strategy]] = h;
  }
  for (const auto& [key, n] : marks) EXPECT_EQ(n, 1) << key.first << " " << key.second;
  EXPECT_EQ(marks.size(), 6u);  // 3 strategies x {paper, wide}
  for (const auto& [strategy_name, h] : chosen_paper) {
    if (largest_passing.count({strategy_name, "paper"})) {
      EXPECT_EQ(h, (largest_passing[{strategy_name, "paper"}])) << strategy_name;
    }
  }
  // The wide set's chosen H is its largest passing one too.
  for (const auto& row : search_.rows) {
    const auto key = std::make_pair(row[strategy], std::string("wide"));
    if (row[set] == "wide" && row[chosen] == "1" && largest_passing.count(key)) {
      EXPECT_EQ(std::stod(row[H]), largest_passing[key]) << row[strategy];
    }
  }

  // Rows come in blocks of four per strategy: (H, 2), (H, 4), (H/2, 2), (H/2, 4).
  for (size_t b = 0; b < 3; ++b) {
    const auto& first = table_.rows[4 * b];
    ASSERT_TRUE(chosen_paper.count(first[0])) << first[0];
    const double h = chosen_paper[first[0]];
    const double expect_H[] = {h, h, h / 2, h / 2};
    const char* expect_m[] = {"2", "4", "2", "4"};
    for (size_t i = 0; i < 4; ++i) {
      EXPECT_EQ(table_.rows[4 * b + i][0], first[0]);
      EXPECT_EQ(std::stod(table_.rows[4 * b + i][1]), expect_H[i]);
      EXPECT_EQ(table_.rows[4 * b + i][2], expect_m[i]);
    }
  }
}

TEST_F(Table2Quick, EPosEqualsTheOneRecomputedFromSimulateRuns) {
  std::map<std::string, Eigen::MatrixXd> rk4_by_H;
  for (const auto& row : table_.rows) {
    const std::string H = row[1];
    const double h = std::stod(H);
    if (!rk4_by_H.count(H))
      rk4_by_H[H] = Simulate("--set integrator.name=rk4 --set integrator.h=0.001", h);
    const Eigen::MatrixXd mr = Simulate(
        fmt::format("--set integrator.name=mr-euler-{} --set integrator.H={} --set integrator.m={}",
                    row[0], H, row[2]),
        h);
    const double e_pos = MaxPositionRelativeError(mr, rk4_by_H[H]);
    EXPECT_NEAR(e_pos, std::stod(row[3]), 1e-12 * std::max(1.0, e_pos))
        << row[0] << " H = " << H << " m = " << row[2];
  }
}

TEST_F(Table2Quick, TheWideSetFillsPointOneOneToPointOneNineAndKeepsFailedRunsWithAReason) {
  const int strategy = search_.column("strategy"), set = search_.column("set"),
            H = search_.column("H"), status = search_.column("status"),
            reason = search_.column("reason");
  EXPECT_EQ(search_.header, (std::vector<std::string>{"strategy", "set", "H", "m", "e_pos",
                                                      "e_pos_exact", "chosen", "status",
                                                      "reason"}));
  std::map<std::string, std::set<long>> fill;  // strategy -> H in ms
  for (const auto& row : search_.rows) {
    if (row[set] != "wide") continue;
    EXPECT_TRUE(row[status] == "ok" || row[status] == "failed") << row[status];
    if (row[status] == "failed") {
      EXPECT_FALSE(row[reason].empty()) << row[H];
    }
    const long ms = std::lround(1000 * std::stod(row[H]));
    if (ms >= 110 && ms <= 190) fill[row[strategy]].insert(ms);
  }
  ASSERT_EQ(fill.size(), 3u);
  for (const auto& [name, hs] : fill)
    EXPECT_EQ(hs, (std::set<long>{110, 120, 130, 140, 150, 160, 170, 180, 190})) << name;
  // A fill H does not divide 5 s: its cases ran to the last whole macro step.
  const auto wide = ReadCsv(dir_->file("table2/table2_wide.csv"));
  ASSERT_EQ(wide.rows.size(), 12u);
  for (const auto& row : wide.rows) {
    const double h = std::stod(row[1]), t_final = std::stod(row[12]);
    EXPECT_LE(t_final, 5.0);
    EXPECT_GT(t_final, 5.0 - 2 * h);  // the same full macro steps of the case's largest H
    EXPECT_NEAR(t_final / h, std::round(t_final / h), 1e-9) << h;
  }
}

TEST_F(Table2Quick, SingleRateRowsAreTheLargestStepOfTheirGridWithinTheCaseError) {
  EXPECT_EQ(single_.header,
            (std::vector<std::string>{"case", "strategy", "H", "m", "target_e_pos", "method", "h",
                                      "e_pos_paper", "e_pos_exact", "time_us_median",
                                      "time_us_min", "runs", "rhs_evals", "status",
                                      "rhs_full_equivalents", "jacobian_evals", "linear_setups",
                                      "linear_solves", "steps", "rejected_steps",
                                      "overhead_us_per_step", "rhs_time_us"}));
  ASSERT_EQ(single_.rows.size(), 24u);  // 12 cases x {euler, rk4}
  std::map<std::string, Eigen::MatrixXd> rk4_by_H;
  for (const auto& row : single_.rows) {
    const size_t c = std::stoul(row[0]);
    ASSERT_GE(c, 1u);
    ASSERT_LE(c, 12u);
    const auto& tab = table_.rows[c - 1];
    EXPECT_EQ(row[1], tab[0]);
    EXPECT_EQ(row[2], tab[1]);
    EXPECT_EQ(row[4], tab[3]) << "the target is the case's e_pos_paper";
    ASSERT_EQ(row[13], "ok") << row[5] << " case " << c;
    const double H = std::stod(row[2]), h = std::stod(row[6]), target = std::stod(row[4]);
    EXPECT_LE(std::stod(row[7]), target) << row[5] << " case " << c;
    EXPECT_EQ(row[11], "2") << "the case's repetitions (--quick: 2)";
    if (h >= H * (1 - 1e-12)) {
      // h = H met the target, and the grid went on above H (issue 32 item 4): h is a whole
      // multiple of H (SingleRateGridGoesOnAboveHToTheMethodsLimit checks the rest).
      EXPECT_NEAR(h / H, std::round(h / H), 1e-9) << "H divides h";
      continue;
    }
    const long k = std::lround(H / h);
    EXPECT_NEAR(H / h, static_cast<double>(k), 1e-9) << "h divides H";
    // The next larger step of the grid, H / (k - 1), misses the target.
    if (!rk4_by_H.count(row[2]))
      rk4_by_H[row[2]] = Simulate("--set integrator.name=rk4 --set integrator.h=0.001", H);
    const Eigen::MatrixXd coarser =
        Simulate(fmt::format("--set integrator.name={} --set integrator.h={}",
                             row[5], FormatNumber(H / static_cast<double>(k - 1))),
                 H);
    EXPECT_GT(MaxPositionRelativeError(coarser, rk4_by_H[row[2]]), target)
        << row[5] << " case " << c << " h = " << H / static_cast<double>(k - 1);
  }
}

// single_rate_bracket.csv: beside each matched step h = H / k with k > 1, the next larger step
// H / (k - 1) with an e_pos above the case's, so the two bracket the case's e_pos (SPEC 3).
TEST_F(Table2Quick, SingleRateBracketHoldsTheNextLargerStepAboveTheCaseError) {
  const Csv bracket = ReadCsv(dir_->file("table2/single_rate_bracket.csv"));
  EXPECT_EQ(bracket.header, (std::vector<std::string>{"case", "method", "h", "e_pos_paper",
                                                      "time_us_median", "time_us_min", "runs",
                                                      "status"}));
  std::map<std::pair<std::string, std::string>, std::vector<std::string>> by_case;
  for (const auto& row : bracket.rows) by_case[{row[0], row[1]}] = row;
  // Above H (h >= H): the bracket is the extension's smallest ok step above h that misses.
  const Csv extension = ReadCsv(dir_->file("table2/single_rate_extension.csv"));
  size_t expected = 0;
  for (const auto& row : single_.rows) {
    const double H = std::stod(row[2]), h = std::stod(row[6]), target = std::stod(row[4]);
    const auto it = by_case.find({row[0], row[5]});
    double coarser = std::nan("");
    if (h >= H * (1 - 1e-12)) {
      for (const auto& e : extension.rows)
        if (e[0] == row[0] && e[1] == row[5] && e[6] == "ok" && std::stod(e[4]) > h &&
            std::stod(e[5]) > target && !(std::stod(e[4]) >= coarser))
          coarser = std::stod(e[4]);
      if (!std::isfinite(coarser)) {
        EXPECT_EQ(it, by_case.end()) << "no looser ok step misses the target, case " << row[0];
        continue;
      }
    } else {
      coarser = H / static_cast<double>(std::lround(H / h) - 1);
    }
    ++expected;
    ASSERT_NE(it, by_case.end()) << row[5] << " case " << row[0];
    const auto& b = it->second;
    EXPECT_NEAR(std::stod(b[2]), coarser, 1e-12) << row[5] << " case " << row[0];
    ASSERT_EQ(b[7], "ok");
    EXPECT_GT(std::stod(b[3]), target) << "above the case's e_pos";
    EXPECT_GT(std::stod(b[4]), 0.0);
    EXPECT_EQ(b[6], row[11]) << "timed with the case's repetitions";
  }
  EXPECT_EQ(bracket.rows.size(), expected);
}

// Issue 32 item 4, every sweep to its limit: where h = H already meets a case's e_pos, the
// single-rate grid goes on above H, h = j H (j dividing the span's macro steps, each run
// on its own mesh n h) until a run fails or blows up.  rk4 on the quadrotor: h = 0.1
// meets the H = 0.05 cases' e_pos (about 1 %) and becomes their matched step, h = 0.2 is
// stable and misses (e_pos 3.9 %), h = 0.5 fails (beyond the stability limit).
TEST_F(Table2Quick, SingleRateGridGoesOnAboveHToTheMethodsLimit) {
  const Csv ext = ReadCsv(dir_->file("table2/single_rate_extension.csv"));
  EXPECT_EQ(ext.header, (std::vector<std::string>{"case", "method", "H", "target_e_pos", "h",
                                                   "e_pos_paper", "status", "meets_target",
                                                   "matched", "reason"}));
  ASSERT_FALSE(ext.rows.empty());
  std::map<std::pair<std::string, std::string>, std::vector<std::vector<std::string>>> lines;
  for (const auto& row : ext.rows) lines[{row[0], row[1]}].push_back(row);
  int ends_failed = 0, matched_above_H = 0;
  for (const auto& [key, rows] : lines) {
    const std::vector<std::string>* single = nullptr;
    for (const auto& s : single_.rows)
      if (s[0] == key.first && s[5] == key.second) single = &s;
    ASSERT_NE(single, nullptr);
    const double H = std::stod((*single)[2]), h = std::stod((*single)[6]);
    const double span = std::stod(table_.rows[std::stoul(key.first) - 1][
        static_cast<size_t>(table_.column("t_final"))]);  // t0 = 0
    double previous = H;
    int matched = 0;
    for (const auto& r : rows) {
      const double step = std::stod(r[4]);
      EXPECT_GT(step, previous) << "looser, step by step";
      EXPECT_NEAR(step / H, std::round(step / H), 1e-9) << "a whole multiple of H";
      EXPECT_NEAR(span / step, std::round(span / step), 1e-9) << "dividing the span";
      previous = step;
      if (r[8] == "1") {
        ++matched;
        EXPECT_DOUBLE_EQ(step, h);
        EXPECT_DOUBLE_EQ(std::stod(r[5]), std::stod((*single)[7]));
      }
      if (r[6] == "ok") {
        EXPECT_EQ(r[7], std::stod(r[5]) <= std::stod(r[3]) ? "1" : "0");
      }
    }
    EXPECT_EQ(matched, h > H * (1 + 1e-12) ? 1 : 0) << key.first << " " << key.second;
    matched_above_H += matched;
    // The last point failed (with the run's reason) or blew up, else the rounds ran out.
    const auto& last = rows.back();
    if (last[6] == "failed") {
      ++ends_failed;
      EXPECT_NE(last[9].find("failed at t = "), std::string::npos) << last[9];
    } else {
      EXPECT_TRUE(std::stod(last[5]) >= 1 || rows.size() == 8u) << key.first << " " << key.second;
    }
  }
  EXPECT_GT(ends_failed, 0);
  EXPECT_GT(matched_above_H, 0);
  // One stable point above H recomputed from `quadmr simulate` runs: rk4 at h = 0.2 on
  // its own mesh against RK4 at h = 0.001 on the same mesh.
  for (const auto& row : ext.rows) {
    if (row[1] != "rk4" || std::abs(std::stod(row[4]) - 0.2) > 1e-12 || row[6] != "ok") continue;
    const Eigen::MatrixXd ref = Simulate("--set integrator.name=rk4 --set integrator.h=0.001", 0.2);
    const Eigen::MatrixXd run = Simulate("--set integrator.name=rk4 --set integrator.h=0.2", 0.2);
    EXPECT_NEAR(MaxPositionRelativeError(run, ref), std::stod(row[5]), 1e-9);
    return;
  }
  ADD_FAILURE() << "no stable rk4 point at h = 0.2 in single_rate_extension.csv";
}

TEST_F(Table2Quick, RobustnessRunsTheRuleAndItsFourCasesOnEachSeededVariant) {
  const auto rob = ReadCsv(dir_->file("table2/robustness.csv"));
  for (const char* col : {"seed", "x0", "psi_r", "set", "strategy", "chosen_H", "met_threshold",
                          "H", "m", "e_pos_paper", "time_us_median", "status"})
    ASSERT_GE(rob.column(col), 0) << col;
  ASSERT_EQ(rob.rows.size(), 2u * 2u * 3u * 4u);  // seeds x sets x strategies x cases
  auto col = [&](const char* name) { return static_cast<size_t>(rob.column(name)); };
  const size_t H = col("H"), chosen = col("chosen_H"), met = col("met_threshold"),
               e_pos = col("e_pos_paper");
  for (size_t b = 0; b < rob.rows.size(); b += 4) {
    const double h = std::stod(rob.rows[b][chosen]);
    const double expect_H[] = {h, h, h / 2, h / 2};
    for (size_t i = 0; i < 4; ++i) EXPECT_EQ(std::stod(rob.rows[b + i][H]), expect_H[i]);
    if (rob.rows[b][met] == "1") {
      EXPECT_LT(std::stod(rob.rows[b][e_pos]), 0.1);  // the rule's own case
    }
  }
}

TEST(Table2Settings, UnknownKeyIsAnErrorListingTheValidKeys) {
  TempDir dir;
  const auto r = RunCli("study table2 --quick --set table2.Hset=[0.1] --out " + dir.path().string());
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("Hset"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("H_paper"), std::string::npos) << r.output;
}

TEST(Table2Settings, AnHThatMissesTheReferenceGridIsAnError) {
  TempDir dir;
  const auto r =
      RunCli("study table2 --quick --set table2.H_wide=[0.0125] --out " + dir.path().string());
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("table2.H_wide"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace quadmr
