"""docs/REPRODUCTION.md, generated from the ``summary.json`` of ``armctl paper``.

Every number in the document comes from the summary, so it cannot go stale: rerun
``armctl paper --report`` (or ``armctl report SUMMARY.json``) and the page is rewritten.
:func:`evaluate_claims` turns the metrics into a held / not held verdict for each claim of
the paper at each control rate, with the evidence and the criterion spelled out.
"""

from __future__ import annotations

import math
import shutil
from pathlib import Path

from armctl.metrics import T_FROM as metrics_T_FROM

#: DESIGN.md errata: the printed equations against their own derivations.
ERRATA = [
    ("G1, sec. 2.1", "`(m1*lc2 + m2*l1)*g*cos(q1) + ...`",
     "`(m1*lc1 + m2*l1)*g*cos(q1) + m2*lc2*g*cos(q1+q2)`",
     "Lagrangian of the planar arm; the same typo is in the textbook the parameters come from"),
    ("L, sec. 3.2", "`L = ÿ_d + β1*ė`", "`L = β1*ė − ẍ_d`", "`ṡ = β1*ė + ẍ − ẍ_d`"),
    ("adaptive laws (19)", "`â̇ = 2‖s‖`, `θ̂̇ = ‖s‖φ`", "`θ̂̇ = 2‖s‖`, `â̇ = ‖s‖φ`",
     "the proof (21)-(22) cancels `2‖s‖θ̃` with `θ̃θ̂̇` and `‖s‖ãφ` with `ãâ̇`: the printed "
     "laws are swapped (the printed form stays available: `adaptive_law = \"printed\"`)"),
    ("V̇2, sec. 3.1", "`z2ᵀṀz2`", "`½ z2ᵀṀz2`, removed with Lemma 2 (`Ṁ − 2C` skew)",
     "derivative of `½ z2ᵀMz2`"),
    ("Ŵ̇ (9)", "`z2ᵀS − σ1Ŵ`", "`S z2ᵀ − σ1Ŵ` (Ŵ is N×2, one column per joint)",
     "dimensions; cancels `z2ᵀW̃ᵀS`"),
    ("Gaussian, sec. 2.2", "`exp(−‖x−ι‖/λ)`", "`exp(−‖x−c‖²/(2b²))`",
     "\"Gaussian\" in the text; the printed form is not one"),
    ("gain names", "`l1` is both a link length and the robust gain of (9)",
     "the robust gain is `kappa`", "a name clash, not a physics error"),
]

#: Choices the project made where the paper is silent, and where each is recorded.
DEFAULTS = [
    ("centre-of-mass distances", "`lc_i = l_i/2`",
     "Ge, Lee & Harris 1998 (whose `I_i = m_i l_i²/4` gives Table 1's inertias); "
     "DESIGN.md, arm model"),
    ("inertias `I1`, `I2`", "about the centre of mass (M11 contains `I1 + I2`)",
     "DESIGN.md"),
    ("angle convention", "from the horizontal (G ∝ cos q1)", "DESIGN.md"),
    ("\"only 60 % of C, G, M known\"", "`M̄ = 0.6 M`, `C̄ = 0.6 C`, `Ḡ = 0.6 G` (masses and "
     "inertias scaled); `known_fraction` is a parameter", "DESIGN.md, nominal model"),
    ("exosystem state ω(0)", "`[1, 1]` (so `Fω(0) = [30, 11]` N·m)",
     "DESIGN.md, disturbance (the paper gives no ω(0))"),
    ("RBF inputs", "backstepping `Z = [q, q̇, α, α̇]` (8), FV `x = [q, q̇]` (4)",
     "this project (μ of (5) depends on `q, q̇, α, α̇`; the FV bound uses the state); DESIGN.md"),
    ("RBF nodes, centres, widths", "N = 7; centres evenly over [−1.5, 1.5] in every input; "
     "widths b = 2", "the common textbook choice; DESIGN.md, RBF network"),
    ("sampling", "controller at a fixed rate, τ held between samples, adaptive laws by one "
     "forward-Euler step per sample; plant by RK4 steps of at most 0.25 ms (4 a period at "
     "1 kHz, 1 at 10 kHz)", "DESIGN.md, simulator; INTEGRATOR.md"),
    ("control rates", "10 kHz (regime of the continuous-time proofs) and 1 kHz (a real-time "
     "loop)", "this project: the proofs are in continuous time, real loops run at 1 kHz"),
    ("FV adaptive laws", "the consistent (un-swapped) form", "the proof (21)-(22); DESIGN.md, FV"),
    ("`o(t)`", "`o0 exp(−o_rate t)`, o0 = 1, o_rate = 0.2", "sec. 4.2 (`exp(−0.2t)`)"),
    ("duration, steady window", "20 s; metrics over t ≥ 10 s",
     "the paper's horizon; its second half as the steady part"),
    ("\"bounded\"", "run completed, every recorded signal finite and below 1e6 in magnitude",
     "this project (`armctl.metrics.BOUND`)"),
]

