// armctl/simulator.hpp — the closed loop of sec. 4: a sampled controller on the continuous plant.
//
// The controller runs once per control period dt with τ held in between (zero-order hold); the
// plant state x = (q, q̇, ω) advances by `substeps` classical RK4 steps per period:
//   q̇ = q̇,  q̈ = M⁻¹(τ − f(t, ω) − C q̇ − G),  ω̇ = 𝓜 ω
// Samples k = 0..n at t_k = k dt, n = round(duration / dt): at each, the state is recorded, the
// controller computes τ_k (and advances its adaptive laws), and τ_k, f(t_k, ω_k), the true lumped
// uncertainty and the controller's internals are recorded. Output storage is provided by the
// caller (SimOutputView) or allocated once before the loop (simulate()); the loop allocates
// nothing. A non-finite plant state stops the run with Status::diverged and the step index.
#pragma once

#include <cstdint>

#include "armctl/disturbance.hpp"
#include "armctl/model.hpp"
#include "armctl/reference.hpp"

namespace armctl {

/// Caps of SimSettings, enforced by invalid_field() (and stated by the Python messages).
inline constexpr int kMaxSubsteps = 1000000;   ///< substeps ≤ 10⁶
inline constexpr double kMaxPeriods = 1e9;     ///< duration / dt ≤ 10⁹ control periods

/// Settings of one closed-loop run (sec. 4.1 initial state).
struct SimSettings {
  double dt = 1e-3;           ///< control period (s), finite, > 0 and ≤ kMaxDt
  int substeps = 4;           ///< RK4 steps per control period, 1 ≤ substeps ≤ kMaxSubsteps
  double duration = 20.0;     ///< simulated time (s), finite, ≥ dt, duration/dt ≤ kMaxPeriods
  Vec2 q0 = Vec2(0.3, 0.7);   ///< q(0) (rad)
  Vec2 qd0 = Vec2(0.0, 0.0);  ///< q̇(0) (rad/s)

  /// duration/dt <= kMaxPeriods (the output of a run stays addressable).
  static bool periods_ok(const SimSettings& s) noexcept { return s.duration / s.dt <= kMaxPeriods; }

