// armctl/warm_up.hpp — warm-up in the slack before a deadline: what a real-time loop can do
// when its step runs cold after a sleep (docs/REALTIME.md, "Warm-up in the slack").
//
// After a 1 ms sleep the CPU has usually been idle (on a VM: halted by the hypervisor), so the
// step's code lines, the instruction TLB, the branch predictors and the controller's data lines
// are cold, and the first step after the wake-up pays for bringing them back. warm_up() pays
// that cost before the deadline instead of between reading the measurement and applying τ: it
// runs the step once on a scratch copy of the controller, with the last measurement, and
// throws the result away. The live controller is only read.
#pragma once

#include "armctl/types.hpp"

namespace armctl {

/// Warms the caches and predictors for the next `live.step(...)` without changing `live`.
///
/// Copies `live` into `scratch` (this reads every line of the live object: parameters, the
/// adaptive state (θ̂, â or Ŵ of (9)/(19)), the observer's state of docs/REALTIME.md section 4,
/// the last output) and runs one `scratch.step(t, q, qd, ref, dt, tau)` on the copy, which
/// executes the step's code path (the law (9) or (19), its adaptive laws, the checks) and
/// trains the branch predictors on it; the torque and the scratch's new state are discarded.
///
///   live     the controller the loop steps (read only; state and output bit for bit as before)
///   scratch  a controller of the same type, constructed once at configure time by the caller
///            (any state; it is overwritten); never stepped for real
///   t        the last sample time (s); q, qd: the last measured joint angles and rates (dim n,
///            rad and rad/s); ref: the last reference sample (dim n each); dt: the period (s)
///            — i.e. the arguments of the previous step (any valid sample will do: its only
///            purpose is to take the same path as the next one)
///
/// Returns the scratch step's Status (informational: `ok` when the path warmed was the
/// normal one). noexcept, no allocation as long as copying a `Ctrl` does not allocate: true
/// for every controller over the closed-form 2-link arm and over fixed-size models (a
/// controller over `PinocchioModel` owns heap storage, and its copy allocates — warm it with
/// a step on a second, identically configured controller instead).
///
/// Cost: one copy of the object (sizeof(Ctrl), ~2-4 KiB at N = 7) plus one step — about the
/// cost of a cold step, paid in the slack. When to call it: once per period, W microseconds
/// before the deadline (sleep to deadline − W, warm up, then wait for the deadline without
/// sleeping, e.g. spinning on the clock: a sleep would idle the CPU again). The warm-up does
/// not make the step cheaper; it moves the cold misses out of the measurement → torque latency
/// into the slack before the deadline. W must cover the warm-up's own cold cost plus the
/// wake-up jitter of the sleep (examples/rt_loop: --warm-up-us, default 100).
template <class Ctrl, class Vector, class Reference>
inline Status warm_up(const Ctrl& live, Ctrl& scratch, double t, const Vector& q,
                      const Vector& qd, const Reference& ref, double dt) noexcept {
  scratch = live;
  Vector tau;
  const Status s = scratch.step(t, q, qd, ref, dt, tau);
  // Keep the discarded step from being optimised away.
  asm volatile("" : : "r,m"(tau) : "memory");
  return s;
}

}  // namespace armctl
