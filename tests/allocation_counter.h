#pragma once
// Counts every global allocation of the test executable that includes this header, so a
// test can assert that stepping allocates nothing (SPEC 2).  Replaces the global
// operator new and delete: include it in one source file per executable only (each
// tests/*_test.cc is its own executable).

#include <atomic>
#include <cstdlib>
#include <new>

namespace {
std::atomic<long> g_allocations{0};
}
// GCC 12 sees malloc/free through the replaced operators and warns wrongly.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void* operator new(std::size_t n) {
  ++g_allocations;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
#pragma GCC diagnostic pop
