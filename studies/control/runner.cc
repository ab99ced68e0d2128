#include "studies/control/runner.h"

#include <algorithm>
#include <atomic>
#include <exception>
#include <mutex>
#include <thread>

namespace quadmr::control {

std::vector<std::vector<ExperimentResult>> RunSettings(const std::vector<Setting>& settings,
                                                       int seeds, int first_seed, int threads,
                                                       Progress& progress) {
  std::vector<std::vector<ExperimentResult>> results(settings.size());
  // Job j is run (setting, seed) with first_job[i] <= j < first_job[i + 1] for setting i.
  std::vector<std::int64_t> first_job(settings.size() + 1, 0);
  for (size_t i = 0; i < settings.size(); ++i) {
    const int n = settings[i].seeds > 0 ? settings[i].seeds : seeds;
    results[i].resize(static_cast<size_t>(n));
    first_job[i + 1] = first_job[i] + n;
  }
  const std::int64_t total = first_job.back();
  std::atomic<std::int64_t> next{0};
  std::int64_t done = 0;
  std::mutex mutex;  // guards done, progress and error
  std::exception_ptr error;
  auto worker = [&] {
    for (std::int64_t job; (job = next++) < total;) {
      const auto i = static_cast<size_t>(std::upper_bound(first_job.begin(), first_job.end(), job) -
                                         first_job.begin() - 1);
      const auto k = static_cast<int>(job - first_job[i]);
      try {
        results[i][static_cast<size_t>(k)] =
            RunExperiment(settings[i].options, static_cast<std::uint64_t>(first_seed + k), k == 0);
      } catch (...) {
        const std::lock_guard<std::mutex> lock(mutex);
        if (!error) error = std::current_exception();
        next = total;  // stop the others early
      }
      const std::lock_guard<std::mutex> lock(mutex);
      progress.Tick(++done, total);
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
  if (error) std::rethrow_exception(error);
  return results;
}

}  // namespace quadmr::control
