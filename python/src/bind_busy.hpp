// bind_busy.hpp — private to armctl_core: objects in use by a GIL-free loop (the threads rule).
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace armctl_py {

// ---------------------------------------------------------------------------------------------
// Objects in use by a GIL-free loop (docs/REALTIME.md, "Threads"): simulate() registers the
// controller's memory for the duration of its loop; every method and field accessor of a
// controller, and every setter of an object living inside one (params, state, network views),
// refuses with RuntimeError while the address is registered. Touched only with the GIL held.
// ---------------------------------------------------------------------------------------------

struct BusyRange {
  std::uintptr_t begin, end;
};
inline std::vector<BusyRange>& busy_ranges() {
  static auto* v = new std::vector<BusyRange>();  // leaked: outlives module teardown
  return *v;
}
inline void check_not_busy(const void* p, const char* what) {
  const auto& v = busy_ranges();
  if (v.empty()) return;
  const auto a = reinterpret_cast<std::uintptr_t>(p);
  for (const BusyRange& r : v) {
    if (a >= r.begin && a < r.end) {
      throw std::runtime_error(std::string(what) +
                               ": the controller is in use by simulate() running in another "
                               "thread; one thread owns a controller (docs/REALTIME.md)");
    }
  }
}
/// Registers [p, p + n) as busy for its lifetime (construct and destroy with the GIL held).
class BusyGuard {
 public:
  BusyGuard(const void* p, std::size_t n, const char* what) {
    check_not_busy(p, what);
    begin_ = reinterpret_cast<std::uintptr_t>(p);
    busy_ranges().push_back({begin_, begin_ + n});
  }
  ~BusyGuard() {
    auto& v = busy_ranges();
    for (std::size_t i = 0; i < v.size(); ++i) {
      if (v[i].begin == begin_) {
        v.erase(v.begin() + std::ptrdiff_t(i));
        break;
      }
    }
  }
  BusyGuard(const BusyGuard&) = delete;
  BusyGuard& operator=(const BusyGuard&) = delete;

 private:
  std::uintptr_t begin_ = 0;
};


}  // namespace armctl_py
