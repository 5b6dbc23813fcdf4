"""Bad input, for the core (armctl_core) and the reference (armctl.reference).

Every case is its own test: the error is a ValueError or TypeError whose message names the
field at fault, and a rejected step leaves the adaptive estimates exactly as they were.
Arrays the core returns for fields and state are read-only: a write raises instead of being
silently lost on a copy.
"""

from __future__ import annotations

import re

import armctl_core as core
import numpy as np
import pytest
from conftest import ref

IMPLS = ("core", "reference")
KINDS = ("backstepping", "fv")
NAN, INF = float("nan"), float("inf")


def names(field: str) -> str:
    """A regex matching the field's name as a whole word ("q" does not match "qd")."""
    return rf"(?<!\w){re.escape(field)}(?!\w)"


def make_controller(impl: str, kind: str):
    lib = core if impl == "core" else ref
    ctl = lib.BacksteppingController() if kind == "backstepping" else lib.FVController()
    traj = ref.SinusoidReference()
    for k in range(20):  # a few good steps: estimates away from their initial values
        t = k * 1e-3
        s = traj.sample(t)
        ctl.step(t, s.xd + 0.1, s.xd_dot - 0.2, sample(impl, s.xd, s.xd_dot, s.xd_ddot), 1e-3)
    return ctl


def sample(impl, xd, xd_dot, xd_ddot):
    """A reference sample holding the raw values (the core takes a plain 3-tuple too, which is
    how a non-finite or ill-shaped sample reaches its step)."""
    if impl == "core":
        return (xd, xd_dot, xd_ddot)
    return ref.ReferenceSample(xd, xd_dot, xd_ddot)


def estimates(ctl) -> dict:
    out = {"theta_hat": ctl.theta_hat}
    if hasattr(ctl, "W_hat"):
        out["W_hat"] = np.array(ctl.W_hat, copy=True)
    if hasattr(ctl, "a_hat"):
        out["a_hat"] = ctl.a_hat
    return out


def assert_same_estimates(before: dict, after: dict) -> None:
    assert before.keys() == after.keys()
    for k, v in before.items():
        np.testing.assert_array_equal(after[k], v, err_msg=k)
        assert np.asarray(after[k]).tobytes() == np.asarray(v).tobytes(), k  # bit for bit


GOOD = dict(t=1.0, q=np.array([0.5, 0.2]), qd=np.array([0.1, -0.3]), dt=1e-3)
GOOD_REF = dict(xd=np.array([0.8, 0.5]), xd_dot=np.array([0.5, -0.8]),
                xd_ddot=np.array([-0.8, -0.5]))

# (argument, bad value, expected exception, field named in the message)
STEP_CASES = []
for _f in ("q", "qd"):
    STEP_CASES += [
        (_f, np.array([NAN, 0.0]), ValueError, _f),
        (_f, np.array([0.0, INF]), ValueError, _f),
        (_f, np.array([-INF, 0.0]), ValueError, _f),
        (_f, np.zeros(3), ValueError, _f),
        (_f, np.zeros((2, 1)), ValueError, _f),
        (_f, np.zeros(1), ValueError, _f),
        (_f, 0.5, ValueError, _f),
        (_f, np.array([1 + 1j, 0.0]), TypeError, _f),
        (_f, np.array(["a", "b"]), TypeError, _f),
        (_f, np.array([True, False]), TypeError, _f),
        (_f, np.array([0.1, 0.2], dtype=object), TypeError, _f),
    ]
STEP_CASES += [
    ("t", NAN, ValueError, "t"),
    ("t", INF, ValueError, "t"),
    ("t", 1j, TypeError, "t"),
    ("t", "1.0", TypeError, "t"),
    ("t", True, TypeError, "t"),
    ("dt", NAN, ValueError, "dt"),
    ("dt", INF, ValueError, "dt"),
    ("dt", 0.0, ValueError, "dt"),
    ("dt", -1e-3, ValueError, "dt"),
    ("dt", "0.001", TypeError, "dt"),
    ("dt", 1e-3 + 0j, TypeError, "dt"),
]
for _f in ("xd", "xd_dot", "xd_ddot"):
    STEP_CASES += [
        (_f, np.array([NAN, 0.0]), ValueError, f"reference.{_f}"),
        (_f, np.array([0.0, INF]), ValueError, f"reference.{_f}"),
        (_f, np.zeros(3), ValueError, f"reference.{_f}"),
        (_f, np.array([1j, 0.0]), TypeError, f"reference.{_f}"),
        (_f, np.array(["a", "b"]), TypeError, f"reference.{_f}"),
    ]


