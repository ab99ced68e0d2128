// quadmr: the command-line front end (SPEC 6.1).
//   quadmr list | simulate | study | report      (--help on each)

#include <CLI/CLI.hpp>
#include <cstdlib>
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <fstream>
#include <iostream>
#include <sys/wait.h>

#include "simulation/problem.h"
#include "simulation/config.h"
#include "core/errors.h"
#include "simulation/registry.h"
#include "studies/study.h"
#include "studies/study_common.h"

namespace quadmr {
namespace {

std::string Join(const std::vector<std::string>& v, const char* sep = ", ") {
  return fmt::format("{}", fmt::join(v, sep));
}

int List(const Registry& registry) {
  std::cout << "models:\n";
  for (const auto& name : registry.model_names()) {
    const ModelInfo& m = registry.model(name);
    std::cout << "  " << m.name << ": " << m.description << "\n"
              << "    states: " << Join(m.state_names) << "\n";
    std::vector<std::string> params;
    for (const auto& [k, v] : m.params)
      params.push_back(m.uses_airframe ? k : fmt::format("{} = {}", k, v));
    std::cout << "    params: " << Join(params) << (m.uses_airframe ? " (from the airframe)" : "")
              << "\n";
    if (!m.controller.empty()) {
      std::vector<std::string> gains;
      for (const auto& [k, v] : m.controller) gains.push_back(fmt::format("{} = {}", k, v));
      std::cout << "    controller: " << Join(gains) << "\n";
    }
    std::cout << "    partitions (fast states; default " << m.default_partition << "):\n";
    for (const auto& [pname, fast] : m.partitions)
      std::cout << "      " << pname << ": {" << Join(fast) << "}\n";
    std::cout << "    scenarios (default " << m.default_scenario << "):\n";
    for (const auto& s : m.scenarios)
      std::cout << fmt::format("      {}: {}; t in [{}, {}], output_dt {}\n", s.name,
                               s.description, s.t0, s.t_final, s.output_dt);
  }
  std::cout << "airframes:\n";
  for (const auto& name : registry.airframe_names()) {
    std::vector<std::string> values;
    for (const auto& [k, v] : registry.airframe(name)) values.push_back(fmt::format("{} = {}", k, v));
    std::cout << "  " << name << ": " << Join(values) << "\n";
  }
  std::cout << "integrators:\n";
  for (const auto& i : IntegratorCatalog())
    std::cout << fmt::format("  {}: {}\n    parameters: {}; defaults: {}\n", i.name,
                             i.description, Join(i.parameters), i.defaults);
  std::cout << "studies:\n";
  for (const auto& s : StudyCatalog()) std::cout << "  " << s.name << ": " << s.description << "\n";
  return 0;
}

Config LoadConfig(const Registry& registry, const std::string& path,
                  const std::vector<std::string>& sets) {
  return ParseConfig(registry, LoadConfigTable(path.empty() ? std::nullopt
                                                            : std::optional<std::string>(path),
                                               sets));
}

int Simulate(const Registry& registry, const std::string& config_path,
             const std::vector<std::string>& sets, const std::string& out_path) {
  const Config config = LoadConfig(registry, config_path, sets);
  for (const auto& key : UnusedOptionKeys(config.integrator))
    std::cerr << fmt::format("quadmr simulate: warning: integrator.{} is not used by {}\n", key,
                             config.integrator.name);
  const auto problem = BuildProblem(registry, config);
  const Partition partition = ResolvePartition(registry, config);
  auto run = problem->Prepare(config.integrator, partition);
  const OutputGrid grid = problem->Grid(problem->output_dt(), run->macro_step());
  const RunResult result = run->Run(grid, /*record=*/true);

  std::ofstream file;
  if (out_path != "-") {
    file.open(out_path);
    if (!file) throw InputError("--out: cannot write '" + out_path + "'");
  }
  std::ostream& out = out_path == "-" ? std::cout : file;
  out << "t";
  for (const auto& s : problem->state_names()) out << "," << s;
  out << "\n";
  for (size_t k = 0; k < result.t.size(); ++k) {
    out << FormatNumber(result.t[k]);
    for (Eigen::Index i = 0; i < result.y.cols(); ++i)
      out << "," << FormatNumber(result.y(static_cast<Eigen::Index>(k), i));
    out << "\n";
  }
  out.flush();
  const RunStats& s = result.stats;
  std::cerr << fmt::format(
      "quadmr simulate: {} on {} ({} partition): {} rows, steps slow/fast {}/{}, rhs components "
      "slow/fast {}/{}, {:.3f} ms\n",
      result.integrator, config.model, partition.name, result.t.size(), s.steps_slow,
      s.steps_fast, s.rhs_components_slow, s.rhs_components_fast, 1e3 * s.wall_time_s);
  if (!result.status.ok) {
    std::cerr << "quadmr simulate: " << result.status.Describe(problem->state_names())
              << " (rows up to the failure were written)\n";
    return 1;
  }
  return 0;
}

int Study(const Registry& registry, const std::string& name, const std::string& config_path,
          const std::vector<std::string>& sets, const std::string& out_dir, bool quick) {
  const Config config = LoadConfig(registry, config_path, sets);
  std::vector<const StudyInfo*> todo;
  if (name == "all") {
    for (const auto& s : StudyCatalog()) todo.push_back(&s);
  } else {
    for (const auto& s : StudyCatalog())
      if (s.name == name) todo.push_back(&s);
    if (todo.empty()) {
      auto valid = StudyNames();
      valid.push_back("all");
      ThrowUnknownChoice("study", name, valid);
    }
  }
  Progress progress;
  std::vector<std::string> failed;
  for (const StudyInfo* s : todo)
    if (!RunStudy(*s, registry, config, out_dir, quick, progress)) failed.push_back(s->name);
  std::cerr << fmt::format("quadmr study: results in {}/\n", out_dir);
  if (!failed.empty()) {
    std::cerr << "quadmr study: failed: " << Join(failed) << "\n";
    return 1;
  }
  return 0;
}

int Report(const std::string& results, const std::string& out) {
  const std::string script = std::string(QUADMR_SOURCE_DIR) + "/report/make_report.py";
  const std::string cmd =
      fmt::format("/usr/bin/python3 '{}' --results '{}' --out '{}'", script, results, out);
  const int status = std::system(cmd.c_str());
  if (status == -1) throw std::runtime_error("report: cannot run /usr/bin/python3");
  return WIFEXITED(status) ? WEXITSTATUS(status) : 1;
}

}  // namespace
}  // namespace quadmr

