#pragma once
// The system side of odeint's system / stepper / loop separation: a model is a
// callable y' = f(t, y) whose components can be evaluated in groups, so that a
// multirate scheme pays only for the components it needs.

#include <Eigen/Core>
#include <bit>
#include <cmath>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace quadmr {

// Bit i set <=> state component i is requested, for the first 64 components of a
// model (a fixed-size model tests its components with `which & Bit(i)` on
// ComponentSet::low()).
using ComponentMask = std::uint64_t;

constexpr ComponentMask AllComponents(int dim) {
  return dim >= 64 ? ~ComponentMask{0} : ((ComponentMask{1} << dim) - 1u);
}
constexpr ComponentMask Bit(int i) { return ComponentMask{1} << i; }
constexpr int CountComponents(ComponentMask m) { return std::popcount(m); }

// A set of state components of a model of any dimension (a swarm has 160,000): the
// groups a partition makes and that an integrator asks a model to evaluate.  The
// first 64 components sit in one word and the rest in a vector that stays empty for
// small models, so a set of a 12-state model is a word, copied without allocating.
class ComponentSet {
 public:
  ComponentSet() = default;
  // The components whose bits are set in `low` (the first 64).
  ComponentSet(ComponentMask low) : low_(low) {}  // NOLINT: implicit by design
  static ComponentSet All(int dim);
  static ComponentSet Range(int first, int count);  // first .. first + count - 1

  bool has(int i) const {
    return i < 64 ? ((low_ >> i) & 1u) != 0 : HasHigh(i);
  }
  void insert(int i);
  int count() const;
  bool empty() const { return count() == 0; }
  // The components of 0 .. dim-1 not in this set.
  ComponentSet Complement(int dim) const;
  // Components first .. first + n - 1 (n <= 64) as a mask, bit k = component first + k:
  // how a model made of blocks (the swarm's vehicles) reads one block's request.
  ComponentMask Block(int first, int n) const;
  // The first 64 components as a mask.
  ComponentMask low() const { return low_; }

  friend ComponentSet operator|(const ComponentSet& a, const ComponentSet& b);
  friend ComponentSet operator&(const ComponentSet& a, const ComponentSet& b);
  friend bool operator==(const ComponentSet& a, const ComponentSet& b);

 private:
  bool HasHigh(int i) const {
    const auto w = static_cast<size_t>(i / 64 - 1);
    return w < high_.size() && ((high_[w] >> (i % 64)) & 1u) != 0;
  }
  void Trim();  // drops trailing zero words, so equal sets compare equal

  std::uint64_t low_ = 0;
  std::vector<std::uint64_t> high_;  // word w holds components 64 (w + 1) ...
};

// Models and integrators are templates on the state dimension N: fixed for the sizes
// with a fast path (methods/integrator_registry.h), kDynamic for any other, at run time.
inline constexpr int kDynamic = Eigen::Dynamic;

template <int N>
using Vector = Eigen::Matrix<double, N, 1>;
template <int N>
using Matrix = Eigen::Matrix<double, N, N>;

// The structural non-zeros of an n x n Jacobian in compressed sparse column form (the
// form SUNDIALS' CSC SUNSparseMatrix and KLU take): the rows of column j are
// row_index[col_start[j]] ... row_index[col_start[j + 1] - 1], increasing.  Entry k
// of a values array belongs to slot k of the pattern, so a model of any dimension (a
// swarm of 160,000 states) hands over its Jacobian as nnz values, never as n x n.
struct SparsityPattern {
  int n = 0;
  std::vector<int> col_start{0};  // n + 1 entries
  std::vector<int> row_index;     // nnz entries

  int nnz() const { return static_cast<int>(row_index.size()); }
  // Every entry of an n x n matrix (the default of a model without a sparse pattern).
  static SparsityPattern Dense(int n);
  // The true entries of a dense boolean pattern.
  static SparsityPattern FromDense(const Eigen::Matrix<bool, Eigen::Dynamic, Eigen::Dynamic>& p);
  // The slot of entry (i, j), or -1 when it is not structural (binary search in column j).
  int Find(int i, int j) const;
  // The same pattern with every diagonal entry present (an iteration matrix I - gamma J
  // needs them), and for each slot of this pattern its slot in the result.
  SparsityPattern WithDiagonal(std::vector<int>* slot_map = nullptr) const;
  // Throws std::logic_error unless the arrays describe a valid n x n CSC pattern.
  void Validate() const;
};

