// Peers on the same RHS: Boost.Odeint (Boost 1.74, Debian's libboost-dev).
//
//   BM_Peer/odeint_rk4_h0.001     runge_kutta4, integrate_n_steps, 5000 steps of 0.001
//   BM_Peer/odeint_dopri5_1e-8    runge_kutta_dopri5 in make_controlled(1e-8, 1e-8),
//                                 integrate_adaptive over [0, 5] from dt = 1e-3
// The state is the same fixed-size Eigen vector our integrators use, with odeint's
// vector_space_algebra (whole-vector Eigen expressions) and its Eigen support
// (external/eigen: element-wise abs and division, the inf norm) for the error check,
// and the system calls the model through the same OdeSystem::Evaluate our integrators
// call: no copy and the same virtual call per evaluation, so the two differ only in
// the stepping code.  The *_array variants run odeint's default range_algebra on
// std::array<double, 12>, as odeint's own examples do; there the system copies the
// state into an Eigen vector and the derivative back (two 96-byte copies per
// evaluation), which is what such a user pays with this model.
//
// Counters as for our runs (rhs_evals counted by the system functor), and for dopri5
// global_error: the same metric as BM_Run, on the 0.01 mesh, from odeint's dense-output
// dopri5 at the same tolerances (integrate_times; it takes the steps of the controlled
// stepper, interpolating at the mesh points).  scipy's solve_ivp is matched to this error
// by bench/peers/scipy_peer.py.

// odeint copies its steppers by value (make_controlled, make_dense_output), and with
// them their fixed-size Eigen scratch vectors, which Eigen leaves uninitialised by
// design until the first step writes them; GCC then warns that uninitialised storage
// is copied.  Nothing reads it before it is written, so the warning is off for this
// file only (it is a middle-end warning: the pragma must precede every include).
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"

#include <boost/numeric/odeint.hpp>
#include <boost/numeric/odeint/external/eigen/eigen_algebra.hpp>

#include <array>
#include <mutex>

#include "bench/bench_common.h"

namespace quadmr::bench {

namespace odeint = boost::numeric::odeint;

namespace {

constexpr double kRk4Step = 0.001;
constexpr double kTolerance = 1e-8;
constexpr double kInitialDt = 1e-3;
using ArrayState = std::array<double, kDim>;

// y' = f(t, y) as odeint calls it, f(x, dxdt, t); counts evaluations.
struct EigenSystem {
  const OdeSystem<kDim>* system;
  std::int64_t* evals;
  void operator()(const State& x, State& dxdt, double t) const {
    system->Evaluate(t, x, AllComponents(kDim), dxdt);
    ++*evals;
  }
};

struct ArraySystem {
  const OdeSystem<kDim>* system;
  std::int64_t* evals;
  void operator()(const ArrayState& x, ArrayState& dxdt, double t) const {
    const State y = Eigen::Map<const State>(x.data());
    State f;
    system->Evaluate(t, y, AllComponents(kDim), f);
    Eigen::Map<State>(dxdt.data()) = f;
    ++*evals;
  }
};

using EigenRk4 = odeint::runge_kutta4<State, double, State, double, odeint::vector_space_algebra>;
using EigenDopri5 =
    odeint::runge_kutta_dopri5<State, double, State, double, odeint::vector_space_algebra>;
using ArrayRk4 = odeint::runge_kutta4<ArrayState>;
using ArrayDopri5 = odeint::runge_kutta_dopri5<ArrayState>;

template <class S>
S InitialState();
template <>
State InitialState<State>() { return Quadrotor().y0; }
template <>
ArrayState InitialState<ArrayState>() {
  ArrayState x{};
  Eigen::Map<State>(x.data()) = Quadrotor().y0;
  return x;
}

template <class Stepper, class System>
void Rk4Benchmark(benchmark::State& state) {
  const QuadrotorCase& q = Quadrotor();
  std::int64_t evals = 0;
  const System system{&q.system(), &evals};
  Stepper stepper;
  const auto steps = static_cast<std::size_t>(std::llround((q.t_final - q.t0) / kRk4Step));
  using S = typename Stepper::state_type;
  S x = InitialState<S>();
  for (auto _ : state) {
    x = InitialState<S>();
    evals = 0;
    odeint::integrate_n_steps(stepper, system, x, q.t0, kRk4Step, steps);
    benchmark::DoNotOptimize(x);
  }
  SetPeerCounters(state, evals, static_cast<std::int64_t>(steps));
}

// The dopri5 run's global error on the 0.01 mesh (dense output, same tolerances).
template <class Dopri5, class System>
double Dopri5GlobalError() {
  using S = typename Dopri5::state_type;
  const QuadrotorCase& q = Quadrotor();
  const double dt = ErrorMeshStep(std::nullopt);
  const auto rows = static_cast<Eigen::Index>(std::llround((q.t_final - q.t0) / dt)) + 1;
  std::vector<double> times;
  for (Eigen::Index k = 0; k < rows; ++k)
    times.push_back(k + 1 == rows ? q.t_final : q.t0 + static_cast<double>(k) * dt);
  Eigen::MatrixXd y(rows, kDim);
  Eigen::Index row = 0;
  std::int64_t evals = 0;
  S x = InitialState<S>();
  odeint::integrate_times(odeint::make_dense_output(kTolerance, kTolerance, Dopri5()),
                          System{&q.system(), &evals}, x, times.begin(), times.end(),
                          kInitialDt, [&](const S& xk, double) {
                            for (int i = 0; i < kDim; ++i) y(row, i) = xk[i];
                            ++row;
                          });
  return GlobalErrorOnMesh(y, dt);
}

template <class Dopri5, class System>
void Dopri5Benchmark(benchmark::State& state) {
  static std::once_flag once;
  static double error = 0.0;
  std::call_once(once, [] { error = Dopri5GlobalError<Dopri5, System>(); });
  using S = typename Dopri5::state_type;
  const QuadrotorCase& q = Quadrotor();
  std::int64_t evals = 0;
  std::size_t steps = 0;
  const System system{&q.system(), &evals};
  auto stepper = odeint::make_controlled(kTolerance, kTolerance, Dopri5());
  S x = InitialState<S>();
  for (auto _ : state) {
    x = InitialState<S>();
    evals = 0;
    stepper.reset();  // forget the FSAL derivative of the last run
    steps = odeint::integrate_adaptive(stepper, system, x, q.t0, q.t_final, kInitialDt);
    benchmark::DoNotOptimize(x);
  }
  SetPeerCounters(state, evals, static_cast<std::int64_t>(steps));
  state.counters["global_error"] = error;
}

}  // namespace

void RegisterOdeintBenchmarks() {
  Register("BM_Peer/odeint_rk4_h0.001", Rk4Benchmark<EigenRk4, EigenSystem>);
  Register("BM_Peer/odeint_dopri5_1e-8",
                               Dopri5Benchmark<EigenDopri5, EigenSystem>);
  Register("BM_Peer/odeint_rk4_array_h0.001",
                               Rk4Benchmark<ArrayRk4, ArraySystem>);
  Register("BM_Peer/odeint_dopri5_array_1e-8",
                               Dopri5Benchmark<ArrayDopri5, ArraySystem>);
}

}  // namespace quadmr::bench
