// The swarm of SPEC 1.7: its sparse analytic Jacobian against central finite
// differences at N = 5, the ring neighbours, formation and initial state, and the
// single-vehicle closed loop it is built from.

#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "core/errors.h"
#include "models/swarm.h"
#include "step_reference.h"
#include "test_util.h"

namespace quadmr {
namespace {

using testing::CentralDifferences;

using testing::StepReference;

Swarm MakeSwarm(int n, int k) {
  return Swarm(Airframe{}, CascadeGains{}, StepReference(), SwarmParams{n, k, 0.2, 2.0});
}

Eigen::VectorXd Eval(const Swarm& s, double t, const Eigen::VectorXd& y) {
  Eigen::VectorXd f = Eigen::VectorXd::Zero(s.dim());
  s.Evaluate(t, y, ComponentSet::All(s.dim()), f);
  return f;
}

// The initial state moved by a random perturbation, so that no entry is special.
Eigen::VectorXd PerturbedState(const Swarm& s, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-0.3, 0.3);
  Eigen::VectorXd y = s.InitialState();
  for (Eigen::Index i = 0; i < y.size(); ++i) y[i] += u(rng);
  return y;
}

TEST(Swarm, SparseJacobianMatchesCentralDifferencesAtFiveVehicles) {
  std::mt19937_64 rng(5);
  for (int k : {2, 4}) {
    const Swarm s = MakeSwarm(5, k);
    s.JacobianSparsity().Validate();
    for (int trial = 0; trial < 3; ++trial) {
      const Eigen::VectorXd y = PerturbedState(s, rng);
      Eigen::MatrixXd jac;
      s.EvaluateJacobian(0.4, y, jac);
      const Eigen::MatrixXd fd =
          CentralDifferences([&](const Eigen::VectorXd& yy) { return Eval(s, 0.4, yy); }, y);
      const double scale = std::max(1.0, fd.cwiseAbs().maxCoeff());
      EXPECT_LT((jac - fd).cwiseAbs().maxCoeff() / scale, 1e-6) << "K = " << k;
      // Nothing outside the pattern: the finite differences vanish there.
      const auto pattern = s.JacobianPattern();
      for (Eigen::Index j = 0; j < fd.cols(); ++j)
        for (Eigen::Index i = 0; i < fd.rows(); ++i)
          if (!pattern(i, j)) {
            EXPECT_LT(std::abs(fd(i, j)), 1e-7) << i << "," << j;
          }
    }
  }
}

TEST(Swarm, NeighboursFormARingWithoutSelfOrRepeats) {
  EXPECT_EQ(MakeSwarm(5, 2).Neighbours(0), (std::vector<int>{1, 4}));
  EXPECT_EQ(MakeSwarm(5, 4).Neighbours(2), (std::vector<int>{0, 1, 3, 4}));
  EXPECT_EQ(MakeSwarm(3, 4).Neighbours(0), (std::vector<int>{1, 2}));  // i +- 2 repeat i -+ 1
  EXPECT_EQ(MakeSwarm(2, 2).Neighbours(1), (std::vector<int>{0}));
  EXPECT_TRUE(MakeSwarm(1, 2).Neighbours(0).empty());
  EXPECT_TRUE(MakeSwarm(6, 0).Neighbours(3).empty());
}

TEST(Swarm, PatternHoldsOwnBlocksAndNeighbourPositionColumnsOnly) {
  const Swarm one = MakeSwarm(1, 2);
  const Swarm s = MakeSwarm(7, 2);
  const int own = one.JacobianSparsity().nnz();
  // Each neighbour adds the rows that the own block has in columns x, y, z.
  const auto block = one.JacobianPattern();
  const int position_rows = static_cast<int>(block.leftCols(3).count());
  EXPECT_EQ(s.JacobianSparsity().nnz(), 7 * own + 7 * 2 * position_rows);
  EXPECT_EQ(s.jacobian_block_size(), 12);
}

TEST(Swarm, FormationOffsetsAndInitialStateFollowSpec17) {
  const Swarm s = MakeSwarm(10, 2);  // W = ceil(sqrt 10) = 4
  EXPECT_EQ(s.Offset(5), (std::array<double, 3>{2.0, 2.0, 0.0}));
  EXPECT_EQ(s.Offset(9), (std::array<double, 3>{2.0, 4.0, 0.0}));
  EXPECT_EQ(MakeSwarm(9, 2).Offset(8), (std::array<double, 3>{4.0, 4.0, 0.0}));  // W = 3
  const Eigen::VectorXd y0 = s.InitialState();
  const int i = 7;
  const double a = std::sin(1.3 * i + 0.7), b = std::cos(2.1 * i + 0.3), c = std::sin(0.37 * i + 1.1);
  EXPECT_DOUBLE_EQ(y0[12 * i + kX], 2.0 * 3 + 0.5 * a);
  EXPECT_DOUBLE_EQ(y0[12 * i + kY], 2.0 * 1 + 0.5 * b);
  EXPECT_DOUBLE_EQ(y0[12 * i + kZ], 0.2 * c);
  EXPECT_DOUBLE_EQ(y0[12 * i + kPhi], 0.1 * b);
  EXPECT_DOUBLE_EQ(y0[12 * i + kTheta], -0.1 * a);
  EXPECT_DOUBLE_EQ(y0[12 * i + kPsi], 0.2 * c);
  EXPECT_EQ(y0[12 * i + kVx], 0.0);
  EXPECT_EQ(SwarmStateNames(2)[13], "y.1");
}

TEST(Swarm, UncoupledVehicleEqualsTheSingleClosedLoopWithItsOffsetReference) {
  const Swarm s = Swarm(Airframe{}, CascadeGains{}, StepReference(), SwarmParams{4, 2, 0.0, 2.0});
  const Eigen::VectorXd y = s.InitialState();
  const Eigen::VectorXd f = Eval(s, 0.1, y);
  Reference ref = StepReference();
  ref.x += 2.0;  // vehicle 1 sits at o_1 = (2, 0, 0)
  const ClosedLoopQuadrotor single(Airframe{}, CascadeGains{}, ref);
  QuadState fi = QuadState::Zero();
  single.Evaluate(0.1, QuadState(y.segment<12>(12)), AllComponents(12), fi);
  EXPECT_EQ((f.segment<12>(12) - fi).cwiseAbs().maxCoeff(), 0.0);
}

TEST(Swarm, SplitEvaluationEqualsFullEvaluationBitForBit) {
  const Swarm s = MakeSwarm(70, 2);  // 840 states: components past the first 64 words too
  std::mt19937_64 rng(3);
  const Eigen::VectorXd y = PerturbedState(s, rng);
  const Eigen::VectorXd full = Eval(s, 0.2, y);
  ComponentSet fast;
  for (int i = 0; i < s.vehicles(); ++i)
    for (int c : {kVx, kVy, kQ, kR}) fast.insert(12 * i + c);
  Eigen::VectorXd split = Eigen::VectorXd::Constant(s.dim(), 7.0);
  s.Evaluate(0.2, y, fast, split);
  s.Evaluate(0.2, y, fast.Complement(s.dim()), split);
  EXPECT_EQ((split - full).cwiseAbs().maxCoeff(), 0.0);
}

TEST(Swarm, BadParametersNameTheField) {
  EXPECT_NE(CheckSwarmParams(4, 3, 0.2, 2).find("params.K"), std::string::npos);
  EXPECT_NE(CheckSwarmParams(0, 2, 0.2, 2).find("params.N"), std::string::npos);
  EXPECT_NE(CheckSwarmParams(2.5, 2, 0.2, 2).find("params.N"), std::string::npos);
  EXPECT_TRUE(CheckSwarmParams(16, 2, 0.2, 2).empty());
  EXPECT_THROW(Swarm(Airframe{}, CascadeGains{}, StepReference(), SwarmParams{4, 1, 0.2, 2}),
               InputError);
}

TEST(Swarm, DenseJacobianFormsAreRefusedAtLargeNButTheSparseOneWorks) {
  const Swarm s = MakeSwarm(kMaxDenseVehicles + 1, 2);
  Eigen::MatrixXd jac;
  EXPECT_THROW(s.EvaluateJacobian(0.0, s.InitialState(), jac), InputError);
  std::vector<double> values(static_cast<size_t>(s.JacobianSparsity().nnz()));
  s.EvaluateJacobianValues(0.0, s.InitialState(), values.data());
  EXPECT_TRUE(std::all_of(values.begin(), values.end(), [](double v) { return std::isfinite(v); }));
}

// SPEC 6.5: the work is bounded before it starts, and a swarm step evaluates every
// vehicle, so the bound is on steps x N (5e4 rk4 steps x 1e5 vehicles = 5e9 > 1e9).
TEST(Swarm, WorkBoundCountsEveryVehicleOfEveryStep) {
  const auto r = testing::RunCli("simulate --set model=swarm --set params.N=100000 --set t_final=50 "
                                 "--set output_dt=50 --out -");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("(t_final - t0) / h x params.N = 5e+09 steps > limits.max_steps"),
            std::string::npos)
      << r.output;
}

