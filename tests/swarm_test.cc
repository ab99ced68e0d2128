// The swarm of SPEC 1.7: its sparse analytic Jacobian against central finite
// differences at N = 5, the ring neighbours, formation and initial state, and the
// single-vehicle closed loop it is built from.

#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "core/errors.h"
#include "models/swarm.h"
#include "simulation/config.h"
#include "simulation/registry.h"
#include "step_reference.h"
#include "test_util.h"

namespace quadmr {
namespace {

using testing::CentralDifferences;

using testing::StepReference;

Swarm MakeSwarm(int n, int k) {
  return Swarm(Airframe{}, CascadeGains{}, StepReference(), SwarmParams{n, k, 0.2, 2.0});
}

// The swarm of SPEC 1.7 with the 16-state vehicles of SPEC 1.6.
Swarm MakeRotorSwarm(int n, int k) {
  return Swarm(Airframe{}, CascadeGains{}, StepReference(),
               SwarmParams{n, k, 0.2, 2.0, SwarmVehicle::kRotors, RotorParams{}});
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

// The sparse Jacobian of `s` against central differences at three perturbed states, and
// nothing outside its pattern.
void ExpectJacobianMatchesCentralDifferences(const Swarm& s, int k, std::mt19937_64& rng) {
  {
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

TEST(Swarm, SparseJacobianMatchesCentralDifferencesAtFiveVehicles) {
  std::mt19937_64 rng(5);
  for (int k : {2, 4}) ExpectJacobianMatchesCentralDifferences(MakeSwarm(5, k), k, rng);
}

TEST(RotorSwarm, SparseJacobianMatchesCentralDifferencesAtFiveVehicles) {
  std::mt19937_64 rng(7);
  for (int k : {2, 4}) ExpectJacobianMatchesCentralDifferences(MakeRotorSwarm(5, k), k, rng);
}

// 16 states per vehicle; the pattern is the single rotor vehicle's block and, for each
// neighbour, the rows its position columns reach (all of its block's x, y, z rows).
TEST(RotorSwarm, PatternHoldsSixteenStateBlocksAndNeighbourPositionColumns) {
  const Swarm one = MakeRotorSwarm(1, 2);
  const Swarm s = MakeRotorSwarm(7, 2);
  EXPECT_EQ(s.vehicle_dim(), 16);
  EXPECT_EQ(s.dim(), 7 * 16);
  EXPECT_EQ(s.jacobian_block_size(), 16);
  const ClosedLoopQuadrotorRotors single(Airframe{}, RotorParams{}, CascadeGains{}, StepReference());
  const auto own = single.JacobianPattern();
  int own_nnz = 0, position_nnz = 0;
  for (int r = 0; r < 16; ++r)
    for (int c = 0; c < 16; ++c) {
      own_nnz += own(r, c);
      if (c < 3) position_nnz += own(r, c);
    }
  EXPECT_EQ(one.JacobianSparsity().nnz(), own_nnz);
  EXPECT_EQ(s.JacobianSparsity().nnz(), 7 * (own_nnz + 2 * position_nnz));
}

TEST(RotorSwarm, StateNamesAndInitialStateHaveRotorsAtHover) {
  const auto names = SwarmStateNames(2, SwarmVehicle::kRotors);
  ASSERT_EQ(names.size(), 32u);
  EXPECT_EQ(names[12], "w1.0");
  EXPECT_EQ(names[15], "w4.0");
  EXPECT_EQ(names[16], "x.1");
  const Swarm s = MakeRotorSwarm(3, 2);
  const Swarm plain = MakeSwarm(3, 2);
  const Eigen::VectorXd y = s.InitialState(), y12 = plain.InitialState();
  const double hover = HoverRotorSpeed(Airframe{}, RotorParams{});
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(y.segment(16 * i, 12), y12.segment(12 * i, 12)) << "vehicle " << i;
    for (int w = 12; w < 16; ++w) EXPECT_EQ(y[16 * i + w], hover);
  }
}

// Without coupling, vehicle i is the single rotor closed loop with reference c + o_i.
TEST(RotorSwarm, UncoupledVehicleEqualsTheSingleRotorClosedLoop) {
  const Swarm s(Airframe{}, CascadeGains{}, StepReference(),
                SwarmParams{4, 2, 0.0, 2.0, SwarmVehicle::kRotors, RotorParams{}});
  std::mt19937_64 rng(3);
  const Eigen::VectorXd y = PerturbedState(s, rng);
  const Eigen::VectorXd f = Eval(s, 0.2, y);
  for (int i = 0; i < 4; ++i) {
    const auto o = s.Offset(i);
    const Reference ref{Reference::Kind::kConstant, 1.0 + o[0], 1.0 + o[1], 1.0 + o[2], 0.5};
    const ClosedLoopQuadrotorRotors single(Airframe{}, RotorParams{}, CascadeGains{}, ref);
    RotorsState fi = RotorsState::Zero();
    single.Evaluate(0.2, y.segment<16>(16 * i), ComponentSet::All(16), fi);
    EXPECT_EQ(f.segment<16>(16 * i), fi) << "vehicle " << i;
  }
}

// Through the registry: params.vehicle = rotors builds the 16-state swarm, its
// partitions (rotors, and the 12-state ones with the rotors slow) lifted to every
// vehicle; an unknown vehicle is one line listing the choices.
TEST(RotorSwarm, RegistryBuildsItAndLiftsTheVehiclePartitions) {
  const Registry registry = Registry::BuiltIn();
  const Config c = ParseConfig(registry, LoadConfigTable(std::nullopt,
      {"model=swarm", "params.N=3", "params.vehicle=rotors", "partition=rotors"}));
  const auto problem = BuildProblem(registry, c);
  EXPECT_EQ(problem->dim(), 48);
  EXPECT_EQ(problem->state_names()[31], "w4.1");
  const Partition p = ResolvePartition(registry, c);
  ASSERT_EQ(p.dim, 48);
  for (int i = 0; i < 48; ++i) EXPECT_EQ(p.is_fast(i), i % 16 >= 12) << i;
  const Partition paper = registry.partition("swarm", "paper", c.params, c.choices);
  EXPECT_TRUE(paper.is_fast(16 + kVx));
  EXPECT_FALSE(paper.is_fast(16 + 12));
  // The default partition of the rotor vehicle is `rotors`, as for quadrotor-rotors.
  EXPECT_EQ(ParseConfig(registry, LoadConfigTable(std::nullopt,
                {"model=swarm", "params.vehicle=rotors"})).partition_name, "rotors");
  // `rotors` is no partition of the 12-state vehicle.
  EXPECT_THROW(ParseConfig(registry, LoadConfigTable(std::nullopt,
                   {"model=swarm", "partition=rotors"})), InputError);
}

TEST(RotorSwarm, UnknownVehicleIsOneLineListingTheChoices) {
  const auto r = testing::RunCli("simulate --set model=swarm --set params.vehicle=hexa --out -");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("params.vehicle"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("quadrotor"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("rotors"), std::string::npos) << r.output;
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
// RHS from VehicleReferenceWith (positions looked up elsewhere) + EvaluateVehicleAt
// equals the swarm's Evaluate bit for bit, VehicleJacobianAt scaled by OwnPositionScale
// is the sparse Jacobian's diagonal block, CheckVehicle accepts the initial state, and
// the summary of two halves sums to the whole; for the 12- and the 16-state vehicle.
void ExpectPerVehiclePiecesEqualTheSwarm(const Swarm& s) {
  const int n = s.vehicle_dim(), N = s.vehicles();
  const Eigen::VectorXd y = s.InitialState();
  const double t = 0.3;
  Eigen::VectorXd f = Eigen::VectorXd::Zero(s.dim());
  s.Evaluate(t, y, ComponentSet::All(s.dim()), f);
  Eigen::MatrixXd J;
  s.EvaluateJacobian(t, y, J);
  const Eigen::Matrix<bool, kDynamic, kDynamic> pattern = s.JacobianPattern();
  const Eigen::VectorXd copy = y;  // another array: the lookup must not depend on y's address
  const Reference::Value c = s.reference().At(t);
  Eigen::VectorXd fi(n);
  Eigen::MatrixXd Ji(n, n);
  for (int i = 0; i < N; ++i) {
    const auto position_of = [&copy, n](int j) { return copy.data() + n * j; };
    const Reference::Value r = s.VehicleReferenceWith(c, i, position_of);
    s.EvaluateVehicleAt(r, copy.data() + n * i, fi.data());
    for (int k = 0; k < n; ++k) EXPECT_EQ(fi[k], f[n * i + k]) << "vehicle " << i;
    s.VehicleJacobianAt(r, copy.data() + n * i, Ji.data());
    Ji.leftCols<3>() *= s.OwnPositionScale(i);
    // Equal on the pattern; off it the sparse form drops round-off residues (2.8e-17 in
    // dz'/dtheta at this state) that J_i may hold.
    for (int r = 0; r < n; ++r)
      for (int k = 0; k < n; ++k) {
        if (pattern(n * i + r, n * i + k))
          EXPECT_EQ(Ji(r, k), J(n * i + r, n * i + k)) << i << ": " << r << ", " << k;
        else
          EXPECT_LT(std::abs(Ji(r, k)), 1e-15) << i << ": " << r << ", " << k;
      }
    EXPECT_EQ(s.CheckVehicle(t, copy.data() + n * i), "") << i;
  }
  EXPECT_DOUBLE_EQ(s.OwnPositionScale(0), 1.0 + 0.2 * 4);
  const SwarmSummary whole = s.Summarise(t, y);
  const SwarmSummary a = s.SummariseVehicles(t, c, y.data(), 0, 4);
  const SwarmSummary b = s.SummariseVehicles(t, c, y.data() + n * 4, 4, N);
  EXPECT_NEAR((a.cx + b.cx) / N, whole.cx, 1e-15);
  EXPECT_NEAR((a.cz + b.cz) / N, whole.cz, 1e-15);
  EXPECT_EQ(std::max(a.formation_error, b.formation_error), whole.formation_error);
  EXPECT_EQ(std::max(a.max_abs_phi, b.max_abs_phi), whole.max_abs_phi);
}

TEST(Swarm, PerVehiclePiecesOnAStateHeldElsewhereEqualTheSwarm) {
  ExpectPerVehiclePiecesEqualTheSwarm(MakeSwarm(9, 4));
}

TEST(RotorSwarm, PerVehiclePiecesOnAStateHeldElsewhereEqualTheSwarm) {
  ExpectPerVehiclePiecesEqualTheSwarm(MakeRotorSwarm(9, 4));
}

}  // namespace
}  // namespace quadmr
