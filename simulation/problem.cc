#include "simulation/problem.h"

namespace quadmr {

namespace {
template <int N>
class TypedPreparedRun final : public PreparedRun {
 public:
  TypedPreparedRun(std::shared_ptr<const OdeSystem<N>> system, const Vector<N>& y0,
                   const IntegratorOptions& options, const Partition& partition)
      : system_(std::move(system)), y0_(y0),
        integrator_(MakeIntegrator<N>(options, *system_, partition)) {}

  std::optional<double> macro_step() const override { return integrator_->macro_step(); }

  RunResult Run(const OutputGrid& grid, bool record) override {
    RunResult result;
    result.integrator = integrator_->name();
    std::vector<Vector<N>> rows;
    if (record) {
      rows.reserve(static_cast<size_t>(grid.size()));
      result.t.reserve(static_cast<size_t>(grid.size()));
    }
    IntegrateOnGrid<N>(*integrator_, y0_, grid, [&](double t, const Vector<N>& y) {
      if (!record) return;
      result.t.push_back(t);
      rows.push_back(y);
    });
    if (!record) {  // keep the last reached point
      result.t.push_back(integrator_->t());
      rows.push_back(integrator_->y());
    }
    result.y.resize(static_cast<Eigen::Index>(rows.size()), N);
    for (size_t i = 0; i < rows.size(); ++i)
      result.y.row(static_cast<Eigen::Index>(i)) = rows[i].transpose();
    result.status = integrator_->status();
    result.stats = integrator_->stats();
    return result;
  }

 private:
  std::shared_ptr<const OdeSystem<N>> system_;
  Vector<N> y0_;
  std::unique_ptr<Integrator<N>> integrator_;
};
}  // namespace

template <int N>
std::unique_ptr<PreparedRun> TypedProblem<N>::Prepare(const IntegratorOptions& options,
                                                      const Partition& partition) const {
  return std::make_unique<TypedPreparedRun<N>>(system_, y0_, options, partition);
}

RunResult Problem::Simulate(const IntegratorOptions& options, const Partition& partition,
                            double output_dt) const {
  auto run = Prepare(options, partition);
  return run->Run(Grid(output_dt, run->macro_step()), /*record=*/true);
}

template class TypedProblem<2>;
template class TypedProblem<12>;

}  // namespace quadmr
