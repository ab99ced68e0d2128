#include "evaluation/references.h"

namespace quadmr {

RunResult PaperReference(const Problem& problem, double output_dt) {
  IntegratorOptions rk4;
  rk4.name = "rk4";
  rk4.h = 0.001;
  return problem.Simulate(rk4, Partition{"none", problem.dim(), 0}, output_dt);
}

RunResult ExactReference(const Problem& problem, double output_dt) {
  IntegratorOptions cvode;
  cvode.name = "cvode";
  cvode.rtol = 1e-12;
  cvode.atol = 1e-12;
  return problem.Simulate(cvode, Partition{"none", problem.dim(), 0}, output_dt);
}

}  // namespace quadmr
