#include "bench/unit_reporter.h"

#include <fmt/format.h>

#include <cmath>
#include <mutex>
#include <set>

namespace quadmr::bench {

namespace {
std::mutex time_counters_mutex;
std::set<std::string>& TimeCounters() {
  static std::set<std::string> names;
  return names;
}

const char* TimeUnitName(benchmark::TimeUnit unit) {
  switch (unit) {
    case benchmark::kSecond: return "s";
    case benchmark::kMillisecond: return "ms";
    case benchmark::kMicrosecond: return "us";
    case benchmark::kNanosecond: break;
  }
  return "ns";
}
// Google Benchmark's own time column: 10 wide, decimals by magnitude.
std::string FormatTimeColumn(double t) {
  if (t < 10.0) return fmt::format("{:>10.2f}", t);
  if (t < 100.0) return fmt::format("{:>10.1f}", t);
  return fmt::format("{:>10.0f}", t);
}
}  // namespace

void MarkTimeCounter(const std::string& name) {
  std::lock_guard<std::mutex> lock(time_counters_mutex);
  TimeCounters().insert(name);
}

bool IsTimeCounter(const std::string& name) {
  std::lock_guard<std::mutex> lock(time_counters_mutex);
  return TimeCounters().count(name) != 0;
}

std::string FormatSeconds(double s) {
  const double a = std::abs(s);
  if (!std::isfinite(s)) return fmt::format("{}", s);
  if (a == 0.0) return "0s";
  if (a < 1e-6) return fmt::format("{:.4g}ns", s * 1e9);
  if (a < 1e-3) return fmt::format("{:.4g}us", s * 1e6);
  if (a < 1.0) return fmt::format("{:.4g}ms", s * 1e3);
  return fmt::format("{:.4g}s", s);
}

std::string FormatPlain(double v) {
  if (std::isfinite(v) && v == std::round(v) && std::abs(v) < 1e15)
    return fmt::format("{:.0f}", v);
  return fmt::format("{:.4g}", v);
}

// The columns of Google Benchmark's console (name, wall time, CPU time, iterations),
// then the counters as name=value in their units.
void UnitConsoleReporter::PrintRunData(const Run& run) {
  std::ostream& out = GetOutputStream();
  std::string line = fmt::format("{:<{}} ", run.benchmark_name(), name_field_width_);
  if (run.error_occurred) {
    out << line << "ERROR OCCURRED: '" << run.error_message << "'\n";
    return;
  }
  const bool percent = run.run_type == Run::RT_Aggregate &&
                       run.aggregate_unit == benchmark::StatisticUnit::kPercentage;
  if (percent) {  // cv: the aggregate holds the fraction itself, not a time
    line += fmt::format("{:>10.2f} % {:>10.2f} % ", 100.0 * run.real_accumulated_time,
                        100.0 * run.cpu_accumulated_time);
  } else {
    const char* unit = TimeUnitName(run.time_unit);
    line += fmt::format("{} {:<2} {} {:<2} ", FormatTimeColumn(run.GetAdjustedRealTime()), unit,
                        FormatTimeColumn(run.GetAdjustedCPUTime()), unit);
  }
  if (run.run_type != Run::RT_Aggregate) line += fmt::format("{:>10} ", run.iterations);
  else line += fmt::format("{:>10} ", "");
  for (const auto& [name, counter] : run.counters) {
    std::string value;
    if (percent) value = fmt::format("{:.2f}%", 100.0 * counter.value);
    else if (IsTimeCounter(name)) value = FormatSeconds(counter.value);
    else value = FormatPlain(counter.value);
    line += fmt::format(" {}={}", name, value);
  }
  if (!run.report_label.empty()) line += " " + run.report_label;
  out << line << '\n';
}

}  // namespace quadmr::bench
