"""The C++ core (armctl_core) against the NumPy reference (armctl.reference):

* M, C, G at 1,000 random states (random arms too) agree to 1e-12 relative;
* controller steps (backstepping; FV with both adaptive laws; every bound node count) from
  random states, random reference samples, random networks and random estimates agree to
  1e-12 in tau, the updated estimates and the internals;
* whole closed loops agree to 1e-9 in q: backstepping over 20 s at 1 kHz, FV over 5 s at
  20 kHz (see test_fv_closed_loop_agrees for why that rate).

"Relative" is normwise: max|core - reference| / max|reference| over the array compared.
"""

from __future__ import annotations

import armctl
import armctl_core as core
import numpy as np
import pytest
from conftest import core_arm, random_arm, random_network, random_sample, ref, rel_diff

RTOL = 1e-12


def random_state(rng):
    return rng.uniform(-np.pi, np.pi, 2), rng.uniform(-5.0, 5.0, 2)


# ----------------------------------------------------------------------------------------
# model
# ----------------------------------------------------------------------------------------


def test_model_matches_reference_at_1000_states():
    rng = np.random.default_rng(2024)
    worst = {"M": 0.0, "C": 0.0, "G": 0.0, "qdd": 0.0}
    for i in range(1000):
        arm = ref.ArmParams() if i % 2 == 0 else random_arm(rng)
        carm = core_arm(arm)
        q, qd = random_state(rng)
        worst["M"] = max(worst["M"], rel_diff(core.inertia(carm, q), ref.inertia(arm, q)))
        worst["C"] = max(worst["C"], rel_diff(core.coriolis(carm, q, qd), ref.coriolis(arm, q, qd)))
        worst["G"] = max(worst["G"], rel_diff(core.gravity(carm, q), ref.gravity(arm, q)))
        tau, f = rng.normal(size=2) * 5, rng.normal(size=2)
        worst["qdd"] = max(
            worst["qdd"],
            rel_diff(core.forward_dynamics(carm, q, qd, tau, f),
                     ref.forward_dynamics(arm, q, qd, tau, f)),
        )
    print("model, worst relative difference core vs reference:", worst)
    for key in ("M", "C", "G"):
        assert worst[key] <= RTOL, (key, worst[key])
    # forward dynamics divides by det M: a few more ulps, still far inside 1e-12
    assert worst["qdd"] <= RTOL, worst["qdd"]


def test_nominal_disturbance_reference_match():
    rng = np.random.default_rng(7)
    for _ in range(100):
        arm = random_arm(rng)
        frac = rng.uniform(0.1, 1.0)
        n_ref, n_core = ref.nominal(arm, frac), core.nominal(core_arm(arm), frac)
        for name in ("m1", "m2", "I1", "I2", "l1", "lc2", "g"):
            assert getattr(n_core, name) == getattr(n_ref, name), name
    d_ref, d_core = ref.DisturbanceParams(), core.DisturbanceParams()
    s_ref, s_core = ref.SinusoidReference(), core.SinusoidReference()
    for t in rng.uniform(0, 20, 100):
        w = rng.normal(size=2)
        assert rel_diff(core.disturbance(d_core, t, w), ref.disturbance(d_ref, t, w)) <= RTOL
        assert rel_diff(core.exo_rate(d_core, w), ref.exo_rate(d_ref, w)) <= RTOL
        a, b = s_core.sample(t), s_ref.sample(t)
        for field in ("xd", "xd_dot", "xd_ddot"):
            assert rel_diff(getattr(a, field), getattr(b, field)) <= RTOL, field