def _case_id(case):
    arg, value, exc, _ = case
    v = np.asarray(value)
    desc = f"{v.dtype}{list(v.shape)}" if v.dtype.kind in "cUOb" or v.shape != (2,) else repr(value)
    return f"{arg}-{desc}-{exc.__name__}"


@pytest.mark.parametrize("case", STEP_CASES, ids=[_case_id(c) for c in STEP_CASES])
@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("impl", IMPLS)
def test_rejected_step_names_field_and_keeps_estimates(impl, kind, case):
    arg, value, exc, field = case
    ctl = make_controller(impl, kind)
    before = estimates(ctl)
    args = dict(GOOD)
    refs = dict(GOOD_REF)
    if arg in refs:
        refs[arg] = value
    else:
        args[arg] = value
    s = sample(impl, refs["xd"], refs["xd_dot"], refs["xd_ddot"])
    with pytest.raises(exc, match=names(field)):
        ctl.step(args["t"], args["q"], args["qd"], s, args["dt"])
    assert_same_estimates(before, estimates(ctl))
    # the controller still works afterwards, and a good step does change the estimates
    good = sample(impl, GOOD_REF["xd"], GOOD_REF["xd_dot"], GOOD_REF["xd_ddot"])
    tau = ctl.step(GOOD["t"], GOOD["q"], GOOD["qd"], good, GOOD["dt"])
    assert np.all(np.isfinite(tau))
    assert estimates(ctl)["theta_hat"] != before["theta_hat"]


@pytest.mark.parametrize("impl", IMPLS)
def test_reference_sample_of_wrong_type(impl):
    ctl = make_controller(impl, "fv")
    before = estimates(ctl)
    with pytest.raises(TypeError, match="reference"):
        ctl.step(0.0, GOOD["q"], GOOD["qd"], 42, 1e-3)
    assert_same_estimates(before, estimates(ctl))


# ----------------------------------------------------------------------------------------
# parameters
# ----------------------------------------------------------------------------------------


@pytest.mark.parametrize("value", [0.0, -1.0, NAN, INF])
@pytest.mark.parametrize("field", ["m1", "m2", "l1", "l2", "I1", "I2"])
@pytest.mark.parametrize("impl", IMPLS)
def test_arm_non_positive(impl, field, value):
    lib = core if impl == "core" else ref
    with pytest.raises(ValueError, match=names(field)):
        lib.ArmParams(**{field: value})


@pytest.mark.parametrize("field", ["lc1", "lc2", "g"])
@pytest.mark.parametrize("impl", IMPLS)
def test_arm_zero_allowed_negative_rejected(impl, field):
    # Both implementations accept the same ranges: a centre of mass on the joint axis and no
    # gravity are physical; negative values and NaN are not.
    lib = core if impl == "core" else ref
    assert getattr(lib.ArmParams(**{field: 0.0}), field) == 0.0
    for bad in (-1e-3, NAN, INF):
        with pytest.raises(ValueError, match=names(field)):
            lib.ArmParams(**{field: bad})


@pytest.mark.parametrize("value", [True, 1j, "2.0"])
@pytest.mark.parametrize("impl", IMPLS)
def test_arm_non_real(impl, value):
    lib = core if impl == "core" else ref
    with pytest.raises((TypeError, ValueError), match=names("m1")):
        lib.ArmParams(m1=value)


@pytest.mark.parametrize("impl", IMPLS)
def test_arm_field_assignment_keeps_old_value(impl):
    if impl == "reference":
        arm = ref.ArmParams()
        with pytest.raises(AttributeError):  # frozen dataclass: no assignment at all
            arm.m1 = -1.0
        assert arm.m1 == 2.0
    else:
        arm = core.ArmParams()
        with pytest.raises(ValueError, match=names("m1")):
            arm.m1 = -1.0
        assert arm.m1 == 2.0