// Capability of a model: an additive split of its slow right-hand side into a
// non-stiff explicit term fSE and the rest, for IMEX multirate couplings (SUNDIALS
// MRIStep's fse/fsi, as ark_kpr_mri.c splits kpr).  A model without one leaves fSE = 0.
template <int N>
class ImexExplicitPart {
 public:
  virtual ~ImexExplicitPart() = default;
  // The components fSE writes (all others are zero); an integrator uses the split only
  // when all of them are slow.
  virtual ComponentSet components() const = 0;
  // fSE(t, y) into g (entries outside components() zero) and its Jacobian.
  virtual void Evaluate(double t, const Vector<N>& y, Vector<N>& g) const = 0;
  virtual void Jacobian(double t, const Vector<N>& y, Matrix<N>& jac) const = 0;
};

// Capability of a model (SPEC 1.5, "a group's evaluation costs what it computes"):
// evaluations over a stretch of calls in which some states, the held ones, stay fixed.
// Multirate Euler backward and forward keep the slow states at one value over their m
// fast substeps (yS(n), resp. yS(n+1)); forward's next slow call starts from the same
// value.  Such a scheme tells the evaluator once, by Hold, and evaluates through it;
// the evaluator computes at Hold what depends on the held states only (the quadrotor:
// the trigonometry of held angles, the thrust command, the tilt commands) and reuses
// it in every call.  mr-euler-interp does not use it: its slow value moves.
//
// Contract, for a model implementing it:
// - Evaluate(t, y, which, dydt) is bit for bit OdeSystem::Evaluate(t, y, which, dydt)
//   for every y whose held entries are bitwise those of the last Hold, and any t: a
//   held term that depends on t (a reference) is reused only when its inputs at t are
//   those it was computed from, else recomputed.  The same code computes each term
//   on both paths, so the equality is by construction (tests/models_test.cc checks it).
// - Hold and Evaluate allocate nothing; the evaluator is made once, when an integrator
//   is built, and belongs to that integrator (so two integrators on one model do not
//   share a cache, and the model itself stays const and stateless).
// - Calling Evaluate before the first Hold, or with held entries that differ from the
//   held ones, is a caller's error (methods/multirate_euler.h compares the held entries
//   bitwise and holds again when they changed).
// A model implements it when some of its terms depend on few states: the 12-state
// quadrotor (models/quadrotor.h) holds its angles' trigonometry, the thrust command and
// the tilt commands where their inputs are all held.  A model with rotor dynamics would
// hold, for its `rotors` partition, the whole controller and mixer: the four rotor
// speed commands, leaving the fast call the four lags w_i' = (w_i,cmd - w_i) / tau_m.
template <int N>
class HeldSlowEvaluator {
 public:
  using State = Vector<N>;
  virtual ~HeldSlowEvaluator() = default;
  // The held entries of y (the components MakeHeldSlowEvaluator was given) are the
  // held states from now on; t is the time of the next call.
  virtual void Hold(double t, const State& y) = 0;
  virtual void Evaluate(double t, const State& y, const ComponentSet& which,
                        State& dydt) const = 0;
};

template <int N>
class AdditiveSplit;  // core/additive_split.h

template <int N>
class OdeSystem {
 public:
  static constexpr int kDim = N;
  using State = Vector<N>;
  using Jacobian = Matrix<N>;

  virtual ~OdeSystem() = default;

  // The state dimension: N, or for a model of run-time size (N = kDynamic) its own,
  // which it must override.
  virtual int dim() const { return N; }

  // Writes dydt[i] for every i in `which` and leaves the other entries untouched;
  // each component is computed by the same code whatever else is requested, so a
  // split evaluation is bit-for-bit equal to the full one.
  virtual void Evaluate(double t, const State& y, const ComponentSet& which,
                        State& dydt) const = 0;

  // Analytic df/dy.
  virtual void EvaluateJacobian(double t, const State& y, Jacobian& jac) const = 0;

  // The block of df/dy on the components `block`, rows and columns alike, in increasing
  // component order, into `jac` (|block| x |block|, sized by the caller): J_FF, what
  // the exponential fast step of the mr-euler family needs (SPEC 2), without the rest
  // of the Jacobian.  Its values are EvaluateJacobian's, bit for bit.  Returns false
  // when the model does not offer the block (the default); the caller then evaluates the
  // whole Jacobian and reads the block out of it (CountingRhs::JacobianBlock,
  // methods/integrator.h).  A model offers it where the block costs much less than the
  // whole (quadrotor-rotors: its rotor speeds' block, the diagonal -1/tau_m).
  virtual bool EvaluateJacobianBlock(double /*t*/, const State& /*y*/, const ComponentSet& /*block*/,
                                     Eigen::MatrixXd& /*jac*/) const {
    return false;
  }
  // True when the block EvaluateJacobianBlock offers on `block` is the same matrix at
  // every (t, y): a group linear in its own states with constant coefficients (the rotor
  // lags of quadrotor-rotors, -1/tau_m).  A caller that needs the block at every step
  // (the exponential fast step's J_FF) may then evaluate it once per run.  Default: false.
  virtual bool JacobianBlockIsConstant(const ComponentSet& /*block*/) const { return false; }

