#pragma once
// Convergence orders on kpr (SPEC 1.4) against its analytic solution, with SUNDIALS'
// published errors of ark_kpr_mri.c beside ours where the settings match (issue 12).
//
// Error: the example's own metric, the RMS over the outputs t = 0.1, 0.2, ..., 5 of
// both components' errors (its "total error").  The swept step h is the step of a
// single-rate method and the slow step H of a multirate one (fast step h / m, m fixed,
// so the slow and the fast error shrink together); observed_order between consecutive
// points of one method, log(e_prev / e) / log(h_prev / h).

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "simulation/registry.h"

namespace quadmr {

struct KprOrderSettings {
  std::vector<double> h;  // swept steps (single-rate h, multirate H), decreasing
  int m = 100;            // the example's hs / hf = w
  std::vector<std::string> mr_strategies;             // interp, forward, backward
  std::vector<std::pair<std::string, std::string>> mri;  // (coupling, inner table)
  std::filesystem::path examples_dir;  // where ark_kpr_mri*.out are (may be absent)
};

struct KprOrderRow {
  std::string method;  // euler, rk4, mr-euler-<s>/m=<m>, arkode-mri/<coupling>/<inner>
  double h = 0;
  int m = 1;
  double error = 0;           // +inf when the run failed
  double observed_order = 0;  // NaN for a method's first point or after a failure
  std::string status;
  std::optional<double> published_error;  // SUNDIALS' total error at the same settings
  std::string published_file;
};

std::vector<KprOrderRow> KprOrders(const Registry& registry, const KprOrderSettings& settings);

// One published run of ark_kpr_mri.c: its coupling and inner table (for the explicit
// solve types 0, 5, 6; others are left out), hs, hf, G, w, e and total error.
struct PublishedKpr {
  std::string file, coupling, inner_table;
  double hs = 0, hf = 0, G = 0, w = 0, e = 0, total_error = 0;
};
std::vector<PublishedKpr> ReadPublishedKpr(const std::filesystem::path& dir);

}  // namespace quadmr
