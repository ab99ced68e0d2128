#pragma once
// SUNDIALS' ark_brusselator1D_imexmri.c (examples/arkode/C_serial, shipped with
// libsundials-dev 6.4.1) registered as a user's model: the 1-D advection-diffusion-
// reaction brusselator on N = 101 points, 3 fields interleaved (state 3 i + c: u, v, w
// at x_i = i dx, dx = 1 / (N - 1)), 303 states,
//   u_t = du u_xx - au u_x + a - (w + 1) u + v u^2
//   v_t = dv v_xx - av v_x + w u - v u^2
//   w_t = dw w_xx - aw w_x + (b - w) / ep - w u
// second-order centred differences, the boundary points stationary (their derivatives
// zero), a = 0.6, b = 2, du = dv = dw = 0.01, au = av = aw = -0.001, ep = 0.01, from
//   u = a + 0.1 sin(pi x), v = b / a + 0.1 sin(pi x), w = b + 0.1 sin(pi x).
// Its splits are the example's functions, term for term (the same expressions, in the
// same order, so each rounds as the example's does):
//   split:example  two-way (solve types 0-3): fS = fs (diffusion + advection), fF = ff
//                  (the reaction), dfF/dy = Jf (the reaction Jacobian)
//   split:imex     three-way (solve types 4-7): fSE = fse (advection), fSI = fsi
//                  (diffusion), fF = ff; dfSI/dy = Jsi (the Laplace matrix), dfF/dy = Jf
// The Jacobians come dense (n x n) and sparse (CSC, the example's band matrices'
// non-zeros): dfF/dy on both splits, dfS/dy on split:example, dfSI/dy on split:imex,
// so linear_solver = klu factors the 303 x 303 Newton matrices on their structure.

#include <cmath>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

#include "core/additive_split.h"
#include "core/ode_system.h"
#include "simulation/problem.h"
#include "simulation/registry.h"

namespace quadmr::testing_models {

class Brusselator1D final : public OdeSystem<kDynamic> {
 public:
  static constexpr int kPoints = 101;
  static constexpr int kFields = 3;
  static int Idx(int x, int v) { return kFields * x + v; }

  Brusselator1D()
      : example_("example",
                 "fS = diffusion + advection, fF = the reaction (ark_brusselator1D_imexmri "
                 "solve types 0-3)",
                 [this](double, const State& y, State& out) { Slow(y, out); },
                 [this](double, const State& y, State& out) { Reaction(y, out); },
                 [this](double, const State& y, Jacobian& jac) { ReactionJacobian(y, jac); }),
        imex_("imex",
              "fSE = advection, fSI = diffusion, fF = the reaction (ark_brusselator1D_imexmri "
              "solve types 4-7)",
              FunctionSplit<kDynamic>::ThreeWay{
                  .slow_explicit = [this](double, const State& y, State& out) { Advection(y, out); },
                  .slow_implicit = [this](double, const State& y, State& out) { Diffusion(y, out); },
                  .fast = [this](double, const State& y, State& out) { Reaction(y, out); },
                  .fast_jacobian = [this](double, const State& y,
                                          Jacobian& jac) { ReactionJacobian(y, jac); },
                  .slow_implicit_jacobian = [this](double, const State&,
                                                   Jacobian& jac) { LaplaceJacobian(jac); }}) {
    // The sparse forms beside the dense ones (the example's band matrices as CSC), so
    // the Newton iterations go through KLU with linear_solver = klu.
    example_.SetSparseFastJacobian(ReactionPattern(), [this](double, const State& y, double* v) { ReactionValues(y, v); });
    example_.SetSparseSlowJacobian(NeighbourPattern(), [this](double, const State&, double* v) {
      NeighbourValues(dconst_ - aconst_, -2.0 * dconst_, dconst_ + aconst_, v);
    });
    imex_.SetSparseFastJacobian(ReactionPattern(), [this](double, const State& y, double* v) { ReactionValues(y, v); });
    imex_.SetSparseSlowImplicitJacobian(NeighbourPattern(), [this](double, const State&, double* v) {
      NeighbourValues(dconst_, -2.0 * dconst_, dconst_, v);
    });
  }

  int dim() const override { return kPoints * kFields; }