CONTROLLER_NAMES = {"backstepping": "backstepping (3.1)", "fv": "FV (3.2)"}


def _rate_label(rate_hz: float) -> str:
    return f"{rate_hz / 1000:g} kHz" if rate_hz >= 1000 else f"{rate_hz:g} Hz"


def _g(x: float, digits: int = 3) -> str:
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return "–"
    if isinstance(x, float) and math.isinf(x):
        return "∞"
    return f"{x:.{digits}g}"


def _pair(xs, digits: int = 3) -> str:
    return ", ".join(_g(float(x), digits) for x in xs)


def _rates(summary: dict) -> list[float]:
    return sorted({r["rate_hz"] for r in summary["runs"].values()}, reverse=True)


def _run(summary: dict, controller: str, rate_hz: float) -> dict | None:
    for r in summary["runs"].values():
        if r["controller"] == controller and abs(r["rate_hz"] - rate_hz) < 1e-6 * rate_hz:
            return r
    return None


def _need(summary: dict, controller: str, rate_hz: float, key: str | None = None) -> dict:
    """The run of ``controller`` at ``rate_hz`` (having ``key``, when given); KeyError naming
    the controller when there is none (the verdict is then "no data")."""
    r = _run(summary, controller, rate_hz)
    if r is None or (key is not None and not r.get(key)):
        raise KeyError(controller)
    return r


def _windows_text(run: dict) -> str:
    return "; ".join(f"{w['from']:g}-{w['to']:g} s: {_g(max(w['max_abs_e']))}"
                     for w in run["windows"])


def evaluate_claims(summary: dict) -> list[dict]:
    """Each claim of the paper, with a verdict per control rate and its evidence.

    Returns a list of ``{"id", "claim", "criterion", "verdicts": {rate label: {"held",
    "evidence"}}}``; ``held`` is True, False or None (no data). ``verdicts`` are at the paper's
    horizon (the runs of ``summary["runs"]``). When the summary has a long-horizon study
    (``summary["long"]``, :mod:`armctl.longrun`), each claim also gets ``criterion_long`` and
    ``horizons``: ``{case: {variant: {horizon label: verdict}}}`` for both disturbance cases,
    the variants being the rates (and the hardened FV at 1 kHz for the FV claims).
    """
    claims = _claims_at_paper_horizon(summary)
    long = summary.get("long")
    if long:
        from armctl.report_long import _add_long_horizon

        _add_long_horizon(claims, summary, long)
    return claims


