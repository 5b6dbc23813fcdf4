"""The paper's claims over a long horizon, for ``docs/REPRODUCTION.md`` (:mod:`armctl.report`).

:func:`_add_long_horizon` adds to each claim of :func:`armctl.report.evaluate_claims` its
verdict at both horizons (the paper's and the long one of :mod:`armctl.longrun`) for both
disturbance cases, from the per-window summaries of the long runs; :func:`_long_section`
renders them. The criteria over the long horizon H are :data:`LONG_CRITERIA`.
"""

from __future__ import annotations

import math
from pathlib import Path

from armctl.report import (
    _cell,
    _claims_at_paper_horizon,
    _g,
    _horizon_label,
    _pair,
    _rate_label,
    _rates,
    _sym,
    _t_from,
    _verdict,
)

#: The claims that concern the FV controller, ruled for the hardened FV too.
_FV_CLAIMS = ("theorem2", "theorem2_estimates", "remark1", "fig12")
HARDENED = "1 kHz, hardened FV"


def _long_bounded(r: dict) -> bool:
    from armctl.metrics import BOUND

    return r["status"] == "ok" and all(w["max_abs_signal"] < BOUND for w in r["windows"])


def _trend_text(r: dict) -> str:
    tr = r["error_trend"]
    if tr["verdict"] == "diverged":
        peak = max((max(w["max_abs_tau"]) for w in r["windows"]), default=math.nan)
        return (f"diverged at t = {tr['t']:.1f} s (status {r['status']}; max|τ| before "
                f"{_g(peak)} N·m)")
    if tr["verdict"] == "undetermined":
        return f"trend undetermined ({tr['windows']} windows in the last half)"
    if tr["verdict"] == "interrupted":
        return "run interrupted: no trend"
    a, b = tr["first_window"], tr["last_window"]
    return (f"error {tr['verdict']}: max|e| {_pair(tr['first'])} rad over {a[0]:g}-{a[1]:g} s "
            f"→ {_pair(tr['last'])} over {b[0]:g}-{b[1]:g} s (fitted change over the last "
            f"half ×{_pair(tr['change'])})")


def _estimates_text(r: dict) -> str:
    et = r["estimate_trend"]
    if et["verdict"] in ("none", "undetermined", "interrupted"):
        return f"estimates: {et['verdict']}"
    if et["verdict"] == "diverged":
        return f"estimates: diverged at t = {et['t']:.1f} s"
    return "estimates " + et["verdict"] + ": " + ", ".join(
        f"{_sym(k)} {_g(v['half'])} (t = {et['t_half']:g} s) → {_g(v['end'])} (×{_g(v['ratio'])})"
        for k, v in et["estimates"].items())


def _long_claim(cid: str, runs: dict, tag: str, hardened: bool, horizon: float) -> dict:
    from armctl.longrun import span

    bs = runs.get(f"backstepping_{tag}")
    fv = runs.get("fv_hardened_1kHz" if hardened else f"fv_{tag}")
    half = horizon / 2
    if cid in ("theorem1", "fig6"):
        r = bs
    else:
        r = fv
    if r is None or (cid == "remark1" and (bs is None or fv is None)):
        return {"held": None, "evidence": "no data"}
    if cid == "theorem1":
        peak = max(w["max_abs_signal"] for w in r["windows"]) if r["windows"] else math.nan
        return {"held": _long_bounded(r),
                "evidence": f"status {r['status']}; largest |signal| {_g(peak)}; "
                            + _trend_text(r)}
    if cid == "theorem2":
        held = _long_bounded(r) and r["error_trend"]["verdict"] == "decaying"
        return {"held": held, "evidence": _trend_text(r)}
    if cid == "theorem2_estimates":
        held = _long_bounded(r) and r["estimate_trend"]["verdict"] == "bounded"
        return {"held": held, "evidence": _estimates_text(r)}
    if cid == "fig6":
        sp = span(r["windows"], half)
        if not _long_bounded(r) or "mu_rms" not in sp:
            return {"held": False, "evidence": _trend_text(r)}
        held = all(e < m for e, m in zip(sp["nn_error_rms"], sp["mu_rms"]))
        return {"held": held, "evidence": f"RMS of μ − ŴᵀS {_pair(sp['nn_error_rms'])} N·m "
                f"against RMS of μ {_pair(sp['mu_rms'])} N·m (t ≥ {half:g} s)"}
    if cid == "fig12":
        sp = span(r["windows"], half)
        if not _long_bounded(r) or "bound_fraction" not in sp:
            return {"held": False, "evidence": _trend_text(r)}
        frac = sp["bound_fraction"]
        return {"held": bool(frac == 1.0),
                "evidence": f"‖μ̄‖ ≤ âφ at {100 * frac:.4g} % of the samples over t ≥ {half:g} s"}
    if cid == "remark1":
        if not (_long_bounded(bs) and _long_bounded(fv)):
            who = "FV" if not _long_bounded(fv) else "backstepping"
            src = fv if who == "FV" else bs
            return {"held": False, "evidence": f"{who}: {_trend_text(src)}"}
        a, b = span(fv["windows"], half), span(bs["windows"], half)
        held = all(f < x for f, x in zip(a["max_abs_e"], b["max_abs_e"])) and \
            all(f < x for f, x in zip(a["rms_e"], b["rms_e"]))
        return {"held": held, "evidence": f"t ≥ {half:g} s: max|e| FV {_pair(a['max_abs_e'])} "
                f"vs backstepping {_pair(b['max_abs_e'])} rad; RMS e FV {_pair(a['rms_e'])} vs "
                f"{_pair(b['rms_e'])} rad"}
    return {"held": None, "evidence": "no long-horizon criterion"}


