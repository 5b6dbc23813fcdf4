"""The C++ core against the NumPy reference for n = 7 (the Panda through Pinocchio on both sides):

* the model: M, C, G and forward dynamics at 200 random states agree to 1e-12 relative;
* controller steps (FV, backstepping, PD + gravity, computed torque) from random states,
  random reference samples and random estimates agree to 1e-12 in tau and the estimates;
* a whole closed loop of backstepping (7 joints, 5 s at 1 kHz, RK4 with 4 substeps, the paper's
  disturbance repeated over the joints) agrees to 1e-9 in q.

The nominal model is the Panda's URDF with 60 % of every mass and inertia tensor and armature
0.06 (tests/reference/n_joint_models.py: scaled_urdf), read by both implementations.

The three comparisons use the core's n-joint bindings (PinocchioModel7, FVParams7(nominal, ...),
FVController7, BacksteppingController7, PDController7, ComputedTorqueController7,
ReferenceSample7, SinusoidReference7, DisturbanceParams7, SimSettings7, simulate); every call to
the core is one line of :class:`CoreN7`.  Measured against them: the model terms agree
exactly (0), lambda_min to 4e-16, the laws' steps to 4e-16, the 5 s loop to 2.2e-16 in q.
"""

from __future__ import annotations

import numpy as np
import pytest
from conftest import load_test_module, ref, rel_diff

RTOL_STEP = 1e-12  # per step
ATOL_LOOP = 1e-9  # whole loop, q [rad]
N_NODES = 7
KNOWN = 0.6  # the nominal model: 60 % of the plant (sec. 4)


NJM = load_test_module("reference/n_joint_models.py", "n_joint_models_parity")


class CoreN7:
    """Every call the n = 7 comparisons make to the compiled core, one line each, with the
    names the core's n-joint bindings use (bind_pinocchio.cpp, bind_arm_n.cpp:
    PinocchioModel7, FVParams7(nominal, **fields), FVController7, ..., ReferenceSample7,
    DisturbanceParams7, SinusoidReference7, SimSettings7, simulate)."""

    def __init__(self):
        import armctl_core as core

        self.core = core

    def model(self, urdf: str, locked, armature: float):
        """armctl::PinocchioModel<7> from a URDF path or text, fingers locked."""
        return self.core.PinocchioModel7(urdf, locked_joints=list(locked),
                                         armature=np.full(7, armature))

    def terms(self, model, q, qd, tau, f):
        """M, C, G and forward dynamics of the core's model (its methods)."""
        return (np.asarray(model.inertia(q)), np.asarray(model.coriolis(q, qd)),
                np.asarray(model.gravity(q)), np.asarray(model.forward_dynamics(q, qd, tau, f)))

    def controller(self, law: str, nominal, network, gains: dict):
        """A 7-joint controller of ``law`` (fv, backstepping, pd, computed_torque)."""
        stem = {"fv": "FV", "backstepping": "Backstepping", "pd": "PD",
                "computed_torque": "ComputedTorque"}[law]
        p = getattr(self.core, f"{stem}Params7")(nominal, **gains)
        if network is not None:
            p.network = self.core.RbfNetwork_[(N_NODES, network.n_inputs)](
                centres=network.centres, widths=network.widths)
        return getattr(self.core, f"{stem}Controller7")(p)

    def set_estimates(self, ctl, **estimates):
        state = ctl.state
        for name, value in estimates.items():
            setattr(state, name, value)
        ctl.state = state

    def estimate(self, ctl, name):
        return np.asarray(getattr(ctl.state, name))

    def step(self, ctl, t, q, qd, sample, dt):
        ref = self.core.ReferenceSample7(sample.xd, sample.xd_dot, sample.xd_ddot)
        return np.asarray(ctl.step(t, q, qd, ref, dt))

    def simulate_q(self, ctl, plant, reference, dt, substeps, duration, q0):
        """q of a whole closed loop (the disturbance: the paper's, repeated over 7 joints)."""
        c = self.core
        sin = c.SinusoidReference7(amplitude=reference.amplitude,
                                   frequency=reference.frequency, phase=reference.phase,
                                   offset=reference.offset)
        settings = c.SimSettings7(dt=dt, substeps=substeps, duration=duration, q0=q0,
                                  qd0=np.zeros(7))
        out = c.simulate(ctl, plant, c.DisturbanceParams7(), sin, settings)
        assert out["status"] == "ok", out["status"]
        return np.asarray(out["q"])


# --- the reference side ------------------------------------------------------------------


def _reference_models():
    """The Panda and its 60 % nominal (masses, inertia tensors and armature), each from the
    URDF text both implementations read."""
    plant = NJM.panda()
    nominal = ref.PinModel(_nominal_urdf(), locked_joints=NJM.PANDA_FINGERS,
                           armature=KNOWN * NJM.ARMATURE)
    return plant, nominal


def _nominal_urdf() -> str:
    return NJM.scaled_urdf(NJM.panda_urdf_path(), KNOWN)


def _core_models(cn):
    plant = cn.model(NJM.panda_urdf_path(), NJM.PANDA_FINGERS, NJM.ARMATURE)
    return plant, cn.model(_nominal_urdf(), NJM.PANDA_FINGERS, KNOWN * NJM.ARMATURE)


