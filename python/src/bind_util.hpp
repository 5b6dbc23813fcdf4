// bind_util.hpp — private to armctl_core: module-level helpers (strict enums, the Name_ dicts
// by node count, refusing objects built by __new__ without __init__).
#pragma once

#include <pybind11/eval.h>

#include <limits>
#include <string>

#include "bind_convert.hpp"

namespace armctl_py {

/// Refuses to build an object whose C++ value was never constructed (Cls.__new__(Cls) without
/// __init__): pybind11 would otherwise hand the methods uninitialised memory.
inline void* refuse_uninitialised(std::size_t) {
  throw py::type_error(
      "armctl_core: this object was created by __new__ without __init__ and holds no value; "
      "construct it by calling its class");
}

/// Sets refuse_uninitialised as the lazy allocator of every class bound in `m` (including the
/// classes gathered in the Name_ dicts), so no method can see an unconstructed value.
inline void refuse_uninitialised_objects(py::module_& m) {
  auto guard = [](py::handle t) {
    if (!PyType_Check(t.ptr())) return;
    if (auto* ti = py::detail::get_type_info(reinterpret_cast<PyTypeObject*>(t.ptr())))
      ti->operator_new = &refuse_uninitialised;
  };
  for (auto item : m.attr("__dict__").cast<py::dict>()) {
    guard(item.second);
    if (py::isinstance<py::dict>(item.second))
      for (auto sub : item.second.cast<py::dict>()) guard(sub.second);
  }
}

/// Enum construction from an int accepts only a defined value (Status(42) is refused).
template <class E>
void strict_enum(py::enum_<E>& e, const char* name) {
  e.def(py::init([name](Int v) -> E {
          if (py::isinstance<E>(v)) return py::cast<E>(v);
          const long long n = to_int(v, name, std::numeric_limits<long long>::min(),
                                     std::numeric_limits<long long>::max());
          std::string known;
          py::dict members = bound_type<E>().attr("__members__");
          for (auto item : members) {
            const long long k = py::cast<long long>(py::int_(py::reinterpret_borrow<py::object>(item.second)));
            if (k == n) return py::cast<E>(item.second);
            known += (known.empty() ? "" : ", ") + std::to_string(k) + " " +
                     std::string(py::str(item.first));
          }
          throw py::value_error(std::string(name) + ": " + std::to_string(n) +
                                " is not a valid value (" + known + ")");
        }),
        py::arg("value"), py::prepend());
}

/// A dict of classes by node count whose missing keys name the available ones
/// (FVController_[8] -> KeyError "FVController_[8]: N = 8 is not built; available: 3, 5, ...").
inline py::object node_dict(py::dict d, const char* name) {
  static auto* cls = [] {
    py::dict ns;
    py::exec(R"(
class NodeCountDict(dict):
    """Classes by node count N (or (N, In) for networks); a missing key names those built."""

    def __missing__(self, key):
        raise KeyError(f"{self.name}[{key!r}]: not built in this armctl_core; available: "
                       + ", ".join(map(repr, sorted(self))))
)", ns);
    return new py::object(ns["NodeCountDict"]);
  }();
  py::object out = (*cls)(d);
  out.attr("name") = name;
  return out;
}

}  // namespace armctl_py
