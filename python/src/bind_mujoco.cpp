// bind_mujoco.cpp — the module armctl_mujoco: the closed loop of a compiled controller of n
// joints (the 2-link arm's, or a Pinocchio model's) around MuJoCo (the mujoco wheel's
// libmujoco), run in C++ with the GIL released.
//
// A module of its own, so that armctl_core never needs libmujoco: it is built when CMake finds
// the mujoco wheel (its C headers and libmujoco.so) and loads libmujoco from the installed
// wheel ($ORIGIN/mujoco). It takes the controller objects of armctl_core (pybind11 shares
// their types between the two modules) and MuJoCo's model by the address of the Python
// MjModel, kept alive by the caller; python/armctl/mujoco_plant.py, simulate_mujoco(...,
// loop="cpp"), is the front end: it checks the arguments, sets the model's timestep and
// integrator, and builds the result. The loop is that of simulate_mujoco's Python loop:
// at t_k = k dt read q, q̇, sample the reference, step the controller; hold τ over `substeps`
// MuJoCo steps with qfrc_applied = τ − f(t, ω) (eq. 1, the disturbance f = F ω + f_d(t) of
// sec. 4 (eq. 2) refreshed every substep), ω advanced by the exact propagator Φ = exp(𝓜 h)
// the caller passes.
//
// Which controllers: the list kLoops below, one line per (model, node counts); a type of that
// list that armctl_core does not bind (6 joints, another node count) simply never matches.
// With Pinocchio (ARMCTL_WITH_PINOCCHIO) the list also holds the laws on PinocchioModel<n>.
#include <mujoco/mujoco.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <cmath>
#include <cstdint>
#include <string>
#include <typeinfo>

#include "armctl/armctl.hpp"
#include "armctl/quintic_trajectory.hpp"
#include "armctl/spline_trajectory.hpp"
#ifdef ARMCTL_WITH_PINOCCHIO
#include "armctl/pinocchio_model.hpp"
#endif

namespace py = pybind11;

