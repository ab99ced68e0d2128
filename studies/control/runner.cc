#include "studies/control/runner.h"

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <exception>
#include <mutex>
#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <thread>

#include "parallel/ranks.h"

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

// Test hook (tests/mpi/): QUADMR_FAIL_CONTROL_RUN=j makes run j throw, as an
// unexpected failure (std::bad_alloc, a bug) on one rank would; -1 when unset.
std::int64_t InjectedFailure() {
  static const std::int64_t run = [] {
    const char* v = std::getenv("QUADMR_FAIL_CONTROL_RUN");
    return v ? std::atoll(v) : -1LL;
  }();
  return run;
}

// Runs `jobs` (indices into all runs) on `threads` threads: one ExperimentResult or
// one exception per job.
void RunOnThreads(const std::vector<Setting>& settings, const Jobs& all,
                  const std::vector<std::int64_t>& jobs, int first_seed, int threads,
                  Progress& progress, std::vector<ExperimentResult>& results,
                  std::vector<std::exception_ptr>& errors) {
  const auto n = static_cast<std::int64_t>(jobs.size());
  results.assign(jobs.size(), {});
  errors.assign(jobs.size(), nullptr);
  std::atomic<std::int64_t> next{0};
  std::atomic<bool> stop{false};
  std::int64_t done = 0;
  std::mutex mutex;  // guards done and progress
  auto worker = [&] {
    for (std::int64_t k; !stop && (k = next++) < n;) {
      const auto [i, seed] = all.SettingAndSeed(jobs[static_cast<size_t>(k)]);
      try {
        if (jobs[static_cast<size_t>(k)] == InjectedFailure())
          throw std::runtime_error("injected failure (QUADMR_FAIL_CONTROL_RUN)");
        results[static_cast<size_t>(k)] = RunExperiment(
            settings[i].options, static_cast<std::uint64_t>(first_seed + seed), seed == 0);
      } catch (...) {
        errors[static_cast<size_t>(k)] = std::current_exception();
        stop = true;  // the study fails: stop the others early
      }
      const std::lock_guard<std::mutex> lock(mutex);
      progress.Tick(++done, n);
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
}

std::string Message(const std::exception_ptr& error) {
  try {
    std::rethrow_exception(error);
  } catch (const std::exception& e) {
    return e.what();
  } catch (...) {
    return "unknown error";
  }
}

// Under mpirun: this rank's results to every rank, in job order (SPEC 6.4). A failed
// run still takes part (its message instead of its result); then every rank throws.
std::vector<ExperimentResult> GatherOverRanks(std::int64_t total,
                                              const std::vector<ExperimentResult>& mine,
                                              const std::vector<std::exception_ptr>& errors) {
  std::vector<parallel::RunOutcome> outcomes(mine.size());
  for (size_t k = 0; k < mine.size(); ++k) {
    if (errors[k]) {
      outcomes[k].error = Message(errors[k]);
      if (outcomes[k].error.empty()) outcomes[k].error = "a control run failed";
    } else {
      const auto bytes = nlohmann::json::to_cbor(nlohmann::json(mine[k]));
      outcomes[k].bytes.assign(bytes.begin(), bytes.end());
    }
  }
  const auto all = parallel::GatherRuns(total, outcomes);
  std::vector<ExperimentResult> results(all.size());
  for (size_t j = 0; j < all.size(); ++j) {
    if (!all[j].error.empty())
      throw std::runtime_error(fmt::format("control run {} (on rank {}): {}", j,
                                           j % static_cast<size_t>(parallel::Size()),
                                           all[j].error));
    results[j] = nlohmann::json::from_cbor(all[j].bytes).get<ExperimentResult>();
  }
  return results;
}

}  // namespace

std::vector<std::vector<ExperimentResult>> RunSettings(const std::vector<Setting>& settings,
                                                       int seeds, int first_seed, int threads,
                                                       Progress& progress) {
  std::vector<std::vector<ExperimentResult>> results(settings.size());
  Jobs all{std::vector<std::int64_t>(settings.size() + 1, 0)};
  for (size_t i = 0; i < settings.size(); ++i) {
    const int n = settings[i].seeds > 0 ? settings[i].seeds : seeds;
    results[i].resize(static_cast<size_t>(n));
    all.first_job[i + 1] = all.first_job[i] + n;
  }
  // Under mpirun each rank does its share (runs j = rank, rank + P, ...) on its
  // threads, the threads divided among the ranks of one machine (one run per core).
  const std::vector<std::int64_t> jobs = parallel::LocalRuns(all.total());
  const int local_threads = std::max(1, threads / parallel::LocalSize());
  std::vector<ExperimentResult> mine;
  std::vector<std::exception_ptr> errors;
  RunOnThreads(settings, all, jobs, first_seed, local_threads, progress, mine, errors);
  if (parallel::Size() > 1) {
    mine = GatherOverRanks(all.total(), mine, errors);
  } else {
    for (const auto& e : errors)
      if (e) std::rethrow_exception(e);
  }
  for (std::int64_t j = 0; j < all.total(); ++j) {
    const auto [i, k] = all.SettingAndSeed(j);
    results[i][static_cast<size_t>(k)] = std::move(mine[static_cast<size_t>(j)]);
  }
  return results;
}

}  // namespace quadmr::control
