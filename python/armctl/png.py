"""A minimal PNG writer for the figures: the rendered RGBA pixels, unfiltered, zlib level 1.

matplotlib writes PNGs through Pillow, whose encoder tries every PNG row filter on every row
to pick the best one: about 15 of the 20 ms a figure spends encoding, for files only a tenth
smaller than unfiltered rows give on line plots (large flat areas, which zlib compresses
well either way). This writer stores the same pixels (RGBA, 8 bits a channel, the same
resolution and the same physical size through a ``pHYs`` chunk) with filter type 0 on every
row, which any PNG reader decodes to exactly the array it was given.

Chunk layout (PNG specification, sec. 11): signature, ``IHDR`` (width, height, bit depth 8,
colour type 6 = RGBA, deflate, filter method 0, no interlace), ``pHYs`` (pixels per metre),
``tEXt`` ``Software``, one ``IDAT``, ``IEND``; every chunk with its CRC-32.
"""

from __future__ import annotations

import struct
import zlib
from pathlib import Path

import numpy as np

SIGNATURE = b"\x89PNG\r\n\x1a\n"
#: zlib level of the pixel data: the fastest (line plots compress well at any level).
LEVEL = 1


def _chunk(kind: bytes, data: bytes) -> bytes:
    return struct.pack(">I", len(data)) + kind + data + \
        struct.pack(">I", zlib.crc32(data, zlib.crc32(kind)) & 0xFFFFFFFF)


def encode_rgba(rgba, dpi: float, software: str = "armctl") -> bytes:
    """The PNG file of ``rgba`` ((height, width, 4) uint8, rows top to bottom) at ``dpi``
    dots per inch (stored as pixels per metre, rounded)."""
    a = np.asarray(rgba)
    if a.ndim != 3 or a.shape[2] != 4 or a.dtype != np.uint8:
        raise ValueError(f"rgba: expected a (height, width, 4) uint8 array, got {a.shape} "
                         f"{a.dtype}")
    h, w = a.shape[:2]
    rows = np.zeros((h, 4 * w + 1), dtype=np.uint8)  # filter byte 0 ("None") on every row
    rows[:, 1:] = a.reshape(h, 4 * w)
    ppm = int(round(dpi / 0.0254))
    return b"".join([
        SIGNATURE,
        _chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 6, 0, 0, 0)),
        _chunk(b"pHYs", struct.pack(">IIB", ppm, ppm, 1)),
        _chunk(b"tEXt", b"Software\x00" + software.encode("latin-1", "replace")),
        _chunk(b"IDAT", zlib.compress(rows.data, LEVEL)),
        _chunk(b"IEND", b""),
    ])


def write_figure(fig, path: Path) -> Path:
    """Renders ``fig`` on its Agg canvas (as ``savefig`` at the figure's own dpi does) and
    writes the pixels to ``path`` as PNG."""
    from matplotlib import __version__ as mpl_version
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    canvas = fig.canvas if isinstance(fig.canvas, FigureCanvasAgg) else FigureCanvasAgg(fig)
    canvas.draw()
    data = encode_rgba(np.asarray(canvas.buffer_rgba()), fig.dpi,
                       f"Matplotlib version{mpl_version}, https://matplotlib.org/")
    Path(path).write_bytes(data)
    return Path(path)
