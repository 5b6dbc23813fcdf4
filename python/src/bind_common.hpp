// bind_common.hpp — private to the armctl_core module: conversion helpers and checked-field
// binders shared by its translation units (armctl_core.cpp, bind_backstepping.cpp, bind_fv.cpp).
#pragma once

#include <pybind11/eval.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <array>
#include <cctype>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <typeinfo>
#include <unordered_map>
#include <utility>
#include <vector>

#include "armctl/armctl.hpp"


namespace armctl_py {

namespace py = pybind11;
using armctl::Mat2;
using armctl::Vec2;

/// The node counts N bound to Python (one class per N). A build may bind fewer (the sanitizer
/// build binds only N = 7 to keep its compile time short); 7, the default, must be among them.
#ifndef ARMCTL_PY_NODE_COUNTS
#define ARMCTL_PY_NODE_COUNTS 3, 5, 7, 9, 11, 16, 32, 64, 128
#endif
using kNodeCounts = std::integer_sequence<int, ARMCTL_PY_NODE_COUNTS>;

// ---------------------------------------------------------------------------------------------
// Argument types for signatures: each accepts any object (the body converts it, naming the
// argument on error) but shows a real type in docstrings and the generated .pyi stubs.
// ---------------------------------------------------------------------------------------------

template <class Tag>
struct Hinted : py::object {
  Hinted() = default;
  Hinted(py::handle h, borrowed_t b) : py::object(h, b) {}
  Hinted(py::handle h, stolen_t s) : py::object(h, s) {}
  static bool check_(py::handle) { return true; }
};
struct RealTag {
  static constexpr auto name = py::detail::const_name("float");
};
struct VecTag {
  static constexpr auto name = py::detail::const_name("numpy.typing.ArrayLike");
};
struct RefTag {
  static constexpr auto name = py::detail::const_name(
      "ReferenceSample | tuple[numpy.typing.ArrayLike, numpy.typing.ArrayLike, "
      "numpy.typing.ArrayLike]");
};
struct IntTag {
  static constexpr auto name = py::detail::const_name("int");
};
struct BoolTag {
  static constexpr auto name = py::detail::const_name("bool");
};
struct BudgetTag {
  static constexpr auto name = py::detail::const_name("float | str | None");
};
struct OptVecTag {
  static constexpr auto name = py::detail::const_name("numpy.typing.ArrayLike | None");
};
template <class T>
struct ObjTag {
  static constexpr auto name = py::detail::make_caster<T>::name;
};
template <class T>
struct OptObjTag {
  static constexpr auto name = py::detail::make_caster<T>::name + py::detail::const_name(" | None");
};
using Real = Hinted<RealTag>;
using Vec = Hinted<VecTag>;
using OptVec = Hinted<OptVecTag>;
using RefArg = Hinted<RefTag>;
using Budget = Hinted<BudgetTag>;
using Int = Hinted<IntTag>;
using Bool = Hinted<BoolTag>;
template <class T>
using Obj = Hinted<ObjTag<T>>;
template <class T>
using OptObj = Hinted<OptObjTag<T>>;

}  // namespace armctl_py

namespace pybind11 {
namespace detail {
template <class Tag>
struct handle_type_name<armctl_py::Hinted<Tag>> {
  static constexpr auto name = Tag::name;
};
}  // namespace detail
}  // namespace pybind11

namespace armctl_py {

// ---------------------------------------------------------------------------------------------
// Conversion helpers
// ---------------------------------------------------------------------------------------------

/// The Python class bound for C++ type T (classes and enums alike).
template <class T>
py::object bound_type() {
  return py::reinterpret_borrow<py::object>(py::detail::get_type_handle(typeid(T), true));
}

inline std::string type_name(py::handle obj) {
  return py::str(py::type::of(obj).attr("__name__"));
}

inline std::string shape_str(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) {
    s += std::to_string(a.shape(i));
    if (a.ndim() == 1 || i + 1 < a.ndim()) s += (a.ndim() == 1) ? "," : ", ";
  }
  return s + ")";
}

inline std::string want_shape(int rows, int cols) {
  return cols == 0 ? "(" + std::to_string(rows) + ",)"
                   : "(" + std::to_string(rows) + ", " + std::to_string(cols) + ")";
}

// A real-valued array view of `obj` (float or integer dtype), or TypeError naming `name`.
inline py::array as_real_array(py::handle obj, const char* name) {
  py::array arr;
  if (py::isinstance<py::array>(obj)) {
    arr = py::reinterpret_borrow<py::array>(obj);
  } else {
    // Intentionally leaked: must outlive the interpreter's teardown of module globals.
    static auto* asarray = new py::object(py::module_::import("numpy").attr("asarray"));
    try {
      arr = (*asarray)(obj);
    } catch (py::error_already_set&) {
      throw py::type_error(std::string(name) + ": expected an array of float64, got " +
                           std::string(py::str(py::type::of(obj).attr("__name__"))));
    }
  }
  const char kind = arr.dtype().kind();
  if (kind != 'f' && kind != 'i' && kind != 'u') {
    throw py::type_error(std::string(name) + ": expected a real (float64) array, got dtype " +
                         std::string(py::str(arr.dtype())));
  }
  return arr;
}

// Fast path of to_fixed (the per-step call path): a native-byte-order float64 ndarray of
// exactly the wanted shape (any strides), or, for vectors, a list/tuple of Python floats, is
// read in place without creating any Python object. Returns false to take the general path.
template <int R, int C, int CC>
bool to_fixed_fast(py::handle obj, Eigen::Matrix<double, R, CC>& m) {
  PyObject* o = obj.ptr();
  if (py::detail::npy_api::get().PyArray_Check_(o)) {
    auto* a = py::detail::array_proxy(o);
    const bool shape_ok = (C == 0) ? (a->nd == 1 && a->dimensions[0] == R)
                                   : (a->nd == 2 && a->dimensions[0] == R &&
                                      a->dimensions[1] == C);
    if (!shape_ok) return false;
    auto* d = py::detail::array_descriptor_proxy(a->descr);
    if (d->type_num != py::detail::npy_api::NPY_DOUBLE_ || d->byteorder == '>') return false;
    const char* base = a->data;
    for (int i = 0; i < R; ++i) {
      for (int j = 0; j < CC; ++j) {
        const char* p = base + i * a->strides[0] + (C == 0 ? 0 : j * a->strides[1]);
        std::memcpy(&m(i, j), p, sizeof(double));  // memcpy: the data may be unaligned
      }
    }
    return true;
  }
  if constexpr (C == 0) {
    const bool list = PyList_CheckExact(o), tuple = PyTuple_CheckExact(o);
    if ((list || tuple) && Py_SIZE(o) == R) {
      for (int i = 0; i < R; ++i) {
        PyObject* item = list ? PyList_GET_ITEM(o, i) : PyTuple_GET_ITEM(o, i);
        if (!PyFloat_CheckExact(item)) return false;
        m(i) = PyFloat_AS_DOUBLE(item);
      }
      return true;
    }
  }
  return false;
}

