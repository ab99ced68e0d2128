// Vector maths for the swarm's batched path (issue 24; bench/README.md, "Vector maths
// for the batched swarm"):
//
//   BM_VectorMath/<library>/sincos   sin and cos of 4096 angles in [-1.6, 1.6]: time per
//   BM_VectorMath/<library>/tanh     element (time_per_element), and the worst error in
//                                    ULP against long double (max_ulp); tanh on [-4.8, 4.8]
//     libraries: libm (scalar std::sin, std::cos, std::tanh), highway (Highway 1.0
//     contrib/math, dispatched at run time), sleef_u10 / sleef_u35 (SLEEF 3.5 at 1.0 and
//     3.5 ULP) and libmvec (glibc), each at avx2 and avx512 where the CPU has them.
//
// and the measured pieces of the RHS lower bound (SwarmRhsBound, vector_math.h).

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "bench/vector_math_bench.cc"
#include <hwy/foreach_target.h>  // NOLINT: re-includes this file once per target

#include <hwy/highway.h>
#include <hwy/contrib/math/math-inl.h>

HWY_BEFORE_NAMESPACE();
namespace quadmr::bench {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;
using D = hn::CappedTag<double, 8>;

void HwySinCos(const double* x, double* s, double* c, std::size_t n) {
  const D d;
  for (std::size_t i = 0; i + hn::Lanes(d) <= n; i += hn::Lanes(d)) {
    const auto v = hn::LoadU(d, x + i);
    hn::StoreU(hn::Sin(d, v), d, s + i);
    hn::StoreU(hn::Cos(d, v), d, c + i);
  }
}
void HwyTanh(const double* x, double* t, std::size_t n) {
  const D d;
  for (std::size_t i = 0; i + hn::Lanes(d) <= n; i += hn::Lanes(d))
    hn::StoreU(hn::Tanh(d, hn::LoadU(d, x + i)), d, t + i);
}
// `reps` rounds of x /= 1.0000001 on n doubles, 4 independent vectors at a time: the
// division's throughput.
void HwyDivide(double* x, std::size_t n, int reps) {
  const D d;
  const std::size_t L = hn::Lanes(d);
  const auto q = hn::Set(d, 1.0000001);
  for (std::size_t i = 0; i + 4 * L <= n; i += 4 * L) {
    auto a = hn::LoadU(d, x + i), b = hn::LoadU(d, x + i + L), c = hn::LoadU(d, x + i + 2 * L),
         e = hn::LoadU(d, x + i + 3 * L);
    for (int r = 0; r < reps; ++r) a = a / q, b = b / q, c = c / q, e = e / q;
    hn::StoreU(a, d, x + i), hn::StoreU(b, d, x + i + L), hn::StoreU(c, d, x + i + 2 * L);
    hn::StoreU(e, d, x + i + 3 * L);
  }
}
// The same with x = x * a + b (one fused multiply-add, two flops), 8 independent vectors.
void HwyMulAdd(double* x, std::size_t n, int reps) {
  const D d;
  const std::size_t L = hn::Lanes(d);
  const auto m = hn::Set(d, 0.9999999), p = hn::Set(d, 1e-9);
  for (std::size_t i = 0; i + 8 * L <= n; i += 8 * L) {
    hn::Vec<D> v[8];
    for (int k = 0; k < 8; ++k) v[k] = hn::LoadU(d, x + i + k * L);
    for (int r = 0; r < reps; ++r)
      for (int k = 0; k < 8; ++k) v[k] = hn::MulAdd(v[k], m, p);
    for (int k = 0; k < 8; ++k) hn::StoreU(v[k], d, x + i + k * L);
  }
}
std::int64_t Target() { return HWY_TARGET; }
}  // namespace HWY_NAMESPACE
}  // namespace quadmr::bench
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
#include <fmt/format.h>

#include <cmath>
#include <functional>
#include <vector>

#include "bench/bench_common.h"
#include "bench/vector_math.h"
#include "bench/vector_math_isa.h"

