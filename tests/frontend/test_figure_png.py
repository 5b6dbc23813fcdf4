"""armctl.png, the PNG writer of the figures: what a PNG reader (Pillow) decodes from it is
exactly the array it was given, at the figure's resolution; and a figure written by
``plots.save`` decodes to the pixels matplotlib's own ``savefig`` writes for it."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

try:
    import armctl  # noqa: F401
except ImportError:  # a bare checkout: the package lives in python/
    sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "python"))

from armctl import plots, png, simulate
from PIL import Image


def _decode(path):
    with Image.open(path) as im:
        im.load()
        return np.asarray(im), im.mode, im.info


def test_encode_rgba_decodes_to_the_same_array_and_resolution(tmp_path):
    rng = np.random.default_rng(7)
    rgba = rng.integers(0, 256, size=(37, 53, 4), dtype=np.uint8)  # noise: no row alike
    rgba[5:9] = 255  # and flat rows, as figures have
    path = tmp_path / "a.png"
    path.write_bytes(png.encode_rgba(rgba, 150, "t"))
    got, mode, info = _decode(path)
    assert mode == "RGBA" and got.shape == rgba.shape
    np.testing.assert_array_equal(got, rgba)
    assert info["dpi"][0] == pytest.approx(150, abs=0.5)
    assert info["Software"] == "t"


@pytest.mark.parametrize("bad", [np.zeros((4, 4, 3), np.uint8), np.zeros((4, 4, 4)),
                                 np.zeros((16,), np.uint8)])
def test_encode_rgba_names_what_it_expected(bad):
    with pytest.raises(ValueError, match="rgba"):
        png.encode_rgba(bad, 150)


def test_saved_figures_have_the_pixels_savefig_writes(tmp_path):
    """plots.save (armctl.png) against matplotlib's savefig through Pillow, decoded: the same
    pixels, for figures with mathtext, log axes, legends and panel titles."""
    r = simulate("fv", dt=1e-3, duration=1.0)
    specs = dict(plots.figure_specs(r))
    figs = [specs["fig09_fv_states"](r), specs["fig10_fv_e"](r),
            specs["fig12_fv_mu_bound"](r), plots.error_comparison([r])]
    for k, fig in enumerate(figs):
        ours = plots.save(fig, tmp_path, f"ours{k}")[0]
        theirs = tmp_path / f"theirs{k}.png"
        fig.savefig(theirs, format="png", dpi=plots.DPI)
        a, mode_a, info = _decode(ours)
        b, mode_b, _ = _decode(theirs)
        assert mode_a == mode_b == "RGBA" and a.shape == b.shape, k
        np.testing.assert_array_equal(a, b, err_msg=f"figure {k}")
        assert info["dpi"][0] == pytest.approx(plots.DPI, abs=0.5)
        # the figure really has content (not a blank page both writers agree on)
        assert len(np.unique(a.reshape(-1, 4), axis=0)) > 50, k