@pytest.mark.parametrize("widths", [[2.0] * 6 + [0.0], [2.0] * 6 + [-1.0], [2.0] * 6 + [NAN]])
@pytest.mark.parametrize("impl", IMPLS)
def test_non_positive_widths(impl, widths):
    if impl == "core":
        with pytest.raises(ValueError, match=names("widths")):
            core.RbfNetwork_[(7, 4)](widths=widths)
        with pytest.raises(ValueError, match=names("width")):
            core.RbfNetwork_[(7, 4)](width=-2.0)
        net = core.RbfNetwork_[(7, 4)]()
        with pytest.raises(ValueError, match=names("widths")):
            net.widths = np.array(widths)
        np.testing.assert_array_equal(net.widths, np.full(7, 2.0))  # unchanged
    else:
        with pytest.raises(ValueError, match=names("widths")):
            ref.RbfNetwork(ref.default_centres(4, 7), np.array(widths))
        with pytest.raises(ValueError, match=names("width")):
            ref.RbfNetwork.default(4, 7, width=-2.0)


@pytest.mark.parametrize("shape", [(4, 6), (3, 7), (8, 7), (7, 4), (28,)])
@pytest.mark.parametrize("impl", IMPLS)
def test_centres_of_wrong_size(impl, shape):
    """An FV network has 4 inputs (x = [q, qd]) and, here, N = 7 nodes: centres (4, 7)."""
    centres = np.zeros(shape)
    if impl == "core":
        with pytest.raises(ValueError, match=names("centres")):
            core.RbfNetwork_[(7, 4)](centres=centres)
        net = core.RbfNetwork_[(7, 4)]()
        with pytest.raises(ValueError, match=names("centres")):
            net.centres = centres
        np.testing.assert_array_equal(net.centres, ref.default_centres(4, 7))  # unchanged
    else:
        with pytest.raises(ValueError, match=r"centres|widths|network"):
            net = ref.RbfNetwork(centres, np.full(7, 2.0))
            ref.FVParams(network=net)


@pytest.mark.parametrize("impl", IMPLS)
def test_w_hat0_of_wrong_size(impl):
    if impl == "core":
        p = core.BacksteppingParams()
        with pytest.raises(ValueError, match=names("W_hat0")):
            p.W_hat0 = np.zeros((5, 2))
        np.testing.assert_array_equal(p.W_hat0, np.zeros((7, 2)))
    else:
        with pytest.raises(ValueError, match=names("W_hat0")):
            ref.BacksteppingController(W_hat0=np.zeros((5, 2)))


@pytest.mark.parametrize("value", [0.0, -1e-3, NAN, INF])
@pytest.mark.parametrize("impl", IMPLS)
def test_simulate_non_positive_dt(impl, value):
    if impl == "core":
        with pytest.raises(ValueError, match=names("dt")):
            core.SimSettings(dt=value)
        s = core.SimSettings()
        with pytest.raises(ValueError, match=names("dt")):
            s.dt = value
        assert s.dt == 1e-3
    else:
        with pytest.raises(ValueError, match=names("dt")):
            ref.simulate(ref.ZeroController(), dt=value, duration=0.01)


@pytest.mark.parametrize("value", [-1, 1.5, True, "4"])  # 0: from the rate
@pytest.mark.parametrize("impl", IMPLS)
def test_simulate_bad_substeps(impl, value):
    if impl == "core":
        with pytest.raises((ValueError, TypeError), match=names("substeps")):
            core.SimSettings(substeps=value)
    else:
        with pytest.raises((ValueError, TypeError), match=names("substeps")):
            ref.simulate(ref.ZeroController(), substeps=value, duration=0.01)


@pytest.mark.parametrize("field", ["r1", "beta", "o0"])
@pytest.mark.parametrize("impl", IMPLS)
def test_fv_non_positive_gains(impl, field):
    lib = core if impl == "core" else ref
    with pytest.raises(ValueError, match=names(field)):
        lib.FVParams(**{field: 0.0})


@pytest.mark.parametrize("field", ["r1", "r2", "kappa"])
@pytest.mark.parametrize("impl", IMPLS)
def test_backstepping_non_positive_gains(impl, field):
    lib = core if impl == "core" else ref
    with pytest.raises(ValueError, match=names(field)):
        lib.BacksteppingParams(**{field: -1.0})


