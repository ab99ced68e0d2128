#pragma once
// Timing of repeated runs (SPEC 3: minimum and median after a warm-up).

#include <vector>

#include "simulation/problem.h"

namespace quadmr {

// Wall-time statistics of repeated runs, in microseconds.
struct TimingStats {
  std::vector<double> samples_us;
  double mean_us = 0, std_us = 0, min_us = 0, median_us = 0;
};
TimingStats Summarise(std::vector<double> samples_us);
// Times `runs` calls of run.Run(grid, record=false) after `warmup` untimed ones.
TimingStats TimeRuns(PreparedRun& run, const OutputGrid& grid, int runs, int warmup = 1);

}  // namespace quadmr
