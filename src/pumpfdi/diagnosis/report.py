"""The HTML report of a diagnosis (``pumpfdi diagnose --report DIR``).

One self-contained ``DIR/index.html`` (plots embedded as PNG) plus ``DIR/diagnosis.json``:
the decision and its numbers; the residuals of the run against the library's healthy scatter
(``+-3 sigma``) and against the top candidate's library signature; the EKF health estimates
with ``+-2 sigma`` (trajectories when the estimate carries them); the shaft-order spectrum of
the port flow or pressure over the run's longest speed hold; the nearest library signatures.
matplotlib (Agg backend) draws the plots; units are converted for display only here.
"""

from __future__ import annotations

import base64
import html
import io
import json
import math
from pathlib import Path
from typing import Any

import numpy as np

from pumpfdi.diagnosis.result import Diagnosis, summary_text
from pumpfdi.errors import OutputError
from pumpfdi.run import Run


def _png(fig: Any) -> str:
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=90, bbox_inches="tight")
    import matplotlib.pyplot as plt

    plt.close(fig)
    return base64.b64encode(buf.getvalue()).decode()


def _residual_plot(d: dict[str, Any]) -> str:
    import matplotlib.pyplot as plt

    feats = d["detection"]["features"]
    z = np.array([d["residuals"].get(f) if d["residuals"].get(f) is not None else np.nan
                  for f in feats], dtype=float)  # fmt: skip
    typical = {x["feature"]: x.get("typical_for_top") for x in d["drivers"]}
    fig, ax = plt.subplots(figsize=(8, 0.28 * len(feats) + 1.2))
    y = np.arange(len(feats))
    ax.axvspan(-3, 3, color="0.85", label="healthy +-3 sigma (library)")
    ax.scatter(np.arcsinh(z / 3.0), y, color="C3", zorder=3, label="this run")
    ty = np.array([typical.get(f) if typical.get(f) is not None else np.nan for f in feats])
    if np.isfinite(ty).any():
        top = d["candidates"][0]["fault"] if d["candidates"] else ""
        ax.scatter(np.arcsinh(ty / 3.0), y, marker="x", color="C0", zorder=3,
                   label=f"library: {top}")  # fmt: skip
    ax.set_yticks(y, feats, fontsize=7)
    ticks = np.array([-100, -30, -10, -3, 0, 3, 10, 30, 100], dtype=float)
    ax.set_xticks(np.arcsinh(ticks / 3.0), [f"{t:g}" for t in ticks])
    ax.set_xlabel("residual [healthy sigmas] (signed-log axis)")
    ax.legend(fontsize=7, loc="lower right")
    ax.grid(alpha=0.3)
    return _png(fig)


def _ekf_plot(estimate: Any) -> str | None:
    """Each health parameter's estimate over time with its +-2 sigma band, relative to the
    healthy pump's equivalent (``HealthEstimate.trajectory``)."""
    import matplotlib.pyplot as plt

    tr = getattr(estimate, "trajectory", None)
    if tr is None or len(tr.t_s) == 0:
        return None
    nominal = estimate.nominal
    scales = estimate.scales
    names = [n for n in estimate.estimates if n in tr.names]
    if not names:
        return None
    fig, axes = plt.subplots(len(names), 1, figsize=(8, 1.1 * len(names) + 0.6), sharex=True)
    axes = np.atleast_1d(axes)
    for ax, n in zip(axes, names, strict=True):
        m, s = tr.of(n)
        ref = float(nominal.get(n, 0.0))
        sc = float(scales.get(n) or (abs(ref) or 1.0))
        rel, band = (m - ref) / sc, 2.0 * s / sc
        ax.plot(tr.t_s, rel, lw=0.8)
        ax.fill_between(tr.t_s, rel - band, rel + band, alpha=0.3)
        ax.axhline(0.0, color="0.5", lw=0.5)
        ax.set_ylabel(n.replace("_", " "), fontsize=6, rotation=0, ha="right")
        ax.grid(alpha=0.3)
    axes[-1].set_xlabel("time [s]; estimate - healthy equivalent, over its scale, +-2 sigma")
    return _png(fig)


def _longest_hold(run: Run) -> tuple[float, float] | None:
    if "shaft_speed_rad_s" not in run.channels:
        return None
    w = run["shaft_speed_rad_s"]
    top = float(np.nanmax(np.abs(w))) if w.size else 0.0
    if not top > 0.0:
        return None
    best: tuple[int, int] | None = None
    for mask in (w > 0.2 * top, w < -0.2 * top):
        d = np.diff(np.concatenate(([0], mask.astype(np.int8), [0])))
        for a, b in zip(np.flatnonzero(d == 1), np.flatnonzero(d == -1), strict=True):
            if best is None or b - a > best[1] - best[0]:
                best = (int(a), int(b))
    if best is None:
        return None
    t = run.time_s
    return float(t[best[0]]), float(t[best[1] - 1])


