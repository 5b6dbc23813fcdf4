// armctl/simulator.hpp — the closed loop of sec. 4: a sampled controller on the continuous plant.
//
// The controller runs once per control period dt with τ held in between (zero-order hold); the
// plant state x = (q, q̇, ω) advances by `substeps` classical RK4 steps per period (by default
// the fewest with h = dt/substeps ≤ kMaxStep = 0.25 ms: a fixed integration step whatever the
// rate, see substeps_for_rate and docs/INTEGRATOR.md):
//   q̇ = q̇,  q̈ = M⁻¹(τ − f(t, ω) − C q̇ − G),  ω̇ = 𝓜 ω
// with the linear exosystem advanced exactly (ω(t + s) = e^{𝓜 s} ω(t), see rk4_step).
// Samples k = 0..n at t_k = k dt, n = round(duration / dt): at each, the state is recorded, the
// controller computes τ_k (and advances its adaptive laws), and τ_k, f(t_k, ω_k), the true lumped
// uncertainty and the controller's internals are recorded. Output storage is provided by the
// caller (SimOutputView) or allocated once before the loop (simulate()); the loop allocates
// nothing. A non-finite plant state stops the run with Status::diverged and the step index.
//
// Generic over the joint count n (the controller's kDof), the plant model (any model type of
// docs/DESIGN.md, "n joints and other models": ArmParams is the paper's arm), the controller's
// nominal model (inside its params) and the trajectory type T (sampled by `T::sample(t)` or the
// free function `sample(const T&, t)`; SinusoidReferenceT<n> by default). For n = 2 with
// ArmParams every type keeps its name (SimSettings, SimOutputView, SimCursor, SimResult) and
// every result is unchanged bit for bit.
#pragma once

#include <cmath>
#include <cstdint>
#include <type_traits>
#include <utility>

#include "armctl/disturbance.hpp"
#include "armctl/model.hpp"
#include "armctl/trajectory.hpp"

namespace armctl {

/// Caps of SimSettings, enforced by invalid_field() (and stated by the Python messages).
inline constexpr int kMaxSubsteps = 1000000;   ///< substeps ≤ 10⁶
inline constexpr double kMaxPeriods = 1e9;     ///< duration / dt ≤ 10⁹ control periods
/// Longest RK4 step h (s) of the default substep rule (SimSettings.substeps = 0).
inline constexpr double kMaxStep = 0.25e-3;

/// RK4 steps per control period of the default rule: the fewest m ≥ 1 with h = dt/m ≤
/// kMaxStep, so the integration step stays ≤ 0.25 ms whatever the rate (4 at 1 kHz, the paper
/// study's count; 1 at 10 kHz; 2 at 3 kHz; 14 at 300 Hz; 40 at 100 Hz), capped at
/// kMaxSubsteps. The ratio dt/kMaxStep is taken up to a relative 10⁻¹² so that dt = 1 ms gives
/// exactly 4 whatever its last bit. `dt`: the control period (s), finite and > 0 (anything
/// else gives 1; invalid_field rejects such settings anyway).
inline int substeps_for_rate(double dt) noexcept {
  const double m = std::ceil(dt / kMaxStep * (1.0 - 1e-12));
  if (!(m > 1.0)) return 1;  // also NaN
  return m < double(kMaxSubsteps) ? static_cast<int>(m) : kMaxSubsteps;
}

/// Settings of one closed-loop run of NJ joints (sec. 4.1 initial state; for n ≠ 2 the
/// paper's q(0) = [0.3, 0.7] repeated over the joints — set q0 to a robot's own configuration).
template <int NJ>
struct SimSettingsT {
  static constexpr int kDof = NJ;
  double dt = 1e-3;             ///< control period (s), finite, > 0 and ≤ kMaxDt
  /// RK4 steps per control period, 0 ≤ substeps ≤ kMaxSubsteps; 0 (the default): from the
  /// rate, substeps_for_rate(dt) (h ≤ kMaxStep); see steps_per_period().
  int substeps = 0;
  double duration = 20.0;       ///< simulated time (s), finite, ≥ dt, duration/dt ≤ kMaxPeriods
  Vec<NJ> q0 = default_q0();    ///< q(0) (rad)
  Vec<NJ> qd0 = Vec<NJ>::Zero();  ///< q̇(0) (rad/s)

