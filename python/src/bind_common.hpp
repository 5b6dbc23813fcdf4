// bind_common.hpp — private to the armctl_core module: conversion helpers and checked-field
// binders shared by its translation units (armctl_core.cpp, bind_backstepping.cpp, bind_fv.cpp).
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cstring>
#include <string>
#include <utility>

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
// Conversion helpers
// ---------------------------------------------------------------------------------------------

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
    if (v == -1.0 && PyErr_Occurred()) throw py::error_already_set();
  } else {
    py::array arr = as_real_array(obj, name);
    if (arr.ndim() != 0) {
      throw py::value_error(std::string(name) + ": expected a scalar, got shape " +
                            shape_str(arr));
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
// Checked fields: every setter validates the whole struct and rejects (keeping the old value)
// with a ValueError that names the field and what it must be.
// ---------------------------------------------------------------------------------------------

template <class T>
void check_or_throw(const T& v, const char* cls, const char* field, const char* requirement) {
  if (const char* bad = invalid_field(v)) {
    throw py::value_error(std::string(cls) + "." + bad + ": invalid value (" +
                          (std::strcmp(bad, field) == 0 ? requirement : "see its docs") + ")");
  }
}

template <class T, class Cls>
void scalar_field(Cls& cls, const char* cname, const char* name, double T::*m, const char* req,
                  const char* doc) {
  cls.def_property(
      name, [m](const T& s) { return s.*m; },
      [m, cname, name, req](T& s, py::handle v) {
        T copy = s;
        copy.*m = to_scalar(v, (std::string(cname) + "." + name).c_str(), false);
        check_or_throw(copy, cname, name, req);
        s = copy;
      },
      doc);
}

template <class T, class Cls, int R, int C>
void matrix_field(Cls& cls, const char* cname, const char* name,
                  Eigen::Matrix<double, R, C> T::*m, const char* doc) {
  constexpr int CS = (C == 1 ? 0 : C);
  cls.def_property(
      name, [m](const T& s) { return to_numpy_ro(s.*m, C == 1); },
      [m, cname, name](T& s, py::handle v) {
        T copy = s;
        copy.*m = to_fixed<R, CS>(v, (std::string(cname) + "." + name).c_str());
        check_or_throw(copy, cname, name, "finite");
        s = copy;
      },
      (std::string(doc) + " (read-only copy; assign the whole array to change it)").c_str());
}

// Keyword constructor: default-construct, then assign each keyword through its checked setter.
template <class T, class Cls>
void kwargs_init(Cls& cls, const char* cname) {
  cls.def(py::init([cname](py::kwargs kw) {
            T value{};
            py::object self = py::cast(&value, py::return_value_policy::reference);
            for (auto item : kw) {
              const std::string key = py::str(item.first);
              if (!py::hasattr(py::type::of(self), key.c_str()) || key.rfind("_", 0) == 0) {
                throw py::type_error(std::string(cname) + ": unknown field '" + key + "'");
              }
              self.attr(key.c_str()) = item.second;
            }
            return value;
          }),
          "Construct with defaults; any field can be given by keyword.");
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

inline void raise_for_status(armctl::Status s, double t) {
  using armctl::Status;
  switch (s) {
    case Status::ok: return;
    case Status::invalid_dt: throw py::value_error("dt: must be finite and > 0");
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



template <int N, int In>
py::object bind_network(py::module_& m, py::dict& registry) {
  using Net = armctl::RbfNetwork<N, In>;
  const std::string name = "RbfNetwork_N" + std::to_string(N) + "_In" + std::to_string(In);
  py::class_<Net> cls(m, name.c_str(),
                      "Gaussian RBF network S_j(x) = exp(-|x - c_j|^2 / (2 b_j^2)) (sec. 2.2), "
                      "N nodes on In inputs fixed at compile time.");
  cls.def(py::init([](py::object centres, py::object widths, double width) {
            if (!(std::isfinite(width) && width > 0.0))
              throw py::value_error("RbfNetwork.width: must be finite and > 0");
            Net net(width);
            if (!centres.is_none())
              net.set_centres(to_fixed<In, N>(centres, "RbfNetwork.centres"));
            if (!widths.is_none()) {
              if (!net.set_widths(to_fixed<N, 0>(widths, "RbfNetwork.widths")))
                throw py::value_error("RbfNetwork.widths: every width must be finite and > 0");
            }
            return net;
          }),
          py::arg("centres") = py::none(), py::arg("widths") = py::none(),
          py::arg("width") = 2.0,
          "centres: (In, N), column j is c_j (default: every coordinate of c_j is "
          "-1.5 + 3 j/(N-1)); widths: (N,), default all `width` (2.0).");
  cls.def_property(
      "centres", [](const Net& n) { return to_numpy_ro(n.centres(), false); },
      [](Net& n, py::handle v) { n.set_centres(to_fixed<In, N>(v, "RbfNetwork.centres")); },
      "Centres (In, N), column j is c_j (read-only copy; assign the whole array).");
  cls.def_property(
      "widths", [](const Net& n) { return to_numpy_ro(n.widths(), true); },
      [](Net& n, py::handle v) {
        if (!n.set_widths(to_fixed<N, 0>(v, "RbfNetwork.widths")))
          throw py::value_error("RbfNetwork.widths: every width must be finite and > 0");
      },
      "Widths b_j (N,) (read-only copy; assign the whole array).");
  cls.def_property_readonly_static("n_nodes", [](py::object) { return N; });
  cls.def_property_readonly_static("n_inputs", [](py::object) { return In; });
  cls.def(
      "evaluate",
      [](const Net& n, py::handle x) {
        const auto v = to_fixed<In, 0>(x, "x");
        Eigen::Matrix<double, N, 1> s = n.evaluate(v);
        py::array_t<double> out(N);
        std::memcpy(out.mutable_data(), s.data(), sizeof(double) * N);
        return out;
      },
      py::arg("x"), "S(x) (N,) for the input x (In,).");
  cls.def("__copy__", [](const Net& v) { return Net(v); });
  cls.def("__deepcopy__", [](const Net& v, py::dict) { return Net(v); }, py::arg("memo"));
  registry[py::make_tuple(N, In)] = cls;
  return cls;
}

template <class Ctrl>
py::dict simulate_py(Ctrl& ctrl, const armctl::ArmParams& arm,
                     const armctl::DisturbanceParams& dist,
                     const armctl::SinusoidReference& ref, const armctl::SimSettings& set) {
  check_or_throw(arm, "ArmParams", "", "");
  check_or_throw(dist, "DisturbanceParams", "", "");
  check_or_throw(ref, "SinusoidReference", "", "");
  if (const char* bad = armctl::invalid_field(set)) {
    throw py::value_error(std::string("SimSettings.") + bad + ": invalid value");
  }
  const std::int64_t rows = armctl::n_periods(set) + 1;
  constexpr int K = Ctrl::Output::kInternals;
  auto make2 = [rows]() { return py::array_t<double>({py::ssize_t(rows), py::ssize_t(2)}); };
  py::array_t<double> t({py::ssize_t(rows)});
  py::array_t<double> q = make2(), qd = make2(), omega = make2(), xd = make2(), xd_dot = make2(),
                      xd_ddot = make2(), tau = make2(), f = make2(), mu = make2();
  py::array_t<double> internals({py::ssize_t(rows), py::ssize_t(K)});
  armctl::SimOutputView v;
  using M2 = armctl::SimOutputView::Map2;
  new (&v.t) armctl::SimOutputView::MapV(t.mutable_data(), rows);
  new (&v.q) M2(q.mutable_data(), rows, 2);
  new (&v.qd) M2(qd.mutable_data(), rows, 2);
  new (&v.omega) M2(omega.mutable_data(), rows, 2);
  new (&v.xd) M2(xd.mutable_data(), rows, 2);
  new (&v.xd_dot) M2(xd_dot.mutable_data(), rows, 2);
  new (&v.xd_ddot) M2(xd_ddot.mutable_data(), rows, 2);
  new (&v.tau) M2(tau.mutable_data(), rows, 2);
  new (&v.f) M2(f.mutable_data(), rows, 2);
  new (&v.mu) M2(mu.mutable_data(), rows, 2);
  new (&v.internals) armctl::SimOutputView::MapX(internals.mutable_data(), rows, K);
  armctl::SimStatus st;
  {
    py::gil_scoped_release release;
    st = armctl::simulate_into(arm, dist, ref, ctrl, set, v);
  }
  py::dict out;
  py::slice keep(0, st.rows, 1);
  auto put = [&](const char* key, py::array_t<double>& a) { out[key] = a[keep]; };
  put("t", t);
  put("q", q);
  put("qd", qd);
  put("omega", omega);
  put("xd", xd);
  put("xd_dot", xd_dot);
  put("xd_ddot", xd_ddot);
  put("tau", tau);
  put("f", f);
  put("mu", mu);
  py::object inter = internals[keep];
  int col = 0;
  for (int g = 0; g < Ctrl::kInternalGroups; ++g) {
    const int w = Ctrl::internal_width(g);
    if (w == 1) {
      out[Ctrl::internal_name(g)] = inter[py::make_tuple(py::slice(py::none(), py::none(), py::none()), col)];
    } else {
      out[Ctrl::internal_name(g)] = inter[py::make_tuple(py::slice(py::none(), py::none(), py::none()), py::slice(col, col + w, 1))];
    }
    col += w;
  }
  out["status"] = armctl::status_name(st.status);
  out["failed_step"] = st.failed_step;
  return out;
}

/// Registers the `simulate` overload for controller type Ctrl (one overload per bound type).
template <class Ctrl>
void def_simulate(py::module_& m, const char* doc = "") {
  m.def(
      "simulate",
      [](Ctrl& ctrl, const armctl::ArmParams& arm, const armctl::DisturbanceParams& dist,
         const armctl::SinusoidReference& ref, const armctl::SimSettings& set) {
        return simulate_py(ctrl, arm, dist, ref, set);
      },
      py::arg("controller"), py::arg("arm") = armctl::ArmParams{},
      py::arg("disturbance") = armctl::DisturbanceParams{},
      py::arg("reference") = armctl::SinusoidReference{},
      py::arg("settings") = armctl::SimSettings{}, doc);
}

template <class Ctrl, class Cls>
void bind_common_controller(Cls& cls, const char* pname) {
  using Params = typename Ctrl::Params;
  cls.def(py::init([pname](const Params& p) {
            check_or_throw(p, pname, "", "");
            return Ctrl(p);
          }),
          py::arg("params") = Params{}, "A controller with these (constant) parameters.");
  cls.def(
      "step",
      [](Ctrl& c, py::handle t, py::handle q, py::handle qd, py::handle ref, py::handle dt) {
        const double tt = to_scalar(t, "t");
        const Vec2 qv = to_vec2(q, "q"), qdv = to_vec2(qd, "qd");
        const armctl::ReferenceSample r = to_reference(ref);
        const double h = to_scalar(dt, "dt", false);
        if (!(std::isfinite(h) && h > 0.0)) throw py::value_error("dt: must be finite and > 0");
        Vec2 tau;
        raise_for_status(c.step(tt, qv, qdv, r, h, tau), tt);
        return vec_rw(tau);
      },
      py::arg("t"), py::arg("q"), py::arg("qd"), py::arg("reference"), py::arg("dt"),
      "One control step: tau (2,) from time t (s), q, qd (2,), the reference sample and the "
      "control period dt (s). tau uses the current estimates; then the adaptive laws advance by "
      "one forward-Euler step of dt. Bad input raises ValueError/TypeError and leaves the "
      "adaptive state unchanged.");
  cls.def("reset", &Ctrl::reset, "Back to the initial estimates of the parameters.");
  // Live views, not copies: a write through them (every field setter validates) takes effect at
  // the next step, so no write is ever silently lost. Snapshot with copy.copy(ctrl.state).
  cls.def_property(
      "params",
      py::cpp_function([](Ctrl& c) -> Params& { return c.mutable_params(); },
                       py::return_value_policy::reference_internal),
      [pname](Ctrl& c, const Params& p) {
        check_or_throw(p, pname, "", "");
        c.mutable_params() = p;
      },
      "The controller's parameters (a live view: validated writes take effect at the next "
      "step; assign a whole params object to replace them).");
  cls.def_property(
      "state",
      py::cpp_function([](Ctrl& c) -> typename Ctrl::State& { return c.mutable_state(); },
                       py::return_value_policy::reference_internal),
      [](Ctrl& c, const typename Ctrl::State& s) { c.mutable_state() = s; },
      "The adaptive state (a live view; copy.copy(ctrl.state) takes a snapshot, and assigning a "
      "state object restores one).");
  cls.def(
      "lumped_uncertainty",
      [](const Ctrl& c, const armctl::ArmParams& arm, py::handle t, py::handle q, py::handle qd,
         py::handle ref) {
        check_or_throw(arm, "ArmParams", "", "");
        return vec_rw(c.lumped_uncertainty(arm, to_scalar(t, "t"), to_vec2(q, "q"),
                                           to_vec2(qd, "qd"), to_reference(ref)));
      },
      py::arg("arm"), py::arg("t"), py::arg("q"), py::arg("qd"), py::arg("reference"),
      "The true lumped uncertainty the controller compensates, computed with the true arm.");
  cls.def_property_readonly("internals", [](const Ctrl& c) {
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
  cls.def_property_readonly("tau", [](const Ctrl& c) { return vec_ro(c.output().tau); },
                            "The torque of the last step.");
  cls.def_property_readonly_static("n_adaptive_parameters",
                                   [](py::object) { return Ctrl::kAdaptiveParameters; });
  cls.def_property_readonly_static("n_nodes", [](py::object) { return Ctrl::kNodes; });
  cls.def("__copy__", [](const Ctrl& v) { return Ctrl(v); });
  cls.def("__deepcopy__", [](const Ctrl& v, py::dict) { return Ctrl(v); }, py::arg("memo"));
}


// Binders defined in bind_backstepping.cpp and bind_fv.cpp.
void bind_backstepping_all(py::module_& m);
void bind_fv_all(py::module_& m);
void bind_bench_all(py::module_& m);  // bind_bench.cpp: time_step, bench_inputs

}  // namespace armctl_py
