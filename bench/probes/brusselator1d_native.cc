// build/brusselator1d_native_probe (bench/CMakeLists.txt, bench/native_comparison.sh;
// issue 36 item 1's measurement): SUNDIALS'
// ark_brusselator1D_imexmri.c (303 states) written as a user's model with an additive
// split (fS = advection + diffusion, fF = reaction) and run under arkode-mri with the
// example's settings, solve type 0 (MIS_KW3 over the hand-built ESDIRK-3-3, `esdirk3`)
// and 3 (MRI_GARK_ESDIRK34a over it), 2 (MRI_GARK_ESDIRK34a over ERK-3-3), H = 0.001, m = 10, rtol = 1e-12, atol = 1e-14, to
// t = T (argument, default 0.1), three ways side by side:
//   dense-split  the split's dfF/dy dense, the model without a sparse Jacobian,
//                linear_solver = dense (the only form before issue 36)
//   klu-dense    the same through KLU on the dense 303 x 303 pattern (before issue 36:
//                linear_solver = klu on a split)
//   klu-sparse   the split's sparse dfF/dy (3 x 3 blocks) and dfS/dy (tridiagonal per
//                species), linear_solver = klu (issue 36)
// printing CPU seconds (this thread) and the rms of u, v, w at T (the example's
// columns), to compare with the native example built from the -dev package's folder
// with Tf = T (bench/probes/brusselator1d_native.sh).
#include <cmath>
#include <cstdio>
#include <ctime>
#include <memory>
#include <string>

#include "core/additive_split.h"
#include "methods/sundials/arkode_mri.h"