namespace {

template <int NJ>
using Vec = armctl::Vec<NJ>;
template <int NJ>
using Mat = armctl::Mat<NJ>;

/// True when armctl_core binds T (py::isinstance<T> throws for a type nobody registered).
template <class T>
bool bound() {
  return py::detail::get_type_info(typeid(T)) != nullptr;
}
template <class T>
bool is_bound_instance(py::handle h) {
  return bound<T>() && py::isinstance<T>(h);
}

template <int NJ>
armctl::ReferenceSampleT<NJ> sample_of(const armctl::SinusoidReferenceT<NJ>& r, double t) {
  return r.sample(t);
}
template <class Traj>
auto sample_of(const Traj& r, double t) -> decltype(sample(r, t)) {
  return sample(r, t);
}

/// The NumPy outputs, allocated before the loop (GIL held): t (rows,), the signals (rows, n),
/// omega (rows, n), the controller's internals (rows, K) when recorded (else (0, K)).
struct Outputs {
  py::array_t<double> t, q, qd, omega, xd, xd_dot, xd_ddot, tau, f, internals;
  Outputs(py::ssize_t rows, py::ssize_t n, py::ssize_t k, bool record_internals)
      : t({rows}), q({rows, n}), qd({rows, n}), omega({rows, n}), xd({rows, n}),
        xd_dot({rows, n}), xd_ddot({rows, n}), tau({rows, n}), f({rows, n}),
        internals({record_internals ? rows : py::ssize_t(0), k}) {}
};

/// The run's settings of NJ joints (the disturbance of NJ joints, DisturbanceParamsT<NJ>).
template <int NJ>
struct LoopSettings {
  double dt;
  int substeps;
  std::int64_t steps;
  Vec<NJ> q0, qd0;
  bool disturbed;
  armctl::DisturbanceParamsT<NJ> dist;
  Mat<NJ> phi;  // exp(𝓜 h), h = dt / substeps
  bool record_internals;
};

struct LoopEnd {
  const char* status;
  std::int64_t failed, rows;
};

/// The loop. No allocation after mj_makeData (before the GIL is released), no exception.
template <class Ctrl, class Ref>
LoopEnd run(Ctrl& ctrl, const Ref& ref, const mjModel* m, const LoopSettings<Ctrl::kDof>& s,
            Outputs& o) {
  constexpr int NJ = Ctrl::kDof;
  constexpr int K = Ctrl::Output::kInternals;
  mjData* d = mj_makeData(m);
  if (d == nullptr) throw std::runtime_error("mj_makeData failed");
  mj_resetData(m, d);
  for (int j = 0; j < NJ; ++j) {
    d->qpos[j] = s.q0(j);
    d->qvel[j] = s.qd0(j);
  }
  mj_forward(m, d);
  double *t_o = o.t.mutable_data(), *q_o = o.q.mutable_data(), *qd_o = o.qd.mutable_data(),
         *w_o = o.omega.mutable_data(), *xd_o = o.xd.mutable_data(),
         *xdd_o = o.xd_dot.mutable_data(), *xddd_o = o.xd_ddot.mutable_data(),
         *tau_o = o.tau.mutable_data(), *f_o = o.f.mutable_data(),
         *in_o = o.internals.mutable_data();
  const char* status = "ok";
  std::int64_t failed = -1, k = 0;
  const double h = s.dt / s.substeps;
  Vec<NJ> omega = s.dist.omega0;
  auto force = [&](double t) {  // f(t, ω) = F ω + f_d(t), eq. (2)
    return s.disturbed ? armctl::disturbance(s.dist, t, omega) : Vec<NJ>(Vec<NJ>::Zero());
  };
  {
    py::gil_scoped_release release;
    for (k = 0; k <= s.steps; ++k) {
      const double t = static_cast<double>(k) * s.dt;
      Vec<NJ> q, qd;
      for (int j = 0; j < NJ; ++j) {
        q(j) = d->qpos[j];
        qd(j) = d->qvel[j];
      }
      if (d->warning[mjWARN_BADQACC].number > 0 || !armctl::all_finite(q) ||
          !armctl::all_finite(qd)) {
        status = "diverged";
        failed = k;
        break;
      }
      const armctl::ReferenceSampleT<NJ> r = sample_of(ref, t);
      Vec<NJ> tau;
      const armctl::Status st = ctrl.step(t, q, qd, r, s.dt, tau);
      if (st != armctl::Status::ok) {
        status = armctl::status_name(st);
        failed = k;
        break;
      }
      const Vec<NJ> f = force(t);
      t_o[k] = t;
      for (int j = 0; j < NJ; ++j) {
        q_o[NJ * k + j] = q(j);
        qd_o[NJ * k + j] = qd(j);
        w_o[NJ * k + j] = omega(j);
        xd_o[NJ * k + j] = r.xd(j);
        xdd_o[NJ * k + j] = r.xd_dot(j);
        xddd_o[NJ * k + j] = r.xd_ddot(j);
        tau_o[NJ * k + j] = tau(j);
        f_o[NJ * k + j] = f(j);
      }
      if (K > 0 && s.record_internals) ctrl.write_internals(in_o + K * k);
      if (k == s.steps) break;
      for (int i = 0; i < s.substeps; ++i) {
        const Vec<NJ> fi = force(t + i * h);
        for (int j = 0; j < NJ; ++j) d->qfrc_applied[j] = tau(j) - fi(j);
        mj_step(m, d);
        omega = s.phi * omega;  // ω(t + h) = exp(𝓜 h) ω(t), sec. 4
      }
    }
  }
  mj_deleteData(d);
  return {status, failed, failed >= 0 ? failed : k + 1};
}

template <int NJ>
Vec<NJ> vec_of(py::handle v, const char* name) {
  auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(v);
  if (!a || a.ndim() != 1 || a.shape(0) != NJ) {
    throw py::value_error(std::string(name) + ": expected shape (" + std::to_string(NJ) + ",)");
  }
  Vec<NJ> out;
  for (int j = 0; j < NJ; ++j) out(j) = a.data()[j];
  return out;
}

/// What run_loop was given, before the controller's type is known.
struct Args {
  py::handle controller, reference, dist, phi;
  const mjModel* m;
  double dt;
  int substeps;
  std::int64_t steps;
  py::handle q0, qd0;
  bool record_internals;
};

/// The result dict of a finished loop (the rows it kept).
template <class Ctrl>
py::dict result_of(const Outputs& o, const LoopEnd& e, bool record_internals) {
  py::dict out;
  const py::slice keep(0, e.rows, 1);
  const py::array_t<double>* const signals[] = {&o.t,  &o.q,       &o.qd,       &o.omega, &o.xd,
                                                 &o.xd_dot, &o.xd_ddot, &o.tau, &o.f};
  const char* const names[] = {"t", "q", "qd", "omega", "xd", "xd_dot", "xd_ddot", "tau", "f"};
  for (int i = 0; i < 9; ++i) out[names[i]] = (*signals[i])[keep];
  py::dict internals;
  if (record_internals) {  // by name, as the controller's `internals` property names them
    const py::object rows = o.internals[keep];
    const py::slice all{py::none(), py::none(), py::none()};
    int col = 0;
    for (int g = 0; g < Ctrl::kInternalGroups; ++g) {
      const int w = Ctrl::internal_width(g);
      internals[Ctrl::internal_name(g)] =
          w == 1 ? rows[py::make_tuple(all, col)]
                 : rows[py::make_tuple(all, py::slice(col, col + w, 1))];
      col += w;
    }
  }
  out["internals"] = internals;
  out["status"] = e.status;
  out["failed_step"] = e.failed;
  return out;
}

template <class Ctrl, class Ref>
bool try_reference(Ctrl& ctrl, const Args& a, const LoopSettings<Ctrl::kDof>& s,
                   py::dict& result) {
  if (!is_bound_instance<Ref>(a.reference)) return false;
  Outputs o(static_cast<py::ssize_t>(a.steps + 1), Ctrl::kDof, Ctrl::Output::kInternals,
            a.record_internals);
  const LoopEnd e = run(ctrl, a.reference.cast<const Ref&>(), a.m, s, o);
  result = result_of<Ctrl>(o, e, a.record_internals);
  return true;
}

/// The loop of controller type Ctrl, when the controller is one (else false).
template <class Ctrl>
bool try_controller(const Args& a, py::dict& result) {
  constexpr int NJ = Ctrl::kDof;
  if (!is_bound_instance<Ctrl>(a.controller)) return false;
  if (a.m->nq != NJ || a.m->nv != NJ) {
    throw py::value_error("model: the controller has " + std::to_string(NJ) +
                          " joints, the MuJoCo model nq = " + std::to_string(a.m->nq) +
                          ", nv = " + std::to_string(a.m->nv));
  }
  using Dist = armctl::DisturbanceParamsT<NJ>;
  LoopSettings<NJ> s{a.dt,   a.substeps, a.steps,          vec_of<NJ>(a.q0, "q0"),
                     vec_of<NJ>(a.qd0, "qd0"), !a.dist.is_none(), Dist{}, Mat<NJ>::Identity(),
                     a.record_internals};
  if (s.disturbed) {
    if (!is_bound_instance<Dist>(a.dist)) {
      throw py::type_error("disturbance: the C++ loop takes armctl_core's DisturbanceParams" +
                           (NJ == 2 ? std::string() : std::to_string(NJ)) + " (" +
                           std::to_string(NJ) + " joints) or None; use loop='python' for "
                           "others");
    }
    s.dist = a.dist.cast<const Dist&>();
    auto p = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(a.phi);
    if (!p || p.ndim() != 2 || p.shape(0) != NJ || p.shape(1) != NJ) {
      throw py::value_error("phi: expected shape (" + std::to_string(NJ) + ", " +
                            std::to_string(NJ) + ")");
    }
    for (int i = 0; i < NJ; ++i)
      for (int j = 0; j < NJ; ++j) s.phi(i, j) = p.at(i, j);
  }
  Ctrl& ctrl = a.controller.cast<Ctrl&>();
  const bool known = try_reference<Ctrl, armctl::SinusoidReferenceT<NJ>>(ctrl, a, s, result) ||
                     try_reference<Ctrl, armctl::QuinticTrajectory<NJ>>(ctrl, a, s, result) ||
                     try_reference<Ctrl, armctl::SplineTrajectory<NJ>>(ctrl, a, s, result);
  if (!known) {
    const std::string n = std::to_string(NJ);
    throw py::type_error("reference: the C++ loop takes armctl_core's SinusoidReference" +
                         (NJ == 2 ? std::string() : n) + ", QuinticTrajectory" + n +
                         " or SplineTrajectory" + n + " (" + n +
                         " joints); use loop='python' for others");
  }
  return true;
}

// --- the controllers the loop takes -----------------------------------------------------------

template <class... C>
struct List {};
template <class... A, class... B>
List<A..., B...> operator+(List<A...>, List<B...>);

/// The laws on one model: FV and backstepping for each node count N in Ns, PD, computed torque.
template <class Model, int... Ns>
using ModelLaws =
    List<armctl::FVController<Ns, Model>..., armctl::BacksteppingController<Ns, Model>...,
         armctl::PDControllerT<Model>, armctl::ComputedTorqueControllerT<Model>>;

// One line per (model, node counts): a type armctl_core does not bind never matches, so a
// line may name more than is bound (the 2-link arm binds every N; its C++ loop is kept to
// N = 7). The n-joint laws take armctl_core's own list of n-joint node counts (the CMake list
// ARMCTL_PY_ARM_NODE_COUNTS, passed to both modules).
#ifndef ARMCTL_PY_ARM_NODE_COUNTS
#define ARMCTL_PY_ARM_NODE_COUNTS 7
#endif
using kLoops = decltype(ModelLaws<armctl::ArmParams, 7>{} + List<armctl::ZeroController>{}
#ifdef ARMCTL_WITH_PINOCCHIO
                        + ModelLaws<armctl::PinocchioModel<7>, ARMCTL_PY_ARM_NODE_COUNTS>{}
                        + ModelLaws<armctl::PinocchioModel<6>, ARMCTL_PY_ARM_NODE_COUNTS>{}
#endif
                        );

template <class... C>
bool dispatch(List<C...>, const Args& a, py::dict& result) {
  return (try_controller<C>(a, result) || ...);
}

}  // namespace

