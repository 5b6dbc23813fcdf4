"""The journal of a sweep (``journal.csv``, appended to as runs finish) and its tables
(``runs.csv``, ``runs.parquet``); see :mod:`armctl.sweep`."""

from __future__ import annotations

import csv
import io
import os
from pathlib import Path

from armctl.sweep_study import COLUMNS, METRICS, PARAMETERS


def _format(v) -> str:
    if isinstance(v, bool):
        return "True" if v else "False"
    if isinstance(v, float):
        return repr(v)  # shortest round-trip form: the CSV loses nothing
    return str(v)


def _append_row(fh, row: dict) -> None:
    buf = io.StringIO()
    csv.writer(buf, lineterminator="\n").writerow([_format(row[c]) for c in COLUMNS])
    fh.write(buf.getvalue())  # one write per row: a kill leaves at most one partial line
    fh.flush()


def _dtypes() -> dict:
    d = {c: "float64" for c in PARAMETERS}
    d.update({c: "float64" for c in METRICS})
    d.update(run_id="int64", draw="int64", seed="int64", n_nodes="int64", failed_step="int64",
             substeps="int64", failed_time="float64", controller="str", status="str",
             message="str", fields="str", bounded="bool", tracks="bool")
    return d


def read_journal(path: str | Path):
    """The finished rows of a journal as a DataFrame in completion order. A last line cut
    short by an interrupt is dropped (that run is redone)."""
    import pandas as pd

    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8") if path.exists() else ""
    except (OSError, UnicodeDecodeError) as exc:
        raise ValueError(f"{path}: unreadable journal ({type(exc).__name__}); use another "
                         "output folder or --no-resume to start over") from None
    if text and not text.endswith("\n"):
        text = text[: text.rfind("\n") + 1]
    lines = text.splitlines()
    if not lines:
        return pd.DataFrame({c: pd.Series(dtype=t) for c, t in _dtypes().items()})[list(COLUMNS)]
    if lines[0].split(",") != list(COLUMNS):
        raise ValueError(f"{path}: not a journal of this armctl version (columns differ)")
    body = [ln for ln in lines[1:]
            if ln.strip() and len(next(csv.reader([ln]), [])) == len(COLUMNS)]
    # exact float parsing: pandas >= 3 does it by default (and deprecates the option)
    exact = {} if int(pd.__version__.split(".")[0]) >= 3 else {"float_precision": "round_trip"}
    try:
        df = pd.read_csv(io.StringIO("\n".join([lines[0]] + body) + "\n"), dtype=_dtypes(),
                         keep_default_na=False, na_values={c: ["nan"] for c in
                                                           METRICS + ("failed_time",)}, **exact)
    except (ValueError, TypeError, OverflowError, csv.Error) as exc:
        msg = " ".join(str(exc).split())[:200]
        raise ValueError(f"{path}: corrupt journal ({msg}); use another output folder or "
                         "--no-resume to start over") from None
    df["message"] = df["message"].fillna("")
    return df


def table_from_journal(path: str | Path):
    """The sweep table: the journal's rows, one per run_id, sorted by run_id."""
    df = read_journal(path)
    df = df.drop_duplicates("run_id", keep="first").sort_values("run_id", kind="stable")
    return df.reset_index(drop=True)


def write_tables(table, out: Path) -> None:
    """``runs.csv`` and ``runs.parquet`` (written to a temporary name, then renamed)."""
    out = Path(out)
    tmp = out / "runs.csv.tmp"
    with open(tmp, "w", newline="") as fh:
        fh.write(",".join(COLUMNS) + "\n")
        for row in table.to_dict("records"):
            _append_row(fh, row)
    os.replace(tmp, out / "runs.csv")
    tmp = out / "runs.parquet.tmp"
    table.to_parquet(tmp, index=False)
    os.replace(tmp, out / "runs.parquet")