TEST(Swarm, SummaryGivesCentroidFormationErrorAndTilt) {
  const Swarm s = MakeSwarm(4, 2);
  Eigen::VectorXd y = Eigen::VectorXd::Zero(s.dim());
  for (int i = 0; i < 4; ++i) {
    const auto o = s.Offset(i);
    for (int a = 0; a < 3; ++a) y[12 * i + a] = o[a] + 1.0;  // on the formation at c = (1,1,1)
  }
  y[12 * 2 + kX] += 0.5;
  y[12 * 3 + kTheta] = -0.25;
  const SwarmSummary sum = s.Summarise(0.0, y);
  EXPECT_DOUBLE_EQ(sum.formation_error, 0.5);
  EXPECT_DOUBLE_EQ(sum.max_abs_theta, 0.25);
  EXPECT_DOUBLE_EQ(sum.cx, (0 + 2 + 0.5 + 2) / 4.0 + 1.0);
}

// The pieces the distributed swarm (SPEC 6.4) evaluates a rank's block with: a vehicle's
// RHS from VehicleReferenceWith (positions looked up elsewhere) + VehicleAt equals the
// swarm's Evaluate bit for bit, the own block is the sparse Jacobian's diagonal block,
// and the summary of two halves sums to the whole.
TEST(Swarm, PerVehiclePiecesOnAStateHeldElsewhereEqualTheSwarm) {
  const Swarm s = MakeSwarm(9, 4);
  const Eigen::VectorXd y = s.InitialState();
  const double t = 0.3;
  Eigen::VectorXd f = Eigen::VectorXd::Zero(s.dim());
  s.Evaluate(t, y, ComponentSet::All(s.dim()), f);
  const Eigen::MatrixXd J = [&] {
    Eigen::MatrixXd j;
    s.EvaluateJacobian(t, y, j);
    return j;
  }();
  const Eigen::VectorXd copy = y;  // another array: the lookup must not depend on y's address
  const Reference::Value c = s.reference().At(t);
  for (int i = 0; i < 9; ++i) {
    const auto position_of = [&copy](int j) { return copy.data() + 12 * j; };
    const ClosedLoopQuadrotor v = s.VehicleAt(s.VehicleReferenceWith(c, i, position_of));
    QuadState fi = QuadState::Zero();
    v.Evaluate(t, QuadState(copy.segment<12>(12 * i)), ComponentSet::All(12), fi);
    for (int k = 0; k < 12; ++k) EXPECT_EQ(fi[k], f[12 * i + k]) << "vehicle " << i;
    QuadJacobian Ji;
    v.EvaluateJacobian(t, QuadState(copy.segment<12>(12 * i)), Ji);
    Ji.leftCols<3>() *= s.OwnPositionScale(i);
    EXPECT_LT((Ji - J.block<12, 12>(12 * i, 12 * i)).cwiseAbs().maxCoeff(), 1e-15) << i;
  }
  EXPECT_DOUBLE_EQ(s.OwnPositionScale(0), 1.0 + 0.2 * 4);
  const SwarmSummary whole = s.Summarise(t, y);
  const SwarmSummary a = s.SummariseVehicles(c, y.data(), 0, 4);
  const SwarmSummary b = s.SummariseVehicles(c, y.data() + 12 * 4, 4, 9);
  EXPECT_NEAR((a.cx + b.cx) / 9, whole.cx, 1e-15);
  EXPECT_NEAR((a.cz + b.cz) / 9, whole.cz, 1e-15);
  EXPECT_EQ(std::max(a.formation_error, b.formation_error), whole.formation_error);
  EXPECT_EQ(std::max(a.max_abs_phi, b.max_abs_phi), whole.max_abs_phi);
}

}  // namespace
}  // namespace quadmr
