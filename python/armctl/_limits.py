"""Resource limits shared by both implementations (the compiled core states the same ones).

A run records n + 1 = round(duration / dt) + 1 samples of t, nine 2-vectors (q, qd, omega,
xd, xd_dot, xd_ddot, tau, f, mu) and the controller's internals, all float64. Before anything
is allocated, that size is compared with a memory budget: the ``memory_budget`` argument, else
the environment variable ``ARMCTL_MEMORY_BUDGET``, else :data:`DEFAULT_MEMORY_BUDGET` (2 GiB).
A budget is a positive number of bytes or a size with a unit: ``B``, ``kB``/``KB``, ``MB``,
``GB``, ``TB`` (decimal) or ``KiB``, ``MiB``, ``GiB``, ``TiB`` (binary), e.g. ``"500MB"``.
"""

from __future__ import annotations

import math
import os
import re

DEFAULT_MEMORY_BUDGET = 2.0 * 1024**3
MAX_DT = 3600.0            #: largest control period (s): kMaxDt of types.hpp
MAX_SUBSTEPS = 1_000_000   #: kMaxSubsteps of simulator.hpp
#: Longest RK4 step h (s) of the default substep rule, kMaxStep of simulator.hpp: with
#: ``substeps = 0`` a run takes the fewest RK4 steps per control period with dt/substeps <=
#: MAX_STEP (docs/INTEGRATOR.md: 4 at 1 kHz, 1 at 10 kHz).
MAX_STEP = 0.25e-3
MAX_PERIODS = 1e9          #: duration / dt cap, kMaxPeriods of simulator.hpp
MIN_WIDTH = 1e-150         #: smallest RBF width b_j, kMinWidth of rbf_network.hpp

#: Scalar internal columns per controller, as the core records them (Output::kInternals).
INTERNALS = {"backstepping": 12, "fv": 11, "pd": 4, "computed_torque": 6, "zero": 0}

_UNITS = {"": 1.0, "B": 1.0, "kB": 1e3, "KB": 1e3, "MB": 1e6, "GB": 1e9, "TB": 1e12,
          "KiB": 1024.0, "MiB": 1024.0**2, "GiB": 1024.0**3, "TiB": 1024.0**4}
_BYTES = re.compile(r"^\s*([0-9.eE+\-]+)\s*([A-Za-z]*)\s*$")


def parse_bytes(text: str) -> float | None:
    """The number of bytes ``text`` states, or None when it is not a valid positive size."""
    m = _BYTES.match(text)
    if not m or m.group(2) not in _UNITS:
        return None
    try:
        value = float(m.group(1)) * _UNITS[m.group(2)]
    except ValueError:
        return None
    return value if math.isfinite(value) and value > 0 else None


def memory_budget(arg=None) -> float:
    """The budget in bytes: ``arg`` (bytes or a size string) when not None, else the
    environment variable ARMCTL_MEMORY_BUDGET, else 2 GiB. ValueError naming the source."""
    if arg is not None:
        if isinstance(arg, str):
            value = parse_bytes(arg)
        elif isinstance(arg, (int, float)) and not isinstance(arg, bool):
            value = float(arg) if math.isfinite(arg) and arg > 0 else None
        else:
            value = None
        if value is None:
            raise ValueError("memory_budget: expected a positive number of bytes or a size such "
                             f"as '2GiB' or '500MB', got {arg!r}")
        return value
    env = os.environ.get("ARMCTL_MEMORY_BUDGET", "")
    if not env:
        return DEFAULT_MEMORY_BUDGET
    value = parse_bytes(env)
    if value is None:
        raise ValueError("ARMCTL_MEMORY_BUDGET: expected a positive number of bytes or a size "
                         f"such as '2GiB' or '500MB', got '{env}'")
    return value


def format_bytes(b: float) -> str:
    """A byte count for messages, one decimal, in KiB, MiB or GiB."""
    if b >= 1024.0**3:
        return f"{b / 1024.0**3:.1f} GiB"
    if b >= 1024.0**2:
        return f"{b / 1024.0**2:.1f} MiB"
    return f"{b / 1024.0:.1f} KiB"


def substeps_for_rate(dt: float) -> int:
    """RK4 steps per control period of the rule ``substeps = 0`` (simulator.hpp
    ``substeps_for_rate``, written apart here): the fewest m >= 1 with dt/m <= MAX_STEP, the
    ratio taken up to a relative 1e-12 so that dt = 1 ms gives exactly 4 (and 0.1 ms 1, 1/3 ms
    2, 10 ms 40), capped at MAX_SUBSTEPS. ``dt``: the control period (s), finite and > 0."""
    m = math.ceil(dt / MAX_STEP * (1.0 - 1e-12))
    return int(min(max(m, 1), MAX_SUBSTEPS))


def resolve_substeps(dt: float, substeps: int) -> int:
    """The RK4 steps per period a run takes: ``substeps`` when given (>= 1), else (0) the
    rule's count :func:`substeps_for_rate`."""
    return int(substeps) if substeps > 0 else substeps_for_rate(dt)


def check_settings(dt, substeps, duration) -> None:
    """The SimSettings rules of the core (simulator.hpp invalid_field), with its messages."""
    if not (math.isfinite(dt) and 0 < dt <= MAX_DT):
        raise ValueError("SimSettings.dt: must be finite, > 0 and <= 3600 s (kMaxDt)")
    if not 0 <= substeps <= MAX_SUBSTEPS:
        raise ValueError(f"SimSettings.substeps: must be an int in [0, {MAX_SUBSTEPS}], "
                         f"got {substeps}")
    if not (math.isfinite(duration) and duration >= dt and duration / dt <= MAX_PERIODS):
        raise ValueError("SimSettings.duration: must be finite, >= dt and at most 1e9 control "
                         "periods (duration/dt <= 1e9)")


def check_memory(dt, duration, internals: int, budget=None) -> None:
    """MemoryError stating what the outputs would need when above the budget."""
    rows = round(duration / dt) + 1
    need = rows * (1 + 18 + internals) * 8.0
    limit = memory_budget(budget)
    if need > limit:
        raise MemoryError(
            f"SimSettings.duration: {rows} samples (duration/dt + 1) would need "
            f"{format_bytes(need)} of output, above the memory budget of {format_bytes(limit)} "
            "(raise it with memory_budget= or ARMCTL_MEMORY_BUDGET); nothing was allocated")