@pytest.mark.parametrize("n_inputs", [4, 8])
@pytest.mark.parametrize("n_nodes", core.NODE_COUNTS)
def test_rbf_network_matches_reference(n_nodes, n_inputs):
    rng = np.random.default_rng(n_nodes * 10 + n_inputs)
    c, w = random_network(rng, n_inputs, n_nodes)
    net_c = core.RbfNetwork_[(n_nodes, n_inputs)](centres=c, widths=w)
    net_r = ref.RbfNetwork(c, w)
    np.testing.assert_array_equal(net_c.centres, c)
    np.testing.assert_array_equal(net_c.widths, w)
    for _ in range(50):
        x = rng.uniform(-3, 3, n_inputs)
        assert rel_diff(net_c.evaluate(x), net_r.evaluate(x)) <= RTOL
    # the default network: centres spread over [-1.5, 1.5], widths 2
    np.testing.assert_allclose(
        core.RbfNetwork_[(n_nodes, n_inputs)]().centres, ref.default_centres(n_inputs, n_nodes),
        rtol=0, atol=1e-15,
    )


# ----------------------------------------------------------------------------------------
# controller steps
# ----------------------------------------------------------------------------------------


def _pair_backstepping(rng, n, gains):
    c, w = random_network(rng, 8, n)
    nom = random_arm(rng)
    p_ref = ref.BacksteppingParams(nominal=nom, network=ref.RbfNetwork(c, w), **gains)
    p_core = core.BacksteppingParams_[n](**gains)
    p_core.nominal = core_arm(nom)
    p_core.network = core.RbfNetwork_[(n, 8)](centres=c, widths=w)
    return ref.BacksteppingController(p_ref), core.BacksteppingController_[n](p_core)


def _pair_fv(rng, n, gains, law):
    c, w = random_network(rng, 4, n)
    nom = random_arm(rng)
    p_ref = ref.FVParams(nominal=nom, network=ref.RbfNetwork(c, w), adaptive_law=law, **gains)
    p_core = core.FVParams_[n](**gains)
    p_core.adaptive_law = getattr(core.AdaptiveLaw, law)
    p_core.nominal = core_arm(nom)
    p_core.network = core.RbfNetwork_[(n, 4)](centres=c, widths=w)
    return ref.FVController(p_ref), core.FVController_[n](p_core)


STEPS_PER_CASE = 60


def step_both(rng, c_ref, c_core):
    """One step of both controllers at a random state, sample, t and dt: (t, q, qd, s_ref,
    s_core), tau_ref, tau_core."""
    q, qd = random_state(rng)
    s_ref, s_core = random_sample(rng)
    t, dt = rng.uniform(0, 20), rng.choice([1e-4, 1e-3, 5e-3])
    tau_ref = c_ref.step(t, q, qd, s_ref, dt)
    tau_core = c_core.step(t, q, qd, s_core, dt)
    return (t, q, qd, s_ref, s_core), tau_ref, tau_core


def step_from(rng, c_ref, c_core, core_state, **estimates):
    """Both controllers set to the same estimates, then one step (:func:`step_both`): the
    step's x and the relative differences of tau and of each estimate after the step."""
    for name, value in estimates.items():
        setattr(c_ref, name, np.array(value, copy=True) if np.ndim(value) else value)
        setattr(core_state, name, value)
    c_core.state = core_state
    x, tau_ref, tau_core = step_both(rng, c_ref, c_core)
    return x, [rel_diff(tau_core, tau_ref)] + [
        rel_diff(getattr(c_core, name), getattr(c_ref, name)) for name in estimates]


def mu_diff(rng, c_ref, c_core, x) -> float:
    """Relative difference of the lumped uncertainty for a random true arm at the step's x."""
    t, q, qd, s_ref, s_core = x
    arm = random_arm(rng)
    mu_ref = c_ref.lumped_uncertainty(arm, t, q, qd, s_ref)
    mu_core = c_core.lumped_uncertainty(core_arm(arm), t, q, qd, s_core)
    return rel_diff(mu_core, mu_ref)