  // The example's f: diffusion + advection + reaction in one expression per entry.
  void Evaluate(double, const State& y, const ComponentSet& which, State& dydt) const override {
    for (int c = 0; c < kFields; ++c) {
      if (which.has(Idx(0, c))) dydt[Idx(0, c)] = 0.0;
      if (which.has(Idx(kPoints - 1, c))) dydt[Idx(kPoints - 1, c)] = 0.0;
    }
    for (int i = 1; i < kPoints - 1; ++i) {
      const double u = y[Idx(i, 0)], ul = y[Idx(i - 1, 0)], ur = y[Idx(i + 1, 0)];
      const double v = y[Idx(i, 1)], vl = y[Idx(i - 1, 1)], vr = y[Idx(i + 1, 1)];
      const double w = y[Idx(i, 2)], wl = y[Idx(i - 1, 2)], wr = y[Idx(i + 1, 2)];
      if (which.has(Idx(i, 0)))
        dydt[Idx(i, 0)] = (ul - 2.0 * u + ur) * dconst_ + (ur - ul) * aconst_ + a_ - (w + 1.0) * u + v * u * u;
      if (which.has(Idx(i, 1)))
        dydt[Idx(i, 1)] = (vl - 2.0 * v + vr) * dconst_ + (vr - vl) * aconst_ + w * u - v * u * u;
      if (which.has(Idx(i, 2)))
        dydt[Idx(i, 2)] = (wl - 2.0 * w + wr) * dconst_ + (wr - wl) * aconst_ + (b_ - w) / ep_ - w * u;
    }
  }
  void EvaluateJacobian(double, const State& y, Jacobian& jac) const override {
    ReactionJacobian(y, jac);
    AddLaplace(jac);
    AddAdvection(jac);
  }
  std::vector<const AdditiveSplit<kDynamic>*> additive_splits() const override {
    return {&example_, &imex_};
  }

  State Initial() const {
    State y(dim());
    const double dx = 1.0 / (kPoints - 1);
    for (int i = 0; i < kPoints; ++i) {
      const double s = 0.1 * std::sin(std::numbers::pi * i * dx);
      y[Idx(i, 0)] = a_ + s;
      y[Idx(i, 1)] = b_ / a_ + s;
      y[Idx(i, 2)] = b_ + s;
    }
    return y;
  }
  // ||field||_rms over the N points, as the example prints it.
  static double Rms(const Eigen::VectorXd& y, int field) {
    double sum = 0;
    for (int i = 0; i < kPoints; ++i) sum += y[Idx(i, field)] * y[Idx(i, field)];
    return std::sqrt(sum / kPoints);
  }