  // Structural non-zeros of df/dy (true where an entry can be non-zero), as a dense
  // boolean matrix: for the small models only.  Default: dense.
  virtual Eigen::Matrix<bool, N, N> JacobianPattern() const {
    return Eigen::Matrix<bool, N, N>::Constant(dim(), dim(), true);
  }

  // --- The sparse Jacobian, at any dimension ---------------------------------------
  // True when the model writes its Jacobian into the slots of JacobianSparsity() with
  // EvaluateJacobianValues and never needs the dense n x n matrix (the swarm); the
  // small models keep the dense EvaluateJacobian and the defaults below.
  virtual bool has_sparse_jacobian() const { return false; }
  // The pattern of df/dy.  Default: the true entries of JacobianPattern().
  virtual SparsityPattern JacobianSparsity() const {
    return SparsityPattern::FromDense(JacobianPattern().template cast<bool>());
  }
  // values[k] = df_i/dy_j for slot k = (i, j) of JacobianSparsity(); values holds nnz
  // entries.  Default: the dense EvaluateJacobian gathered into the slots (small models).
  virtual void EvaluateJacobianValues(double t, const State& y, double* values) const;
  // The size b of the diagonal blocks a block-Jacobi preconditioner inverts (the
  // blocks (b k .. b k + b - 1)^2; b divides dim()): one vehicle of a swarm.
  // Default: the whole matrix, one block.
  virtual int jacobian_block_size() const { return dim(); }

  // The model's IMEX split, or nullptr when it has none (the default).
  virtual const ImexExplicitPart<N>* imex_explicit_part() const { return nullptr; }

  // The model's additive splits f = fS + fF over the whole state, each named
  // (core/additive_split.h; partition "split:NAME"), owned by the model.  Default: none.
  virtual std::vector<const AdditiveSplit<N>*> additive_splits() const { return {}; }

  // An evaluator for stretches of calls in which the components in `held` stay fixed
  // (HeldSlowEvaluator above), or nullptr when the model has nothing to reuse there
  // (the default: the scheme calls Evaluate, behaviour as without the hook).  Made once
  // when an integrator is built; it may allocate then, never in Hold or Evaluate.
  virtual std::unique_ptr<HeldSlowEvaluator<N>> MakeHeldSlowEvaluator(
      const ComponentSet& /*held*/) const {
    return nullptr;
  }

  // Empty when y is admissible; otherwise why the model cannot be evaluated there
  // (non-finite entry, singular attitude, blow-up).  Integrators stop on it.
  virtual std::string CheckState(double t, const State& y) const;
};

// Common admissibility test: every entry finite and below a blow-up bound.
template <int N>
std::string CheckFiniteAndBounded(const Vector<N>& y, double bound = 1e8);

template <int N>
void OdeSystem<N>::EvaluateJacobianValues(double t, const State& y, double* values) const {
  const SparsityPattern pattern = JacobianSparsity();
  Jacobian jac = Jacobian::Zero(dim(), dim());
  EvaluateJacobian(t, y, jac);
  for (int j = 0; j < pattern.n; ++j)
    for (int k = pattern.col_start[static_cast<size_t>(j)]; k < pattern.col_start[static_cast<size_t>(j) + 1]; ++k)
      values[k] = jac(pattern.row_index[static_cast<size_t>(k)], j);
}

template <int N>
std::string OdeSystem<N>::CheckState(double /*t*/, const State& y) const {
  return CheckFiniteAndBounded<N>(y);
}

template <int N>
std::string CheckFiniteAndBounded(const Vector<N>& y, double bound) {
  // Fast path, taken after every step: NaN fails the comparison.
  if ((y.array().abs() <= bound).all()) return {};
  for (Eigen::Index i = 0; i < y.size(); ++i) {
    if (!std::isfinite(y[i])) return "non-finite state component " + std::to_string(i);
    if (std::abs(y[i]) > bound)
      return "blow-up: |component " + std::to_string(i) + "| > " + std::to_string(bound);
  }
  return {};
}

}  // namespace quadmr