@pytest.mark.parametrize("n", core.NODE_COUNTS)
def test_backstepping_steps_match_reference(n):
    rng = np.random.default_rng(100 + n)
    worst = 0.0
    for _ in range(STEPS_PER_CASE):
        gains = {"r1": rng.uniform(1, 20), "r2": rng.uniform(1, 20), "kappa": rng.uniform(0.1, 2),
                 "sigma1": rng.uniform(0, 0.1), "sigma2": rng.uniform(0, 0.5)}
        c_ref, c_core = _pair_backstepping(rng, n, gains)
        w0, th0 = rng.normal(size=(n, 2)), rng.uniform(0, 5)
        x, diffs = step_from(rng, c_ref, c_core, core.BacksteppingState_[n](), W_hat=w0,
                             theta_hat=th0)
        it_c, it_r = c_core.internals, c_ref.internals
        assert set(it_c) == set(it_r)
        diffs += [rel_diff(it_c[k], it_r[k]) for k in it_r if k != "nn_output"]
        # nn_output = W^T S sums N terms of either sign (random W): its rounding scale is
        # |W|^T |S|, not |W^T S| (which cancellation can make arbitrarily small)
        z = np.concatenate([x[1], x[2], it_r["alpha"], it_r["alpha_dot"]])
        scale = np.max(np.abs(w0).T @ np.abs(c_ref.params.network.evaluate(z)))
        dnn = float(np.max(np.abs(it_c["nn_output"] - it_r["nn_output"])))
        diffs.append(dnn / scale if scale > 0 else dnn)  # S underflows to 0 far from the centres
        diffs.append(mu_diff(rng, c_ref, c_core, x))
        worst = max(worst, *diffs)
    print(f"backstepping N={n}: worst relative difference {worst:.2e}")
    assert worst <= RTOL


@pytest.mark.parametrize("law", ["consistent", "printed"])
@pytest.mark.parametrize("n", core.NODE_COUNTS)
def test_fv_steps_match_reference(n, law):
    rng = np.random.default_rng(200 + n + (law == "printed"))
    worst = 0.0
    for _ in range(STEPS_PER_CASE):
        gains = {"r1": rng.uniform(1, 20), "beta": rng.uniform(1, 20), "o0": rng.uniform(0.1, 2),
                 "o_rate": rng.uniform(0, 1)}
        c_ref, c_core = _pair_fv(rng, n, gains, law)
        a0, th0 = rng.uniform(0, 20, 2)
        x, diffs = step_from(rng, c_ref, c_core, core.FVState(), a_hat=a0, theta_hat=th0)
        it_c, it_r = c_core.internals, c_ref.internals
        assert set(it_r) <= set(it_c)
        diffs += [rel_diff(it_c[k], it_r[k]) for k in it_r]
        diffs.append(mu_diff(rng, c_ref, c_core, x))
        worst = max(worst, *diffs)
    print(f"FV ({law}) N={n}: worst relative difference {worst:.2e}")
    assert worst <= RTOL


def test_steps_in_sequence_match_reference():
    """Many consecutive steps of one controller pair (estimates carried over), default params."""
    rng = np.random.default_rng(5)
    traj = ref.SinusoidReference()
    for make in (lambda: (ref.BacksteppingController(), core.BacksteppingController()),
                 lambda: (ref.FVController(), core.FVController())):
        c_ref, c_core = make()
        for k in range(500):
            t = k * 1e-3
            q, qd = traj.sample(t).xd + rng.normal(0, 0.1, 2), rng.normal(0, 1, 2)
            s = traj.sample(t)
            tau_r = c_ref.step(t, q, qd, s, 1e-3)
            tau_c = c_core.step(t, q, qd, core.ReferenceSample(*s), 1e-3)
            assert rel_diff(tau_c, tau_r) <= RTOL, k
        assert rel_diff(c_core.theta_hat, c_ref.theta_hat) <= RTOL
        if hasattr(c_ref, "W_hat"):
            assert rel_diff(c_core.W_hat, c_ref.W_hat) <= RTOL
        else:
            assert rel_diff(c_core.a_hat, c_ref.a_hat) <= RTOL


# ----------------------------------------------------------------------------------------
# closed loops
# ----------------------------------------------------------------------------------------


def _max_q_diff(a, b) -> float:
    assert a.t.shape == b.t.shape
    np.testing.assert_array_equal(a.t, b.t)
    return float(np.max(np.abs(a.q - b.q)))


