// parallel::SplitRuns in one process (the split over ranks is tests/mpi/run.sh's): the
// results in run order whatever the threads, a failure rethrown as it was thrown (an
// InputError stays one, for exit 2), the test hook; and the encodings the gather
// relies on, bit for bit.

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdlib>
#include <limits>

#include "core/errors.h"
#include "parallel/split_runs.h"
#include "comparison/split.h"
#include "comparison/sweep.h"

namespace quadmr {
namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

std::uint64_t Bits(double v) { return std::bit_cast<std::uint64_t>(v); }

TEST(SplitRunsEncoding, SweepMeasurementRoundTripsBitForBit) {
  SweepMeasurement p;
  p.scenario = "step";
  p.method = "mr-euler-forward/m=4";
  p.partition = "paper";
  p.parameter_name = "H";
  p.status = "failed";
  p.reason = "t = 1.25: non-finite state, x = nan";
  p.m = 4;
  p.parameter = 0.1 * 3;  // 0.30000000000000004: no shorter decimal
  p.error = kInf;
  p.e_pos = kNan;
  p.timing.samples_us = {1.5, -0.0, 5e-324, 1e300};
  p.timing.min_us = -0.0;
  p.timing.median_us = std::nextafter(1.0, 2.0);
  p.stats.steps_fast = (std::int64_t{1} << 53) + 1;  // not a double
  p.stats.rhs_components_slow = 123456789012345;
  p.stats.wall_time_s = 1.0 / 3.0;
  const SweepMeasurement q = DecodeSweepMeasurement(EncodeSweepMeasurement(p));
  EXPECT_EQ(q.scenario, p.scenario);
  EXPECT_EQ(q.method, p.method);
  EXPECT_EQ(q.partition, p.partition);
  EXPECT_EQ(q.parameter_name, p.parameter_name);
  EXPECT_EQ(q.status, p.status);
  EXPECT_EQ(q.reason, p.reason);
  EXPECT_EQ(q.m, 4);
  EXPECT_EQ(Bits(q.parameter), Bits(p.parameter));
  EXPECT_EQ(Bits(q.error), Bits(kInf));
  EXPECT_TRUE(std::isnan(q.e_pos));
  ASSERT_EQ(q.timing.samples_us.size(), 4u);
  for (size_t i = 0; i < 4; ++i) EXPECT_EQ(Bits(q.timing.samples_us[i]), Bits(p.timing.samples_us[i]));
  EXPECT_EQ(Bits(q.timing.min_us), Bits(-0.0));
  EXPECT_EQ(Bits(q.timing.median_us), Bits(p.timing.median_us));
  EXPECT_EQ(q.stats.steps_fast, p.stats.steps_fast);
  EXPECT_EQ(q.stats.rhs_components_slow, p.stats.rhs_components_slow);
  EXPECT_EQ(Bits(q.stats.wall_time_s), Bits(p.stats.wall_time_s));
}

TEST(SplitRunsEncoding, RowsKeepEachCellsKind) {
  const std::vector<CsvWriter::Cell> row = {1.0, std::int64_t{1}, std::string("1"), kNan, -0.0,
                                            std::int64_t{-9007199254740993}, 0.1};
  const auto back = DecodeRow(EncodeRow(row));
  ASSERT_EQ(back.size(), row.size());
  for (size_t i = 0; i < row.size(); ++i) EXPECT_EQ(back[i].index(), row[i].index()) << i;
  EXPECT_EQ(std::get<std::int64_t>(back[1]), 1);
  EXPECT_EQ(std::get<std::string>(back[2]), "1");
  EXPECT_TRUE(std::isnan(std::get<double>(back[3])));
  EXPECT_EQ(Bits(std::get<double>(back[4])), Bits(-0.0));
  EXPECT_EQ(std::get<std::int64_t>(back[5]), -9007199254740993);
  EXPECT_EQ(Bits(std::get<double>(back[6])), Bits(0.1));
  const auto rows = DecodeRows(EncodeRows({row, {std::string("a,b")}}));
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(std::get<std::string>(rows[1][0]), "a,b");
}

std::vector<std::int64_t> Squares(std::int64_t n, int threads, std::int64_t* ticks) {
  parallel::SplitOptions opts{"unit-test", threads,
                              [ticks](std::int64_t, std::int64_t) { ++*ticks; }};
  return parallel::SplitRuns<std::int64_t>(
      n, [](std::int64_t j) { return j * j; },
      [](std::int64_t v) { return std::to_string(v); },
      [](const std::string& s) { return std::stoll(s); }, opts);
}

TEST(SplitRuns, OneProcessReturnsEveryRunInOrderOnAnyNumberOfThreads) {
  for (int threads : {1, 3}) {
    std::int64_t ticks = 0;
    const auto v = Squares(50, threads, &ticks);
    ASSERT_EQ(v.size(), 50u);
    for (std::int64_t j = 0; j < 50; ++j) EXPECT_EQ(v[static_cast<size_t>(j)], j * j);
    EXPECT_EQ(ticks, 50);
  }
}

TEST(SplitRuns, AFailureIsRethrownAsThrownAndStopsTheRest) {
  int started = 0;
  const parallel::SplitOptions opts{"unit-test", 1, nullptr};
  auto run = [&started](std::int64_t j) -> int {
    ++started;
    if (j == 3) throw InputError("unit-test.field: bad (valid: a, b)");
    return 0;
  };
  auto same = [](int v) { return std::to_string(v); };
  auto back = [](const std::string& s) { return std::stoi(s); };
  EXPECT_THROW(parallel::SplitRuns<int>(10, run, same, back, opts), InputError);
  EXPECT_EQ(started, 4);  // runs 0-3; the study fails at 3 as a loop would
}

TEST(SplitRuns, TheTestHookFailsTheNamedRun) {
  ::setenv("QUADMR_FAIL_UNIT_TEST_RUN", "2", 1);
  std::int64_t ticks = 0;
  try {
    Squares(5, 1, &ticks);
    ADD_FAILURE() << "no failure";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "injected failure (QUADMR_FAIL_UNIT_TEST_RUN)");
  }
  ::unsetenv("QUADMR_FAIL_UNIT_TEST_RUN");
  EXPECT_EQ(ticks, 3);
}

}  // namespace
}  // namespace quadmr
