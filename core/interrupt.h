#pragma once
// Stopping a run between its steps (issue 37): a process-wide stop request (the Python
// module's Ctrl-C: its SIGINT handler sets it, python/module.cc) and a per-thread
// deadline (advise's budget, studies/advise.cc).  The CLI needs neither: its signal
// thread ends the process (cli/main.cc).
//
// How a run stops: every counted RHS evaluation (CountingRhs, methods/integrator.h)
// polls both; once either fires, the evaluation throws ModelEvaluationError, which every
// integrator already turns into a failed step (the SUNDIALS wrappers catch it in their C
// callbacks), and Integrator::AdvanceTo then throws RunStopped from C++ frames only.
// RunStopped is deliberately no std::exception: the `catch (const std::exception&)` that
// keeps a failed sweep point or run as a result lets it through, up to whoever asked
// for the stop (RunStudy marks the study "interrupted"; advise notes a run cut by its
// budget).

#include <atomic>
#include <chrono>
#include <cstdint>

#include "core/errors.h"

namespace quadmr {

// Thrown by Integrator::AdvanceTo once a stop request or the thread's deadline fired.
struct RunStopped {
  enum class Why { kInterrupted, kDeadline } why;
  bool interrupted() const { return why == Why::kInterrupted; }
};

namespace stop_detail {
inline std::atomic<bool> requested{false};
// The thread's deadline: active only inside a ScopedDeadline, so that a run without one
// pays two loads per RHS evaluation and no clock reading.
inline thread_local bool deadline_active = false;
inline thread_local bool deadline_passed = false;
inline thread_local std::chrono::steady_clock::time_point deadline{};
inline thread_local std::uint32_t polls = 0;
}  // namespace stop_detail

// Async-signal-safe (a lock-free atomic store): what a signal handler calls.
inline void RequestStop() noexcept { stop_detail::requested.store(true, std::memory_order_relaxed); }
inline void ClearStopRequest() noexcept { stop_detail::requested.store(false, std::memory_order_relaxed); }
inline bool StopRequested() noexcept { return stop_detail::requested.load(std::memory_order_relaxed); }

// The deadline passed on this thread (set by PollStop; cleared by a new ScopedDeadline).
inline bool DeadlinePassed() noexcept { return stop_detail::deadline_active && stop_detail::deadline_passed; }

// Runs on this thread inside its lifetime stop at `at` (the clock is read every 64th
// RHS evaluation: a few microseconds late at most for the models here).  Nested: the
// earlier deadline holds; the previous one is restored at the end.
class ScopedDeadline {
 public:
  explicit ScopedDeadline(std::chrono::steady_clock::time_point at)
      : active_(stop_detail::deadline_active), passed_(stop_detail::deadline_passed),
        at_(stop_detail::deadline) {
    stop_detail::deadline = active_ && at_ < at ? at_ : at;
    stop_detail::deadline_active = true;
    stop_detail::deadline_passed = std::chrono::steady_clock::now() >= stop_detail::deadline;
  }
  ~ScopedDeadline() {
    stop_detail::deadline_active = active_;
    stop_detail::deadline_passed = passed_;
    stop_detail::deadline = at_;
  }
  ScopedDeadline(const ScopedDeadline&) = delete;
  ScopedDeadline& operator=(const ScopedDeadline&) = delete;

 private:
  bool active_, passed_;
  std::chrono::steady_clock::time_point at_;
};

// Whether a run must stop now (a stop request, or this thread's deadline passed).
inline bool StopPending() noexcept { return StopRequested() || DeadlinePassed(); }

// Called at every counted RHS evaluation: throws ModelEvaluationError once the run must stop.
inline void PollStop() {
  if (StopRequested()) [[unlikely]]
    throw ModelEvaluationError("interrupted (stop requested)");
  if (stop_detail::deadline_active) [[unlikely]] {
    if (!stop_detail::deadline_passed && (++stop_detail::polls & 63u) == 0 &&
        std::chrono::steady_clock::now() >= stop_detail::deadline)
      stop_detail::deadline_passed = true;
    if (stop_detail::deadline_passed) throw ModelEvaluationError("cut at its deadline (the budget)");
  }
}

// Throws RunStopped when a run must stop: after an integrator's step, from C++ frames.
inline void ThrowIfStopPending() {
  if (StopRequested()) throw RunStopped{RunStopped::Why::kInterrupted};
  if (DeadlinePassed()) throw RunStopped{RunStopped::Why::kDeadline};
}

}  // namespace quadmr
