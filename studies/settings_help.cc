#include "studies/settings_help.h"

#include <algorithm>
#include <fmt/format.h>
#include <map>

#include "studies/study.h"

namespace quadmr {

namespace {

using Lines = std::map<std::string, std::string>;

// Defaults as the studies read them (--quick: the shorter value after "quick").
const std::map<std::string, Lines>& Descriptions() {
  static const std::map<std::string, Lines> d = {
      {"eigen",
       {{"dt", "spacing of the analysis times in s (default 0.05, quick 1; whole seconds always in)"},
        {"times", "explicit analysis times, a list (replaces dt)"}}},
      {"table2",
       {{"H_paper", "the paper's macro steps H (default [0.10, 0.05, 0.04, 0.02, 0.01])"},
        {"H_wide", "the wider H set, up to 0.5 around the stability limit"},
        {"m", "multirate factor of the search (default 2; the cases also use 2m)"},
        {"partition", "partition searched (default: the config's)"},
        {"robustness_seeds", "seeds of the scenario variants (default 1 .. 8, quick [1, 2])"},
        {"runs", "timed runs per case (default 10, quick 2)"},
        {"single_rate_h_min", "smallest step of the single-rate comparison grid (default 1e-4)"},
        {"single_rate_methods", "single-rate methods beside each case (default [euler, rk4])"},
        {"strategies", "multirate strategies (default: interp, forward, backward)"},
        {"threshold", "e_pos bound of the rule (default 0.1, i.e. 10 %)"},
        {"warmup", "untimed runs before the timed ones (default 1)"}}},
      {"worst-variable",
       {{"H", "macro step (default: the one the Table 2 rule chooses)"},
        {"H_set", "H set of the rule (default the paper's [0.10, 0.05, 0.04, 0.02, 0.01])"},
        {"m", "multirate factor (default 2)"},
        {"paper_H", "the paper's Fig. 3 step, files with suffix _paper_H (default 0.05)"},
        {"partition", "partition (default: the config's)"},
        {"strategy", "multirate strategy (default forward)"},
        {"threshold", "e_pos bound of the rule (default 0.1)"}}},
      {"speedup",
       {{"euler_h", "euler's step sweep for the equal-accuracy comparison"},
        {"h", "fast step of both runs (default 0.001)"},
        {"m", "multirate factor (default 4, H = m h)"},
        {"partition", "partition (default: the config's)"},
        {"rk4_h", "rk4's step sweep for the equal-accuracy comparison"},
        {"robustness_seeds", "seeds of the scenario variants (default 1 .. 8, quick [1, 2])"},
        {"runs", "timed runs per method (default 20, quick 3)"},
        {"strategy", "multirate strategy (default forward)"},
        {"warmup", "untimed runs before the timed ones (default 1)"}}},
      {"work-precision",
       {{"adaptive_mr_couplings", "couplings of the adaptive multirate lines (default [ERK33a, ERK45a])"},
        {"adaptive_mr_inner", "inner methods of mri-adaptive (default [erk, dirk])"},
        {"adaptive_mr_rtol", "rtol = atol sweep of mri-adaptive (default 1e-3 .. 1e-10, quick [1e-4, 1e-7])"},
        {"cvode_methods", "CVODE methods (default [BDF])"},
        {"cvode_rtol", "CVODE rtol = atol sweep (default 1e-3 .. 1e-10, quick [1e-4, 1e-8])"},
        {"erk_rtol", "arkode-erk rtol = atol sweep (default 1e-3 .. 1e-10, quick [1e-4, 1e-7])"},
        {"erk_tables", "ERK tables (default Dormand-Prince 7(4)5, Bogacki-Shampine 4(2)3)"},
        {"imex_partitions", "partitions of arkode-imex (default: mri_partitions')"},
        {"imex_rtol", "arkode-imex rtol = atol sweep (default 1e-3 .. 1e-10, quick [1e-4, 1e-7])"},
        {"imex_tables", "ARK tables (default [ARK324L2SA, ARK436L2SA], quick the first)"},
        {"kpr_examples_dir", "SUNDIALS' installed kpr example outputs (kpr's orders; built-in models only)"},
        {"kpr_h", "slow steps of kpr's orders (default [0.01, 0.005, 0.002, 0.001], quick three)"},
        {"kpr_m", "multirate factor of kpr's orders (default 100)"},
        {"lowest_decade", "lowest error decade of the cheapest-per-decade summary (default 1e-10)"},
        {"mr_H", "macro step sweep of the mr-euler lines (default 0.1 .. 0.0002, quick [0.05, 0.01])"},
        {"mr_m", "multirate factors of the mr-euler lines (default [2, 4, 8])"},
        {"mr_strategies", "mr-euler strategies (default: interp, forward, backward)"},
        {"mri_H", "macro step sweep of arkode-mri (default 0.1 .. 0.002, quick [0.05, 0.01])"},
        {"mri_couplings", "MRI couplings, COUPLING or COUPLING/INNER_TABLE (default [MIS_KW3, MRI_GARK_ERK45a])"},
        {"mri_inner_table", "inner table of every arkode-mri line (default: the coupling's)"},
        {"mri_m", "fast steps per slow step of arkode-mri (default 4)"},
        {"mri_partitions", "partitions of arkode-mri (default: those with fast states and the splits)"},
        {"output_dt", "common output grid of the error (default 0.1)"},
        {"runs", "timed runs per point (default 5, quick 3)"},
        {"scenarios", "scenarios (default [step, aggressive]; a model without them: its default scenario)"},
        {"warmup", "untimed runs before the timed ones (default 1)"}}},
      {"stability",
       {{"a", "linear2's a for the stability region (default: the model's)"},
        {"b", "linear2's b (default: the model's)"},
        {"c", "linear2's c (default: the model's)"},
        {"d", "linear2's d (default: the model's)"},
        {"m", "multirate factors (default [1, 2, 4, 8])"},
        {"times", "linearisation times (default: the scenario's)"},
        {"rho_points", "points of the spectral radius curve (default 120, quick 24)"},
        {"rho_h_min", "smallest H of the spectral radius curve (default 1e-3)"},
        {"scan_ratio", "grid ratio of the hmax scan (default 1.005, quick 1.05)"},
        {"scan_h_first", "first H of the hmax scan (default 1e-4)"},
        {"region_h_points", "H points of the stability region (default 120, quick 24)"},
        {"region_a", "range [lo, hi] of linear2's a in the region (default [-4 max(|a|, 1), 0])"},
        {"region_a_points", "a points of the stability region (default 81, quick 17)"}}},
      {"crossover",
       {{"H", "macro step sweep of the multirate lines (default 0.05 .. 0.0005, quick three)"},
        {"h", "step sweep of the single-rate lines (default 0.005 .. 5e-5, quick three)"},
        {"lowest_decade", "lowest error decade compared (default 1e-8)"},
        {"methods", "methods compared (default euler, rk4, arkode-erk, cvode, arkode-imex and the multirate lines on rotors)"},
        {"output_dt", "common output grid of the error (default 0.1)"},
        {"rtol", "rtol sweep of the adaptive methods (default 1e-3 .. 1e-10, quick three)"},
        {"runs", "timed runs per point (default 5, quick 3)"},
        {"scenario", "scenario of quadrotor-rotors (default step)"},
        {"tau_m", "rotor lag time constants swept (default 0.072 .. 0.0001, quick [0.02, 0.002, 0.0005])"},
        {"warmup", "untimed runs before the timed ones (default 1)"}}},
      {"scale",
       {{"H", "macro step of the multirate runs (default 4e-3)"},
        {"N", "swarm sizes (default [1, 10, 100, 1000, 10000], quick without 10000)"},
        {"dense_max_N", "largest N run with the dense linear solver (default 200, quick 100)"},
        {"h", "step of the fixed-step runs (default 1e-3)"},
        {"m", "multirate factor (default 4)"},
        {"rtol", "rtol of the adaptive runs (default 1e-6)"},
        {"t_final", "span in s (default 5, quick 1)"},
        {"precision_N", "swarm size of the precision sweep (default 1000, quick 100)"},
        {"precision_t_final", "span of the precision sweep (default 5, quick 1)"},
        {"precision_output_dt", "output grid of the precision sweep (default 0.5, quick 0.1)"},
        {"precision_reference_rtol", "rtol of its reference (default 1e-12)"},
        {"precision_runs", "timed runs per point (default 5, quick 3)"},
        {"precision_m", "multirate factor (default 4)"},
        {"precision_h", "step sweep (default [0.01, 0.005, 0.0025])"},
        {"precision_H", "macro step sweep (default [0.02, 0.01, 0.005])"},
        {"precision_rtol", "rtol sweep of the adaptive methods (default [1e-4, 1e-6, 1e-8], quick [1e-4, 1e-6])"},
        {"precision_imex_rtol", "rtol sweep of arkode-imex (default: precision_rtol)"}}},
      {"fleet",  // issue 34 (studies/fleet.cc)
       {{"N", "fleet sizes (default [100, 1000, 10000, 100000], quick [100, 1000])"},
        {"active", "fractions of active vehicles, params.active (default [0.01, 0.1, 1])"},
        {"seed", "params.seed of every fleet (default 1)"},
        {"t_final", "span in s (default 1, quick 0.5)"},
        {"output_dt", "output grid of the errors in s (default 0.1)"},
        {"runs", "interleaved timed rounds per point (default 7, quick 3)"},
        {"sweep_max_N", "largest N with a work-precision sweep (default 10000, quick 100)"},
        {"solver_max_N", "largest N with cvode and mri-adaptive (default 1000, quick 100)"},
        {"erk_global_max_work", "erk-global only where start times x N <= this (default 1e7, quick 1e4)"},
        {"reference_h", "largest step of the rk4 reference (default 5e-4)"},
        {"euler_h", "euler's step sweep (default [0.01, 0.005, 0.0025])"},
        {"heun_h", "heun's step sweep (default [0.01, 0.005, 0.0025])"},
        {"rk4_h", "rk4's step sweep (default [0.02, 0.01, 0.005])"},
        {"rtol", "mr-fleet's and erk-global's rtol sweep, atol = 1e-3 rtol (default [1e-2 .. 1e-5])"},
        {"solver_rtol", "cvode's and mri-adaptive's rtol = atol sweep (default [1e-3, 1e-5, 1e-7])"},
        {"cost_h", "step of the fixed-step cost rows (default 0.02)"},
        {"cost_rtol", "rtol of the adaptive cost rows (default 1e-3)"},
        {"cost_runs", "timed runs per cost row (default 3)"}}},
      {"advise",
       {{"budget", "seconds for the whole run (default 60, quick 10)"},
        {"error", "target error, a fraction (default 1e-3)"},
        {"metric", "e_pos | global (default: e_pos where the model has position states)"},
        {"model", "model advised on (default: the config's)"}}},
  };
  return d;
}

const StudyInfo* Find(const std::string& study) {
  for (const auto& s : StudyCatalog())
    if (s.name == study) return &s;
  return nullptr;
}

}  // namespace

std::vector<std::pair<std::string, std::string>> StudySettingsDescriptions(const std::string& study) {
  const StudyInfo* info = Find(study);
  if (info == nullptr) return {};
  const auto& all = Descriptions();
  const auto table = all.find(study);
  std::vector<std::pair<std::string, std::string>> out;
  for (const auto& key : info->settings) {
    std::string line = "(no description)";
    if (table != all.end() && table->second.count(key)) {
      line = table->second.at(key);
    } else if (study == "work-precision" && key.ends_with("_h")) {
      // One step sweep per registered single-rate fixed-step method (rk4_h, heun_h, ...).
      std::string method = key.substr(0, key.size() - 2);
      std::replace(method.begin(), method.end(), '_', '-');
      line = "step sweep of " + method + " (default rk4's, first-order methods euler's)";
    } else if (study == "control") {
      line = "see control/settings.h (the settings families) and control/control_table.h";
    }
    out.emplace_back(key, line);
  }
  return out;
}

std::string StudySettingsHelp(const std::string& study) {
  const StudyInfo* info = Find(study);
  if (info == nullptr)
    return "Settings: `quadmr study NAME --help` lists study NAME's [NAME] keys (set in a "
           "config table or as --set NAME.KEY=VALUE).";
  std::string text = fmt::format("Study {}: {}\nSettings [{}] (--set {}.KEY=VALUE):\n", info->name,
                                 info->description, info->name, info->name);
  size_t width = 0;
  for (const auto& key : info->settings) width = std::max(width, key.size());
  for (const auto& [key, line] : StudySettingsDescriptions(study))
    text += fmt::format("  {:<{}}  {}\n", key, width, line);
  return text;
}

}  // namespace quadmr
