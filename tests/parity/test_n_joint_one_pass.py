"""The 7-joint laws on the core's one recursive pass against the NumPy reference's matrices.

For a Pinocchio model the core evaluates FV (19) and backstepping (9) with one passivity-based
Newton-Euler pass, M_bar a + C_bar w + G_bar (FV: a = -L, w = qd - s; backstepping: a = 0,
w = alpha), and gives the disturbance observer M_bar qd and C_bar^T qd - G_bar from the same
pass (cpp/include/armctl/one_pass.hpp); the reference (python/armctl/reference) forms M_bar,
C_bar, G_bar as matrices with pin.crba, pin.computeCoriolisMatrix and
pin.computeGeneralizedGravity. Per law and option (observer off, on; the hardened FV preset),
one controller of each steps through 300 consecutive random states and reference samples on
the Panda (60 % nominal): tau, the estimates and the observer's d_hat agree to 1e-12 relative
at every step (the estimates and the observer carried on from step to step, as in a run).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from conftest import load_test_module, ref, rel_diff

RTOL_STEP = 1e-12
STEPS = 300


P = load_test_module("parity/test_n_joint_parity.py", "n_joint_parity_helpers")


def _pair(cn, law: str, variant: str, nominal, cnominal, rng):
    """A reference and a core controller of `law` with the same gains, network and options."""
    n_in = {"fv": 14, "backstepping": 28}[law]
    network = ref.RbfNetwork(rng.uniform(-2, 2, (n_in, P.N_NODES)),
                             rng.uniform(0.5, 3.0, P.N_NODES))
    dt = 1e-3
    if law == "fv":
        gains = {"r1": rng.uniform(1, 20), "beta": rng.uniform(1, 20), "o0": rng.uniform(0.1, 2)}
        if variant == "hardened":
            rp = ref.FVParams.hardened(dt, nominal=nominal, network=network,
                                       safety=ref.SafetyParams.for_joints(7), **gains)
        else:
            rp = ref.FVParams.for_model(nominal, network=network, **gains)
        c_ref = ref.FVController
    else:
        gains = {"r1": rng.uniform(1, 20), "r2": rng.uniform(1, 20),
                 "kappa": rng.uniform(0.1, 2), "sigma1": rng.uniform(0, 0.01),
                 "sigma2": rng.uniform(0, 0.2)}
        rp = ref.BacksteppingParams.for_model(nominal, network=network, **gains)
        c_ref = ref.BacksteppingController
    if variant == "observer":
        rp = replace(rp, observer=replace(rp.observer, enabled=True))
    c_core = cn.controller(law, cnominal, network, gains)
    p = c_core.params
    if variant == "hardened":
        p = type(p).hardened(dt, p)
        assert p.observer.enabled and p.robust_gain_max == pytest.approx(rp.robust_gain_max,
                                                                          rel=1e-12)
    elif variant == "observer":
        obs = p.observer
        obs.enabled = True
        p.observer = obs
        assert p.observer.enabled
    c_core = type(c_core)(p)
    return c_ref(rp), c_core


@pytest.mark.parametrize(("law", "variant"), [
    ("fv", "off"), ("fv", "observer"), ("fv", "hardened"),
    ("backstepping", "off"), ("backstepping", "observer")])
def test_one_pass_laws_against_reference_matrices(law, variant):
    cn = P.CoreN7()
    plant, nominal = P._reference_models()
    _, cnominal = P._core_models(cn)
    rng = np.random.default_rng({"fv": 7100, "backstepping": 7200}[law]
                                + ["off", "observer", "hardened"].index(variant))
    c_ref, c_core = _pair(cn, law, variant, nominal, cnominal, rng)
    est = ("a_hat", "theta_hat") if law == "fv" else ("W_hat", "theta_hat")
    worst, t = 0.0, 0.0
    for k in range(STEPS):
        q, qd = P.NJM.random_state(rng, plant, 1.5)
        sample = ref.ReferenceSample(q + 0.1 * rng.uniform(-1, 1, 7), rng.normal(size=7),
                                     rng.normal(size=7))
        dt = 1e-3 if k % 2 else 5e-4
        t += dt
        tau_ref = c_ref.step(t, q, qd, sample, dt)
        tau_core = cn.step(c_core, t, q, qd, sample, dt)
        diffs = [rel_diff(tau_core, tau_ref), rel_diff(c_core.d_hat, c_ref.observer_state["d_hat"])]
        diffs += [rel_diff(cn.estimate(c_core, name), getattr(c_ref, name)) for name in est]
        worst = max([worst, *diffs])
    assert worst <= RTOL_STEP, (law, variant, worst)
    if variant != "off":  # the observer ran: its estimate moved off zero on both sides
        assert np.max(np.abs(c_ref.observer_state["d_hat"])) > 0.0
