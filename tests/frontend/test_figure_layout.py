"""The fixed positions the figures use instead of matplotlib's automatic ones (panel titles,
the empty x labels of the rows above the last): titles sit just above their panel and clear
of everything drawn in it, and the time axis is labelled on the last row only."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

try:
    import armctl  # noqa: F401
except ImportError:  # a bare checkout: the package lives in python/
    sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "python"))

from armctl import plots, simulate


def _overlaps(a, b) -> bool:
    return a.x0 < b.x1 and b.x0 < a.x1 and a.y0 < b.y1 and b.y0 < a.y1


def test_panel_titles_sit_above_their_panel_clear_of_ticks_and_offset_text():
    r = simulate("backstepping", dt=1e-3, duration=1.0)
    big = simulate("backstepping", dt=1e-3, duration=1.0)
    big.q[:] *= 1e8  # an offset text ("1e8") above the states panels
    for result in (r, big):
        figs = [dict(plots.figures_for(result))["fig03_bs_states"],
                plots.error_comparison([result])]
        for fig in figs:
            fig.canvas.draw()
            renderer = fig.canvas.get_renderer()
            titled = [ax for ax in fig.axes if ax.get_title()]
            assert titled
            for ax in titled:
                tb = ax.title.get_window_extent(renderer)
                ab = ax.get_window_extent(renderer)
                assert ab.y1 <= tb.y0 < ab.y1 + 20, ax.get_title()  # just above the panel
                off = ax.yaxis.offsetText
                if off.get_visible() and off.get_text():
                    assert not _overlaps(off.get_window_extent(renderer), tb), off.get_text()
                for label in ax.get_yticklabels() + ax.get_xticklabels():
                    if label.get_visible() and label.get_text():
                        assert not _overlaps(label.get_window_extent(renderer), tb)
            if result is big and fig is figs[0]:
                assert any(ax.yaxis.offsetText.get_text() for ax in titled)


def test_only_the_last_row_labels_the_time_axis():
    r = simulate("fv", dt=1e-3, duration=1.0)
    for stem, fig in plots.figures_for(r):
        rows = np.array(fig.axes, dtype=object)
        for ax in rows:
            last = ax.get_subplotspec().is_last_row()
            assert (ax.get_xlabel() == "t (s)") == last, stem


def test_every_legend_fits_in_its_figure():
    """A legend outside the data must still be inside the figure: no label cut off at the
    right edge (the comparison figure's longest labels, e.g. 'computed torque, 1 kHz')."""
    runs = [simulate(c, dt=dt, duration=0.5) for c in ("backstepping", "fv")
            for dt in (1e-4, 1e-3)]
    runs += [simulate("fv", dt=1e-3, duration=0.5, hardened=True),
             simulate("pd", dt=1e-3, duration=0.5),
             simulate("computed_torque", dt=1e-3, duration=0.5)]
    figs = [(stem, fig) for r in runs[:4] for stem, fig in plots.figures_for(r)]
    figs.append(("fig14", plots.error_comparison(runs)))
    for stem, fig in figs:
        fig.canvas.draw()
        renderer = fig.canvas.get_renderer()
        width, height = fig.canvas.get_width_height()
        for ax in fig.axes:
            legend = ax.get_legend()
            if legend is None:
                continue
            box = legend.get_window_extent(renderer)
            assert 0 <= box.x0 and box.x1 <= width and 0 <= box.y0 and box.y1 <= height, \
                (stem, box, width)
