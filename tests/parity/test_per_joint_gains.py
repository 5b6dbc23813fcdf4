"""Per-joint (diagonal) gains: the C++ core against the NumPy reference, and both against the
law written out joint by joint (docs/DESIGN.md, "Per-joint gains").

* unequal per-joint gains at n = 2 (the paper's arm) and n = 7 (the Panda through Pinocchio):
  core and reference agree per step to 1e-12 in tau and the estimates, for FV (r1),
  backstepping (r1, r2), PD and computed torque (kp, kd);
* a per-joint gain with equal entries is the scalar gain exactly (same bits), in both;
* changing only joint k's gain changes only joint k's term of the law, by the amount the law
  says (FV: -dr1 s_k; backstepping r2: -dr2 z2_k; PD kp: -dkp e_k; computed torque: v_k by
  -dkp e_k): a gain applied to the wrong joint, transposed, or joint 0's gain used for every
  joint fails here;
* the one-period gain bound names the gain and the joint that is over it.
"""

from __future__ import annotations

import armctl_core as core  # required: never skipped (conftest.py)
import numpy as np
import pytest
from conftest import load_test_module, ref, rel_diff

RTOL_STEP = 1e-12
KNOWN = 0.6


NJP = load_test_module("parity/test_n_joint_parity.py", "n_joint_parity_for_gains")


# --- n = 2: the paper's arm ----------------------------------------------------------------


def _pair2(law: str, **gains):
    """(reference, core) controllers of the 2-link arm with the 60 % nominal and the default
    network (7 nodes), gains as given (reals or arrays of 2)."""
    nom_r = ref.nominal(ref.ArmParams(), KNOWN)
    nom_c = core.nominal(core.ArmParams(), KNOWN)
    if law == "fv":
        return (ref.FVController(ref.FVParams(nominal=nom_r, **gains)),
                core.FVController_[7](core.FVParams_[7](nominal=nom_c, **gains)))
    if law == "backstepping":
        return (ref.BacksteppingController(ref.BacksteppingParams(nominal=nom_r, **gains)),
                core.BacksteppingController_[7](core.BacksteppingParams_[7](nominal=nom_c,
                                                                              **gains)))
    if law == "pd":
        return (ref.PDController(ref.PDParams(nominal=nom_r, **gains)),
                core.PDController(core.PDParams(nominal=nom_c, **gains)))
    return (ref.ComputedTorqueController(ref.ComputedTorqueParams(nominal=nom_r, **gains)),
            core.ComputedTorqueController(core.ComputedTorqueParams(nominal=nom_c, **gains)))


UNEQUAL2 = {"fv": {"r1": [4.0, 17.0]},
            "backstepping": {"r1": [3.0, 12.0], "r2": [15.0, 6.0]},
            "pd": {"kp": [150.0, 40.0], "kd": [25.0, 4.0]},
            "computed_torque": {"kp": [900.0, 100.0], "kd": [60.0, 20.0]}}
ESTIMATES = {"fv": ("a_hat", "theta_hat"), "backstepping": ("W_hat", "theta_hat"),
             "pd": (), "computed_torque": ()}


def _core_estimate(ctl, name):
    return np.asarray(getattr(ctl.state, name))


@pytest.mark.parametrize("law", list(UNEQUAL2))
def test_unequal_gains_n2_core_equals_reference_per_step(law):
    c_ref, c_core = _pair2(law, **UNEQUAL2[law])
    rng = np.random.default_rng(4201)
    worst = 0.0
    for k in range(300):  # one controller each, stepped on: the estimates evolve
        q, qd = rng.uniform(-2, 2, 2), rng.uniform(-3, 3, 2)
        xd, xdd, xddd = rng.uniform(-1, 1, (3, 2))
        t = 1e-3 * k
        tau_r = c_ref.step(t, q, qd, ref.ReferenceSample(xd, xdd, xddd), 1e-3)
        tau_c = np.asarray(c_core.step(t, q, qd, (xd, xdd, xddd), 1e-3))
        worst = max([worst, rel_diff(tau_c, tau_r)] + [
            rel_diff(_core_estimate(c_core, e), getattr(c_ref, e)) for e in ESTIMATES[law]])
    assert worst <= RTOL_STEP
    # the gains are really unequal on both sides, as given
    for name, value in UNEQUAL2[law].items():
        assert np.array_equal(getattr(c_core.params, name), value)
        assert np.array_equal(getattr(c_ref.params, name), value)


# --- n = 7: the Panda ------------------------------------------------------------------------


def _unequal7(rng, law):
    if law == "fv":
        return {"r1": rng.uniform(1, 20, 7)}
    if law == "backstepping":
        return {"r1": rng.uniform(1, 20, 7), "r2": rng.uniform(1, 20, 7)}
    return {"kp": rng.uniform(10, 500, 7), "kd": rng.uniform(1, 50, 7)}


