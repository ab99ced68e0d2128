#pragma once
// `quadmr advise` and quadmr::Advise (SPEC 4.10): which integrator to use for one
// registered model (built-in or registered by a user's program) at a target error.
//
// Lines: every integrator of the catalog, chosen by its traits, so that a new one is
// picked up without an edit here: a multirate one on every partition of the model with
// fast states (over rtol = atol when it is adaptive, else over H at m = 4 and 16), a
// single-rate one over rtol = atol when it is adaptive, else over h.  An integrator that
// does not take the model with its default options (e.g. an implicit one on a model
// without a Jacobian) is left out with the reason.
//
// Bounded sweeps: each line walks from its loose end (h or H = the span, then its
// divisors j output_dt, each run on its own mesh, then output_dt; rtol = 0.5)
// to tighter values (h on the output grid, 2-2.5x per step; rtol by 10x) until its
// error is below the target, round-robin over the lines, so that every line gets its
// bracketing pair before any gets more; a point whose predicted time would pass the
// sweep's share of the budget is not run (the line's note says so).  Then only each
// line's two bracketing points are timed, in interleaved rounds (at least 7, up to 15
// when half the budget's rest allows them; fewer when it does not: the note says so).
//
// The answer at equal accuracy (SPEC 3, comparison/crossover_bands.h): each line's
// cost interpolated log-log between its two bracketing points (median of the runs, with
// the distribution-free interval and its coverage); a line that does not bracket the target is "not
// reached".  The cheapest line, its factor over the runner-up of another family with
// interval, the verdict (winner only when the whole interval lies above 1.1, else tie),
// and whether a multirate line is the cheapest or within a tie of it.
//
// The recommendation is runnable as printed and confirmed by one more run (ConfirmedRun):
// its measured error and cost stand beside the interpolated ones, with the command line
// that runs it (advice.csv: runnable_settings, confirmed_*, command).

#include <filesystem>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "simulation/registry.h"
#include "comparison/crossover_bands.h"

namespace quadmr {

struct AdviseOptions {
  std::string model;             // a registered model
  double error = 1e-3;           // target error in `metric`
  std::string metric;            // "e_pos" | "global"; empty: e_pos with position states
  double budget_s = 60;          // the whole run, reference included
  // The model's configuration as `quadmr simulate` takes it (--set KEY=VALUE), e.g.
  // params.tau_m=0.005; model is set from `model`.
  std::vector<std::string> sets;
  // DIR: writes DIR/advise/advice.csv and meta.json; empty: no files.
  std::filesystem::path out_dir;
  bool quiet = false;            // no progress on stderr
};

// The recommendation run once more (issue 32, item 6).  Its setting is runnable as
// printed: a fixed (macro) step h = output_dt / k (k = 2^a 5^b, the largest such step not
// above the interpolated one, so output_dt is a whole multiple of it: SPEC 6.2; above
// output_dt, the largest j output_dt dividing the span, with output_dt = h), or a
// tolerance rounded down to two significant digits.  It is measured as the sweeps'
// points are (its error against the same exact reference, its wall time the median of
// interleaved timed runs); when it misses the target (or fails), the advice falls back
// to the nearest measured run of the line that reaches it (a point of the sweep, on the
// output grid) and says so.  `command` runs it: `quadmr simulate --set ...`.
struct ConfirmedRun {
  // "confirmed" (the runnable setting reaches the target), "fallback" (it missed; the
  // nearest measured run reaching the target is the advice), "failed" (it missed and no
  // measured run reaches it), "not run" (the budget); empty: no recommendation.
  std::string status;
  std::string settings;  // runnable as printed ("h=0.0125", "H=0.05 m=4", "rtol=atol=0.0003")
  double parameter = std::numeric_limits<double>::quiet_NaN();
  double error = std::numeric_limits<double>::quiet_NaN();  // measured, in the advice's metric
  Cost cost;      // measured wall time (us): median of the timed runs with its interval
  int runs = 0;   // its timed runs
  double rhs_equivalents = std::numeric_limits<double>::quiet_NaN();  // its full-RHS equivalents
  std::string command;  // quadmr simulate --set ... --out advice_run.csv
  std::string note;     // what missed, and the fallback
};

struct AdviceLine {
  std::string method;     // the integrator's name
  std::string label;      // method with its fixed settings ("mr-euler-forward/m=4")
  std::string partition;
  bool multirate = false;
  std::string parameter_name;  // h, H or rtol
  RankedLine ranked;           // cost at the target, rank, factor, verdict
  std::string settings;        // "H=0.0123 m=4" at the interpolated parameter
  int points = 0;              // swept points
  std::string note;            // why not reached / not run
  ConfirmedRun confirmed;      // rank 1 only (the recommendation), else empty
  // The same ranking in full-RHS equivalents (issue 32 item 2): the line's cost to reach
  // the target in RHS components / the state dimension, interpolated log-log on the same
  // rule over all its swept points (a count: exact, no interval, so a win needs a factor
  // above 1.2), its rank, factor and verdict in that measure.
  RankedLine ranked_rhs;
  std::vector<SweepMeasurement> swept;  // the line's points (its error, counters, timing)
};

struct Advice {
  std::string model, metric;  // metric as given ("e_pos" or "global")
  double error = 0;
  std::vector<AdviceLine> lines;  // ranked: reached ones by cost, then the others
  std::vector<std::string> left_out;  // integrators that do not take the model, with why
  bool multirate_within_tie = false;
  double elapsed_s = 0;
  int timed_runs = 0;  // interleaved rounds of the bracketing points
  // Runs stopped at the budget's deadline (core/interrupt.h), each named: a sweep point
  // ("erk on full at rtol = 0.1 (sweep)") or the timing rounds; said in the answer.
  std::vector<std::string> cut_by_budget;
  std::string answer;  // the recommendation in one paragraph
  int dim = 0;         // the state dimension (full-RHS equivalents = components / dim)
  // The cheapest line, nullptr when no line reaches the target.
  const AdviceLine* best() const {
    return !lines.empty() && lines.front().ranked.rank == 1 ? &lines.front() : nullptr;
  }
  // The cheapest line in full-RHS equivalents (it may differ from best()), or nullptr.
  const AdviceLine* best_in_rhs() const {
    for (const auto& l : lines)
      if (l.ranked_rhs.rank == 1) return &l;
    return nullptr;
  }
};

// Checks the options (one InputError naming the field and the valid choices, before any
// work), runs the sweeps and returns the answer; with out_dir, writes the files.
Advice Advise(const Registry& registry, const AdviseOptions& options);

// The same-code single-rate baseline (`esdirk`: mri-adaptive's ESDIRK on the whole state)
// at the target over line `l`, in wall time (`rhs` false) or in full-RHS equivalents
// (`rhs` true): its cost / l's, with interval; nan when either does not reach the target
// or the advice has no esdirk line.
Factor FactorOverSameCodeBaseline(const Advice& a, const AdviceLine& l, bool rhs = false);

// The same as study `advise` of `quadmr study` (and `all`): [advise] model (default the
// config's model, with the config's params), error (1e-3), metric, budget (60 s;
// --quick 10 s); writes DIR/advise/advice.csv.
struct StudyContext;
void RunAdviseStudy(StudyContext& ctx);
const std::vector<std::string>& AdviseSettingsKeys();

}  // namespace quadmr
