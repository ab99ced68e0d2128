#include "simulation/problem.h"

namespace quadmr {

RunResult Problem::Simulate(const IntegratorOptions& options, const Partition& partition,
                            double output_dt) const {
  auto run = Prepare(options, partition);
  return run->Run(Grid(output_dt, run->macro_step()), /*record=*/true);
}

}  // namespace quadmr
