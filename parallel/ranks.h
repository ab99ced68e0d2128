#pragma once
// The process's place in an MPI job (SPEC 6.4), and the one collective the studies
// need: independent runs split over the ranks, every rank receiving every result.
//
// Without mpirun (or in a build without MPI) the process is rank 0 of 1 and nothing
// here touches MPI. Under mpirun, MpiSession initialises MPI; rank 0 writes the
// results files and prints progress, the other ranks compute their share and take
// part in every gather, so a study has the same control flow on every rank and a
// rank that fails still reaches the gathers (no hang).

#include <cstdint>
#include <string>
#include <vector>

namespace quadmr::parallel {

// Rank and size of MPI_COMM_WORLD, or 0 and 1 without MPI.
int Rank();
int Size();
inline bool IsRoot() { return Rank() == 0; }
// Ranks on this machine (OpenMPI's local size), for one run per core; 1 without MPI.
int LocalSize();

// Initialises MPI when the process was started by mpirun (OpenMPI sets
// OMPI_COMM_WORLD_SIZE), finalises it on destruction. One, in main.  Rank 0 tells the
// other ranks its machine and process id, for LetRootEndFirst.
class MpiSession {
 public:
  MpiSession(int* argc, char*** argv);
  ~MpiSession();
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;
};

// The signal path of a rank other than 0 (issue 26), before it ends: rank 0 writes the
// "interrupted" status, and it must not be outrun.  OpenMPI's mpirun, on SIGINT or
// SIGTERM, sends SIGTERM to every rank and then sleeps one second before SIGKILL, but
// the first rank that exits ends that sleep (its SIGCHLD interrupts it): a rank 1 that
// exits at once gets rank 0 killed a few milliseconds after its SIGTERM, before it has
// written meta.json.  So when rank 0 runs on this machine, this rank sends it
// `signal_number` (a signal to rank 1 alone then ends the job through rank 0 too) and
// waits until rank 0 has ended, at most `timeout_s`.  On rank 0, without MPI, before
// MpiSession has exchanged the process ids, or with rank 0 on another machine: returns
// at once.  Safe from the thread that takes the signals, in parallel with the others.
void LetRootEndFirst(int signal_number, double timeout_s) noexcept;

// The runs of this rank when `total` independent runs are split over the ranks:
// j = Rank(), Rank() + Size(), ... below total (round robin, so neighbouring runs of
// similar cost land on different ranks).
std::vector<std::int64_t> LocalRuns(std::int64_t total);

// One run's result as bytes (the caller's encoding), or why it failed.
struct RunOutcome {
  std::string bytes;
  std::string error;  // empty when the run succeeded
};

// Every rank calls it with the same `total` and the outcomes of its LocalRuns(total),
// in that order; every rank receives all `total` outcomes in run order. Collective:
// a rank whose run failed still calls it (with the error), so no rank waits for ever.
std::vector<RunOutcome> GatherRuns(std::int64_t total, const std::vector<RunOutcome>& mine);

}  // namespace quadmr::parallel
