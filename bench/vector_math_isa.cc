// SLEEF 3.5 and glibc's libmvec for the vector-maths comparison of bench/README.md
// ("Vector maths for the batched swarm").  Their headers and calls need the vector
// types of AVX2 / AVX-512, so this one file is compiled with those instruction sets
// (bench/CMakeLists.txt) and every function here is called only after
// __builtin_cpu_supports says the CPU has them (vector_math_bench.cc).
#include <immintrin.h>
#include <sleef.h>

#include <cstddef>

#include "bench/vector_math_isa.h"

extern "C" {
// glibc libmvec, vector ABI names (x86_64 Vector Function ABI: 'd' AVX2, 'e' AVX-512).
__m256d _ZGVdN4v_sin(__m256d);
__m256d _ZGVdN4v_cos(__m256d);
__m256d _ZGVdN4v_tanh(__m256d);
__m512d _ZGVeN8v_sin(__m512d);
__m512d _ZGVeN8v_cos(__m512d);
__m512d _ZGVeN8v_tanh(__m512d);
}

namespace quadmr::bench::isa {

void SleefSinCos4(const double* x, double* s, double* c, std::size_t n, bool u10) {
  for (std::size_t i = 0; i + 4 <= n; i += 4) {
    const __m256d v = _mm256_loadu_pd(x + i);
    const Sleef___m256d_2 r = u10 ? Sleef_sincosd4_u10(v) : Sleef_sincosd4_u35(v);
    _mm256_storeu_pd(s + i, r.x);
    _mm256_storeu_pd(c + i, r.y);
  }
}
void SleefTanh4(const double* x, double* t, std::size_t n, bool u10) {
  for (std::size_t i = 0; i + 4 <= n; i += 4) {
    const __m256d v = _mm256_loadu_pd(x + i);
    _mm256_storeu_pd(t + i, u10 ? Sleef_tanhd4_u10(v) : Sleef_tanhd4_u35(v));
  }
}
void SleefSinCos8(const double* x, double* s, double* c, std::size_t n, bool u10) {
  for (std::size_t i = 0; i + 8 <= n; i += 8) {
    const __m512d v = _mm512_loadu_pd(x + i);
    const Sleef___m512d_2 r = u10 ? Sleef_sincosd8_u10(v) : Sleef_sincosd8_u35(v);
    _mm512_storeu_pd(s + i, r.x);
    _mm512_storeu_pd(c + i, r.y);
  }
}
void SleefTanh8(const double* x, double* t, std::size_t n, bool u10) {
  for (std::size_t i = 0; i + 8 <= n; i += 8) {
    const __m512d v = _mm512_loadu_pd(x + i);
    _mm512_storeu_pd(t + i, u10 ? Sleef_tanhd8_u10(v) : Sleef_tanhd8_u35(v));
  }
}
void MvecSinCos4(const double* x, double* s, double* c, std::size_t n) {
  for (std::size_t i = 0; i + 4 <= n; i += 4) {
    const __m256d v = _mm256_loadu_pd(x + i);
    _mm256_storeu_pd(s + i, _ZGVdN4v_sin(v));
    _mm256_storeu_pd(c + i, _ZGVdN4v_cos(v));
  }
}
void MvecTanh4(const double* x, double* t, std::size_t n) {
  for (std::size_t i = 0; i + 4 <= n; i += 4) _mm256_storeu_pd(t + i, _ZGVdN4v_tanh(_mm256_loadu_pd(x + i)));
}
void MvecSinCos8(const double* x, double* s, double* c, std::size_t n) {
  for (std::size_t i = 0; i + 8 <= n; i += 8) {
    const __m512d v = _mm512_loadu_pd(x + i);
    _mm512_storeu_pd(s + i, _ZGVeN8v_sin(v));
    _mm512_storeu_pd(c + i, _ZGVeN8v_cos(v));
  }
}
void MvecTanh8(const double* x, double* t, std::size_t n) {
  for (std::size_t i = 0; i + 8 <= n; i += 8) _mm512_storeu_pd(t + i, _ZGVeN8v_tanh(_mm512_loadu_pd(x + i)));
}

}  // namespace quadmr::bench::isa
