"""Plot of a vibro Run: 000 Fig. 6-7 style excitation, housing acceleration and its spectrum."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from pumpfdi.analysis.spectra import amplitude_spectrum
from pumpfdi.params import ParameterSet
from pumpfdi.run import Run
from pumpfdi.vibro.excitation import excitation


def plot_vibration(run: Run, pump: ParameterSet, path: Path) -> Path:
    """Write a PNG: F_Z1, M_X1, M_Y1 over the last revolutions (``000`` Fig. 6), the
    acceleration channels, and their amplitude spectra (``000`` Fig. 12 style)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ex = excitation(run, pump)
    t = run.time_s
    rev = 2 * np.pi / max(abs(float(np.mean(ex.speed_rad_s))), 1e-9)
    last = t >= t[-1] - 2 * rev
    fig, ax = plt.subplots(3, 1, figsize=(9, 10))
    for name, y in ex.eq1.items():
        ax[0].plot(t[last], y[last] / (1e3 if name == "F_Z1" else 1.0),
                   label=f"{name} [{'kN' if name == 'F_Z1' else 'N m'}]")  # fmt: skip
    ax[0].set_xlabel("time [s]")
    ax[0].set_title("valve-plate loads (000 eq. 1), last two revolutions")
    ax[0].legend()
    fs = run.sample_rate_hz
    for c in (c for c in run.channels if c.startswith("accel_")):
        ax[1].plot(t[last], run[c][last], lw=0.7, label=c)
        f, a = amplitude_spectrum(run[c][t >= t[0] + 0.1 * (t[-1] - t[0])], fs)
        ax[2].semilogy(f, np.maximum(a, 1e-9), lw=0.7, label=c)
    ax[1].set_xlabel("time [s]")
    ax[1].set_ylabel("acceleration [m/s2]")
    ax[1].legend(fontsize=7)
    ax[2].set_xlabel("frequency [Hz]")
    ax[2].set_ylabel("amplitude [m/s2]")
    ax[2].set_xlim(0, min(0.45 * fs, 12000))
    ax[2].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path
