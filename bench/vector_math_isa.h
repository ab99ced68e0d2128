#pragma once
// SLEEF and libmvec kernels over arrays (n a multiple of 8), compiled for AVX2 /
// AVX-512 in vector_math_isa.cc: call the *4 ones only where the CPU has AVX2 and FMA,
// the *8 ones where it has AVX-512F.
#include <cstddef>

namespace quadmr::bench::isa {
void SleefSinCos4(const double* x, double* s, double* c, std::size_t n, bool u10);
void SleefTanh4(const double* x, double* t, std::size_t n, bool u10);
void SleefSinCos8(const double* x, double* s, double* c, std::size_t n, bool u10);
void SleefTanh8(const double* x, double* t, std::size_t n, bool u10);
void MvecSinCos4(const double* x, double* s, double* c, std::size_t n);
void MvecTanh4(const double* x, double* t, std::size_t n);
void MvecSinCos8(const double* x, double* s, double* c, std::size_t n);
void MvecTanh8(const double* x, double* t, std::size_t n);
}  // namespace quadmr::bench::isa
