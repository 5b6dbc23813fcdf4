// bind_mujoco.cpp — the module armctl_mujoco: the closed loop of a compiled 2-link controller
// around MuJoCo (the mujoco wheel's libmujoco), run in C++ with the GIL released.
//
// A module of its own, so that armctl_core never needs libmujoco: it is built when CMake finds
// the mujoco wheel (its C headers and libmujoco.so) and loads libmujoco from the installed
// wheel ($ORIGIN/mujoco). It takes the controller objects of armctl_core (pybind11 shares
// their types between the two modules) and MuJoCo's model by the address of the Python
// MjModel, kept alive by the caller; python/armctl/mujoco_plant.py, simulate_mujoco(...,
// loop="cpp"), is the front end: it checks the arguments, sets the model's timestep and
// integrator, and builds the result. The loop is that of simulate_mujoco's Python loop:
// at t_k = k dt read q, q̇, sample the reference, step the controller; hold τ over `substeps`
// MuJoCo steps with qfrc_applied = τ − f(t, ω) (eq. 1, the disturbance of sec. 4 refreshed
// every substep), ω advanced by the exact propagator Φ = exp(M_exo h) the caller passes.
#include <mujoco/mujoco.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <cmath>
#include <cstdint>
#include <string>

#include "armctl/armctl.hpp"
#include "armctl/quintic_trajectory.hpp"
#include "armctl/spline_trajectory.hpp"

namespace py = pybind11;

namespace {

using armctl::Mat2;
using armctl::Vec2;

armctl::ReferenceSample sample_of(const armctl::SinusoidReference& r, double t) {
  return r.sample(t);
}
template <class Traj>
armctl::ReferenceSample sample_of(const Traj& r, double t) {
  return sample(r, t);
}

struct Outputs {
  py::array_t<double> t, q, qd, omega, xd, xd_dot, xd_ddot, tau, f;
  explicit Outputs(py::ssize_t rows)
      : t({rows}), q({rows, py::ssize_t(2)}), qd({rows, py::ssize_t(2)}),
        omega({rows, py::ssize_t(2)}), xd({rows, py::ssize_t(2)}), xd_dot({rows, py::ssize_t(2)}),
        xd_ddot({rows, py::ssize_t(2)}), tau({rows, py::ssize_t(2)}), f({rows, py::ssize_t(2)}) {}
};

struct LoopSettings {
  double dt;
  int substeps;
  std::int64_t steps;
  Vec2 q0, qd0;
  bool disturbed;
  armctl::DisturbanceParams dist;
  Mat2 phi;  // exp(M_exo h)
};

// The loop; returns (status name, failed_step, rows kept). No allocation, GIL released.
template <class Ctrl, class Ref>
py::tuple run(Ctrl& ctrl, const Ref& ref, const mjModel* m, const LoopSettings& s, Outputs& o) {
  mjData* d = mj_makeData(m);
  if (d == nullptr) throw std::runtime_error("mj_makeData failed");
  mj_resetData(m, d);
  for (int j = 0; j < 2; ++j) {
    d->qpos[j] = s.q0(j);
    d->qvel[j] = s.qd0(j);
  }
  mj_forward(m, d);
  double *t_o = o.t.mutable_data(), *q_o = o.q.mutable_data(), *qd_o = o.qd.mutable_data(),
         *w_o = o.omega.mutable_data(), *xd_o = o.xd.mutable_data(),
         *xdd_o = o.xd_dot.mutable_data(), *xddd_o = o.xd_ddot.mutable_data(),
         *tau_o = o.tau.mutable_data(), *f_o = o.f.mutable_data();
  const char* status = "ok";
  std::int64_t failed = -1, k = 0;
  const double h = s.dt / s.substeps;
  Vec2 omega = s.dist.omega0;
  auto force = [&](double t) {
    return s.disturbed ? armctl::disturbance(s.dist, t, omega) : Vec2(Vec2::Zero());
  };
  {
    py::gil_scoped_release release;
    for (k = 0; k <= s.steps; ++k) {
      const double t = static_cast<double>(k) * s.dt;
      const Vec2 q(d->qpos[0], d->qpos[1]), qd(d->qvel[0], d->qvel[1]);
      if (d->warning[mjWARN_BADQACC].number > 0 || !armctl::all_finite(q) ||
          !armctl::all_finite(qd)) {
        status = "diverged";
        failed = k;
        break;
      }
      const armctl::ReferenceSample r = sample_of(ref, t);
      Vec2 tau;
      const armctl::Status st = ctrl.step(t, q, qd, r, s.dt, tau);
      if (st != armctl::Status::ok) {
        status = armctl::status_name(st);
        failed = k;
        break;
      }
      const Vec2 f = force(t);
      t_o[k] = t;
      for (int j = 0; j < 2; ++j) {
        q_o[2 * k + j] = q(j);
        qd_o[2 * k + j] = qd(j);
        w_o[2 * k + j] = omega(j);
        xd_o[2 * k + j] = r.xd(j);
        xdd_o[2 * k + j] = r.xd_dot(j);
        xddd_o[2 * k + j] = r.xd_ddot(j);
        tau_o[2 * k + j] = tau(j);
        f_o[2 * k + j] = f(j);
      }
      if (k == s.steps) break;
      for (int i = 0; i < s.substeps; ++i) {
        const Vec2 fi = force(t + i * h);
        d->qfrc_applied[0] = tau(0) - fi(0);
        d->qfrc_applied[1] = tau(1) - fi(1);
        mj_step(m, d);
        omega = s.phi * omega;
      }
    }
  }
  mj_deleteData(d);
  const std::int64_t rows = failed >= 0 ? failed : k + 1;
  return py::make_tuple(status, failed, rows);
}

template <class Ctrl>
bool try_controller(py::handle c, py::handle ref, const mjModel* m, const LoopSettings& s,
                    Outputs& o, py::tuple& result) {
  if (!py::isinstance<Ctrl>(c)) return false;
  Ctrl& ctrl = c.cast<Ctrl&>();
  if (py::isinstance<armctl::SinusoidReference>(ref)) {
    result = run(ctrl, ref.cast<const armctl::SinusoidReference&>(), m, s, o);
  } else if (py::isinstance<armctl::QuinticTrajectory<2>>(ref)) {
    result = run(ctrl, ref.cast<const armctl::QuinticTrajectory<2>&>(), m, s, o);
  } else if (py::isinstance<armctl::SplineTrajectory<2>>(ref)) {
    result = run(ctrl, ref.cast<const armctl::SplineTrajectory<2>&>(), m, s, o);
  } else {
    throw py::type_error("reference: the C++ loop takes armctl_core.SinusoidReference, "
                         "QuinticTrajectory2 or SplineTrajectory2; use loop='python' for others");
  }
  return true;
}

Vec2 vec2(py::handle v, const char* name) {
  auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(v);
  if (!a || a.ndim() != 1 || a.shape(0) != 2) {
    throw py::value_error(std::string(name) + ": expected shape (2,)");
  }
  return Vec2(a.data()[0], a.data()[1]);
}

}  // namespace