// Reads `obj` into a fixed-size matrix; cols == 0 means a vector of shape (rows,).
template <int R, int C>
Eigen::Matrix<double, R, (C == 0 ? 1 : C)> to_fixed(py::handle obj, const char* name,
                                                    bool require_finite = true) {
  constexpr int CC = (C == 0 ? 1 : C);
  {
    Eigen::Matrix<double, R, CC> m;
    if (to_fixed_fast<R, C, CC>(obj, m)) {
      if (require_finite && !armctl::all_finite(m)) {
        throw py::value_error(std::string(name) + ": contains NaN or Inf");
      }
      return m;
    }
  }
  py::array arr = as_real_array(obj, name);
  const bool ok = (C == 0) ? (arr.ndim() == 1 && arr.shape(0) == R)
                           : (arr.ndim() == 2 && arr.shape(0) == R && arr.shape(1) == C);
  if (!ok) {
    throw py::value_error(std::string(name) + ": expected shape " + want_shape(R, C) + ", got " +
                          shape_str(arr));
  }
  Eigen::Matrix<double, R, CC> m;
  auto a = py::array_t<double, py::array::forcecast>::ensure(arr);
  if (!a) throw py::error_already_set();
  if constexpr (C == 0) {
    auto r = a.template unchecked<1>();
    for (int i = 0; i < R; ++i) m(i) = r(i);
  } else {
    auto r = a.template unchecked<2>();
    for (int i = 0; i < R; ++i)
      for (int j = 0; j < C; ++j) m(i, j) = r(i, j);
  }
  if (require_finite && !armctl::all_finite(m)) {
    throw py::value_error(std::string(name) + ": contains NaN or Inf");
  }
  return m;
}

inline Vec2 to_vec2(py::handle obj, const char* name) { return to_fixed<2, 0>(obj, name); }

// A real scalar (Python or NumPy int/float; not bool, not complex).
inline double to_scalar(py::handle obj, const char* name, bool require_finite = true) {
  double v;
  if (PyFloat_Check(obj.ptr())) {
    v = PyFloat_AS_DOUBLE(obj.ptr());
  } else if (PyBool_Check(obj.ptr()) || PyComplex_Check(obj.ptr())) {
    throw py::type_error(std::string(name) + ": expected a real number, got " +
                         std::string(py::str(py::type::of(obj).attr("__name__"))));
  } else if (PyLong_Check(obj.ptr())) {
    v = PyLong_AsDouble(obj.ptr());
    if (v == -1.0 && PyErr_Occurred()) {
      PyErr_Clear();
      throw py::value_error(std::string(name) + ": integer too large for a float");
    }
  } else {
    py::array arr = as_real_array(obj, name);
    if (arr.ndim() != 0) {
      throw py::value_error(std::string(name) + ": expected a scalar, got shape " +
                            shape_str(arr));
    }
    const char kind = arr.dtype().kind();
    if (kind != 'f' && kind != 'i' && kind != 'u') {
      throw py::type_error(std::string(name) + ": expected a real number, got " +
                           type_name(obj));
    }
    v = py::float_(py::reinterpret_borrow<py::object>(obj)).cast<double>();
  }
  if (require_finite && !std::isfinite(v)) {
    throw py::value_error(std::string(name) + ": must be finite, got " + std::to_string(v));
  }
  return v;
}

// A read-only float64 NumPy copy of an Eigen matrix; vectors become 1-D arrays.
template <typename Derived>
py::array to_numpy_ro(const Eigen::MatrixBase<Derived>& m, bool vector) {
  py::array_t<double> a = vector ? py::array_t<double>({py::ssize_t(m.size())})
                                 : py::array_t<double>({py::ssize_t(m.rows()), py::ssize_t(m.cols())});
  auto w = a.mutable_unchecked();
  if (vector) {
    for (Eigen::Index i = 0; i < m.size(); ++i) a.mutable_data()[i] = m.derived().coeff(i);
  } else {
    double* d = a.mutable_data();
    for (Eigen::Index i = 0; i < m.rows(); ++i)
      for (Eigen::Index j = 0; j < m.cols(); ++j) d[i * m.cols() + j] = m.derived().coeff(i, j);
  }
  (void)w;
  py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return std::move(a);
}

inline py::array vec_ro(const Vec2& v) { return to_numpy_ro(v, true); }

// A new writable float64 array of shape (2,) holding v: the return path of every step, so it
// calls NumPy's PyArray_NewFromDescr directly with a cached descriptor (no shape/stride
// vectors on the heap, no dtype lookup per call).
inline py::array vec_rw(const Vec2& v) {
  auto& api = py::detail::npy_api::get();
  // Intentionally leaked, like `asarray` above: must outlive the interpreter's teardown.
  static PyObject* const descr = api.PyArray_DescrFromType_(py::detail::npy_api::NPY_DOUBLE_);
  if (descr == nullptr) throw py::error_already_set();
  Py_INCREF(descr);  // PyArray_NewFromDescr steals a reference
  const Py_intptr_t dims[1] = {2};
  PyObject* arr =
      api.PyArray_NewFromDescr_(api.PyArray_Type_, descr, 1, dims, nullptr, nullptr, 0, nullptr);
  if (arr == nullptr) throw py::error_already_set();
  double* d = reinterpret_cast<double*>(py::detail::array_proxy(arr)->data);
  d[0] = v(0);
  d[1] = v(1);
  return py::reinterpret_steal<py::array>(arr);
}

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

// ---------------------------------------------------------------------------------------------
// Checked fields: every setter validates the whole struct and rejects (keeping the old value)
// with a ValueError "Group.field: requirement" naming the field and the rule enforced. The
// requirement of each field is registered once with the field (by C++ type, so it is shared by
// every N), and a nested struct's bad field is named by its full path (FVParams_N7.safety.t_min).
// ---------------------------------------------------------------------------------------------

