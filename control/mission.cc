#include "control/mission.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace quadmr::control {

ReferencePose Mission::At(double t) const {
  ReferencePose r;
  r.x = x0;
  r.y = y0;
  r.z = z0;
  r.psi = psi0;
  if (t < step_time) return r;
  switch (kind) {
    case MissionKind::kStep:
      r.x = x0 + step_x;
      break;
    case MissionKind::kSquare: {
      // Legs 0..3 toward the corners; after the last leg the start is held.
      static constexpr double kCornerX[4] = {1, 1, 0, 0}, kCornerY[4] = {0, 1, 1, 0};
      const auto leg = std::min<long>(3, static_cast<long>((t - step_time) / leg_time));
      r.x = x0 + side * kCornerX[leg];
      r.y = y0 + side * kCornerY[leg];
      break;
    }
    case MissionKind::kFigureEight: {
      const double w = 2.0 * std::numbers::pi / period;
      const double s = w * (t - step_time);
      r.x = x0 + amplitude * std::sin(s);
      r.y = y0 + 0.5 * amplitude * std::sin(2.0 * s);
      r.vx = amplitude * w * std::cos(s);
      r.vy = amplitude * w * std::cos(2.0 * s);
      break;
    }
  }
  return r;
}

double Mission::natural_duration() const {
  switch (kind) {
    case MissionKind::kSquare:
      return step_time + 4.0 * leg_time;
    case MissionKind::kFigureEight:
      return step_time + period;
    case MissionKind::kStep:
      break;
  }
  return 0.0;
}

}  // namespace quadmr::control
