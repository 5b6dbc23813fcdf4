// test_step_bits.cpp (doctest) — the cheaper step gives the bits of the step before it.
//
// The step was made cheaper without changing one operation (bench/step_profile.md): S(x)
// written straight into the terms, the exponents computed inside the AVX2 exp kernel, the
// backstepping weight update (9) written straight into the candidate (AVX2 from 8 nodes on,
// with ‖Ŵ‖² in the same pass where Eigen's summation order allows), the input finiteness
// checks in one pass. This test keeps the code path of before callable (FVLawBefore,
// BacksteppingLawBefore, evaluate_before, measurement_fault_before: the laws' torque and adapt
// hooks, the network's evaluation and the input check as they were, copied here verbatim; the
// laws run through the same skeleton) and compares the two bit for bit (memcmp: −0.0 and 0.0
// differ) over 2,000 steps of the benchmark inputs, for every preset (FV, FV hardened,
// FV + observer, backstepping, backstepping + observer, the weight projections, a torque
// limit that freezes the adaptation, non-uniform centres, a non-zero Ŵ(0)), N = 7 and N = 64,
// the 2-link arm and the 3-joint test model, with both SIMD paths: status, τ, every internal of
// the output and every entry of the state after every step. The input check's statuses and
// field names are compared with the check of before for a NaN / ±Inf / huge value in each
// input entry, with and without limits. The kernels of simd_weights.hpp that the step uses for
// Ŵᵀ S and the commit of Ŵ are also compared with Eigen's expressions directly, on weights
// chosen so that any other summation order changes the bits (and with −0, NaN, ±Inf).
#define DOCTEST_CONFIG_IMPLEMENT_WITH_MAIN
#include <doctest/doctest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <utility>
#include <vector>

#include "armctl/armctl.hpp"
#include "armctl/bench_inputs.hpp"
#include "same_bits.hpp"
#include "toy_model.hpp"

