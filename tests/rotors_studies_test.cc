// Every study that applies to a model with positions runs on quadrotor-rotors (SPEC 1.6,
// issue 14): eigen, stability, work-precision, table2 and speedup, each in its --quick
// form, with the rotor partitions among the ones they cover.

#include <gtest/gtest.h>

#include <fstream>

#include "study_run.h"

namespace quadmr {
namespace {

using testing::ReadCsv;
using testing::StudyRun;

const std::vector<std::string> kRotors = {"model=quadrotor-rotors"};

int RowsWith(const testing::Csv& csv, const std::string& column, const std::string& value) {
  const int c = csv.column(column);
  int n = 0;
  for (const auto& row : csv.rows) n += row[static_cast<size_t>(c)] == value;
  return n;
}

TEST(RotorsStudies, EigenWritesSixteenEigenvaluesPerTimeAndTheRotorPartitions) {
  StudyRun run("eigen", kRotors);
  ASSERT_TRUE(run.ok);
  const auto eig = ReadCsv(run.file("eigenvalues.csv"));
  EXPECT_EQ(RowsWith(eig, "t", "0"), 16);
  const auto parts = ReadCsv(run.file("partitions.csv"));
  EXPECT_EQ(RowsWith(parts, "partition", "rotors"), 1);
  EXPECT_EQ(RowsWith(parts, "partition", "rotors+rates"), 1);
}

TEST(RotorsStudies, StabilityHasAnHmaxForTheRotorPartitions) {
  StudyRun run("stability", kRotors);
  ASSERT_TRUE(run.ok);
  const auto hmax = ReadCsv(run.file("hmax.csv"));
  EXPECT_GT(RowsWith(hmax, "partition", "rotors"), 0);
}

TEST(RotorsStudies, WorkPrecisionSweepsTheRotorPartitions) {
  StudyRun run("work-precision", kRotors);
  ASSERT_TRUE(run.ok);
  const auto points = ReadCsv(run.file("points.csv"));
  EXPECT_GT(RowsWith(points, "partition", "rotors"), 0);
  EXPECT_GT(RowsWith(points, "status", "ok"), 0);
}

TEST(RotorsStudies, Table2WritesItsTwelveRows) {
  StudyRun run("table2", kRotors);
  ASSERT_TRUE(run.ok);
  EXPECT_EQ(ReadCsv(run.file("table2.csv")).rows.size(), 12u);
}

TEST(RotorsStudies, SpeedupWritesItsSummary) {
  StudyRun run("speedup", kRotors);
  ASSERT_TRUE(run.ok);
  EXPECT_TRUE(std::ifstream(run.file("summary.json")).good());
}

}  // namespace
}  // namespace quadmr