#: Criteria of the claims over the long horizon H (windows of the long-horizon study).
LONG_CRITERIA = {
    "theorem1": "run completes; every recorded signal finite and below 1e6 up to H",
    "fig6": "RMS of μ − ŴᵀS over t ≥ H/2 below the RMS of μ on both joints",
    "theorem2": "bounded, and the error trend over the last half is decaying",
    "theorem2_estimates": "bounded, and the estimate trend over the last half is bounded",
    "remark1": "FV's max |e| and RMS e over t ≥ H/2 below backstepping's on both joints",
    "remark2": "as at the paper's horizon (the time per step does not depend on it)",
    "fig12": "holds at every sample over t ≥ H/2",
}


def _short_pseudo(short: dict, timing: dict, hardened: bool) -> dict:
    runs = {k: v for k, v in short.items()
            if k in ("backstepping_10kHz", "backstepping_1kHz", "fv_10kHz", "fv_1kHz")}
    if hardened:
        runs = {"backstepping_1kHz": short.get("backstepping_1kHz"),
                "fv_1kHz": short.get("fv_hardened_1kHz")}
        runs = {k: v for k, v in runs.items() if v is not None}
    return {"runs": runs, "timing": timing}


def _add_long_horizon(claims: list[dict], summary: dict, long: dict) -> None:
    h0 = _horizon_label(summary.get("scenario", {}).get("duration", 20.0))
    h1 = _horizon_label(long["horizon"])
    timing = summary.get("timing", {})
    rates = _rates(summary)
    for case, data in long["cases"].items():
        short = dict(data.get("short", {}))
        if case == "paper":
            short = {**summary["runs"], **short}
        c20 = {c["id"]: c for c in _claims_at_paper_horizon(_short_pseudo(short, timing,
                                                                            False))}
        c20h = {c["id"]: c for c in _claims_at_paper_horizon(_short_pseudo(short, timing, True))}
        for c in claims:
            c["criterion_long"] = LONG_CRITERIA.get(c["id"], "")
            per = c.setdefault("horizons", {}).setdefault(case, {})
            variants = [(_rate_label(r), _rate_label(r).replace(" ", ""), False) for r in rates]
            if c["id"] in _FV_CLAIMS:
                variants.append((HARDENED, "1kHz", True))
            for label, tag, hardened in variants:
                src = c20h if hardened else c20
                v20 = src.get(c["id"], {}).get("verdicts", {}).get(
                    "1 kHz" if hardened else label, {"held": None, "evidence": "no data"})
                if c["id"] == "remark2":
                    v_long = {"held": v20["held"], "evidence": "the time per step does not "
                              "depend on the horizon: " + v20["evidence"]}
                else:
                    v_long = _long_claim(c["id"], data["runs"], tag, hardened, long["horizon"])
                per[label] = {h0: v20, h1: v_long}