PYBIND11_MODULE(armctl_mujoco, mod) {
  mod.doc() = "The C++ closed loop of an armctl_core controller (n joints) around MuJoCo "
              "(libmujoco), GIL released; use armctl.mujoco_plant.simulate_mujoco(..., "
              "loop='cpp').";
  py::module_::import("armctl_core");  // the controller and trajectory types
  mod.attr("MUJOCO_VERSION") = mj_versionString();
#ifdef ARMCTL_WITH_PINOCCHIO
  mod.attr("WITH_PINOCCHIO") = true;
#else
  mod.attr("WITH_PINOCCHIO") = false;
#endif
  mod.def(
      "run_loop",
      [](py::handle controller, std::uintptr_t model_address, py::handle reference, double dt,
         int substeps, std::int64_t steps, py::handle q0, py::handle qd0, py::handle dist,
         py::handle phi, bool record_internals) {
        const auto* m = reinterpret_cast<const mjModel*>(model_address);
        if (m == nullptr) throw py::value_error("model: null MuJoCo model");
        if (!(dt > 0) || substeps < 1 || steps < 0) {
          throw py::value_error("dt > 0, substeps >= 1 and steps >= 0 required");
        }
        const Args a{controller, reference, dist, phi, m, dt, substeps, steps, q0, qd0,
                     record_internals};
        py::dict r;
        if (!dispatch(kLoops{}, a, r)) {
          throw py::type_error("controller: the C++ loop takes armctl_core's FVController, "
                               "BacksteppingController (N = 7), PDController, "
                               "ComputedTorqueController, ZeroController (2 joints) and their "
                               "n-joint versions on a PinocchioModel (FVController7, ...); use "
                               "loop='python' for others");
        }
        return r;
      },
      py::arg("controller"), py::arg("model_address"), py::arg("reference"), py::arg("dt"),
      py::arg("substeps"), py::arg("steps"), py::arg("q0"), py::arg("qd0"),
      py::arg("disturbance"), py::arg("phi"), py::arg("record_internals") = false,
      "The closed loop (see the module doc). controller: armctl_core's controller of n "
      "joints; model_address: MjModel._address (nq = nv = n); reference: the compiled "
      "SinusoidReference<n>, QuinticTrajectory<n> or SplineTrajectory<n>; dt (s), substeps "
      "(MuJoCo steps per period; the model's timestep must be dt / substeps), steps (periods); "
      "q0, qd0 (n,); disturbance: DisturbanceParams<n> or None; phi: exp(Mexo dt / substeps) "
      "(n, n); record_internals: also return the controller's internals. Returns the arrays "
      "t (m,), q, qd, omega, xd, xd_dot, xd_ddot, tau, f (m, n), internals (dict of (m,) or "
      "(m, w)), status, failed_step.");
}
