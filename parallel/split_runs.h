#pragma once
// A study's independent runs split over the MPI ranks (SPEC 6.4), written once: the
// study gives the number of runs, a closure that does run j, and an encoding of its
// result; every rank gets every result back in run order, so the study writes its
// files as the serial run does (rank 0 for real, the others to /dev/null).
//
//   const auto points = parallel::SplitRuns<Point>(
//       total, [&](std::int64_t j) { return Measure(j); }, EncodePoint, DecodePoint,
//       {.what = "work-precision"});
//
// What a run's result must survive: encode on the rank that ran it, decode on every
// rank, bit for bit (CBOR with nlohmann-json keeps doubles, NaN and -0 included).
// Serially (one rank) nothing is encoded: the results are returned as computed.
//
// Failures: a closure that throws is the study's failure, as it is serially (a run the
// study turns into a failed row catches inside its closure).  The rank stops its
// remaining runs, still takes part in the gather, and then every rank throws the
// failure of the lowest-numbered run, "<what> run j (on rank r): message" (an
// InputError stays one, so the exit code is that of the serial run).  No rank waits
// for ever.  Test hook: QUADMR_FAIL_<WHAT>_RUN=j (upper case, '-' as '_') makes run
// j throw, as a bug or std::bad_alloc on one rank would.  QUADMR_RUN_TIMES=PREFIX logs
// each run's wall time to PREFIX.<rank>.csv (what,run,rank,seconds), for the scaling
// model in bench/README.md.

#include <cstdint>
#include <exception>
#include <functional>
#include <string>
#include <vector>

#include "parallel/ranks.h"

namespace quadmr::parallel {

struct SplitOptions {
  std::string what = "study";  // names the runs in a failure and the test hook
  // Threads of this rank (the study's thread count divided among the ranks of one
  // machine: one run per core); 1 for a timing study that times one run at a time.
  int threads = 1;
  // Called after each local run, from one thread at a time: (done, this rank's runs).
  std::function<void(std::int64_t, std::int64_t)> tick;
};

// The threads a study gets on this rank: its `threads` shared by the ranks of this
// machine, at least one.
int ThreadsPerRank(int threads);

// Runs run(k) for k < n on opts.threads threads; one exception (or null) per k. After
// the first failure the remaining runs are not started (their entry stays null and
// `started` says which ran).
std::vector<std::exception_ptr> RunLocally(std::int64_t n, const std::function<void(size_t)>& run,
                                           const SplitOptions& opts, std::vector<char>& started);

// The gather of the encoded local results (`bytes`, one per LocalRuns(total) entry) and
// their failures; throws the lowest-numbered failure on every rank, else returns all
// `total` encodings in run order.
std::vector<std::string> GatherEncoded(std::int64_t total, std::vector<std::string> bytes,
                                       const std::vector<std::exception_ptr>& errors,
                                       const std::vector<char>& started, const SplitOptions& opts);

// Serially: rethrows the first failure as it was thrown.
void RethrowFirst(const std::vector<std::exception_ptr>& errors);

template <class Result, class Run, class Encode, class Decode>
std::vector<Result> SplitRuns(std::int64_t total, const Run& run, const Encode& encode,
                              const Decode& decode, const SplitOptions& opts) {
  const std::vector<std::int64_t> jobs = LocalRuns(total);
  const bool split = Size() > 1;
  std::vector<Result> mine(jobs.size());
  std::vector<std::string> bytes(split ? jobs.size() : 0);
  std::vector<char> started;
  const auto errors = RunLocally(
      static_cast<std::int64_t>(jobs.size()),
      [&](size_t k) {
        mine[k] = run(jobs[k]);
        if (split) bytes[k] = encode(mine[k]);
      },
      opts, started);
  if (!split) {
    RethrowFirst(errors);
    return mine;
  }
  const std::vector<std::string> all = GatherEncoded(total, std::move(bytes), errors, started, opts);
  std::vector<Result> results;
  results.reserve(all.size());
  for (const auto& b : all) results.push_back(decode(b));
  return results;
}

}  // namespace quadmr::parallel
