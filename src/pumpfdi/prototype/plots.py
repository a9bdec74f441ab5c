"""Plots of a Run: pressures, flows, torque and speed vs. time, port-flow spectrum in shaft orders.

matplotlib with the non-interactive Agg backend (works without a display). Units are converted
to readable edge units (bar, L/min, rpm) only here.
"""

from __future__ import annotations

from os import PathLike
from pathlib import Path

import numpy as np

from pumpfdi.analysis.orders import run_order_spectrum
from pumpfdi.errors import PumpfdiError, where
from pumpfdi.run import Run


def plot_run(run: Run, path: str | PathLike[str]) -> Path:
    """Write a four-panel PNG: pressures, flows, torque/speed, flow spectrum in shaft orders.

    Parameters
    ----------
    run : Run
        Simulated or replayed run with the canonical channels.
    path : str or path
        Output ``.png``.

    Returns
    -------
    Path
        The written file.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    path = Path(path)
    t = run.time_s
    fig, ax = plt.subplots(4, 1, figsize=(9, 11), constrained_layout=True)
    for ch, label in (
        ("p_a_pa", "p A"),
        ("p_b_pa", "p B"),
        ("p_acc_pa", "p acc"),
        ("p_case_pa", "p case"),
    ):
        if ch in run.data:
            ax[0].plot(t, run[ch] / 1e5, label=label, lw=0.8)
    ax[0].set_ylabel("pressure [bar]")
    for ch, label in (
        ("q_a_m3_s", "Q A (out)"),
        ("q_b_m3_s", "Q B (in)"),
        ("q_drain_m3_s", "Q drain"),
    ):
        if ch in run.data:
            ax[1].plot(t, run[ch] * 6e4, label=label, lw=0.8)
    ax[1].set_ylabel("flow [L/min]")
    if "torque_shaft_nm" in run.data:
        ax[2].plot(t, run["torque_shaft_nm"], color="C3", lw=0.8, label="torque")
    ax[2].set_ylabel("shaft torque [N m]")
    if "shaft_speed_rad_s" in run.data:
        ax2 = ax[2].twinx()
        ax2.plot(t, run["shaft_speed_rad_s"] * 30.0 / np.pi, color="C0", lw=0.8, label="speed")
        ax2.set_ylabel("speed [rpm]")
    for a in ax[:3]:
        a.set_xlabel("time [s]")
        a.grid(alpha=0.3)
        if a.get_legend_handles_labels()[0]:
            a.legend(loc="upper right", fontsize=8)
    title = run.meta.get("pump_id", run.meta.get("source", ""))
    prof = run.meta.get("profile", {})
    ax[0].set_title(f"{title} - {prof.get('id', '') if isinstance(prof, dict) else prof}")
    # spectrum of the noise-free truth when the run has one (simulations), else of the data
    src = Run(run.truth, run.meta) if run.truth is not None else run
    for ch, label in (("q_a_m3_s", "Q A"), ("q_b_m3_s", "Q B"), ("q_drain_m3_s", "Q drain")):
        if ch in src.data and "shaft_angle_rad" in src.data:
            sp = run_order_spectrum(src, ch, max_order=50)
            if sp is not None:
                ax[3].semilogy(sp.orders, sp.amplitude * 6e4 + 1e-12, label=label, lw=0.8)
    if not ax[3].get_lines():
        ax[3].text(0.5, 0.5, "fewer than 5 whole shaft revolutions in the last half of the run",
                   ha="center", va="center", transform=ax[3].transAxes)  # fmt: skip
    ax[3].set_xlabel(
        "shaft order [-] (synchronous average over the last half of the run; "
        "noise-free truth for simulations)"
    )
    ax[3].set_ylabel("flow amplitude [L/min]")
    ax[3].grid(alpha=0.3, which="both")
    if ax[3].get_legend_handles_labels()[0]:
        ax[3].legend(fontsize=8)
    try:
        fig.savefig(path, dpi=110)
    except OSError as exc:
        raise PumpfdiError(f"{where(path)}: cannot write ({exc.strerror or exc})") from exc
    finally:
        plt.close(fig)
    return path
