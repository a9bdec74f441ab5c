"""The calibration report: measured vs. calibrated vs. nominal, estimates and identifiability.

:func:`write_report` writes into a folder:

* ``report.md`` -- data, problem, fit statistics, the parameter table (start, estimate,
  confidence interval, identifiable or why not), the correlation matrix, notes;
* ``steady_map.png`` -- each steady quantity against the pressure difference, one line per
  speed and one column per fluid temperature: measured (error bars: the uncertainty used),
  nominal (dashed) and calibrated (solid);
* ``transients.png`` -- every decay (port pressures vs. time) and reversal (shaft torque vs.
  time);
* ``residuals.png`` -- whitened residuals at the start and at the solution;
* ``correlation.png`` -- the correlation matrix of the fitted parameters (two or more).

matplotlib with the Agg backend; units are converted to bar, L/min, rpm and degC only here.
"""

from __future__ import annotations

import math
from os import PathLike
from pathlib import Path
from typing import Any

import numpy as np

from pumpfdi.atomic import atomic_output
from pumpfdi.calibration.solve import CalibrationResult, ParameterEstimate
from pumpfdi.errors import OutputError
from pumpfdi.units import from_si

#: Steady quantity -> (display unit, axis label).
_DISPLAY = {
    "delivered_flow": ("L/min", "delivered flow [L/min]"),
    "drain_flow": ("L/min", "drain flow [L/min]"),
    "shaft_torque": ("N m", "torque loss T - D dp [N m]"),
    "volumetric_efficiency": ("1", "volumetric efficiency [-]"),
    "mechanical_efficiency": ("1", "mechanical efficiency [-]"),
}


def _plt() -> Any:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _save(fig: Any, path: Path) -> None:
    with atomic_output(path) as tmp:
        fig.savefig(tmp, dpi=110, format="png")


def _steady_figure(result: CalibrationResult, path: Path) -> bool:
    plt = _plt()
    pts = result.targets.steady
    rows = [r for r in result.residuals if r.key != "values"]
    if not rows:
        return False
    quantities = list(dict.fromkeys(r.key for r in rows))
    temps = sorted({round(float(from_si(p.temp_k, "degC"))) for p in pts})
    fig, axes = plt.subplots(
        len(quantities),
        len(temps),
        figsize=(4.6 * len(temps), 3.2 * len(quantities)),
        squeeze=False,
        constrained_layout=True,
    )
    speeds = sorted({round(float(from_si(abs(p.speed_rad_s), "rpm")), -2) for p in pts})
    colors = {s: f"C{i % 10}" for i, s in enumerate(speeds)}
    index = {(r.case, r.key): n for n, r in enumerate(result.residuals)}
    for qi, q in enumerate(quantities):
        unit, label = _DISPLAY[q]
        for ti, temp in enumerate(temps):
            ax = axes[qi][ti]
            for s in speeds:
                sel = [
                    i
                    for i, p in enumerate(pts)
                    if round(float(from_si(p.temp_k, "degC"))) == temp
                    and round(float(from_si(abs(p.speed_rad_s), "rpm")), -2) == s
                    and (i, q) in index
                ]
                if not sel:
                    continue
                dp = np.array([float(from_si(pts[i].p_a_pa - pts[i].p_b_pa, "bar")) for i in sel])
                o = np.argsort(dp)
                n = [index[(sel[k], q)] for k in o]
                meas = np.array([result.residuals[k].measured for k in n])
                sig = np.array([result.residuals[k].sigma for k in n])
                # torque shown as the loss over the ideal D dp (the friction and viscous part)
                off = np.zeros(len(n))
                if q == "shaft_torque":
                    d = result.targets.displacement_m3_rad
                    off = np.array(
                        [
                            d
                            * (pts[sel[j]].p_a_pa - pts[sel[j]].p_b_pa)
                            * np.sign(pts[sel[j]].speed_rad_s)
                            for j in o
                        ]
                    )

                def conv(v: Any, unit: str = unit) -> Any:
                    return np.asarray(from_si(v, unit)) if unit != "1" else np.asarray(v)

                c = colors[s]
                ax.errorbar(
                    dp[o],
                    conv(meas - off),
                    yerr=conv(meas + sig) - conv(meas),
                    fmt="o",
                    color=c,
                    ms=4,
                    capsize=2,
                    label=f"{s:.0f} rpm",
                )
                ax.plot(dp[o], conv(result.sim_start[n] - off), "--", color=c, lw=1)
                ax.plot(dp[o], conv(result.sim_final[n] - off), "-", color=c, lw=1.2)
            ax.set_title(f"{temp} degC", fontsize=9)
            ax.set_xlabel("pressure difference [bar]")
            ax.set_ylabel(label)
            ax.grid(alpha=0.3)
    handles, labels = axes[0][0].get_legend_handles_labels()
    fig.legend(
        handles,
        labels,
        loc="outside upper center",
        ncol=len(speeds),
        fontsize=8,
        title="o measured (error bar: sigma), -- nominal, - calibrated",
        title_fontsize=8,
    )
    _save(fig, path)
    plt.close(fig)
    return True


