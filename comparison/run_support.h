#pragma once
// What the run studies (table2, worst-variable, speedup, work-precision) share: the two
// references of SPEC 3 computed once and sampled on any coarser mesh, one measured
// configuration (a recorded run plus timed runs without output), and the names of the
// multirate strategies.

#include <Eigen/Core>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "simulation/problem.h"
#include "core/errors.h"
#include "evaluation/timing.h"
#include "output/study_common.h"
#include "simulation/registry.h"

namespace quadmr {

// The paper's baseline step (RK4 at h = 0.001): every macro step the Table 2 rule and
// the speed-up study use is a whole multiple of it, so the reference is computed once
// on this grid and sampled.
inline constexpr double kPaperReferenceStep = 0.001;

// SPEC 3's references of one problem on the grid t0 + k fine_dt: `paper` (RK4,
// h = 0.001) always, `exact` (CVODE BDF, rtol = atol = 1e-12) when asked for.  Sampling
// at a coarser dt takes every (dt / fine_dt)-th row; for the fixed-step RK4 this is bit
// for bit the run with output_dt = dt, since RK4's mesh does not depend on the output
// grid.
class References {
 public:
  References(const Problem& problem, bool with_exact, double fine_dt = kPaperReferenceStep);
  // Rows at t0, t0 + dt, ..., t_final.  dt must be a whole multiple of fine_dt dividing
  // the time span (RequireSampleable); a failed reference is a std::runtime_error.
  Eigen::MatrixXd Paper(double dt) const { return Sample(paper_, dt); }
  Eigen::MatrixXd Exact(double dt) const;
  // Rows at t0, t0 + dt, ..., t_end only: the mesh of a run on the shorter span
  // [t0, t_end] (t_end - t0 a whole multiple of dt, t_end <= t_final), for a macro step
  // that does not divide the problem's span.  The fixed-step paper reference on the
  // shorter span is bit for bit this prefix.
  Eigen::MatrixXd Paper(double dt, double t_end) const { return Sample(paper_, dt, t_end); }
  Eigen::MatrixXd Exact(double dt, double t_end) const;
  bool has_exact() const { return exact_.rows() > 0; }
  double fine_dt() const { return fine_dt_; }

 private:
  Eigen::MatrixXd Sample(const Eigen::MatrixXd& fine, double dt) const;
  Eigen::MatrixXd Sample(const Eigen::MatrixXd& fine, double dt, double t_end) const;
  double fine_dt_, t0_;
  Eigen::MatrixXd paper_, exact_;
};

// Every (dt / fine_dt)-th row of `fine` (rows on t0 + k fine_dt), `rows` of them;
// std::logic_error when dt is not a whole multiple of fine_dt or `fine` is too short.
Eigen::MatrixXd SampleRows(const Eigen::MatrixXd& fine, double fine_dt, double dt,
                           Eigen::Index rows);

// InputError naming `field` unless step > 0 divides `span` into whole steps
// (`of_what` says what span is, for the message).
void RequireWholeMultiple(const std::string& field, double step, double span,
                          const std::string& of_what);
// InputError naming `field` unless dt is a whole multiple of fine_dt and divides the
// problem's time span.
void RequireSampleable(const std::string& field, double dt, const Problem& problem,
                       double fine_dt = kPaperReferenceStep);

// One configuration measured as SPEC 3 asks: a recorded run on the output grid (for
// the errors and the RHS counts) and, when it succeeded, `warmup` untimed then `runs`
// timed runs without output (to the end point only).
struct Measured {
  RunResult run;
  TimingStats timing;  // empty samples when the run failed or runs = 0
};
Measured Measure(const Problem& problem, const IntegratorOptions& options,
                 const Partition& partition, double output_dt, int runs, int warmup);

// Error of a run against a reference; +inf when the run failed (its rows stop early).
double PositionErrorOrInf(const RunResult& run, const Eigen::MatrixXd& reference);
double StateErrorOrInf(const RunResult& run, const Eigen::MatrixXd& reference);

// The three multirate Euler strategies of SPEC 2, by their short names (the paper's
// "interpolation, forward information, backward information") and integrator names.
const std::vector<std::string>& StrategyNames();  // interp, forward, backward
// "forward" or "mr-euler-forward" -> "mr-euler-forward"; otherwise InputError naming
// `field` with the valid choices.
std::string StrategyIntegrator(const std::string& field, const std::string& strategy);
std::string StrategyShortName(const std::string& integrator);  // "mr-euler-forward" -> "forward"

IntegratorOptions MultirateOptions(const std::string& integrator, double H, int m);
IntegratorOptions SingleStepOptions(const std::string& integrator, double h);

// Studies that measure positions (e_pos) need a model with the `position` capability;
// InputError naming the models that have it otherwise.
void RequirePosition(const Registry& registry, const Config& config, const std::string& study);
// The same for any capability: `has` says whether a model has it, `needs` what the
// study does with it ("flies an airframe").  One line: the study, the capability, the
// model given and the models that have it.
void RequireCapability(const Registry& registry, const Config& config, const std::string& study,
                       const std::string& needs, const std::function<bool(const ModelInfo&)>& has);
// Studies that fly an airframe (control: SPEC 5's vehicle and its mismatches).
void RequireAirframe(const Registry& registry, const Config& config, const std::string& study);

}  // namespace quadmr
