#pragma once
// What the process has used so far (getrusage), for the studies that report CPU time and
// peak memory beside wall time (scale, fleet).

#include <sys/resource.h>

namespace quadmr {

// User + system CPU seconds of the process.
inline double ProcessCpuSeconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

// Peak resident set size in MB (ru_maxrss is in KiB on Linux).
inline double ProcessPeakRssMb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) / 1024.0;
}

}  // namespace quadmr
