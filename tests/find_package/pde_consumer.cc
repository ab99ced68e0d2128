// A user's PDE-sized model against the installed package, from a project declared
// `LANGUAGES CXX` (issue 36, cxx_only/CMakeLists.txt): 1-D reaction-diffusion on n
// interior points with zero Dirichlet boundaries, dx = 1 / (n + 1), x_i = (i + 1) dx,
//   u_i' = d (u_{i-1} - 2 u_i + u_{i+1}) / dx^2 - k u_i,
// states named in bulk (IndexedNames: u0 ... u{n-1}) and a sparse (tridiagonal)
// Jacobian.  From u_i(0) = sin(pi x_i) the semi-discrete solution is exactly
//   u_i(t) = exp(lambda t) sin(pi x_i),  lambda = -k - (4 d / dx^2) sin^2(pi dx / 2)
// (sin(pi x) is an eigenvector of the discrete Laplacian), which the check compares with
// CVODE through KLU.  The eigenvalues of the Jacobian are -k - (4 d / dx^2) sin^2(j pi
// dx / 2), j = 1 .. n.
// Its three-way additive split `imex` (issue 36's Done-when) puts the stiff diffusion in
// the implicit slow part and shares the reaction between the explicit slow part and the
// fast part,
//   fSE = -k_s u,  fSI = d u_xx (the discrete Laplacian),  fF = -(k - k_s) u,  k_s = k / 4,
// with sparse dfSI/dy (tridiagonal) and dfF/dy (diagonal), so an IMEX MRI coupling
// (IMEX_MRI_GARK3b over the ESDIRK-3-3 inner table) runs both Newton iterations through
// KLU; the same exact solution checks it (the sine is an eigenvector of every part), and
// its error at two slow steps shows the coupling's third order.
//   pde_consumer                 the check (the install test)
//   pde_consumer --eigen DIR [TIMES]   also the eigen study at TIMES (a TOML list,
//                                      default [0, 0.5, 1]), timed, into DIR
//   pde_consumer --quick-studies DIR   also eigen and stability --quick with their
//                                      defaults, each timed (CPU and wall), into DIR
#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <filesystem>
#include <iostream>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

#include "core/additive_split.h"
#include "core/ode_system.h"
#include "simulation/config.h"
#include "simulation/indexed_names.h"
#include "simulation/problem.h"
#include "simulation/registry.h"
#include "studies/study.h"

namespace {

using quadmr::kDynamic;

class ReactionDiffusion final : public quadmr::OdeSystem<kDynamic> {
 public:
  ReactionDiffusion(int n, double d, double k)
      : n_(n), d_(d), k_(k), c_(d * (n + 1.0) * (n + 1.0)),
        imex_("imex", "fSE = -k/4 u, fSI = d u_xx, fF = -3k/4 u",
              quadmr::FunctionSplit<kDynamic>::ThreeWay{
                  .slow_explicit = [this](double, const State& y, State& out) { out = -SlowShare() * y; },
                  .slow_implicit = [this](double, const State& y, State& out) { Diffusion(y, out); },
                  .fast = [this](double, const State& y, State& out) { out = -(k_ - SlowShare()) * y; },
                  .fast_jacobian = {},  // both Jacobians sparse, below
                  .slow_implicit_jacobian = {}}) {
    imex_.SetSparseSlowImplicitJacobian(Tridiagonal(), [this](double, const State&, double* v) {
      TridiagonalValues(-2 * c_, c_, v);
    });
    quadmr::SparsityPattern diagonal;
    diagonal.n = n_;
    for (int j = 0; j < n_; ++j) {
      diagonal.row_index.push_back(j);
      diagonal.col_start.push_back(j + 1);
    }
    imex_.SetSparseFastJacobian(std::move(diagonal), [this](double, const State&, double* v) {
      std::fill(v, v + n_, -(k_ - SlowShare()));
    });
  }
  int dim() const override { return n_; }
  std::vector<const quadmr::AdditiveSplit<kDynamic>*> additive_splits() const override { return {&imex_}; }
  void Evaluate(double, const State& y, const quadmr::ComponentSet& which,
                State& dydt) const override {
    for (int i = 0; i < n_; ++i)
      if (which.has(i)) {
        const double left = i > 0 ? y[i - 1] : 0.0, right = i + 1 < n_ ? y[i + 1] : 0.0;
        dydt[i] = c_ * (left - 2 * y[i] + right) - k_ * y[i];
      }
  }
  void EvaluateJacobian(double, const State&, Jacobian& jac) const override {
    jac.setZero(n_, n_);
    for (int i = 0; i < n_; ++i) {
      jac(i, i) = -2 * c_ - k_;
      if (i > 0) jac(i, i - 1) = c_;
      if (i + 1 < n_) jac(i, i + 1) = c_;
    }
  }
  Eigen::Matrix<bool, kDynamic, kDynamic> JacobianPattern() const override {
    Eigen::Matrix<bool, kDynamic, kDynamic> p = Eigen::Matrix<bool, kDynamic, kDynamic>::Constant(n_, n_, false);
    for (int i = 0; i < n_; ++i)
      for (int j = std::max(0, i - 1); j <= std::min(n_ - 1, i + 1); ++j) p(i, j) = true;
    return p;
  }
  bool has_sparse_jacobian() const override { return true; }
  quadmr::SparsityPattern JacobianSparsity() const override { return Tridiagonal(); }
  void EvaluateJacobianValues(double, const State&, double* values) const override {
    TridiagonalValues(-2 * c_ - k_, c_, values);
  }
  double Lambda() const {
    const double dx = 1.0 / (n_ + 1.0), s = std::sin(std::numbers::pi * dx / 2);
    return -k_ - 4 * d_ / (dx * dx) * s * s;
  }
  State Exact(double t) const {
    State u(n_);
    for (int i = 0; i < n_; ++i) u[i] = std::exp(Lambda() * t) * std::sin(std::numbers::pi * (i + 1.0) / (n_ + 1.0));
    return u;
  }