def _transient_figure(result: CalibrationResult, path: Path) -> bool:
    plt = _plt()
    trs = result.targets.transients
    if not trs:
        return False
    fig, axes = plt.subplots(
        len(trs), 1, figsize=(8, 3.2 * len(trs)), squeeze=False, constrained_layout=True
    )
    base = len(result.targets.steady)
    d = result.targets.displacement_m3_rad
    for k, tr in enumerate(trs):
        ax = axes[k][0]
        n = [i for i, r in enumerate(result.residuals) if r.case == base + k]
        if tr.kind == "reversal" and "dp_pa" in tr.context:
            # friction through zero speed: shaft torque less the hydraulic torque D (p_a - p_b)
            x = np.asarray(from_si(tr.context["shaft_speed_rad_s"], "rpm"))
            hyd = d * tr.context["dp_pa"]
            meas = np.array([result.residuals[i].measured for i in n]) - hyd
            ax.plot(x, meas, "o", ms=3, label="measured")
            ax.plot(x, result.sim_start[n] - hyd, "--", lw=1, label="nominal")
            ax.plot(x, result.sim_final[n] - hyd, "-", lw=1.2, label="calibrated")
            ax.set_xlabel("shaft speed [rpm]")
            ax.set_ylabel("torque - D (p_a - p_b) [N m]")
        else:
            for ch in dict.fromkeys(tr.channel):
                m = [i for i in n if tr.channel[result.residuals[i].item] == ch]
                t = np.array([tr.block_t0_s[result.residuals[i].item] for i in m]) + tr.t_start_s
                scale, unit = (1e-5, "bar") if ch.endswith("_pa") else (1.0, "N m")
                meas = np.array([result.residuals[i].measured for i in m]) * scale
                ax.plot(t, meas, "o", ms=3, label=f"{ch} measured")
                ax.plot(t, result.sim_start[m] * scale, "--", lw=1, label=f"{ch} nominal")
                ax.plot(t, result.sim_final[m] * scale, "-", lw=1.2, label=f"{ch} calibrated")
                ax.set_ylabel(f"[{unit}]")
            ax.set_xlabel("time [s]")
        ax.set_title(tr.label(), fontsize=9)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, ncol=3)
    _save(fig, path)
    plt.close(fig)
    return True


def _residual_figure(result: CalibrationResult, path: Path) -> None:
    plt = _plt()
    fig, ax = plt.subplots(figsize=(9, 3.2), constrained_layout=True)
    x = np.arange(len(result.residuals))
    ax.plot(x, result.whitened("start"), ".", ms=3, color="0.6", label="nominal")
    ax.plot(x, result.whitened("final"), ".", ms=3, color="C3", label="calibrated")
    ax.axhline(0.0, color="k", lw=0.5)
    ax.set_xlabel("residual (steady points, then transient blocks)")
    ax.set_ylabel("(sim - meas) / sigma [-]")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    _save(fig, path)
    plt.close(fig)


def _correlation_figure(result: CalibrationResult, path: Path) -> bool:
    if len(result.fitted) < 2:
        return False
    plt = _plt()
    n = len(result.fitted)
    fig, ax = plt.subplots(figsize=(1.2 * n + 3, 1.0 * n + 2), constrained_layout=True)
    im = ax.imshow(result.correlation, vmin=-1, vmax=1, cmap="RdBu_r")
    ax.set_xticks(range(n), result.fitted, rotation=45, ha="right", fontsize=7)
    ax.set_yticks(range(n), result.fitted, fontsize=7)
    for i in range(n):
        for j in range(n):
            ax.text(j, i, f"{result.correlation[i, j]:+.2f}", ha="center", va="center", fontsize=7)
    fig.colorbar(im, ax=ax, shrink=0.8)
    _save(fig, path)
    plt.close(fig)
    return True


