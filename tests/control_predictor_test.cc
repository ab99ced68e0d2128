// The predictors of issue 13 beside the paper's: kinematic extrapolation, the same
// eq. (4) prediction with rk4 and euler in place of mr-euler-forward, the scatter draws,
// the zero-latency sensor, and the shadow that measures the integration error.
#include <gtest/gtest.h>

#include <cmath>

#include "simulation/registry.h"
#include "studies/control/experiment.h"
#include "studies/control/measured_state.h"
#include "studies/control/pose_sensor.h"

namespace quadmr::control {
namespace {

constexpr double kH = 0.001;  // vehicle step, the unit of stamps

// A measured state from two poses 50 steps (0.05 s) apart, moving at v (m/s) in x, y, z.
MeasuredState MovingAt(double vx, double vy, double vz) {
  MeasuredState ms(DerivativeOptions{}, kH);
  PoseMeasurement m;
  m.pose = {0.2, -0.1, 1.0, 0.0, 0.0, 0.3};
  ms.Add(m);
  m.stamp = 50;
  m.pose[0] += 0.05 * vx;
  m.pose[1] += 0.05 * vy;
  m.pose[2] += 0.05 * vz;
  ms.Add(m);
  return ms;
}

TEST(KinematicPredictor, IsExactOnConstantVelocity) {
  const MeasuredState ms = MovingAt(0.8, -0.4, 0.25);
  KinematicPredictor k(/*dt_m=*/0.15, /*dt_c=*/0.025);
  k.OnMeasurement(100, ms);
  // Position moved on by v dt_m, the rest as measured.
  EXPECT_NEAR(k.estimate()[kX], ms.state()[kX] + 0.8 * 0.15, 1e-12);
  EXPECT_NEAR(k.estimate()[kY], ms.state()[kY] - 0.4 * 0.15, 1e-12);
  EXPECT_NEAR(k.estimate()[kZ], ms.state()[kZ] + 0.25 * 0.15, 1e-12);
  EXPECT_EQ(k.estimate()[kVx], ms.state()[kVx]);
  EXPECT_EQ(k.estimate()[kPsi], ms.state()[kPsi]);
  // Two ticks without a measurement: another 2 dt_c at the same velocity.
  k.OnTick(125);
  k.OnTick(150);
  EXPECT_NEAR(k.estimate()[kX], ms.state()[kX] + 0.8 * 0.2, 1e-12);
  EXPECT_NEAR(k.estimate()[kZ], ms.state()[kZ] + 0.25 * 0.2, 1e-12);
  EXPECT_EQ(k.rhs_components(), 0);  // no model
}

// The position predicted over Delta t_m = 0.15 s from a moving, tilted state with an
// eq. (4) input, by the given integrator at step H.
Eigen::Vector3d Predicted(PredictorIntegrator integrator, double H) {
  PaperPredictorOptions o;
  o.dt_m = 0.15;
  o.H = H;
  o.integrator = integrator;
  PaperPredictor p(Airframe{}, OnboardGains{}, Registry::BuiltIn().partition("quadrotor", "paper"),
                   o);
  p.OnCommand(0, Command{});
  p.OnCommand(25, Command{0.6, -0.3, 0.2, 0.1});
  MeasuredState ms = MovingAt(0.8, -0.4, 0.1);
  PoseMeasurement m;
  m.stamp = 100;
  m.pose = {0.24, -0.12, 1.005, 0.05, -0.04, 0.3};  // tilt changes: nonzero rates
  ms.Add(m);
  p.OnMeasurement(125, ms);
  EXPECT_EQ(p.failures(), 0);
  return p.estimate().segment<3>(kX);
}

// Against rk4 at a tiny step (the model's exact solution to ~1e-12), mr-euler-forward
// and euler converge at first order and rk4 at fourth: the error ratio as H halves is
// 2 and 16.  So the three predictors solve the same problem, and differ by their
// integration error only.
TEST(PaperPredictor, RkFourAndEulerSolveTheSameProblemAtTheirOrder) {
  const Eigen::Vector3d exact = Predicted(PredictorIntegrator::kRk4, 0.000625);
  auto error = [&](PredictorIntegrator i, double H) { return (Predicted(i, H) - exact).norm(); };
  for (auto i : {PredictorIntegrator::kMrEulerForward, PredictorIntegrator::kEuler}) {
    const double e1 = error(i, 0.005), e2 = error(i, 0.0025), e3 = error(i, 0.00125);
    EXPECT_GT(e1, 1e-6);  // a real difference, not a coincidence of the formulas
    EXPECT_NEAR(e1 / e2, 2.0, 0.25) << ChoiceName(kPredictorIntegrators, i);
    EXPECT_NEAR(e2 / e3, 2.0, 0.15) << ChoiceName(kPredictorIntegrators, i);
  }
  const double r1 = error(PredictorIntegrator::kRk4, 0.025),
               r2 = error(PredictorIntegrator::kRk4, 0.0125);
  EXPECT_NEAR(r1 / r2, 16.0, 4.0);
  // mr-euler and rk4 at the paper's H = 0.005 agree to mr-euler's first-order error.
  EXPECT_LT((Predicted(PredictorIntegrator::kMrEulerForward, 0.005) -
             Predicted(PredictorIntegrator::kRk4, 0.005))
                .norm(),
            2.0 * error(PredictorIntegrator::kMrEulerForward, 0.005));
}

// With latency 0 each sample is delivered at the first tick at or after it: after the
// tick's deliveries nothing is in flight, and no measurement is older than one control
// period.  With 0.1 s the queue holds samples at every tick.
TEST(PoseSensor, ZeroLatencyLeavesTheQueueEmptyAtEveryTick) {
  for (double latency : {0.0, 0.1}) {
    PoseSensorOptions o;
    o.latency = latency;
    PoseSensor sensor(o, kH, 0.025, 3);
    const QuadState y = QuadState::Zero();
    PoseMeasurement m;
    size_t max_in_flight = 0;
    std::int64_t max_age = 0;
    for (std::int64_t n = 0; n <= 20000; ++n) {
      if (n == sensor.next_sample_step()) sensor.Sample(n, y);
      if (n % 25 != 0) continue;
      while (sensor.Deliver(n, m)) max_age = std::max(max_age, n - m.stamp);
      max_in_flight = std::max(max_in_flight, sensor.in_flight());
    }
    if (latency == 0.0) {
      EXPECT_EQ(max_in_flight, 0u);
      EXPECT_LE(max_age, 25);
    } else {
      EXPECT_GE(max_in_flight, 1u);
      EXPECT_GE(max_age, 100);
    }
  }
}

TEST(ScatteredOptions, DrawsTheStartAndTheStepFromTheSeedWithinTheRanges) {
  ExperimentOptions o;
  EXPECT_EQ(ScatteredOptions(o, 5).mission.x0, o.mission.x0);  // disabled: unchanged
  o.scatter.enabled = true;
  const ExperimentOptions a = ScatteredOptions(o, 5), b = ScatteredOptions(o, 5),
                          c = ScatteredOptions(o, 6);
  EXPECT_EQ(a.mission.x0, b.mission.x0);
  EXPECT_EQ(a.start_velocity, b.start_velocity);
  EXPECT_NE(a.mission.x0, c.mission.x0);
  int negative = 0;
  for (std::uint64_t seed = 0; seed < 200; ++seed) {
    const ExperimentOptions s = ScatteredOptions(o, seed);
    EXPECT_LE(std::abs(s.mission.x0), o.scatter.position);
    EXPECT_LE(std::abs(s.mission.z0 - o.mission.z0), o.scatter.height);
    EXPECT_GE(std::abs(s.mission.step_x), o.scatter.step_min);
    EXPECT_LE(std::abs(s.mission.step_x), o.scatter.step_max);
    for (double d : s.start_offset) EXPECT_LE(std::abs(d), o.scatter.offset);
    negative += s.mission.step_x < 0;
  }
  EXPECT_GT(negative, 60);  // both signs, about half each
  EXPECT_LT(negative, 140);
}

// The shadow (rk4 at reference_H) measures the integrator's own error: about zero for
// the rk4 predictor at H = 0.005, clearly more for mr-euler-forward (first order), and
// both far below the prediction error against the true state, which the model's
// mismatch with the vehicle and the sensor's noise dominate.
TEST(ControlExperiment, IntegrationErrorSeparatesTheIntegratorFromTheModel) {
  ExperimentOptions o;
  o.partition = Registry::BuiltIn().partition("quadrotor", "paper");
  o.t_final = 4.0;
  o.predictor = PredictorKind::kPaper;
  o.reference_H = 0.0005;
  o.paper.integrator = PredictorIntegrator::kRk4;
  const ExperimentResult rk4 = RunExperiment(o, 2);
  o.paper.integrator = PredictorIntegrator::kMrEulerForward;
  const ExperimentResult mr = RunExperiment(o, 2);
  ASSERT_EQ(rk4.status, "ok");
  ASSERT_EQ(mr.status, "ok");
  EXPECT_LT(rk4.integration_error, 1e-7);
  EXPECT_GT(mr.integration_error, 100 * rk4.integration_error);
  EXPECT_LT(mr.integration_error, 0.1 * mr.prediction_error);
  EXPECT_GT(mr.predicted_ticks, 100);
  EXPECT_GT(mr.tick_us_median, 0.0);
  // Per tick rk4 evaluates 4 full RHS per step, mr-euler 1 slow + m = 2 fast groups.
  EXPECT_GT(rk4.rhs_per_tick, mr.rhs_per_tick);
  o.reference_H = 0.0;
  EXPECT_TRUE(std::isnan(RunExperiment(o, 2).integration_error));
}

}  // namespace
}  // namespace quadmr::control
