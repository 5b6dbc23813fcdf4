"""Writing runs to an output folder: data files, figures and the folder's manifest.

Data formats (``--data``):

* ``npz`` (default) — one uncompressed ``.npz`` per run, the layout of
  :meth:`armctl.SimulationResult.save_npz` (so :meth:`~armctl.SimulationResult.load_npz`
  reads it back), every array in float64. Uncompressed because compressing these signals
  saves about a fifth of the bytes for several times the write time.
* ``parquet`` — one wide table per run: a ``t`` column and one column per scalar signal
  (``q1, q2, ..., theta_hat``), the layout of :func:`csv_columns`.
* ``csv`` — the same wide table as text, optionally every K-th sample only (``--csv-every``).
* ``none`` — no data file (metrics and figures only).

Every folder written by ``armctl paper`` or ``armctl simulate`` holds a ``manifest.json``
listing the files that run wrote. A rerun into the same folder first deletes the files the
previous manifest lists, so the folder never mixes two runs (say, figures of 1 kHz beside a
summary of 10 kHz); files the manifest does not list are never touched.
"""

from __future__ import annotations

import json
import os
import sys
import time
from pathlib import Path

import numpy as np

DATA_FORMATS = ("npz", "parquet", "csv", "none")
MANIFEST = "manifest.json"


class CliError(Exception):
    """A failure to report in one line (bad input, unwritable folder)."""


def writable_dir(path: str | Path) -> Path:
    """Creates ``path`` (and parents) and checks a file can be written there."""
    path = Path(path)
    try:
        path.mkdir(parents=True, exist_ok=True)
        probe = path / ".armctl-write-test"
        probe.write_bytes(b"")
        probe.unlink()
    except OSError as exc:
        raise CliError(f"{path}: output folder not writable ({exc.strerror or exc})") from None
    return path


def rate_label(dt: float) -> str:
    """'10 kHz', '1 kHz', '2.5 kHz', '500 Hz' for a control period dt (s)."""
    rate = 1.0 / dt
    if rate >= 1000:
        k = rate / 1000
        return f"{k:g} kHz"
    return f"{rate:g} Hz"


def rate_tag(dt: float) -> str:
    """File-name tag for a control period: '10kHz', '1kHz', '500Hz'."""
    return rate_label(dt).replace(" ", "")


def run_name(controller: str, dt: float, hardened: bool = False) -> str:
    """File stem of a run: ``fv_1kHz``, ``fv_hardened_1kHz`` (the rate always in the name)."""
    return f"{controller}{'_hardened' if hardened else ''}_{rate_tag(dt)}"


def progress(msg: str) -> None:
    """A progress line on stderr (stdout carries the results)."""
    print(msg, file=sys.stderr, flush=True)


def rel(path: Path, root: Path) -> str:
    """``path`` relative to ``root``, with forward slashes (as the manifest lists it)."""
    return Path(os.path.relpath(path, root)).as_posix()


def thin(result, every: int):
    """``result`` with every ``every``-th sample only (the config records ``stored_every``)."""
    if every <= 1:
        return result
    from dataclasses import replace

    from armctl.simulation import SIGNALS

    arrays = {name: np.asarray(getattr(result, name))[::every] for name in SIGNALS}
    internals = {k: np.asarray(v)[::every] for k, v in result.internals.items()}
    return replace(result, config={**result.config, "stored_every": int(every)},
                   internals=internals, **arrays)


def store_every(dt: float, data_rate: float | None) -> int:
    """Sample stride that stores a run of period ``dt`` at ``data_rate`` Hz (1 = all)."""
    if not data_rate or data_rate * dt >= 1.0:
        return 1
    return max(1, int(round(1.0 / (data_rate * dt))))


def write_run_data(result, out: Path, data_dir: Path, name: str, fmt: str, csv_every: int,
                   every: int = 1) -> dict:
    """Writes a run's data file; returns ``{"data": path relative to ``out`` or None,
    "stored_every": K}``."""
    path = write_data(thin(result, every), data_dir, name, fmt, csv_every)
    return {"data": rel(path, out) if path is not None else None,
            "stored_every": every * (csv_every if fmt == "csv" else 1)}


