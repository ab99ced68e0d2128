#pragma once
// A problem = a model instance (system, initial state, time span) that can run any
// integrator by name.  Type-erased over the state dimension so that the CLI and the
// studies handle models of every size alike: a model of a dimension with its own
// integrators (kHasIntegrators: 2, 12, 16) runs on fixed-size Eigen vectors, any other
// on kDynamic ones (a fixed-size model of another size through DynamicSystemView).

#include <Eigen/Core>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "methods/integrate.h"
#include "methods/integrator_registry.h"
#include "simulation/registry.h"

namespace quadmr {

struct RunResult {
  std::string integrator;
  RunStatus status;
  RunStats stats;
  std::vector<double> t;  // output times reached
  Eigen::MatrixXd y;      // one row per output time, columns in state order
};

// An integrator set up once for one problem and partition; Run may be called many
// times (timing excludes set-up).
class PreparedRun {
 public:
  virtual ~PreparedRun() = default;
  // record = false: no output is stored (for timing), only the final state.
  virtual RunResult Run(const OutputGrid& grid, bool record = true) = 0;
  virtual std::optional<double> macro_step() const = 0;
};

class Problem {
 public:
  virtual ~Problem() = default;

  const std::string& model() const { return model_; }
  const std::vector<std::string>& state_names() const { return state_names_; }
  int dim() const { return static_cast<int>(state_names_.size()); }
  double t0() const { return t0_; }
  double t_final() const { return t_final_; }
  double output_dt() const { return output_dt_; }

  virtual Eigen::VectorXd initial_state() const = 0;
  virtual Eigen::VectorXd Rhs(double t, const Eigen::VectorXd& y) const = 0;
  virtual Eigen::MatrixXd Jacobian(double t, const Eigen::VectorXd& y) const = 0;
  virtual std::string CheckState(double t, const Eigen::VectorXd& y) const = 0;
  // Analytic solution where the model has one (kpr, linear2): that is the capability,
  // there is no separate flag.
  virtual std::optional<Eigen::VectorXd> Exact(double t) const = 0;
  bool has_exact_solution() const { return Exact(t0_).has_value(); }

  virtual std::unique_ptr<PreparedRun> Prepare(const IntegratorOptions& options,
                                               const Partition& partition) const = 0;
  // The model's system on run-time vectors (itself for kDynamic, else through
  // DynamicSystemView): its pattern, sparse values and IMEX part, for CheckModel.
  virtual std::shared_ptr<const OdeSystem<kDynamic>> DynamicSystem() const = 0;

  // The model's additive splits (core/additive_split.h; partition "split:NAME").
  virtual std::vector<std::string> additive_split_names() const = 0;
  // fS and fF of the split `name` at (t, y), and dfF/dy where the split supplies it;
  // std::nullopt for a name the model does not have.
  struct SplitValues {
    Eigen::VectorXd slow, fast;
    std::optional<Eigen::MatrixXd> fast_jacobian;
  };
  virtual std::optional<SplitValues> EvaluateSplit(const std::string& name, double t,
                                                   const Eigen::VectorXd& y) const = 0;
  // CheckAdditiveSplitAt (core/additive_split.h) for split `name` at (t, y): "" or why not.
  virtual std::string CheckSplitAt(const std::string& name, double t,
                                   const Eigen::VectorXd& y) const = 0;

  // The output grid of this problem for a run with the given macro step.
  OutputGrid Grid(double output_dt, std::optional<double> macro_step) const {
    return MakeOutputGrid(t0_, t_final_, output_dt, macro_step);
  }
  // Prepare + Run on the grid t0, t0 + output_dt, ..., t_final.
  RunResult Simulate(const IntegratorOptions& options, const Partition& partition,
                     double output_dt) const;

  // A model of many states may offer a summary of each output row (the swarm's
  // centroid, formation error, tilt), written instead of the states where
  // `summary_by_default()` (SPEC 1.7: above 16 vehicles).
  using SummaryFn = std::function<Eigen::VectorXd(double, const Eigen::VectorXd&)>;
  void set_summary(std::vector<std::string> columns, SummaryFn row, bool by_default) {
    summary_columns_ = std::move(columns);
    summary_row_ = std::move(row);
    summary_by_default_ = by_default;
  }
  bool has_summary() const { return static_cast<bool>(summary_row_); }
  bool summary_by_default() const { return summary_by_default_; }
  const std::vector<std::string>& summary_columns() const { return summary_columns_; }
  Eigen::VectorXd SummaryRow(double t, const Eigen::VectorXd& y) const { return summary_row_(t, y); }