inline std::unordered_map<std::string, std::string>& requirements() {
  static auto* m = new std::unordered_map<std::string, std::string>();
  return *m;
}
template <class T>
std::string req_key(const std::string& field) {
  return std::string(typeid(T).name()) + "." + field;
}
template <class T>
void set_requirement(const std::string& field, const std::string& req) {
  requirements()[req_key<T>(field)] = req;
}
template <class T>
std::string requirement_of(const std::string& field) {
  auto it = requirements().find(req_key<T>(field));
  return it == requirements().end() ? std::string("invalid value") : it->second;
}

/// Field names, Python type hints and defaults per Python class, in definition order: used by
/// the keyword constructor's signature, __repr__ and pickling.
struct FieldInfo {
  std::string name, hint;
  bool settable;
};
inline std::unordered_map<std::string, std::vector<FieldInfo>>& fields_of() {
  static auto* m = new std::unordered_map<std::string, std::vector<FieldInfo>>();
  return *m;
}
inline void add_field(const char* cname, const char* name, const char* hint, bool settable = true) {
  fields_of()[cname].push_back({name, hint, settable});
}

template <class T, class = void>
struct has_nominal : std::false_type {};
template <class T>
struct has_nominal<T, std::void_t<decltype(std::declval<T>().nominal)>> : std::true_type {};
template <class T, class = void>
struct has_safety : std::false_type {};
template <class T>
struct has_safety<T, std::void_t<decltype(std::declval<T>().safety)>> : std::true_type {};
template <class T, class = void>
struct has_observer : std::false_type {};
template <class T>
struct has_observer<T, std::void_t<decltype(std::declval<T>().observer.bandwidth)>>
    : std::true_type {};

template <class T, class = void>
struct has_params_fn : std::false_type {};
template <class T>
struct has_params_fn<T, std::void_t<decltype(std::declval<const T&>().params())>>
    : std::true_type {};

/// "path.field: requirement" for the first invalid field of v (nested structs by full path), or
/// an empty string when v is valid.
template <class T>
std::string explain(const T& v, const std::string& path) {
  const char* bad = invalid_field(v);
  if (bad == nullptr) return "";
  const std::string b = bad;
  if constexpr (has_nominal<T>::value) {
    if (b == "nominal") return explain(v.nominal, path + ".nominal");
  }
  if constexpr (has_safety<T>::value) {
    if (b == "safety") return explain(v.safety, path + ".safety");
  }
  if constexpr (has_observer<T>::value) {
    if (b == "observer") return explain(v.observer, path + ".observer");
  }
  std::string req = requirement_of<T>(b);
  if (req.rfind("must", 0) != 0 && req.rfind("every", 0) != 0 && req.rfind("no ", 0) != 0)
    req = "must be " + req;
  return path + "." + b + ": " + req;
}

/// Depth of keyword construction in progress (whole-object check at its end, not per field).
inline int& deferred_checks() {
  static thread_local int depth = 0;
  return depth;
}
struct DeferChecks {
  DeferChecks() { ++deferred_checks(); }
  ~DeferChecks() { --deferred_checks(); }
};

template <class T>
void check_or_throw(const T& v, const char* cls, const char* = "", const char* = "") {
  if (deferred_checks() > 0) return;
  const std::string e = explain(v, cls);
  if (!e.empty()) throw py::value_error(e);
}

/// `obj` as a T (a bound class), or TypeError "name: expected T, got X".
template <class T>
T& as_bound(py::handle obj, const std::string& name) {
  if (!py::isinstance<T>(obj)) {
    const std::string want = py::str(bound_type<T>().attr("__name__"));
    throw py::type_error(name + ": expected " + want + ", got " + type_name(obj));
  }
  return obj.cast<T&>();
}

/// An int (Python or NumPy integer; not bool, not float) in [lo, hi], or a TypeError/ValueError
/// naming `name` that states the range.
inline long long to_int(py::handle v, const std::string& name, long long lo, long long hi) {
  PyObject* o = v.ptr();
  if (PyBool_Check(o) || !PyIndex_Check(o) || PyFloat_Check(o)) {
    throw py::type_error(name + ": expected an int, got " + type_name(v));
  }
  py::object idx = py::reinterpret_steal<py::object>(PyNumber_Index(o));
  if (!idx) throw py::error_already_set();
  int overflow = 0;
  const long long n = PyLong_AsLongLongAndOverflow(idx.ptr(), &overflow);
  if (overflow != 0 || n < lo || n > hi) {
    throw py::value_error(name + ": must be an int in [" + std::to_string(lo) + ", " +
                          std::to_string(hi) + "], got " + std::string(py::str(v)));
  }
  return n;
}

/// A bool (Python bool or numpy.bool_ only), or TypeError naming `name`.
inline bool to_bool(py::handle v, const std::string& name) {
  if (PyBool_Check(v.ptr())) return v.ptr() == Py_True;
  static auto* np_bool = new py::object(py::module_::import("numpy").attr("bool_"));
  if (py::isinstance(v, *np_bool)) return PyObject_IsTrue(v.ptr()) == 1;
  throw py::type_error(name + ": expected a bool, got " + type_name(v));
}

template <class T, class Cls>
void scalar_field(Cls& cls, const char* cname, const char* name, double T::*m, const char* req,
                  const char* doc) {
  set_requirement<T>(name, req);
  add_field(cname, name, "float");
  cls.def_property(
      name, [m](const T& s) { return s.*m; },
      [m, cname, name](T& s, Real v) {
        check_not_busy(&s, cname);
        T copy = s;
        copy.*m = to_scalar(v, (std::string(cname) + "." + name).c_str(), false);
        check_or_throw(copy, cname);
        s = copy;
      },
      doc);
}