def test_backstepping_closed_loop_agrees(record_property):
    """20 s of the paper's scenario at 1 kHz (RK4, 4 substeps): q agrees to 1e-9.

    The backstepping loop is smooth and well damped; a 1e-13 change of q(0) moves q by
    about 1e-13 (measured below), so ulp-level differences between the implementations stay
    at the ulp level."""
    kw = dict(dt=1e-3, duration=20.0)
    c = armctl.simulate("backstepping", implementation="core", **kw)
    r = armctl.simulate("backstepping", implementation="reference", **kw)
    assert c.status == r.status == "ok"
    dq = _max_q_diff(c, r)
    sens = _max_q_diff(c, armctl.simulate("backstepping", q0=(0.3 + 1e-13, 0.7), **kw))
    dtau = rel_diff(c.tau, r.tau)
    record_property("backstepping_max_dq", dq)
    record_property("backstepping_sensitivity_1e-13", sens)
    print(f"backstepping 1 kHz 20 s: max|q_core - q_ref| = {dq:.2e}, "
          f"rel tau {dtau:.2e}; core loop moved by {sens:.2e} after a 1e-13 change of q1(0)")
    assert dq <= 1e-9
    for key in ("theta_hat", "W_norm", "nn_output", "z2"):
        assert rel_diff(c.internals[key], r.internals[key]) <= 1e-9, key


def test_fv_closed_loop_agrees(record_property):
    """5 s of the paper's scenario under FV: q agrees to 1e-9, at a 20 kHz control rate.

    Why 20 kHz (measured on the core, DESIGN.md first runs): the sampled FV loop has an onset of
    chattering, when the effective gain of its near-switching robust terms, growing with
    theta_hat and a_hat as o(t) decays, passes what one sampling period allows. Before the
    onset the loop is insensitive (a 1e-13 change of q1(0) stays ~1e-13 in q); at the onset a
    burst of a few ms amplifies any difference by ~1e7 (1e-13 -> ~1e-6). The onset comes at
    t ~ 1.2 s at 1 kHz, 1.6 s at 2 kHz, 2.9 s at 5 kHz, 4.0 s at 10 kHz, 5.8 s at 16 kHz and
    6.7 s at 20 kHz. Core and reference differ by ulps in single operations (libm vs the
    core's exp/sin/cos, OpenBLAS's fused multiply-adds in NumPy's 2x2 products), so over a
    5 s horizon only a rate whose onset lies beyond 5 s can meet 1e-9 honestly: at 10 kHz
    the difference is 3.5e-9 to 5e-6 depending on those ulps. The test measures the loop's
    own sensitivity to a 1e-13 perturbation of q(0) in the same run and reports it; the
    comparison means something only while that stays far below 1e-9.

    One RK4 substep per period (h = 50 us; both implementations use the same integrator)
    keeps the reference's 100,000 periods affordable."""
    kw = dict(dt=5e-5, duration=5.0, substeps=1)
    c = armctl.simulate("fv", implementation="core", **kw)
    r = armctl.simulate("fv", implementation="reference", **kw)
    assert c.status == r.status == "ok"
    dq = _max_q_diff(c, r)
    sens = max(
        _max_q_diff(c, armctl.simulate("fv", q0=(0.3 + eps, 0.7), **kw)) for eps in (1e-13, -1e-13)
    )
    record_property("fv_max_dq", dq)
    record_property("fv_sensitivity_1e-13", sens)
    print(f"FV 20 kHz 5 s: max|q_core - q_ref| = {dq:.2e}; core loop moved by {sens:.2e} after "
          f"a 1e-13 change of q1(0)")
    assert dq <= 1e-9, f"core vs reference {dq:.3g} (loop sensitivity to 1e-13 in q0: {sens:.3g})"
    for key in ("a_hat", "theta_hat", "s"):
        assert rel_diff(c.internals[key], r.internals[key]) <= 1e-9, key
