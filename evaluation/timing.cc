#include "evaluation/timing.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>
#include <stdexcept>

namespace quadmr {

namespace {
// P(Bin(n, 1/2) <= j).
double BinomialHalfCdf(int n, int j) {
  double sum = 0, term = std::pow(0.5, n);  // C(n, 0) / 2^n
  for (int i = 0; i <= j; ++i) {
    sum += term;
    term *= static_cast<double>(n - i) / static_cast<double>(i + 1);
  }
  return sum;
}
}  // namespace

MedianInterval MedianCi95(std::vector<double> x) {
  MedianInterval ci;
  if (x.empty()) return ci;
  std::sort(x.begin(), x.end());
  const int n = static_cast<int>(x.size());
  const size_t mid = x.size() / 2;
  ci.median = n % 2 ? x[mid] : 0.5 * (x[mid - 1] + x[mid]);
  // Largest k (1-based) with 1 - 2 P(Bin <= k - 1) >= 0.95; k = 1 ([min, max]) when
  // none reaches it.
  int k = 1;
  for (int c = 1; 2 * c <= n; ++c)
    if (1 - 2 * BinomialHalfCdf(n, c - 1) >= 0.95) k = c;
  ci.low = x[static_cast<size_t>(k - 1)];
  ci.high = x[static_cast<size_t>(n - k)];
  ci.level = n > 1 ? 1 - 2 * BinomialHalfCdf(n, k - 1) : 0.0;
  return ci;
}

TimingStats Summarise(std::vector<double> samples) {
  TimingStats s;
  s.samples_us = samples;
  if (samples.empty()) return s;
  const double n = static_cast<double>(samples.size());
  s.mean_us = std::accumulate(samples.begin(), samples.end(), 0.0) / n;
  double ss = 0;
  for (double x : samples) ss += (x - s.mean_us) * (x - s.mean_us);
  s.std_us = samples.size() > 1 ? std::sqrt(ss / (n - 1)) : 0.0;  // sample std
  s.min_us = *std::min_element(samples.begin(), samples.end());
  const MedianInterval ci = MedianCi95(std::move(samples));
  s.median_us = ci.median;
  s.ci95_low_us = ci.low;
  s.ci95_high_us = ci.high;
  s.ci_level = ci.level;
  return s;
}

namespace {
double TimeOne(PreparedRun& run, const OutputGrid& grid) {
  const auto start = std::chrono::steady_clock::now();
  run.Run(grid, false);
  return std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start)
      .count();
}
}  // namespace

TimingStats TimeRuns(PreparedRun& run, const OutputGrid& grid, int runs, int warmup) {
  for (int i = 0; i < warmup; ++i) run.Run(grid, false);
  std::vector<double> samples;
  samples.reserve(static_cast<size_t>(runs));
  for (int i = 0; i < runs; ++i) samples.push_back(TimeOne(run, grid));
  return Summarise(std::move(samples));
}

std::vector<TimingStats> TimeInterleaved(const std::vector<PreparedRun*>& runs,
                                         const std::vector<OutputGrid>& grids, int rounds,
                                         int warmup) {
  if (runs.size() != grids.size())
    throw std::logic_error("TimeInterleaved: one output grid per run");
  for (size_t i = 0; i < runs.size(); ++i)
    for (int w = 0; w < warmup; ++w) runs[i]->Run(grids[i], false);
  std::vector<std::vector<double>> samples(runs.size());
  for (auto& s : samples) s.reserve(static_cast<size_t>(std::max(rounds, 0)));
  for (int r = 0; r < rounds; ++r)
    for (size_t i = 0; i < runs.size(); ++i) samples[i].push_back(TimeOne(*runs[i], grids[i]));
  std::vector<TimingStats> out;
  out.reserve(runs.size());
  for (auto& s : samples) out.push_back(Summarise(std::move(s)));
  return out;
}

}  // namespace quadmr
