// The predictors of issue 13 beside the paper's: kinematic extrapolation, the same
// eq. (4) prediction with rk4 and euler in place of mr-euler-forward, the scatter draws,
// the zero-latency sensor, the shadow that measures the integration error, and why the
// replay predictor's error under the sensor's noise exceeds the raw measurement's.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "simulation/registry.h"
#include "control/experiment.h"
#include "control/measured_state.h"
#include "control/pose_sensor.h"
#include "control/replay_predictor.h"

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

// Issue 22: under the default noise the replay predictor's prediction error (0.06 m at
// 0.1 s latency) is worse than the raw measurement's (0.045 m).  Is the replay wrong?
// With the noise off and the model exact (the vehicle flies the nominal airframe) it
// must put the estimate far closer to the true state than the delayed measurement:
// only the divided-difference lag of the velocity and the integrator's error remain.
// At 0.3 s the commands it replays matter too (without them, 0.027 m instead of
// 0.0075 m).  Angle noise alone (positions exact) must leave that nearly intact, and
// position noise must be what breaks it (the next test says by how much).
TEST(ReplayPredictor, WithoutPositionNoiseItIsFarCloserToTheTruthThanTheDelayedMeasurement) {
  ExperimentOptions o;
  o.partition = Registry::BuiltIn().partition("quadrotor", "paper");
  o.t_final = 5.0;  // the step at 1 s and the move toward it
  o.hold_timeout = 0.7;
  o.sensor.noise_position = 0.0;
  o.sensor.noise_angle = 0.0;
  auto error = [&](PredictorKind kind) {
    o.predictor = kind;
    const ExperimentResult r = RunExperiment(o, 4);
    EXPECT_EQ(r.status, "ok") << r.reason;
    EXPECT_EQ(r.predictor_failures, 0);
    return r.prediction_error;
  };
  for (const auto& [latency, bound] : {std::pair{0.1, 0.1}, std::pair{0.3, 0.06}}) {
    o.sensor.latency = latency;
    const double raw = error(PredictorKind::kNone), replay = error(PredictorKind::kReplay);
    EXPECT_GT(raw, 0.02) << latency;  // the vehicle moves ~1 m/s for a while: the delay shows
    EXPECT_LT(replay, bound * raw) << latency;
  }
  o.sensor.latency = 0.1;
  o.sensor.noise_angle = 0.005;
  const double with_angle_noise = error(PredictorKind::kReplay);
  EXPECT_LT(with_angle_noise, 0.2 * error(PredictorKind::kNone));
  o.sensor.noise_position = 0.01;
  EXPECT_GT(error(PredictorKind::kReplay), 5.0 * with_angle_noise);
}

// Why position noise costs the replay predictor more than the raw measurement: the
// measured velocity is a divided difference of two noisy positions Delta = 1/15 s apart,
// v = v_true + (n_k - n_k-1) / Delta, and the replay carries it from the stamp over
// T = latency + the wait for the tick, so per axis its position error is
//   e = n_k + (n_k - n_k-1) T / Delta,  E e^2 = sigma^2 ((1 + r)^2 + r^2),  r = T / Delta,
// about 3.6 sigma at r = 2, against sigma for the delayed measurement.  A vehicle at
// hover, noisy poses, the replay's error against this formula per measurement: the
// same up to the onboard loops' braking of the velocity error over T (well under 20 %).
TEST(ReplayPredictor, UnderPositionNoiseItsErrorIsTheDividedDifferenceCarriedOverTheDelay) {
  const Partition paper = Registry::BuiltIn().partition("quadrotor", "paper");
  ReplayPredictor replay(Airframe{}, OnboardGains{}, VehicleInterface::kTum, paper,
                         ReplayPredictorOptions{}, kH, 0.025, 0.3);
  MeasuredState ms(DerivativeOptions{}, kH);
  std::mt19937_64 rng(7);
  std::normal_distribution<double> noise(0.0, 0.01);
  const Eigen::Vector3d truth(0.5, -0.2, 1.0);  // at rest, level: hover at zero command
  const std::int64_t every = 67, latency = 100, tick = 25;
  std::array<double, 3> previous{};
  double sq_replay = 0, sq_formula = 0, sq_raw = 0;
  int n = 0;
  for (std::int64_t k = 0, t = 0; k < 400; ++k) {
    PoseMeasurement m;
    m.stamp = k * every;
    std::array<double, 3> e{};
    for (int i = 0; i < 3; ++i) {
      e[static_cast<size_t>(i)] = noise(rng);
      m.pose[static_cast<size_t>(i)] = truth[i] + e[static_cast<size_t>(i)];
    }
    const std::int64_t at = ((m.stamp + latency + tick - 1) / tick) * tick;  // the tick it reaches
    for (; t < at; t += tick) replay.OnCommand(t, Command{});
    ms.Add(m);
    replay.OnMeasurement(at, ms);
    replay.OnCommand(at, Command{});
    t = at + tick;
    if (k > 0) {
      const double r = static_cast<double>(at - m.stamp) / static_cast<double>(every);
      for (int i = 0; i < 3; ++i) {
        const double ek = e[static_cast<size_t>(i)], ek1 = previous[static_cast<size_t>(i)];
        const double formula = ek + (ek - ek1) * r;
        sq_formula += formula * formula;
        sq_raw += ek * ek;
        const double d = replay.estimate()[kX + i] - truth[i];
        sq_replay += d * d;
      }
      ++n;
    }
    previous = e;
  }
  EXPECT_EQ(replay.failures(), 0);
  const double rms_replay = std::sqrt(sq_replay / n), rms_formula = std::sqrt(sq_formula / n),
               rms_raw = std::sqrt(sq_raw / n);
  EXPECT_GT(rms_replay, 2.5 * rms_raw);  // worse than the measurement, as observed
  EXPECT_GT(rms_replay, 0.8 * rms_formula);
  EXPECT_LT(rms_replay, 1.02 * rms_formula);  // the loops only brake, never add
}

}  // namespace
}  // namespace quadmr::control
