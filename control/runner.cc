#include "control/runner.h"

#include <algorithm>
#include <nlohmann/json.hpp>

#include "parallel/split_runs.h"

namespace quadmr::control {

// Every field, for the gather over MPI ranks (CBOR keeps doubles, NaN included, bit
// for bit).
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(ExperimentResult, rmse, iae, status, reason, held_s,
                                   measurements, dropped, predictor_failures, tick_us_median,
                                   tick_us_mean, rhs_per_tick, prediction_error,
                                   prediction_error_v, integration_error, predicted_ticks,
                                   trace_t, trace_e_x)

namespace {

// Job j is run (setting, seed) with first_job[i] <= j < first_job[i + 1] for setting i.
struct Jobs {
  std::vector<std::int64_t> first_job;
  std::int64_t total() const { return first_job.back(); }
  std::pair<size_t, int> SettingAndSeed(std::int64_t job) const {
    const auto i = static_cast<size_t>(
        std::upper_bound(first_job.begin(), first_job.end(), job) - first_job.begin() - 1);
    return {i, static_cast<int>(job - first_job[i])};
  }
};

}  // namespace

std::vector<std::vector<ExperimentResult>> RunSettings(
    const std::vector<Setting>& settings, int seeds, int first_seed, int threads,
    const std::function<void(std::int64_t, std::int64_t)>& tick) {
  std::vector<std::vector<ExperimentResult>> results(settings.size());
  Jobs all{std::vector<std::int64_t>(settings.size() + 1, 0)};
  for (size_t i = 0; i < settings.size(); ++i) {
    const int n = settings[i].seeds > 0 ? settings[i].seeds : seeds;
    results[i].resize(static_cast<size_t>(n));
    all.first_job[i + 1] = all.first_job[i] + n;
  }
  // Under mpirun each rank does its share (runs j = rank, rank + P, ...) on its
  // threads, the threads divided among the ranks of one machine (one run per core).
  std::vector<ExperimentResult> mine = parallel::SplitRuns<ExperimentResult>(
      all.total(),
      [&](std::int64_t job) {
        const auto [i, seed] = all.SettingAndSeed(job);
        return RunExperiment(settings[i].options, static_cast<std::uint64_t>(first_seed + seed),
                             seed == 0);
      },
      [](const ExperimentResult& r) {
        const std::vector<std::uint8_t> bytes = nlohmann::json::to_cbor(nlohmann::json(r));
        return std::string(bytes.begin(), bytes.end());
      },
      [](const std::string& bytes) { return nlohmann::json::from_cbor(bytes).get<ExperimentResult>(); },
      parallel::SplitOptions{"control", parallel::ThreadsPerRank(threads), tick});
  for (std::int64_t j = 0; j < all.total(); ++j) {
    const auto [i, k] = all.SettingAndSeed(j);
    results[i][static_cast<size_t>(k)] = std::move(mine[static_cast<size_t>(j)]);
  }
  return results;
}

}  // namespace quadmr::control