 protected:
  Problem(std::string model, std::vector<std::string> state_names, double t0, double t_final,
          double output_dt)
      : model_(std::move(model)), state_names_(std::move(state_names)),
        t0_(t0), t_final_(t_final), output_dt_(output_dt) {}

 private:
  std::string model_;
  std::vector<std::string> state_names_;
  double t0_, t_final_, output_dt_;
  std::vector<std::string> summary_columns_;
  SummaryFn summary_row_;
  bool summary_by_default_ = false;
};

// Throws InputError unless the factory's system fits the spec: `fixed_dim` (N, or
// kDynamic), the system's dim() and the initial state's size all equal the number of
// state names.
void CheckSystemDimension(const ProblemSpec& spec, int fixed_dim, int system_dim);

// The one implementation of Problem, for a system of dimension N.
template <int N>
class TypedProblem final : public Problem {
 public:
  using State = Vector<N>;
  using ExactFn = std::function<State(double)>;
  TypedProblem(std::string model, std::vector<std::string> state_names,
               std::shared_ptr<const OdeSystem<N>> system, const State& y0, double t0,
               double t_final, double output_dt, ExactFn exact = {})
      : Problem(std::move(model), std::move(state_names), t0, t_final, output_dt),
        system_(std::move(system)), y0_(y0), exact_(std::move(exact)) {}
  // The factory's constructor (ModelInfo::build): model name, state names (declared
  // once, in ModelInfo::state_names), initial state and time span from the resolved
  // spec; a system of another dimension is refused in one line before any use.
  //   return std::make_unique<TypedProblem<3>>(spec, system, exact);
  TypedProblem(const ProblemSpec& spec, std::shared_ptr<const OdeSystem<N>> system,
               ExactFn exact = {})
      : Problem(spec.model, spec.state_names, spec.t0, spec.t_final, spec.output_dt),
        system_(std::move(system)), y0_(Checked(spec, system_.get())), exact_(std::move(exact)) {}

  const OdeSystem<N>& system() const { return *system_; }
  std::shared_ptr<const OdeSystem<N>> shared_system() const { return system_; }
  const State& y0() const { return y0_; }

  Eigen::VectorXd initial_state() const override { return y0_; }
  Eigen::VectorXd Rhs(double t, const Eigen::VectorXd& y) const override {
    State f = State::Zero(dim());
    system_->Evaluate(t, State(y), ComponentSet::All(dim()), f);
    return f;
  }
  Eigen::MatrixXd Jacobian(double t, const Eigen::VectorXd& y) const override {
    Matrix<N> j = Matrix<N>::Zero(dim(), dim());
    system_->EvaluateJacobian(t, State(y), j);
    return j;
  }
  std::string CheckState(double t, const Eigen::VectorXd& y) const override {
    return system_->CheckState(t, State(y));
  }
  std::optional<Eigen::VectorXd> Exact(double t) const override {
    if (!exact_) return std::nullopt;
    return Eigen::VectorXd(exact_(t));
  }
  std::unique_ptr<PreparedRun> Prepare(const IntegratorOptions& options,
                                       const Partition& partition) const override;
  std::vector<std::string> additive_split_names() const override {
    return AdditiveSplitNames(*system_);
  }
  std::optional<SplitValues> EvaluateSplit(const std::string& name, double t,
                                           const Eigen::VectorXd& y) const override {
    const AdditiveSplit<N>* split = FindAdditiveSplit(*system_, name);
    if (split == nullptr) return std::nullopt;
    State fs = State::Zero(dim()), ff = State::Zero(dim());
    split->Slow(t, State(y), fs);
    split->Fast(t, State(y), ff);
    SplitValues v{fs, ff, std::nullopt};
    if (split->has_fast_jacobian()) {
      Matrix<N> j = Matrix<N>::Zero(dim(), dim());
      split->FastJacobian(t, State(y), j);
      v.fast_jacobian = Eigen::MatrixXd(j);
    }
    return v;
  }
  std::string CheckSplitAt(const std::string& name, double t,
                           const Eigen::VectorXd& y) const override {
    const AdditiveSplit<N>* split = FindAdditiveSplit(*system_, name);
    if (split == nullptr) return "split:" + name + ": the model has no such additive split";
    return CheckAdditiveSplitAt<N>(*system_, *split, t, State(y));
  }
  std::shared_ptr<const OdeSystem<kDynamic>> DynamicSystem() const override;

