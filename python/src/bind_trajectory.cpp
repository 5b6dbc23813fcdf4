// bind_trajectory.cpp — the trajectory types (quintic_trajectory.hpp, spline_trajectory.hpp)
// bound for NJ in kJointCounts: `QuinticTrajectory7`, `SplineTrajectory7`, ... and the dicts
// `QuinticTrajectory_[n]`, `SplineTrajectory_[n]` (the module's Name_ scheme, keyed by the
// joint count). A problem found at configure time (bad waypoint, non-finite value, wrong shape)
// raises ValueError with the C++ problem text; nothing is constructed.
//
// sample(t) returns a tuple (xd, xd_dot, xd_ddot) of float64 arrays (n,), which every bound
// controller's step accepts as its reference; sample_many(ts) evaluates a whole time grid with
// the GIL released, returning three (len(ts), n) arrays.
#include <string>
#include <utility>

#include "armctl/quintic_trajectory.hpp"
#include "armctl/spline_trajectory.hpp"
#include "bind_common.hpp"

namespace armctl_py {
namespace {

/// Joint counts bound to Python: the paper's arm and the 6- and 7-joint robots.
using kJointCounts = std::integer_sequence<int, 2, 6, 7>;

template <int NJ>
py::array vec_n(const Eigen::Matrix<double, NJ, 1>& v) {
  py::array_t<double> a({py::ssize_t(NJ)});
  for (int j = 0; j < NJ; ++j) a.mutable_data()[j] = v(j);
  return std::move(a);
}

template <int NJ>
py::tuple sample_tuple(const armctl::ReferenceSampleT<NJ>& r) {
  return py::make_tuple(vec_n<NJ>(r.xd), vec_n<NJ>(r.xd_dot), vec_n<NJ>(r.xd_ddot));
}

// (xd, xd_dot, xd_ddot), each (len(ts), NJ), sampled with the GIL released.
template <int NJ, class Traj>
py::tuple sample_many(const Traj& traj, py::handle ts_obj) {
  py::array arr = as_real_array(ts_obj, "t");
  if (arr.ndim() != 1) {
    throw py::value_error("t: expected a 1-D array of times, got shape " + shape_str(arr));
  }
  auto ts = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(arr);
  if (!ts) throw py::error_already_set();
  const py::ssize_t n = ts.shape(0);
  py::array_t<double> xd({n, py::ssize_t(NJ)}), xdd({n, py::ssize_t(NJ)}),
      xddd({n, py::ssize_t(NJ)});
  const double* t = ts.data();
  double *p = xd.mutable_data(), *v = xdd.mutable_data(), *a = xddd.mutable_data();
  {
    py::gil_scoped_release release;
    for (py::ssize_t i = 0; i < n; ++i) {
      const auto r = sample(traj, t[i]);
      for (int j = 0; j < NJ; ++j) {
        p[i * NJ + j] = r.xd(j);
        v[i * NJ + j] = r.xd_dot(j);
        a[i * NJ + j] = r.xd_ddot(j);
      }
    }
  }
  return py::make_tuple(xd, xdd, xddd);
}

armctl::SplineBoundary to_boundary(py::handle b) {
  if (py::isinstance<armctl::SplineBoundary>(b)) return b.cast<armctl::SplineBoundary>();
  if (py::isinstance<py::str>(b)) {
    const std::string s = py::str(b);
    if (s == "clamped") return armctl::SplineBoundary::clamped;
    if (s == "natural") return armctl::SplineBoundary::natural;
    throw py::value_error("boundary: expected 'clamped' or 'natural', got '" + s + "'");
  }
  throw py::type_error("boundary: expected 'clamped', 'natural' or a SplineBoundary, got " +
                       type_name(b));
}

/// The class `<kind><NJ>` (e.g. QuinticTrajectory7) of the trajectory type Traj of NJ joints,
/// registered in `all` under NJ, with what every trajectory class has: the doc `doc` (its "{n}"
/// replaced by NJ), `dof`, sample(t) and sample_many(t) (both through the free function
/// sample(traj, t)) and __repr__ "<kind><NJ>(<repr_args(traj)>)". The caller adds the
/// type's constructor and properties.
template <int NJ, class Traj, class ReprArgs>
py::class_<Traj> trajectory_class(py::module_& m, py::dict& all, const char* kind,
                                  std::string doc, ReprArgs repr_args) {
  const std::string name = kind + std::to_string(NJ);
  for (std::string::size_type p; (p = doc.find("{n}")) != std::string::npos;)
    doc.replace(p, 3, std::to_string(NJ));
  py::class_<Traj> c(m, name.c_str(), doc.c_str());
  c.def_property_readonly_static("dof", [](py::object) { return NJ; });
  c.def("sample",
        [](const Traj& q, Real t) { return sample_tuple<NJ>(sample(q, to_scalar(t, "t", false))); },
        py::arg("t"), "(xd, xd_dot, xd_ddot), each (n,), at time t [s].");
  c.def("sample_many", [](const Traj& q, py::handle ts) { return sample_many<NJ>(q, ts); },
        py::arg("t"), "(xd, xd_dot, xd_ddot), each (len(t), n), at the times t [s].");
  c.def("__repr__",
        [name, repr_args](const Traj& q) { return name + "(" + repr_args(q) + ")"; });
  all[py::int_(NJ)] = c;
  return c;
}

template <int NJ>
void bind_quintic(py::module_& m, py::dict& all) {
  using Q = armctl::QuinticTrajectory<NJ>;
  py::class_<Q> c = trajectory_class<NJ, Q>(
      m, all, "QuinticTrajectory",
      "Minimum-jerk move of {n} joints from q0 at t0 to q1 at t1 (quintic_trajectory.hpp): "
      "x_d = q0 + (q1 - q0)(10u^3 - 15u^4 + 6u^5), u = (t - t0)/(t1 - t0); holds q0 before t0 "
      "and q1 after t1.",
      [](const Q& q) {
        return "t0=" + armctl::detail::shortest_text(q.t0) +
               ", t1=" + armctl::detail::shortest_text(q.t1);
      });
  c.def(py::init([](Vec q0, Vec q1, Real t0, Real t1) {
          Q q;
          q.q0 = to_fixed<NJ, 0>(q0, "q0", false);
          q.q1 = to_fixed<NJ, 0>(q1, "q1", false);
          q.t0 = to_scalar(t0, "t0", false);
          q.t1 = to_scalar(t1, "t1", false);
          const std::string why = q.problem();
          if (!why.empty()) throw py::value_error(why);
          return q;
        }),
        py::arg("q0"), py::arg("q1"), py::arg("t0"), py::arg("t1"),
        "q0, q1: start and end positions (n,) [rad]; t0 < t1: start and end times [s].");
  c.def_property_readonly("q0", [](const Q& q) { return vec_n<NJ>(q.q0); });
  c.def_property_readonly("q1", [](const Q& q) { return vec_n<NJ>(q.q1); });
  c.def_property_readonly("t0", [](const Q& q) { return q.t0; });
  c.def_property_readonly("t1", [](const Q& q) { return q.t1; });
}

template <int NJ>
void bind_spline(py::module_& m, py::dict& all) {
  using S = armctl::SplineTrajectory<NJ>;
  auto boundary_name = [](const S& s) {
    return s.boundary() == armctl::SplineBoundary::clamped ? "clamped" : "natural";
  };
  py::class_<S> c = trajectory_class<NJ, S>(
      m, all, "SplineTrajectory",
      "Cubic spline of {n} joints through timed waypoints (spline_trajectory.hpp); clamped "
      "(zero end velocities) or natural (zero end accelerations); holds the end positions "
      "outside [t_0, t_K].",
      [boundary_name](const S& s) {
        return "waypoints=" + std::to_string(s.waypoint_count()) + ", boundary='" +
               boundary_name(s) + "'";
      });
  c.def(py::init([](py::handle times_obj, py::handle pos_obj, py::handle boundary) {
          py::array ta = as_real_array(times_obj, "times");
          if (ta.ndim() != 1) {
            throw py::value_error("times: expected a 1-D array (one time per waypoint), got "
                                  "shape " + shape_str(ta));
          }
          py::array pa = as_real_array(pos_obj, "positions");
          if (pa.ndim() != 2 || pa.shape(0) != ta.shape(0) || pa.shape(1) != NJ) {
            throw py::value_error("positions: expected shape " +
                                  want_shape(int(ta.shape(0)), NJ) +
                                  " (one row of " + std::to_string(NJ) +
                                  " joint positions per waypoint), got " + shape_str(pa));
          }
          auto t = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(ta);
          auto p = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(pa);
          if (!t || !p) throw py::error_already_set();
          std::string why;
          auto s = S::build(t.data(), p.data(), int(t.shape(0)), to_boundary(boundary), &why);
          if (!s) throw py::value_error(why);
          return std::move(*s);
        }),
        py::arg("times"), py::arg("positions"), py::arg("boundary") = "clamped",
        "times (K+1,) strictly increasing [s]; positions (K+1, n) [rad]; boundary 'clamped' "
        "(default) or 'natural'.");
  c.def_property_readonly("waypoint_count", &S::waypoint_count);
  c.def_property_readonly("boundary", boundary_name);
  c.def_property_readonly("times", [](const S& s) {
    py::array_t<double> a({py::ssize_t(s.waypoint_count())});
    for (int k = 0; k < s.waypoint_count(); ++k) a.mutable_data()[k] = s.time(k);
    return a;
  });
  auto rows = [](const S& s, bool moments) {
    py::array_t<double> a({py::ssize_t(s.waypoint_count()), py::ssize_t(NJ)});
    for (int k = 0; k < s.waypoint_count(); ++k) {
      const auto r = moments ? s.moment(k) : s.position(k);
      for (int j = 0; j < NJ; ++j) a.mutable_data()[k * NJ + j] = r(j);
    }
    return a;
  };
  c.def_property_readonly("positions", [rows](const S& s) { return rows(s, false); });
  c.def_property_readonly("moments", [rows](const S& s) { return rows(s, true); },
                          "Second derivatives S''(t_k) at the waypoints (K+1, n).");
}

template <int... NJ>
void bind_all(py::module_& m, std::integer_sequence<int, NJ...>) {
  py::dict quintics, splines;
  (bind_quintic<NJ>(m, quintics), ...);
  (bind_spline<NJ>(m, splines), ...);
  m.attr("QuinticTrajectory_") = quintics;
  m.attr("SplineTrajectory_") = splines;
  py::list counts;
  (counts.append(NJ), ...);
  m.attr("TRAJECTORY_JOINT_COUNTS") = py::tuple(counts);
}

}  // namespace

void bind_trajectories(py::module_& m) {
  py::enum_<armctl::SplineBoundary> b(m, "SplineBoundary",
                                      "End conditions of a spline (spline_trajectory.hpp).");
  b.value("clamped", armctl::SplineBoundary::clamped, "zero velocity at both ends")
      .value("natural", armctl::SplineBoundary::natural, "zero acceleration at both ends");
  strict_enum<armctl::SplineBoundary>(b, "SplineBoundary");
  bind_all(m, kJointCounts{});
}

}  // namespace armctl_py
