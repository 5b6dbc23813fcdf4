// armctl/reference_sample.hpp — what the trajectory types (quintic_trajectory.hpp,
// spline_trajectory.hpp) share beside the sample type ReferenceSampleT<NJ> of trajectory.hpp:
// the configure-time number formatting of their problem texts and the NaN sample.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <string>

#include "armctl/trajectory.hpp"
#include "armctl/types.hpp"

namespace armctl {

namespace detail {

/// The shortest decimal text of x that reads back as x, written like Python's repr without a
/// trailing ".0": "0.2" (not "0.20000000000000001"), "100", "1e-05", "1e+20"; "NaN", "inf",
/// "-inf" for the non-finite values. Configure-time only (allocates).
inline std::string shortest_text(double x) {
  if (std::isnan(x)) return "NaN";
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  char buf[64];
  int digits = 1;  // fewest significant digits that read back as x
  for (; digits < 17; ++digits) {
    std::snprintf(buf, sizeof buf, "%.*e", digits - 1, x);
    if (std::strtod(buf, nullptr) == x) break;
  }
  std::snprintf(buf, sizeof buf, "%.*e", digits - 1, x);
  const int exponent = std::atoi(std::strchr(buf, 'e') + 1);
  if (exponent >= -4 && exponent < 16) {  // positional, as repr does in this range
    const int decimals = digits - 1 - exponent > 0 ? digits - 1 - exponent : 0;
    std::snprintf(buf, sizeof buf, "%.*f", decimals, x);
  }
  return buf;
}

/// A sample of NJ NaNs: what a trajectory returns for a non-finite time, so that the
/// controller's input check refuses it (Status::non_finite_input) instead of tracking a
/// made-up value.
template <int NJ>
inline ReferenceSampleT<NJ> nan_sample() noexcept {
  ReferenceSampleT<NJ> r;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  r.xd.setConstant(nan);
  r.xd_dot.setConstant(nan);
  r.xd_ddot.setConstant(nan);
  return r;
}

}  // namespace detail
}  // namespace armctl
