// quadmr_bench: the benchmark suite of issue 5 (bench/README.md).
//
//   quadmr_bench [Google Benchmark flags] [--quadmr_calibration_s=SECONDS]
//
// Before any benchmark runs, the RHS cost every overhead ratio divides by is measured
// in-process (bench_common.h), for the full RHS and for each partition's slow and fast
// groups, SECONDS each (default 0.1).  The JSON context holds the build (git hash,
// compiler, flags, build type), SUNDIALS' version, the CPU, and those calibrated times.

#include <fmt/format.h>

#include <cstring>
#include <string>

#include "bench/bench_common.h"
#include "bench/unit_reporter.h"
#include "output/provenance.h"

namespace quadmr::bench {
namespace {

constexpr const char* kCalibrationFlag = "--quadmr_calibration_s=";

// Removes our own flag from argv (Google Benchmark rejects flags it does not know).
double TakeCalibrationSeconds(int* argc, char** argv) {
  double seconds = 0.1;
  int out = 1;
  for (int i = 1; i < *argc; ++i) {
    if (std::strncmp(argv[i], kCalibrationFlag, std::strlen(kCalibrationFlag)) == 0)
      seconds = std::stod(argv[i] + std::strlen(kCalibrationFlag));
    else
      argv[out++] = argv[i];
  }
  *argc = out;
  return seconds;
}

// True unless --benchmark_format asks for json or csv on the console.
bool ConsoleFormat(int argc, char** argv) {
  constexpr const char* kFormat = "--benchmark_format=";
  for (int i = 1; i < argc; ++i)
    if (std::strncmp(argv[i], kFormat, std::strlen(kFormat)) == 0)
      return std::strcmp(argv[i] + std::strlen(kFormat), "console") == 0;
  return true;
}

std::string ContextValue(const nlohmann::json& v) {
  return v.is_string() ? v.get<std::string>() : v.dump();
}

void AddContext() {
  const nlohmann::json info = BuildAndMachineInfo();
  for (const auto& [key, value] : info.items()) {
    // Google Benchmark writes its own "date" (the run's start) into the same context
    // object: a second one would be a duplicate JSON key, which the report refuses as
    // damage (and a JSON reader keeps only one of).
    if (key == "date") continue;
    benchmark::AddCustomContext(key, ContextValue(value));
  }
  const QuadrotorCase& q = Quadrotor();
  benchmark::AddCustomContext("problem", "quadrotor, scenario step, t in [0, 5], defaults of SPEC 1");
  benchmark::AddCustomContext("rhs_full_ns_calibrated",
                              fmt::format("{:.3f}", CalibratedRhsNs(AllComponents(kDim))));
  for (const auto& name : q.partition_names()) {
    const Partition p = q.partition(name);
    benchmark::AddCustomContext(fmt::format("rhs_slow_ns_calibrated.{}", name),
                                fmt::format("{:.3f}", CalibratedRhsNs(p.slow().low())));
    benchmark::AddCustomContext(fmt::format("rhs_fast_ns_calibrated.{}", name),
                                fmt::format("{:.3f}", CalibratedRhsNs(p.fast.low())));
  }
  benchmark::AddCustomContext(
      "overhead_ratio_definition",
      "run cpu time / (rhs_evals x rhs_full_ns_calibrated); rhs_evals = RHS components "
      "evaluated / 12; the calibration times the BM_Rhs/full loop at start-up");
}

}  // namespace
}  // namespace quadmr::bench

int main(int argc, char** argv) {
  using namespace quadmr::bench;
  const double calibration_s = TakeCalibrationSeconds(&argc, argv);
  const bool console = ConsoleFormat(argc, argv);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  try {
    Calibrate(calibration_s);
    AddContext();
    RegisterRhsBenchmarks();
    RegisterIntegratorBenchmarks();
    RegisterOdeintBenchmarks();
    RegisterRawSundialsBenchmarks();
    RegisterScaleBenchmarks();
    RegisterFleetBenchmarks();
  } catch (const std::exception& e) {
    fmt::print(stderr, "quadmr_bench: {}\n", e.what());
    return 1;
  }
  // The console with every counter in its unit (unit_reporter.h); json and csv as
  // Google Benchmark writes them.
  if (console) {
    UnitConsoleReporter reporter;
    benchmark::RunSpecifiedBenchmarks(&reporter);
  } else {
    benchmark::RunSpecifiedBenchmarks();
  }
  benchmark::Shutdown();
  return 0;
}
