#include "control/pose_sensor.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "core/errors.h"

namespace quadmr::control {

void ValidatePoseSensorOptions(const PoseSensorOptions& o, const std::string& prefix) {
  auto require = [&](bool ok, const char* field, double value, const char* rule) {
    if (!ok) throw InputError(fmt::format("{}{}: must be {} (got {})", prefix, field, rule, value));
  };
  require(o.rate > 0 && o.rate <= 1000, "rate", o.rate, "in (0, 1000] Hz");
  require(o.latency >= 0, "latency", o.latency, ">= 0");
  require(o.jitter >= 0 && o.jitter < 1.0 / o.rate, "jitter", o.jitter, ">= 0 and below 1/rate");
  require(o.noise_position >= 0, "noise_position", o.noise_position, ">= 0");
  require(o.noise_angle >= 0, "noise_angle", o.noise_angle, ">= 0");
  // (At 1 no measurement ever arrives: the controller only holds.)
  require(o.dropout >= 0 && o.dropout < 1, "dropout", o.dropout,
          "in [0, 1) (1 drops every measurement)");
  require(o.outage_start >= 0, "outage_start", o.outage_start, ">= 0");
  require(o.outage_duration >= 0, "outage_duration", o.outage_duration, ">= 0");
}

PoseSensor::PoseSensor(const PoseSensorOptions& options, double h, double collect_period,
                       std::uint64_t seed)
    : options_(options),
      h_(h),
      period_(1.0 / options.rate),
      latency_steps_(std::llround(options.latency / h)),
      outage_begin_(std::llround(options.outage_start / h)),
      outage_end_(options.outage_duration > 0
                      ? std::llround((options.outage_start + options.outage_duration) / h)
                      : outage_begin_),
      rng_(seed) {
  // Samples in flight or waiting: at most (latency + collect_period) / (shortest
  // interval) + 1; a margin on top.
  const double shortest = std::max(h, period_ - options.jitter);
  queue_.resize(static_cast<size_t>(std::ceil((options.latency + collect_period) / shortest)) + 4);
  next_sample_ = std::llround(uniform_(rng_) * period_ / h);
}

std::int64_t PoseSensor::Interval() {
  const double jitter = options_.jitter * (2.0 * uniform_(rng_) - 1.0);
  return std::max<std::int64_t>(1, std::llround((period_ + jitter) / h_));
}

void PoseSensor::Sample(std::int64_t n, const QuadState& truth) {
  ++samples_;
  const bool lost_at_random = uniform_(rng_) < options_.dropout;
  next_sample_ = n + Interval();
  PoseMeasurement m;
  m.stamp = n;
  m.arrival = n + latency_steps_;
  for (int i = 0; i < 6; ++i) {
    const double sigma = i < 3 ? options_.noise_position : options_.noise_angle;
    m.pose[static_cast<size_t>(i)] = truth[i < 3 ? kX + i : kPhi + i - 3] + sigma * normal_(rng_);
  }
  const bool in_outage = n >= outage_begin_ && n < outage_end_;
  if (lost_at_random || in_outage) {
    ++dropped_;
    return;
  }
  if (size_ == queue_.size())  // cannot happen with the capacity above; never silently
    throw std::logic_error("pose sensor: delivery queue overflow");
  queue_[(head_ + size_) % queue_.size()] = m;
  ++size_;
}

bool PoseSensor::Deliver(std::int64_t n, PoseMeasurement& out) {
  if (size_ == 0 || queue_[head_].arrival > n) return false;
  out = queue_[head_];
  head_ = (head_ + 1) % queue_.size();
  --size_;
  ++delivered_;
  return true;
}

}  // namespace quadmr::control