def csv_columns(result, every: int = 1) -> tuple[list[str], np.ndarray]:
    """The wide layout of a run: t, q1, q2, qd1, qd2, ... then the internals (scalars
    unsuffixed), every ``every``-th sample (the first sample always kept)."""
    names, cols = [], []
    for key, value in result.signals().items():
        a = np.asarray(value, dtype=float)[::every]
        if a.ndim == 1:
            names.append(key)
            cols.append(a)
        else:
            for j in range(a.shape[1]):
                names.append(f"{key}{j + 1}")
                cols.append(a[:, j])
    return names, np.column_stack(cols) if cols else np.empty((0, 0))


def write_csv(result, path: Path, every: int = 1) -> Path:
    names, data = csv_columns(result, every)
    np.savetxt(path, data, delimiter=",", header=",".join(names), comments="", fmt="%.10g")
    return path


def write_parquet(result, path: Path) -> Path:
    import pandas as pd

    names, data = csv_columns(result)
    pd.DataFrame(data, columns=names).to_parquet(path, index=False)
    return path


def write_npz(result, path: Path) -> Path:
    """An uncompressed NPZ with the layout of ``SimulationResult.save_npz``."""
    from armctl.simulation import SIGNALS

    meta = {
        "controller": result.controller,
        "implementation": result.implementation,
        "config": result.config,
        "status": result.status,
        "failed_step": result.failed_step,
        "wall_time": result.wall_time,
        "n_adaptive_parameters": result.n_adaptive_parameters,
        "internals": list(result.internals),
    }
    arrays = {name: np.asarray(getattr(result, name), dtype=float) for name in SIGNALS}
    arrays.update({f"internal.{k}": np.asarray(v, dtype=float)
                   for k, v in result.internals.items()})
    np.savez(path, __meta__=np.array(json.dumps(meta, default=_json_default)), **arrays)
    return Path(path)


def write_data(result, data_dir: Path, name: str, fmt: str = "npz",
               csv_every: int = 1) -> Path | None:
    """Writes one run as ``data_dir/name.<ext>`` in ``fmt``; returns the path (None for
    ``none``)."""
    if fmt == "none":
        return None
    if fmt == "npz":
        return write_npz(result, Path(data_dir) / f"{name}.npz")
    if fmt == "parquet":
        return write_parquet(result, Path(data_dir) / f"{name}.parquet")
    if fmt == "csv":
        return write_csv(result, Path(data_dir) / f"{name}.csv", csv_every)
    raise ValueError(f"data: expected one of {', '.join(DATA_FORMATS)}, got {fmt!r}")


def _json_default(x):
    if isinstance(x, np.generic):
        return x.item()
    if isinstance(x, np.ndarray):
        return x.tolist()
    if isinstance(x, Path):
        return str(x)
    raise TypeError(f"not JSON-serialisable: {type(x).__name__}")


# --------------------------------------------------------------------------------------------
# manifest


def read_manifest(out: Path) -> dict | None:
    """The manifest of ``out``, or None when there is none (or it is not one of ours)."""
    path = Path(out) / MANIFEST
    try:
        m = json.loads(path.read_text())
    except (OSError, ValueError):
        return None
    return m if isinstance(m, dict) and isinstance(m.get("files"), list) else None


def clear_previous(out: Path) -> list[str]:
    """Deletes the files the previous run's manifest lists (only files inside ``out``, given
    by relative paths); returns what was deleted."""
    out = Path(out)
    m = read_manifest(out)
    removed: list[str] = []
    if m is None:
        return removed
    root = out.resolve()
    for rel in m["files"]:
        if not isinstance(rel, str) or Path(rel).is_absolute():
            continue
        path = (out / rel).resolve()
        if root not in path.parents or not path.is_file():
            continue
        path.unlink()
        removed.append(rel)
    (out / MANIFEST).unlink(missing_ok=True)
    return removed


def write_manifest(out: Path, generated_by: str, files: list[str], **extra) -> Path:
    """Records ``files`` (relative to ``out``) as owned by this run."""
    path = Path(out) / MANIFEST
    body = {"generated_by": generated_by,
            "created_utc": time.strftime("%Y-%m-%d %H:%M:%S", time.gmtime()),
            "files": sorted(set(files)), **extra}
    path.write_text(json.dumps(body, indent=2, default=_json_default) + "\n")
    return path
