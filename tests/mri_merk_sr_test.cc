// The MERK and MRI-SR couplings of mri-adaptive (issue 33 item 3; methods/mri_adaptive.h,
// methods/mri_adaptive_tables.h), verified four ways:
//   - the tables: MERK's forcing polynomials take F_j at theta = c_j for their nodes
//     and equal the closed forms SUNDIALS 7.2 publishes; with fF = 0 every coupling is an
//     explicit Runge-Kutta method whose Butcher order conditions hold to the method's
//     order (solution row) and to the embedding's (embedding row);
//   - control off, no fast states: the step equals that Runge-Kutta method, evaluated
//     independently here, to rounding;
//   - observed fixed-step orders on kpr (method rows and embeddings);
//   - adaptive: kpr-chirp at omega = 50, rtol 1e-4 finishes; the names are listed and a
//     bad name is a one-line error with the valid choices.

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include "kpr_setup.h"
#include "test_util.h"
#include "methods/integrator_registry.h"
#include "methods/mri_adaptive.h"
#include "models/verification.h"

namespace quadmr {
namespace {

using kpr_setup::Kpr;
using kpr_setup::KprSplit;

const std::vector<MriGarkCoupling>& NewCouplings() { return MerkAndStageRestartCouplings(); }

// The abscissa a row's stage reaches (the embedding row s: 1).
double RowAbscissa(const MriGarkCoupling& cp, int i) {
  return i >= cp.stages ? 1.0 : cp.c[static_cast<size_t>(i)];
}

// With fF = 0 a stage only integrates its forcing: z_i = y_n + H sum_j A_ij F_j,
//   MERK: A_ij = sum_k W^k_ij c_i^(k+1) / (k+1)   (theta = (t - t_n) / H over [0, c_i]),
//   MRI-SR: A_ij = sum_k W^k_ij / (k+1)           ((1/c_i) r over theta in [0, 1], dt = c_i H dtheta).
// Rows 0 .. s (s: the embedding).
Eigen::MatrixXd InducedRk(const MriGarkCoupling& cp) {
  const int s = cp.stages;
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(s + 1, s);
  for (int i = 1; i <= s; ++i) {
    const double ci = RowAbscissa(cp, i);
    for (int j = 0; j < s; ++j)
      for (int k = 0; k < cp.nmat; ++k) {
        const double w = cp.W[static_cast<size_t>(k)][static_cast<size_t>(i)][static_cast<size_t>(j)];
        A(i, j) += cp.family == MriCouplingFamily::kMerk ? w * std::pow(ci, k + 1) / (k + 1)
                                                         : w / (k + 1);
      }
  }
  return A;
}

// Control off: fixed slow step H, m fixed inner steps of `table` per stage interval.
MriAdaptiveSettings FixedSettings(const MriGarkCoupling& cp, const char* table, double H, int m) {
  MriAdaptiveSettings s;
  s.coupling = &cp;
  s.inner = FindInnerRkTable(table);
  s.controller = MriController::kOff;
  s.H = H;
  s.m = m;
  return s;
}

TEST(MerkSrTables, MerkForcingInterpolatesTheStageSlopesAtTheirAbscissae) {
  for (const auto& cp : NewCouplings()) {
    if (cp.family != MriCouplingFamily::kMerk) continue;
    for (int i = 1; i <= cp.stages; ++i) {
      // r_i(theta) = sum_k theta^k sum_j W^k_ij F_j; with F_j unit vectors, r_i(0) = F_0,
      // and at a node's abscissa the node's own F_j (or F_0 when j is no node: weight 0).
      const auto& W0 = cp.W[0][static_cast<size_t>(i)];
      EXPECT_EQ(W0[0], 1.0) << cp.name << " row " << i;
      for (int j = 1; j < cp.stages; ++j) EXPECT_EQ(W0[static_cast<size_t>(j)], 0.0) << cp.name;
      for (int j = 1; j < cp.stages; ++j) {
        bool node = false;
        for (int k = 1; k < cp.nmat; ++k)
          node = node || cp.W[static_cast<size_t>(k)][static_cast<size_t>(i)][static_cast<size_t>(j)] != 0.0;
        if (!node) continue;
        const double x = cp.c[static_cast<size_t>(j)];
        for (int l = 0; l < cp.stages; ++l) {
          double weight = 0.0;
          for (int k = 0; k < cp.nmat; ++k)
            weight += std::pow(x, k) * cp.W[static_cast<size_t>(k)][static_cast<size_t>(i)][static_cast<size_t>(l)];
          EXPECT_NEAR(weight, l == j ? 1.0 : 0.0, 1e-13)
              << cp.name << " row " << i << " at c_" << j << ", weight of F_" << l;
        }
      }
    }
  }
}

// The closed forms of arkode_mri_tables.def (SUNDIALS 7.2) for the interpolation weights.
TEST(MerkSrTables, MerkCoefficientsEqualSundials72ClosedForms) {
  const MriGarkCoupling& m43 = *FindMriGarkCoupling("MERK43");
  {
    const double c3 = 0.5, c4 = 1.0 / 3.0, c5 = 5.0 / 6.0, c6 = 1.0 / 3.0;
    for (int row : {4, 5, 7}) {
      EXPECT_NEAR(m43.W[1][row][0], c4 / c3 / (c3 - c4) - c3 / c4 / (c3 - c4), 1e-13);
      EXPECT_NEAR(m43.W[1][row][2], -c4 / c3 / (c3 - c4), 1e-13);
      EXPECT_NEAR(m43.W[1][row][3], c3 / c4 / (c3 - c4), 1e-13);
      EXPECT_NEAR(m43.W[2][row][0], 1.0 / c4 / (c3 - c4) - 1.0 / c3 / (c3 - c4), 1e-13);
      EXPECT_NEAR(m43.W[2][row][2], 1.0 / c3 / (c3 - c4), 1e-13);
      EXPECT_NEAR(m43.W[2][row][3], -1.0 / c4 / (c3 - c4), 1e-13);
    }
    EXPECT_NEAR(m43.W[1][6][4], -c6 / c5 / (c5 - c6), 1e-13);
    EXPECT_NEAR(m43.W[1][6][5], c5 / c6 / (c5 - c6), 1e-13);
    EXPECT_NEAR(m43.W[2][6][0], 1.0 / c6 / (c5 - c6) - 1.0 / c5 / (c5 - c6), 1e-13);
    EXPECT_NEAR(m43.W[2][6][5], -1.0 / c6 / (c5 - c6), 1e-13);
  }
  const MriGarkCoupling& m54 = *FindMriGarkCoupling("ARKODE_MERK54");
  {
    const double c5 = 0.5, c6 = 1.0 / 3.0, c7 = 0.25, c8 = 0.7, c9 = 0.5, c10 = 2.0 / 3.0;
    const double a5 = c6 * c7 / c5 / (c5 - c6) / (c5 - c7);
    const double a6 = c5 * c7 / c6 / (c6 - c5) / (c6 - c7);
    const double a7 = c5 * c6 / c7 / (c7 - c5) / (c7 - c6);
    const double a9 = c8 * c10 / c9 / (c9 - c8) / (c9 - c10);
    const double b5 = (c6 + c7) / c5 / (c5 - c6) / (c5 - c7);
    const double b8 = (c9 + c10) / c8 / (c8 - c9) / (c8 - c10);
    const double g7 = 1.0 / c7 / (c7 - c5) / (c7 - c6);
    const double g10 = 1.0 / c10 / (c10 - c8) / (c10 - c9);
    for (int row : {7, 8, 9, 11}) {
      EXPECT_NEAR(m54.W[1][row][0], -(a5 + a6 + a7), 1e-12);
      EXPECT_NEAR(m54.W[1][row][4], a5, 1e-12);
      EXPECT_NEAR(m54.W[2][row][4], -b5, 1e-12);
      EXPECT_NEAR(m54.W[3][row][6], g7, 1e-12);
    }
    EXPECT_NEAR(m54.W[1][10][8], a9, 1e-12);
    EXPECT_NEAR(m54.W[2][10][7], -b8, 1e-12);
    EXPECT_NEAR(m54.W[3][10][9], g10, 1e-12);
    EXPECT_EQ(m54.nmat, 4);
    EXPECT_EQ(m54.stages, 11);
  }
}

// Butcher's conditions of order 1 .. 5 (the 17 rooted trees) for weights b over the
// stages 0 .. s-2 of an explicit method A (c = row sums); residuals by order.
std::vector<std::vector<double>> OrderResiduals(const Eigen::MatrixXd& A, const Eigen::VectorXd& b) {
  const Eigen::VectorXd e = Eigen::VectorXd::Ones(b.size());
  const Eigen::VectorXd c = A * e;
  const Eigen::VectorXd c2 = c.cwiseProduct(c), c3 = c2.cwiseProduct(c), c4 = c3.cwiseProduct(c);
  const Eigen::VectorXd Ac = A * c, Ac2 = A * c2, AAc = A * Ac;
  return {{b.sum() - 1.0},
          {b.dot(c) - 1.0 / 2},
          {b.dot(c2) - 1.0 / 3, b.dot(Ac) - 1.0 / 6},
          {b.dot(c3) - 1.0 / 4, b.dot(c.cwiseProduct(Ac)) - 1.0 / 8, b.dot(Ac2) - 1.0 / 12,
           b.dot(AAc) - 1.0 / 24},
          {b.dot(c4) - 1.0 / 5, b.dot(c2.cwiseProduct(Ac)) - 1.0 / 10,
           b.dot(c.cwiseProduct(Ac2)) - 1.0 / 15, b.dot(c.cwiseProduct(AAc)) - 1.0 / 30,
           b.dot(Ac.cwiseProduct(Ac)) - 1.0 / 20, b.dot(A * c3) - 1.0 / 20,
           b.dot(A * c.cwiseProduct(Ac)) - 1.0 / 40, b.dot(A * Ac2) - 1.0 / 60,
           b.dot(A * AAc) - 1.0 / 120}};
}

// With fF = 0 each coupling is an explicit RK method (InducedRk): its stage abscissae
// are the coupling's (row sums), the solution row s-1 satisfies the conditions up to
// the method's order and no further (below 5), the embedding row s up to the
// embedding's.
TEST(MerkSrTables, WithoutFastPartEachCouplingIsAnRkMethodOfItsOrders) {
  for (const auto& cp : NewCouplings()) {
    const int s = cp.stages;
    const Eigen::MatrixXd rows = InducedRk(cp);
    for (int i = 1; i <= s; ++i)
      EXPECT_NEAR(rows.row(i).sum(), RowAbscissa(cp, i), 1e-12) << cp.name << " row " << i;
    // The stages the solution and embedding rows use: 0 .. s-2 (F_{s-1} is never formed).
    const Eigen::MatrixXd A = rows.block(0, 0, s - 1, s - 1);
    EXPECT_LT(rows.block(0, s - 1, s + 1, 1).cwiseAbs().maxCoeff(), 1e-15) << cp.name;
    for (int k = 0; k < s - 1; ++k)
      for (int j = k; j < s - 1; ++j) EXPECT_EQ(A(k, j), 0.0) << cp.name << " explicit";
    const auto sol = OrderResiduals(A, rows.row(s - 1).head(s - 1).transpose());
    const auto emb = OrderResiduals(A, rows.row(s).head(s - 1).transpose());
    for (int q = 1; q <= cp.order; ++q)
      for (double r : sol[static_cast<size_t>(q - 1)])
        EXPECT_NEAR(r, 0.0, 1e-11) << cp.name << " solution, order " << q;
    for (int q = 1; q <= cp.embedding_order; ++q)
      for (double r : emb[static_cast<size_t>(q - 1)])
        EXPECT_NEAR(r, 0.0, 1e-11) << cp.name << " embedding, order " << q;
    // The solution misses a condition of the next order (so its order is q, not more).
    if (cp.order < 5) {
      double miss = 0.0;
      for (double r : sol[static_cast<size_t>(cp.order)]) miss = std::max(miss, std::abs(r));
      EXPECT_GT(miss, 1e-6) << cp.name << ": the solution is of order " << cp.order;
    }
  }
}

// Control off and no fast states (partition none: fF = 0, fS = f): the inner solves
// integrate the forcing polynomials (degree <= 3 in t) with fixed rk4 steps, which is
// exact, so each step equals the RK method InducedRk evaluated here on f directly.
TEST(MriMerkSr, ControlOffWithoutFastStatesEqualsTheInducedRkMethod) {
  const Partition none{"none", 2, 0};
  const double H = 0.01;
  const int steps = 20;
  for (const auto& cp : NewCouplings()) {
    MriAdaptive<2> integrator(Kpr(), none, FixedSettings(cp, "rk4", H, 3));
    integrator.Reset(0.0, Kpr().Exact(0.0));
    ASSERT_TRUE(integrator.AdvanceTo(steps * H)) << integrator.status().reason;
    const Eigen::MatrixXd A = InducedRk(cp);
    const int st = cp.stages;
    Vector<2> y = Kpr().Exact(0.0);
    std::vector<Vector<2>> F(static_cast<size_t>(st));
    for (int n = 0; n < steps; ++n) {
      const double t = n * H;
      Vector<2> z = y;
      for (int i = 0; i < st; ++i) {
        z = y;
        for (int j = 0; j < i; ++j) z += H * A(i, j) * F[static_cast<size_t>(j)];
        Kpr().Evaluate(t + RowAbscissa(cp, i) * H, z, ComponentSet(Bit(0) | Bit(1)),
                       F[static_cast<size_t>(i)]);
      }
      y = z;  // row s-1, the solution
    }
    const double diff = (integrator.y() - y).norm() / y.norm();
    EXPECT_LT(diff, 1e-13) << cp.name;
    EXPECT_GT((y - Kpr().Exact(steps * H)).norm() / y.norm(), 1e3 * diff)
        << cp.name << ": the agreement is far inside the method's error";
  }
}

// Fixed slow step H, inner dp54 with h = H / 10 (its error far below the coupling's):
// the error at t = 0.1 .. 1 against the exact solution (kpr, or kpr-chirp), with the
// method rows or the embedding propagated; `mode` the slow implicit part (IMEX-MRI-SR).
// A failed run has error +inf (its reason printed).
template <class System>
double FixedError(const System& sys, const MriGarkCoupling& cp, double H, bool embedding,
                  MriSlowImplicit mode = MriSlowImplicit::kNone) {
  MriAdaptiveSettings s = FixedSettings(cp, "dp54", H, 10);
  s.propagate_embedding = embedding;
  s.slow_implicit = mode;
  MriAdaptive<2> integrator(sys, KprSplit(), s);
  integrator.Reset(0.0, sys.Exact(0.0));
  double e = 0.0;
  for (int k = 1; k <= 10; ++k) {
    if (!integrator.AdvanceTo(0.1 * k)) {
      std::printf("%s at H = %g: %s\n", cp.name.c_str(), H, integrator.status().reason.c_str());
      return std::numeric_limits<double>::infinity();
    }
    e = std::max(e, (integrator.y() - sys.Exact(0.1 * k)).cwiseAbs().maxCoeff());
  }
  return e;
}
double KprFixedError(const MriGarkCoupling& cp, double H, bool embedding) {
  return FixedError(Kpr(), cp, H, embedding);
}
const KprChirpSystem& Chirp50() {
  static const KprChirpSystem sys = [] {
    KprChirpParams p;
    p.omega = 50.0;
    return KprChirpSystem(p);
  }();
  return sys;
}

// The H where kpr's errors are asymptotic (its slow part is stiff, G = -100: the
// low orders reach theirs only below H ~ 0.003) and above rounding (MERK54: 1e-12 at
// H = 0.00125).  Measured slopes over these H (method, embedding): MERK21 2.04, 1.00;
// MERK32 3.07, 2.07; MERK43 4.13, 3.12; MERK54 5.13, 4.13; SR21 1.97, 1.97; SR32 2.99,
// 2.11; SR43 4.14, 3.15.  Each MERK embedding is the next lower MERK's solution (equal
// errors).  SR21's embedding converges at order 2 on kpr, not its published 1 (its row
// satisfies the order-2 Runge-Kutta conditions, MerkSrTables above; 1 is the bound the
// paper guarantees), so 2 is asserted for it.
struct OrderCase {
  const char* coupling;
  std::vector<double> kpr_H, chirp_H;
  int embedding_observed;
};
const std::vector<OrderCase>& OrderCases() {
  static const std::vector<OrderCase> cases = {
      {"MERK21", {0.00125, 0.000625, 0.0003125}, {0.00125, 0.000625, 0.0003125}, 1},
      {"MERK32", {0.0025, 0.00125, 0.000625}, {0.0025, 0.00125, 0.000625}, 2},
      {"MERK43", {0.005, 0.0025, 0.00125}, {0.005, 0.0025, 0.00125}, 3},
      {"MERK54", {0.005, 0.0025, 0.00125}, {0.005, 0.0025, 0.00125}, 4},
      {"IMEX_MRI_SR21", {0.0025, 0.00125, 0.000625}, {0.0025, 0.00125, 0.000625}, 2},
      {"IMEX_MRI_SR32", {0.0025, 0.00125, 0.000625}, {0.00125, 0.000625, 0.0003125}, 2},
      {"IMEX_MRI_SR43", {0.005, 0.0025, 0.00125}, {0.00125, 0.000625, 0.0003125}, 3}};
  return cases;
}

// The slope of log error against log H over `H` (printed).
template <class System>
double ObservedSlope(const System& sys, const char* coupling, const std::vector<double>& H,
                     bool embedding) {
  const MriGarkCoupling& cp = *FindMriGarkCoupling(coupling);
  std::vector<double> err;
  for (double h : H) err.push_back(FixedError(sys, cp, h, embedding));
  const double slope = testing::LogLogSlope(H, err);
  std::printf("%-14s %s slope %.2f (errors %.3g .. %.3g)\n", coupling,
              embedding ? "embedding" : "method   ", slope, err.front(), err.back());
  return slope;
}

TEST(MriMerkSr, ObservedOrdersOfMethodsAndEmbeddingsOnKpr) {
  for (const auto& c : OrderCases()) {
    const MriGarkCoupling& cp = *FindMriGarkCoupling(c.coupling);
    EXPECT_NEAR(ObservedSlope(Kpr(), c.coupling, c.kpr_H, false), cp.order, 0.3) << c.coupling;
    EXPECT_NEAR(ObservedSlope(Kpr(), c.coupling, c.kpr_H, true), c.embedding_observed, 0.3)
        << c.coupling;
    EXPECT_GE(c.embedding_observed, cp.embedding_order) << c.coupling;
  }
}

// The same on kpr-chirp at omega = 50 (issue 33: fixed-step orders on kpr and
// kpr-chirp), the method rows.  Measured slopes: MERK21 2.02, MERK32 3.04, MERK43 4.05,
// MERK54 5.04, SR21 1.99, SR32 3.01, SR43 4.05.
TEST(MriMerkSr, ObservedOrdersOfMethodsOnKprChirp) {
  for (const auto& c : OrderCases())
    EXPECT_NEAR(ObservedSlope(Chirp50(), c.coupling, c.chirp_H, false),
                FindMriGarkCoupling(c.coupling)->order, 0.3)
        << c.coupling;
}

// The adaptive method on kpr-chirp (omega = 50, t in [0, 5], atol 1e-11, rtol 1e-4,
// decoupled I controller, SUNDIALS' default inner ERK of the coupling's order): every
// new coupling finishes, with inner = erk and (MERK43, SR43) inner = dirk, at an error
// within 100 rtol.  Measured slow steps, error / rtol: MERK21 287, 3.9; MERK32 209, 55;
// MERK43 222, 23; MERK54 209, 6.0; SR21 110, 52; SR32 183, 52; SR43 202, 22; dirk:
// MERK43 282, 12; SR43 228, 18.
TEST(MriMerkSr, AdaptiveRunsFinishOnKprChirpAtRtol1em4) {
  KprChirpParams p;
  p.omega = 50.0;
  const KprChirpSystem sys(p);
  const Partition split{"split", 2, Bit(1)};
  struct Case {
    std::string coupling, inner;
  };
  std::vector<Case> cases;
  for (const auto& cp : NewCouplings()) cases.push_back({cp.name, "erk"});
  // The implicit inner method too (a MERK group's later stages continue its solve).
  cases.push_back({"MERK43", "dirk"});
  cases.push_back({"IMEX_MRI_SR43", "dirk"});
  for (const auto& c : cases) {
    IntegratorOptions o;
    o.name = "mri-adaptive";
    o.coupling = c.coupling;
    o.inner = c.inner;
    o.rtol = 1e-4;
    o.atol = 1e-11;
    auto integrator = MakeIntegrator<2>(o, sys, split);
    integrator->Reset(0.0, sys.Exact(0.0));
    double err = 0.0;
    bool ok = true;
    for (int k = 1; k <= 20 && ok; ++k) {
      ok = integrator->AdvanceTo(0.25 * k);
      if (ok) err = std::max(err, (integrator->y() - sys.Exact(0.25 * k)).cwiseAbs().maxCoeff());
    }
    std::printf("%-14s %s: slow steps %lld, error / rtol %.3g\n", c.coupling.c_str(),
                c.inner.c_str(), static_cast<long long>(integrator->stats().steps_slow), err / 1e-4);
    ASSERT_TRUE(ok) << c.coupling << ": " << integrator->status().reason;
    EXPECT_GT(integrator->stats().steps_slow, 20) << c.coupling;
    EXPECT_LT(err, 100 * 1e-4) << c.coupling;
  }
}

TEST(MriMerkSr, ListedAndABadNameListsTheValidChoices) {
  // `quadmr list` prints the catalog's description and defaults.
  const IntegratorInfo* info = &FindIntegrator("mri-adaptive");
  IntegratorOptions o;
  o.name = "mri-adaptive";
  o.coupling = "MERK99";
  const std::string message = kpr_setup::InputErrorOf(o);
  EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  EXPECT_NE(message.find("integrator.coupling"), std::string::npos) << message;
  for (const auto& cp : NewCouplings()) {
    EXPECT_NE((info->description + info->defaults).find(cp.name), std::string::npos) << cp.name;
    EXPECT_NE(message.find(cp.name), std::string::npos) << message;
  }
}

// --- IMEX-MRI-SR with an implicit slow part (issue 33 item 3, slow_implicit) ---

// Control off, no fast states (partition none: fF = 0, every state slow), kpr's IMEX
// split (fSE = r'(t) / (2u), fSI = f - fSE): the step is the additive Runge-Kutta
// method of the published tables, computed here from them directly,
//   z_i = y_n + H sum_{j<i} A_ij F_j + H sum_{j<i} G_ij Fsi_j + H G_ii fSI(t_i, z_i),
// A = InducedRk (the forcing's exact integral), F_j = f(t_j, z_j), Fsi_j = fSI(t_j, z_j),
// each implicit stage by full Newton on the analytic Jacobian to 1e-15.  The result
// is far from the explicit form's (G matters), and the integrator equals it to rounding.
Vector<2> Kpr_f(double t, const Vector<2>& y) {
  Vector<2> f;
  Kpr().Evaluate(t, y, ComponentSet(Bit(0) | Bit(1)), f);
  return f;
}
Vector<2> Kpr_fsi(double t, const Vector<2>& y) {
  Vector<2> g = Vector<2>::Zero();
  Kpr().imex_explicit_part()->Evaluate(t, y, g);
  return Kpr_f(t, y) - g;
}
Matrix<2> Kpr_jsi(double t, const Vector<2>& y) {
  Matrix<2> j, je = Matrix<2>::Zero();
  Kpr().EvaluateJacobian(t, y, j);
  Kpr().imex_explicit_part()->Jacobian(t, y, je);
  return j - je;
}

Vector<2> ImexArkReference(const MriGarkCoupling& cp, double H, int steps) {
  const Eigen::MatrixXd A = InducedRk(cp);
  const int st = cp.stages;
  Vector<2> y = Kpr().Exact(0.0);
  std::vector<Vector<2>> F(static_cast<size_t>(st)), Fsi(static_cast<size_t>(st));
  for (int n = 0; n < steps; ++n) {
    const double t = n * H;
    Vector<2> z = y;
    F[0] = Kpr_f(t, y);
    Fsi[0] = Kpr_fsi(t, y);
    for (int i = 1; i < st; ++i) {
      const double ti = t + RowAbscissa(cp, i) * H;
      Vector<2> data = y;
      for (int j = 0; j < i; ++j)
        data += H * A(i, j) * F[static_cast<size_t>(j)] +
                H * cp.G[static_cast<size_t>(i)][static_cast<size_t>(j)] * Fsi[static_cast<size_t>(j)];
      const double hg = H * cp.G[static_cast<size_t>(i)][static_cast<size_t>(i)];
      z = data;
      for (int it = 0; it < 50 && hg != 0.0; ++it) {
        const Vector<2> res = z - data - hg * Kpr_fsi(ti, z);
        const Vector<2> d = (Matrix<2>::Identity() - hg * Kpr_jsi(ti, z)).lu().solve(res);
        z -= d;
        if (d.norm() <= 1e-15 * z.norm()) break;
      }
      F[static_cast<size_t>(i)] = Kpr_f(ti, z);
      Fsi[static_cast<size_t>(i)] = Kpr_fsi(ti, z);
    }
    y = z;  // row s-1, the solution
  }
  return y;
}

TEST(MriImexSr, ControlOffWithoutFastStatesEqualsThePublishedImexTableau) {
  const Partition none{"none", 2, 0};
  const double H = 0.01;
  const int steps = 20;
  for (const auto& cp : NewCouplings()) {
    if (cp.family != MriCouplingFamily::kStageRestart) continue;
    auto run = [&](MriSlowImplicit mode) {
      MriAdaptiveSettings s = FixedSettings(cp, "rk4", H, 3);
      s.slow_implicit = mode;
      MriAdaptive<2> integrator(Kpr(), none, s);
      integrator.Reset(0.0, Kpr().Exact(0.0));
      EXPECT_TRUE(integrator.AdvanceTo(steps * H)) << integrator.status().reason;
      EXPECT_EQ(integrator.stats().linear_solves > 0, mode != MriSlowImplicit::kNone) << cp.name;
      return Vector<2>(integrator.y());
    };
    const Vector<2> y = ImexArkReference(cp, H, steps);
    const Vector<2> imex = run(MriSlowImplicit::kSplit), expl = run(MriSlowImplicit::kNone);
    const double diff = (imex - y).norm() / y.norm();
    std::printf("%-14s IMEX vs tableau %.2e, vs explicit form %.2e\n", cp.name.c_str(), diff,
                (expl - y).norm() / y.norm());
    EXPECT_LT(diff, 1e-13) << cp.name;
    EXPECT_GT((expl - y).norm() / y.norm(), 1e3 * diff) << cp.name << ": G changes the result";
  }
}

// Fixed slow step with the implicit slow part (kpr, fast = {v}, inner dp54 at H / 10),
// slow_implicit = split and all; the error at t = 0.1 .. 1 against the exact solution.
double ImexFixedError(const MriGarkCoupling& cp, double H, MriSlowImplicit mode, bool embedding) {
  return FixedError(Kpr(), cp, H, embedding, mode);
}

// Fixed-step orders with the implicit slow part (split: kpr's fSE explicit, the rest
// of fS implicit), method rows and embeddings, over H where kpr's errors are
// asymptotic.  Measured slopes (MriImexSrExplore below): SR21 1.95, embedding 2.02
// (above its published 1, as in the explicit form); SR32 2.87, embedding 2.17 (2.68,
// 2.83, 2.91 over successive halvings from H = 0.0025: it approaches 3 from below at
// this stiffness, H |G| = 0.03 .. 0.25); SR43 3.96, embedding 3.00.
TEST(MriImexSr, ObservedOrdersWithTheImplicitSlowPartOnKpr) {
  struct Case {
    const char* coupling;
    std::vector<double> H, H_embedding;
    int embedding_observed;
  };
  const std::vector<Case> cases = {
      {"IMEX_MRI_SR21", {0.00125, 0.000625, 0.0003125}, {0.00125, 0.000625, 0.0003125}, 2},
      {"IMEX_MRI_SR32", {0.00125, 0.000625, 0.0003125}, {0.00125, 0.000625, 0.0003125}, 2},
      {"IMEX_MRI_SR43", {0.0025, 0.00125, 0.000625}, {0.0025, 0.00125, 0.000625}, 3}};
  for (const auto& c : cases) {
    const MriGarkCoupling& cp = *FindMriGarkCoupling(c.coupling);
    for (bool emb : {false, true}) {
      const std::vector<double>& H = emb ? c.H_embedding : c.H;
      std::vector<double> err;
      for (double h : H) err.push_back(ImexFixedError(cp, h, MriSlowImplicit::kSplit, emb));
      const double slope = testing::LogLogSlope(H, err);
      std::printf("%-14s split %s slope %.2f (errors %.3g .. %.3g)\n", c.coupling,
                  emb ? "embedding" : "method   ", slope, err.front(), err.back());
      EXPECT_NEAR(slope, emb ? c.embedding_observed : cp.order, 0.3) << c.coupling << (emb ? " embedding" : "");
    }
  }
}

// What the implicit slow part buys on kpr (slow stiffness G = -100): at H = 0.05
// (H |G| = 5, past the explicit form's stability bound) the explicit form's error is
// 0.06 .. 21 and the IMEX form's 9e-6 .. 4e-5 (split) and 6e-6 .. 7.5e-6 (all: fS
// wholly implicit).
TEST(MriImexSr, TheImplicitSlowPartIsStablePastTheExplicitBound) {
  for (const auto& cp : NewCouplings()) {
    if (cp.family != MriCouplingFamily::kStageRestart) continue;
    const double explicit_form = ImexFixedError(cp, 0.05, MriSlowImplicit::kNone, false);
    const double split = ImexFixedError(cp, 0.05, MriSlowImplicit::kSplit, false);
    const double all = ImexFixedError(cp, 0.05, MriSlowImplicit::kAll, false);
    EXPECT_GT(explicit_form, 1e-2) << cp.name;
    EXPECT_LT(split, 1e-4) << cp.name;
    EXPECT_LT(all, 1e-4) << cp.name;
  }
}

// Adaptive with the implicit slow part: kpr-chirp (omega = 50, rtol 1e-4, atol 1e-11,
// decoupled) finishes with error within 100 rtol; Newton's work is counted.
TEST(MriImexSr, AdaptiveRunsFinishOnKprChirpWithTheImplicitSlowPart) {
  const Partition split{"split", 2, Bit(1)};
  for (const auto& cp : NewCouplings()) {
    if (cp.family != MriCouplingFamily::kStageRestart) continue;
    IntegratorOptions o;
    o.name = "mri-adaptive";
    o.coupling = cp.name;
    o.slow_implicit = "split";
    o.rtol = 1e-4;
    o.atol = 1e-11;
    auto integrator = MakeIntegrator<2>(o, Chirp50(), split);
    integrator->Reset(0.0, Chirp50().Exact(0.0));
    double err = 0.0;
    bool ok = true;
    for (int k = 1; k <= 20 && ok; ++k) {
      ok = integrator->AdvanceTo(0.25 * k);
      if (ok) err = std::max(err, (integrator->y() - Chirp50().Exact(0.25 * k)).cwiseAbs().maxCoeff());
    }
    const auto& st = integrator->stats();
    std::printf("%-14s split: slow steps %lld, Newton iterations %lld, error / rtol %.3g\n",
                cp.name.c_str(), static_cast<long long>(st.steps_slow),
                static_cast<long long>(st.linear_solves), err / 1e-4);
    ASSERT_TRUE(ok) << cp.name << ": " << integrator->status().reason;
    EXPECT_GT(st.linear_solves, st.steps_slow) << cp.name;
    EXPECT_GE(st.jacobian_evals, st.steps_slow) << cp.name << ": J_SI once per attempt";
    EXPECT_LT(err, 100 * 1e-4) << cp.name;
  }
}

TEST(MriImexSr, BadSlowImplicitSettingsAreOneLineErrorsNamingTheField) {
  IntegratorOptions o;
  o.name = "mri-adaptive";
  o.coupling = "MERK43";
  o.slow_implicit = "split";
  std::string message = kpr_setup::InputErrorOf(o);
  EXPECT_NE(message.find("integrator.slow_implicit"), std::string::npos) << message;
  EXPECT_NE(message.find("IMEX_MRI_SR32"), std::string::npos) << message;
  o.coupling = "IMEX_MRI_SR32";
  o.slow_implicit = "sometimes";
  message = kpr_setup::InputErrorOf(o);
  EXPECT_NE(message.find("integrator.slow_implicit"), std::string::npos) << message;
  EXPECT_NE(message.find("split"), std::string::npos) << message;
  // kpr's explicit term fSE lives on u: with u fast the split cannot be used.
  o.slow_implicit = "split";
  try {
    MakeIntegrator<2>(o, Kpr(), Partition{"u-fast", 2, Bit(0)});
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    message = e.what();
  }
  EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  EXPECT_NE(message.find("integrator.slow_implicit"), std::string::npos) << message;
  EXPECT_NE(message.find("u-fast"), std::string::npos) << message;
}

// Measurement (not a test): the implicit form's error table over H.
TEST(MriImexSrExplore, DISABLED_KprErrorsOverH) {
  for (const auto& cp : MerkAndStageRestartCouplings()) {
    if (cp.family != MriCouplingFamily::kStageRestart) continue;
    for (auto mode : {MriSlowImplicit::kNone, MriSlowImplicit::kSplit, MriSlowImplicit::kAll})
      for (bool emb : {false, true}) {
        std::printf("%-14s mode %d %s", cp.name.c_str(), static_cast<int>(mode), emb ? "emb" : "sol");
        for (double H : {0.1, 0.05, 0.02, 0.01, 0.005, 0.0025, 0.00125, 0.000625, 0.0003125})
          std::printf(" %.3e", ImexFixedError(cp, H, mode, emb));
        std::printf("\n");
      }
  }
}

// Measurement (not a test: the error table the H ranges above were chosen from; run
// with --gtest_also_run_disabled_tests).
TEST(MriMerkSrExplore, DISABLED_KprErrorsOverH) {
  for (const auto& cp : MerkAndStageRestartCouplings())
    for (bool emb : {false, true}) {
      std::printf("%-14s %s", cp.name.c_str(), emb ? "emb" : "sol");
      for (double H : {0.02, 0.01, 0.005, 0.0025, 0.00125, 0.000625, 0.0003125})
        std::printf(" %.3e", KprFixedError(cp, H, emb));
      std::printf("\n%-14s %s chirp", cp.name.c_str(), emb ? "emb" : "sol");
      for (double H : {0.02, 0.01, 0.005, 0.0025, 0.00125, 0.000625, 0.0003125})
        std::printf(" %.3e", FixedError(Chirp50(), cp, H, emb));
      std::printf("\n");
    }
}


// Measurement (not a test): the adaptive runs on kpr-chirp as the SUNDIALS study sets
// them up (t in [0, 5], 20 outputs, atol 1e-11, fast rtol = rtol, decoupled), every
// coupling, omega = 50 and 500, rtol 1e-3 .. 1e-6: slow and fast steps, error / rtol.
TEST(MriMerkSrExplore, DISABLED_AdaptiveOnKprChirp) {
  const Partition split{"split", 2, Bit(1)};
  for (double omega : {50.0, 500.0}) {
    KprChirpParams p;
    p.omega = omega;
    const KprChirpSystem sys(p);
    for (const auto* family : {&MriGarkCouplings(), &MerkAndStageRestartCouplings()})
      for (const auto& cp : *family)
        for (double rtol : {1e-3, 1e-4, 1e-5, 1e-6}) {
          IntegratorOptions o;
          o.name = "mri-adaptive";
          o.coupling = cp.name;
          o.rtol = rtol;
          o.atol = 1e-11;
          auto integrator = MakeIntegrator<2>(o, sys, split);
          integrator->Reset(0.0, sys.Exact(0.0));
          double err = 0.0;
          bool ok = true;
          for (int k = 1; k <= 20 && ok; ++k) {
            ok = integrator->AdvanceTo(0.25 * k);
            if (ok) err = std::max(err, (integrator->y() - sys.Exact(0.25 * k)).cwiseAbs().maxCoeff());
          }
          const auto& st = integrator->stats();
          std::printf("omega %4.0f %-14s rtol %.0e %s slow %6lld (rej %4lld) fast %8lld slow_f %8lld "
                      "fast_f %9lld err/rtol %.3g\n",
                      omega, cp.name.c_str(), rtol, ok ? "ok  " : "FAIL",
                      static_cast<long long>(st.steps_slow),
                      static_cast<long long>(st.steps_slow_rejected),
                      static_cast<long long>(st.steps_fast), static_cast<long long>(st.rhs_calls_slow),
                      static_cast<long long>(st.rhs_calls_fast), err / rtol);
        }
  }
}
}  // namespace
}  // namespace quadmr
