// test_warm_up (doctest): armctl::warm_up (warm_up.hpp) leaves the live controller untouched —
// its bytes, its torques and its internals bit for bit the same with and without a warm-up
// before every step, also across failed steps — really runs the step on the scratch, and
// allocates nothing (every malloc counted, counting_malloc.hpp).
#define DOCTEST_CONFIG_IMPLEMENT_WITH_MAIN
#include <doctest/doctest.h>

#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

#include "armctl/armctl.hpp"
#include "armctl/bench_inputs.hpp"
#include "armctl/timing.hpp"
#include "armctl/warm_up.hpp"
#include "counting_malloc.hpp"
#include "same_bits.hpp"

namespace {

using armctl_bench::StepInput;

// The raw bytes of an object (to check that warm_up only reads the live controller).
template <class T>
std::vector<unsigned char> bytes_of(const T& x) {
  std::vector<unsigned char> b(sizeof(T));
  std::memcpy(b.data(), static_cast<const void*>(&x), sizeof(T));
  return b;
}

// Inputs of a 1 kHz run, with a bad sample (NaN in q, or q out of the safety range) every 97
// samples, so the warm-up is also checked on the failure path (state kept, fault torque).
std::vector<StepInput> inputs(std::size_t n) {
  std::vector<StepInput> in = armctl_bench::make_inputs(n, 1e-3);
  for (std::size_t k = 50; k < n; k += 97)
    in[k].q(k % 2) = (k / 97) % 2 ? std::numeric_limits<double>::quiet_NaN() : 10.0;
  return in;
}

armctl::SafetyParams limits() {
  armctl::SafetyParams s;
  s.tau_max = armctl::Vec2::Constant(50.0);
  s.q_min = armctl::Vec2::Constant(-4.0);
  s.q_max = armctl::Vec2::Constant(4.0);
  s.qd_max = armctl::Vec2::Constant(50.0);
  s.fault_torque = armctl::FaultTorque::last_good;
  return s;
}

// Runs controller A with a warm-up before every step (from the previous sample) and controller
// B without, from the same prototype, and checks after every step: τ, status and internals of
// A and B bit for bit equal, A's bytes unchanged by each warm-up, and the scratch's torque equal
// to that of a copy of A stepped on the same sample (the warm-up really stepped).
template <class Ctrl>
void check_untouched(const Ctrl& proto, const char* name) {
  INFO(name);
  const std::vector<StepInput> in = inputs(3000);
  const double dt = 1e-3;
  Ctrl a = proto, b = proto, scratch = proto, probe = proto;
  armctl::Vec2 ta, tb, tp;
  long mismatches = 0, touched = 0, not_stepped = 0, failures = 0;
  std::array<double, Ctrl::Output::kInternals> ia{}, ib{};
  for (std::size_t k = 0; k < in.size(); ++k) {
    const StepInput& prev = in[k == 0 ? 0 : k - 1];
    const std::vector<unsigned char> before = bytes_of(a);
    const armctl::Status sw = armctl::warm_up(a, scratch, prev.t, prev.q, prev.qd, prev.ref, dt);
    if (bytes_of(a) != before) ++touched;
    probe = a;
    const armctl::Status sp = probe.step(prev.t, prev.q, prev.qd, prev.ref, dt, tp);
    if (sw != sp || !same_bits(scratch.output().tau, tp)) ++not_stepped;

    const StepInput& x = in[k];
    const armctl::Status sa = a.step(x.t, x.q, x.qd, x.ref, dt, ta);
    const armctl::Status sb = b.step(x.t, x.q, x.qd, x.ref, dt, tb);
    failures += sa != armctl::Status::ok;
    if constexpr (Ctrl::Output::kInternals > 0) {
      a.write_internals(ia.data());
      b.write_internals(ib.data());
    }
    if (sa != sb || !same_bits(ta, tb) ||
        std::memcmp(ia.data(), ib.data(), sizeof(double) * ia.size()) != 0)
      ++mismatches;
  }
  CHECK(touched == 0);
  CHECK(mismatches == 0);
  CHECK(not_stepped == 0);
  CHECK(failures == 31);  // every bad sample rejected (indices 50, 147, ..., 2960)
}

}  // namespace

TEST_CASE("warm_up leaves the live controller bit for bit as it was") {
  using armctl::FVParams;
  FVParams<7> h = FVParams<7>::hardened(1e-3);
  h.safety = limits();
  check_untouched(armctl::FVController<7>(h), "FV hardened + limits");
  FVParams<7> f{};
  f.safety = limits();
  check_untouched(armctl::FVController<7>(f), "FV (paper) + limits");
  armctl::BacksteppingParams<7> bp{};
  bp.observer.enabled = true;
  bp.safety = limits();
  check_untouched(armctl::BacksteppingController<7>(bp), "backstepping + observer + limits");
  armctl::PDParams pd{};
  pd.safety = limits();
  check_untouched(armctl::PDController(pd), "PD + limits");
}

TEST_CASE("warm_up allocates nothing") {
  const std::vector<StepInput> in = armctl_bench::make_inputs(2000, 1e-3);
  armctl::FVController<7> live(armctl::FVParams<7>::hardened(1e-3)), scratch = live;
  armctl::BacksteppingController<7> blive{}, bscratch = blive;
  armctl::Vec2 tau;
  long bad = 0;
  const long m0 = g_mallocs.load();
  for (std::size_t k = 1; k < in.size(); ++k) {
    const StepInput &p = in[k - 1], &x = in[k];
    bad += armctl::warm_up(live, scratch, p.t, p.q, p.qd, p.ref, 1e-3) != armctl::Status::ok;
    bad += live.step(x.t, x.q, x.qd, x.ref, 1e-3, tau) != armctl::Status::ok;
    bad += armctl::warm_up(blive, bscratch, p.t, p.q, p.qd, p.ref, 1e-3) != armctl::Status::ok;
    bad += blive.step(x.t, x.q, x.qd, x.ref, 1e-3, tau) != armctl::Status::ok;
  }
  const long m1 = g_mallocs.load();
  CHECK(m1 - m0 == 0);
  CHECK(bad == 0);
}

TEST_CASE("warm_up works for the empty step (the floor of the timing harnesses)") {
  armctl::timing::EmptyController live, scratch;
  const std::vector<StepInput> in = armctl_bench::make_inputs(2, 1e-3);
  CHECK(armctl::warm_up(live, scratch, in[0].t, in[0].q, in[0].qd, in[0].ref, 1e-3) ==
        armctl::Status::ok);
}