@pytest.mark.parametrize("law", ["fv", "backstepping", "pd", "computed_torque"])
def test_unequal_gains_n7_core_equals_reference_per_step(law):
    cn = NJP.CoreN7()
    plant, nominal = NJP._reference_models()
    _, cnominal = NJP._core_models(cn)
    rng = np.random.default_rng(4207)
    worst = 0.0
    for _ in range(10):
        c_ref, network, gains, est = NJP._random_law_case(rng, law, nominal)
        unequal = _unequal7(rng, law)
        for name, value in unequal.items():
            setattr(c_ref.params, name, value)
        gains = {**gains, **unequal}  # the other random gains too, on both sides
        c_core = cn.controller(law, cnominal, network, gains)
        for name, value in est.items():
            setattr(c_ref, name, np.array(value) if np.ndim(value) else value)
        cn.set_estimates(c_core, **est)
        t, q, qd, sample, dt = NJP._random_step(rng, plant)
        tau_ref = c_ref.step(t, q, qd, sample, dt)
        tau_core = cn.step(c_core, t, q, qd, sample, dt)
        worst = max([worst, rel_diff(tau_core, tau_ref)] + [
            rel_diff(cn.estimate(c_core, k), getattr(c_ref, k)) for k in est])
        for name, value in unequal.items():
            assert np.array_equal(np.asarray(getattr(c_core.params, name)), value)
    assert worst <= RTOL_STEP, law


# --- known answers -----------------------------------------------------------------------------

SCALAR = {"fv": {"r1": 13.0}, "backstepping": {"r1": 7.0, "r2": 11.0},
          "pd": {"kp": 80.0, "kd": 9.0}, "computed_torque": {"kp": 300.0, "kd": 30.0}}


def _run(ctl, core_side: bool, steps: int = 50):
    """tau of `steps` steps from a fixed sequence of states (the estimates evolve)."""
    rng = np.random.default_rng(99)
    out = []
    for k in range(steps):
        q, qd = rng.uniform(-2, 2, 2), rng.uniform(-3, 3, 2)
        xd, xdd, xddd = rng.uniform(-1, 1, (3, 2))
        sample = (xd, xdd, xddd) if core_side else ref.ReferenceSample(xd, xdd, xddd)
        out.append(np.asarray(ctl.step(1e-3 * k, q, qd, sample, 1e-3)))
    return np.array(out)


@pytest.mark.parametrize("law", list(SCALAR))
def test_equal_entries_are_the_scalar_gain_exactly(law):
    vec = {k: [v, v] for k, v in SCALAR[law].items()}
    r_s, c_s = _pair2(law, **SCALAR[law])
    r_v, c_v = _pair2(law, **vec)
    assert np.array_equal(_run(r_s, False), _run(r_v, False))  # same bits, reference
    assert np.array_equal(_run(c_s, True), _run(c_v, True))  # same bits, core
    # a scalar reads back as the array of n equal entries (core), kept as given (reference)
    for name, v in SCALAR[law].items():
        got = getattr(c_s.params, name)
        assert isinstance(got, np.ndarray) and got.dtype == np.float64 and got.shape == (2,)
        assert np.array_equal(got, [v, v])


def _tau_and_internals(ctl, core_side, q, qd, xd, xdd, xddd):
    sample = (xd, xdd, xddd) if core_side else ref.ReferenceSample(xd, xdd, xddd)
    tau = np.asarray(ctl.step(0.3, q, qd, sample, 1e-3))
    return tau, {k: np.asarray(v) for k, v in ctl.internals.items()}


# (law, gain changed, the term of the law it multiplies, where the change shows)
ONE_JOINT = [("fv", "r1", "s", "tau"), ("backstepping", "r2", "z2", "tau"),
             ("pd", "kp", "e", "tau"), ("pd", "kd", "edot", "tau"),
             ("computed_torque", "kp", "e", "v"), ("computed_torque", "kd", "edot", "v")]


