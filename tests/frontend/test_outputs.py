"""What ``armctl paper`` / ``armctl simulate`` write: data formats, the folder's manifest,
the min/max decimation of the figures, and the labels and units of every figure."""

from __future__ import annotations

import json
import re
import sys
from pathlib import Path

import numpy as np
import pytest

try:
    import armctl.cli as cli
except ImportError:  # a bare checkout: the package lives in python/
    sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "python"))
    import armctl.cli as cli

from armctl import SimulationResult, output, plots, simulate

# --------------------------------------------------------------------------------------------
# min/max envelope


def test_envelope_keeps_every_column_extreme_of_a_chattering_signal():
    """A 1 Hz sine with a ±0.5 switching component at the sample rate (chattering) and one
    spike: the decimated curve keeps, in every block, exactly the block's min and max."""
    n, cols = 200001, 700
    t = np.linspace(0.0, 20.0, n)
    x = np.sin(2 * np.pi * t) + 0.5 * (-1.0) ** np.arange(n)
    x[123457] = 7.0
    td, xd = plots.minmax_envelope(t, x, cols)
    assert len(td) <= 2 * cols + 2 and len(td) == len(xd)
    assert np.all(np.diff(td) > 0)  # time order, no duplicates
    assert td[0] == t[0] and td[-1] == t[-1]
    assert xd.max() == 7.0 and x.min() == xd.min()
    # every kept point is a sample of the signal
    idx = np.searchsorted(t, td)
    np.testing.assert_array_equal(x[idx], xd)
    # per block of the helper's layout, the kept points contain that block's min and max
    k = -(-n // cols)
    for b in (0, 1, 350, (n - 1) // k):
        block = x[b * k:(b + 1) * k]
        kept = xd[(idx >= b * k) & (idx < (b + 1) * k)]
        assert kept.min() == block.min() and kept.max() == block.max()
    # the chattering stays a band of width ~1 around the sine, not a thin line
    assert np.ptp(xd[(td > 5.0) & (td < 5.05)]) > 0.9


def test_envelope_leaves_short_signals_alone_and_handles_nan_and_2d():
    t = np.arange(10.0)
    x = np.arange(10.0)
    td, xd = plots.minmax_envelope(t, x, 100)
    assert td is not None and np.array_equal(td, t) and np.array_equal(xd, x)
    t = np.linspace(0, 1, 10001)
    x = np.column_stack([np.sin(t), np.cos(50 * t)])
    x[5000, 0] = np.nan
    td, xd = plots.minmax_envelope(t, x, 50)
    assert xd.shape[1] == 2 and len(td) <= 2 * 2 * 50 + 3
    assert np.isnan(xd[:, 0]).sum() == 1
    assert np.nanmax(xd[:, 1]) == x[:, 1].max() and np.nanmin(xd[:, 1]) == x[:, 1].min()
    with pytest.raises(ValueError, match="n_columns"):
        plots.minmax_envelope(t, x, 0)


# --------------------------------------------------------------------------------------------
# figures: labels, units, resolution


UNIT = re.compile(r"\((?:[^()]*)\)\s*$")


def _check_axes(fig, name):
    assert fig.dpi >= 150, name
    for ax in fig.axes:
        if not ax.get_visible():
            continue
        ylabel = ax.get_ylabel()
        assert ylabel and UNIT.search(ylabel), f"{name}: y axis without a unit: {ylabel!r}"
        if ax.get_subplotspec().is_last_row():
            xlabel = ax.get_xlabel()
            assert xlabel and UNIT.search(xlabel), f"{name}: x axis without a unit: {xlabel!r}"
        assert "(–)" not in ylabel and "(-)" not in ylabel, name
        legend = ax.get_legend()
        if legend is not None:  # legends sit outside the data area
            fig.canvas.draw()
            lb = legend.get_window_extent()
            ab = ax.get_window_extent()
            assert lb.x0 >= ab.x1 - 1 or lb.y0 >= ab.y1 - 1, f"{name}: legend on the data"


@pytest.fixture(scope="module")
def short_runs():
    return [simulate(c, dt=dt, duration=2.0) for c in ("backstepping", "fv")
            for dt in (1e-4, 1e-3)] + [simulate("fv", dt=1e-3, duration=2.0, hardened=True),
                                       simulate("pd", dt=1e-3, duration=2.0)]


def test_every_figure_has_units_on_every_axis_and_legends_off_the_data(short_runs, tmp_path):
    for r in short_runs:
        for stem, fig in plots.figures_for(r):
            _check_axes(fig, stem)
    fig = plots.error_comparison(short_runs)
    _check_axes(fig, "fig14")
    labels = [t.get_text() for ax in fig.axes for t in ax.get_legend().get_texts()]
    assert "FV hardened, 1 kHz" in labels and "PD + gravity, 1 kHz" in labels
    # coincident curves stay visible: at the slower rate the line style differs
    top = fig.axes[0]
    styles = {ln.get_label(): (ln.get_linestyle(), ln.get_linewidth()) for ln in top.lines}
    assert styles["backstepping, 10 kHz"] != styles["backstepping, 1 kHz"]
    paths = plots.save(fig, tmp_path, "c")
    from PIL import Image

    with Image.open(paths[0]) as im:
        assert im.size[0] >= 1200 and im.info["dpi"][0] == pytest.approx(150, abs=1)


def test_torque_and_error_figures_have_one_panel_per_joint_and_a_log_panel(short_runs):
    r = short_runs[3]  # FV at 1 kHz
    figs = dict(plots.figures_for(r))
    tau = figs["fig13_fv_tau"]
    assert len(tau.axes) == 2 and "tau_{1}" in tau.axes[0].get_ylabel()
    err = figs["fig10_fv_e"]
    assert [ax.get_yscale() for ax in err.axes] == ["linear", "linear", "log"]


def test_figures_draw_the_envelope_not_every_sample(short_runs):
    r = short_runs[2]  # FV at 10 kHz, 20001 samples
    fig = dict(plots.figures_for(r))["fig13_fv_tau"]
    line = fig.axes[0].lines[0]
    assert len(line.get_xdata()) <= 2 * plots._columns(fig) + 2 < len(r.t)
    assert np.max(line.get_ydata()) == np.max(r.tau[:, 0])
    assert np.min(line.get_ydata()) == np.min(r.tau[:, 0])


# --------------------------------------------------------------------------------------------
# data files and the manifest


@pytest.mark.parametrize("fmt", ["npz", "parquet", "csv"])
def test_simulate_writes_the_chosen_data_format(fmt, tmp_path):
    out = tmp_path / "o"
    args = ["simulate", "--controller", "fv", "--duration", "0.5", "--out", str(out),
            "--no-figures", "--data", fmt]
    if fmt == "csv":
        args += ["--csv-every", "10"]
    assert cli.main(args) == 0
    files = sorted(p.name for p in (out / "data").iterdir())
    assert files == [f"fv_1kHz.{fmt}"]
    r = simulate("fv", duration=0.5)
    if fmt == "npz":
        back = SimulationResult.load_npz(out / "data/fv_1kHz.npz")
        np.testing.assert_array_equal(back.q, r.q)
        np.testing.assert_array_equal(back.internals["a_phi"], r.internals["a_phi"])
        with np.load(out / "data/fv_1kHz.npz") as z:  # uncompressed, float64
            assert z["q"].dtype == np.float64
        import zipfile

        with zipfile.ZipFile(out / "data/fv_1kHz.npz") as zf:
            assert {i.compress_type for i in zf.infolist()} == {zipfile.ZIP_STORED}
    elif fmt == "parquet":
        import pandas as pd

        df = pd.read_parquet(out / "data/fv_1kHz.parquet")
        assert list(df.columns[:3]) == ["t", "q1", "q2"] and len(df) == len(r.t)
        np.testing.assert_array_equal(df["q2"].to_numpy(), r.q[:, 1])
    else:
        csv = np.genfromtxt(out / "data/fv_1kHz.csv", delimiter=",", names=True)
        assert csv.dtype.names[:3] == ("t", "q1", "q2") and len(csv) == len(r.t[::10])
        np.testing.assert_allclose(csv["q1"], r.q[::10, 0], rtol=1e-9, atol=1e-12)
    summary = json.loads((out / "summary.json").read_text())
    assert summary["files"]["stored_every"] == (10 if fmt == "csv" else 1)


def test_rerun_at_another_rate_replaces_what_the_first_run_wrote(tmp_path):
    out = tmp_path / "o"
    keep = out / "mine.txt"
    out.mkdir()
    keep.write_text("not armctl's")
    assert cli.main(["simulate", "--controller", "pd", "--duration", "0.5", "--rate", "1000",
                     "--out", str(out)]) == 0
    first = json.loads((out / "manifest.json").read_text())["files"]
    assert "data/pd_1kHz.npz" in first and any("1kHz" in f for f in first if "figures" in f)
    assert cli.main(["simulate", "--controller", "pd", "--duration", "0.5", "--rate", "2000",
                     "--out", str(out)]) == 0
    present = {p.relative_to(out).as_posix() for p in out.rglob("*") if p.is_file()}
    second = json.loads((out / "manifest.json").read_text())["files"]
    assert not any("1kHz" in p for p in present), present
    assert set(second) | {"manifest.json", "mine.txt"} == present
    assert keep.read_text() == "not armctl's"  # a file the manifest does not list is kept


def test_data_none_and_bad_data_options(tmp_path):
    out = tmp_path / "o"
    assert cli.main(["simulate", "--duration", "0.2", "--out", str(out), "--data", "none",
                     "--no-figures"]) == 0
    assert not (out / "data").exists()
    assert cli.main(["simulate", "--duration", "0.2", "--out", str(out), "--csv-every", "0",
                     "--data", "csv"]) == 2
    assert cli.main(["simulate", "--duration", "0.2", "--out", str(out), "--csv-every", "5"]) \
        == 2
    assert cli.main(["paper", "--duration", "0.2", "--out", str(out), "--data-rate", "-1"]) \
        == 2


def test_manifest_never_deletes_outside_its_folder(tmp_path):
    out = tmp_path / "o"
    out.mkdir()
    victim = tmp_path / "victim.txt"
    victim.write_text("x")
    (out / "manifest.json").write_text(json.dumps(
        {"files": ["../victim.txt", str(victim), "gone.png"]}))
    assert output.clear_previous(out) == []
    assert victim.read_text() == "x" and not (out / "manifest.json").exists()


def test_paper_short_run_writes_thinned_data_and_prints_the_claims(tmp_path, capsys):
    out = tmp_path / "p"
    assert cli.main(["paper", "--duration", "2", "--out", str(out), "--jobs", "2",
                     "--long-horizon", "0"]) == 0
    printed = capsys.readouterr().out
    assert "theorem1" in printed and ("held" in printed)
    summary = json.loads((out / "summary.json").read_text())
    manifest = json.loads((out / "manifest.json").read_text())["files"]
    on_disk = {p.relative_to(out).as_posix() for p in out.rglob("*") if p.is_file()}
    assert on_disk == set(manifest) | {"manifest.json"}
    assert len([f for f in manifest if f.endswith(".png")]) == 25
    r10 = SimulationResult.load_npz(out / "data/fv_10kHz.npz")
    assert r10.config["stored_every"] == 10 and len(r10.t) == 2001
    assert set(summary["comparison_runs"]) == {"fv_hardened_1kHz", "pd_1kHz",
                                               "computed_torque_1kHz"}
    timing = summary["output_timing_s"]["runs"]
    assert timing["comparison"]["plot_s"] > 0
    for name in (*summary["runs"], *summary["comparison_runs"]):
        assert timing[name]["simulate_s"] > 0 and timing[name]["write_s"] >= 0, name
    for name in summary["runs"]:
        assert timing[name]["plot_s"] > 0, name


def test_recycled_figures_are_pixel_for_pixel_new_ones(short_runs, tmp_path):
    """plots.reusing_figures: every figure drawn on a recycled figure of its layout (after
    figures of other runs, controllers and kinds) is the same PNG, byte for byte, as the
    figure drawn new."""
    import hashlib

    def digest(path):
        return hashlib.sha256(Path(path).read_bytes()).hexdigest()

    runs = short_runs[:2] + [short_runs[5]] + short_runs[2:4]  # bs, pd, then fv
    new = {}
    for i, r in enumerate(runs):
        for stem, draw in plots.figure_specs(r):
            new[i, stem] = digest(plots.save(draw(r), tmp_path, f"new{i}_{stem}")[0])
    new["c"] = digest(plots.save(plots.error_comparison(runs), tmp_path, "newc")[0])
    seen = set()
    with plots.reusing_figures():
        for i, r in enumerate(runs):
            for stem, draw in plots.figure_specs(r):
                fig = draw(r)
                seen.add(id(fig))
                got = digest(plots.save(fig, tmp_path, f"old{i}_{stem}")[0])
                assert got == new[i, stem], (i, stem)
        assert digest(plots.save(plots.error_comparison(runs), tmp_path, "oldc")[0]) == new["c"]
    # figures were really recycled: far fewer figure objects than figures
    assert len(seen) <= 6 < len(new) - 1
    # outside the block every figure is new again
    assert plots.figures_for(runs[0])[0][1] is not plots.figures_for(runs[0])[0][1]