 private:
  static State Checked(const ProblemSpec& spec, const OdeSystem<N>* system) {
    CheckSystemDimension(spec, N, system ? system->dim() : -1);
    return State(spec.y0);
  }
  std::shared_ptr<const OdeSystem<N>> system_;
  State y0_;
  ExactFn exact_;
};

// A fixed-size model of a dimension without integrators of its own, seen as a
// kDynamic system: each call copies into fixed-size vectors on the stack, so nothing
// is allocated per call.
template <int N>
class DynamicSystemView final : public OdeSystem<kDynamic> {
 public:
  explicit DynamicSystemView(std::shared_ptr<const OdeSystem<N>> system)
      : system_(std::move(system)),
        explicit_part_(system_->imex_explicit_part() ? std::optional<ExplicitPartView>(
                                                           *system_->imex_explicit_part())
                                                     : std::nullopt) {
    for (const AdditiveSplit<N>* s : system_->additive_splits())
      if (s != nullptr) splits_.push_back(std::make_unique<SplitView>(*s));
  }
  int dim() const override { return N; }
  void Evaluate(double t, const State& y, const ComponentSet& which, State& dydt) const override {
    Vector<N> out = dydt;  // entries outside `which` stay as they are
    system_->Evaluate(t, Vector<N>(y), which, out);
    dydt = out;
  }
  void EvaluateJacobian(double t, const State& y, Jacobian& jac) const override {
    Matrix<N> j;
    system_->EvaluateJacobian(t, Vector<N>(y), j);
    jac = j;
  }
  bool EvaluateJacobianBlock(double t, const State& y, const ComponentSet& block,
                             Eigen::MatrixXd& jac) const override {
    return system_->EvaluateJacobianBlock(t, Vector<N>(y), block, jac);
  }
  bool JacobianBlockIsConstant(const ComponentSet& block) const override {
    return system_->JacobianBlockIsConstant(block);
  }
  Eigen::Matrix<bool, kDynamic, kDynamic> JacobianPattern() const override {
    return system_->JacobianPattern();
  }
  const ImexExplicitPart<kDynamic>* imex_explicit_part() const override {
    return explicit_part_ ? &*explicit_part_ : nullptr;
  }
  std::string CheckState(double t, const State& y) const override {
    return system_->CheckState(t, Vector<N>(y));
  }
  std::vector<const AdditiveSplit<kDynamic>*> additive_splits() const override {
    std::vector<const AdditiveSplit<kDynamic>*> v;
    for (const auto& s : splits_) v.push_back(s.get());
    return v;
  }
  // The model's held-slow evaluator (SPEC 1.5), seen through the same stack copies.
  std::unique_ptr<HeldSlowEvaluator<kDynamic>> MakeHeldSlowEvaluator(
      const ComponentSet& held) const override {
    auto inner = system_->MakeHeldSlowEvaluator(held);
    if (!inner) return nullptr;
    return std::make_unique<HeldView>(std::move(inner));
  }

 private:
  class HeldView final : public HeldSlowEvaluator<kDynamic> {
   public:
    explicit HeldView(std::unique_ptr<HeldSlowEvaluator<N>> inner) : inner_(std::move(inner)) {}
    void Hold(double t, const Eigen::VectorXd& y) override { inner_->Hold(t, Vector<N>(y)); }
    void Evaluate(double t, const Eigen::VectorXd& y, const ComponentSet& which,
                  Eigen::VectorXd& dydt) const override {
      Vector<N> out = dydt;  // entries outside `which` stay as they are
      inner_->Evaluate(t, Vector<N>(y), which, out);
      dydt = out;
    }

   private:
    std::unique_ptr<HeldSlowEvaluator<N>> inner_;
  };
  class ExplicitPartView final : public ImexExplicitPart<kDynamic> {
   public:
    explicit ExplicitPartView(const ImexExplicitPart<N>& part) : part_(part) {}
    ComponentSet components() const override { return part_.components(); }
    void Evaluate(double t, const Eigen::VectorXd& y, Eigen::VectorXd& g) const override {
      Vector<N> out;
      part_.Evaluate(t, Vector<N>(y), out);
      g = out;
    }
    void Jacobian(double t, const Eigen::VectorXd& y, Eigen::MatrixXd& jac) const override {
      Matrix<N> j;
      part_.Jacobian(t, Vector<N>(y), j);
      jac = j;
    }