namespace {

using quadmr::kDynamic;
using State = quadmr::Vector<kDynamic>;
using Jac = quadmr::Matrix<kDynamic>;

constexpr int kN = 101;
constexpr double kA = 0.6, kB = 2.0, kDu = 0.01, kDv = 0.01, kDw = 0.01, kAu = -0.001,
                 kAv = -0.001, kAw = -0.001, kEp = 1e-2, kDx = 1.0 / (kN - 1);
int Idx(int i, int c) { return 3 * i + c; }

double Cpu() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

void Slow(const State& y, State& f) {
  f.setZero();
  const double d[3] = {kDu / kDx / kDx, kDv / kDx / kDx, kDw / kDx / kDx};
  const double a[3] = {-kAu / 2 / kDx, -kAv / 2 / kDx, -kAw / 2 / kDx};
  for (int i = 1; i < kN - 1; ++i)
    for (int c = 0; c < 3; ++c) {
      const double l = y[Idx(i - 1, c)], m = y[Idx(i, c)], r = y[Idx(i + 1, c)];
      f[Idx(i, c)] = (l - 2 * m + r) * d[c] + (r - l) * a[c];
    }
}
void Fast(const State& y, State& f) {
  f.setZero();
  for (int i = 1; i < kN - 1; ++i) {
    const double u = y[Idx(i, 0)], v = y[Idx(i, 1)], w = y[Idx(i, 2)];
    f[Idx(i, 0)] = kA - (w + 1) * u + v * u * u;
    f[Idx(i, 1)] = w * u - v * u * u;
    f[Idx(i, 2)] = (kB - w) / kEp - w * u;
  }
}
// The reaction's 3 x 3 block at interior point i, column-major (row, col) = b[col][row].
void Block(const State& y, int i, double b[3][3]) {
  const double u = y[Idx(i, 0)], v = y[Idx(i, 1)], w = y[Idx(i, 2)];
  b[0][0] = 2 * u * v - (w + 1); b[0][1] = w - 2 * u * v; b[0][2] = -w;
  b[1][0] = u * u;               b[1][1] = -u * u;        b[1][2] = 0.0;
  b[2][0] = -u;                  b[2][1] = u;             b[2][2] = -1 / kEp - u;
}
void FastJacobianDense(const State& y, Jac& j) {
  j.setZero(3 * kN, 3 * kN);
  for (int i = 1; i < kN - 1; ++i) {
    double b[3][3];
    Block(y, i, b);
    for (int col = 0; col < 3; ++col)
      for (int row = 0; row < 3; ++row) j(Idx(i, row), Idx(i, col)) = b[col][row];
  }
}
quadmr::SparsityPattern FastPattern() {  // the interior points' 3 x 3 blocks
  quadmr::SparsityPattern p;
  p.n = 3 * kN;
  for (int j = 0; j < p.n; ++j) {
    const int i = j / 3;
    if (i > 0 && i < kN - 1)
      for (int row = 0; row < 3; ++row) p.row_index.push_back(Idx(i, row));
    p.col_start.push_back(p.nnz());
  }
  return p;
}
void FastValues(const State& y, double* v) {
  int k = 0;
  for (int i = 1; i < kN - 1; ++i) {
    double b[3][3];
    Block(y, i, b);
    for (int col = 0; col < 3; ++col)
      for (int row = 0; row < 3; ++row) v[k++] = b[col][row];
  }
}

// dfS/dy's structure: row (i, c) at interior i takes (i - 1, c), (i, c), (i + 1, c).
quadmr::SparsityPattern SlowPattern() {
  quadmr::SparsityPattern p;
  p.n = 3 * kN;
  for (int j = 0; j < p.n; ++j) {
    const int i = j / 3, c = j % 3;
    for (int row_point : {i - 1, i, i + 1})
      if (row_point > 0 && row_point < kN - 1) p.row_index.push_back(Idx(row_point, c));
    p.col_start.push_back(p.nnz());
  }
  return p;
}
void SlowValues(double* v) {  // in SlowPattern's slots (all species' coefficients equal)
  const double d = kDu / kDx / kDx, a = -kAu / 2 / kDx;
  int k = 0;
  for (int j = 0; j < 3 * kN; ++j) {
    const int i = j / 3;
    if (i - 1 > 0) v[k++] = d + a;   // column j is row (i - 1)'s right neighbour
    if (i > 0 && i < kN - 1) v[k++] = -2 * d;
    if (i + 1 < kN - 1) v[k++] = d - a;  // and row (i + 1)'s left one
  }
}

class Brusselator1D final : public quadmr::OdeSystem<kDynamic> {
 public:
  explicit Brusselator1D(bool sparse) : sparse_(sparse) {
    split_ = std::make_unique<quadmr::FunctionSplit<kDynamic>>(
        "example", "", [](double, const State& y, State& f) { Slow(y, f); },
        [](double, const State& y, State& f) { Fast(y, f); },
        [](double, const State& y, Jac& j) { FastJacobianDense(y, j); });
    if (sparse) {
      split_->SetSparseFastJacobian(FastPattern(), [](double, const State& y, double* v) { FastValues(y, v); });
      // dfS/dy (advection + diffusion, constant): the implicit slow coupling's Newton
      // matrix on its own tridiagonal-per-species structure, not on the union with df/dy.
      split_->SetSparseSlowJacobian(SlowPattern(), [](double, const State&, double* v) { SlowValues(v); });
    }
  }
  int dim() const override { return 3 * kN; }
  void Evaluate(double, const State& y, const quadmr::ComponentSet& which, State& dydt) const override {
    State s(dim()), f(dim());
    Slow(y, s);
    Fast(y, f);
    for (int i = 0; i < dim(); ++i)
      if (which.has(i)) dydt[i] = s[i] + f[i];
  }
  void EvaluateJacobian(double, const State& y, Jacobian& jac) const override {
    FastJacobianDense(y, jac);
    const double d[3] = {kDu / kDx / kDx, kDv / kDx / kDx, kDw / kDx / kDx};
    const double a[3] = {-kAu / 2 / kDx, -kAv / 2 / kDx, -kAw / 2 / kDx};
    for (int i = 1; i < kN - 1; ++i)
      for (int c = 0; c < 3; ++c) {
        jac(Idx(i, c), Idx(i - 1, c)) += d[c] - a[c];
        jac(Idx(i, c), Idx(i, c)) += -2 * d[c];
        jac(Idx(i, c), Idx(i + 1, c)) += d[c] + a[c];
      }
  }
  bool has_sparse_jacobian() const override { return sparse_; }
  // Interior rows: the block and the species' neighbours (columns j -/+ 3).
  quadmr::SparsityPattern JacobianSparsity() const override {
    quadmr::SparsityPattern p;
    p.n = dim();
    for (int j = 0; j < p.n; ++j) {
      const int i = j / 3, c = j % 3;
      for (int row : {Idx(i - 1, c), Idx(i, 0), Idx(i, 1), Idx(i, 2), Idx(i + 1, c)}) {
        const int point = row / 3;
        if (row >= 0 && row < p.n && point > 0 && point < kN - 1) p.row_index.push_back(row);
      }
      p.col_start.push_back(p.nnz());
    }
    return p;
  }
  // EvaluateJacobianValues: OdeSystem's default (the dense df/dy gathered into the
  // slots, n^2 work per Jacobian evaluation: a cost on our side only).
  std::vector<const quadmr::AdditiveSplit<kDynamic>*> additive_splits() const override {
    return {split_.get()};
  }

