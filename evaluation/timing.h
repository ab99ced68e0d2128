#pragma once
// Timing of repeated runs (SPEC 3: the median of repetitions after a warm-up, with a
// 95 % interval; the minimum is kept for the files that report it).

#include <vector>

#include "simulation/problem.h"

namespace quadmr {

// A distribution-free interval for the median of n independent repetitions: the order
// statistics [x(k), x(n+1-k)] (1-based, sorted) cover the true median with probability
// 1 - 2 P(Bin(n, 1/2) <= k - 1), whatever the distribution of the run times.  k is the
// largest with coverage >= 0.95.  For n < 6 no k reaches 0.95 and the interval is
// [min, max], whose coverage (93.75 % at n = 5, 87.5 % at 4, 75 % at 3) is returned in
// `level`; n = 1 has no interval (low = high = the sample, level = 0).  Chosen over a
// bootstrap because it needs no seed and is exact for the small n a study can afford.
struct MedianInterval {
  double median = 0, low = 0, high = 0, level = 0;
};
MedianInterval MedianCi95(std::vector<double> samples);

// Wall-time statistics of repeated runs, in microseconds.
struct TimingStats {
  std::vector<double> samples_us;
  double mean_us = 0, std_us = 0, min_us = 0, median_us = 0;
  double ci95_low_us = 0, ci95_high_us = 0, ci_level = 0;  // MedianCi95 of the samples
};
TimingStats Summarise(std::vector<double> samples_us);
// Times `runs` calls of run.Run(grid, record=false) after `warmup` untimed ones.
TimingStats TimeRuns(PreparedRun& run, const OutputGrid& grid, int runs, int warmup = 1);

// SPEC 3's interleaved repetitions: every run gets `warmup` untimed calls, then `runs`
// rounds each time every run once, in order (A B C A B C ...), so that a slow spell of
// a shared machine falls on all of them alike rather than on one.  One TimingStats per
// run, in order.
std::vector<TimingStats> TimeInterleaved(const std::vector<PreparedRun*>& runs,
                                         const std::vector<OutputGrid>& grids, int rounds,
                                         int warmup = 1);

}  // namespace quadmr