@pytest.mark.parametrize(
    "cls", ["ArmParams", "DisturbanceParams", "SinusoidReference", "FVParams",
            "BacksteppingParams", "SimSettings"]
)
@pytest.mark.parametrize("impl", IMPLS)
def test_unknown_keyword_field(impl, cls):
    if impl == "reference" and cls == "SimSettings":
        with pytest.raises(TypeError, match="bogus_field"):
            ref.simulate(ref.ZeroController(), bogus_field=1.0)
        return
    lib = core if impl == "core" else ref
    with pytest.raises(TypeError, match="bogus_field"):
        getattr(lib, cls)(bogus_field=1.0)


@pytest.mark.parametrize("field,value", [("F", np.zeros(3)), ("Mexo", np.zeros((2, 3))),
                                         ("omega0", [NAN, 1.0]), ("fd_amplitude", [1j, 0.0])])
@pytest.mark.parametrize("impl", IMPLS)
def test_disturbance_bad_arrays(impl, field, value):
    lib = core if impl == "core" else ref
    with pytest.raises((ValueError, TypeError), match=names(field)):
        lib.DisturbanceParams(**{field: np.asarray(value)})


# ----------------------------------------------------------------------------------------
# read-only arrays of the core
# ----------------------------------------------------------------------------------------


def _core_arrays():
    bs, fv = core.BacksteppingController(), core.FVController()
    s = ref.SinusoidReference().sample(0.1)
    bs.step(0.1, [0.3, 0.7], [0.0, 0.0], core.ReferenceSample(*s), 1e-3)
    fv.step(0.1, [0.3, 0.7], [0.0, 0.0], core.ReferenceSample(*s), 1e-3)
    st = core.BacksteppingState()
    return {
        "BacksteppingController.W_hat": lambda: bs.W_hat,
        "BacksteppingController.tau": lambda: bs.tau,
        "BacksteppingController.internals[z2]": lambda: bs.internals["z2"],
        "FVController.internals[s]": lambda: fv.internals["s"],
        "BacksteppingState.W_hat": lambda: st.W_hat,
        "BacksteppingParams.W_hat0": lambda: core.BacksteppingParams().W_hat0,
        "DisturbanceParams.F": lambda: core.DisturbanceParams().F,
        "DisturbanceParams.omega0": lambda: core.DisturbanceParams().omega0,
        "SinusoidReference.phase": lambda: core.SinusoidReference().phase,
        "ReferenceSample.xd": lambda: core.ReferenceSample(*s).xd,
        "SimSettings.q0": lambda: core.SimSettings().q0,
        "RbfNetwork.centres": lambda: core.FVParams().network.centres,
        "RbfNetwork.widths": lambda: core.FVParams().network.widths,
        "inertia": lambda: core.inertia(core.ArmParams(), [0.1, 0.2]),
    }


@pytest.mark.parametrize("name", list(_core_arrays()))
def test_core_field_arrays_are_read_only(name):
    arr = _core_arrays()[name]()
    assert isinstance(arr, np.ndarray) and arr.dtype == np.float64
    assert not arr.flags.writeable
    with pytest.raises(ValueError, match="read-only"):
        arr.flat[0] = 123.0


def test_core_state_write_goes_through_assignment():
    """The way to change a field is to assign the whole array; that is checked and sticks."""
    p = core.BacksteppingParams()
    p.W_hat0 = np.ones((7, 2))
    np.testing.assert_array_equal(p.W_hat0, np.ones((7, 2)))
    d = core.DisturbanceParams()
    d.omega0 = [2.0, 3.0]
    np.testing.assert_array_equal(d.omega0, [2.0, 3.0])
    with pytest.raises(ValueError, match=names("omega0")):
        d.omega0 = [NAN, 3.0]
    np.testing.assert_array_equal(d.omega0, [2.0, 3.0])


@pytest.mark.parametrize("name", ["F", "omega0"])
def test_reference_field_arrays_are_read_only(name):
    arr = getattr(ref.DisturbanceParams(), name)
    with pytest.raises(ValueError, match="read-only"):
        arr.flat[0] = 1.0