template <class T, class Cls>
void int_field(Cls& cls, const char* cname, const char* name, int T::*m, long long lo,
               long long hi, const char* doc) {
  set_requirement<T>(name, "an int in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  add_field(cname, name, "int");
  cls.def_property(
      name, [m](const T& s) { return s.*m; },
      [m, cname, name, lo, hi](T& s, Int v) {
        check_not_busy(&s, cname);
        T copy = s;
        copy.*m = int(to_int(v, std::string(cname) + "." + name, lo, hi));
        check_or_throw(copy, cname);
        s = copy;
      },
      doc);
}

template <class T, class Cls>
void bool_field(Cls& cls, const char* cname, const char* name, bool T::*m, const char* doc) {
  set_requirement<T>(name, "a bool");
  add_field(cname, name, "bool");
  cls.def_property(
      name, [m](const T& s) { return s.*m; },
      [m, cname, name](T& s, Bool v) {
        check_not_busy(&s, cname);
        T copy = s;
        copy.*m = to_bool(v, std::string(cname) + "." + name);
        check_or_throw(copy, cname);
        s = copy;
      },
      doc);
}

template <class T, class E, class Cls>
void enum_field(Cls& cls, const char* cname, const char* name, E T::*m, const char* ename,
                const char* doc) {
  set_requirement<T>(name, std::string("one of the ") + ename + " values");
  add_field(cname, name, ename);
  cls.def_property(
      name, [m](const T& s) { return s.*m; },
      [m, cname, name, ename](T& s, Obj<E> v) {
        check_not_busy(&s, cname);
        if (!py::isinstance<E>(v)) {
          throw py::type_error(std::string(cname) + "." + name + ": expected an " + ename +
                               " (e.g. " + ename + "." +
                               std::string(py::str(py::list(bound_type<E>().attr(
                                   "__members__"))[0])) +
                               "), got " + type_name(v));
        }
        T copy = s;
        copy.*m = py::cast<E>(v);
        check_or_throw(copy, cname);
        s = copy;
      },
      doc);
}

template <class T, class Cls, int R, int C>
void matrix_field(Cls& cls, const char* cname, const char* name,
                  Eigen::Matrix<double, R, C> T::*m, const char* doc) {
  constexpr int CS = (C == 1 ? 0 : C);
  set_requirement<T>(name, "finite");
  add_field(cname, name, "numpy.ndarray");
  cls.def_property(
      name, [m](const T& s) { return to_numpy_ro(s.*m, C == 1); },
      [m, cname, name](T& s, Vec v) {
        check_not_busy(&s, cname);
        T copy = s;
        copy.*m = to_fixed<R, CS>(v, (std::string(cname) + "." + name).c_str());
        check_or_throw(copy, cname);
        s = copy;
      },
      (std::string(doc) + " (read-only copy; assign the whole array to change it)").c_str());
}

/// Binds a nested struct member (ArmParams nominal, SafetyParams, ...) as a live view
/// (reference_internal) with a whole-object setter that checks its type and the parent.
template <class P, class Sub, class Cls>
void nested_field(Cls& cls, const char* pname, const char* name, Sub P::*m, const char* doc) {
  const std::string hint = py::str(bound_type<Sub>().attr("__name__"));
  add_field(pname, name, (new std::string(hint))->c_str());
  cls.def_property(
      name,
      py::cpp_function([m](P& v) -> Sub& { return v.*m; },
                       py::return_value_policy::reference_internal),
      [m, pname, name](P& v, Obj<Sub> x) {
        check_not_busy(&v, pname);
        P copy = v;
        copy.*m = as_bound<Sub>(x, std::string(pname) + "." + name);
        check_or_throw(copy, pname);
        v = copy;
      },
      doc);
}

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

/// The keyword constructor, __repr__, pickling and copies of a params/settings struct, from the
/// fields bound so far (call after the last field). The constructor takes keywords only,
/// assigns each through its checked setter and validates the whole object at the end, so the
/// order of the keywords does not matter (SimSettings(dt=100, duration=1000) is valid).
template <class T, class Cls>
void finish_struct(Cls& cls, const char* cname, const std::string& doc = "") {
  const std::vector<FieldInfo> fields = fields_of()[cname];
  std::string sig = std::string("__init__(self");
  bool first = true;
  for (const FieldInfo& f : fields) {
    if (!f.settable) continue;
    sig += first ? ", *, " : ", ";
    first = false;
    sig += f.name + ": " + f.hint + " = ...";
  }
  sig += ") -> None\n\n";
  auto build = [cname](py::dict kw) {
    T value{};
    py::object self = py::cast(&value, py::return_value_policy::reference);
    {
      DeferChecks defer;
      for (auto item : kw) {
        const std::string key = py::str(item.first);
        bool known = false;
        for (const FieldInfo& f : fields_of()[cname]) known = known || (f.settable && f.name == key);
        if (!known) throw py::type_error(std::string(cname) + ": unknown field '" + key + "'");
        self.attr(key.c_str()) = item.second;
      }
    }
    check_or_throw(value, cname);
    return value;
  };
  {
    py::options opts;
    opts.disable_function_signatures();
    cls.def(py::init([cname, build](py::args args, py::kwargs kw) {
              if (args.size() > 0) {
                throw py::type_error(std::string(cname) +
                                     ": takes keyword arguments only, e.g. " + cname + "(" +
                                     fields_of()[cname].front().name + "=...)");
              }
              return build(kw);
            }),
            (sig + (doc.empty() ? "Construct with defaults; any field can be given by keyword; "
                                  "the whole object is validated at the end."
                                : doc))
                .c_str());
  }
  cls.def("__repr__", [cname](py::object self) {
    std::string r = std::string(cname) + "(";
    bool first = true;
    for (const FieldInfo& f : fields_of()[cname]) {
      if (!first) r += ", ";
      first = false;
      py::object v = self.attr(f.name.c_str());
      static auto* np = new py::object(py::module_::import("numpy"));
      if (py::isinstance<py::array>(v)) v = v.attr("tolist")();
      (void)np;
      r += f.name + "=" + std::string(py::repr(v));
    }
    return r + ")";
  });
  cls.def(py::pickle(
      [cname](py::object self) {
        py::dict d;
        for (const FieldInfo& f : fields_of()[cname]) {
          if (!f.settable) continue;
          py::object v = self.attr(f.name.c_str());
          if (py::isinstance<py::array>(v)) v = v.attr("copy")();
          d[f.name.c_str()] = v;
        }
        return d;
      },
      [build](py::dict d) { return build(d); }));
  cls.def("__copy__", [](const T& v) { return T(v); });
  cls.def("__deepcopy__", [](const T& v, py::dict) { return T(v); }, py::arg("memo"));
}

inline const char* const kPos = "finite and > 0";
inline const char* const kNonNeg = "finite and >= 0";

inline armctl::ReferenceSample to_reference(py::handle obj) {
  // Fast path: the exact bound type (one cached type-object comparison, no type search).
  static PyTypeObject* const sample_type = reinterpret_cast<PyTypeObject*>(
      py::detail::get_type_handle(typeid(armctl::ReferenceSample), false).ptr());
  if (sample_type != nullptr && Py_TYPE(obj.ptr()) == sample_type) {
    auto* inst = reinterpret_cast<py::detail::instance*>(obj.ptr());
    const auto* r = static_cast<const armctl::ReferenceSample*>(
        inst->get_value_and_holder().value_ptr());
    if (r != nullptr) {
      if (!armctl::all_finite(*r)) throw py::value_error("reference: contains NaN or Inf");
      return *r;
    }
  }
  if (py::isinstance<armctl::ReferenceSample>(obj)) {
    const auto& r = obj.cast<const armctl::ReferenceSample&>();
    if (!armctl::all_finite(r)) throw py::value_error("reference: contains NaN or Inf");
    return r;
  }
  if (!py::isinstance<py::sequence>(obj) || py::len(obj) != 3) {
    throw py::type_error(
        "reference: expected a ReferenceSample or a tuple (xd, xd_dot, xd_ddot) of 2-vectors");
  }
  py::sequence s = py::reinterpret_borrow<py::sequence>(obj);
  armctl::ReferenceSample r;
  r.xd = to_vec2(s[0], "reference.xd");
  r.xd_dot = to_vec2(s[1], "reference.xd_dot");
  r.xd_ddot = to_vec2(s[2], "reference.xd_ddot");
  return r;
}

inline const std::string kDtRequirement =
    "dt: must be finite, > 0 and <= " + std::to_string(int(armctl::kMaxDt)) + " s (kMaxDt)";

inline void raise_for_status(armctl::Status s, double t) {
  using armctl::Status;
  switch (s) {
    case Status::ok: return;
    case Status::invalid_dt: throw py::value_error(kDtRequirement);
    case Status::non_finite_input:
      throw py::value_error("step: non-finite input (state left unchanged)");
    case Status::non_finite_output:
      throw py::value_error("step at t=" + std::to_string(t) +
                            ": the torque or the updated estimates would be non-finite "
                            "(non_finite_output); the adaptive state was left unchanged");
    default: throw py::value_error(std::string("step failed: ") + armctl::status_name(s));
  }
}

// ---------------------------------------------------------------------------------------------
// Controllers (templates over N)
// ---------------------------------------------------------------------------------------------



inline const std::string kWidthRequirement =
    "every width must be finite and >= 1e-150 (kMinWidth)";

template <int N, int In>
py::object bind_network(py::module_& m, py::dict& registry) {
  using Net = armctl::RbfNetwork<N, In>;
  static const std::string name = "RbfNetwork_N" + std::to_string(N) + "_In" + std::to_string(In);
  py::class_<Net> cls(m, name.c_str(),
                      "Gaussian RBF network S_j(x) = exp(-|x - c_j|^2 / (2 b_j^2)) (sec. 2.2), "
                      "N nodes on In inputs fixed at compile time.");
  auto set_widths = [](Net& net, py::handle w) {
    if (!net.set_widths(to_fixed<N, 0>(w, "RbfNetwork.widths", false)))
      throw py::value_error("RbfNetwork.widths: " + kWidthRequirement);
  };
  cls.def(py::init([set_widths](OptVec centres, OptVec widths, Real width) {
            const double w = to_scalar(width, "RbfNetwork.width", false);
            if (!(std::isfinite(w) && w >= armctl::kMinWidth))
              throw py::value_error("RbfNetwork.width: must be finite and >= 1e-150 (kMinWidth)");
            Net net(w);
            if (!centres.is_none())
              net.set_centres(to_fixed<In, N>(centres, "RbfNetwork.centres"));
            if (!widths.is_none()) set_widths(net, widths);
            return net;
          }),
          py::arg("centres") = py::none(), py::arg("widths") = py::none(),
          py::arg("width") = py::float_(2.0),
          "centres: (In, N), column j is c_j (default: every coordinate of c_j is "
          "-1.5 + 3 j/(N-1)); widths: (N,), default all `width` (2.0); widths >= 1e-150.");
  cls.def_property(
      "centres", [](const Net& n) { return to_numpy_ro(n.centres(), false); },
      [](Net& n, Vec v) {
        check_not_busy(&n, "RbfNetwork.centres");
        n.set_centres(to_fixed<In, N>(v, "RbfNetwork.centres"));
      },
      "Centres (In, N), column j is c_j (read-only copy; assign the whole array).");
  cls.def_property(
      "widths", [](const Net& n) { return to_numpy_ro(n.widths(), true); },
      [set_widths](Net& n, Vec v) {
        check_not_busy(&n, "RbfNetwork.widths");
        set_widths(n, v);
      },
      "Widths b_j (N,) (read-only copy; assign the whole array).");
  cls.def_property_readonly_static("n_nodes", [](py::object) { return N; });
  cls.def_property_readonly_static("n_inputs", [](py::object) { return In; });
  cls.def(
      "evaluate",
      [](const Net& n, Vec x) {
        const auto v = to_fixed<In, 0>(x, "x");
        Eigen::Matrix<double, N, 1> s = n.evaluate(v);
        py::array_t<double> out(N);
        std::memcpy(out.mutable_data(), s.data(), sizeof(double) * N);
        return out;
      },
      py::arg("x"), "S(x) (N,) for the input x (In,).");
  cls.def("__repr__", [](py::object self) {
    return name + "(centres=" + std::string(py::repr(self.attr("centres").attr("tolist")())) +
           ", widths=" + std::string(py::repr(self.attr("widths").attr("tolist")())) + ")";
  });
  cls.def(py::pickle(
      [](const Net& n) {
        return py::make_tuple(to_numpy_ro(n.centres(), false), to_numpy_ro(n.widths(), true));
      },
      [set_widths](py::tuple t) {
        if (t.size() != 2) throw py::value_error("RbfNetwork: bad pickle state");
        Net net;
        net.set_centres(to_fixed<In, N>(t[0], "RbfNetwork.centres"));
        set_widths(net, t[1]);
        return net;
      }));
  cls.def("__copy__", [](const Net& v) { return Net(v); });
  cls.def("__deepcopy__", [](const Net& v, py::dict) { return Net(v); }, py::arg("memo"));
  registry[py::make_tuple(N, In)] = cls;
  return cls;
}

/// Default memory budget for a run's outputs (bytes): 2 GiB.
inline constexpr double kDefaultMemoryBudget = 2.0 * 1024 * 1024 * 1024;

/// Parses a memory budget: a positive number of bytes, optionally followed by a unit (B, kB, MB,
/// GB, TB decimal; KiB, MiB, GiB, TiB binary), e.g. "2GiB", "500MB", "2e9". The same grammar as
/// armctl._limits.parse_bytes. Returns a negative value when the text is not one.
inline double parse_bytes(std::string text) {
  while (!text.empty() && std::isspace(static_cast<unsigned char>(text.back()))) text.pop_back();
  std::size_t i = 0;
  while (i < text.size() && std::isspace(static_cast<unsigned char>(text[i]))) ++i;
  text = text.substr(i);
  if (text.empty()) return -1.0;
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (end == text.c_str()) return -1.0;
  std::string unit(end);
  while (!unit.empty() && unit.front() == ' ') unit.erase(unit.begin());
  static const std::pair<const char*, double> units[] = {
      {"", 1.0},          {"B", 1.0},           {"kB", 1e3},          {"KB", 1e3},
      {"MB", 1e6},        {"GB", 1e9},          {"TB", 1e12},         {"KiB", 1024.0},
      {"MiB", 1048576.0}, {"GiB", 1073741824.0}, {"TiB", 1099511627776.0}};
  for (const auto& u : units) {
    if (unit == u.first) {
      const double b = v * u.second;
      return (std::isfinite(b) && b > 0.0) ? b : -1.0;
    }
  }
  return -1.0;
}

/// The memory budget (bytes) for a run's outputs: `arg` when not None (a number of bytes or a
/// string parse_bytes accepts), else the environment variable ARMCTL_MEMORY_BUDGET, else
/// kDefaultMemoryBudget.
inline double memory_budget(py::handle arg) {
  if (!arg.is_none()) {
    double b = -1.0;
    if (PyUnicode_Check(arg.ptr())) {
      b = parse_bytes(arg.cast<std::string>());
    } else {
      b = to_scalar(arg, "memory_budget", false);
      if (!(std::isfinite(b) && b > 0.0)) b = -1.0;
    }
    if (b < 0.0) {
      throw py::value_error("memory_budget: expected a positive number of bytes or a size such "
                            "as '2GiB' or '500MB', got " + std::string(py::repr(arg)));
    }
    return b;
  }
  const char* env = std::getenv("ARMCTL_MEMORY_BUDGET");
  if (env == nullptr || *env == '\0') return kDefaultMemoryBudget;
  const double b = parse_bytes(env);
  if (b < 0.0) {
    throw py::value_error(std::string("ARMCTL_MEMORY_BUDGET: expected a positive number of bytes "
                                      "or a size such as '2GiB' or '500MB', got '") + env + "'");
  }
  return b;
}

/// A byte count for messages: "168.0 GB (156.5 GiB)"-style, one decimal.
inline std::string human_bytes(double b) {
  char buf[64];
  if (b >= 1073741824.0) std::snprintf(buf, sizeof buf, "%.1f GiB", b / 1073741824.0);
  else if (b >= 1048576.0) std::snprintf(buf, sizeof buf, "%.1f MiB", b / 1048576.0);
  else std::snprintf(buf, sizeof buf, "%.1f KiB", b / 1024.0);
  return buf;
}

/// Checks the settings and the memory budget (`columns` doubles a sample) before anything is
/// allocated: ValueError naming the SimSettings field, or MemoryError stating the memory the
/// outputs would need.
inline void check_run(const armctl::SimSettings& set, int columns, py::handle budget_arg) {
  check_or_throw(set, "SimSettings");
  const double need = armctl::output_bytes_columns(set, columns);
  const double budget = memory_budget(budget_arg);
  if (need > budget) {
    const std::string msg =
        "SimSettings.duration: " + std::to_string(armctl::n_periods(set) + 1) +
        " samples (duration/dt + 1) would need " + human_bytes(need) +
        " of output, above the memory budget of " + human_bytes(budget) +
        " (raise it with memory_budget= or ARMCTL_MEMORY_BUDGET); nothing was allocated";
    PyErr_SetString(PyExc_MemoryError, msg.c_str());
    throw py::error_already_set();
  }
}

/// Signal poll of the GIL-free loop: reacquires the GIL and runs Python's signal handlers;
/// false (stop) when one raised (KeyboardInterrupt for Ctrl-C), the exception left set.
struct SignalPoll {
  bool operator()() const noexcept {
    const PyGILState_STATE g = PyGILState_Ensure();
    const bool ok = PyErr_CheckSignals() == 0;
    PyGILState_Release(g);
    return ok;
  }
};

/// The signals a closed-loop run can record, in the order of the result dict (record= of
/// simulate() names a subset; "internals" stands for all of the controller's internals).
inline constexpr const char* kSignalNames[] = {"t",   "q",  "qd", "omega", "xd",       "xd_dot",
                                               "xd_ddot", "tau", "f", "mu", "internals"};
inline constexpr int kSignals = 11;

/// record= of simulate(): None records everything (the default); otherwise a list or tuple of
/// names from kSignalNames. Anything else raises TypeError/ValueError naming `record`.
inline std::array<bool, kSignals> parse_record(py::handle record) {
  std::array<bool, kSignals> on{};
  if (record.is_none()) {
    on.fill(true);
    return on;
  }
  if (!(PyList_Check(record.ptr()) || PyTuple_Check(record.ptr())))
    throw py::type_error("record: expected None or a list of signal names, got " +
                         std::string(Py_TYPE(record.ptr())->tp_name));
  for (py::handle item : record) {
    if (!PyUnicode_Check(item.ptr()))
      throw py::type_error("record: expected signal names (str), got " +
                           std::string(Py_TYPE(item.ptr())->tp_name));
    const std::string name = item.cast<std::string>();
    int i = 0;
    while (i < kSignals && name != kSignalNames[i]) ++i;
    if (i == kSignals) {
      std::string known;
      for (const char* k : kSignalNames) known += std::string(known.empty() ? "" : ", ") + k;
      throw py::value_error("record: unknown signal '" + name + "' (known: " + known + ")");
    }
    on[i] = true;
  }
  return on;
}

/// The NumPy outputs of a closed-loop run of `rows` samples, allocated here (GIL held, before
/// the loop), the SimOutputView the loop writes through, and the result dict of simulate() for
/// the rows a run wrote: t (rows,), q … mu (rows, 2), the controller's internals by name,
/// 'status' and 'failed_step'. Signals not in `on` get no storage (an empty map: the loop
/// skips them) and no key. Used by simulate() and simulate_segment().
template <class Ctrl>
struct SimArrays {
  static constexpr int K = Ctrl::Output::kInternals;
  std::array<bool, kSignals> on;
  py::array_t<double> t, q, qd, omega, xd, xd_dot, xd_ddot, tau, f, mu, internals;
  armctl::SimOutputView view;

  explicit SimArrays(std::int64_t rows, const std::array<bool, kSignals>& record = all())
      : on(record), t({py::ssize_t(on[0] ? rows : 0)}), q(pair(rows, on[1])),
        qd(pair(rows, on[2])), omega(pair(rows, on[3])), xd(pair(rows, on[4])),
        xd_dot(pair(rows, on[5])), xd_ddot(pair(rows, on[6])), tau(pair(rows, on[7])),
        f(pair(rows, on[8])), mu(pair(rows, on[9])),
        internals({py::ssize_t(on[10] ? rows : 0), py::ssize_t(K)}) {
    using M2 = armctl::SimOutputView::Map2;
    new (&view.t) armctl::SimOutputView::MapV(t.mutable_data(), t.shape(0));
    py::array_t<double>* const pairs[] = {&q, &qd, &omega, &xd, &xd_dot, &xd_ddot, &tau, &f, &mu};
    M2* const maps[] = {&view.q,      &view.qd,  &view.omega, &view.xd, &view.xd_dot,
                        &view.xd_ddot, &view.tau, &view.f,     &view.mu};
    for (int i = 0; i < 9; ++i) new (maps[i]) M2(pairs[i]->mutable_data(), pairs[i]->shape(0), 2);
    new (&view.internals)
        armctl::SimOutputView::MapX(internals.mutable_data(), internals.shape(0), K);
  }

  /// Doubles a sample of the recorded signals takes (the memory budget's unit).
  static int columns(const std::array<bool, kSignals>& record) {
    int c = record[0] ? 1 : 0;
    for (int i = 1; i < 10; ++i) c += record[i] ? 2 : 0;
    return c + (record[10] ? K : 0);
  }

  py::dict result(const armctl::SimStatus& st) const {
    py::dict out;
    const py::slice keep(0, st.rows, 1);
    const py::array_t<double>* const signals[] = {&t,  &q,       &qd,  &omega, &xd,
                                                   &xd_dot, &xd_ddot, &tau, &f,     &mu};
    for (int i = 0; i < 10; ++i)
      if (on[i]) out[kSignalNames[i]] = (*signals[i])[keep];
    if (on[10]) {
      py::object inter = internals[keep];
      const py::slice all{py::none(), py::none(), py::none()};
      int col = 0;
      for (int g = 0; g < Ctrl::kInternalGroups; ++g) {
        const int w = Ctrl::internal_width(g);
        if (w == 1) {
          out[Ctrl::internal_name(g)] = inter[py::make_tuple(all, col)];
        } else {
          out[Ctrl::internal_name(g)] = inter[py::make_tuple(all, py::slice(col, col + w, 1))];
        }
        col += w;
      }
    }
    out["status"] = armctl::status_name(st.status);
    out["failed_step"] = st.failed_step;
    return out;
  }

 private:
  static std::array<bool, kSignals> all() {
    std::array<bool, kSignals> a{};
    a.fill(true);
    return a;
  }
  static py::array_t<double> pair(std::int64_t rows, bool on) {
    return py::array_t<double>({py::ssize_t(on ? rows : 0), py::ssize_t(2)});
  }
};

template <class Ctrl>
py::dict simulate_py(Ctrl& ctrl, armctl::ArmParams arm, armctl::DisturbanceParams dist,
                     armctl::SinusoidReference ref, armctl::SimSettings set,
                     py::handle budget_arg, py::handle record_arg) {
  // The arguments are copies (taken with the GIL held): another thread changing the Python
  // objects during the loop cannot change this run.
  check_or_throw(arm, "ArmParams");
  check_or_throw(dist, "DisturbanceParams");
  check_or_throw(ref, "SinusoidReference");
  const std::array<bool, kSignals> record = parse_record(record_arg);
  check_run(set, SimArrays<Ctrl>::columns(record), budget_arg);
  if constexpr (has_params_fn<Ctrl>::value) check_or_throw(ctrl.params(), "controller.params");
  BusyGuard busy(&ctrl, sizeof(Ctrl), "simulate");
  const std::int64_t rows = armctl::n_periods(set) + 1;
  SimArrays<Ctrl> a(rows, record);
  // Python runs signal handlers in the main thread only: poll there, and nowhere else (a poll
  // waits for the GIL, which a busy Python thread may hold for a switch interval).
  static const unsigned long main_ident = py::module_::import("threading")
                                               .attr("main_thread")()
                                               .attr("ident")
                                               .cast<unsigned long>();
  const bool in_main = PyThread_get_thread_ident() == main_ident;
  armctl::SimStatus st;
  {
    py::gil_scoped_release release;
    st = in_main ? armctl::simulate_into(arm, dist, ref, ctrl, set, a.view, SignalPoll{})
                 : armctl::simulate_into(arm, dist, ref, ctrl, set, a.view);
  }
  if (st.status == armctl::Status::interrupted && PyErr_Occurred()) throw py::error_already_set();
  return a.result(st);
}

/// One simulate() for every controller: the implementation for each bound controller type,
/// looked up by the controller's Python type (armctl_core.cpp defines the dispatcher).
using SimulateImpl = py::dict (*)(py::handle ctrl, py::handle arm, py::handle dist,
                                  py::handle ref, py::handle set, py::handle budget,
                                  py::handle record);
inline std::unordered_map<PyTypeObject*, SimulateImpl>& simulate_impls() {
  static auto* m = new std::unordered_map<PyTypeObject*, SimulateImpl>();
  return *m;
}

/// Registers the simulate implementation for controller type Ctrl.
template <class Ctrl>
void def_simulate(py::module_&, const char* = "") {
  auto* type = reinterpret_cast<PyTypeObject*>(bound_type<Ctrl>().ptr());
  simulate_impls()[type] = [](py::handle c, py::handle arm, py::handle dist, py::handle ref,
                              py::handle set, py::handle budget, py::handle record) {
    Ctrl& ctrl = c.cast<Ctrl&>();
    return simulate_py(ctrl, as_bound<armctl::ArmParams>(arm, "simulate.arm"),
                       as_bound<armctl::DisturbanceParams>(dist, "simulate.disturbance"),
                       as_bound<armctl::SinusoidReference>(ref, "simulate.reference"),
                       as_bound<armctl::SimSettings>(set, "simulate.settings"), budget, record);
  };
}

template <class Ctrl, class Cls>
void bind_common_controller(Cls& cls, const char* pname) {
  using Params = typename Ctrl::Params;
  static const std::string cname = py::str(cls.attr("__name__"));
  cls.def(py::init([pname](Obj<Params> p) {
            const Params& params = as_bound<Params>(p, cname + ".params");
            check_or_throw(params, pname);
            return Ctrl(params);
          }),
          py::arg("params") = Params{}, "A controller with these (constant) parameters.");
  cls.def(
      "step",
      [](Ctrl& c, Real t, Vec q, Vec qd, RefArg ref, Real dt) {
        check_not_busy(&c, "step");
        const double tt = to_scalar(t, "t");
        const Vec2 qv = to_vec2(q, "q"), qdv = to_vec2(qd, "qd");
        const armctl::ReferenceSample r = to_reference(ref);
        const double h = to_scalar(dt, "dt", false);
        if (!armctl::valid_dt(h)) throw py::value_error(kDtRequirement);
        Vec2 tau;
        raise_for_status(c.step(tt, qv, qdv, r, h, tau), tt);
        return vec_rw(tau);
      },
      py::arg("t"), py::arg("q"), py::arg("qd"), py::arg("reference"), py::arg("dt"),
      "One control step: tau (2,) from time t (s), q, qd (2,), the reference sample and the "
      "control period dt (s). tau uses the current estimates; then the adaptive laws advance by "
      "one forward-Euler step of dt. Bad input raises ValueError/TypeError and leaves the "
      "adaptive state unchanged.");
  cls.def(
      "reset",
      [](Ctrl& c) {
        check_not_busy(&c, "reset");
        c.reset();
      },
      "Back to the initial estimates of the parameters.");
  // Live views, not copies: a write through them (every field setter validates) takes effect at
  // the next step, so no write is ever silently lost. Snapshot with copy.copy(ctrl.state).
  cls.def_property(
      "params",
      py::cpp_function(
          [](Ctrl& c) -> Params& {
            check_not_busy(&c, "params");
            return c.mutable_params();
          },
          py::return_value_policy::reference_internal),
      [pname](Ctrl& c, py::handle p) {
        check_not_busy(&c, "params");
        const Params& params = as_bound<Params>(p, cname + ".params");
        check_or_throw(params, pname);
        c.mutable_params() = params;
      },
      "The controller's parameters (a live view: validated writes take effect at the next "
      "step; assign a whole params object to replace them).");
  cls.def_property(
      "state",
      py::cpp_function(
          [](Ctrl& c) -> typename Ctrl::State& {
            check_not_busy(&c, "state");
            return c.mutable_state();
          },
          py::return_value_policy::reference_internal),
      [](Ctrl& c, py::handle s) {
        check_not_busy(&c, "state");
        c.mutable_state() = as_bound<typename Ctrl::State>(s, cname + ".state");
      },
      "The adaptive state (a live view; copy.copy(ctrl.state) takes a snapshot, and assigning a "
      "state object restores one).");
  cls.def(
      "lumped_uncertainty",
      [](const Ctrl& c, Obj<armctl::ArmParams> arm_obj, Real t, Vec q, Vec qd,
         RefArg ref) {
        check_not_busy(&c, "lumped_uncertainty");
        const auto& arm = as_bound<armctl::ArmParams>(arm_obj, "arm");
        check_or_throw(arm, "ArmParams");
        return vec_rw(c.lumped_uncertainty(arm, to_scalar(t, "t"), to_vec2(q, "q"),
                                           to_vec2(qd, "qd"), to_reference(ref)));
      },
      py::arg("arm"), py::arg("t"), py::arg("q"), py::arg("qd"), py::arg("reference"),
      "The true lumped uncertainty the controller compensates, computed with the true arm.");
  cls.def_property_readonly("internals", [](const Ctrl& c) {
    check_not_busy(&c, "internals");
    double row[Ctrl::Output::kInternals > 0 ? Ctrl::Output::kInternals : 1];
    c.write_internals(row);
    py::dict d;
    int col = 0;
    for (int g = 0; g < Ctrl::kInternalGroups; ++g) {
      const int w = Ctrl::internal_width(g);
      if (w == 1) {
        d[Ctrl::internal_name(g)] = row[col];
      } else {
        d[Ctrl::internal_name(g)] = vec_ro(Vec2(row[col], row[col + 1]));
      }
      col += w;
    }
    return d;
  }, "The quantities of the last step the paper plots, by name.");
  cls.def_property_readonly("tau", [](const Ctrl& c) {
    check_not_busy(&c, "tau");
    return vec_ro(c.output().tau);
  }, "The torque of the last step.");
  cls.def_property_readonly_static("n_adaptive_parameters",
                                   [](py::object) { return Ctrl::kAdaptiveParameters; });
  cls.def_property_readonly_static("n_nodes", [](py::object) { return Ctrl::kNodes; });
  cls.def("__repr__", [](py::object self) {
    return cname + "(params=" + std::string(py::repr(self.attr("params"))) + ")";
  });
  cls.def("__copy__", [](const Ctrl& v) {
    check_not_busy(&v, "copy");
    return Ctrl(v);
  });
  cls.def("__deepcopy__", [](const Ctrl& v, py::dict) {
    check_not_busy(&v, "copy");
    return Ctrl(v);
  }, py::arg("memo"));
}


// Binders defined in bind_backstepping.cpp and bind_fv.cpp.
void bind_backstepping_all(py::module_& m);
void bind_fv_all(py::module_& m);
void bind_bench_all(py::module_& m);  // bind_bench.cpp: time_step, bench_inputs

}  // namespace armctl_py