  /// 0.3 on even joints, 0.7 on odd joints (sec. 4.1's q(0) = [0.3, 0.7] for n = 2).
  static Vec<NJ> default_q0() noexcept {
    Vec<NJ> q;
    for (int i = 0; i < NJ; ++i) q(i) = (i % 2 == 0) ? 0.3 : 0.7;
    return q;
  }

  /// The RK4 steps a period of this run takes: `substeps` when ≥ 1, else the rule's count.
  int steps_per_period() const noexcept {
    return substeps > 0 ? substeps : substeps_for_rate(dt);
  }

  /// duration/dt <= kMaxPeriods (the output of a run stays addressable).
  static bool periods_ok(const SimSettingsT& s) noexcept {
    return s.duration / s.dt <= kMaxPeriods;
  }

  /// The field list (fields.hpp). The whole object is checked at once, so the order in which
  /// fields were assigned does not matter.
  template <class V>
  static void visit_fields(V&& v) {
    auto f = fields::of<SimSettingsT>(v);
    f("dt", &SimSettingsT::dt,
      fields::range(0.0, false, kMaxDt, true, "finite, > 0 and <= 3600 s (kMaxDt)"), "s",
      "control period (not in the paper: it simulates continuous time)", "");
    static_assert(kMaxSubsteps == 1000000, "the rule text below states kMaxSubsteps");
    static_assert(kMaxStep == 0.25e-3, "the meaning text below states kMaxStep");
    f("substeps", &SimSettingsT::substeps,
      fields::int_range(0, kMaxSubsteps, "an int in [0, 1000000]"), "1",
      "RK4 steps of the plant per control period; 0: from the rate, the fewest with "
      "dt/substeps <= 0.25 ms (kMaxStep; not in the paper)",
      "");
    f("duration", &SimSettingsT::duration,
      fields::at_least("dt", "finite, >= dt and at most 1e9 control periods "
                             "(duration/dt <= 1e9)"),
      "s", "simulated time", "sec. 4", &SimSettingsT::periods_ok);
    f("q0", &SimSettingsT::q0, fields::finite(), "rad", "initial joint angles q(0)", "sec. 4.1");
    f("qd0", &SimSettingsT::qd0, fields::finite(), "rad/s", "initial joint velocities qd(0)",
      "sec. 4.1");
  }
};
/// The paper's 2-link run.
using SimSettings = SimSettingsT<2>;

/// Number of control periods n (samples are k = 0..n).
template <int NJ>
inline std::int64_t n_periods(const SimSettingsT<NJ>& s) noexcept {
  return static_cast<std::int64_t>(std::llround(s.duration / s.dt));
}

/// Bytes of the output a run of `s` records when it keeps `columns` doubles a sample (n + 1
/// rows). Valid settings only.
template <int NJ>
inline double output_bytes_columns(const SimSettingsT<NJ>& s, int columns) noexcept {
  return (static_cast<double>(n_periods(s)) + 1.0) * columns * sizeof(double);
}

/// Bytes of the whole output of a run of `s`: n + 1 rows of t, nine NJ-vectors and `internals`
/// doubles (what simulate() allocates, and what the Python binding checks against its memory
/// budget before allocating anything). Valid settings only.
template <int NJ>
inline double output_bytes(const SimSettingsT<NJ>& s, int internals) noexcept {
  return output_bytes_columns(s, 1 + 9 * NJ + internals);
}

/// The default poll hook of simulate_into: never asks the run to stop.
struct NoPoll {
  constexpr bool operator()() const noexcept { return true; }
};

/// RK4 steps between two calls of the poll hook of simulate_into (a few milliseconds of work).
inline constexpr std::int64_t kPollInterval = 65536;

/// Rows of NJ-vectors, row-major as NumPy lays out (rows, NJ) arrays (a column for NJ = 1).
template <int NJ>
using RowMatN = Eigen::Matrix<double, Eigen::Dynamic, NJ, NJ == 1 ? Eigen::ColMajor : Eigen::RowMajor>;
using RowMat2 = RowMatN<2>;
using RowMatX = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

/// Caller-owned output storage: rows k = 0..n (n + 1 rows), row-major, as NumPy lays out
/// (n + 1, NJ) arrays. `internals` has one column per internal coefficient of the controller.
template <int NJ>
struct SimOutputViewT {
  using MapN = Eigen::Map<RowMatN<NJ>>;
  using Map2 = MapN;  ///< the 2-link name of MapN
  using MapX = Eigen::Map<RowMatX>;
  using MapV = Eigen::Map<Eigen::VectorXd>;
  MapV t{nullptr, 0};
  MapN q{nullptr, 0, NJ}, qd{nullptr, 0, NJ}, omega{nullptr, 0, NJ};
  MapN xd{nullptr, 0, NJ}, xd_dot{nullptr, 0, NJ}, xd_ddot{nullptr, 0, NJ};
  MapN tau{nullptr, 0, NJ}, f{nullptr, 0, NJ}, mu{nullptr, 0, NJ};
  MapX internals{nullptr, 0, 0};
};
/// The 2-link arm's output view.
using SimOutputView = SimOutputViewT<2>;

/// How a run ended.
struct SimStatus {
  Status status = Status::ok;
  std::int64_t failed_step = -1;  ///< the sample index where the run stopped, −1 when ok
  std::int64_t rows = 0;          ///< rows of the output that hold data
};

namespace detail {
template <class T, class = void>
struct has_member_sample : std::false_type {};
template <class T>
struct has_member_sample<T, std::void_t<decltype(std::declval<const T&>().sample(0.0))>>
    : std::true_type {};

/// The sample of trajectory `r` at t: its member sample(t) when it has one, else the free
/// function sample(r, t) found by argument-dependent lookup (the trajectory interface).
template <class T>
inline auto sample_reference(const T& r, double t) noexcept {
  if constexpr (has_member_sample<T>::value) {
    return r.sample(t);
  } else {
    return sample(r, t);
  }
}
}  // namespace detail

/// One classical RK4 step of length h of the plant (1) with τ held: (q, q̇, ω) updated in
/// place, `exo` = exo_propagator(dist, h). The linear exosystem ω̇ = 𝓜 ω (sec. 4) does not
/// depend on the arm, so it is advanced exactly, ω(t + s) = e^{𝓜 s} ω(t), and enters the
/// stages as the known time function f_s(t) = F ω(t), like f_d(t): the three distinct stage
/// times t, t + h/2 (stages 2 and 3, one f shared) and t + h need one vectorised sin/cos call
/// and two matrix–vector products for ω; the stages integrate (q, q̇) alone:
///   k_i = (v_i, a_i),  a_i = M⁻¹(q_i)(τ − f(t_i) − C(q_i, v_i) v_i − G(q_i))   (1)
/// This differs from RK4 on the whole state (q, q̇, ω) by less than the integration error
/// (both are fourth order; BENCHMARKS.md states the measured difference).
template <class Plant, int NJ>
inline void rk4_step(const Plant& plant, const DisturbanceParamsT<NJ>& dist,
                     const ExoPropagatorT<NJ>& exo, double t, double h, const Vec<NJ>& tau,
                     Vec<NJ>& q, Vec<NJ>& qd, Vec<NJ>& omega) noexcept {
  const double freq = dist.fd_frequency;
  const double arg[3] = {freq * t, freq * (t + 0.5 * h), freq * (t + h)};
  double sn[3], cs[3];
  detail::sincos_n<3>(arg, sn, cs);
  const Vec<NJ> om_m = exo.half * omega;  // ω(t + h/2)
  const Vec<NJ> om_1 = exo.full * omega;  // ω(t + h)
  const Vec<NJ> f0 = dist.F * omega + disturbance_fd_from(dist, sn[0], cs[0]);  // f(t)
  const Vec<NJ> fm = dist.F * om_m + disturbance_fd_from(dist, sn[1], cs[1]);   // f(t + h/2)
  const Vec<NJ> f1 = dist.F * om_1 + disturbance_fd_from(dist, sn[2], cs[2]);   // f(t + h)
  const double hh = 0.5 * h;
  const Vec<NJ> a1 = forward_dynamics(plant, q, qd, tau, f0);
  const Vec<NJ> v2 = qd + hh * a1;
  const Vec<NJ> a2 = forward_dynamics(plant, Vec<NJ>(q + hh * qd), v2, tau, fm);
  const Vec<NJ> v3 = qd + hh * a2;
  const Vec<NJ> a3 = forward_dynamics(plant, Vec<NJ>(q + hh * v2), v3, tau, fm);
  const Vec<NJ> v4 = qd + h * a3;
  const Vec<NJ> a4 = forward_dynamics(plant, Vec<NJ>(q + h * v3), v4, tau, f1);
  const double w = h / 6.0;
  q = q + w * (qd + 2.0 * v2 + 2.0 * v3 + v4);
  qd = qd + w * (a1 + 2.0 * a2 + 2.0 * a3 + a4);
  omega = om_1;
}

/// The same step with the exosystem's propagator computed here (two small matrix exponentials
/// a call): for a few steps or tests; a loop computes exo_propagator(dist, h) once.
template <class Plant, int NJ>
inline void rk4_step(const Plant& plant, const DisturbanceParamsT<NJ>& dist, double t, double h,
                     const Vec<NJ>& tau, Vec<NJ>& q, Vec<NJ>& qd, Vec<NJ>& omega) noexcept {
  rk4_step(plant, dist, exo_propagator(dist, h), t, h, tau, q, qd, omega);
}

namespace detail {
/// True when map `m` is absent (0 rows: the signal is not recorded) or has at least `rows` rows.
template <class Map>
inline bool absent_or_fits(const Map& m, std::int64_t rows) noexcept {
  return m.rows() == 0 || m.rows() >= rows;
}

/// The output check of both simulate_into overloads: every signal map either absent (0 rows, or
/// 0 columns for the internals) or with ≥ `rows` rows, the internals with kInternals columns.
template <class Controller, int NJ>
inline bool output_fits(const SimOutputViewT<NJ>& out, std::int64_t rows) noexcept {
  const bool internals_ok =
      out.internals.size() == 0 ||
      (out.internals.rows() >= rows && out.internals.cols() == Controller::Output::kInternals);
  return (out.t.size() == 0 || out.t.size() >= rows) && absent_or_fits(out.q, rows) &&
         absent_or_fits(out.qd, rows) && absent_or_fits(out.omega, rows) &&
         absent_or_fits(out.xd, rows) && absent_or_fits(out.xd_dot, rows) &&
         absent_or_fits(out.xd_ddot, rows) && absent_or_fits(out.tau, rows) &&
         absent_or_fits(out.f, rows) && absent_or_fits(out.mu, rows) && internals_ok;
}

/// Which signals a view records (decided once per run, so the loop tests a bool per signal).
struct Recorded {
  bool t, q, qd, omega, xd, xd_dot, xd_ddot, tau, f, mu, internals;
  template <int NJ>
  explicit Recorded(const SimOutputViewT<NJ>& o) noexcept
      : t(o.t.size() > 0), q(o.q.rows() > 0), qd(o.qd.rows() > 0), omega(o.omega.rows() > 0),
        xd(o.xd.rows() > 0), xd_dot(o.xd_dot.rows() > 0), xd_ddot(o.xd_ddot.rows() > 0),
        tau(o.tau.rows() > 0), f(o.f.rows() > 0), mu(o.mu.rows() > 0),
        internals(o.internals.size() > 0) {}
};

/// The sampled loop of sec. 4 shared by both simulate_into overloads: samples k = k .. k_last
/// (row k − k0 of `out`), from the plant state (q, q̇, ω) at t_k, updated in place. `k` ends at
/// the sample where the run stopped or after the last one computed; `finished` tells whether
/// sample n was computed. f and μ are only computed when they are recorded (neither feeds back).
template <class Plant, class Controller, class Reference, class Poll, int NJ>
inline SimStatus sample_loop(const Plant& arm, const DisturbanceParamsT<NJ>& dist,
                             const Reference& reference, Controller& ctrl,
                             const SimSettingsT<NJ>& set, std::int64_t k0, std::int64_t k_last,
                             Vec<NJ>& q, Vec<NJ>& qd, Vec<NJ>& omega, SimOutputViewT<NJ>& out,
                             Poll& poll, std::int64_t& k, bool& finished) noexcept {
  static_assert(Controller::kDof == NJ, "the controller's joint count differs from the run's");
  SimStatus st;
  const Recorded rec(out);
  const std::int64_t n = n_periods(set);
  Vec<NJ> tau;
  const int m = set.steps_per_period();  // substeps, or the rule's count (h ≤ kMaxStep)
  const double h = set.dt / m;
  const ExoPropagatorT<NJ> exo = exo_propagator(dist, h);  // once per run (segment)
  // The plant as the RK4 stages use it: the paper's arm's constant products formed once here
  // (model.hpp, ArmConstants: the same bits), any other model as it is.
  decltype(auto) plant = prepare_dynamics(arm);
  std::int64_t work = 0;  // RK4 steps since the last poll
  finished = false;
  for (k = k0; k <= k_last; ++k) {
    const double t = double(k) * set.dt;
    if (!(all_finite(q) && all_finite(qd) && all_finite(omega))) {
      st.status = Status::diverged;
      st.failed_step = k;
      return st;
    }
    const ReferenceSampleT<NJ> ref = sample_reference(reference, t);
    const Status s = ctrl.step(t, q, qd, ref, set.dt, tau);
    if (s != Status::ok) {
      st.status = s;
      st.failed_step = k;
      return st;
    }
    const std::int64_t r = k - k0;
    if (rec.t) out.t(r) = t;
    if (rec.q) out.q.row(r) = q.transpose();
    if (rec.qd) out.qd.row(r) = qd.transpose();
    if (rec.omega) out.omega.row(r) = omega.transpose();
    if (rec.xd) out.xd.row(r) = ref.xd.transpose();
    if (rec.xd_dot) out.xd_dot.row(r) = ref.xd_dot.transpose();
    if (rec.xd_ddot) out.xd_ddot.row(r) = ref.xd_ddot.transpose();
    if (rec.tau) out.tau.row(r) = tau.transpose();
    if (rec.f) out.f.row(r) = disturbance(dist, t, omega).transpose();
    if (rec.mu) out.mu.row(r) = ctrl.lumped_uncertainty(arm, t, q, qd, ref).transpose();
    if (rec.internals) ctrl.write_internals(out.internals.row(r).data());
    st.rows = r + 1;
    if (k == n) {
      finished = true;
      return st;
    }
    for (int i = 0; i < m; ++i) {
      rk4_step(plant, dist, exo, t + i * h, h, tau, q, qd, omega);  // zero-order hold of τ_k
      if (++work == kPollInterval) {
        work = 0;
        if (!poll()) {
          st.status = Status::interrupted;
          st.failed_step = k + 1;
          ++k;
          return st;
        }
      }
    }
  }
  return st;
}
}  // namespace detail

/// Runs the closed loop into caller-owned storage `out` (n + 1 rows, see SimOutputView; the
/// internals map must have Controller::Output::kInternals columns). A signal whose map is
/// empty (0 rows; 0 columns for the internals) is not recorded, and the true disturbance f and
/// lumped uncertainty μ are then not even computed: recording changes no result, only cost.
/// The controller is used as it is (call reset() first for a fresh run). Never allocates.
/// `poll` is called every kPollInterval RK4 steps; when it returns false the run stops with
/// Status::interrupted (a noexcept functor; the default NoPoll never stops the run).
template <class Plant, class Controller, class Reference, class Poll = NoPoll>
inline SimStatus simulate_into(const Plant& arm, const DisturbanceParamsT<Controller::kDof>& dist,
                               const Reference& reference, Controller& ctrl,
                               const SimSettingsT<Controller::kDof>& set,
                               SimOutputViewT<Controller::kDof>& out,
                               Poll&& poll = Poll{}) noexcept {
  SimStatus st;
  if (invalid_field(set) || invalid_model(arm) || invalid_field(dist)) {
    st.status = Status::invalid_parameter;
    return st;
  }
  const std::int64_t n = n_periods(set);
  if (!detail::output_fits<Controller>(out, n + 1)) {
    st.status = Status::invalid_parameter;
    return st;
  }
  Vec<Controller::kDof> q = set.q0, qd = set.qd0, omega = dist.omega0;
  std::int64_t k;
  bool finished;
  return detail::sample_loop(arm, dist, reference, ctrl, set, 0, n, q, qd, omega, out, poll, k,
                             finished);
}

/// Where a run continued segment by segment stands: the next sample index k and the plant
/// state (q, q̇, ω) at t_k. The controller's adaptive state lives in the controller itself.
/// A run cut into segments with the overload below is bit-identical to one simulate_into()
/// over the whole duration: each segment performs the same operations in the same order (the
/// sampled loop of sec. 4 with τ held over the period and RK4 substeps), it only records the
/// rows of its own range.
template <int NJ>
struct SimCursorT {
  std::int64_t k = 0;          ///< next sample to compute (0 before the first segment)
  Vec<NJ> q = Vec<NJ>::Zero(), qd = Vec<NJ>::Zero(), omega = Vec<NJ>::Zero();  ///< state at t_k
  bool started = false;        ///< false: the first segment starts from set.q0, set.qd0, dist.omega0
  bool done = false;           ///< the last sample k = n was computed, or the run stopped
  SimStatus status;            ///< ok, or why the run stopped (failed_step is the sample index)
};
/// The 2-link arm's cursor.
using SimCursor = SimCursorT<2>;

/// Runs the next at most `max_rows` samples of the closed loop from `cur` (samples k .. k + rows
/// − 1, clipped at n), writing them to rows 0 .. rows − 1 of `out` (which needs ≥ max_rows rows
/// for every signal it records, see SimOutputView), then advances `cur`. Returns the status of
/// this segment; `rows` is the number of rows written. A stopped or finished cursor writes
/// nothing. Never allocates, never throws: the long-horizon runs keep only per-window
/// summaries of these rows.
template <class Plant, class Controller, class Reference>
inline SimStatus simulate_into(const Plant& arm, const DisturbanceParamsT<Controller::kDof>& dist,
                               const Reference& reference, Controller& ctrl,
                               const SimSettingsT<Controller::kDof>& set,
                               SimCursorT<Controller::kDof>& cur, std::int64_t max_rows,
                               SimOutputViewT<Controller::kDof>& out) noexcept {
  SimStatus st;
  if (invalid_field(set) || invalid_model(arm) || invalid_field(dist) || max_rows < 1 ||
      !detail::output_fits<Controller>(out, max_rows)) {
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
  NoPoll poll;
  std::int64_t k;
  bool finished;
  st = detail::sample_loop(arm, dist, reference, ctrl, set, k0, k_last, cur.q, cur.qd, cur.omega,
                           out, poll, k, finished);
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

/// Owned results of a run of NJ joints: the same arrays as SimOutputViewT, allocated once
/// before the loop.
template <int NJ>
struct SimResultT {
  SimStatus status;
  Eigen::VectorXd t;
  RowMatN<NJ> q, qd, omega, xd, xd_dot, xd_ddot, tau, f, mu;
  RowMatX internals;
};
/// The 2-link arm's results.
using SimResult = SimResultT<2>;

/// Runs the closed loop with owned storage (allocated here, before the loop). For C++ users;
/// the Python binding writes straight into NumPy arrays through simulate_into().
template <class Plant, class Controller, class Reference>
inline SimResultT<Controller::kDof> simulate(const Plant& arm,
                                             const DisturbanceParamsT<Controller::kDof>& dist,
                                             const Reference& reference, Controller& ctrl,
                                             const SimSettingsT<Controller::kDof>& set) {
  constexpr int NJ = Controller::kDof;
  using View = SimOutputViewT<NJ>;
  SimResultT<NJ> r;
  const std::int64_t rows = invalid_field(set) ? 0 : n_periods(set) + 1;
  r.t.resize(rows);
  for (RowMatN<NJ>* m :
       {&r.q, &r.qd, &r.omega, &r.xd, &r.xd_dot, &r.xd_ddot, &r.tau, &r.f, &r.mu})
    m->resize(rows, NJ);
  r.internals.resize(rows, Controller::Output::kInternals);
  View v;
  new (&v.t) typename View::MapV(r.t.data(), rows);
  auto remap = [rows](typename View::MapN& m, RowMatN<NJ>& src) {
    new (&m) typename View::MapN(src.data(), rows, NJ);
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
  new (&v.internals) typename View::MapX(r.internals.data(), rows, Controller::Output::kInternals);
  r.status = simulate_into(arm, dist, reference, ctrl, set, v);
  return r;
}

}  // namespace armctl