def _claims_at_paper_horizon(summary: dict) -> list[dict]:
    rates = _rates(summary)
    timing = summary.get("timing", {})
    tf = _t_from(summary)
    claims = []

    def claim(cid: str, text: str, criterion: str):
        """Registers the decorated ``verdict(rate)`` as claim ``cid``, ruled at every rate
        (a KeyError inside it means no data), in the order of definition."""
        def register(verdict):
            out = {}
            for rate in rates:
                try:
                    out[_rate_label(rate)] = verdict(rate)
                except KeyError as exc:
                    out[_rate_label(rate)] = {"held": None, "evidence": f"no data ({exc})"}
            claims.append({"id": cid, "claim": text, "criterion": criterion, "verdicts": out})
            return verdict
        return register

    @claim("theorem1",
           "Theorem 1 (backstepping, (9)): all closed-loop signals bounded (objective Q1)",
           "run completes; every recorded signal finite and below 1e6")
    def theorem1(rate):
        r = _need(summary, "backstepping", rate)
        return {"held": bool(r["bounded"]),
                "evidence": f"status {r['status']}; largest |signal| {_g(r['max_abs_signal'])}; "
                            f"max|e| (t ≥ {r['t_from']:g} s) {_pair(r['max_abs_e'])} rad; "
                            f"max|τ| {_pair(r['max_abs_tau'])} N·m"}

    @claim("fig6", "Fig. 6: the RBF network approximates μ (ŴᵀS ≈ μ)",
           f"RMS of μ − ŴᵀS over t ≥ {tf:g} s below the RMS of μ on both joints (better than "
           "no estimate)")
    def fig6(rate):
        r = _need(summary, "backstepping", rate, "nn_approximation")
        a = r["nn_approximation"]
        return {"held": all(e < m for e, m in zip(a["error_rms"], a["mu_rms"])),
                "evidence": f"RMS of μ − ŴᵀS {_pair(a['error_rms'])} N·m against RMS of μ "
                            f"{_pair(a['mu_rms'])} N·m (t ≥ {r['t_from']:g} s)"}

    @claim("theorem2", "Theorem 2 (FV, (19)): all signals bounded and the error tends to zero",
           "bounded, and max |e| (worse joint) strictly decreases from each 5 s window to the "
           "next after the first (the transient)")
    def theorem2(rate):
        r = _need(summary, "fv", rate)
        return {"held": bool(r["bounded"] and r["error_decreasing"]),
                "evidence": f"{'bounded' if r['bounded'] else 'not bounded'} (largest |signal| "
                            f"{_g(r['max_abs_signal'])}); max|e| per window: {_windows_text(r)} "
                            "rad"}

    @claim("theorem2_estimates",
           "Theorem 2 (FV), objective Q1 for the adaptive estimates: â and θ̂ bounded",
           "the laws (19) only ever increase â, θ̂; bounded needs ∫‖s‖dt finite, so the growth "
           "over the last 5 s window must be below the one before (or none at all)")
    def estimates_settle(rate):
        from armctl.metrics import growth_falling

        r = _need(summary, "fv", rate)
        ch = r["estimate_changes"]
        ev = "; ".join(f"{_sym(k)} grew by " + ", ".join(_g(x) for x in v) + " per 5 s window"
                       for k, v in ch.items())
        ev += "; final " + ", ".join(f"{_sym(k)} = {_g(v)}"
                                     for k, v in r["final_estimates"].items())
        return {"held": bool(r["bounded"] and growth_falling(ch)), "evidence": ev}

    @claim("remark1", "Remark 1: FV tracks more precisely than backstepping",
           f"FV's max |e| and RMS e over t ≥ {tf:g} s below backstepping's on both joints")
    def remark1(rate):
        bs, fv = _need(summary, "backstepping", rate), _need(summary, "fv", rate)
        held = all(f < b for f, b in zip(fv["max_abs_e"], bs["max_abs_e"])) and \
            all(f < b for f, b in zip(fv["rms_e"], bs["rms_e"]))
        return {"held": held,
                "evidence": f"max|e| FV {_pair(fv['max_abs_e'])} vs backstepping "
                            f"{_pair(bs['max_abs_e'])} rad; RMS e FV {_pair(fv['rms_e'])} vs "
                            f"{_pair(bs['rms_e'])} rad"}

    @claim("remark2", "Remark 2 and contribution 1: FV needs less computation than backstepping",
           "FV's time per control step faster beyond the timing noise (its upper quartile over "
           "the repeats below backstepping's lower quartile), and fewer adaptive parameters")
    def remark2(rate):
        bs, fv = _run(summary, "backstepping", rate), _run(summary, "fv", rate)
        if bs is None or fv is None or "backstepping" not in timing or "fv" not in timing:
            raise KeyError("timing")
        tb, tf_ = timing["backstepping"], timing["fv"]
        sb = tb.get("samples_ns", [tb["median_ns"]])
        sf = tf_.get("samples_ns", [tf_["median_ns"]])
        qf, qb = _quartiles(sf), _quartiles(sb)
        faster = qf[1] < qb[0]  # FV's upper quartile below backstepping's lower quartile
        held = faster and fv["n_adaptive_parameters"] < bs["n_adaptive_parameters"]
        ev = (f"time per step FV {_g(tf_['median_ns'])} ns (quartiles {_g(qf[0])}-{_g(qf[1])}) "
              f"vs backstepping {_g(tb['median_ns'])} ns ({_g(qb[0])}-{_g(qb[1])}), "
              f"{len(sf)} repeats of {tf_['n_steps']} steps each, {tf_['method']}, the same at "
              f"every rate{'' if faster else ': the quartile ranges overlap or FV is slower'}; "
              "adaptive parameters "
              f"FV {fv['n_adaptive_parameters']} vs backstepping "
              f"{bs['n_adaptive_parameters']} (2N+1, N = {bs['n_nodes']})")
        return {"held": held, "evidence": ev}

    @claim("fig12", "Fig. 12: ‖μ̄‖ ≤ âφ holds as time goes on",
           f"holds at every sample over t ≥ {tf:g} s")
    def fig12(rate):
        r = _need(summary, "fv", rate)
        if "mu_bar_le_a_phi_fraction" not in r:
            raise KeyError("fv")
        frac = r["mu_bar_le_a_phi_fraction"]
        ev = (f"‖μ̄‖ ≤ âφ at {100 * frac:.4g} % of the samples over t ≥ {r['t_from']:g} s; "
              f"final â = {_g(r['final_estimates'].get('a_hat', math.nan))}")
        return {"held": bool(frac == 1.0), "evidence": ev}

    return claims


