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
  // Newton systems through KLU on a model that writes a sparse Jacobian (the swarm, a
  // user's PDE): the same iteration at the same tolerance, at a cost that grows with the
  // non-zeros, not n^3.  A dense factorisation cannot be cut once it has started, so
  // advise's budget could not bound the swarm's reference (N = 300: 12.6 s on a 1 s budget).
  if (const auto system = problem.DynamicSystem(); system && system->has_sparse_jacobian())
    cvode.linear_solver = "klu";
  return problem.Simulate(cvode, Partition{"none", problem.dim(), 0}, output_dt);
}

}  // namespace quadmr
