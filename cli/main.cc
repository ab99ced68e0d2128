// quadmr: the command-line front end (SPEC 6.1).
//   quadmr list | simulate | study | report | advise | control | check-model  (--help on each)

#include <algorithm>
#include <CLI/CLI.hpp>
#include <pthread.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <iostream>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string_view>
#include <thread>

#include "child_process.h"
#include "simulation/problem.h"
#include "simulation/config.h"
#include "core/errors.h"
#include "evaluation/check_model.h"
#include "parallel/ranks.h"
#include "simulation/registry.h"
#include "studies/advise.h"
#include "studies/study.h"
#include "output/study_common.h"
#include "studies/commands.h"
#include "control/control_table.h"
#include "control/application.h"
#include "control/predictor_registry.h"
#include "control/vehicle_model.h"
#include "studies/settings_help.h"
#include "output/result_file.h"
#include "simulation/limits.h"
#include "simulation/swarm_spec.h"
#ifdef QUADMR_HAVE_DISTRIBUTED
#include "distributed/distributed_swarm.h"
#include "models/swarm.h"
#endif

namespace quadmr {
namespace {

// The end of the run is one lock (EndOfRun) shared by the main thread and the signal
// thread: whichever takes it first ends the process.  A signal taken before the main
// thread has its answer therefore always ends with 128 + the signal, never with the
// answer and exit 0 (issue 37: an early SIGINT into advise printed "no integrator
// reached the target" with exit 0).
std::mutex& EndOfRun() {
  // Never destroyed: it is still locked when the process exits.
  static std::mutex* m = new std::mutex;
  return *m;
}

// The main thread's end: once it holds the lock, a later signal waits for the exit.
// When the signal thread took it first, this blocks until that thread ends the process.
int EndRun(int exit_code) {
  static bool ended = false;  // (only the main thread calls this)
  if (!ended) EndOfRun().lock();  // never unlocked: the process ends right after
  ended = true;
  return exit_code;
}

std::string Join(const std::vector<std::string>& v, const char* sep = ", ") {
  return fmt::format("{}", fmt::join(v, sep));
}

// A model whose block follows a choice parameter (the swarm's vehicle): each other
// choice's block states and partitions, as ModelInfo::specialise makes them.
void ListChoiceVariants(const ModelInfo& m) {
  if (!m.specialise) return;
  for (const auto& [key, valid] : m.choice_params)
    for (size_t k = 1; k < valid.size(); ++k) {
      const ModelInfo v = SpecialisedModel(m, {{key, valid[k]}});
      std::cout << "    with " << key << " = \"" << valid[k] << "\": states of each block i: "
                << Join(v.block_state_names, ".i, ") << ".i; partitions (default "
                << v.default_partition << "):\n";
      for (const auto& [pname, fast] : v.partitions)
        std::cout << "      " << pname << ": {" << Join(fast) << "}\n";
    }
}

int List(const Registry& registry) {
  std::cout << "models:\n";
  for (const auto& name : registry.model_names()) {
    const ModelInfo& m = registry.model(name);
    std::cout << "  " << m.name << ": " << m.description << "\n";
    if (m.block_state_names.empty())
      std::cout << "    states: " << Join(m.state_names) << "\n";
    else  // a block model (the swarm): one block's names, suffixed .i for block i
      std::cout << "    states of each block i: " << Join(m.block_state_names, ".i, ") << ".i\n";
    // Effective values: a model with airframes takes them from its default airframe
    // (the config's default), so those are shown as they apply, with its name.
    std::vector<std::string> airframe_params, params;
    const Config defaults = ParseConfig(registry, toml::table{{"model", name}});
    const NamedValues* airframe = m.uses_airframe ? &registry.airframe(defaults.airframe) : nullptr;
    auto from_airframe = [&](const std::string& key) -> std::optional<double> {
      if (airframe)
        for (const auto& [k, v] : *airframe)
          if (k == key) return v;
      return std::nullopt;
    };
    for (const auto& [k, v] : m.params) {
      if (const auto a = from_airframe(k)) airframe_params.push_back(fmt::format("{} = {}", k, *a));
      else params.push_back(fmt::format("{} = {}", k, v));
    }
    for (const auto& [k, valid] : m.choice_params)
      params.push_back(fmt::format("{} = \"{}\" (one of {})", k, valid.front(), Join(valid)));
    if (!airframe_params.empty())
      std::cout << "    params (from airframe " << defaults.airframe << ", the default): "
                << Join(airframe_params) << "\n";
    if (!params.empty()) std::cout << "    params: " << Join(params) << "\n";
    if (!m.controller.empty()) {
      std::vector<std::string> gains;
      for (const auto& [k, v] : m.controller) gains.push_back(fmt::format("{} = {}", k, v));
      std::cout << "    controller: " << Join(gains) << "\n";
    }
    std::cout << "    partitions (fast states; default " << m.default_partition << "):\n";
    for (const auto& [pname, fast] : m.partitions)
      std::cout << "      " << pname << ": {" << Join(fast) << "}\n";
    if (!m.splits.empty()) {  // additive splits f = fS + fF (core/additive_split.h)
      std::vector<std::string> takers;
      for (const auto& i : IntegratorCatalog())
        if (i.traits.additive_split) takers.push_back(i.name);
      std::cout << "    additive splits (partition = \"split:NAME\"; taken by " << Join(takers)
                << "):\n";
      for (const auto& [sname, what] : m.splits)
        std::cout << "      split:" << sname << ": " << what << "\n";
    }
    ListChoiceVariants(m);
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
  return ParseStudyConfig(registry, LoadConfigTable(path.empty() ? std::nullopt
                                                                 : std::optional<std::string>(path),
                                                    sets));
}

void RequireOutPath(const std::string& path, const char* what) {
  if (path.empty()) throw InputError(fmt::format("--out: must name {} (got an empty path)", what));
}

// study and advise write DIR/NAME/: DIR must be a folder or not yet exist.
void RequireResultsDirectory(const std::string& path) {
  RequireOutPath(path, "a results directory");
  if (std::filesystem::exists(path) && !std::filesystem::is_directory(path))
    throw InputError(fmt::format("--out {}: is a file, not a results directory", EchoValue(path)));
}

// (append, not operator+ on std::string: GCC 12 gives a false -Wrestrict on the
// inlined concatenation.)
void WriteTable(ResultFile& out, const std::vector<std::string>& columns,
                const std::vector<double>& t, const Eigen::MatrixXd& rows) {
  std::string line = "t";
  for (const auto& s : columns) line.append(",").append(s);
  out.Write(line.append("\n"));
  for (size_t k = 0; k < t.size(); ++k) {
    line = FormatNumber(t[k]);
    for (Eigen::Index i = 0; i < rows.cols(); ++i)
      line.append(",").append(FormatNumber(rows(static_cast<Eigen::Index>(k), i)));
    out.Write(line.append("\n"));
  }
  out.Commit();
}

void WriteTrajectory(ResultFile& out, const std::vector<std::string>& state_names,
                     const RunResult& result) {
  WriteTable(out, state_names, result.t, result.y);
}

// The model's summary of each row (the swarm's centroid, formation error and tilt)
// in place of the states: SPEC 1.7's default output above 16 vehicles.
void WriteSummary(ResultFile& out, const Problem& problem, const RunResult& result) {
  std::string line = "t";
  for (const auto& s : problem.summary_columns()) line.append(",").append(s);
  out.Write(line.append("\n"));
  for (size_t k = 0; k < result.t.size(); ++k) {
    const auto row = static_cast<Eigen::Index>(k);
    const Eigen::VectorXd v = problem.SummaryRow(result.t[k], result.y.row(row).transpose());
    line = FormatNumber(result.t[k]);
    for (Eigen::Index i = 0; i < v.size(); ++i) line.append(",").append(FormatNumber(v[i]));
    out.Write(line.append("\n"));
  }
  out.Commit();
}

bool SummaryOutput(const Problem& problem, const std::string& output_kind) {
  return problem.has_summary() &&
         (output_kind == "summary" || (output_kind == "auto" && problem.summary_by_default()));
}

#ifdef QUADMR_HAVE_DISTRIBUTED
// Rank 0 opens the output before the run; every rank learns whether it could, so that
// no rank enters the run's collectives alone (0 ok, 1 bad input, 2 other failure).
std::optional<ResultFile> OpenOnRoot(const std::string& out_path) {
  std::optional<ResultFile> out;
  std::exception_ptr error;
  int code = 0;
  if (parallel::IsRoot()) {
    try {
      if (out_path == "-") out.emplace(ResultFile::StandardOutput());
      else out.emplace(out_path);
    } catch (const InputError&) {
      error = std::current_exception();
      code = 1;
    } catch (const std::exception&) {
      error = std::current_exception();
      code = 2;
    }
  }
  code = distributed::BroadcastFromRoot(code);
  if (error) std::rethrow_exception(error);
  if (code == 1) throw InputError("--out: rank 0 could not open the output");
  if (code == 2) throw std::runtime_error("--out: rank 0 could not open the output");
  return out;
}

// simulate with model = swarm under mpirun -np P > 1 (SPEC 6.4): the vehicles in
// blocks over the ranks, each rank building only its block (never the whole problem:
// no Problem, no whole state, no state names but on rank 0 for a states CSV); rank 0
// writes the same CSV as a serial run.
int SimulateDistributed(const Registry& registry, const Config& config,
                        const std::string& out_path, const std::string& output_kind) {
  const ProblemSpec spec = ResolveProblemSpec(registry, config);
  const distributed::SwarmSetup setup{AirframeFromParams(spec.params), GainsFromMap(spec.controller),
                                      spec.reference, SwarmParamsFromSpec(spec)};
  const int vehicles = setup.params.N;
  const int n = setup.params.vehicle == SwarmVehicle::kRotors ? kRotorsDim : kQuadrotorDim;
  const int ranks = parallel::Size();
  const std::optional<double> macro =
      distributed::CheckDistributable(config.integrator, vehicles, ranks);
  const double span = spec.t_final - spec.t0;
  const bool summary = output_kind == "summary" ||
                       (output_kind == "auto" && SwarmSummaryByDefault(vehicles));
  const std::vector<std::string> summary_columns = SwarmSummaryColumns();
  // Rank 0 keeps only the rows it writes (the summary's 6 columns, or every state), and
  // each rank steps its own block: the bounds of SPEC 6.5 per process.
  RequireGridRows(config.limits, span, spec.output_dt,
                  1 + (summary ? static_cast<int>(summary_columns.size()) : n * vehicles));
  const int block = (vehicles + ranks - 1) / ranks;
  RequireRunSteps(config.limits, span, macro, config.integrator, block);
  const OutputGrid grid = MakeOutputGrid(spec.t0, spec.t_final, spec.output_dt, macro);
  std::optional<ResultFile> out = OpenOnRoot(out_path);
  const distributed::DistributedRun run = distributed::RunDistributedSwarm(
      setup, config.integrator, grid,
      summary ? distributed::Rows::kSummary : distributed::Rows::kStates);
  if (!parallel::IsRoot()) return run.ok ? 0 : 1;
  WriteTable(*out, summary ? summary_columns : SwarmStateNames(vehicles, setup.params.vehicle),
             run.t, run.rows);
  const distributed::DistributedStats& s = run.stats;
  std::cerr << fmt::format(
      "quadmr simulate: {} on swarm ({} vehicles on {} MPI rank{}): {} rows, steps {}, rhs evals "
      "{} (per rank), {:.3f} ms; halo exchange {:.3f} ms max / {:.3f} ms min over ranks, {} "
      "exchanges of <= {} vehicles; compute CPU {:.3f} ms max over ranks; newton/krylov "
      "iterations {}/{}, preconditioner set-ups {}\n",
      run.integrator, vehicles, ranks, ranks == 1 ? "" : "s", run.t.size(), s.steps,
      s.rhs_evals,
      1e3 * s.wall_time_s, 1e3 * s.exchange_s, 1e3 * s.exchange_s_min, s.exchanges,
      s.halo_vehicles, 1e3 * s.compute_cpu_s, s.nonlinear_iterations, s.linear_iterations,
      s.prec_setups);
  // What each rank held (issue 34): its block's states and the vehicles it keeps data
  // of, the set-up, the peak memory and the halo's bytes.
  std::cerr << fmt::format(
      "quadmr simulate: block states per rank {} (of {}), held vehicles per rank {}; set-up "
      "{:.3f} s; peak memory {:.1f} MB max / {:.1f} MB min over ranks; halo {} bytes per "
      "exchange (all ranks)\n",
      fmt::join(s.rank_states, " "), n * vehicles, fmt::join(s.rank_held_vehicles, " "), s.setup_s,
      s.peak_rss_mb, s.peak_rss_mb_min, s.halo_bytes_per_exchange);
  if (!run.ok) {
    std::cerr << "quadmr simulate: " << run.reason << " (rows up to the failure were written)\n";
    return 1;
  }
  return 0;
}
#endif

int Simulate(const Registry& registry, const std::string& config_path,
             const std::vector<std::string>& sets, const std::string& out_path,
             const std::string& output_kind) {
  RequireOutPath(out_path, "a CSV file or - for standard output");
  if (out_path != "-" && std::filesystem::is_directory(out_path))
    throw InputError(fmt::format("--out {}: is a directory; simulate writes one CSV file (name "
                                 "a file, or - for standard output)", EchoValue(out_path)));
  const Config config = LoadConfig(registry, config_path, sets);
  if (output_kind != "auto" && output_kind != "states" && output_kind != "summary")
    ThrowUnknownChoice("--output", output_kind, {"auto", "states", "summary"});
#ifdef QUADMR_HAVE_DISTRIBUTED
  const bool distributed = config.model == "swarm" && distributed::RunsDistributed(parallel::Size());
#else
  const bool distributed = false;
#endif
#ifdef QUADMR_HAVE_DISTRIBUTED
  // The distributed swarm builds no Problem (each rank only its block): simulate's
  // other checks, then the run.
  if (distributed) {
    // simulate's checks (the integrator prepared on the serial problem, the partition,
    // the study tables) on a swarm of one vehicle: on N they would build the whole
    // problem (at N = 10^6 over 1 GB per rank, the names, the state, the partition's
    // 6 N indices).  The N-dependent bounds are checked with N in SimulateDistributed.
    Config one_vehicle = config;
    one_vehicle.params["N"] = 1;
    CheckStudyInputs(registry, one_vehicle, {}, /*quick=*/false);
    ResolvePartition(registry, one_vehicle);
    return SimulateDistributed(registry, config, out_path, output_kind);
  }
#endif
  // Every check before any work (studies/commands.h, shared with the Python module).
  SimulationSetup setup = SetUpSimulation(registry, config);
  const auto& problem = setup.problem;
  const Partition& partition = setup.partition;
  auto& run = setup.run;
  const OutputGrid& grid = setup.grid;
  // Opened before the run, so that an unwritable path fails before the work.
  ResultFile out = out_path == "-" ? ResultFile::StandardOutput() : ResultFile(out_path);
  const RunResult result = run->Run(grid, /*record=*/true);
  const bool summary = SummaryOutput(*problem, output_kind);
  if (summary)
    WriteSummary(out, *problem, result);
  else
    WriteTrajectory(out, problem->state_names(), result);
  const RunStats& s = result.stats;
  // Under mpirun a model that does not distribute runs whole on every rank (the same
  // rows); rank 0 writes them and says so, once.
  if (!parallel::IsRoot()) return result.status.ok ? 0 : 1;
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
  RequireResultsDirectory(out_dir);
  const std::vector<const StudyInfo*> todo = StudiesNamed(name);
  const Config config = LoadConfig(registry, config_path, sets);
  Progress progress;
  const std::vector<std::string> failed = RunStudies(registry, config, todo, out_dir, quick, progress);
  if (parallel::IsRoot())
    std::cerr << fmt::format("quadmr study: results in {}\n",
                             EchoValue(std::filesystem::absolute(out_dir).string()));
  if (!failed.empty()) {
    if (parallel::IsRoot()) std::cerr << "quadmr study: failed: " << Join(failed) << "\n";
    return 1;
  }
  return 0;
}

// `quadmr advise`: the answer on stdout, the files in DIR/advise/.
int Advise(const Registry& registry, AdviseOptions options, const std::string& out_dir) {
  RequireResultsDirectory(out_dir);
  options.out_dir = out_dir;
  const Advice advice = quadmr::Advise(registry, options);
  EndRun(0);  // the answer is printed only when no signal came first
  if (parallel::IsRoot()) {
    std::cout << advice.answer << "\n";
    std::cerr << fmt::format("quadmr advise: {:.1f} s of a {:g} s budget; results in {}\n",
                             advice.elapsed_s, options.budget_s,
                             EchoValue(std::filesystem::absolute(out_dir).string()));
  }
  return 0;
}

// `quadmr control`: one experiment of the control application (control/application.h)
// written to DIR; exit 1 when a run failed numerically (its row says why).
int Control(const Registry& registry, const std::string& config_path,
            const std::vector<std::string>& sets, const std::string& out_dir) {
  RequireResultsDirectory(out_dir);
  toml::table table =
      LoadConfigTable(config_path.empty() ? std::nullopt : std::optional<std::string>(config_path), sets);
  const control::ControlRunOptions options = control::ParseControlRun(registry, std::move(table));
  const control::ControlRun run = control::RunControl(options);
  control::WriteControlRun(run, out_dir);
  EndRun(0);  // the answer is printed only when no signal came first
  if (parallel::IsRoot())
    std::cerr << fmt::format(
        "quadmr control: predictor {} on model {}: {} runs ({} failed), mean rmse_x {:.6g} m, "
        "iae_x {:.6g} m s; results in {}\n",
        control::PredictorLabel(run.setting.options), run.setting.options.vehicle_model,
        run.runs.size(), run.failed, run.rmse_mean[0], run.iae_mean[0],
        EchoValue(std::filesystem::absolute(out_dir).string()));
  return run.failed > 0 ? 1 : 0;
}

// `quadmr control --help`: its settings, the predictors and the vehicle models.
std::string ControlHelp(const Registry& registry) {
  std::string text =
      "Settings (--set KEY=VALUE or a --config file; a [control] key also at the top level):\n"
      "  model = NAME      the vehicle model (" + Join(control::VehicleModelNames()) +
      "; a registered model with SPEC's 12 states first)\n"
      "  airframe = NAME   the vehicle's and the predictors' airframe (" +
      Join(registry.airframe_names()) + "); params.KEY overrides a value\n"
      "  predictor = NAME  (default mr-euler-forward), one of:\n";
  for (const auto& p : control::PredictorCatalog())
    text += "    " + p.name + ": " + p.description + "\n";
  text += "  dt_m = S          Delta t_m of the predictors that extrapolate over it (0.15)\n"
          "  seeds = N         runs (default 6)\n"
          "  the experiment:   " + Join(control::ControlRunExperimentKeys()) + "\n"
          "                    (keys of the study's [control] table; its sweep and family keys are checked, unused)\n"
          "Writes DIR/runs.csv, DIR/error_x.csv, DIR/summary.json.";
  return text;
}

// The report generator as a child process with an argument vector: no shell, so no
// path can run a command (SPEC 6.5).  A signal to quadmr is forwarded to it and quadmr
// waits for it to end (cli/child_process.h): 130/143, and no page written afterwards.
int Report(const std::string& results, const std::string& out) {
  if (!std::filesystem::is_directory(results))
    throw InputError(fmt::format("--results: no results directory '{}'", EchoValue(results)));
  RequireOutPath(out, "a report directory");
  const std::string script = std::string(QUADMR_SOURCE_DIR) + "/report/make_report.py";
  try {
    return RunChildForwardingSignals({"/usr/bin/python3", script, "--results", results, "--out", out});
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(fmt::format("report: {}", e.what()));
  }
}

// SIGINT, SIGTERM, SIGHUP (the terminal closed) and SIGQUIT are blocked in every
// thread and taken by one thread that waits for them: the interrupt path then runs as
// ordinary code, not in a signal handler.  It marks the study in progress
// "interrupted", removes the temporaries of unfinished files and ends the process with
// 128 + the signal (130, 143; 129, 131).  The mask is inherited by threads created
// later, so this runs first, before MPI_Init: OpenMPI starts its own threads there, and
// a signal that reached one of them unblocked would end the rank by its default action
// with no status written (issue 26: SIGTERM under mpirun left no meta.json).  Under
// mpirun the other ranks wait for rank 0 to end before they do (LetRootEndFirst).
void HandleInterruptsInOneThread() {
  // A SIGINT or SIGTERM ignored by inheritance (a script's background job, nohup's
  // parent) would be discarded before sigwait sees it, so the run could not be stopped:
  // back to the default, which sigwait below replaces.  (An ignored SIGHUP stays
  // ignored: that is what nohup asks for.)
  for (const int s : {SIGINT, SIGTERM}) {
    struct sigaction old {};
    if (sigaction(s, nullptr, &old) == 0 && old.sa_handler == SIG_IGN) std::signal(s, SIG_DFL);
  }
  sigset_t signals;
  sigemptyset(&signals);
  for (const int s : {SIGINT, SIGTERM, SIGHUP, SIGQUIT}) sigaddset(&signals, s);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);
  std::thread([signals] {
    int signal_number = 0;
    if (sigwait(&signals, &signal_number) != 0) return;
    EndOfRun().lock();  // (blocks for good once the main thread is ending)
    InterruptStudyInProgress(signal_number);
    AbandonPendingResultFiles();
    const char* message = signal_number == SIGINT    ? "quadmr: interrupted (SIGINT)\n"
                          : signal_number == SIGTERM ? "quadmr: interrupted (SIGTERM)\n"
                          : signal_number == SIGHUP  ? "quadmr: interrupted (SIGHUP)\n"
                                                     : "quadmr: interrupted (SIGQUIT)\n";
    // (Under mpirun every rank that is signalled says it; rank 0 writes the status.)
    if (::write(STDERR_FILENO, message, std::strlen(message)) < 0) {
    }
    // Another rank ends after rank 0, which it signals too: mpirun kills every rank
    // as soon as the first one exits (parallel/ranks.h).
    parallel::LetRootEndFirst(signal_number, /*timeout_s=*/5.0);
    std::_Exit(128 + signal_number);
  }).detach();
}

// The subcommands that do work and so take the signals above; known from argv before
// MPI_Init and before CLI11 parses (the subcommand is the first argument).
bool RunsWork(int argc, char** argv) {
  if (argc < 2) return false;
  const std::string_view command = argv[1];
  return command == "simulate" || command == "study" || command == "advise" ||
         command == "control";
}

}  // namespace
}  // namespace quadmr