def _cell(text: str) -> str:
    """Text safe inside a Markdown table cell."""
    return str(text).replace("|", "\\|").replace("\n", " ")


def _quartiles(xs) -> tuple[float, float]:
    xs = sorted(float(x) for x in xs)

    def q(p):
        k = p * (len(xs) - 1)
        i = int(math.floor(k))
        j = min(i + 1, len(xs) - 1)
        return xs[i] + (k - i) * (xs[j] - xs[i])

    return q(0.25), q(0.75)


def _verdict(v: dict) -> str:
    word = {True: "**held**", False: "**not held**", None: "no data"}[v["held"]]
    return f"{word}: {_cell(v['evidence'])}"


def _t_from(summary: dict) -> float:
    return min((r["t_from"] for r in summary["runs"].values()), default=metrics_T_FROM)


def _metrics_table(summary: dict) -> list[str]:
    tf = _t_from(summary)
    runs = [(c, rate, _run(summary, c, rate)) for c in ("backstepping", "fv")
            for rate in _rates(summary)]
    runs = [x for x in runs if x[2] is not None]
    head = "| metric (joints 1, 2) | " + " | ".join(
        f"{CONTROLLER_NAMES.get(c, c)}, {_rate_label(rate)}" for c, rate, _ in runs) + " |"
    lines = [head, "|---" * (len(runs) + 1) + "|"]

    def row(label, fn):
        lines.append(f"| {label} | " + " | ".join(fn(r) for _, _, r in runs) + " |")

    row("status", lambda r: r["status"])
    row(f"max \\|e\\|, t ≥ {tf:g} s (rad)", lambda r: _pair(r["max_abs_e"]))
    row(f"RMS e, t ≥ {tf:g} s (rad)", lambda r: _pair(r["rms_e"]))
    row("max \\|τ\\|, whole run (N·m)", lambda r: _pair(r["max_abs_tau"]))
    row(f"max \\|τ\\|, t ≥ {tf:g} s (N·m)", lambda r: _pair(r["max_abs_tau_steady"]))
    row(f"total variation of τ per second, t ≥ {tf:g} s (N·m/s)",
        lambda r: _pair(r["tau_variation_per_s"]))
    row("final estimates", lambda r: ", ".join(
        f"{_sym(k)} = {_g(v)}" for k, v in r["final_estimates"].items()))
    row("adaptive parameters", lambda r: str(r["n_adaptive_parameters"]))
    row("bounded (all signals < 1e6)", lambda r: "yes" if r["bounded"] else "no")
    row("simulation wall time (s)", lambda r: _g(r["wall_time_s"], 2))
    return lines


def _sym(name: str) -> str:
    return {"theta_hat": "θ̂", "a_hat": "â", "W_norm": "‖Ŵ‖"}.get(name, name)


