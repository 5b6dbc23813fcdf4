// no_alloc_region.hpp — the allocation guard of the allocation-free tests (test_core,
// test_n_joint): a region in which every heap allocation is counted, through both the counting
// global operator new (counting_new.hpp) and Eigen's run-time no-malloc guard.
//
// Include it FIRST in the test program (before doctest and any Eigen or armctl header): it
// defines eigen_assert, which Eigen reads when its headers are first included. The program must
// be built with EIGEN_RUNTIME_NO_MALLOC (cpp/tests/CMakeLists.txt: armctl_add_test(... NO_MALLOC)),
// under which an Eigen heap allocation while malloc is disallowed fails Eigen's eigen_assert.
// Release builds define NDEBUG, which would silence that assert, so eigen_assert is defined here
// to count failures instead (in every build type); a region then checks that the count did not
// move. Like counting_new.hpp, include it in exactly one translation unit of a program.
#pragma once

#ifndef EIGEN_RUNTIME_NO_MALLOC
#error "no_alloc_region.hpp needs EIGEN_RUNTIME_NO_MALLOC (armctl_add_test(... NO_MALLOC))"
#endif
#ifdef EIGEN_WORLD_VERSION
#error "include no_alloc_region.hpp before any Eigen header (it defines eigen_assert)"
#endif

#include <atomic>

/// Number of failed eigen_assert conditions so far (Eigen allocations the guard refused).
inline std::atomic<long> g_eigen_assert_failures{0};
#define eigen_assert(x)                  \
  do {                                   \
    if (!(x)) ++g_eigen_assert_failures; \
  } while (false)

#include <Eigen/Core>

#include "counting_new.hpp"

/// Heap use of a region (its lifetime): operator new calls plus Eigen allocations refused by its
/// no-malloc guard. Eigen allocation is disallowed from construction to destruction.
struct NoAllocRegion {
  long before, eigen_before;
  NoAllocRegion() : before(g_allocations.load()), eigen_before(g_eigen_assert_failures.load()) {
    Eigen::internal::set_is_malloc_allowed(false);
  }
  /// Allocations since construction (0 in an allocation-free region).
  long count() const {
    return (g_allocations.load() - before) + (g_eigen_assert_failures.load() - eigen_before);
  }
  ~NoAllocRegion() { Eigen::internal::set_is_malloc_allowed(true); }
};