   private:
    const ImexExplicitPart<N>& part_;
  };
  // An additive split seen through stack copies, as the system.
  class SplitView final : public AdditiveSplit<kDynamic> {
   public:
    explicit SplitView(const AdditiveSplit<N>& split) : split_(split) {}
    std::string name() const override { return split_.name(); }
    std::string description() const override { return split_.description(); }
    void Slow(double t, const Eigen::VectorXd& y, Eigen::VectorXd& fs) const override {
      Vector<N> out = fs;
      split_.Slow(t, Vector<N>(y), out);
      fs = out;
    }
    void Fast(double t, const Eigen::VectorXd& y, Eigen::VectorXd& ff) const override {
      Vector<N> out = ff;
      split_.Fast(t, Vector<N>(y), out);
      ff = out;
    }
    bool has_fast_jacobian() const override { return split_.has_fast_jacobian(); }
    void FastJacobian(double t, const Eigen::VectorXd& y, Eigen::MatrixXd& jac) const override {
      Matrix<N> j;
      split_.FastJacobian(t, Vector<N>(y), j);
      jac = j;
    }
    bool has_sparse_fast_jacobian() const override { return split_.has_sparse_fast_jacobian(); }
    SparsityPattern FastJacobianSparsity() const override { return split_.FastJacobianSparsity(); }
    void FastJacobianValues(double t, const Eigen::VectorXd& y, double* values) const override {
      split_.FastJacobianValues(t, Vector<N>(y), values);
    }
    bool has_sparse_slow_jacobian() const override { return split_.has_sparse_slow_jacobian(); }
    SparsityPattern SlowJacobianSparsity() const override { return split_.SlowJacobianSparsity(); }
    void SlowJacobianValues(double t, const Eigen::VectorXd& y, double* values) const override {
      split_.SlowJacobianValues(t, Vector<N>(y), values);
    }

   private:
    const AdditiveSplit<N>& split_;
  };
  std::shared_ptr<const OdeSystem<N>> system_;
  std::optional<ExplicitPartView> explicit_part_;
  std::vector<std::unique_ptr<SplitView>> splits_;
};

// An integrator prepared for one problem: runs it over output grids, recording the
// states straight into the result's matrix (rows for the grid, cut to the rows reached).
template <int N>
class TypedPreparedRun final : public PreparedRun {
 public:
  TypedPreparedRun(std::shared_ptr<const OdeSystem<N>> system, Vector<N> y0,
                   const IntegratorOptions& options, const Partition& partition)
      : system_(std::move(system)), y0_(std::move(y0)),
        integrator_(MakeIntegrator<N>(options, *system_, partition)) {}

  std::optional<double> macro_step() const override { return integrator_->macro_step(); }

  RunResult Run(const OutputGrid& grid, bool record) override {
    RunResult result;
    result.integrator = integrator_->name();
    const auto n = static_cast<Eigen::Index>(y0_.size());
    result.y.resize(record ? static_cast<Eigen::Index>(grid.size()) : 1, n);
    Eigen::Index rows = 0;
    if (record) result.t.reserve(static_cast<size_t>(grid.size()));
    IntegrateOnGrid<N>(*integrator_, y0_, grid, [&](double t, const Vector<N>& y) {
      if (!record) return;
      result.t.push_back(t);
      result.y.row(rows++) = y.transpose();
    });
    if (!record) {  // keep the last reached point
      result.t.push_back(integrator_->t());
      result.y.row(rows++) = integrator_->y().transpose();
    }
    result.y.conservativeResize(rows, n);
    result.status = integrator_->status();
    result.stats = integrator_->stats();
    return result;
  }

 private:
  std::shared_ptr<const OdeSystem<N>> system_;
  Vector<N> y0_;
  std::unique_ptr<Integrator<N>> integrator_;
};

template <int N>
std::unique_ptr<PreparedRun> TypedProblem<N>::Prepare(const IntegratorOptions& options,
                                                      const Partition& partition) const {
  if constexpr (kHasIntegrators<N>) {
    return std::make_unique<TypedPreparedRun<N>>(system_, y0_, options, partition);
  } else {
    return std::make_unique<TypedPreparedRun<kDynamic>>(
        std::make_shared<const DynamicSystemView<N>>(system_), Eigen::VectorXd(y0_), options,
        partition);
  }
}

template <int N>
std::shared_ptr<const OdeSystem<kDynamic>> TypedProblem<N>::DynamicSystem() const {
  if constexpr (N == kDynamic) return system_;
  else return std::make_shared<const DynamicSystemView<N>>(system_);
}

// The typed view of a problem, or nullptr when its dimension is not N.
template <int N>
const TypedProblem<N>* AsTyped(const Problem& p) {
  return dynamic_cast<const TypedProblem<N>*>(&p);
}

}  // namespace quadmr