 private:
  bool sparse_;
  std::unique_ptr<quadmr::FunctionSplit<kDynamic>> split_;
};

State Initial() {
  State y(3 * kN);
  const double pi = 4 * std::atan(1.0);
  for (int i = 0; i < kN; ++i) {
    y[Idx(i, 0)] = kA + 0.1 * std::sin(pi * i * kDx);
    y[Idx(i, 1)] = kB / kA + 0.1 * std::sin(pi * i * kDx);
    y[Idx(i, 2)] = kB + 0.1 * std::sin(pi * i * kDx);
  }
  return y;
}

void Run(int type, const char* how, bool sparse, const char* solver, double t_end, bool csv) {
  const Brusselator1D system(sparse);
  quadmr::IntegratorOptions o;
  o.name = "arkode-mri";
  o.coupling = type == 0 ? "MIS_KW3" : "MRI_GARK_ESDIRK34a";
  o.inner_table = type == 2 ? "rk3" : "esdirk3";  // the example's ERK-3-3 / ESDIRK-3-3
  o.H = 0.001;
  o.m = 10;
  o.rtol = 1e-12;
  o.atol = 1e-14;
  o.linear_solver = solver;
  const double start = Cpu();
  quadmr::sunwrap::ArkodeMri<kDynamic> mri(system, quadmr::AdditiveSplitPartition("example", system.dim()),
                                           quadmr::sunwrap::ParseArkodeMri(o));
  mri.Reset(0.0, Initial());
  const bool ok = mri.AdvanceTo(t_end);
  const double cpu = Cpu() - start;
  double rms[3] = {0, 0, 0};
  for (int i = 0; i < kN; ++i)
    for (int c = 0; c < 3; ++c) rms[c] += mri.y()[Idx(i, c)] * mri.y()[Idx(i, c)] / kN;
  const auto& k = mri.sundials_counters();
  if (csv) {  // type,how,solver,cpu_s,rms_u,rms_v,rms_w,nsts,nstf,ok
    std::printf("%d,%s,%s,%.6f,%.9f,%.9f,%.9f,%ld,%ld,%d\n", type, how, solver, cpu, std::sqrt(rms[0]),
                std::sqrt(rms[1]), std::sqrt(rms[2]), k.steps, k.inner_steps, ok ? 1 : 0);
    return;
  }
  std::printf("type %d %-11s %s cpu %8.3f s  rms %.6f %.6f %.6f  nsts %ld nstf %ld fast-newton %ld "
              "slow-newton %ld%s%s\n",
              type, how, solver, cpu, std::sqrt(rms[0]), std::sqrt(rms[1]), std::sqrt(rms[2]), k.steps,
              k.inner_steps, k.inner_nonlinear_iterations, k.nonlinear_iterations, ok ? "" : "  FAILED: ",
              ok ? "" : mri.status().reason.c_str());
}

}  // namespace

// brusselator1d_native [T [all|dense|klu-dense|sparse|csv [TYPES]]]: TYPES a list of
// solve types among 0, 2, 3 (default "03"); csv prints the klu-sparse runs as CSV rows
// (bench/native_comparison.sh).
int main(int argc, char** argv) {
  const double t_end = argc > 1 ? std::atof(argv[1]) : 0.1;
  const std::string which = argc > 2 ? argv[2] : "all";
  const std::string types = argc > 3 ? argv[3] : "03";
  for (char c : types) {
    const int type = c - '0';
    if (type != 0 && type != 2 && type != 3) {
      std::fprintf(stderr, "brusselator1d_native: solve type '%c' (valid: 0, 2, 3)\n", c);
      return 2;
    }
    if (which == "csv") Run(type, "klu-sparse", true, "klu", t_end, true);
    if (which == "all" || which == "dense") Run(type, "dense-split", false, "dense", t_end, false);
    if (which == "all" || which == "klu-dense") Run(type, "klu-dense", false, "klu", t_end, false);
    if (which == "all" || which == "sparse") Run(type, "klu-sparse", true, "klu", t_end, false);
  }
  return 0;
}
