// Standalone probe, not part of the build (issue 24's single-vehicle item): the three
// angles' sin and cos, chained like the RHS bench, glibc's scalar sincos x3 against
// SLEEF 3.5 (libsleef-dev) 2-lane and 4-lane calls, and how often SLEEF's bits differ
// from glibc's.  -mavx2 only for the __m256d argument type of this probe (SLEEF
// dispatches at run time); the library itself is never built with it.
//   g++ -O3 -mavx2 -I/usr/include/x86_64-linux-gnu bench/probes/vector_sincos.cc -lsleef -lm
#include <immintrin.h>
#include <sleef.h>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <cstring>
static double Cpu() { timespec ts; clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts); return ts.tv_sec + 1e-9 * ts.tv_nsec; }
int main() {
  const int n = 20000000;
  double a[3] = {0.1, -0.2, 0.5}, carry = 0.0, s[4], c[4];
  double best[4] = {1e9, 1e9, 1e9, 1e9};
  double maxerr = 0;
  for (int rep = 0; rep < 5; ++rep) {
    // glibc scalar
    double t0 = Cpu();
    for (int i = 0; i < n; ++i) {
      for (int k = 0; k < 3; ++k) ::sincos(a[k] + 0.0 * carry, &s[k], &c[k]);
      carry = s[0] + c[1] + s[2];
      __asm__ volatile("" : : "x"(carry));
    }
    best[0] = std::fmin(best[0], (Cpu() - t0) / n * 1e9);
    // SLEEF 2-lane u10 (dispatch: sse2/sse4/avx2128), two calls
    t0 = Cpu();
    for (int i = 0; i < n; ++i) {
      __m128d x01 = _mm_set_pd(a[1] + 0.0 * carry, a[0] + 0.0 * carry);
      __m128d x2 = _mm_set_pd(0.0, a[2] + 0.0 * carry);
      Sleef___m128d_2 r01 = Sleef_sincosd2_u10(x01), r2 = Sleef_sincosd2_u10(x2);
      _mm_storeu_pd(s, r01.x); _mm_storeu_pd(c, r01.y); _mm_storeu_pd(s + 2, r2.x); _mm_storeu_pd(c + 2, r2.y);
      carry = s[0] + c[1] + s[2];
      __asm__ volatile("" : : "x"(carry));
    }
    best[1] = std::fmin(best[1], (Cpu() - t0) / n * 1e9);
    // SLEEF 4-lane u10 (runtime dispatch), one call; AVX types from a -mavx2 build
    t0 = Cpu();
    for (int i = 0; i < n; ++i) {
      __m256d x = _mm256_set_pd(0.0, a[2] + 0.0 * carry, a[1] + 0.0 * carry, a[0] + 0.0 * carry);
      Sleef___m256d_2 r = Sleef_sincosd4_u10(x);
      _mm256_storeu_pd(s, r.x); _mm256_storeu_pd(c, r.y);
      carry = s[0] + c[1] + s[2];
      __asm__ volatile("" : : "x"(carry));
    }
    best[2] = std::fmin(best[2], (Cpu() - t0) / n * 1e9);
    t0 = Cpu();
    for (int i = 0; i < n; ++i) {
      __m256d x = _mm256_set_pd(0.0, a[2] + 0.0 * carry, a[1] + 0.0 * carry, a[0] + 0.0 * carry);
      Sleef___m256d_2 r = Sleef_sincosd4_u35(x);
      _mm256_storeu_pd(s, r.x); _mm256_storeu_pd(c, r.y);
      carry = s[0] + c[1] + s[2];
      __asm__ volatile("" : : "x"(carry));
    }
    best[3] = std::fmin(best[3], (Cpu() - t0) / n * 1e9);
  }
  // bits against glibc over many angles
  long differ = 0, total = 0;
  for (int i = 0; i < 1000000; ++i) {
    double x = -1.5 + 3.0 * i / 1e6, gs, gc;
    ::sincos(x, &gs, &gc);
    Sleef___m256d_2 r = Sleef_sincosd4_u10(_mm256_set1_pd(x));
    double vs[4], vc[4]; _mm256_storeu_pd(vs, r.x); _mm256_storeu_pd(vc, r.y);
    differ += (vs[0] != gs) + (vc[0] != gc); total += 2;
    maxerr = std::fmax(maxerr, std::fmax(std::fabs(vs[0] - gs) / std::fmax(std::fabs(gs), 1e-300), std::fabs(vc[0] - gc) / std::fabs(gc)));
  }
  std::printf("ns per 3 sincos, chained: glibc %.2f  sleef d2 u10 x2 %.2f  sleef d4 u10 %.2f  d4 u35 %.2f\n", best[0], best[1], best[2], best[3]);
  std::printf("sleef d4 u10 vs glibc on [-1.5,1.5]: %ld of %ld results differ, max rel diff %.3g\n", differ, total, maxerr);
}
