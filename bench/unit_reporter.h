#pragma once
// The console output of quadmr_bench with every counter in its real unit.
//
// Google Benchmark's console prints every counter through its SI-prefix formatter and
// appends "s" to every inverted rate, so a dimensionless ratio read "1.077s", an error of
// 3.18e-13 "318.039f" and 20,000 evaluations "20k".  The time-based counters are still
// computed by Google Benchmark (SetTimeOver, SetTimePer: an inverted rate divides by
// exactly the time it reports, per repetition, so the aggregates are those of the
// ratios); this reporter only prints them: a time counter (SetTimePer) as a time with
// its unit ("245.5ns"), everything else as a plain number ("1.077", "3.18e-13",
// "20000").  The JSON holds the same values (plain numbers; it never had units).

#include <benchmark/benchmark.h>

#include <string>

namespace quadmr::bench {

// Records that counter `name` is a time in seconds (SetTimePer calls it).
void MarkTimeCounter(const std::string& name);
bool IsTimeCounter(const std::string& name);

// "245.5ns", "1.208us", "3.1ms", "2.5s" (4 significant digits).
std::string FormatSeconds(double seconds);
// "20000", "1.077", "0.3333", "3.18e-13": integers in full, the rest to 4 significant
// digits, never an SI prefix.
std::string FormatPlain(double value);

class UnitConsoleReporter : public benchmark::ConsoleReporter {
 public:
  UnitConsoleReporter() : benchmark::ConsoleReporter(OO_None) {}

 protected:
  void PrintRunData(const Run& run) override;
};

}  // namespace quadmr::bench
