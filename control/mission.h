#pragma once
// The references the vehicle flies (SPEC 5 and issue 7's missions), all starting from
// hover at `start` with psi_r = psi_0:
//   step (the paper's): x_r = x0 + step_x for t >= step_time, else x0.
//   square: waypoints (x0 + a, y0), (x0 + a, y0 + a), (x0, y0 + a), (x0, y0), each held
//           for `leg_time` from step_time on (a = side).
//   figure-eight (lemniscate of Gerono), from t0 = step_time with w = 2 pi / period:
//           x_r = x0 + A sin(w (t - t0)), y_r = y0 + (A/2) sin(2 w (t - t0)),
//           with the analytic reference velocity for a PD loop.
// Waypoint references have zero velocity (no derivative kick at the jumps).

#include <string>

#include "control/choice.h"
#include "control/outer_loop.h"

namespace quadmr::control {

enum class MissionKind { kStep, kSquare, kFigureEight };
inline const ChoiceTable<MissionKind> kMissionKinds = {{"step", MissionKind::kStep},
                                                       {"square", MissionKind::kSquare},
                                                       {"figure-eight", MissionKind::kFigureEight}};

struct Mission {
  MissionKind kind = MissionKind::kStep;
  double x0 = 0.0, y0 = 0.0, z0 = 1.0, psi0 = 0.0;  // hover start
  double step_time = 1.0;                           // s
  double step_x = 1.0;                              // m (step)
  double side = 1.0;                                // m (square)
  double leg_time = 6.0;                            // s per waypoint (square)
  double amplitude = 1.0;                           // m (figure-eight)
  double period = 20.0;                             // s (figure-eight)

  ReferencePose At(double t) const;
  // The natural length of the mission: 1 + 4 legs (square), one period after t0
  // (figure-eight); the step has none (0: use the configured t_final).
  double natural_duration() const;
};

}  // namespace quadmr::control
