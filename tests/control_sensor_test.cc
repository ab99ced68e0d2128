// The pose sensor (latency, rate, jitter, noise, dropout) and the divided differences
// of the measured state.
#include <gtest/gtest.h>

#include <cmath>

#include "control/measured_state.h"
#include "control/pose_sensor.h"

namespace quadmr::control {
namespace {

constexpr double kH = 0.001;

QuadState Pose(double x, double psi) {
  QuadState y = QuadState::Zero();
  y[kX] = x;
  y[kZ] = 1.0;
  y[kPsi] = psi;
  return y;
}

// Drives a sensor over `steps` vehicle steps of a constant true state; returns the
// delivered measurements.
std::vector<PoseMeasurement> Drive(PoseSensor& sensor, std::int64_t steps, const QuadState& y) {
  std::vector<PoseMeasurement> out;
  PoseMeasurement m;
  for (std::int64_t n = 0; n <= steps; ++n) {
    if (n == sensor.next_sample_step()) sensor.Sample(n, y);
    while (sensor.Deliver(n, m)) out.push_back(m);
  }
  return out;
}

TEST(PoseSensor, DeliversEachSampleExactlyOneLatencyLaterAtTheNominalRate) {
  PoseSensorOptions o;
  o.jitter = 0.0;
  o.noise_position = o.noise_angle = 0.0;
  o.rate = 20.0;
  o.latency = 0.1;
  PoseSensor sensor(o, kH, 0.025, 7);
  const auto got = Drive(sensor, 10000, Pose(0.5, 0.2));
  ASSERT_GT(got.size(), 190u);
  for (size_t i = 0; i < got.size(); ++i) {
    EXPECT_EQ(got[i].arrival - got[i].stamp, 100);
    if (i) {
      EXPECT_EQ(got[i].stamp - got[i - 1].stamp, 50);
    }
    EXPECT_EQ(got[i].pose[0], 0.5);
    EXPECT_EQ(got[i].pose[5], 0.2);
  }
}

TEST(PoseSensor, NoiseHasTheConfiguredStandardDeviationAndDropoutItsRate) {
  PoseSensorOptions o;  // 15 Hz, noise 0.01 m and 0.005 rad
  o.dropout = 0.2;
  PoseSensor sensor(o, kH, 0.025, 11);
  const auto got = Drive(sensor, 600000, Pose(0.0, 0.0));  // 600 s, ~9000 samples
  double sx = 0, spsi = 0;
  for (const auto& m : got) {
    sx += m.pose[0] * m.pose[0];
    spsi += m.pose[5] * m.pose[5];
  }
  const double n = static_cast<double>(got.size());
  EXPECT_NEAR(std::sqrt(sx / n), 0.01, 0.0005);
  EXPECT_NEAR(std::sqrt(spsi / n), 0.005, 0.00025);
  EXPECT_NEAR(static_cast<double>(sensor.dropped()) / static_cast<double>(sensor.samples()), 0.2,
              0.015);
  EXPECT_NEAR(static_cast<double>(sensor.samples()) / 600.0, 15.0, 0.1);
}

// A sensor faster than the controller: every sample waits in the queue until the next
// control tick collects it, none is lost.
TEST(PoseSensor, KeepsEverySampleUntilTheControllerCollectsIt) {
  PoseSensorOptions o;
  o.rate = 1000.0;
  o.latency = 0.0;
  o.jitter = 0.0;
  PoseSensor sensor(o, kH, 0.025, 9);
  PoseMeasurement m;
  std::int64_t got = 0;
  for (std::int64_t n = 0; n <= 1000; ++n) {
    if (n == sensor.next_sample_step()) sensor.Sample(n, Pose(0.0, 0.0));
    if (n % 25 == 0)
      while (sensor.Deliver(n, m)) ++got;
  }
  EXPECT_EQ(got, sensor.samples());
  EXPECT_GT(got, 990);
}

TEST(PoseSensor, DeliversNothingInsideAnOutage) {
  PoseSensorOptions o;
  o.outage_start = 1.0;
  o.outage_duration = 100.0;
  PoseSensor sensor(o, kH, 0.025, 3);
  const auto got = Drive(sensor, 5000, Pose(0.0, 0.0));
  ASSERT_FALSE(got.empty());
  for (const auto& m : got) EXPECT_LT(m.stamp, 1000);
}

// Divided differences: v = (x_k - x_{k-1}) / (stamp_k - stamp_{k-1}); the yaw difference
// is wrapped, so crossing +-pi gives the small true rate, not a jump of 2 pi.
TEST(MeasuredState, TakesDividedDifferencesAndWrapsTheYaw) {
  MeasuredState ms(DerivativeOptions{}, kH);
  PoseMeasurement a, b;
  a.stamp = 100;
  a.pose = {1.0, 0.0, 1.0, 0.0, 0.0, 3.1};
  b.stamp = 150;
  b.pose = {1.02, -0.01, 1.0, 0.001, 0.0, -3.1};
  ms.Add(a);
  EXPECT_EQ(ms.state()[kVx], 0.0);
  ms.Add(b);
  EXPECT_NEAR(ms.state()[kVx], 0.02 / 0.05, 1e-12);
  EXPECT_NEAR(ms.state()[kVy], -0.01 / 0.05, 1e-12);
  EXPECT_NEAR(ms.state()[kP], 0.001 / 0.05, 1e-12);
  EXPECT_NEAR(ms.state()[kR], (2 * M_PI - 6.2) / 0.05, 1e-9);
  EXPECT_EQ(ms.state()[kPsi], -3.1);
}

// The low-pass: d_f += a (d_raw - d_f) with a = dt / (tau + dt), from zero.
TEST(MeasuredState, FilteredDerivativeIsAFirstOrderLowPass) {
  MeasuredState ms(DerivativeOptions{true, 0.15}, kH);
  PoseMeasurement m;
  m.pose = {0, 0, 1, 0, 0, 0};
  ms.Add(m);
  double expected = 0.0;
  for (int k = 1; k <= 5; ++k) {
    m.stamp = 50 * k;
    m.pose[0] = 0.05 * k;  // 1 m/s
    ms.Add(m);
    expected += 0.25 * (1.0 - expected);  // a = 0.05 / (0.15 + 0.05)
    EXPECT_NEAR(ms.state()[kVx], expected, 1e-12) << k;
  }
}

}  // namespace
}  // namespace quadmr::control