PYBIND11_MODULE(armctl_mujoco, mod) {
  mod.doc() = "The C++ closed loop of an armctl_core controller around MuJoCo (libmujoco), GIL "
              "released; use armctl.mujoco_plant.simulate_mujoco(..., loop='cpp').";
  py::module_::import("armctl_core");  // the controller and trajectory types
  mod.attr("MUJOCO_VERSION") = mj_versionString();
  mod.def(
      "run_loop",
      [](py::handle controller, std::uintptr_t model_address, py::handle reference, double dt,
         int substeps, std::int64_t steps, py::handle q0, py::handle qd0, py::handle dist,
         py::handle phi) {
        const auto* m = reinterpret_cast<const mjModel*>(model_address);
        if (m == nullptr || m->nq != 2 || m->nv != 2) {
          throw py::value_error("model: the C++ loop takes a 2-joint MuJoCo model (nq = nv = 2)");
        }
        LoopSettings s{dt, substeps, steps, vec2(q0, "q0"), vec2(qd0, "qd0"), !dist.is_none(),
                       armctl::DisturbanceParams{}, Mat2::Identity()};
        if (s.disturbed) {
          s.dist = dist.cast<armctl::DisturbanceParams>();
          auto p = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(phi);
          if (!p || p.ndim() != 2 || p.shape(0) != 2 || p.shape(1) != 2) {
            throw py::value_error("phi: expected shape (2, 2)");
          }
          s.phi << p.at(0, 0), p.at(0, 1), p.at(1, 0), p.at(1, 1);
        }
        Outputs o(static_cast<py::ssize_t>(steps + 1));
        py::tuple r;
        const bool known =
            try_controller<armctl::FVController<7>>(controller, reference, m, s, o, r) ||
            try_controller<armctl::BacksteppingController<7>>(controller, reference, m, s, o,
                                                              r) ||
            try_controller<armctl::PDController>(controller, reference, m, s, o, r) ||
            try_controller<armctl::ComputedTorqueController>(controller, reference, m, s, o,
                                                             r) ||
            try_controller<armctl::ZeroController>(controller, reference, m, s, o, r);
        if (!known) {
          throw py::type_error("controller: the C++ loop takes armctl_core's FVController, "
                               "BacksteppingController (N = 7), PDController, "
                               "ComputedTorqueController or ZeroController; use loop='python' "
                               "for others");
        }
        py::dict out;
        const py::ssize_t rows = r[2].cast<py::ssize_t>();
        const py::slice keep(0, rows, 1);
        out["t"] = o.t[keep];
        out["q"] = o.q[keep];
        out["qd"] = o.qd[keep];
        out["omega"] = o.omega[keep];
        out["xd"] = o.xd[keep];
        out["xd_dot"] = o.xd_dot[keep];
        out["xd_ddot"] = o.xd_ddot[keep];
        out["tau"] = o.tau[keep];
        out["f"] = o.f[keep];
        out["status"] = r[0];
        out["failed_step"] = r[1];
        return out;
      },
      py::arg("controller"), py::arg("model_address"), py::arg("reference"), py::arg("dt"),
      py::arg("substeps"), py::arg("steps"), py::arg("q0"), py::arg("qd0"),
      py::arg("disturbance"), py::arg("phi"),
      "The closed loop (see the module doc); returns the arrays t, q, qd, omega, xd, xd_dot, "
      "xd_ddot, tau, f, and status, failed_step.");
}
