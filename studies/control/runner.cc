#include "studies/control/runner.h"

#include <atomic>
#include <exception>
#include <mutex>
#include <thread>

namespace quadmr::control {

std::vector<std::vector<ExperimentResult>> RunSettings(const std::vector<Setting>& settings,
                                                       int seeds, int first_seed, int threads,
                                                       Progress& progress) {
  std::vector<std::vector<ExperimentResult>> results(settings.size());
  for (auto& r : results) r.resize(static_cast<size_t>(seeds));
  const std::int64_t total = static_cast<std::int64_t>(settings.size()) * seeds;
  std::atomic<std::int64_t> next{0};
  std::int64_t done = 0;
  std::mutex mutex;  // guards done, progress and error
  std::exception_ptr error;
  auto worker = [&] {
    for (std::int64_t job; (job = next++) < total;) {
      const auto i = static_cast<size_t>(job / seeds);
      const auto k = static_cast<int>(job % seeds);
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
