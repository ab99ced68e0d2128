// Runs of the control application: agreement with and without the model when the
// sensor is perfect, reproducibility by seed, a dropout longer than the run, and the
// predictors' inputs.
#include <gtest/gtest.h>

#include <cmath>

#include "simulation/registry.h"
#include "control/experiment.h"

namespace quadmr::control {
namespace {

ExperimentOptions Base() {
  ExperimentOptions o;
  o.partition = Registry::BuiltIn().partition("quadrotor", "paper");
  return o;
}

// A noiseless, zero-latency 40 Hz sensor: the model has nothing to predict, so with a
// one-step Delta t_m (0.005 s) the runs with and without it agree closely, and both
// track the 1 m step.
TEST(ControlExperiment, WithAndWithoutModelAgreeOnAPerfectSensorAndTrackTheStep) {
  ExperimentOptions o = Base();
  o.sensor.rate = 40.0;
  o.sensor.latency = 0.0;
  o.sensor.jitter = 0.0;
  o.sensor.noise_position = o.sensor.noise_angle = 0.0;
  o.predictor = PredictorKind::kNone;
  const ExperimentResult without = RunExperiment(o, 1, true);
  o.predictor = PredictorKind::kPaper;
  o.paper.dt_m = 0.005;
  const ExperimentResult with = RunExperiment(o, 1, true);
  o.predictor = PredictorKind::kReplay;
  const ExperimentResult replay = RunExperiment(o, 1, true);
  for (const ExperimentResult* r : {&without, &with, &replay}) {
    ASSERT_EQ(r->status, "ok") << r->reason;
    EXPECT_LT(std::abs(r->trace_e_x.back()), 0.02);  // at t = 15 s, 14 s after the step
  }
  EXPECT_NEAR(with.rmse[0], without.rmse[0], 0.02 * without.rmse[0]);
  EXPECT_NEAR(with.iae[0], without.iae[0], 0.02 * without.iae[0]);
  EXPECT_NEAR(replay.rmse[0], without.rmse[0], 0.05 * without.rmse[0]);
  // The step itself: e_x jumps to 1 at t = 1 s and decays.
  const size_t at_step = 100;  // trace every 0.01 s
  EXPECT_DOUBLE_EQ(with.trace_t[at_step], 1.0);
  EXPECT_NEAR(with.trace_e_x[at_step], 1.0, 1e-9);
}

TEST(ControlExperiment, SameSeedGivesBitIdenticalNumbersAndAnotherSeedOthers) {
  ExperimentOptions o = Base();
  o.t_final = 4.0;
  o.sensor.dropout = 0.1;
  for (PredictorKind kind : {PredictorKind::kNone, PredictorKind::kPaper, PredictorKind::kReplay}) {
    o.predictor = kind;
    const ExperimentResult a = RunExperiment(o, 42, true), b = RunExperiment(o, 42, true);
    const ExperimentResult c = RunExperiment(o, 43, false);
    for (int i = 0; i < 4; ++i) {
      EXPECT_EQ(a.rmse[i], b.rmse[i]);
      EXPECT_EQ(a.iae[i], b.iae[i]);
    }
    EXPECT_EQ(a.trace_e_x, b.trace_e_x);
    EXPECT_EQ(a.measurements, b.measurements);
    EXPECT_NE(a.rmse[0], c.rmse[0]);
  }
}

// The sensor goes silent at 0.5 s for longer than the run: the controller holds (zero
// command: the tum vehicle brakes and hovers), the run completes and says why.
TEST(ControlExperiment, ADropoutLongerThanTheRunHoldsAndSaysSo) {
  for (PredictorKind kind : {PredictorKind::kNone, PredictorKind::kPaper, PredictorKind::kReplay}) {
    ExperimentOptions o = Base();
    o.t_final = 5.0;
    o.sensor.outage_start = 0.5;
    o.sensor.outage_duration = 100.0;
    o.predictor = kind;
    const ExperimentResult r = RunExperiment(o, 5, true);
    EXPECT_EQ(r.status, "held");
    EXPECT_NE(r.reason.find("hold"), std::string::npos) << r.reason;
    // Last arrival before 0.6 s, hold after a further 0.5 s: about 3.9 s of holding.
    EXPECT_GT(r.held_s, 3.5);
    EXPECT_LT(r.held_s, 4.5);
    EXPECT_TRUE(std::isfinite(r.rmse[0]));
    // Never left hover: e_x is the step (1 m) give or take the brief flight before.
    EXPECT_NEAR(r.trace_e_x.back(), 1.0, 0.1);
  }
}

// Eq. (4): with a command history 0, 0, c the input is u3 = Iyy k_pred theta_r / dt_c^2
// (second difference), u1 = m (g + k_pred v_z,r / dt_c), u2 with phi_r = -cmd_roll alpha_max.
TEST(PaperPredictor, Eq4InputsAreDividedDifferencesOfTheCommands) {
  const Airframe a;
  const OnboardGains k;
  PaperPredictor p(a, k, Registry::BuiltIn().partition("quadrotor", "paper"),
                   PaperPredictorOptions{});
  p.OnCommand(0, Command{});
  p.OnCommand(25, Command{0.5, 0.25, 0.4, -0.2});
  const double dt = 0.025, kp = 0.2;
  EXPECT_NEAR(p.input()[0], a.m * (a.g + kp * 0.4 * k.vz_max / dt), 1e-12);
  EXPECT_NEAR(p.input()[1], a.Ixx * kp * (-0.25 * k.alpha_max) / (dt * dt), 1e-12);
  EXPECT_NEAR(p.input()[2], a.Iyy * kp * (0.5 * k.alpha_max) / (dt * dt), 1e-12);
  EXPECT_NEAR(p.input()[3], a.Izz * kp * (-0.2 * k.omega_max) / dt, 1e-12);
  p.OnCommand(50, Command{0.5, 0.25, 0.4, -0.2});  // held: first differences vanish
  EXPECT_NEAR(p.input()[0], a.m * a.g, 1e-12);
  EXPECT_NEAR(p.input()[2], -a.Iyy * kp * (0.5 * k.alpha_max) / (dt * dt), 1e-12);
}

// From a measured state moving at 1 m/s in x, level, with hover inputs, the paper's
// predictor extrapolates Delta t_m: x + (1 - e^{-c_d dt_m}) / c_d (drag only).
TEST(PaperPredictor, ExtrapolatesTheMeasuredStateByDeltaTm) {
  PaperPredictorOptions po;
  po.dt_m = 0.15;
  PaperPredictor p(Airframe{}, OnboardGains{}, Registry::BuiltIn().partition("quadrotor", "paper"),
                   po);
  p.OnCommand(0, Command{});
  MeasuredState ms(DerivativeOptions{}, 0.001);
  PoseMeasurement m;
  m.pose = {0.0, 0, 1, 0, 0, 0};
  ms.Add(m);
  m.stamp = 50;
  m.pose[0] = 0.05;
  ms.Add(m);
  p.OnMeasurement(100, ms);
  const double exact = 0.05 + (1 - std::exp(-0.1 * 0.15)) / 0.1;
  EXPECT_NEAR(p.estimate()[kX], exact, 2e-4);  // first order in H = 0.005
  EXPECT_NEAR(p.estimate()[kZ], 1.0, 1e-12);
  EXPECT_EQ(p.failures(), 0);
}

}  // namespace
}  // namespace quadmr::control