def _num(est: ParameterEstimate, value: float) -> str:
    if not math.isfinite(value):
        return "-"
    v = float(from_si(value, est.unit)) if est.unit else value
    return f"{v:.5g}"


def report_markdown(
    result: CalibrationResult,
    *,
    title: str,
    data: list[str],
    problem: str,
    images: list[str],
    command: str | None = None,
) -> str:
    """The report as Markdown text (see :func:`write_report`)."""
    level = f"{result.confidence:.0%}"
    w0, w1 = result.whitened("start"), result.whitened("final")
    lines = [
        f"# {title}",
        "",
        f"- data: {', '.join(data)}",
        f"- problem: {problem}",
        f"- start: `{result.start_set.id}` (params_hash {result.start_set.params_hash[:12]})",
        f"- targets: {len(result.targets.steady)} steady points, "
        + ", ".join(
            f"{sum(1 for t in result.targets.transients if t.kind == k)} {k}"
            for k in ("decay", "reversal")
        )
        + f"; {len(result.residuals)} residuals",
        f"- residual rms: {np.sqrt(np.mean(w0**2)):.3g} sigma (nominal) -> "
        f"{np.sqrt(np.mean(w1**2)):.3g} sigma (calibrated); chi2/dof {result.chi2_dof:.3g}",
        f"- solver: {result.message} ({result.nfev} residual and {result.njev} Jacobian "
        f"evaluations, {result.simulations} simulations run, {result.reused} reused, "
        f"{result.wall_s:.1f} s)",
    ]
    if command:
        lines.append(f"- command: `{command}`")
    lines += [
        "",
        "## Parameters",
        "",
        f"| parameter | unit | bounds | start | estimate | {level} interval | identifiable |",
        "|---|---|---|---|---|---|---|",
    ]
    for e in result.parameters:
        ci = f"[{_num(e, e.ci_low)}, {_num(e, e.ci_high)}]" if e.identifiable else "-"
        ident = "yes" if e.identifiable else f"no: {e.reason}"
        lines.append(
            f"| `{e.label}` | {e.unit or '-'} | [{_num(e, e.lower)}, {_num(e, e.upper)}] | "
            f"{_num(e, e.start)} | {_num(e, e.estimate)} | {ci} | {ident} |"
        )
    if len(result.fitted) >= 2:
        lines += [
            "",
            "## Correlation of the fitted parameters",
            "",
            "| | " + " | ".join(f"`{f}`" for f in result.fitted) + " |",
            "|---" * (len(result.fitted) + 1) + "|",
        ]
        for i, f in enumerate(result.fitted):
            row = " | ".join(f"{result.correlation[i, j]:+.3f}" for j in range(len(result.fitted)))
            lines.append(f"| `{f}` | {row} |")
    if images:
        lines += ["", "## Measured vs. calibrated vs. nominal", ""]
        lines += [f"![{Path(i).stem}]({i})" for i in images]
    if result.notes:
        lines += ["", "## Notes", ""] + [f"- {n}" for n in result.notes]
    return "\n".join(lines) + "\n"


def write_report(
    result: CalibrationResult,
    folder: str | PathLike[str],
    *,
    title: str,
    data: list[str],
    problem: str,
    command: str | None = None,
) -> Path:
    """Write ``report.md`` and its PNG figures into ``folder`` (created).

    Parameters
    ----------
    result : CalibrationResult
        A finished calibration.
    folder : str or path
        Output folder.
    title : str
        Report title.
    data : list of str
        Data file names.
    problem : str
        Problem source.
    command : str or None
        Command line that produced it.

    Returns
    -------
    Path
        ``folder / "report.md"``.
    """
    out = Path(folder)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise OutputError(f"--report {out}: cannot create ({exc.strerror or exc})") from exc
    images = []
    if _steady_figure(result, out / "steady_map.png"):
        images.append("steady_map.png")
    if _transient_figure(result, out / "transients.png"):
        images.append("transients.png")
    _residual_figure(result, out / "residuals.png")
    images.append("residuals.png")
    if _correlation_figure(result, out / "correlation.png"):
        images.append("correlation.png")
    text = report_markdown(
        result, title=title, data=data, problem=problem, images=images, command=command
    )
    target = out / "report.md"
    with atomic_output(target) as tmp:
        tmp.write_text(text, encoding="utf-8")
    return target
