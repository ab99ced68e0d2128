// Issue 36's reaction_diffusion_mri target, our side (bench/native_comparison.sh runs
// SUNDIALS' own ark_reaction_diffusion_mri.c beside it): the example's 1-D problem
//   y_t = k y_xx + y^2 (1 - y),  x in [0, 5], y_x = 0 at both ends,
// k = 1e-4 / ep, ep = 1e-2, on N = 1001 points (the example's second-order differences,
// the boundary rows 2 k / dx^2 (y_1 - y_0)), from y = 1 / (1 + exp(lambda (x - 1))),
// lambda = 0.5 sqrt(2 ep 1e4), written as a user's model with the example's split
// (fS = the diffusion, fF = the reaction) under arkode-mri with its settings: MRIStep's
// default explicit coupling (MIS_KW3) at hs = 0.001 over the inner ERK
// ARKODE_KNOTH_WOLKE_3_3 at hf = 2e-5 (m = 50), to t = T (argument, default 1).  Prints
// one CSV row: rd,explicit,none,cpu_s (this thread, the run only),rms,nsts,nstf,ok.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <memory>
#include <vector>

#include "core/additive_split.h"
#include "methods/sundials/arkode_mri.h"

namespace {

using quadmr::kDynamic;
using State = quadmr::Vector<kDynamic>;

constexpr int kN = 1001;
constexpr double kL = 5.0, kEp = 1e-2, kK = 1e-4 / kEp, kDx = kL / (kN - 1.0);

double Cpu() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// The example's fs, term for term.
void Diffusion(const State& y, State& f) {
  const double c1 = kK / kDx / kDx, c2 = 2.0 * kK / kDx / kDx;
  f[0] = c2 * (y[1] - y[0]);
  for (int i = 1; i < kN - 1; ++i) f[i] = c1 * y[i - 1] - c2 * y[i] + c1 * y[i + 1];
  f[kN - 1] = c2 * (y[kN - 2] - y[kN - 1]);
}
void Reaction(const State& y, State& f) {  // the example's ff
  for (int i = 0; i < kN; ++i) f[i] = y[i] * y[i] * (1.0 - y[i]);
}

class ReactionDiffusion final : public quadmr::OdeSystem<kDynamic> {
 public:
  ReactionDiffusion()
      : split_("example", "", [](double, const State& y, State& f) { Diffusion(y, f); },
               [](double, const State& y, State& f) { Reaction(y, f); }) {}
  int dim() const override { return kN; }
  void Evaluate(double, const State& y, const quadmr::ComponentSet& which, State& dydt) const override {
    State s(kN), r(kN);
    Diffusion(y, s);
    Reaction(y, r);
    for (int i = 0; i < kN; ++i)
      if (which.has(i)) dydt[i] = s[i] + r[i];
  }
  // df/dy (an explicit run never asks for it): the diffusion's rows and d(y^2 (1 - y))/dy.
  void EvaluateJacobian(double, const State& y, Jacobian& jac) const override {
    const double c1 = kK / kDx / kDx, c2 = 2.0 * kK / kDx / kDx;
    jac.setZero(kN, kN);
    jac(0, 0) = -c2;
    jac(0, 1) = c2;
    for (int i = 1; i < kN - 1; ++i) {
      jac(i, i - 1) = c1;
      jac(i, i) = -c2;
      jac(i, i + 1) = c1;
    }
    jac(kN - 1, kN - 2) = c2;
    jac(kN - 1, kN - 1) = -c2;
    for (int i = 0; i < kN; ++i) jac(i, i) += 2.0 * y[i] - 3.0 * y[i] * y[i];
  }
  std::vector<const quadmr::AdditiveSplit<kDynamic>*> additive_splits() const override { return {&split_}; }

 private:
  quadmr::FunctionSplit<kDynamic> split_;
};

}  // namespace

int main(int argc, char** argv) {
  const double t_end = argc > 1 ? std::atof(argv[1]) : 1.0;
  const ReactionDiffusion system;
  quadmr::IntegratorOptions o;
  o.name = "arkode-mri";
  o.coupling = "MIS_KW3";
  o.inner_table = "ARKODE_KNOTH_WOLKE_3_3";
  o.H = 0.001;
  o.m = 50;
  State y0(kN);
  const double lambda = 0.5 * std::sqrt(2.0 * kEp * 1e4);
  for (int i = 0; i < kN; ++i) y0[i] = 1.0 / (1 + std::exp(lambda * (i * kDx - 1.0)));
  const double start = Cpu();
  quadmr::sunwrap::ArkodeMri<kDynamic> mri(system, quadmr::AdditiveSplitPartition("example", kN),
                                           quadmr::sunwrap::ParseArkodeMri(o));
  mri.Reset(0.0, y0);
  const bool ok = mri.AdvanceTo(t_end);
  const double cpu = Cpu() - start;
  const auto& k = mri.sundials_counters();
  std::printf("rd,explicit,none,%.6f,%.9f,%ld,%ld,%d\n", cpu, std::sqrt(mri.y().squaredNorm() / kN), k.steps,
              k.inner_steps, ok ? 1 : 0);
  return ok ? 0 : 1;
}