int main(int argc, char** argv) {
  using namespace quadmr;
  CLI::App app{"quadmr: multirate integration methods for quadrotor simulation"};
  app.require_subcommand(1);

  app.add_subcommand("list", "list models, airframes, partitions, scenarios, integrators, studies");

  std::string config_path, out_path = "-";
  std::vector<std::string> sets;
  auto* sim = app.add_subcommand("simulate", "integrate one configuration and write a CSV");
  sim->add_option("--config", config_path, "TOML configuration file")->check(CLI::ExistingFile);
  sim->add_option("--set", sets, "override KEY=VALUE (VALUE parsed as TOML; a.b=v is [a] b = v)");
  sim->add_option("--out", out_path, "output CSV (header t,<states>); - for stdout")
      ->capture_default_str();

  std::string study_name, study_out = "results";
  bool quick = false;
  auto* study = app.add_subcommand("study", "run a study (or all) and write DIR/NAME/");
  study->add_option("name", study_name, "study name or 'all'")->required();
  study->add_option("--config", config_path, "TOML configuration file")->check(CLI::ExistingFile);
  study->add_option("--set", sets, "override KEY=VALUE");
  study->add_option("--out", study_out, "results directory")->capture_default_str();
  study->add_flag("--quick", quick, "shorter sweeps and fewer repetitions (tests, CI)");

  std::string results_dir = "results", report_out = "report/out";
  auto* report = app.add_subcommand("report", "turn a results directory into an HTML report");
  report->add_option("--results", results_dir, "results directory")->capture_default_str();
  report->add_option("--out", report_out, "output directory")->capture_default_str();

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    Registry registry = Registry::BuiltIn();
    if (app.got_subcommand("list")) return List(registry);
    if (app.got_subcommand(sim)) return Simulate(registry, config_path, sets, out_path);
    if (app.got_subcommand(study))
      return Study(registry, study_name, config_path, sets, study_out, quick);
    if (app.got_subcommand(report)) return Report(results_dir, report_out);
  } catch (const InputError& e) {
    std::cerr << "quadmr: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "quadmr: error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
