#include <algorithm>
#include <chrono>
#include <csignal>
#include <fmt/format.h>
#include <iostream>
#include <mutex>
#include <optional>

#include "analysis/eigen_analysis.h"
#include "core/errors.h"
#include "core/interrupt.h"
#include "methods/integrator_registry.h"
#include "output/result_file.h"
#include "parallel/ranks.h"
#include "control/control_table.h"
#include "control/vehicle_model.h"
#include "studies/advise.h"
#include "studies/study.h"
#include "studies/studies.h"

namespace quadmr {

const std::vector<StudyInfo>& StudyCatalog() {
  // Run order of `study all`: eigen first, since it writes eigen/suggested.json, the
  // `suggested` partition that later studies read from the results folder.  A new
  // study is one entry here: its settings keys and its function.
  static const std::vector<StudyInfo> studies = {
      {"eigen", "closed-loop Jacobian eigenvalues, participation factors, partitions (Fig. 2)",
       {"dt", "times"}, RunEigenStudy},
      {"table2", "largest H with e_pos < 10 % per strategy, then the four cases (Table 2)",
       Table2SettingsKeys(),
       RunTable2Study},
      {"worst-variable", "MAE per state of the best configuration; worst state (Fig. 3)",
       WorstVariableSettingsKeys(), RunWorstVariableStudy},
      {"speedup", "RK4 h = 0.001 against mr-euler-forward h = 0.001, m = 4 (Fig. 4)",
       SpeedupSettingsKeys(), RunSpeedupStudy},
      {"work-precision", "every integrator over a sweep: error against cost, Pareto front",
       WorkPrecisionSettingsKeys(),
       RunWorkPrecisionStudy},
      {"stability", "spectral radius of the one-macro-step amplification matrix; hmax",
       StabilitySettingsKeys(),
       RunStabilityStudy},
      {"crossover", "quadrotor-rotors over tau_m: where multirate pays at equal accuracy (4.8)",
       CrossoverSettingsKeys(), RunCrossoverStudy},
      {"control", "delayed 15 Hz pose, 40 Hz outer loop, multirate prediction (section 6)",
       control::ControlSettingsKeys(), RunControlStudy},
      {"scale", "the swarm from 1 to 10,000 vehicles: cost per vehicle-step, dense / klu / gmres",
       ScaleSettingsKeys(), RunScaleStudy},
      {"fleet", "fleets where few vehicles manoeuvre (SPEC 1.8): mr-fleet against the batched "
                "single-rate lines at equal accuracy, 10^2 to 10^5 vehicles (issue 34)",
       FleetSettingsKeys(), RunFleetStudy},
      {"advise", "the cheapest integrator at a target error, at equal accuracy (4.10)",
       AdviseSettingsKeys(), RunAdviseStudy},
  };
  return studies;
}

std::vector<std::string> StudyNames() {
  std::vector<std::string> names;
  for (const auto& s : StudyCatalog()) names.push_back(s.name);
  return names;
}

SettingsTables StudySettingsTables() {
  SettingsTables tables;
  for (const auto& s : StudyCatalog()) {
    std::vector<std::string> keys = s.settings;
    std::sort(keys.begin(), keys.end());
    tables.push_back({s.name, std::move(keys)});
  }
  return tables;
}

Config ParseStudyConfig(const Registry& registry, const toml::table& table) {
  return ParseConfig(registry, table, StudySettingsTables());
}

namespace {

// The config's own run (every study builds its problem, most run its integrator or
// a reference over its span): built, its integrator set up on its partition, and
// its grid and steps within the limits.
void CheckBaseRun(const Registry& registry, const Config& config) {
  // A key its integrator ignores is refused (issue 26), in simulate and every study.
  RefuseUnusedOptionKeys(config.integrator);
  const auto problem = BuildProblem(registry, config);
  const Partition partition = ResolvePartition(registry, config);
  const double span = problem->t_final() - problem->t0();
  RequireGridRows(config.limits, span, problem->output_dt(), problem->dim() + 1);
  const auto run = problem->Prepare(config.integrator, partition);
  RequireRunSteps(config.limits, span, run->macro_step(), config.integrator,
                  ModelBlocks(registry, config));
  problem->Grid(problem->output_dt(), run->macro_step());
}

// The studies that run a model of their own, whatever the config's (the crossover over
// tau_m of the rotors' model, the swarm's scaling and fleets); the control study flies
// the config's model when it is a vehicle model (control/vehicle_model.h), else quadrotor.
struct OwnModel {
  const char* study;
  const char* model;
};
constexpr OwnModel kOwnModels[] = {
    {"crossover", "quadrotor-rotors"}, {"scale", "swarm"}, {"fleet", "swarm"}};

// A study run by name with a `model` the config sets and it does not run is refused
// (issue 37: `study crossover --set model=brusselator` ran quadrotor-rotors with exit 0).
// `study all` runs them anyway, each noting the model it ran.
void RefuseModelNotRun(const Config& config, const std::vector<const StudyInfo*>& todo) {
  if (todo.size() != 1 || !config.table.get("model")) return;
  // The control study flies any model the control application has a vehicle for.
  if (todo.front()->name == "control") {
    const auto& vehicles = control::VehicleModelNames();
    if (std::find(vehicles.begin(), vehicles.end(), config.model) == vehicles.end())
      throw InputError(fmt::format("model: study control runs the vehicle models {} only (got "
                                   "'{}'; leave model out, or set it to one of them)",
                                   fmt::join(vehicles, ", "), EchoValue(config.model)));
    return;
  }
  for (const OwnModel& own : kOwnModels)
    if (todo.front()->name == own.study && config.model != own.model)
      throw InputError(fmt::format("model: study {} runs model {} only (got '{}'; leave model "
                                   "out, or set it to {})", own.study, own.model,
                                   EchoValue(config.model), own.model));
}

}  // namespace

void CheckStudyInputs(const Registry& registry, const Config& config,
                      const std::vector<const StudyInfo*>& todo, bool quick) {
  RefuseModelNotRun(config, todo);
  CheckBaseRun(registry, config);
  for (const auto& study : StudyCatalog()) {
    const bool runs = std::find(todo.begin(), todo.end(), &study) != todo.end();
    if (!runs && !config.table.get(study.name)) continue;
    Progress quiet(/*quiet=*/true);
    // No folders: a check writes nothing and reads nothing another study wrote.
    StudyContext ctx{registry, config, {}, {}, quick, quiet};
    ctx.check_only = true;
    study.run(ctx);
  }
}

namespace {

// The study in progress, for InterruptStudyInProgress: its meta.json as far as
// known.  The mutex also orders the final meta.json against the signal's.
struct StudyInProgress {
  std::mutex mutex;
  std::filesystem::path dir;
  nlohmann::json meta;
  std::chrono::steady_clock::time_point start;
  bool active = false;
};
StudyInProgress& InProgress() {
  static StudyInProgress p;
  return p;
}

std::string MetaText(const nlohmann::json& meta) {
  // Strings from a config may hold invalid UTF-8: replaced, not a throw.
  return meta.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
}

void BeginStudy(const std::filesystem::path& dir, const nlohmann::json& meta) {
  StudyInProgress& p = InProgress();
  const std::lock_guard lock(p.mutex);
  // meta.json first out, last in: while the study runs there is none, so an old
  // "ok" never sits beside files being rewritten.
  if (parallel::IsRoot()) std::filesystem::remove(dir / "meta.json");
  p.dir = dir;
  p.meta = meta;
  p.start = std::chrono::steady_clock::now();
  p.active = true;
}

double SecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// Runs the study; status and error into `meta`.  An InputError is returned for the
// caller to rethrow once meta.json is written.
std::optional<InputError> RunAndRecord(const StudyInfo& study, StudyContext& ctx,
                                       nlohmann::json& meta) {
  try {
    study.run(ctx);
    meta["status"] = "ok";
  } catch (const RunStopped& stopped) {
    // A stop request (the Python module's Ctrl-C): RunStudy rethrows it once meta.json
    // is written.  A deadline is advise's, which catches its own; one that got here is a
    // failure, not an answer.
    if (stopped.interrupted()) {
      meta["status"] = "interrupted";
      meta["signal"] = "SIGINT";
    } else {
      meta["status"] = "failed";
      meta["error"] = "a run was cut at its deadline (the budget)";
    }
  } catch (const InputError& e) {
    meta["status"] = "failed";
    meta["error"] = e.what();
    return e;
  } catch (const std::exception& e) {
    meta["status"] = "failed";
    meta["error"] = e.what();
    if (parallel::IsRoot())
      std::cerr << "quadmr study " << study.name << ": " << EscapeControl(e.what()) << "\n";
  }
  // A stop request taken by a run that was then kept as failed (a catch that keeps
  // results), or that came after the last run: interrupted all the same.
  if (StopRequested() && meta["status"] != "interrupted") {
    meta["status"] = "interrupted";
    meta["signal"] = "SIGINT";
  }
  return std::nullopt;
}

}  // namespace

bool RunStudy(const StudyInfo& study, const Registry& registry, const Config& config,
              const std::filesystem::path& results_dir, bool quick, Progress& progress) {
  const auto dir = results_dir / study.name;
  if (parallel::IsRoot()) std::filesystem::create_directories(dir);
  nlohmann::json meta;
  meta["study"] = study.name;
  meta["quick"] = quick;
  meta["mpi_ranks"] = parallel::Size();
  meta["configuration"] = ConfigToJson(config);
  meta["build"] = BuildAndMachineInfo();
  BeginStudy(dir, meta);
  StudyContext ctx{registry, config, dir, results_dir, quick, progress};
  const auto start = std::chrono::steady_clock::now();
  progress.Stage(study.name, quick ? "start (--quick)" : "start");
  const std::optional<InputError> input_error = RunAndRecord(study, ctx, meta);
  const double seconds = SecondsSince(start);
  meta["wall_time_s"] = seconds;
  meta["settings"] = ctx.meta;
  {
    StudyInProgress& p = InProgress();
    const std::lock_guard lock(p.mutex);
    p.active = false;
    WriteResultFile(dir / "meta.json", MetaText(meta));
  }
  if (meta["status"] == "interrupted") {
    progress.Done(study.name, seconds, false);
    throw RunStopped{RunStopped::Why::kInterrupted};
  }
  if (input_error) throw *input_error;
  const bool ok = meta["status"] == "ok";
  progress.Done(study.name, seconds, ok);
  return ok;
}

void InterruptStudyInProgress(int signal_number) noexcept {
  StudyInProgress& p = InProgress();
  p.mutex.lock();  // never unlocked: no meta.json after this one
  if (!p.active) return;
  try {
    nlohmann::json meta = p.meta;
    meta["status"] = "interrupted";
    meta["signal"] = signal_number == SIGINT    ? "SIGINT"
                     : signal_number == SIGTERM ? "SIGTERM"
                     : signal_number == SIGHUP  ? "SIGHUP"
                     : signal_number == SIGQUIT ? "SIGQUIT"
                                                : "other";
    meta["wall_time_s"] = SecondsSince(p.start);
    WriteResultFile(p.dir / "meta.json", MetaText(meta));
  } catch (...) {
    // The disk may be full as well: the study stays without meta.json, which no
    // reader takes for "ok".
  }
}

// Here, not in comparison/ (run_support.h): it reads the studies' StudyContext.
Partition StudyPartition(const StudyContext& ctx, const std::optional<std::string>& name) {
  if (name == kSuggestedPartitionName)
    return SuggestedPartitionFor(ctx.results_dir, ctx.registry, ctx.config, ctx.quick);
  if (name) return ctx.registry.partition(ctx.config.model, *name);
  return ResolvePartition(ctx.registry, ctx.config);
}

}  // namespace quadmr