// CLI11's own errors (unknown option, missing argument): one line, exit 2 like any
// bad input; --help is not an error.
int ParseError(CLI::App& app, const CLI::ParseError& e) {
  if (e.get_exit_code() == static_cast<int>(CLI::ExitCodes::Success)) return app.exit(e);
  std::cerr << "quadmr: " << quadmr::EchoValue(e.what()) << " (see --help)\n";
  return 2;
}

int RunCommand(int argc, char** argv) {
  using namespace quadmr;
  if (RunsWork(argc, argv)) HandleInterruptsInOneThread();  // before MPI's threads start
  // Under mpirun, MPI for the whole run (SPEC 6.4); without it, nothing.
  const parallel::MpiSession mpi(&argc, &argv);
  CLI::App app{"quadmr: multirate integration methods for quadrotor simulation"};
  app.require_subcommand(1);

  app.add_subcommand("list", "list models, airframes, partitions, scenarios, integrators, studies");

  std::string config_path, out_path = "-";
  std::vector<std::string> sets;
  auto* sim = app.add_subcommand("simulate", "integrate one configuration and write a CSV");
  auto* sim_config =
      sim->add_option("--config", config_path, "TOML configuration file (a regular file)");
  sim->add_option("--set", sets, "override KEY=VALUE (VALUE parsed as TOML; a.b=v is [a] b = v)");
  sim->add_option("--out", out_path, "output CSV (header t,<states>); - for stdout")
      ->capture_default_str();
  std::string output_kind = "auto";
  sim->add_option("--output", output_kind,
                  "states | summary | auto (a model's summary where it has one by default: "
                  "the swarm above 16 vehicles)")
      ->capture_default_str();

  std::string study_name, study_out = "results";
  bool quick = false;
  auto* study = app.add_subcommand("study", "run a study (or all) and write DIR/NAME/");
  study->add_option("name", study_name, "study name or 'all'")->required();
  auto* study_config =
      study->add_option("--config", config_path, "TOML configuration file (a regular file)");
  study->add_option("--set", sets, "override KEY=VALUE");
  study->add_option("--out", study_out, "results directory")->capture_default_str();
  study->add_flag("--quick", quick, "shorter sweeps and fewer repetitions (tests, CI)");
  // `quadmr study NAME --help`: NAME's settings from the catalog (parsed before help).
  study->footer([&study_name] { return StudySettingsHelp(study_name); });

  AdviseOptions advise_options;
  std::string advise_out = "results";
  auto* advise = app.add_subcommand(
      "advise", "the cheapest integrator for a model at a target error, at equal accuracy");
  advise->add_option("--model", advise_options.model, "a registered model (quadmr list)")
      ->required();
  advise->add_option("--error", advise_options.error, "target error (a fraction)")
      ->required()
      ->check(CLI::Validator(
          [](const std::string& v) {  // (CLI11 reads an empty value as 0)
            return v.empty() ? std::string("empty (give a target error, e.g. 1e-3)")
                             : std::string();
          },
          "", "non-empty"));
  advise->add_option("--metric", advise_options.metric,
                     "e_pos | global (default: e_pos where the model has position states)");
  advise->add_option("--budget", advise_options.budget_s, "seconds for the whole run")
      ->capture_default_str();
  advise->add_option("--set", advise_options.sets, "override KEY=VALUE of the model's config");
  advise->add_option("--out", advise_out, "results directory (writes DIR/advise/)")
      ->capture_default_str();

  std::string control_out = "results/control-run";
  auto* control_cmd = app.add_subcommand(
      "control", "run one experiment of the control application (a vehicle model, a predictor, "
                 "seeds) and write DIR/");
  auto* control_config =
      control_cmd->add_option("--config", config_path, "TOML configuration file (a regular file)");
  control_cmd->add_option("--set", sets, "override KEY=VALUE (see the settings below)");
  control_cmd->add_option("--out", control_out, "results directory (runs.csv, error_x.csv, summary.json)")
      ->capture_default_str();
  control_cmd->footer([] { return ControlHelp(Registry::BuiltIn()); });

  std::string results_dir = "results", report_out = "report/out";
  auto* report = app.add_subcommand("report", "turn a results directory into an HTML report");
  report->add_option("--results", results_dir, "results directory")->capture_default_str();
  report->add_option("--out", report_out, "output directory")->capture_default_str();
  std::string check_model_name;
  auto* check_model = app.add_subcommand(
      "check-model", "the contract checks of a registered model (Jacobian, partitions, pattern, IMEX)");
  check_model->add_option("name", check_model_name, "model name (see quadmr list)")->required();
  app.footer("Exit codes: 0 ok, 1 numerical or I/O failure, 2 bad input, 130/143 SIGINT/SIGTERM (129/131 SIGHUP/SIGQUIT).");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return ParseError(app, e);
  }
  try {
    // `--config ''` is a mistake, not "no config" (issue 26).
    if ((sim_config->count() > 0 || study_config->count() > 0 || control_config->count() > 0) &&
        config_path.empty())
      ReadConfigFile(config_path);  // (InputError: the empty path named)
    Registry registry = Registry::BuiltIn();
    if (app.got_subcommand("list")) return List(registry);
    if (app.got_subcommand(sim)) return Simulate(registry, config_path, sets, out_path, output_kind);
    if (app.got_subcommand(study))
      return Study(registry, study_name, config_path, sets, study_out, quick);
    if (app.got_subcommand(report)) return Report(results_dir, report_out);
    if (app.got_subcommand(control_cmd)) return Control(registry, config_path, sets, control_out);
    if (app.got_subcommand(advise)) return Advise(registry, advise_options, advise_out);
    if (app.got_subcommand(check_model)) {  // exit 1 when a check fails
      const ModelCheckReport r = CheckModel(registry, check_model_name);
      std::cout << FormatModelChecks(r);
      return r.passed() ? 0 : 1;
    }
  } catch (const InputError& e) {
    // (Every rank meets the same error; rank 0 says it.)
    if (parallel::IsRoot()) std::cerr << "quadmr: " << EscapeControl(e.what()) << "\n";
    return 2;
  } catch (const std::filesystem::filesystem_error& e) {
    // Its what() holds the whole path (issue 37: a 3000-character --out echoed whole):
    // the path cut at 200 characters, and the system's reason.
    if (parallel::IsRoot())
      std::cerr << "quadmr: error: " << EchoValue(e.path1().string()) << ": " << e.code().message()
                << "\n";
    return 1;
  } catch (const std::exception& e) {
    if (parallel::IsRoot()) std::cerr << "quadmr: error: " << EscapeControl(e.what()) << "\n";
    return 1;
  }
  return 0;
}

int main(int argc, char** argv) { return quadmr::EndRun(RunCommand(argc, argv)); }