@pytest.mark.parametrize("core_side", [True, False], ids=["core", "reference"])
@pytest.mark.parametrize("law,gain,term,shows", ONE_JOINT)
def test_changing_joint_k_gain_changes_only_joint_k(law, gain, term, shows, core_side):
    base = UNEQUAL2[law]
    q, qd = np.array([0.4, -0.9]), np.array([0.7, -0.3])
    xd, xdd, xddd = np.array([0.1, 0.2]), np.array([-0.5, 0.6]), np.array([0.3, -0.2])
    pick = 1 if core_side else 0
    tau0, int0 = _tau_and_internals(_pair2(law, **base)[pick], core_side, q, qd, xd, xdd, xddd)
    for k in range(2):
        changed = dict(base)
        g = np.array(base[gain], dtype=float)
        g[k] += 2.5
        changed[gain] = g
        tau, internals = _tau_and_internals(_pair2(law, **changed)[pick], core_side, q, qd, xd,
                                            xdd, xddd)
        before = tau0 if shows == "tau" else int0[shows]
        after = tau if shows == "tau" else internals[shows]
        want = before.copy()
        want[k] -= 2.5 * int0[term][k]
        np.testing.assert_allclose(after, want, rtol=1e-12, atol=1e-12)
        other = 1 - k
        assert after[other] == before[other], (law, gain, k)  # untouched, bit for bit
        assert after[k] != before[k]


@pytest.mark.parametrize("core_side", [True, False], ids=["core", "reference"])
def test_backstepping_r1_moves_only_joint_k_of_alpha(core_side):
    q, qd = np.array([0.4, -0.9]), np.array([0.7, -0.3])
    xd, xdd, xddd = np.array([0.1, 0.2]), np.array([-0.5, 0.6]), np.array([0.3, -0.2])
    pick = 1 if core_side else 0
    r1 = np.array([3.0, 12.0])
    for k in range(2):
        g = r1.copy()
        g[k] += 4.0
        _, i = _tau_and_internals(_pair2("backstepping", r1=g)[pick], core_side, q, qd, xd,
                                  xdd, xddd)
        k1 = 0.5 + g  # (7): alpha = xd_dot - k1 z1, per joint
        np.testing.assert_allclose(i["alpha"], xdd - k1 * (q - xd), rtol=1e-14, atol=1e-14)
        np.testing.assert_allclose(i["alpha_dot"], xddd - k1 * (qd - xdd), rtol=1e-14,
                                   atol=1e-14)


def test_n7_one_joint_gain_acts_on_that_joint_only():
    cn = NJP.CoreN7()
    plant, nominal = NJP._reference_models()
    _, cnominal = NJP._core_models(cn)
    rng = np.random.default_rng(4208)
    t, q, qd, sample, dt = NJP._random_step(rng, plant)
    r1 = rng.uniform(2, 15, 7)
    network = ref.RbfNetwork.default(14, NJP.N_NODES)
    tau0 = cn.step(cn.controller("fv", cnominal, network, {"r1": r1}), t, q, qd, sample, dt)
    s = ref.FVParams.for_model(nominal).beta * (q - sample.xd) + (qd - sample.xd_dot)
    for k in (0, 3, 6):
        g = r1.copy()
        g[k] += 3.0
        tau = cn.step(cn.controller("fv", cnominal, network, {"r1": g}), t, q, qd, sample, dt)
        want = tau0.copy()
        want[k] -= 3.0 * s[k]
        np.testing.assert_allclose(tau, want, rtol=1e-12, atol=1e-9)
        assert np.array_equal(np.delete(tau, k), np.delete(tau0, k))


# --- the one-period bound, per joint -----------------------------------------------------------


def test_gain_bound_names_the_joint_over_it():
    nom_c, nom_r = core.nominal(core.ArmParams(), KNOWN), ref.nominal(ref.ArmParams(), KNOWN)
    from armctl.reference.gain_bound import describe, gain_bound_problem

    dt = 1e-3
    p_r = ref.FVParams(nominal=nom_r, r1=[5.0, 30.0])
    p_c = core.FVParams_[7](nominal=nom_c, r1=[5.0, 30.0])
    prob = gain_bound_problem(p_r, dt)
    assert prob is not None and prob.gain == "r1" and prob.joint == 1 and not prob.uniform
    assert prob.gain_value == 30.0 and prob.bound < 30.0
    root = type(p_c).__name__
    msg = p_c.gain_bound_problem(dt)
    assert msg == describe(prob, root)  # the same message on both sides
    assert msg.startswith(f"{root}.r1[1]: the loop gain 30 N m s/rad of joint 1")
    # joint 1 inside, joint 0 over: joint 0 named
    p_c.r1 = [30.0, 5.0]
    assert p_c.gain_bound_problem(dt).startswith(f"{root}.r1[0]: the loop gain 30")
    p_c.r1 = [5.0, 5.0]
    assert p_c.gain_bound_problem(dt) is None
    # backstepping r2 per joint: k2 = 0.5 + r2 of the joint
    b = core.BacksteppingParams_[7](nominal=nom_c, r2=[1.0, 40.0])
    assert b.gain_bound_problem(dt).startswith(
        f"{type(b).__name__}.r2[1]: the loop gain 40.5 N m s/rad of joint 1")
    assert gain_bound_problem(ref.BacksteppingParams(nominal=nom_r, r2=[1.0, 40.0]), dt).joint == 1
