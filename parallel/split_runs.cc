#include "parallel/split_runs.h"

#include "core/interrupt.h"

#include <algorithm>
#include <atomic>
#include <cctype>
#include <chrono>
#include <cstdlib>
#include <fstream>
#include <mutex>
#include <stdexcept>
#include <thread>

#include "core/errors.h"

namespace quadmr::parallel {

namespace {

// QUADMR_FAIL_<WHAT>_RUN: the variable naming the run to fail on purpose (tests/mpi/).
std::string HookName(const std::string& what) {
  std::string name = "QUADMR_FAIL_";
  for (char c : what)
    name.push_back(c == '-' ? '_' : static_cast<char>(std::toupper(static_cast<unsigned char>(c))));
  return name + "_RUN";
}
// The run it names, -1 when unset.
std::int64_t InjectedFailure(const std::string& hook) {
  const char* v = std::getenv(hook.c_str());
  return v ? std::atoll(v) : -1LL;
}

// The failure as it travels: a leading 'I' keeps an InputError one, 'E' anything else.
std::string Describe(const std::exception_ptr& error) {
  try {
    std::rethrow_exception(error);
  } catch (const InputError& e) {
    return std::string("I") + e.what();
  } catch (const std::exception& e) {
    return std::string("E") + (*e.what() ? e.what() : "a run failed");
  } catch (...) {
    return "Eunknown error";
  }
}

// QUADMR_RUN_TIMES=PREFIX: each rank appends `what,run,rank,seconds` per run to
// PREFIX.<rank>.csv, and `what,ranks,bytes,seconds` per gather (all ranks' encoded
// bytes, the gather's wall time on this rank) to PREFIX.<rank>.gather.csv: the costs
// behind bench/README's scaling model. Off by default.
std::string RunTimesFile(const char* suffix) {
  const char* prefix = std::getenv("QUADMR_RUN_TIMES");
  if (prefix == nullptr || *prefix == '\0') return "";
  return std::string(prefix) + "." + std::to_string(Rank()) + suffix;
}

void LogRunTimes(const std::string& what, const std::vector<double>& seconds) {
  const std::string path = RunTimesFile(".csv");
  if (path.empty()) return;
  std::ofstream out(path, std::ios::app);
  for (size_t k = 0; k < seconds.size(); ++k)
    out << what << ',' << Rank() + static_cast<std::int64_t>(k) * Size() << ',' << Rank() << ','
        << seconds[k] << '\n';
}

}  // namespace

int ThreadsPerRank(int threads) { return std::max(1, threads / LocalSize()); }

std::vector<std::exception_ptr> RunLocally(std::int64_t n, const std::function<void(size_t)>& run,
                                           const SplitOptions& opts, std::vector<char>& started) {
  std::vector<std::exception_ptr> errors(static_cast<size_t>(n));
  started.assign(static_cast<size_t>(n), 0);
  const std::string hook = HookName(opts.what);
  const std::int64_t injected = InjectedFailure(hook);
  std::vector<double> seconds(static_cast<size_t>(n), 0.0);
  std::atomic<std::int64_t> next{0};
  std::atomic<bool> stop{false};
  std::int64_t done = 0;
  std::mutex mutex;  // guards done and the tick
  auto worker = [&] {
    for (std::int64_t k; !stop && (k = next++) < n;) {
      const auto at = static_cast<size_t>(k);
      started[at] = 1;
      const auto start = std::chrono::steady_clock::now();
      try {
        // Run k of this rank is run Rank() + k * Size() of the study (LocalRuns).
        if (Rank() + k * Size() == injected)
          throw std::runtime_error("injected failure (" + hook + ")");
        run(at);
      } catch (...) {
        errors[at] = std::current_exception();
        stop = true;  // the study fails: do not start the rest
      }
      seconds[at] = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      const std::lock_guard<std::mutex> lock(mutex);
      if (opts.tick) opts.tick(++done, n);
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < opts.threads; ++t) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
  LogRunTimes(opts.what, seconds);
  // A run stopped by request (core/interrupt.h) stops the study, not just that run.
  if (StopRequested()) throw RunStopped{RunStopped::Why::kInterrupted};
  return errors;
}

void RethrowFirst(const std::vector<std::exception_ptr>& errors) {
  for (const auto& e : errors)
    if (e) std::rethrow_exception(e);
}

std::vector<std::string> GatherEncoded(std::int64_t total, std::vector<std::string> bytes,
                                       const std::vector<std::exception_ptr>& errors,
                                       const std::vector<char>& started, const SplitOptions& opts) {
  std::vector<RunOutcome> mine(bytes.size());
  for (size_t k = 0; k < mine.size(); ++k) {
    if (errors[k]) mine[k].error = Describe(errors[k]);
    else if (!started[k]) mine[k].error = "Enot run: an earlier run on this rank failed";
    else mine[k].bytes = std::move(bytes[k]);
  }
  const auto start = std::chrono::steady_clock::now();
  std::vector<RunOutcome> all = GatherRuns(total, mine);
  if (const std::string path = RunTimesFile(".gather.csv"); !path.empty()) {
    size_t bytes_total = 0;
    for (const auto& o : all) bytes_total += o.bytes.size() + o.error.size();
    std::ofstream(path, std::ios::app)
        << opts.what << ',' << Size() << ',' << bytes_total << ','
        << std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() << '\n';
  }
  // The lowest-numbered failure is one that happened (a rank skips only runs after
  // its own failure), and the one the serial run would have stopped at.
  for (size_t j = 0; j < all.size(); ++j) {
    const std::string& e = all[j].error;
    if (e.empty()) continue;
    const std::string message = opts.what + " run " + std::to_string(j) + " (on rank " +
                                std::to_string(j % static_cast<size_t>(Size())) + "): " + e.substr(1);
    if (e[0] == 'I') throw InputError(message);
    throw std::runtime_error(message);
  }
  std::vector<std::string> out;
  out.reserve(all.size());
  for (auto& o : all) out.push_back(std::move(o.bytes));
  return out;
}

}  // namespace quadmr::parallel
