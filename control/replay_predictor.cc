#include "control/replay_predictor.h"

#include <fmt/format.h>

#include <cmath>

#include "core/errors.h"
#include "control/grid.h"

namespace quadmr::control {

void ValidateReplayPredictorOptions(const ReplayPredictorOptions& o, double vehicle_h,
                                    const std::string& prefix) {
  if (!IsPositiveMultiple(vehicle_h, o.H))
    throw InputError(fmt::format(
        "{}replay_H: must divide the vehicle step {} (measurement stamps lie on its grid; got {})",
        prefix, vehicle_h, o.H));
  if (o.m < 1) throw InputError(fmt::format("{}replay_m: must be >= 1 (got {})", prefix, o.m));
}

ReplayPredictor::ReplayPredictor(const Airframe& nominal, const OnboardGains& gains,
                                 VehicleInterface interface, const Partition& partition,
                                 const ReplayPredictorOptions& options, double h, double dt_c,
                                 double max_age)
    : h_(h),
      model_(nominal, gains, interface),
      integrator_(model_, partition, SlowCoupling::kForward, options.H, options.m),
      log_(static_cast<size_t>(std::ceil(max_age / dt_c)) + 4) {}

bool ReplayPredictor::Replay(const QuadState& y, std::int64_t from, std::int64_t to) {
  // The command active at `from`: the newest logged one at or before it.  Before the
  // first tick the vehicle held the zero command; if the log no longer reaches back to
  // `from` (an unexpectedly old stamp), the oldest kept command is the best guess.
  std::int64_t i = -1;
  for (size_t j = 0; j < size_; ++j)
    if (logged(j).step <= from) i = static_cast<std::int64_t>(j);
  const bool log_reaches_back = size_ < log_.size() || (size_ > 0 && logged(0).step <= from);
  if (i < 0 && !log_reaches_back) i = 0;
  integrator_.Reset(0.0, y);
  for (std::int64_t cur = from; cur < to; ++i) {
    const Command c = i >= 0 ? logged(static_cast<size_t>(i)).command : Command{};
    const auto next_index = static_cast<size_t>(i + 1);
    const std::int64_t next = next_index < size_ ? std::min(logged(next_index).step, to) : to;
    model_.SetCommand(c);
    if (next > cur && !integrator_.AdvanceTo(static_cast<double>(next - from) * h_)) {
      AddWork(integrator_.stats());
      RecordFailure("replay predictor: " + integrator_.status().Describe(StateNameList()));
      return false;
    }
    cur = std::max(cur, next);
  }
  AddWork(integrator_.stats());
  estimate_ = integrator_.y();
  return true;
}

void ReplayPredictor::OnMeasurement(std::int64_t tick_step, const MeasuredState& measured) {
  if (!Replay(measured.state(), measured.stamp(), tick_step)) estimate_ = measured.state();
  last_tick_ = tick_step;
}

void ReplayPredictor::OnTick(std::int64_t tick_step) {
  Replay(estimate_, last_tick_, tick_step);  // on failure the estimate stays
  last_tick_ = tick_step;
}

void ReplayPredictor::OnCommand(std::int64_t tick_step, const Command& c) {
  if (size_ == log_.size()) {
    head_ = (head_ + 1) % log_.size();
    --size_;
  }
  log_[(head_ + size_) % log_.size()] = {tick_step, c};
  ++size_;
}

}  // namespace quadmr::control