def _figure_rows(summary: dict, fig_prefix: str) -> list[str]:
    """Figures grouped by paper figure, one column per rate."""
    rates = _rates(summary)
    stems: dict[str, dict[str, str]] = {}
    for run in summary["runs"].values():
        name = f"{run['controller']}_{_rate_label(run['rate_hz']).replace(' ', '')}"
        tag = _rate_label(run["rate_hz"]).replace(" ", "")
        for path in summary["files"].get(name, {}).get("figures", []):
            p = Path(path)
            if p.suffix != ".png":
                continue
            stem = p.stem[: -len(tag) - 1] if p.stem.endswith("_" + tag) else p.stem
            stems.setdefault(stem, {})[_rate_label(run["rate_hz"])] = p.name
    lines = ["| figure | " + " | ".join(_rate_label(r) for r in rates) + " |",
             "|---" * (len(rates) + 1) + "|"]
    for stem in sorted(stems):
        number = stem.split("_")[0].replace("fig", "Fig. ").replace("Fig. 0", "Fig. ")
        cells = [f"![{stem} {rate}]({fig_prefix}/{stems[stem][rate]})"
                 if rate in stems[stem] else "–" for rate in map(_rate_label, rates)]
        lines.append(f"| {number} ({stem.split('_', 1)[1]}) | " + " | ".join(cells) + " |")
    return lines


def render(summary: dict, fig_prefix: str = "figures") -> str:
    """The Markdown of REPRODUCTION.md for a summary (no file access)."""
    claims = evaluate_claims(summary)  # from the metrics, never a stored verdict
    rates = [_rate_label(r) for r in _rates(summary)]
    sc = summary.get("scenario", {})
    timing = summary.get("timing", {})
    out = [
        "# Reproduction of the simulation study (sec. 4)",
        "",
        "<!-- Generated by `armctl paper --report` (armctl.report) from summary.json: do not "
        "edit by hand, rerun the command. -->",
        "",
        f"Generated from `summary.json` of `{summary.get('generated_by', 'armctl paper')}` "
        f"(armctl {summary.get('armctl_version', '?')}, {summary.get('created_utc', '?')} UTC). "
        "Rerun everything, figures and this page included, with",
        "",
        "    armctl paper --out armctl-paper --report --docs docs",
        "",
        "Paper: Zhao, Song & Ai (2025), \"Adaptive Robust Control Schemes for an Uncertain "
        "2-dof Manipulator Subjected to Disturbances\". Scenario of sec. 4: x_d = [sin t, cos t], "
        f"q(0) = {sc.get('q0')}, q̇(0) = {sc.get('qd0')}, ω(0) = {sc.get('omega0')}, "
        f"{100 * sc.get('known_fraction', 0.6):g} % of M, C, G known, "
        f"N = {sc.get('n_nodes')} RBF nodes, {sc.get('duration')} s simulated, "
        f"implementation `{sc.get('implementation')}`. Gains: backstepping "
        + ", ".join(f"{k} = {v}" for k, v in sc.get("gains", {}).get("backstepping", {}).items())
        + "; FV " + ", ".join(f"{k} = {v}" for k, v in sc.get("gains", {}).get("fv", {}).items())
        + ". Each controller runs at " + " and ".join(rates) + " (dt = "
        + ", ".join(f"{dt:g}" for dt in sc.get("dts", [])) + " s): the paper's proofs are in "
        "continuous time, a real-time loop runs at 1 kHz.",
        "",
        "## The paper's claims, measured",
        "",
        f"Over the paper's horizon, {sc.get('duration', 20.0):g} s"
        + (f"; every claim again over {_horizon_label(summary['long']['horizon'])}, with the "
           "paper's and a persistent disturbance, in the next section." if summary.get("long")
           else "."),
        "",
        "| claim | criterion | " + " | ".join(rates) + " |",
        "|---|---|" + "---|" * len(rates),
    ]
    for c in claims:
        out.append(f"| {_cell(c['claim'])} | {_cell(c['criterion'])} | " + " | ".join(
            _verdict(c["verdicts"][r]) if r in c["verdicts"] else "–" for r in rates) + " |")
    out += ["", "Each verdict is computed by `armctl.report.evaluate_claims` from the metrics "
            "below, with the criterion in the second column; the proofs are in continuous time, "
            "so a claim can hold at one control rate and not at another.", ""]
    out += ["Time per control step: " + "; ".join(
        f"{CONTROLLER_NAMES.get(k, k)} {_g(v['median_ns'])} ns (median of {v['repeats']} "
        f"repeats of {v['n_steps']} steps, {v['method']})" for k, v in timing.items()) + ".", ""]
    if summary.get("long"):
        from armctl.report_long import _long_section

        out += _long_section(summary, claims, fig_prefix)[1:] + [""]
    out += ["## Metrics", "", f"Over the steady part t ≥ {_t_from(summary):g} s unless stated; "
            "e = q − x_d (z1 of sec. 3.1, e of sec. 3.2). The total variation of τ per second "
            "measures chattering: a smooth τ has one of the order of its amplitude times its "
            "frequency.", ""]
    out += _metrics_table(summary)
    out += ["", "Max |e| (worse joint) over successive 5 s windows (rad), the evidence for "
            "Theorem 2:", ""]
    for run in summary["runs"].values():
        out.append(f"- {CONTROLLER_NAMES.get(run['controller'], run['controller'])}, "
                   f"{_rate_label(run['rate_hz'])}: {_windows_text(run)}")
    out += ["", "## Errata", "",
            "The implementation follows the corrected column (docs/DESIGN.md).", "",
            "| where | printed | corrected | why |", "|---|---|---|---|"]
    out += [f"| {a} | {b} | {c} | {d} |" for a, b, c, d in ERRATA]
    out += ["", "## Defaults where the paper is silent", "",
            "| what | chosen | source |", "|---|---|---|"]
    out += [f"| {a} | {b} | {c} |" for a, b, c in DEFAULTS]
    out += ["", "## Figures", "",
            "In the paper's order (Figs. 3-8 backstepping, 9-13 FV; the paper numbers the FV "
            "adaptive parameters \"Fig. 11\" a second time, here Fig. 12b), one column per "
            "control rate, then the figure the paper lacks: the tracking error on log axes, of "
            "both controllers at both rates (top) and, at 1 kHz, beside the hardened FV and "
            "the PD and computed-torque baselines (bottom).", ""]
    out += _figure_rows(summary, fig_prefix)
    comp = [Path(p).name for p in summary["files"].get("comparison", {}).get("figures", [])
            if p.endswith(".png")]
    for name in comp:
        out += ["", f"![tracking error of every run]({fig_prefix}/{name})"]
    return "\n".join(out) + "\n"


