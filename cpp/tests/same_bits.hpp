// Bit-for-bit comparison of two Eigen expressions of the same type, shared by the C++ tests
// that check a generic path against the 2-link one (no tolerance: memcmp of each entry, so
// -0.0 and 0.0, or two different NaNs, are told apart).
#pragma once

#include <cstring>

#include <Eigen/Core>

template <class A>
bool same_bits(const A& a, const A& b) {
  for (Eigen::Index i = 0; i < a.size(); ++i) {
    const double x = a.coeff(i), y = b.coeff(i);
    if (std::memcmp(&x, &y, sizeof x) != 0) return false;
  }
  return true;
}