 private:
  // The example's fs: diffusion + advection.
  void Slow(const State& y, State& out) const {
    out.setZero(dim());
    for (int i = 1; i < kPoints - 1; ++i)
      for (int c = 0; c < kFields; ++c) {
        const double l = y[Idx(i - 1, c)], m = y[Idx(i, c)], r = y[Idx(i + 1, c)];
        out[Idx(i, c)] = (l - 2.0 * m + r) * dconst_ + (r - l) * aconst_;
      }
  }
  void Advection(const State& y, State& out) const {  // fse
    out.setZero(dim());
    for (int i = 1; i < kPoints - 1; ++i)
      for (int c = 0; c < kFields; ++c) out[Idx(i, c)] = (y[Idx(i + 1, c)] - y[Idx(i - 1, c)]) * aconst_;
  }
  void Diffusion(const State& y, State& out) const {  // fsi
    out.setZero(dim());
    for (int i = 1; i < kPoints - 1; ++i)
      for (int c = 0; c < kFields; ++c)
        out[Idx(i, c)] = (y[Idx(i - 1, c)] - 2.0 * y[Idx(i, c)] + y[Idx(i + 1, c)]) * dconst_;
  }
  void Reaction(const State& y, State& out) const {  // ff
    out.setZero(dim());
    for (int i = 1; i < kPoints - 1; ++i) {
      const double u = y[Idx(i, 0)], v = y[Idx(i, 1)], w = y[Idx(i, 2)];
      out[Idx(i, 0)] = a_ - (w + 1.0) * u + v * u * u;
      out[Idx(i, 1)] = w * u - v * u * u;
      out[Idx(i, 2)] = (b_ - w) / ep_ - w * u;
    }
  }
  void ReactionJacobian(const State& y, Jacobian& jac) const {  // Jf
    jac.setZero(dim(), dim());
    for (int i = 1; i < kPoints - 1; ++i) {
      const double u = y[Idx(i, 0)], v = y[Idx(i, 1)], w = y[Idx(i, 2)];
      const int iu = Idx(i, 0), iv = Idx(i, 1), iw = Idx(i, 2);
      jac(iu, iu) = -(w + 1.0) + 2.0 * u * v;
      jac(iu, iv) = u * u;
      jac(iu, iw) = -u;
      jac(iv, iu) = w - 2.0 * u * v;
      jac(iv, iv) = -u * u;
      jac(iv, iw) = u;
      jac(iw, iu) = -w;
      jac(iw, iw) = -1.0 / ep_ - u;
    }
  }
  static bool Interior(int point) { return point > 0 && point < kPoints - 1; }
  // Jf's structure: each interior point's 3 x 3 block, column by column.
  static SparsityPattern ReactionPattern() {
    SparsityPattern p;
    p.n = kPoints * kFields;
    for (int j = 0; j < p.n; ++j) {
      if (Interior(j / kFields))
        for (int row = 0; row < kFields; ++row) p.row_index.push_back(Idx(j / kFields, row));
      p.col_start.push_back(p.nnz());
    }
    return p;
  }
  void ReactionValues(const State& y, double* v) const {  // Jf's entries in its slots
    int k = 0;
    for (int i = 1; i < kPoints - 1; ++i) {
      const double u = y[Idx(i, 0)], vv = y[Idx(i, 1)], w = y[Idx(i, 2)];
      const double block[3][3] = {{-(w + 1.0) + 2.0 * u * vv, w - 2.0 * u * vv, -w},  // column u
                                  {u * u, -u * u, 0.0},                            // column v
                                  {-u, u, -1.0 / ep_ - u}};                        // column w
      for (const auto& column : block)
        for (double entry : column) v[k++] = entry;
    }
  }
  // The structure of diffusion (+ advection): row (i, c) takes (i - 1, c), (i, c),
  // (i + 1, c) at interior i.
  static SparsityPattern NeighbourPattern() {
    SparsityPattern p;
    p.n = kPoints * kFields;
    for (int j = 0; j < p.n; ++j) {
      const int point = j / kFields, c = j % kFields;
      for (int row_point : {point - 1, point, point + 1})
        if (row_point >= 0 && row_point < kPoints && Interior(row_point)) p.row_index.push_back(Idx(row_point, c));
      p.col_start.push_back(p.nnz());
    }
    return p;
  }
  // Its values: d(row)/d(left neighbour) = left, d/d(itself) = centre, d/d(right) = right.
  static void NeighbourValues(double left, double centre, double right, double* v) {
    int k = 0;
    for (int j = 0; j < kPoints * kFields; ++j) {
      const int point = j / kFields;
      // Column `point` is the right neighbour of row point - 1, the left one of point + 1.
      if (point - 1 >= 0 && Interior(point - 1)) v[k++] = right;
      if (Interior(point)) v[k++] = centre;
      if (point + 1 < kPoints && Interior(point + 1)) v[k++] = left;
    }
  }
  void LaplaceJacobian(Jacobian& jac) const {  // Jsi
    jac.setZero(dim(), dim());
    AddLaplace(jac);
  }
  void AddLaplace(Jacobian& jac) const {
    for (int i = 1; i < kPoints - 1; ++i)
      for (int c = 0; c < kFields; ++c) {
        jac(Idx(i, c), Idx(i - 1, c)) += dconst_;
        jac(Idx(i, c), Idx(i, c)) += -2.0 * dconst_;
        jac(Idx(i, c), Idx(i + 1, c)) += dconst_;
      }
  }
  void AddAdvection(Jacobian& jac) const {
    for (int i = 1; i < kPoints - 1; ++i)
      for (int c = 0; c < kFields; ++c) {
        jac(Idx(i, c), Idx(i - 1, c)) += -aconst_;
        jac(Idx(i, c), Idx(i + 1, c)) += aconst_;
      }
  }

  // The example's constants (du = dv = dw, au = av = aw): d / dx^2 and -a / (2 dx).
  const double a_ = 0.6, b_ = 2.0, ep_ = 1.0e-2;
  const double dx_ = 1.0 / (kPoints - 1);
  const double dconst_ = 0.01 / dx_ / dx_, aconst_ = -(-0.001) / 2.0 / dx_;
  FunctionSplit<kDynamic> example_, imex_;
};

// The registry entry: scenario `example` is the example's span [0, 10] with its output
// interval 1.
inline ModelInfo Brusselator1DModel() {
  ModelInfo m;
  m.name = "brusselator1d";
  m.description = "SUNDIALS' ark_brusselator1D_imexmri: 1-D advection-diffusion-reaction, 303 states";
  for (int i = 0; i < Brusselator1D::kPoints; ++i)
    for (const char* field : {"u", "v", "w"}) m.state_names.push_back(field + std::to_string(i));
  m.partitions = {{"none", {}}};
  m.splits = {{"example", "fS = diffusion + advection, fF = the reaction"},
              {"imex", "fSE = advection, fSI = diffusion, fF = the reaction"}};
  m.default_partition = "split:imex";
  m.scenarios = {{.name = "example", .description = "the example's span", .t_final = 10.0,
                  .output_dt = 1.0}};
  m.default_scenario = "example";
  m.default_initial = [](const ProblemSpec&) -> Eigen::VectorXd { return Brusselator1D().Initial(); };
  m.build = [](const ProblemSpec& s) -> std::unique_ptr<Problem> {
    return std::make_unique<TypedProblem<kDynamic>>(s, std::make_shared<Brusselator1D>());
  };
  return m;
}

}  // namespace quadmr::testing_models
