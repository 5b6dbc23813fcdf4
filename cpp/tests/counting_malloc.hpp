// counting_malloc.hpp — counts every malloc of the test program, also those made inside shared
// libraries such as Pinocchio's (Eigen's dynamic matrices allocate with malloc, not operator
// new): g_mallocs. Not under AddressSanitizer, which owns malloc itself (there the operator new
// count of counting_new.hpp stays).
//
// It replaces the C allocation functions, so include it in exactly one translation unit of each
// test program.
#pragma once

#include <atomic>
#include <cstddef>

/// Number of malloc / calloc / realloc / posix_memalign / aligned_alloc calls so far.
inline std::atomic<long> g_mallocs{0};

#if !defined(__SANITIZE_ADDRESS__)
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);
void* malloc(std::size_t n) {
  ++g_mallocs;
  return __libc_malloc(n);
}
void* calloc(std::size_t k, std::size_t n) {
  ++g_mallocs;
  return __libc_calloc(k, n);
}
void* realloc(void* p, std::size_t n) {
  ++g_mallocs;
  return __libc_realloc(p, n);
}
int posix_memalign(void** p, std::size_t a, std::size_t n) {
  ++g_mallocs;
  *p = __libc_memalign(a, n);
  return *p ? 0 : 12;
}
void* aligned_alloc(std::size_t a, std::size_t n) {
  ++g_mallocs;
  return __libc_memalign(a, n);
}
}
#endif
