#include "evaluation/timing.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>

namespace quadmr {

TimingStats Summarise(std::vector<double> samples) {
  TimingStats s;
  s.samples_us = samples;
  if (samples.empty()) return s;
  const double n = static_cast<double>(samples.size());
  s.mean_us = std::accumulate(samples.begin(), samples.end(), 0.0) / n;
  double ss = 0;
  for (double x : samples) ss += (x - s.mean_us) * (x - s.mean_us);
  s.std_us = samples.size() > 1 ? std::sqrt(ss / (n - 1)) : 0.0;  // sample std
  std::sort(samples.begin(), samples.end());
  s.min_us = samples.front();
  const size_t mid = samples.size() / 2;
  s.median_us = samples.size() % 2 ? samples[mid] : 0.5 * (samples[mid - 1] + samples[mid]);
  return s;
}

TimingStats TimeRuns(PreparedRun& run, const OutputGrid& grid, int runs, int warmup) {
  for (int i = 0; i < warmup; ++i) run.Run(grid, false);
  std::vector<double> samples;
  samples.reserve(static_cast<size_t>(runs));
  for (int i = 0; i < runs; ++i) {
    const auto start = std::chrono::steady_clock::now();
    run.Run(grid, false);
    samples.push_back(
        std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start).count());
  }
  return Summarise(std::move(samples));
}

}  // namespace quadmr