namespace quadmr::bench {
HWY_EXPORT(HwySinCos);
HWY_EXPORT(HwyTanh);
HWY_EXPORT(HwyDivide);
HWY_EXPORT(HwyMulAdd);
HWY_EXPORT(Target);

namespace {
constexpr std::size_t kElements = 4096;

struct Inputs {
  std::vector<double> angle, arg;
  Inputs() : angle(kElements), arg(kElements) {
    for (std::size_t i = 0; i < kElements; ++i) {
      angle[i] = -1.6 + 3.2 * static_cast<double>((i * 2654435761u) % kElements) / kElements;
      arg[i] = 3.0 * angle[i];
    }
  }
};
const Inputs& TheInputs() {
  static const Inputs in;
  return in;
}

double Ulp(double got, long double want) {
  const double w = static_cast<double>(want);
  const double ulp = std::nextafter(std::abs(w), INFINITY) - std::abs(w);
  return static_cast<double>(std::abs(static_cast<long double>(got) - want)) / ulp;
}

using SinCosFn = std::function<void(const double*, double*, double*, std::size_t)>;
using TanhFn = std::function<void(const double*, double*, std::size_t)>;

struct Library {
  std::string name;
  bool available;
  SinCosFn sincos;
  TanhFn tanh;
};

std::vector<Library> Libraries() {
  const bool avx2 = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  const bool avx512 = __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq");
  std::vector<Library> v;
  v.push_back({"libm", true,
               [](const double* x, double* s, double* c, std::size_t n) {
                 for (std::size_t i = 0; i < n; ++i) s[i] = std::sin(x[i]), c[i] = std::cos(x[i]);
               },
               [](const double* x, double* t, std::size_t n) {
                 for (std::size_t i = 0; i < n; ++i) t[i] = std::tanh(x[i]);
               }});
  // Dispatched at each call: a pointer taken before the first dispatch is Highway's
  // choosing trampoline, not the chosen target's function.
  v.push_back({"highway", true,
               [](const double* x, double* s, double* c, std::size_t n) {
                 HWY_DYNAMIC_DISPATCH(HwySinCos)(x, s, c, n);
               },
               [](const double* x, double* t, std::size_t n) { HWY_DYNAMIC_DISPATCH(HwyTanh)(x, t, n); }});
  for (bool u10 : {true, false}) {
    const std::string tag = u10 ? "sleef_u10" : "sleef_u35";
    v.push_back({tag + "/avx2", avx2,
                 [u10](const double* x, double* s, double* c, std::size_t n) { isa::SleefSinCos4(x, s, c, n, u10); },
                 [u10](const double* x, double* t, std::size_t n) { isa::SleefTanh4(x, t, n, u10); }});
    v.push_back({tag + "/avx512", avx512,
                 [u10](const double* x, double* s, double* c, std::size_t n) { isa::SleefSinCos8(x, s, c, n, u10); },
                 [u10](const double* x, double* t, std::size_t n) { isa::SleefTanh8(x, t, n, u10); }});
  }
  v.push_back({"libmvec/avx2", avx2, isa::MvecSinCos4, isa::MvecTanh4});
  v.push_back({"libmvec/avx512", avx512, isa::MvecSinCos8, isa::MvecTanh8});
  return v;
}

void SinCosBenchmark(benchmark::State& state, const Library& lib) {
  const Inputs& in = TheInputs();
  std::vector<double> s(kElements), c(kElements);
  for (auto _ : state) {
    lib.sincos(in.angle.data(), s.data(), c.data(), kElements);
    benchmark::DoNotOptimize(s.data());
    benchmark::DoNotOptimize(c.data());
    benchmark::ClobberMemory();
  }
  double worst = 0.0;
  for (std::size_t i = 0; i < kElements; ++i)
    worst = std::max({worst, Ulp(s[i], sinl(in.angle[i])), Ulp(c[i], cosl(in.angle[i]))});
  state.counters["max_ulp"] = worst;
  SetTimePer(state, "time_per_element", kElements);
}

void TanhBenchmark(benchmark::State& state, const Library& lib) {
  const Inputs& in = TheInputs();
  std::vector<double> t(kElements);
  for (auto _ : state) {
    lib.tanh(in.arg.data(), t.data(), kElements);
    benchmark::DoNotOptimize(t.data());
    benchmark::ClobberMemory();
  }
  double worst = 0.0;
  for (std::size_t i = 0; i < kElements; ++i) worst = std::max(worst, Ulp(t[i], tanhl(in.arg[i])));
  state.counters["max_ulp"] = worst;
  SetTimePer(state, "time_per_element", kElements);
}

// The fastest of `rounds` timings of fn, in thread CPU seconds.
double Fastest(const std::function<void()>& fn, int rounds) {
  double best = 1e30;
  for (int r = 0; r < rounds; ++r) {
    const double t0 = ThreadCpuSeconds();
    fn();
    best = std::min(best, ThreadCpuSeconds() - t0);
  }
  return best;
}
}  // namespace

const RhsBound& SwarmRhsBound() {
  static const RhsBound bound = [] {
    RhsBound b;
    const Inputs& in = TheInputs();
    std::vector<double> s(kElements), c(kElements), t(kElements), x(kElements, 1.0);
    const double n = static_cast<double>(kElements);
    b.sincos_ns = 1e9 * Fastest([&] { HWY_DYNAMIC_DISPATCH(HwySinCos)(in.angle.data(), s.data(), c.data(), kElements); }, 200) / n;
    b.tanh_ns = 1e9 * Fastest([&] { HWY_DYNAMIC_DISPATCH(HwyTanh)(in.arg.data(), t.data(), kElements); }, 200) / n;
    constexpr int kReps = 16;
    b.div_ns = 1e9 * Fastest([&] { HWY_DYNAMIC_DISPATCH(HwyDivide)(x.data(), kElements, kReps); }, 100) / (n * kReps);
    b.flop_ns = 1e9 * Fastest([&] { HWY_DYNAMIC_DISPATCH(HwyMulAdd)(x.data(), kElements, kReps); }, 100) /
                (2.0 * n * kReps);
    b.math_ns = 3.0 * b.sincos_ns + 2.0 * b.tanh_ns;
    b.total_ns = b.math_ns + kSwarmRhsDivisions * b.div_ns + kSwarmRhsOtherFlops * b.flop_ns;
    b.target = hwy::TargetName(HWY_DYNAMIC_DISPATCH(Target)());
    return b;
  }();
  return bound;
}

void RegisterVectorMathBenchmarks() {
  for (const Library& lib : Libraries()) {
    if (!lib.available) continue;
    Register(fmt::format("BM_VectorMath/{}/sincos", lib.name),
             [lib](benchmark::State& s) { SinCosBenchmark(s, lib); });
    Register(fmt::format("BM_VectorMath/{}/tanh", lib.name),
             [lib](benchmark::State& s) { TanhBenchmark(s, lib); });
  }
}

}  // namespace quadmr::bench
#endif  // HWY_ONCE
