#pragma once
// The paper's rule for Table 2 (SPEC 4.2), shared by the table2 and worst-variable
// studies: for a strategy at factor m, the largest H of a set with e_pos below a
// threshold, e_pos being SPEC 3's max position relative error on the method's own
// macro mesh t_n (output_dt = H) against the paper reference (RK4, h = 0.001).

#include <optional>
#include <string>
#include <vector>

#include "studies/runs/run_support.h"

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

// Runs every H of `H_set` (each validated with RequireSampleable, also H/2, since the
// four cases halve it) and applies the rule.
SearchResult SearchLargestH(const Problem& problem, const Partition& partition,
                            const std::string& strategy, const std::string& set_name,
                            const std::vector<double>& H_set, int m, double threshold,
                            const References& refs);

// Validates an H set for the rule and its four cases (field names the config key).
void RequireTable2Set(const std::string& field, const std::vector<double>& H_set,
                      const Problem& problem);

}  // namespace quadmr