 private:
  double SlowShare() const { return k_ / 4; }
  void Diffusion(const State& y, State& out) const {
    out.resize(n_);
    for (int i = 0; i < n_; ++i)
      out[i] = c_ * ((i > 0 ? y[i - 1] : 0.0) - 2 * y[i] + (i + 1 < n_ ? y[i + 1] : 0.0));
  }
  quadmr::SparsityPattern Tridiagonal() const {
    quadmr::SparsityPattern p;
    p.n = n_;
    for (int j = 0; j < n_; ++j) {  // column j: rows j - 1, j, j + 1
      for (int i = std::max(0, j - 1); i <= std::min(n_ - 1, j + 1); ++i) p.row_index.push_back(i);
      p.col_start.push_back(static_cast<int>(p.row_index.size()));
    }
    return p;
  }
  void TridiagonalValues(double diagonal, double off, double* values) const {
    int slot = 0;
    for (int j = 0; j < n_; ++j)
      for (int i = std::max(0, j - 1); i <= std::min(n_ - 1, j + 1); ++i) values[slot++] = i == j ? diagonal : off;
  }

  int n_;
  double d_, k_, c_;  // c = d / dx^2
  quadmr::FunctionSplit<kDynamic> imex_;
};

constexpr int kStates = 1000;

quadmr::ModelInfo ReactionDiffusionModel() {
  quadmr::ModelInfo m;
  m.name = "reaction-diffusion";
  m.description = "1-D reaction-diffusion u' = d u_xx - k u on 1000 points (a user's PDE model)";
  m.state_names = quadmr::IndexedNames("u", 0, kStates);
  m.capabilities.sparse_jacobian = true;
  m.params = {{"d", 0.01}, {"k", 1.0}};
  m.positive = {"d"};
  // The left tenth of the grid fast (a partition named by an index range as well).
  m.partitions = {{"left", quadmr::IndexedNames("u", 0, kStates / 10)}, {"none", {}}};
  m.splits = {{"imex", "fSE = -k/4 u, fSI = d u_xx, fF = -3k/4 u (sparse dfSI/dy, dfF/dy)"}};
  m.default_partition = "none";
  m.scenarios = {{.name = "sine", .description = "from sin(pi x), t in [0, 1]", .t_final = 1.0,
                  .output_dt = 0.1}};
  m.default_scenario = "sine";
  m.default_initial = [](const quadmr::ProblemSpec& s) -> Eigen::VectorXd {
    return ReactionDiffusion(kStates, s.params.at("d"), s.params.at("k")).Exact(s.t0);
  };
  m.build = [](const quadmr::ProblemSpec& s) -> std::unique_ptr<quadmr::Problem> {
    auto sys = std::make_shared<ReactionDiffusion>(kStates, s.params.at("d"), s.params.at("k"));
    return std::make_unique<quadmr::TypedProblem<kDynamic>>(
        s, sys, [sys, t0 = s.t0](double t) { return Eigen::VectorXd(sys->Exact(t - t0)); });
  };
  return m;
}

}  // namespace