  /// The field list (fields.hpp). The whole object is checked at once, so the order in which
  /// fields were assigned does not matter.
  template <class V>
  static void visit_fields(V&& v) {
    using fields::field;
    using S = SimSettings;
    v(field("dt", &S::dt, fields::range(0.0, false, kMaxDt, true,
                                        "finite, > 0 and <= 3600 s (kMaxDt)"),
            "s", "control period (not in the paper: it simulates continuous time)", ""));
    static_assert(kMaxSubsteps == 1000000, "the rule text below states kMaxSubsteps");
    v(field("substeps", &S::substeps, fields::int_range(1, kMaxSubsteps, "an int in [1, 1000000]"),
            "1", "RK4 steps of the plant per control period (not in the paper)", ""));
    v(field("duration", &S::duration,
            fields::at_least("dt", "finite, >= dt and at most 1e9 control periods "
                                   "(duration/dt <= 1e9)"),
            "s", "simulated time", "sec. 4")
          .also(&S::periods_ok));
    v(field("q0", &S::q0, fields::finite(), "rad", "initial joint angles q(0)", "sec. 4.1"));
    v(field("qd0", &S::qd0, fields::finite(), "rad/s", "initial joint velocities qd(0)",
            "sec. 4.1"));
  }
};

/// Number of control periods n (samples are k = 0..n).
inline std::int64_t n_periods(const SimSettings& s) noexcept {
  return static_cast<std::int64_t>(std::llround(s.duration / s.dt));
}

/// Bytes of the output a run of `s` records: n + 1 rows of t, nine 2-vectors and `internals`
/// doubles (what simulate() allocates, and what the Python binding checks against its memory
/// budget before allocating anything). Valid settings only.
inline double output_bytes(const SimSettings& s, int internals) noexcept {
  return (static_cast<double>(n_periods(s)) + 1.0) * (1.0 + 18.0 + internals) * sizeof(double);
}

/// The default poll hook of simulate_into: never asks the run to stop.
struct NoPoll {
  constexpr bool operator()() const noexcept { return true; }
};

/// RK4 steps between two calls of the poll hook of simulate_into (a few milliseconds of work).
inline constexpr std::int64_t kPollInterval = 65536;

using RowMat2 = Eigen::Matrix<double, Eigen::Dynamic, 2, Eigen::RowMajor>;
using RowMatX = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

/// Caller-owned output storage: rows k = 0..n (n + 1 rows), row-major, as NumPy lays out
/// (n + 1, 2) arrays. `internals` has one column per internal coefficient of the controller.
struct SimOutputView {
  using Map2 = Eigen::Map<RowMat2>;
  using MapX = Eigen::Map<RowMatX>;
  using MapV = Eigen::Map<Eigen::VectorXd>;
  MapV t{nullptr, 0};
  Map2 q{nullptr, 0, 2}, qd{nullptr, 0, 2}, omega{nullptr, 0, 2};
  Map2 xd{nullptr, 0, 2}, xd_dot{nullptr, 0, 2}, xd_ddot{nullptr, 0, 2};
  Map2 tau{nullptr, 0, 2}, f{nullptr, 0, 2}, mu{nullptr, 0, 2};
  MapX internals{nullptr, 0, 0};
};

/// How a run ended.
struct SimStatus {
  Status status = Status::ok;
  std::int64_t failed_step = -1;  ///< the sample index where the run stopped, −1 when ok
  std::int64_t rows = 0;          ///< rows of the output that hold data
};

namespace detail {
struct PlantState {
  Vec2 q, qd, omega;
};
inline PlantState plant_rate(const ArmParams& arm, const DisturbanceParams& dist, double t,
                             const PlantState& x, const Vec2& tau) noexcept {
  return PlantState{x.qd, forward_dynamics(arm, x.q, x.qd, tau, disturbance(dist, t, x.omega)),
                    exo_rate(dist, x.omega)};
}
inline PlantState axpy(const PlantState& x, double h, const PlantState& k) noexcept {
  return PlantState{x.q + h * k.q, x.qd + h * k.qd, x.omega + h * k.omega};
}

/// The plant rate with the time-dependent disturbance f_d already evaluated: the same
/// arithmetic as plant_rate (f = F ω + f_d), without re-evaluating sin/cos of time.
inline PlantState plant_rate_fd(const ArmParams& arm, const DisturbanceParams& dist,
                                const Vec2& fd, const PlantState& x, const Vec2& tau) noexcept {
  return PlantState{x.qd, forward_dynamics(arm, x.q, x.qd, tau, dist.F * x.omega + fd),
                    exo_rate(dist, x.omega)};
}
}  // namespace detail

/// One classical RK4 step of length h of the plant with τ held; (q, q̇, ω) updated in place.
/// Fast path: f_d is evaluated once per distinct stage time (t, t + h/2 for stages 2 and 3,
/// t + h), the three in one vectorised sin/cos call; results are identical to evaluating
/// f(t, ω) at each stage.
inline void rk4_step(const ArmParams& arm, const DisturbanceParams& dist, double t, double h,
                     const Vec2& tau, Vec2& q, Vec2& qd, Vec2& omega) noexcept {
  using detail::axpy;
  using detail::plant_rate_fd;
  const double freq = dist.fd_frequency;
  const double arg[3] = {freq * t, freq * (t + 0.5 * h), freq * (t + h)};
  double sn[3], cs[3];
  detail::sincos_n<3>(arg, sn, cs);
  const Vec2 fd0(dist.fd_amplitude(0) * sn[0], dist.fd_amplitude(1) * cs[0]);
  const Vec2 fdm(dist.fd_amplitude(0) * sn[1], dist.fd_amplitude(1) * cs[1]);
  const Vec2 fd1(dist.fd_amplitude(0) * sn[2], dist.fd_amplitude(1) * cs[2]);
  const detail::PlantState x{q, qd, omega};
  const detail::PlantState k1 = plant_rate_fd(arm, dist, fd0, x, tau);
  const detail::PlantState k2 = plant_rate_fd(arm, dist, fdm, axpy(x, 0.5 * h, k1), tau);
  const detail::PlantState k3 = plant_rate_fd(arm, dist, fdm, axpy(x, 0.5 * h, k2), tau);
  const detail::PlantState k4 = plant_rate_fd(arm, dist, fd1, axpy(x, h, k3), tau);
  const double w = h / 6.0;
  q = x.q + w * (k1.q + 2.0 * k2.q + 2.0 * k3.q + k4.q);
  qd = x.qd + w * (k1.qd + 2.0 * k2.qd + 2.0 * k3.qd + k4.qd);
  omega = x.omega + w * (k1.omega + 2.0 * k2.omega + 2.0 * k3.omega + k4.omega);
}

/// Runs the closed loop into caller-owned storage `out` (n + 1 rows, see SimOutputView; the
/// internals map must have Controller::Output::kInternals columns, or 0 columns to skip them).
/// The controller is used as it is (call reset() first for a fresh run). Never allocates.
/// `poll` is called every kPollInterval RK4 steps; when it returns false the run stops with
/// Status::interrupted (a noexcept functor; the default NoPoll never stops the run).
template <class Controller, class Reference, class Poll = NoPoll>
inline SimStatus simulate_into(const ArmParams& arm, const DisturbanceParams& dist,
                               const Reference& reference, Controller& ctrl,
                               const SimSettings& set, SimOutputView& out,
                               Poll&& poll = Poll{}) noexcept {
  SimStatus st;
  if (invalid_field(set) || invalid_field(arm) || invalid_field(dist)) {
    st.status = Status::invalid_parameter;
    return st;
  }
  const std::int64_t n = n_periods(set);
  const bool sized = out.t.size() >= n + 1 && out.q.rows() >= n + 1 && out.qd.rows() >= n + 1 &&
                     out.omega.rows() >= n + 1 && out.xd.rows() >= n + 1 &&
                     out.xd_dot.rows() >= n + 1 && out.xd_ddot.rows() >= n + 1 &&
                     out.tau.rows() >= n + 1 && out.f.rows() >= n + 1 && out.mu.rows() >= n + 1 &&
                     (out.internals.cols() == 0 ||
                      (out.internals.rows() >= n + 1 &&
                       out.internals.cols() == Controller::Output::kInternals));
  if (!sized) {
    st.status = Status::invalid_parameter;
    return st;
  }
  const bool internals = out.internals.cols() > 0;
  Vec2 q = set.q0, qd = set.qd0, omega = dist.omega0, tau;
  const double h = set.dt / set.substeps;
  std::int64_t work = 0;  // RK4 steps since the last poll
  for (std::int64_t k = 0; k <= n; ++k) {
    const double t = double(k) * set.dt;
    if (!(all_finite(q) && all_finite(qd) && all_finite(omega))) {
      st.status = Status::diverged;
      st.failed_step = k;
      return st;
    }
    const ReferenceSample ref = reference.sample(t);
    const Status s = ctrl.step(t, q, qd, ref, set.dt, tau);
    if (s != Status::ok) {
      st.status = s;
      st.failed_step = k;
      return st;
    }
    out.t(k) = t;
    out.q.row(k) = q.transpose();
    out.qd.row(k) = qd.transpose();
    out.omega.row(k) = omega.transpose();
    out.xd.row(k) = ref.xd.transpose();
    out.xd_dot.row(k) = ref.xd_dot.transpose();
    out.xd_ddot.row(k) = ref.xd_ddot.transpose();
    out.tau.row(k) = tau.transpose();
    out.f.row(k) = disturbance(dist, t, omega).transpose();
    out.mu.row(k) = ctrl.lumped_uncertainty(arm, t, q, qd, ref).transpose();
    if (internals) ctrl.write_internals(out.internals.row(k).data());
    st.rows = k + 1;
    if (k == n) break;
    for (int i = 0; i < set.substeps; ++i) {
      rk4_step(arm, dist, t + i * h, h, tau, q, qd, omega);
      if (++work == kPollInterval) {
        work = 0;
        if (!poll()) {
          st.status = Status::interrupted;
          st.failed_step = k + 1;
          return st;
        }
      }
    }
  }
  return st;
}

/// Where a run continued segment by segment stands: the next sample index k and the plant
/// state (q, q̇, ω) at t_k. The controller's adaptive state lives in the controller itself.
/// A run cut into segments with the overload below is bit-identical to one simulate_into()
/// over the whole duration: each segment performs the same operations in the same order (the
/// sampled loop of sec. 4 with τ held over the period and RK4 substeps), it only records the
/// rows of its own range.
struct SimCursor {
  std::int64_t k = 0;          ///< next sample to compute (0 before the first segment)
  Vec2 q = Vec2::Zero(), qd = Vec2::Zero(), omega = Vec2::Zero();  ///< plant state at t_k
  bool started = false;        ///< false: the first segment starts from set.q0, set.qd0, dist.omega0
  bool done = false;           ///< the last sample k = n was computed, or the run stopped
  SimStatus status;            ///< ok, or why the run stopped (failed_step is the sample index)
};

/// Runs the next at most `max_rows` samples of the closed loop from `cur` (samples k .. k + rows
/// − 1, clipped at n), writing them to rows 0 .. rows − 1 of `out` (which needs ≥ max_rows rows,
/// see SimOutputView), then advances `cur`. Returns the status of this segment; `rows` is the
/// number of rows written. A stopped or finished cursor writes nothing. Never allocates, never
/// throws: the long-horizon runs keep only per-window summaries of these rows.
template <class Controller, class Reference>
inline SimStatus simulate_into(const ArmParams& arm, const DisturbanceParams& dist,
                               const Reference& reference, Controller& ctrl,
                               const SimSettings& set, SimCursor& cur, std::int64_t max_rows,
                               SimOutputView& out) noexcept {
  SimStatus st;
  if (invalid_field(set) || invalid_field(arm) || invalid_field(dist) || max_rows < 1) {
    st.status = Status::invalid_parameter;
    return st;
  }
  const bool sized = out.t.size() >= max_rows && out.q.rows() >= max_rows &&
                     out.qd.rows() >= max_rows && out.omega.rows() >= max_rows &&
                     out.xd.rows() >= max_rows && out.xd_dot.rows() >= max_rows &&
                     out.xd_ddot.rows() >= max_rows && out.tau.rows() >= max_rows &&
                     out.f.rows() >= max_rows && out.mu.rows() >= max_rows &&
                     (out.internals.cols() == 0 ||
                      (out.internals.rows() >= max_rows &&
                       out.internals.cols() == Controller::Output::kInternals));
  if (!sized) {
    st.status = Status::invalid_parameter;
    return st;
  }
  if (cur.done) {  // nothing more to run: the run's status, no rows
    st.status = cur.status.status;
    st.failed_step = cur.status.failed_step;
    return st;
  }
  if (!cur.started) {
    cur.k = 0;
    cur.q = set.q0;
    cur.qd = set.qd0;
    cur.omega = dist.omega0;
    cur.started = true;
  }
  const std::int64_t n = n_periods(set);
  const std::int64_t k0 = cur.k;
  const std::int64_t k_last = (n - k0 < max_rows - 1) ? n : k0 + max_rows - 1;
  const bool internals = out.internals.cols() > 0;
  Vec2 q = cur.q, qd = cur.qd, omega = cur.omega, tau;
  const double h = set.dt / set.substeps;
  std::int64_t k = k0;
  bool finished = false;  // sample n computed
  for (; k <= k_last; ++k) {
    const double t = double(k) * set.dt;  // the same t_k as simulate_into() above
    if (!(all_finite(q) && all_finite(qd) && all_finite(omega))) {
      st.status = Status::diverged;
      st.failed_step = k;
      break;
    }
    const ReferenceSample ref = reference.sample(t);
    const Status s = ctrl.step(t, q, qd, ref, set.dt, tau);
    if (s != Status::ok) {
      st.status = s;
      st.failed_step = k;
      break;
    }
    const std::int64_t r = k - k0;
    out.t(r) = t;
    out.q.row(r) = q.transpose();
    out.qd.row(r) = qd.transpose();
    out.omega.row(r) = omega.transpose();
    out.xd.row(r) = ref.xd.transpose();
    out.xd_dot.row(r) = ref.xd_dot.transpose();
    out.xd_ddot.row(r) = ref.xd_ddot.transpose();
    out.tau.row(r) = tau.transpose();
    out.f.row(r) = disturbance(dist, t, omega).transpose();
    out.mu.row(r) = ctrl.lumped_uncertainty(arm, t, q, qd, ref).transpose();
    if (internals) ctrl.write_internals(out.internals.row(r).data());
    st.rows = r + 1;
    if (k == n) {
      finished = true;
      break;
    }
    for (int i = 0; i < set.substeps; ++i) {
      rk4_step(arm, dist, t + i * h, h, tau, q, qd, omega);  // zero-order hold of τ_k
    }
  }
  cur.q = q;
  cur.qd = qd;
  cur.omega = omega;
  if (st.status != Status::ok) {
    cur.k = k;
    cur.done = true;
    cur.status = st;
  } else if (finished) {
    cur.k = n + 1;
    cur.done = true;
  } else {
    cur.k = k;  // k_last + 1: the loop ran to its end
  }
  return st;
}

/// Owned results of a run: the same arrays as SimOutputView, allocated once before the loop.
struct SimResult {
  SimStatus status;
  Eigen::VectorXd t;
  RowMat2 q, qd, omega, xd, xd_dot, xd_ddot, tau, f, mu;
  RowMatX internals;
};

/// Runs the closed loop with owned storage (allocated here, before the loop). For C++ users;
/// the Python binding writes straight into NumPy arrays through simulate_into().
template <class Controller, class Reference>
inline SimResult simulate(const ArmParams& arm, const DisturbanceParams& dist,
                          const Reference& reference, Controller& ctrl, const SimSettings& set) {
  SimResult r;
  const std::int64_t rows = invalid_field(set) ? 0 : n_periods(set) + 1;
  r.t.resize(rows);
  for (RowMat2* m : {&r.q, &r.qd, &r.omega, &r.xd, &r.xd_dot, &r.xd_ddot, &r.tau, &r.f, &r.mu})
    m->resize(rows, 2);
  r.internals.resize(rows, Controller::Output::kInternals);
  SimOutputView v;
  new (&v.t) SimOutputView::MapV(r.t.data(), rows);
  auto remap = [rows](SimOutputView::Map2& m, RowMat2& src) {
    new (&m) SimOutputView::Map2(src.data(), rows, 2);
  };
  remap(v.q, r.q);
  remap(v.qd, r.qd);
  remap(v.omega, r.omega);
  remap(v.xd, r.xd);
  remap(v.xd_dot, r.xd_dot);
  remap(v.xd_ddot, r.xd_ddot);
  remap(v.tau, r.tau);
  remap(v.f, r.f);
  remap(v.mu, r.mu);
  new (&v.internals) SimOutputView::MapX(r.internals.data(), rows, Controller::Output::kInternals);
  r.status = simulate_into(arm, dist, reference, ctrl, set, v);
  return r;
}

}  // namespace armctl
