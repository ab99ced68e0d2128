#pragma once
// The pose sensor that stands in for the paper's ORB-SLAM2 (SPEC 5): it samples the
// true position and Euler angles at about `rate` Hz, adds Gaussian noise, and delivers
// each sample `latency` seconds later, stamped with its sampling time.
//
// Time is counted in vehicle steps (the vehicle's RK4 grid, 1 ms by default), so that
// sampling and delivery fall on instants where the vehicle state exists:
//   first sample at round(U(0,1) period / h) (the sensor is not synchronised with the
//   controller), then every round((1/rate + U(-jitter, jitter)) / h) steps (>= 1);
//   a sample is lost with probability `dropout`, and every sample due inside the outage
//   window [outage_start, outage_start + outage_duration) is lost;
//   arrival = stamp + round(latency / h) steps (constant, so arrivals keep their order).
// Per sample the generator draws, in this order and whether or not the sample is lost:
// one uniform for the dropout, one for the jitter, six normals for the noise.  The draws
// never depend on the state, so the same seed gives the same sample times and noise in
// every setting (common random numbers), and bit-identical runs.

#include <array>
#include <cstdint>
#include <random>
#include <vector>

#include "models/quadrotor.h"

namespace quadmr::control {

struct PoseSensorOptions {
  double rate = 15.0;            // Hz, nominal
  double latency = 0.1;          // s
  double jitter = 0.005;         // s, half-width of the uniform jitter of the interval
  double noise_position = 0.01;  // m, standard deviation
  double noise_angle = 0.005;    // rad, standard deviation
  double dropout = 0.0;          // probability that a sample is lost
  double outage_start = 0.0;     // s
  double outage_duration = 0.0;  // s; 0: no outage
};

// Validates the options (InputError naming the field, prefix e.g. "control.").
void ValidatePoseSensorOptions(const PoseSensorOptions& o, const std::string& prefix);

struct PoseMeasurement {
  std::int64_t stamp = 0;        // vehicle step of the sample
  std::int64_t arrival = 0;      // vehicle step of delivery
  std::array<double, 6> pose{};  // x, y, z, phi, theta, psi
};

class PoseSensor {
 public:
  // h: the vehicle step; collect_period: the longest a delivered measurement waits to be
  // collected (the control period).  Allocates its delivery queue here, never afterwards.
  PoseSensor(const PoseSensorOptions& options, double h, double collect_period, std::uint64_t seed);

  std::int64_t next_sample_step() const { return next_sample_; }
  // Takes the sample due at step n (== next_sample_step()) from the true state.
  void Sample(std::int64_t n, const QuadState& truth);
  // Pops the oldest measurement delivered by step n; false when none is due.
  bool Deliver(std::int64_t n, PoseMeasurement& out);

  std::int64_t samples() const { return samples_; }
  std::int64_t dropped() const { return dropped_; }
  std::int64_t delivered() const { return delivered_; }
  // Samples taken but not yet delivered: always 0 right after a tick's Deliver loop
  // when latency is 0 (nothing waits for a later tick), so a gain measured there cannot
  // be delay compensation.
  size_t in_flight() const { return size_; }

 private:
  std::int64_t Interval();

  PoseSensorOptions options_;
  double h_;
  double period_;
  std::int64_t latency_steps_;
  std::int64_t outage_begin_, outage_end_;
  std::mt19937_64 rng_;
  std::uniform_real_distribution<double> uniform_{0.0, 1.0};
  std::normal_distribution<double> normal_{0.0, 1.0};
  std::int64_t next_sample_ = 0;
  // Ring buffer of measurements in flight.
  std::vector<PoseMeasurement> queue_;
  size_t head_ = 0, size_ = 0;
  std::int64_t samples_ = 0, dropped_ = 0, delivered_ = 0;
};

}  // namespace quadmr::control
