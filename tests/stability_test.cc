// The stability study (SPEC 4.6): the amplification matrix of the multirate explicit
// Euler built by the scheme equals its closed form, hmax agrees with what is known in
// closed form, and the spectral radius predicts what simulation shows just below and
// just above hmax, on linear2 and on the quadrotor's linearisation.

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include "methods/multirate_euler.h"
#include "core/errors.h"
#include "analysis/amplification.h"
#include "analysis/linearisation.h"
#include "analysis/stability_function.h"
#include "methods/heun.h"
#include "methods/rk4.h"
#include "studies/studies.h"
#include "studies/study.h"
#include "onewaycouple.h"
#include "study_run.h"

namespace quadmr {
namespace {

using quadmr::testing::ReadCsv;
using quadmr::testing::StudyRun;

// `quadmr study stability --quick`, once per test binary.
const StudyRun& Quick() {
  static const StudyRun run("stability");
  return run;
}

// The row of hmax.csv for (strategy, partition, m).
double Hmax(const StudyRun& run, const std::string& strategy, const std::string& partition, int m) {
  for (const auto& r : ReadCsv(run.file("hmax.csv")).rows)
    if (r[0] == strategy && r[1] == partition && std::stoi(r[2]) == m) return std::stod(r[3]);
  throw std::logic_error("no hmax row");
}

std::vector<LinearisationPoint> QuadrotorPoints(const std::vector<double>& times) {
  Registry registry = Registry::BuiltIn();
  const auto problem = BuildProblem(registry, ParseConfig(registry, toml::table{}));
  return LineariseAlongReference(*problem, times, "times");
}

Eigen::MatrixXd Linear2(double a, double b, double c, double d) {
  Eigen::MatrixXd J(2, 2);
  J << a, b, c, d;
  return J;
}
const Partition kLinear2Split{"split", 2, Bit(0)};

TEST(Amplification, SchemeAppliedToUnitVectorsEqualsTheClosedForm) {
  Registry registry = Registry::BuiltIn();
  std::vector<std::pair<Eigen::MatrixXd, Partition>> cases;
  for (const auto& point : QuadrotorPoints({0.0, 2.5}))
    for (const auto& name : registry.partition_names("quadrotor"))
      cases.emplace_back(point.J, registry.partition("quadrotor", name));
  cases.emplace_back(Linear2(-20, 1, 1, -1), kLinear2Split);
  cases.emplace_back(Linear2(-3, 7, -2, 0.5), kLinear2Split);
  for (const auto& [J, p] : cases)
    for (const auto& s : MultirateStrategies())
      for (int m : {1, 2, 3, 4, 8})
        for (double H : {1e-3, 0.05, 0.3, 1.7}) {
          const Eigen::MatrixXd by_scheme = AmplificationByScheme(J, p, s.coupling, H, m);
          const Eigen::MatrixXd closed = AmplificationClosedForm(J, p, s.coupling, H, m);
          EXPECT_LT((by_scheme - closed).norm(), 1e-13 * closed.norm())
              << s.name << " " << p.name << " m=" << m << " H=" << H;
        }
}

TEST(Amplification, LimitsAreExplicitEulerAtTheSlowOrTheFastStep) {
  const Eigen::MatrixXd J = QuadrotorPoints({1.0}).front().J;
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(12, 12);
  const Partition none{"none", 12, 0}, all{"all", 12, AllComponents(12)};
  const double H = 0.04;
  for (const auto& s : MultirateStrategies()) {
    EXPECT_LT((AmplificationByScheme(J, none, s.coupling, H, 4) - (I + H * J)).norm(), 1e-14);
    const Eigen::MatrixXd step = I + (H / 4) * J;
    EXPECT_LT((AmplificationByScheme(J, all, s.coupling, H, 4) - step * step * step * step).norm(),
              1e-13);
  }
  // m = 1 backward is explicit Euler whatever the partition (SPEC 2).
  EXPECT_LT((AmplificationByScheme(J, Partition{"paper", 12, Bit(3) | Bit(4) | Bit(10) | Bit(11)},
                                   SlowCoupling::kBackward, H, 1) -
             (I + H * J))
                .norm(),
            1e-14);
}

TEST(Amplification, HugeStepsStillGiveTheExactMatrix) {
  // A stiff fast state at H = 2, m = 8: (1 - 0.25 * 1000)^8 ~ 1.5e19 exceeds the
  // integrators' blow-up bound; the scaled unit vectors must still give the closed form.
  const Eigen::MatrixXd J = Linear2(-1000, 1, 1, -1);
  const Eigen::MatrixXd closed =
      AmplificationClosedForm(J, kLinear2Split, SlowCoupling::kInterp, 2.0, 8);
  ASSERT_GT(closed.cwiseAbs().maxCoeff(), 1e18);
  EXPECT_LT(
      (AmplificationByScheme(J, kLinear2Split, SlowCoupling::kInterp, 2.0, 8) - closed).norm(),
      1e-13 * closed.norm());
}

double HmaxOf(const Eigen::MatrixXd& J, const Partition& p, SlowCoupling c, int m) {
  return FindHmax([&](double H) { return SpectralRadius(AmplificationByScheme(J, p, c, H, m)); },
                  StabilityScan{})
      .hmax;
}

TEST(FindHmax, SingleRateIsTwoOverTheLargestRealEigenvalue) {
  // linear2 defaults: eigenvalues (-21 +- sqrt(365)) / 2, both real.
  const double lambda = (21.0 + std::sqrt(365.0)) / 2.0;
  const Partition none{"none", 2, 0};
  EXPECT_NEAR(HmaxOf(Linear2(-20, 1, 1, -1), none, SlowCoupling::kForward, 4), 2.0 / lambda,
              1e-8 * 2.0 / lambda);
}

TEST(FindHmax, WithoutFeedbackFromTheFastStateEachStepHasItsOwnEulerLimit) {
  // c = 0: the slow z ignores the fast x, M is block triangular with eigenvalues
  // 1 + H d and (1 + H a / m)^m, so hmax = min(2 / |d|, 2 m / |a|) for every strategy.
  const Eigen::MatrixXd J = Linear2(-20, 5, 0, -1.5);
  for (const auto& s : MultirateStrategies())
    for (int m : {1, 2, 4, 8}) {
      const double expected = std::min(2.0 / 1.5, 2.0 * m / 20.0);
      EXPECT_NEAR(HmaxOf(J, kLinear2Split, s.coupling, m), expected, 1e-8 * expected)
          << s.name << " m=" << m;
    }
}

TEST(FindHmax, UnstableLinearisationHasNoStableStep) {
  const Eigen::MatrixXd J = Linear2(0, 1, 1, -1);  // eigenvalue (sqrt 5 - 1) / 2 > 0
  EXPECT_EQ(HmaxOf(J, kLinear2Split, SlowCoupling::kForward, 2), 0.0);
  const Eigen::MatrixXd stable = Linear2(-1, 0, 0, -1);  // Euler stable up to H = 2
  EXPECT_EQ(HmaxOf(stable, kLinear2Split, SlowCoupling::kForward, 2), 2.0);
}

const SingleRateMethod& Method(const std::string& label) {
  for (const auto& m : SingleRateMethods())
    if (m.label == label) return m;
  throw std::logic_error("no method " + label);
}

// Issue 36: the single-rate methods' stability functions from their tableaus.  Each
// agrees with exp(z) to its order (|R(z) - e^z| = O(|z|^(p+1)) at z = 0.01 (1 + i)),
// which checks that the tables are read as the integrators use them, and euler, heun
// and rk4 are their closed-form polynomials.
TEST(SingleRateStability, StabilityFunctionsHaveTheirMethodsOrder) {
  const std::map<std::string, int> order = {{"euler", 1},           {"heun", 2},
                                            {"rk4", 4},             {"erk-adaptive:bs32", 3},
                                            {"erk-adaptive:dp54", 5}, {"esdirk:esdirk32", 3},
                                            {"esdirk:esdirk43", 4}};
  ASSERT_EQ(SingleRateMethods().size(), order.size());
  // The error constant: err(z) / err(z / 2) = 2^(p+1) to leading order.
  const std::complex<double> z(0.1, 0.1);
  for (const auto& m : SingleRateMethods()) {
    const int p = order.at(m.label);
    const double err = std::abs(StabilityFunction(m, z) - std::exp(z));
    const double half = std::abs(StabilityFunction(m, z / 2.0) - std::exp(z / 2.0));
    EXPECT_LT(err, std::pow(std::abs(z), p + 1)) << m.label;
    EXPECT_NEAR(std::log2(err / half), p + 1, 0.3) << m.label;
  }
  const std::complex<double> w(-1.3, 0.7);
  EXPECT_LT(std::abs(StabilityFunction(Method("euler"), w) - (1.0 + w)), 1e-15);
  EXPECT_LT(std::abs(StabilityFunction(Method("heun"), w) - (1.0 + w + w * w / 2.0)), 1e-15);
  EXPECT_LT(std::abs(StabilityFunction(Method("rk4"), w) -
                     (1.0 + w + w * w / 2.0 + w * w * w / 6.0 + w * w * w * w / 24.0)),
            1e-15);
  // L-stable ESDIRKs: R(-inf) = 0.
  EXPECT_LT(std::abs(StabilityFunction(Method("esdirk:esdirk32"), -1e8)), 1e-6);
  EXPECT_LT(std::abs(StabilityFunction(Method("esdirk:esdirk43"), -1e8)), 1e-6);
}

// rho(h) from the eigenvalues equals the spectral radius of the integrators' own one-step
// matrix (Heun and RK4 run on y' = J y from each unit vector), on a J with a complex pair.
TEST(SingleRateStability, SpectralRadiusFromEigenvaluesEqualsTheIntegratorsOneStepMatrix) {
  Eigen::MatrixXd J(3, 3);
  J << -2.0, 8.0, 0.1, -8.0, -2.0, 0.0, 0.3, 0.2, -30.0;
  const FrozenLinearSystem<kDynamic> system(J);
  const Partition none{"none", 3, 0};
  const Eigen::VectorXcd values = JacobianEigenvalues(J);
  for (double h : {0.01, 0.05, 0.09, 0.2}) {
    Eigen::MatrixXd heun(3, 3), rk4(3, 3);
    for (int j = 0; j < 3; ++j) {
      Heun<kDynamic> a(system, none, h);
      a.Reset(0.0, Eigen::VectorXd::Unit(3, j));
      ASSERT_TRUE(a.AdvanceTo(h));
      heun.col(j) = a.y();
      Rk4<kDynamic> b(system, none, h);
      b.Reset(0.0, Eigen::VectorXd::Unit(3, j));
      ASSERT_TRUE(b.AdvanceTo(h));
      rk4.col(j) = b.y();
    }
    EXPECT_NEAR(SingleRateSpectralRadius(Method("heun"), values, h), SpectralRadius(heun), 1e-12) << h;
    EXPECT_NEAR(SingleRateSpectralRadius(Method("rk4"), values, h), SpectralRadius(rk4), 1e-12) << h;
  }
}

// hmax on lambda = -10: euler and heun 2/10, rk4 its real boundary 2.785293563405282/10;
// the L-stable ESDIRKs are stable throughout (2, the end of the search).
TEST(SingleRateStability, HmaxIsTheRealStabilityBoundary) {
  const Eigen::VectorXcd values = Eigen::VectorXcd::Constant(1, -10.0);
  auto hmax = [&](const std::string& label) {
    return FindHmax([&](double h) { return SingleRateSpectralRadius(Method(label), values, h); },
                    StabilityScan{})
        .hmax;
  };
  EXPECT_NEAR(hmax("euler"), 0.2, 1e-9);
  EXPECT_NEAR(hmax("heun"), 0.2, 1e-9);
  EXPECT_NEAR(hmax("rk4"), 0.2785293563405282, 1e-9);
  EXPECT_EQ(hmax("esdirk:esdirk32"), 2.0);
  EXPECT_EQ(hmax("esdirk:esdirk43"), 2.0);
  EXPECT_FALSE(GrowthOf(values).unstable);
  EXPECT_TRUE(GrowthOf(Eigen::VectorXcd::Constant(1, std::complex<double>(1e-3, 5.0))).unstable);
  // An undamped rotation's real part at round-off is not growth.
  EXPECT_FALSE(GrowthOf(Eigen::VectorXcd::Constant(1, std::complex<double>(1e-15, 50.0))).unstable);
}

// Issue 36: on the brusselator (its linearisation at t = 0 has Re lambda > 0) hmax = 0
// came without a word; now linearisation.csv and meta "notes" say the linearisation is
// unstable and hmax is not defined there, single_rate.csv has every single-rate method
// and meta "covered" lists what is analysed.
TEST(StabilityStudy, NotesAnUnstableLinearisationAndCoversTheSingleRateMethods) {
  const StudyRun run("stability", {"model=brusselator", "stability.times=[0]", "stability.m=[2]",
                                   "stability.rho_points=4"});
  ASSERT_TRUE(run.ok);
  const Registry& registry = run.registry;
  const auto problem = BuildProblem(registry, run.config);
  const Eigen::VectorXcd values = JacobianEigenvalues(problem->Jacobian(0.0, problem->initial_state()));
  ASSERT_GT(values.real().maxCoeff(), 0.0);  // the premise
  nlohmann::json file;
  std::ifstream(run.file("meta.json")) >> file;
  const nlohmann::json& meta = file["settings"];  // the study's own keys
  ASSERT_TRUE(meta.contains("notes")) << meta.dump();
  EXPECT_NE(meta["notes"][0].get<std::string>().find("linearisation unstable at t = 0"), std::string::npos)
      << meta["notes"];
  EXPECT_NE(meta["notes"][0].get<std::string>().find("hmax not defined"), std::string::npos);
  const auto lin = ReadCsv(run.file("linearisation.csv"));
  ASSERT_EQ(lin.rows.size(), 1u);
  EXPECT_EQ(lin.rows[0][static_cast<size_t>(lin.column("stable"))], "no");
  EXPECT_NEAR(std::stod(lin.rows[0][static_cast<size_t>(lin.column("max_re_lambda"))]),
              values.real().maxCoeff(), 1e-9 * std::abs(values.real().maxCoeff()));
  std::set<std::string> methods;
  for (const auto& r : ReadCsv(run.file("single_rate.csv")).rows) {
    methods.insert(r[0]);
    EXPECT_EQ(r[5], "unstable");
  }
  EXPECT_EQ(methods.size(), SingleRateMethods().size());
  EXPECT_EQ(meta["covered"]["single_rate"].size(), SingleRateMethods().size());
  EXPECT_EQ(meta["covered"]["multirate"].size(), MultirateStrategies().size());
  // The stable quadrotor says nothing of the kind.
  nlohmann::json quad;
  std::ifstream(Quick().file("meta.json")) >> quad;
  EXPECT_FALSE(quad["settings"].contains("notes"));
  EXPECT_FALSE(quad["settings"].contains("multirate_skipped"));
}

TEST(StabilityStudy, QuickRunWritesTheFilesOfSpec63) {
  const auto& run = Quick();
  ASSERT_TRUE(run.ok);
  const auto rho = ReadCsv(run.file("rho.csv"));
  EXPECT_EQ(rho.header, (std::vector<std::string>{"strategy", "partition", "m", "H", "t", "rho"}));
  std::set<double> times;
  for (const auto& r : rho.rows)
    if (r[1] == "paper") times.insert(std::stod(r[4]));
  EXPECT_EQ(times, (std::set<double>{0, 1, 2, 3, 4, 5}));

  const auto hmax = ReadCsv(run.file("hmax.csv"));
  EXPECT_EQ(hmax.header, (std::vector<std::string>{"strategy", "partition", "m", "hmax"}));
  std::set<std::string> partitions, strategies;
  std::set<int> ms;
  for (const auto& r : hmax.rows) {
    strategies.insert(r[0]);
    partitions.insert(r[1]);
    ms.insert(std::stoi(r[2]));
    const double h = std::stod(r[3]);
    EXPECT_GT(h, 0.0);
    EXPECT_LE(h, 2.0);
  }
  EXPECT_EQ(strategies,
            (std::set<std::string>{"mr-euler-backward", "mr-euler-forward", "mr-euler-interp"}));
  // The registry's partitions of the quadrotor and of linear2, and the suggestion.
  std::set<std::string> expected{"suggested"};
  for (const auto& name : run.registry.partition_names("quadrotor")) expected.insert(name);
  for (const auto& name : run.registry.partition_names("linear2")) expected.insert("linear2:" + name);
  EXPECT_EQ(partitions, expected);
  EXPECT_EQ(ms, (std::set<int>{1, 2, 4, 8}));
  EXPECT_EQ(hmax.rows.size(), MultirateStrategies().size() * expected.size() * 4u);

  const auto region = ReadCsv(run.file("region.csv"));
  EXPECT_EQ(region.header,
            (std::vector<std::string>{"strategy", "m", "H", "a", "b", "c", "d", "rho"}));
  EXPECT_FALSE(region.rows.empty());
}

TEST(StabilityStudy, HmaxIsTheMinimumOverTheLinearisationTimes) {
  const auto& run = Quick();
  std::map<std::string, double> minimum;
  for (const auto& r : ReadCsv(run.file("hmax_by_time.csv")).rows) {
    const std::string key = r[0] + "|" + r[1] + "|" + r[2];
    const double h = std::stod(r[4]);
    minimum[key] = minimum.count(key) ? std::min(minimum[key], h) : h;
  }
  for (const auto& r : ReadCsv(run.file("hmax.csv")).rows)
    EXPECT_EQ(std::stod(r[3]), minimum.at(r[0] + "|" + r[1] + "|" + r[2])) << r[0] << " " << r[1];
}

// Norm of the state after `steps` and after 2 `steps` macro steps of the scheme.
struct Growth {
  double mid, end;
};

// Steps for rho^steps to move the norm by e^4 (at least 5, at most 200000), so that
// 2 such spans stay far from the integrators' blow-up bound.
int StepsToSee(double rho) {
  return static_cast<int>(std::clamp(std::ceil(4.0 / std::abs(std::log(rho))), 5.0, 200000.0));
}

// The spectral radius at H and what simulation shows there should agree: decay
// (mid -> end at least e^-2) below 1, growth (at least e^2) above.
void ExpectSimulationFollowsRho(double rho, const Growth& g, const std::string& what) {
  if (rho < 1.0) {
    EXPECT_LT(g.end / g.mid, std::exp(-2.0)) << what << " rho = " << rho;
  } else {
    EXPECT_GT(g.end / g.mid, std::exp(2.0)) << what << " rho = " << rho;
  }
}

TEST(StabilityStudy, SpectralRadiusPredictsLinear2SimulationJustBelowAndAboveHmax) {
  const auto& run = Quick();
  Registry registry = Registry::BuiltIn();
  for (const auto& s : MultirateStrategies())
    for (int m : {1, 2, 8}) {
      const double hmax = Hmax(run, s.name, "linear2:split", m);
      ASSERT_LT(hmax, 2.0);
      for (double factor : {0.97, 1.03}) {
        const double H = factor * hmax;
        const double rho = SpectralRadius(
            AmplificationClosedForm(Linear2(-20, 1, 1, -1), kLinear2Split, s.coupling, H, m));
        EXPECT_EQ(rho < 1.0, factor < 1.0) << s.name << " m=" << m << " rho=" << rho;
        // The real simulation path: the registry's linear2 run by name through
        // Problem::Simulate, 2 n macro steps, output after n and 2 n.
        const int n = StepsToSee(rho);
        const Config config = ParseConfig(
            registry, LoadConfigTable(std::nullopt,
                                      {"model=linear2", fmt::format("t_final={:.17g}", 2 * n * H),
                                       fmt::format("output_dt={:.17g}", n * H)}));
        IntegratorOptions options;
        options.name = s.name;
        options.H = H;
        options.m = m;
        const auto problem = BuildProblem(registry, config);
        const RunResult r =
            problem->Simulate(options, ResolvePartition(registry, config), problem->t_final() / 2);
        ASSERT_TRUE(r.status.ok) << r.status.reason;
        ASSERT_EQ(r.y.rows(), 3);
        ExpectSimulationFollowsRho(rho, {r.y.row(1).norm(), r.y.row(2).norm()},
                                   s.name + " m=" + std::to_string(m));
      }
    }
}

TEST(StabilityStudy, SpectralRadiusPredictsSimulationOfTheQuadrotorLinearisation) {
  const auto& run = Quick();
  // The time at which each (strategy, partition, m) is most restrictive.
  std::map<std::string, std::pair<double, double>> binding;  // key -> (hmax, t)
  for (const auto& r : ReadCsv(run.file("hmax_by_time.csv")).rows) {
    const std::string key = r[0] + "|" + r[1] + "|" + r[2];
    const double h = std::stod(r[4]);
    if (!binding.count(key) || h < binding[key].first) binding[key] = {h, std::stod(r[3])};
  }
  Registry registry = Registry::BuiltIn();
  for (const auto& s : MultirateStrategies())
    for (const std::string& partition : std::vector<std::string>{"paper", "attitude"})
      for (int m : {2, 4}) {
        const auto [hmax, t] = binding.at(s.name + "|" + partition + "|" + std::to_string(m));
        ASSERT_LT(hmax, 2.0);
        const Matrix<12> J = QuadrotorPoints({t}).front().J;
        const FrozenLinearSystem<12> linear(J);
        const Partition p = registry.partition("quadrotor", partition);
        for (double factor : {0.97, 1.03}) {
          const double H = factor * hmax;
          const double rho = SpectralRadius(AmplificationClosedForm(J, p, s.coupling, H, m));
          EXPECT_EQ(rho < 1.0, factor < 1.0) << s.name << " " << partition << " m=" << m;
          MultirateEuler<12> scheme(linear, p, s.coupling, H, m);
          const int n = StepsToSee(rho);
          scheme.Reset(0.0, Vector<12>::Constant(1.0 / std::sqrt(12.0)));
          ASSERT_TRUE(scheme.AdvanceTo(n * H)) << scheme.status().reason;
          const double mid = scheme.y().norm();
          ASSERT_TRUE(scheme.AdvanceTo(2 * n * H)) << scheme.status().reason;
          ExpectSimulationFollowsRho(rho, {mid, scheme.y().norm()},
                                     s.name + " " + partition + " m=" + std::to_string(m));
        }
      }
}

TEST(StabilityStudy, Linear2ParametersComeFromTheStabilityTable) {
  const StudyRun run("stability", {"stability.a=-40", "stability.times=[0, 5]", "stability.m=[1]"});
  ASSERT_TRUE(run.ok);
  // none: explicit Euler on [[-40, 1], [1, -1]], eigenvalue (-41 - sqrt(39^2 + 4)) / 2.
  const double expected = 2.0 / ((41.0 + std::sqrt(39.0 * 39.0 + 4.0)) / 2.0);
  bool found = false;
  for (const auto& r : ReadCsv(run.file("hmax.csv")).rows)
    if (r[1] == "linear2:none") {
      EXPECT_NEAR(std::stod(r[3]), expected, 1e-8 * expected) << r[0];
      found = true;
    }
  EXPECT_TRUE(found);
}

TEST(StabilityStudy, UnknownSettingIsAnInputErrorListingTheValidKeys) {
  const std::string what =
      quadmr::testing::StudyInputError(RunStabilityStudy, {"stability.mm=[2]"});
  ASSERT_FALSE(what.empty());
  EXPECT_NE(what.find("'mm'"), std::string::npos) << what;
  EXPECT_NE(what.find("region_a"), std::string::npos) << what;
}

// Any dimension runs the same scheme (issue 23): the quadrotor's Jacobian with a 13th,
// decoupled slow state goes through the run-time-size path, and its 12 x 12 block is
// the fixed-size path's matrix; a 3-state one equals the closed form.
TEST(Amplification, AnyDimensionIsTheSameSchemeAsTheFixedSizes) {
  Registry registry = Registry::BuiltIn();
  const Eigen::MatrixXd J12 = QuadrotorPoints({1.0}).front().J;
  Eigen::MatrixXd J13 = Eigen::MatrixXd::Zero(13, 13);
  J13.topLeftCorner(12, 12) = J12;
  J13(12, 12) = -3.0;
  const Partition paper = registry.partition("quadrotor", "paper");
  const Partition paper13{"paper", 13, paper.fast};
  Eigen::MatrixXd J3(3, 3);
  J3 << -0.5, -50, 0, 50, -0.5, 0, 1, 1, -1;  // a damped onewaycouple
  const Partition rotation{"rotation", 3, Bit(0) | Bit(1)};
  for (const auto& s : MultirateStrategies())
    for (int m : {1, 4})
      for (double H : {1e-3, 0.05}) {
        const Eigen::MatrixXd fixed = AmplificationByScheme(J12, paper, s.coupling, H, m);
        const Eigen::MatrixXd dynamic = AmplificationByScheme(J13, paper13, s.coupling, H, m);
        EXPECT_LT((dynamic.topLeftCorner(12, 12) - fixed).norm(), 1e-14 * fixed.norm())
            << s.name << " m=" << m << " H=" << H;
        EXPECT_NEAR(dynamic(12, 12), 1.0 - 3.0 * H, 1e-15);
        const Eigen::MatrixXd closed = AmplificationClosedForm(J3, rotation, s.coupling, H, m);
        EXPECT_LT((AmplificationByScheme(J3, rotation, s.coupling, H, m) - closed).norm(),
                  1e-13 * closed.norm());
      }
}

// A user's 3-state model (tests/onewaycouple.h) through the study: its rows are there,
// and each hmax is tiny as it must be: explicit Euler on the rotation's +/-50i has
// |1 + 50 i h| = 1 + 1250 h^2 + ... > 1 for every step, whichever states are fast, so
// hmax is only where that excess sinks below the scan's slack 1e-12 (h ~ 3e-8).  The
// suggestion is the rotation (modes ranked by |lambda|).
TEST(StabilityStudy, RunsOnAUsersThreeStateModel) {
  Registry registry = Registry::BuiltIn();
  registry.AddModel(quadmr::testing::OneWayCoupleModel());
  const Config config = ParseConfig(registry, toml::table{{"model", "onewaycouple"}});
  quadmr::testing::TempDir dir;
  Progress quiet(/*quiet=*/true);
  ASSERT_TRUE(RunStudy(StudyRun::Find("stability"), registry, config, dir.path(), true, quiet));
  std::set<std::string> partitions;
  for (const auto& r : ReadCsv((dir.path() / "stability" / "hmax.csv").string()).rows) {
    if (r[1].starts_with("linear2:")) continue;
    partitions.insert(r[1]);
    EXPECT_LT(std::stod(r[3]), 1e-6) << r[0] << " " << r[1] << " m=" << r[2];
  }
  EXPECT_EQ(partitions, (std::set<std::string>{"none", "rotation", "suggested"}));
  nlohmann::json meta;
  std::ifstream(dir.path() / "stability" / "meta.json") >> meta;
  EXPECT_EQ(meta["settings"]["partitions"]["suggested"], (std::vector<std::string>{"u", "v"}));
}

// A model of blocks is bad input up front (issue 26: N = 2 ended in std::bad_alloc).
TEST(StabilityStudy, TheSwarmIsRefusedUpFrontNamingWhatTheStudyNeeds) {
  for (const char* n : {"params.N=2", "params.N=16"}) {
    const std::string what =
        quadmr::testing::StudyInputError(RunStabilityStudy, {"model=swarm", n});
    EXPECT_NE(what.find("stability: needs a model with one block of states (valid: "),
              std::string::npos) << what;
    EXPECT_NE(what.find("model 'swarm' is made of identical blocks"), std::string::npos) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
  }
}

}  // namespace
}  // namespace quadmr