def _compact_png(src: Path, dst: Path, colours: int = 64) -> None:
    """Copies a line plot as a palette PNG (about a third of the size, same look), so the
    committed docs/figures stay small; a plain copy when Pillow is unavailable."""
    try:
        from PIL import Image
    except ImportError:  # pragma: no cover - Pillow comes with matplotlib
        shutil.copyfile(src, dst)
        return
    with Image.open(src) as im:
        im.convert("RGB").quantize(colors=colours, method=Image.Quantize.MEDIANCUT).save(
            dst, "PNG", optimize=True)


def write_report(summary: dict, source_dir: Path, docs_dir: Path) -> Path:
    """Writes ``docs_dir/REPRODUCTION.md`` and copies the PNG figures into ``docs_dir/figures``.

    ``source_dir`` is the folder of summary.json; figure paths in the summary are relative
    to it. Earlier ``fig*.png`` in ``docs_dir/figures`` are removed first, so none go stale.
    """
    source_dir, docs_dir = Path(source_dir), Path(docs_dir)
    fig_dst = docs_dir / "figures"
    fig_dst.mkdir(parents=True, exist_ok=True)
    pngs = [p for files in summary["files"].values() for p in files.get("figures", [])
            if p.endswith(".png")]
    missing = [p for p in pngs if not (source_dir / p).is_file()]
    if missing:
        raise FileNotFoundError(2, "figure missing (rerun armctl paper)",
                                str(source_dir / missing[0]))
    for old in fig_dst.glob("fig*.png"):
        old.unlink()
    for p in pngs:
        _compact_png(source_dir / p, fig_dst / Path(p).name)
    doc = docs_dir / "REPRODUCTION.md"
    doc.write_text(render(summary, "figures"))
    return doc



def _horizon_label(seconds: float) -> str:
    return f"{seconds:g} s"


#: Names of :mod:`armctl.report_long` (the claims at two horizons) also reachable here.
_LONG_NAMES = ("HARDENED", "LONG_CRITERIA", "_FV_CLAIMS", "_long_bounded", "_long_claim")


def __getattr__(name: str):
    # armctl.report_long imports this module's helpers, so it is imported on first use
    if name in _LONG_NAMES:
        from armctl import report_long

        return getattr(report_long, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
