#pragma once
// Study `scale`, part two (SPEC 4.9, issue 15): the work-precision of the swarm at one
// size (N = 1000; --quick: N = 100 over a shorter span, so that CI can run it).  Per
// integrator a short sweep of its step or tolerance (rk4 over h, mr-euler-forward on
// `paper` over H with m = 4, arkode-erk and cvode with klu and gmres over rtol = atol,
// arkode-imex on `paper` with klu and gmres over precision_imex_rtol),
// each point's SPEC 3 global state error and e_pos against a tight reference (cvode with
// klu at reference_rtol, checked against rk4 on the batched path at the smallest h / 8:
// meta.json precision_reference_check), its cost (wall time: minimum, and the median of
// 7 interleaved runs, 3 in --quick, with its interval and coverage; RHS component
// evaluations) and its CVODE counters, and its evaluation path (`batched`: rk4 and
// mr-euler-forward; `scalar`: rk4/scalar and the rest), in precision.csv.  Every sweep is
// extended on its loose side to its limit (SPEC 3).  precision_bands.csv: per path (issue
// 32: batched against batched, scalar against scalar) and decade 1e-1 .. 1e-8, every
// line's cost at equal accuracy (its cost to reach error <= the decade, SPEC 3, else "not
// reached"), ranked, with the factor's interval, its coverage and the verdict
// (comparison/crossover_bands.h).  mr-euler-forward runs on both paths (its scalar line
// `mr-euler-forward/m=4/scalar`, issue 32 item 8), so each path has a multirate and a
// single-rate fixed-step explicit line; precision_verdicts.csv: per path, metric, cost
// measure and decade, the cheapest multirate line against the cheapest single-rate line
// of that path (CompareAtBands), with the factor's interval and SPEC 3's verdict.

#include "studies/study.h"

namespace quadmr {

struct ScalePrecisionSettings {
  int N = 1000;
  double t_final = 5.0, output_dt = 0.5, reference_rtol = 1e-12;
  int runs = 7, m = 4;
  std::vector<double> h, H, rtol;
  std::vector<double> imex_rtol;  // arkode-imex's own sweep (default: rtol's)
};

// Reads [scale] precision_* keys and checks them (work bounded by the limits) before
// any work; its resolved values go to meta.json as "precision_settings".
ScalePrecisionSettings ReadScalePrecisionSettings(StudyContext& ctx);
// Runs the sweep and writes precision.csv.
void RunScalePrecision(StudyContext& ctx, const ScalePrecisionSettings& st);
// The [scale] keys ReadScalePrecisionSettings reads.
const std::vector<std::string>& ScalePrecisionKeys();

}  // namespace quadmr
