#include "distributed/distributed_swarm.h"

#include <mpi.h>

#include <algorithm>
#include <cstdlib>
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <limits>
#include <sys/resource.h>

#include "core/errors.h"
#include "distributed/local_swarm.h"
#include "distributed/steppers.h"
#include "methods/sundials/arkode_erk.h"
#include "methods/sundials/cvode.h"
#include "methods/sundials/linear_solver.h"

namespace quadmr::distributed {

namespace {
struct Failure {
  bool failed = false;
  double t = 0.0;
  std::string why;
};

// The earliest failure over the ranks (MINLOC on its time), with the reason of the
// rank that saw it; every rank returns the same.
Failure AgreeOnFailure(bool failed, double t, const std::string& why, MPI_Comm comm, int rank) {
  int mine = failed ? 1 : 0, any = 0;
  MPI_Allreduce(&mine, &any, 1, MPI_INT, MPI_MAX, comm);
  if (any == 0) return {};
  struct {
    double t;
    int rank;
  } in{failed ? t : std::numeric_limits<double>::infinity(), rank}, out{0.0, 0};
  MPI_Allreduce(&in, &out, 1, MPI_DOUBLE_INT, MPI_MINLOC, comm);
  Failure f{true, out.t, rank == out.rank ? why : std::string()};
  int length = static_cast<int>(f.why.size());
  MPI_Bcast(&length, 1, MPI_INT, out.rank, comm);
  f.why.resize(static_cast<size_t>(length));
  MPI_Bcast(f.why.data(), length, MPI_CHAR, out.rank, comm);
  return f;
}

// Rank 0's rows: every state gathered (MPI_Gatherv of the blocks, in rank order = vehicle
// order), or the summary: centroid sums and the three maxima reduced over the ranks.
class Recorder {
 public:
  Recorder(const LocalSwarm& local, Rows rows, const std::vector<int>& starts,
           std::int64_t grid_size, MPI_Comm comm, int rank)
      : local_(local), kind_(rows), comm_(comm), root_(rank == 0) {
    const int ranks = static_cast<int>(starts.size()) - 1, n = local.vehicle_dim();
    for (int r = 0; r < ranks && kind_ == Rows::kStates; ++r) {
      counts_.push_back(n * (starts[static_cast<size_t>(r) + 1] - starts[static_cast<size_t>(r)]));
      displs_.push_back(n * starts[static_cast<size_t>(r)]);
    }
    if (!root_) return;
    const int columns = kind_ == Rows::kStates ? n * local.swarm().vehicles() : 6;
    rows_.resize(static_cast<Eigen::Index>(grid_size), columns);
    if (kind_ == Rows::kStates) row_.resize(columns);
  }
  void Record(double t, const double* y) {
    if (kind_ == Rows::kStates) {
      MPI_Gatherv(y, local_.local_dim(), MPI_DOUBLE, root_ ? row_.data() : nullptr, counts_.data(),
                  displs_.data(), MPI_DOUBLE, 0, comm_);
      if (root_) rows_.row(recorded_) = row_.transpose();
    } else {
      const SwarmSummary s = local_.Summary(t, y);
      const double sums[3] = {s.cx, s.cy, s.cz};
      const double maxima[3] = {s.formation_error, s.max_abs_phi, s.max_abs_theta};
      double total[3] = {0, 0, 0}, largest[3] = {0, 0, 0};
      MPI_Reduce(sums, total, 3, MPI_DOUBLE, MPI_SUM, 0, comm_);
      MPI_Reduce(maxima, largest, 3, MPI_DOUBLE, MPI_MAX, 0, comm_);
      const double n = local_.swarm().vehicles();
      if (root_)
        rows_.row(recorded_) << total[0] / n, total[1] / n, total[2] / n, largest[0], largest[1],
            largest[2];
    }
    if (root_) t_.push_back(t);
    ++recorded_;
  }
  void Into(DistributedRun& run) {
    if (!root_) return;
    rows_.conservativeResize(recorded_, rows_.cols());
    run.rows = std::move(rows_);
    run.t = std::move(t_);
  }

 private:
  const LocalSwarm& local_;
  Rows kind_;
  MPI_Comm comm_;
  bool root_;
  std::vector<int> counts_, displs_;
  Eigen::VectorXd row_;
  Eigen::MatrixXd rows_;
  std::vector<double> t_;
  Eigen::Index recorded_ = 0;
};

double ReduceDouble(double v, MPI_Op op, MPI_Comm comm) {
  double out = 0.0;
  MPI_Allreduce(&v, &out, 1, MPI_DOUBLE, op, comm);
  return out;
}

// Rank 0 gets every rank's value.
std::vector<long> GatherLong(long v, MPI_Comm comm, int rank, int ranks) {
  std::vector<long> all(rank == 0 ? static_cast<size_t>(ranks) : 0);
  MPI_Gather(&v, 1, MPI_LONG, all.data(), 1, MPI_LONG, 0, comm);
  return all;
}

double PeakRssMb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) / 1024.0;  // ru_maxrss in KiB on Linux
}