int main(int argc, char** argv) {
  quadmr::Registry registry = quadmr::Registry::BuiltIn();
  registry.AddModel(ReactionDiffusionModel());
  const quadmr::Config config = quadmr::ParseConfig(
      registry, quadmr::LoadConfigTable(std::nullopt, {"model=reaction-diffusion", "integrator.name=cvode",
                                                       "integrator.linear_solver=klu",
                                                       "integrator.rtol=1e-8", "integrator.atol=1e-12"}));
  const auto problem = quadmr::BuildProblem(registry, config);
  if (problem->dim() != kStates || problem->state_names().back() != "u999") return 1;
  const auto run = problem->Simulate(config.integrator, quadmr::ResolvePartition(registry, config), 0.1);
  if (!run.status.ok) return 1;
  double error = 0;
  for (Eigen::Index r = 0; r < run.y.rows(); ++r)
    error = std::max(error, (run.y.row(r).transpose() - *problem->Exact(problem->t0() + 0.1 * r))
                                .cwiseAbs()
                                .maxCoeff());
  // u = exp(lambda t) sin(pi x) with lambda = -1.0987: cvode at rtol = 1e-8 within 1e-6.
  if (!(error < 1e-6)) {
    std::cerr << "pde consumer: cvode/klu error " << error << " against the exact solution\n";
    return 1;
  }
  std::cout << "pde consumer ok (LANGUAGES CXX): " << kStates << " states u0 .. u999, cvode/klu max error "
            << error << " against exp(lambda t) sin(pi x)\n";
  // The IMEX MRI coupling on the three-way split through KLU (both Newton iterations:
  // the slow one on dfSI/dy, the inner ESDIRK's on dfF/dy) over the scenario (t in
  // [0, 1], output every 0.1) at H = 0.01 and 0.005 (m = 5 inner steps each).
  double imex_error[2] = {0, 0}, imex_cpu = 0;
  for (int level = 0; level < 2; ++level) {
    const double H = 0.01 / (1 << level);
    const quadmr::Config imex = quadmr::ParseConfig(
        registry, quadmr::LoadConfigTable(
                      std::nullopt, {"model=reaction-diffusion", "partition=split:imex", "integrator.name=arkode-mri",
                                     "integrator.coupling=IMEX_MRI_GARK3b", "integrator.inner_table=esdirk3",
                                     "integrator.H=" + std::to_string(H), "integrator.m=5",
                                     "integrator.linear_solver=klu", "integrator.rtol=1e-10",
                                     "integrator.atol=1e-14"}));
    const std::clock_t start = std::clock();
    const auto r = problem->Simulate(imex.integrator, quadmr::ResolvePartition(registry, imex), 0.1);
    imex_cpu += static_cast<double>(std::clock() - start) / CLOCKS_PER_SEC;
    if (!r.status.ok) {
      std::cerr << "pde consumer: arkode-mri IMEX_MRI_GARK3b on split:imex failed: " << r.status.reason << "\n";
      return 1;
    }
    // 100 (200) slow steps of the coupling, and Newton matrices evaluated.
    if (r.stats.steps_slow != (100 << level) || r.stats.jacobian_evals < 2) {
      std::cerr << "pde consumer: split:imex took " << r.stats.steps_slow << " slow steps and "
                << r.stats.jacobian_evals << " Jacobian evaluations\n";
      return 1;
    }
    for (Eigen::Index row = 0; row < r.y.rows(); ++row)
      imex_error[level] = std::max(imex_error[level], (r.y.row(row).transpose() - *problem->Exact(problem->t0() + 0.1 * row))
                                                          .cwiseAbs()
                                                          .maxCoeff());
  }
  const double order = std::log2(imex_error[0] / imex_error[1]);
  // IMEX_MRI_GARK3b is third order: 1.8e-9 at H = 0.01 and 2.3e-10 at H = 0.005 (order
  // 3.00) when written; the errors within 1e-8 and the order within 0.3 of 3.
  if (!(imex_error[0] < 1e-8) || !(std::abs(order - 3.0) < 0.3)) {
    std::cerr << "pde consumer: split:imex errors " << imex_error[0] << ", " << imex_error[1]
              << " at H = 0.01, 0.005 against the exact solution (order " << order << ", expected 3)\n";
    return 1;
  }
  std::cout << "pde consumer ok: IMEX_MRI_GARK3b on split:imex (fSE, fSI, fF) through klu, max error "
            << imex_error[0] << " at H = 0.01, " << imex_error[1] << " at H = 0.005 (order " << order
            << "), " << imex_cpu << " s CPU for the two runs\n";
  if (argc >= 3 && std::string(argv[1]) == "--eigen") {
    const std::string times = argc >= 4 ? argv[3] : "[0, 0.5, 1]";
    const quadmr::Config eigen = quadmr::ParseStudyConfig(
        registry, quadmr::LoadConfigTable(std::nullopt, {"model=reaction-diffusion", "eigen.times=" + times}));
    quadmr::Progress progress;
    const auto start = std::chrono::steady_clock::now();
    for (const auto& study : quadmr::StudyCatalog())
      if (study.name == "eigen" && !quadmr::RunStudy(study, registry, eigen, argv[2], false, progress))
        return 1;
    std::cout << "eigen study at times " << times << " on " << kStates << " states: "
              << std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() << " s\n";
  }
  if (argc >= 3 && std::string(argv[1]) == "--quick-studies") {
    const quadmr::Config quick = quadmr::ParseStudyConfig(
        registry, quadmr::LoadConfigTable(std::nullopt, {"model=reaction-diffusion"}));
    quadmr::Progress progress;
    for (const auto& study : quadmr::StudyCatalog()) {
      if (study.name != "eigen" && study.name != "stability") continue;
      const auto start = std::chrono::steady_clock::now();
      const std::clock_t cpu = std::clock();
      if (!quadmr::RunStudy(study, registry, quick, argv[2], /*quick=*/true, progress)) return 1;
      std::cout << study.name << " --quick on " << kStates << " states: "
                << static_cast<double>(std::clock() - cpu) / CLOCKS_PER_SEC << " s CPU, "
                << std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count()
                << " s wall\n";
    }
  }
  return 0;
}