def _random_law_case(rng, law: str, nominal):
    """Gains, a random network (when the law has one) and random estimates of a law."""
    n_in = {"fv": 14, "backstepping": 28}.get(law)
    network = None
    if n_in is not None:
        centres = rng.uniform(-2, 2, (n_in, N_NODES))
        network = ref.RbfNetwork(centres, rng.uniform(0.5, 3.0, N_NODES))
    if law == "fv":
        gains = {"r1": rng.uniform(1, 20), "beta": rng.uniform(1, 20), "o0": rng.uniform(0.1, 2)}
        est = {"a_hat": rng.uniform(0, 2), "theta_hat": rng.uniform(0, 2)}
        p = ref.FVParams.for_model(nominal, network=network, **gains)
        return ref.FVController(p), network, gains, est
    if law == "backstepping":
        gains = {"r1": rng.uniform(1, 20), "r2": rng.uniform(1, 20), "kappa": rng.uniform(0.1, 2),
                 "sigma1": rng.uniform(0, 0.01), "sigma2": rng.uniform(0, 0.2)}
        est = {"W_hat": rng.normal(size=(N_NODES, 7)), "theta_hat": rng.uniform(0, 2)}
        p = ref.BacksteppingParams.for_model(nominal, network=network, **gains)
        return ref.BacksteppingController(p), network, gains, est
    gains = {"kp": rng.uniform(10, 500), "kd": rng.uniform(1, 50)}
    cls = ref.PDParams if law == "pd" else ref.ComputedTorqueParams
    ctl_cls = ref.PDController if law == "pd" else ref.ComputedTorqueController
    return ctl_cls(cls.for_model(nominal, **gains)), None, gains, {}


def _random_step(rng, plant):
    q, qd = NJM.random_state(rng, plant, 1.5)
    sample = ref.ReferenceSample(rng.uniform(-1, 1, 7), rng.normal(size=7), rng.normal(size=7))
    return rng.uniform(0, 5), q, qd, sample, float(rng.choice([1e-4, 1e-3]))


def _panda_reference():
    plant, _ = _reference_models()
    return ref.SinusoidReference.for_joints(7, amplitude=0.2, offset=plant.q_mid)


# --- the comparisons ---------------------------------------------------------------------


def test_n_joint_model_per_step():
    cn = CoreN7()
    rng = np.random.default_rng(7001)
    for mine_model, core_model in zip(_reference_models(), _core_models(cn)):
        worst = 0.0
        for _ in range(200):
            q, qd = NJM.random_state(rng, mine_model, 2.0)
            tau, f = rng.normal(size=7) * 20, rng.normal(size=7)
            mine = tuple(mine_model.dynamics_terms(q, qd)) + (
                mine_model.forward_dynamics(q, qd, tau, f),)
            theirs = cn.terms(core_model, q, qd, tau, f)
            worst = max([worst] + [rel_diff(b, a) for a, b in zip(mine, theirs)])
        assert worst <= RTOL_STEP
        # the same sampled configurations, so the same lambda_min (the FV gain bounds)
        assert core_model.min_inertia_eigenvalue() == pytest.approx(
            mine_model.min_inertia_eigenvalue(), rel=1e-12)


def test_n_joint_law_steps():
    cn = CoreN7()
    plant, nominal = _reference_models()
    _, cnominal = _core_models(cn)
    rng = np.random.default_rng(7002)
    for law in ("fv", "backstepping", "pd", "computed_torque"):
        worst = 0.0
        for _ in range(20):
            c_ref, network, gains, est = _random_law_case(rng, law, nominal)
            c_core = cn.controller(law, cnominal, network, gains)
            for name, value in est.items():
                setattr(c_ref, name, np.array(value) if np.ndim(value) else value)
            cn.set_estimates(c_core, **est)
            t, q, qd, sample, dt = _random_step(rng, plant)
            tau_ref = c_ref.step(t, q, qd, sample, dt)
            tau_core = cn.step(c_core, t, q, qd, sample, dt)
            diffs = [rel_diff(tau_core, tau_ref)] + [
                rel_diff(cn.estimate(c_core, k), getattr(c_ref, k)) for k in est]
            worst = max([worst] + diffs)
        assert worst <= RTOL_STEP, law


def test_n_joint_backstepping_loop_5s():
    cn = CoreN7()
    plant, nominal = _reference_models()
    cplant, cnominal = _core_models(cn)
    reference = _panda_reference()
    q0 = reference.sample(0.0).xd
    c_ref = ref.BacksteppingController(ref.BacksteppingParams.for_model(nominal))
    c_core = cn.controller("backstepping", cnominal, ref.RbfNetwork.default(28, N_NODES), {})
    r = ref.simulate(c_ref, arm=plant, reference=reference, dt=1e-3, substeps=4, duration=5.0,
                     q0=q0)
    q_core = cn.simulate_q(c_core, cplant, reference, 1e-3, 4, 5.0, q0)
    assert r["status"] == "ok" and q_core.shape == r["q"].shape == (5001, 7)
    assert float(np.max(np.abs(q_core - r["q"]))) <= ATOL_LOOP


def test_reference_side_of_the_n_joint_parity():
    # what the parity checks compare, on the reference side alone: every law steps on the
    # 7-joint Panda from the random cases (finite tau of shape (7,), estimates updated)
    plant, nominal = _reference_models()
    rng = np.random.default_rng(7003)
    for law in ("fv", "backstepping", "pd", "computed_torque"):
        c_ref, _, _, est = _random_law_case(rng, law, nominal)
        for name, value in est.items():
            setattr(c_ref, name, np.array(value) if np.ndim(value) else value)
        t, q, qd, sample, dt = _random_step(rng, plant)
        tau = c_ref.step(t, q, qd, sample, dt)
        assert tau.shape == (7,) and np.all(np.isfinite(tau)), law
        for name, value in est.items():
            assert not np.array_equal(getattr(c_ref, name), value), (law, name)