DistributedStats Stats(const Stepper& stepper, const LocalSwarm& local, double wall, double cpu,
                       MPI_Comm comm) {
  const StepperCounts c = stepper.counts();
  DistributedStats s;
  s.steps = c.steps;
  s.rhs_evals = local.rhs_evals();
  s.error_test_fails = c.error_test_fails;
  s.prec_setups = c.prec_setups;
  s.linear_iterations = c.linear_iterations;
  s.nonlinear_iterations = c.nonlinear_iterations;
  s.exchanges = local.halo().exchanges();
  s.halo_vehicles = static_cast<int>(ReduceDouble(local.halo().vehicles(), MPI_MAX, comm));
  s.wall_time_s = ReduceDouble(wall, MPI_MAX, comm);
  s.exchange_s = ReduceDouble(local.halo().seconds(), MPI_MAX, comm);
  s.exchange_s_min = ReduceDouble(local.halo().seconds(), MPI_MIN, comm);
  s.compute_cpu_s = ReduceDouble(cpu - local.halo().cpu_seconds(), MPI_MAX, comm);
  int rank = 0, ranks = 1;
  MPI_Comm_rank(comm, &rank);
  MPI_Comm_size(comm, &ranks);
  s.rank_states = GatherLong(local.local_dim(), comm, rank, ranks);
  s.rank_held_vehicles = GatherLong(local.swarm().held_vehicles(), comm, rank, ranks);
  s.halo_bytes_per_exchange =
      static_cast<long>(ReduceDouble(static_cast<double>(local.halo().bytes_sent()), MPI_SUM, comm));
  const double rss = PeakRssMb();
  s.peak_rss_mb = ReduceDouble(rss, MPI_MAX, comm);
  s.peak_rss_mb_min = ReduceDouble(rss, MPI_MIN, comm);
  return s;
}

std::string Refusal(const std::string& field, const std::string& value, int ranks,
                    const std::vector<std::string>& valid) {
  return fmt::format("{}: '{}' does not run distributed (model = swarm on {} MPI ranks); "
                     "valid: {}", field, value, ranks, fmt::join(valid, ", "));
}
}  // namespace

bool RunsDistributed(int ranks) {
  if (ranks > 1) return true;
  int initialised = 0;
  MPI_Initialized(&initialised);
  const char* wanted = std::getenv("QUADMR_DISTRIBUTED_SWARM");
  return initialised != 0 && wanted != nullptr && std::string(wanted) == "1";
}

int BroadcastFromRoot(int value) {
  MPI_Bcast(&value, 1, MPI_INT, 0, MPI_COMM_WORLD);
  return value;
}

std::vector<std::string> DistributedIntegratorNames() { return {"arkode-erk", "cvode", "rk4"}; }

std::optional<double> CheckDistributable(const IntegratorOptions& o, int vehicles, int ranks) {
  const std::vector<std::string> valid = DistributedIntegratorNames();
  if (std::find(valid.begin(), valid.end(), o.name) == valid.end())
    throw InputError(Refusal("integrator.name", o.name, ranks, valid));
  if (vehicles < ranks)
    throw InputError(fmt::format("params.N: {} vehicles on {} MPI ranks; a distributed swarm "
                                 "needs at least one vehicle per rank (N >= {})",
                                 vehicles, ranks, ranks));
  ParsePath(o);  // batched: rk4 only (the others have no batched path)
  if (o.name == "rk4") return RequirePositive("integrator.h", o.h, 0.001);
  if (o.name == "arkode-erk") return sunwrap::ParseArkodeErk(o).h;
  const sunwrap::CvodeSettings s = sunwrap::ParseCvode(o);
  if (s.linear_solver != sunwrap::LinearSolverKind::kGmres)
    throw InputError(Refusal("integrator.linear_solver", sunwrap::LinearSolverName(s.linear_solver),
                             ranks, {"gmres"}));
  return std::nullopt;
}

DistributedRun RunDistributedSwarm(const SwarmSetup& setup, const IntegratorOptions& options,
                                   const OutputGrid& grid, Rows rows) {
  const MPI_Comm comm = MPI_COMM_WORLD;
  int rank = 0, ranks = 1;
  MPI_Comm_rank(comm, &rank);
  MPI_Comm_size(comm, &ranks);
  const double setup_start = MPI_Wtime();
  const std::vector<int> starts = BlockStarts(setup.params.N, ranks);
  const BlockSwarm block(setup, starts[static_cast<size_t>(rank)], starts[static_cast<size_t>(rank) + 1]);
  LocalSwarm local(block, starts, rank, comm);
  const std::unique_ptr<Stepper> stepper = MakeStepper(options, local, comm);
  stepper->Reset(grid.t0, block.InitialState().data());  // the stepper keeps its copy
  Recorder recorder(local, rows, starts, grid.size(), comm, rank);
  DistributedRun run;
  run.integrator = stepper->name();
  const double setup_s = MPI_Wtime() - setup_start;
  local.ResetCounts();
  recorder.Record(grid.t0, stepper->y());
  double wall = 0.0, cpu = 0.0;
  for (std::int64_t k = 1; k < grid.size(); ++k) {
    const double tk = grid.time(k);
    double t_fail = tk;
    std::string why;
    const double start = MPI_Wtime(), cpu_start = ThreadCpuSeconds();
    const bool ok = stepper->AdvanceTo(tk, &t_fail, &why);
    wall += MPI_Wtime() - start;
    cpu += ThreadCpuSeconds() - cpu_start;
    const Failure f = AgreeOnFailure(!ok, t_fail, why, comm, rank);
    if (f.failed) {
      run.ok = false;
      run.reason = fmt::format("failed at t = {}: {}", f.t, f.why);
      break;
    }
    recorder.Record(tk, stepper->y());
  }
  run.stats = Stats(*stepper, local, wall, cpu, comm);
  run.stats.setup_s = ReduceDouble(setup_s, MPI_MAX, comm);
  recorder.Into(run);
  return run;
}

}  // namespace quadmr::distributed