def _order_plot(run: Run) -> str | None:
    import matplotlib.pyplot as plt

    from pumpfdi.analysis.orders import run_order_spectrum

    hold = _longest_hold(run)
    if hold is None:
        return None
    part = run.window(*hold)
    fig, ax = plt.subplots(figsize=(8, 3))
    for ch, scale, unit in (("q_a_m3_s", 6e4, "L/min"), ("p_a_pa", 1e-5, "bar")):
        sp = run_order_spectrum(part, ch, start_fraction=0.0, max_order=50)
        if sp is not None:
            ax.semilogy(sp.orders, sp.amplitude * scale + 1e-12, lw=0.8, label=f"{ch} [{unit}]")
    if not ax.get_lines():
        import matplotlib.pyplot as plt2

        plt2.close(fig)
        return None
    ax.set_xlabel(f"shaft order [-] (speed hold {hold[0]:.3f}-{hold[1]:.3f} s)")
    ax.set_ylabel("amplitude")
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3, which="both")
    return _png(fig)


def _table(rows: list[dict[str, Any]], keys: list[str]) -> str:
    head = "".join(f"<th>{html.escape(k)}</th>" for k in keys)
    body = []
    for r in rows:
        cells = []
        for k in keys:
            v = r.get(k)
            if isinstance(v, float):
                v = "" if not math.isfinite(v) else f"{v:.4g}"
            cells.append(f"<td>{html.escape(str(v))}</td>")
        body.append("<tr>" + "".join(cells) + "</tr>")
    return f"<table><tr>{head}</tr>{''.join(body)}</table>"


def write_report(diagnosis: Diagnosis, run: Run, folder: str | Path, library: Any = None) -> Path:
    """Write ``folder/index.html`` and ``folder/diagnosis.json``.

    Parameters
    ----------
    diagnosis : Diagnosis
        The result.
    run : Run
        The diagnosed Run (for the order spectrum).
    folder : path
        Output folder (created).
    library : path or None
        Library path shown in the report (the provenance holds it too).

    Returns
    -------
    Path
        The ``index.html`` written.

    Raises
    ------
    OutputError
        The folder cannot be created or written.
    """
    import matplotlib

    matplotlib.use("Agg")

    out = Path(folder)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise OutputError(f"--report {out}: cannot create the folder ({exc.strerror})") from exc
    d = diagnosis.to_dict()
    parts = [
        "<html><head><meta charset='utf-8'><title>pumpfdi diagnosis</title><style>"
        "body{font-family:sans-serif;max-width:60em;margin:1em auto}"
        "table{border-collapse:collapse;font-size:85%}td,th{border:1px solid #ccc;"
        "padding:2px 6px}pre{background:#f4f4f4;padding:.5em}</style></head><body>",
        f"<h1>Diagnosis: {html.escape(d['state'])}</h1>",
        f"<pre>{html.escape(summary_text(d, str(run.meta.get('source', 'run'))))}</pre>",
        "<h2>Candidates</h2>",
        _table(d["candidates"], ["fault", "probability", "severity", "severity_interval"]),
        "<h2>Residuals against the library</h2>",
        f"<img src='data:image/png;base64,{_residual_plot(d)}'>",
    ]
    if d.get("ekf"):
        img = _ekf_plot(diagnosis.estimate)
        parts.append("<h2>EKF health estimates</h2>")
        if d["ekf"].get("diverged"):
            parts.append(f"<p>The EKF diverged ({html.escape(str(d['ekf'].get('reason')))}); "
                         "its estimates are shown for inspection only.</p>")  # fmt: skip
        if img:
            parts.append(f"<img src='data:image/png;base64,{img}'>")
    order = _order_plot(run)
    if order:
        parts += ["<h2>Shaft-order spectrum</h2>", f"<img src='data:image/png;base64,{order}'>"]
    if d["nearest"]:
        parts += [
            "<h2>Nearest library signatures</h2>",
            _table(
                d["nearest"],
                [
                    "fault",
                    "severity_1",
                    "severity_2",
                    "temp_k",
                    "charge_pa",
                    "distance",
                    "case_key",
                ],
            ),
        ]
    parts += [
        "<h2>Provenance</h2>",
        f"<pre>{html.escape(json.dumps(d['provenance'], indent=1))}</pre>",
        "</body></html>",
    ]
    index = out / "index.html"
    try:
        index.write_text("\n".join(parts), encoding="utf-8")
        (out / "diagnosis.json").write_text(json.dumps(d, indent=1), encoding="utf-8")
    except OSError as exc:
        raise OutputError(f"--report {out}: cannot write ({exc.strerror})") from exc
    return index