def _long_section(summary: dict, claims: list[dict], fig_prefix: str) -> list[str]:
    from armctl import longrun, metrics

    long = summary["long"]
    h0 = _horizon_label(summary.get("scenario", {}).get("duration", 20.0))
    h1 = _horizon_label(long["horizon"])
    out = ["", f"## The claims at two horizons: {h0} and {h1}", "",
           f"The paper simulates {h0}. A loop embedded in a machine runs for much longer, so "
           f"every claim is also ruled over {h1} (`armctl paper --long-horizon`), in two "
           "disturbance cases: " + "; ".join(f"**{k}**: {d}" for k, d in
                                             ((k, v["description"])
                                              for k, v in long["cases"].items())) + ".",
           "",
           f"The {h1} runs keep only summaries per window of {long['window']:g} s (max |e|, "
           "RMS e and max |τ| per joint, the range of ‖ω‖, the largest recorded signal, the "
           "estimates at the window's end) and, for the figure, max |e| per "
           f"{long['envelope_bin']:g} s; they run on the compiled core segment by segment, "
           f"bit-identical to one long run, and the {h0} runs of the paper's disturbance are "
           f"their first {h0} (the same samples, bit for bit, as separate {h0} runs). Their "
           "verdicts:",
           "",
           "- **error trend** over the last half (windows starting at or after H/2): for each "
           "joint a least-squares fit of log(max |e| per window) against time gives a rate r "
           "and a fitted change g = exp(r·H/2) over the last half; **growing** when a joint has "
           f"g > {metrics.TREND_GROWING:g}, **decaying** when both have g < "
           f"{metrics.TREND_DECAYING:g}, **settling** otherwise; **diverged** (with its time) "
           "when the run stopped or a signal reached 1e6; at least "
           f"{metrics.TREND_MIN_WINDOWS} windows needed;",
           "- **estimate trend**: an adaptive estimate is **growing** when |x(H)| > "
           f"{metrics.TREND_GROWING:g} |x(H/2)|, **bounded** otherwise.",
           "",
           f"The {h0} column uses the criteria of the table above, on {h0} runs (for the "
           "paper's disturbance, the very runs above). The "
           f"{h1} column uses these criteria, with H = {h1}:", ""]
    out += [f"- {c['claim']}: {c.get('criterion_long', '')}" for c in claims]
    for case, data in long["cases"].items():
        out += ["", f"### {data['description'][0].upper()}{data['description'][1:]}", "",
                f"| claim | variant | {h0} | {h1} |", "|---|---|---|---|"]
        for c in claims:
            for variant, v in c.get("horizons", {}).get(case, {}).items():
                out.append(f"| {_cell(c['claim'])} | {variant} | "
                           f"{_verdict(v[h0])} | {_verdict(v[h1])} |")
    out += ["", f"### Every run over {h1}", "",
            f"| case | run | {h0}: max \\|e\\| over t ≥ {_t_from(summary):g} s (rad) | "
            f"{h1}: error trend | "
            f"{h1}: estimates | {h1}: max \\|τ\\| over t ≥ H/2 (N·m) | ‖ω‖ over the run |",
            "|---|---|---|---|---|---|---|"]
    for case, data in long["cases"].items():
        short = dict(data.get("short", {}))
        if case == "paper":
            short = {**summary["runs"], **short}
        for name, r in data["runs"].items():
            s = short.get(name)
            s_txt = (f"{_pair(s['max_abs_e'])} ({'bounded' if s['bounded'] else 'not bounded'})"
                     if s else "–")
            sp = longrun.span(r["windows"], long["horizon"] / 2)
            tau = _pair(sp["max_abs_tau"]) if sp else "–"
            om = [w["omega_norm"] for w in r["windows"] if "omega_norm" in w]
            om_txt = f"{_g(min(o[0] for o in om), 6)} to {_g(max(o[1] for o in om), 6)}" \
                if om else "–"
            out.append(f"| {case} | {longrun.LABELS.get(name, name)} | {s_txt} | "
                       f"{_cell(_trend_text(r))} | {_cell(_estimates_text(r))} | {tau} | "
                       f"{om_txt} |")
    figs = [Path(p).name for p in summary["files"].get("long_horizon", {}).get("figures", [])
            if p.endswith(".png")]
    for name in figs:
        out += ["", f"![max |e| per {long['envelope_bin']:g} s of every controller and rate "
                f"up to {h1}, both disturbance cases]({fig_prefix}/{name})"]
    return out
