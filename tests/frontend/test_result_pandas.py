"""SimulationResult as pandas (wide as python-control's ``to_pandas()``, and long) and its
``plot()``: shapes, names, values against the result's own arrays, and the figure's axes."""

from __future__ import annotations

import sys
import warnings
from pathlib import Path

import numpy as np
import pytest

try:
    import armctl
except ImportError:  # a bare checkout: the package lives in python/
    sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "python"))
    import armctl

pd = pytest.importorskip("pandas")


@pytest.fixture(scope="module")
def fv():
    return armctl.simulate("fv", dt=1e-3, duration=0.5)


def test_to_pandas_is_wide_like_python_control(fv):
    df = fv.to_pandas()
    n = len(fv.t)
    assert len(df) == n  # one row per sample, not per sample and signal
    assert df.columns[0] == "time"
    np.testing.assert_array_equal(df["time"].to_numpy(), fv.t)
    # python-control labels entry i of a vector signal name[i], 0-based (u[0], y[0], x[0])
    for name in ("q", "qd", "tau", "xd", "f", "mu", "omega"):
        for j in range(2):
            np.testing.assert_array_equal(df[f"{name}[{j}]"].to_numpy(),
                                          getattr(fv, name)[:, j])
    for name, a in fv.internals.items():
        a = np.asarray(a)
        if a.ndim == 1:
            np.testing.assert_array_equal(df[name].to_numpy(), a)
        else:
            for j in range(a.shape[1]):
                np.testing.assert_array_equal(df[f"{name}[{j}]"].to_numpy(), a[:, j])
    n_scalar = 1 + sum(2 for s in armctl.simulation.SIGNALS if s != "t") + sum(
        1 if np.ndim(a) == 1 else np.shape(a)[1] for a in fv.internals.values())
    assert df.shape == (n, n_scalar)
    assert all(df.dtypes == np.float64)
    assert df.attrs["controller"] == "fv" and df.attrs["status"] == fv.status
    # tracking error from the frame equals the result's
    np.testing.assert_allclose(df["q[0]"] - df["xd[0]"], fv.error[:, 0], rtol=0, atol=0)


def test_to_pandas_selection_and_errors(fv):
    df = fv.to_pandas(signals=["tau"], include_internals=False)
    assert list(df.columns) == ["time", "tau[0]", "tau[1]"]
    assert list(fv.to_pandas(signals="a_hat").columns) == ["time", "a_hat"]
    with pytest.raises(ValueError, match="signals: unknown signal 'nope'"):
        fv.to_pandas(signals=["nope"])
    with pytest.raises(ValueError, match="signals"):
        fv.to_pandas(signals=["z1"])  # a backstepping internal, not FV's


def test_long_form_under_its_own_name_and_the_deprecated_alias(fv):
    long = fv.to_pandas_long()
    wide = fv.to_pandas()
    assert list(long.columns) == ["time", "signal", "value"]
    assert len(long) == len(fv.t) * (wide.shape[1] - 1)
    # the long form pivots back to the wide values (names q1 <-> q[0])
    back = long.pivot(index="time", columns="signal", values="value")
    np.testing.assert_array_equal(back["tau2"].to_numpy(), wide["tau[1]"].to_numpy())
    np.testing.assert_array_equal(back["q1"].to_numpy(), fv.q[:, 0])
    with warnings.catch_warnings(record=True) as w:
        warnings.simplefilter("always")
        old = fv.to_dataframe()
    assert any(issubclass(x.category, DeprecationWarning) and "to_pandas_long" in
               str(x.message) for x in w)
    pd.testing.assert_frame_equal(old, long)


def test_plot_returns_the_figure_with_labelled_axes(fv):
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.figure import Figure

    fig = fv.plot()
    assert isinstance(fig, Figure)
    ax_e, ax_tau = fig.axes
    assert "(rad)" in ax_e.get_ylabel() and "error" in ax_e.get_ylabel()
    assert "(N·m)" in ax_tau.get_ylabel()
    assert "(s)" in ax_tau.get_xlabel()
    assert len(ax_e.lines) == 2 and len(ax_tau.lines) == 2
    np.testing.assert_array_equal(ax_e.lines[1].get_ydata(), fv.error[:, 1])
    np.testing.assert_array_equal(ax_tau.lines[0].get_ydata(), fv.tau[:, 0])
    late = fv.plot(t_from=0.25)
    assert np.min(late.axes[0].lines[0].get_xdata()) >= 0.25
    with pytest.raises(ValueError, match="t_from"):
        fv.plot(t_from=99.0)
    with pytest.raises(ValueError, match="t_from"):
        fv.plot(t_from="soon")
    import matplotlib.pyplot as plt

    plt.close("all")
