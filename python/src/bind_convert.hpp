// bind_convert.hpp — private to armctl_core: Python <-> C++ conversions of arguments (each
// error names the argument), typed argument hints for signatures and stubs, the bound-type
// lookup, and the Status -> exception mapping.
#pragma once

#include <pybind11/eval.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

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

template <class T, class = void>
struct has_params_fn : std::false_type {};
template <class T>
struct has_params_fn<T, std::void_t<decltype(std::declval<const T&>().params())>>
    : std::true_type {};


}  // namespace armctl_py