namespace {

using armctl::Status;

// ---------------------------------------------------------------------------------------------
// The code path of before, verbatim (only renamed).
// ---------------------------------------------------------------------------------------------

/// RbfNetwork::evaluate as it was: the exponents by Eigen, then detail::exp_block on a padded
/// block and a copy of its head (the uniform-centres shortcut and its members rebuilt from the
/// public centres and widths exactly as set_centres / set_widths compute them).
template <int N, int In>
Eigen::Matrix<double, N, 1> evaluate_before(const armctl::RbfNetwork<N, In>& net,
                                            const Eigen::Matrix<double, In, 1>& x) {
  constexpr int kLanes = 4;
  constexpr int NP = (N + kLanes - 1) / kLanes * kLanes;
  using Padded = Eigen::Array<double, NP, 1>;
  const auto& centres = net.centres();
  Eigen::Matrix<double, NP, In> ct;
  ct.setZero();
  ct.template topRows<N>() = centres.transpose();
  bool uniform = true;
  Padded v = Padded::Zero();
  for (int j = 0; j < N; ++j) {
    v(j) = centres(0, j);
    for (int i = 1; i < In; ++i) uniform = uniform && centres(i, j) == centres(0, j);
  }
  const Padded in_v = double(In) * v;
  Padded nib;
  nib.setZero();
  nib.template head<N>() = -0.5 / net.widths().array().square();

  Padded d2;
  if (uniform) {
    const double xx = x.squaredNorm(), sx2 = 2.0 * x.sum();
    d2 = (v * (in_v - sx2) + xx).max(0.0);
  } else {
    d2 = (ct.col(0).array() - x(0)).square();
    for (int i = 1; i < In; ++i) d2 += (ct.col(i).array() - x(i)).square();
  }
  const Padded arg = d2 * nib;
  Padded e;
  armctl::detail::exp_block(arg.data(), e.data(), NP);
  return e.template head<N>().matrix();
}

/// FVLaw with torque as it was (the matrix path: the models here have no one-pass mcw_g).
template <int N, class Model>
struct FVLawBefore : armctl::FVLaw<N, Model> {
  using Base = armctl::FVLaw<N, Model>;
  using typename Base::Params;
  using typename Base::State;
  using typename Base::Terms;
  using V = typename Base::V;
  static constexpr int kDof = Base::kDof;
  static V torque(const Params& p, const State& state, double t, const V& q, const V& qd,
                  const armctl::ReferenceSampleT<kDof>& ref, Terms& k) noexcept {
    const V e = q - ref.xd;
    const V edot = qd - ref.xd_dot;
    const V s = p.beta * e + edot;
    const V L = p.beta * edot - ref.xd_ddot;
    Eigen::Matrix<double, 2 * kDof, 1> x;
    x << q, qd;
    const double phi = evaluate_before(p.network, x).norm() + 1.0;
    double o = p.o0 * std::exp(-p.o_rate * t);
    if (o < p.o_min) o = p.o_min;
    if (p.robust_gain_max < std::numeric_limits<double>::infinity()) {
      const double a_phi = state.a_hat * phi;
      const double o_gain =
          (2.0 * state.theta_hat * state.theta_hat + a_phi * a_phi) / p.robust_gain_max;
      if (o < o_gain) o = o_gain;
    }
    const double ns = s.norm();
    const double ns2 = ns * ns;
    const double th2 = state.theta_hat * state.theta_hat;
    const double a_phi = state.a_hat * phi;
    const double ap2 = a_phi * a_phi;
    const double o2 = o * o;
    using armctl::dynamics_terms;  // found by argument-dependent lookup for other models
    k = Terms{e, edot, s, phi, a_phi, o, ns, dynamics_terms(p.nominal, q, qd)};
    const armctl::Mat<kDof>& Cn = k.nom.C;
    return -p.r1.cwiseProduct(s) + Cn * qd + k.nom.G - Cn * s - k.nom.M * L -
           2.0 * s * th2 / std::sqrt(ns2 * th2 + o2) - s * ap2 / std::sqrt(ns2 * ap2 + o2);
  }
};

/// BacksteppingLaw with torque and adapt as they were (matrix path).
template <int N, class Model>
struct BacksteppingLawBefore : armctl::BacksteppingLaw<N, Model> {
  using Base = armctl::BacksteppingLaw<N, Model>;
  using typename Base::Params;
  using typename Base::State;
  using typename Base::Terms;
  using typename Base::Estimates;
  using typename Base::Weights;
  using V = typename Base::V;
  static constexpr int kDof = Base::kDof;
  static V torque(const Params& p, const State& state, double /*t*/, const V& q, const V& qd,
                  const armctl::ReferenceSampleT<kDof>& ref, Terms& k) noexcept {
    const V k2 = p.r2.array() + 0.5;
    k.b = armctl::backstepping_errors(p, q, qd, ref);
    const V& z2 = k.b.z2;
    Eigen::Matrix<double, 4 * kDof, 1> Z;
    Z << q, qd, k.b.alpha, k.b.alpha_dot;
    k.S = evaluate_before(p.network, Z);
    k.nn = state.W_hat.transpose() * k.S;
    using armctl::dynamics_terms;
    k.nom = dynamics_terms(p.nominal, q, qd);
    return -k2.cwiseProduct(z2) + k.nom.C * k.b.alpha + k.nom.G - k.nn -
           2.0 * p.kappa * (state.theta_hat + 0.5) * z2;
  }
  static void adapt(const Params& p, const State& state, const Terms& k, double dt,
                    Estimates& next) noexcept {
    const typename Params::Network::Output& S = k.S;
    const V& z2 = k.b.z2;
    Weights W_new = state.W_hat + dt * (S * z2.transpose() - p.sigma1 * state.W_hat);
    double theta_new =
        state.theta_hat + dt * (2.0 * p.kappa * z2.squaredNorm() - p.sigma2 * state.theta_hat);
    next.theta_hat = armctl::project(theta_new, p.theta_min, p.theta_max);
    if (p.W_projection == armctl::WeightProjection::box) {
      W_new = W_new.cwiseMax(-p.W_bound).cwiseMin(p.W_bound);
    } else if (p.W_projection == armctl::WeightProjection::ball) {
      const double nrm = W_new.norm();
      if (nrm > p.W_bound) W_new *= p.W_bound / nrm;
    }
    next.W = W_new;
  }
};

/// measurement_fault as it was.
template <int NJ>
const char* measurement_fault_before(const armctl::SafetyParamsT<NJ>& p, double t,
                                     const armctl::Vec<NJ>& q, const armctl::Vec<NJ>& qd,
                                     const armctl::ReferenceSampleT<NJ>& ref, Status& status) {
  using armctl::all_finite;
  status = Status::non_finite_input;
  if (!std::isfinite(t)) return "t";
  if (!all_finite(q)) return "q";
  if (!all_finite(qd)) return "qd";
  if (!all_finite(ref.xd)) return "reference.xd";
  if (!all_finite(ref.xd_dot)) return "reference.xd_dot";
  if (!all_finite(ref.xd_ddot)) return "reference.xd_ddot";
  status = Status::out_of_range_input;
  if (!(t >= p.t_min && t <= p.t_max)) return "t";
  for (int i = 0; i < NJ; ++i)
    if (!(q(i) >= p.q_min(i) && q(i) <= p.q_max(i))) return "q";
  auto within = [](const armctl::Vec<NJ>& x, const armctl::Vec<NJ>& lim) {
    for (int i = 0; i < NJ; ++i)
      if (!(std::abs(x(i)) <= lim(i))) return false;
    return true;
  };
  if (!within(qd, p.qd_max)) return "qd";
  if (!within(ref.xd, p.xd_max)) return "reference.xd";
  if (!within(ref.xd_dot, p.xd_dot_max)) return "reference.xd_dot";
  if (!within(ref.xd_ddot, p.xd_ddot_max)) return "reference.xd_ddot";
  status = Status::ok;
  return nullptr;
}

// ---------------------------------------------------------------------------------------------
// Inputs, and the comparison.
// ---------------------------------------------------------------------------------------------

template <int NJ>
struct Input {
  double t;
  armctl::Vec<NJ> q, qd;
  armctl::ReferenceSampleT<NJ> ref;
};

/// The benchmark inputs (bench_inputs.hpp) for the 2-link arm; for n joints the same kind of
/// sequence (a sinusoidal reference per joint plus a few milliradians of deterministic error).
template <int NJ>
std::vector<Input<NJ>> inputs(std::size_t K) {
  std::vector<Input<NJ>> v(K);
  if constexpr (NJ == 2) {
    const std::vector<armctl_bench::StepInput> b = armctl_bench::make_inputs(K, 1e-3);
    for (std::size_t k = 0; k < K; ++k) v[k] = {b[k].t, b[k].q, b[k].qd, b[k].ref};
  } else {
    for (std::size_t k = 0; k < K; ++k) {
      const double t = double(k) * 1e-3;
      Input<NJ>& in = v[k];
      in.t = t;
      for (int i = 0; i < NJ; ++i) {
        const double w = 1.0 + 0.3 * i, ph = 0.7 * i;
        in.ref.xd(i) = std::sin(w * t + ph);
        in.ref.xd_dot(i) = w * std::cos(w * t + ph);
        in.ref.xd_ddot(i) = -w * w * std::sin(w * t + ph);
        in.q(i) = in.ref.xd(i) + 5e-3 * std::sin((7.3 + i) * t + 0.4);
        in.qd(i) = in.ref.xd_dot(i) + 5e-2 * std::cos((5.7 + i) * t);
      }
    }
  }
  return v;
}

template <class A>
bool same(const A& a, const A& b) {
  return same_bits(a, b);
}
bool same(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

template <int NJ>
bool same_observer(const armctl::DisturbanceObserverStateT<NJ>& a,
                   const armctl::DisturbanceObserverStateT<NJ>& b) {
  return same(a.d_hat, b.d_hat) && same(a.p_prev, b.p_prev) && same(a.g_prev, b.g_prev) &&
         same(a.tau_prev, b.tau_prev) && a.primed == b.primed;
}

template <class Law>
bool same_state(const typename Law::State& a, const typename Law::State& b) {
  bool ok = same(a.last_tau, b.last_tau) && same_observer(a.observer, b.observer) &&
            same(a.theta_hat, b.theta_hat);
  if constexpr (Law::kAdaptiveParameters == 2) {
    ok = ok && same(a.a_hat, b.a_hat);
  } else {
    ok = ok && same(a.W_hat, b.W_hat);
  }
  return ok;
}

/// Runs `steps` steps of Law (the step of now) and LawBefore (the step of before) on the same
/// inputs from the same initial state; counts the steps whose status, τ, internals, saturation
/// flag, d̂ or state differ in any bit. Also returns how many steps saturated (so that a preset
/// meant to exercise the freeze does).
template <class Law, class LawBefore>
int mismatches(const typename Law::Params& p, std::size_t steps, int& saturated) {
  constexpr int NJ = Law::kDof;
  const std::vector<Input<NJ>> in = inputs<NJ>(steps);
  typename Law::State s_now = Law::initial_state(p), s_before = s_now;
  typename Law::Output o_now{}, o_before{};
  int bad = 0;
  saturated = 0;
  for (std::size_t k = 0; k < steps; ++k) {
    const Input<NJ>& x = in[k];
    const Status a = armctl::controller_step<Law>(p, s_now, x.t, x.q, x.qd, x.ref, 1e-3, o_now);
    const Status b =
        armctl::controller_step<LawBefore>(p, s_before, x.t, x.q, x.qd, x.ref, 1e-3, o_before);
    const auto ia = Law::internals(o_now), ib = Law::internals(o_before);
    bool ok = a == b && same(o_now.tau, o_before.tau) && same(o_now.d_hat, o_before.d_hat) &&
              o_now.saturated == o_before.saturated && same_state<Law>(s_now, s_before);
    for (std::size_t i = 0; i < ia.size(); ++i) ok = ok && same(ia[i], ib[i]);
    if (!ok) ++bad;
    if (o_now.saturated) ++saturated;
  }
  return bad;
}

constexpr std::size_t kSteps = 2000;

template <int N, class Model>
void check_fv(const Model& nominal) {
  using P = armctl::FVParams<N, Model>;
  using Law = armctl::FVLaw<N, Model>;
  using Before = FVLawBefore<N, Model>;
  P plain{nominal};
  P observer = plain;
  observer.observer.enabled = true;
  P frozen = plain;
  frozen.safety.tau_max.setConstant(2.0);
  P spread = plain;  // centres not uniform: the general distance path
  typename P::Network::Centres c = spread.network.centres();
  for (int j = 0; j < N; ++j)
    for (int i = 0; i < c.rows(); ++i) c(i, j) += 0.05 * double(i) - 0.01 * double(j % 3);
  REQUIRE(spread.network.set_centres(c));
  const P presets[] = {plain, P::hardened(1e-3, plain), observer, frozen, spread};
  const char* names[] = {"fv", "fv_hardened", "fv_observer", "fv_frozen", "fv_spread"};
  for (int i = 0; i < 5; ++i) {
    CAPTURE(names[i]);
    int sat = 0;
    CHECK(mismatches<Law, Before>(presets[i], kSteps, sat) == 0);
    if (i == 3) CHECK(sat > 0);
  }
}

template <int N, class Model>
void check_backstepping(const Model& nominal) {
  using P = armctl::BacksteppingParams<N, Model>;
  using Law = armctl::BacksteppingLaw<N, Model>;
  using Before = BacksteppingLawBefore<N, Model>;
  P plain{nominal};
  plain.sigma1 = 0.05;  // leakage on, so the update's σ1 Ŵ term is not a zero
  P observer = plain;
  observer.observer.enabled = true;
  P box = plain;
  box.W_projection = armctl::WeightProjection::box;
  box.W_bound = 1e-4;
  P ball = plain;
  ball.W_projection = armctl::WeightProjection::ball;
  ball.W_bound = 1e-4;
  P frozen = plain;
  frozen.safety.tau_max.setConstant(2.0);
  P seeded = plain;  // a non-zero Ŵ(0) so that Ŵᵀ S and the leakage see values from step one
  for (int j = 0; j < seeded.W_hat0.cols(); ++j)
    for (int i = 0; i < N; ++i) seeded.W_hat0(i, j) = 0.01 * std::sin(1.0 + i + 3.0 * j);
  const P presets[] = {plain, observer, box, ball, frozen, seeded};
  const char* names[] = {"backstepping", "backstepping_observer", "backstepping_box",
                         "backstepping_ball", "backstepping_frozen", "backstepping_seeded"};
  for (int i = 0; i < 6; ++i) {
    CAPTURE(names[i]);
    int sat = 0;
    CHECK(mismatches<Law, Before>(presets[i], kSteps, sat) == 0);
    if (i == 4) CHECK(sat > 0);
  }
}

/// Runs `f` once per SIMD path this CPU can run (both kernels must give the bits of before).
template <class F>
void each_simd_path(F&& f) {
  const armctl::SimdPath initial = armctl::simd_path();
  for (armctl::SimdPath path : {armctl::SimdPath::sse2, armctl::SimdPath::avx2}) {
    if (!armctl::set_simd_path(path)) continue;
    CAPTURE(armctl::simd_path_name(path));
    f();
  }
  armctl::set_simd_path(initial);
}

}  // namespace

TEST_CASE("FV: the step gives the bits of the step before (2-link arm, N = 7 and 64)") {
  each_simd_path([] {
    check_fv<7>(armctl::default_nominal<armctl::ArmParams>());
    check_fv<64>(armctl::default_nominal<armctl::ArmParams>());
  });
}

// N = 7: the Eigen column expression; N = 16: the AVX2 column kernel (N ≥ 8, but Eigen does not
// sum ‖Ŵ‖² of a 16×2 matrix in four-lane order); N = 64: the kernel that also sums ‖Ŵ_new‖².
TEST_CASE("backstepping: the step gives the bits of the step before (2-link, N = 7, 16, 64)") {
  static_assert(!armctl::detail::SquaredNormIsFourLane<Eigen::Matrix<double, 16, 2>>::value,
                "N = 16 must take the column kernel");
  static_assert(armctl::detail::SquaredNormIsFourLane<Eigen::Matrix<double, 64, 2>>::value,
                "N = 64 must take the kernel with the sum of squares");
  each_simd_path([] {
    check_backstepping<7>(armctl::default_nominal<armctl::ArmParams>());
    check_backstepping<16>(armctl::default_nominal<armctl::ArmParams>());
    check_backstepping<64>(armctl::default_nominal<armctl::ArmParams>());
  });
}

TEST_CASE("both laws on the 3-joint test model: the bits of the step before (N = 7, 64)") {
  each_simd_path([] {
    const toy::Toy3 nominal = toy::scaled(toy::Toy3{}, 0.6);
    check_fv<7>(nominal);
    check_fv<64>(nominal);
    check_backstepping<7>(nominal);
    check_backstepping<64>(nominal);
  });
}

/// Weights whose dot products with S depend on the order of the sum: magnitudes over 40
/// binades and both signs (a reassociated sum rounds differently).
template <int N, int NJ>
Eigen::Matrix<double, N, NJ> order_sensitive_weights(int seed) {
  Eigen::Matrix<double, N, NJ> W;
  for (int j = 0; j < NJ; ++j)
    for (int i = 0; i < N; ++i) {
      const int k = i + N * j + 7 * seed;
      W(i, j) = std::ldexp(std::sin(1.3 * k + 0.2), (k * 7) % 41 - 20) * ((k % 3) ? 1.0 : -1.0);
    }
  return W;
}

/// Ŵᵀ S summed front to back (another order than Eigen's), to show the data tells orders apart.
template <int N, int NJ>
armctl::Vec<NJ> sequential_product(const Eigen::Matrix<double, N, NJ>& W,
                                   const Eigen::Matrix<double, N, 1>& S) {
  armctl::Vec<NJ> r;
  for (int j = 0; j < NJ; ++j) {
    double s = W(0, j) * S(0);
    for (int i = 1; i < N; ++i) s += W(i, j) * S(i);
    r(j) = s;
  }
  return r;
}

/// weight_product against Eigen's W.transpose() * S (memcmp) for N×NJ weights: order-sensitive
/// data, all −0 (a sum of −0 products is −0: the kernel must start from the first product, not
/// from +0), NaN and ±Inf entries. Returns how many data sets the kernel computed (0 on the
/// SSE2 path or for a type Eigen sums in another order); `order_seen` counts the data sets
/// whose front-to-back sum differs from Eigen's (so a kernel in that order would fail).
template <int N, int NJ>
int check_weight_product(int& order_seen) {
  using W_t = Eigen::Matrix<double, N, NJ>;
  using S_t = Eigen::Matrix<double, N, 1>;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<std::pair<W_t, S_t>> cases;
  for (int seed = 0; seed < 8; ++seed) {
    S_t S;
    for (int i = 0; i < N; ++i) S(i) = std::exp(-0.01 * (i + seed) * (i + 1));  // S in (0, 1]
    cases.push_back({order_sensitive_weights<N, NJ>(seed), S});
  }
  W_t W = W_t::Constant(-0.0);
  cases.push_back({W, S_t::Constant(0.5)});
  W = order_sensitive_weights<N, NJ>(1);
  W(N / 2, 0) = nan;
  W(N - 1, NJ - 1) = inf;
  cases.push_back({W, S_t::Constant(0.25)});
  W = order_sensitive_weights<N, NJ>(2);
  W(3, NJ - 1) = -inf;
  cases.push_back({W, S_t::Constant(1.0)});
  int computed = 0;
  order_seen = 0;
  for (const auto& c : cases) {
    const armctl::Vec<NJ> eigen = c.first.transpose() * c.second;
    const armctl::Vec<NJ> untouched = armctl::Vec<NJ>::Constant(12345.0);
    armctl::Vec<NJ> nn = untouched;
    if (armctl::detail::weight_product(c.first, c.second.data(), nn.data())) {
      ++computed;
      CHECK(same(nn, eigen));
    } else {
      CHECK(same(nn, untouched));  // nothing written
    }
    if (!same(sequential_product<N, NJ>(c.first, c.second), eigen)) ++order_seen;
  }
  return computed;
}

// The Ŵᵀ S kernel (AVX2) runs exactly where Eigen's sum is the non-unrolled two-accumulator
// redux it reproduces: N a multiple of 4 and large enough (N = 64: yes; N = 16: Eigen unrolls
// the 16-term sum into a tree, so the step keeps Eigen's product; N = 7: not whole packets).
TEST_CASE("the Ŵᵀ S kernel gives Eigen's bits (N = 64, 2 and 3 joints; N = 16 and 7 keep Eigen)") {
  using armctl::detail::ProductIsFourLane;
  static_assert(ProductIsFourLane<Eigen::Matrix<double, 64, 2>>::value, "N = 64: the kernel");
  static_assert(ProductIsFourLane<Eigen::Matrix<double, 64, 3>>::value, "N = 64: the kernel");
  static_assert(!ProductIsFourLane<Eigen::Matrix<double, 16, 2>>::value, "N = 16: Eigen");
  static_assert(!ProductIsFourLane<Eigen::Matrix<double, 7, 2>>::value, "N = 7: Eigen");
  each_simd_path([] {
    const bool avx2 = armctl::simd_path() == armctl::SimdPath::avx2;
    int order = 0;
    CHECK(check_weight_product<64, 2>(order) == (avx2 ? 11 : 0));
    CHECK(order >= 6);  // the data tells Eigen's order from front to back
    CHECK(check_weight_product<64, 3>(order) == (avx2 ? 11 : 0));
    CHECK(order >= 6);
    CHECK(check_weight_product<16, 2>(order) == 0);
    CHECK(check_weight_product<7, 2>(order) == 0);
  });
}

/// copy_weights: every bit of every entry (−0, NaN payloads) on each path and size.
template <int N, int NJ>
void check_copy() {
  Eigen::Matrix<double, N, NJ> from = order_sensitive_weights<N, NJ>(3), to;
  from(0, 0) = -0.0;
  from(N - 1, NJ - 1) = -std::numeric_limits<double>::quiet_NaN();
  to.setConstant(7.0);
  armctl::detail::copy_weights(from, to);
  CHECK(std::memcmp(from.data(), to.data(), sizeof from) == 0);
}

TEST_CASE("the commit's copy of Ŵ keeps every bit (N = 7, 16, 64; 2 and 3 joints)") {
  each_simd_path([] {
    check_copy<7, 2>();
    check_copy<16, 2>();
    check_copy<64, 2>();
    check_copy<64, 3>();
    check_copy<9, 3>();  // 27 entries: four lanes and a remainder
  });
}

TEST_CASE("the input check: the status and the field name of before for every bad entry") {
  using V = armctl::Vec2;
  const double bad_values[] = {std::numeric_limits<double>::quiet_NaN(),
                               std::numeric_limits<double>::infinity(),
                               -std::numeric_limits<double>::infinity(), 1e300};
  armctl::SafetyParams limited;
  limited.q_min = V(-2.0, -2.0);
  limited.q_max = V(2.0, 2.0);
  limited.qd_max = V(5.0, 5.0);
  limited.t_min = 0.0;
  limited.t_max = 100.0;
  limited.xd_max = V(3.0, 3.0);
  limited.xd_dot_max = V(4.0, 4.0);
  limited.xd_ddot_max = V(6.0, 6.0);
  const armctl::SafetyParams limits[] = {armctl::SafetyParams{}, limited};
  const std::vector<Input<2>> in = inputs<2>(5);
  int cases = 0;
  for (const armctl::SafetyParams& p : limits) {
    for (double bad : bad_values) {
      // Entry 0 is t, then q, qd, xd, xd_dot, xd_ddot (2 each); −1: nothing changed.
      for (int entry = -1; entry < 11; ++entry) {
        Input<2> x = in[3];
        double* slots[11] = {&x.t,          &x.q(0),          &x.q(1),          &x.qd(0),
                             &x.qd(1),      &x.ref.xd(0),     &x.ref.xd(1),     &x.ref.xd_dot(0),
                             &x.ref.xd_dot(1), &x.ref.xd_ddot(0), &x.ref.xd_ddot(1)};
        if (entry >= 0) *slots[entry] = bad;
        Status s_now = Status::ok, s_before = Status::ok;
        const char* now = armctl::measurement_fault(p, x.t, x.q, x.qd, x.ref, s_now);
        const char* before = measurement_fault_before(p, x.t, x.q, x.qd, x.ref, s_before);
        CAPTURE(entry);
        CHECK(s_now == s_before);
        CHECK(((now == nullptr && before == nullptr) ||
               (now != nullptr && before != nullptr && std::strcmp(now, before) == 0)));
        ++cases;
      }
    }
  }
  CHECK(cases == 2 * 4 * 12);
}

TEST_CASE("the generic free step deduces the law from the params type") {
  const std::vector<Input<2>> in = inputs<2>(50);
  armctl::FVParams<7> fp;
  armctl::FVState fs = armctl::initial_state(fp), fs2 = fs;
  armctl::FVOutput fo, fo2;
  armctl::BacksteppingParams<7> bp;
  auto bs = armctl::initial_state(bp), bs2 = bs;
  armctl::BacksteppingOutput bo, bo2;
  for (const Input<2>& x : in) {
    CHECK(armctl::step(fp, fs, x.t, x.q, x.qd, x.ref, 1e-3, fo) == Status::ok);
    armctl::controller_step<armctl::FVLaw<7>>(fp, fs2, x.t, x.q, x.qd, x.ref, 1e-3, fo2);
    CHECK(same(fo.tau, fo2.tau));
    CHECK(armctl::step(bp, bs, x.t, x.q, x.qd, x.ref, 1e-3, bo) == Status::ok);
    armctl::controller_step<armctl::BacksteppingLaw<7>>(bp, bs2, x.t, x.q, x.qd, x.ref, 1e-3,
                                                        bo2);
    CHECK(same(bo.tau, bo2.tau));
  }
  CHECK(armctl::step(fp, fs, 0.0, in[0].q, in[0].qd, in[0].ref, -1.0, fo) ==
        Status::invalid_dt);
  // A baseline's params (LawOf<PDParams>) through the same free step.
  armctl::PDParams pp;
  armctl::PDState ps, ps2;
  armctl::PDOutput po, po2;
  CHECK(armctl::step(pp, ps, in[1].t, in[1].q, in[1].qd, in[1].ref, 1e-3, po) == Status::ok);
  armctl::controller_step<armctl::PDLaw>(pp, ps2, in[1].t, in[1].q, in[1].qd, in[1].ref, 1e-3,
                                         po2);
  CHECK(same(po.tau, po2.tau));
}
