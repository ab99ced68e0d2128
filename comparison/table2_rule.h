#pragma once
// The paper's rule for Table 2 (SPEC 4.2), shared by the table2 and worst-variable
// studies: for a strategy at factor m, the largest H of a set with e_pos below a
// threshold, e_pos being SPEC 3's max position relative error on the method's own
// macro mesh t_n (output_dt = H) against the paper reference (RK4, h = 0.001).

#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "comparison/run_support.h"

namespace quadmr {

// One H the rule tried.
struct SearchPoint {
  std::string strategy;  // short name: interp, forward, backward
  std::string set;       // name of the H set ("paper", "wide")
  double H = 0;
  int m = 0;
  double e_pos = 0;        // against the paper reference; +inf when the run failed
  double e_pos_exact = 0;  // against the exact reference (NaN without it)
  bool chosen = false;
  std::string status;  // "ok" or "failed"
  std::string reason;  // why it failed, or why it was chosen although above threshold
};

struct SearchResult {
  std::vector<SearchPoint> points;  // in the order of the set
  double chosen_H = 0;
  // False when no H met the threshold; the smallest H of the set is then used (and
  // marked chosen with that reason), so that the four cases can still be reported.
  bool met_threshold = false;
};

// The problem a macro step H runs on.  The paper's H all divide the span [0, 5] s; the
// wide set's fill 0.11 ... 0.19 does not, and a last shortened step would not be the
// method at H.  So such an H runs on [t0, t0 + floor(span / H) H], the last whole macro
// step inside the span, and its e_pos is taken on that macro mesh (every t_n <= t_final
// of the full-span run).  Problems are built from the configuration on demand and kept.
class SpanProblems {
 public:
  SpanProblems(const Registry& registry, Config config);
  const Problem& full() const { return *full_; }
  // The full problem when H divides its span, else the one on the shorter span.
  const Problem& ForStep(double H);

 private:
  const Registry& registry_;
  Config config_;
  std::unique_ptr<Problem> full_;
  std::map<std::int64_t, std::unique_ptr<Problem>> shorter_;  // by whole steps of 1e-9 s
};

// t0 + floor((t_final - t0) / H) H, with round-off tolerance (t_final itself when H
// divides the span).
double WholeStepEnd(const Problem& problem, double H);

using ProblemForStep = std::function<const Problem&(double H)>;

// Runs every H of `H_set` (each validated with RequireSampleable, also H/2, since the
// four cases halve it) and applies the rule.
// problem_for(H) gives the problem each H runs on; the overload taking one problem runs
// every H on it.
SearchResult SearchLargestH(const ProblemForStep& problem_for, const Partition& partition,
                            const std::string& strategy, const std::string& set_name,
                            const std::vector<double>& H_set, int m, double threshold,
                            const References& refs);
SearchResult SearchLargestH(const Problem& problem, const Partition& partition,
                            const std::string& strategy, const std::string& set_name,
                            const std::vector<double>& H_set, int m, double threshold,
                            const References& refs);

// Validates an H set for the rule and its four cases (field names the config key).
// With whole_span_only = false an H (and H/2) need only be whole multiples of the
// reference step no longer than the span (SpanProblems runs them on a shorter span).
void RequireTable2Set(const std::string& field, const std::vector<double>& H_set,
                      const Problem& problem, bool whole_span_only = true);

// Single-rate runs at matched accuracy (issue 12): for a Table 2 case with macro step H
// and error target, the largest step of the grid h = H / k, k = 1, 2, ..., h >= h_min
// (every step dividing the case's macro mesh t_n = n H, so the error is taken on the
// same points as the case's) whose e_pos against the paper reference on that mesh is
// <= target.  k grows from 1 and stops at the first match, so the answer is the largest
// such step of the grid, whether or not the error is monotone in h.
struct MatchedStep {
  bool found = false;
  double h = 0;
  int k = 0;                  // h = H / k
  double e_pos_paper = 0;     // of the run at h, on the mesh n H
  int tried = 0;              // grid steps run
};
MatchedStep LargestStepWithin(const Problem& problem, const std::string& integrator, double H,
                              double target, double h_min, const References& refs);

}  // namespace quadmr
