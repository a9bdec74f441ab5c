"""Radiated sound: ISO 3745 hemisphere field points, SPL per harmonic and overall dB(A).

The boundary-element model of ``000_d20ade2252bb5709.txt`` sec. 5 is stood in for by
equivalent sources: every radiating surface patch of the modal set is a monopole of volume
velocity ``v_n S`` (its normal velocity from the modal response) with its image in the
reflecting floor of a hemi-anechoic room (:func:`pumpfdi.vibro.response.pressure_transfer`).
The field points lie on a hemisphere over the floor as ISO 3745 prescribes for a
hemi-anechoic room: 20 microphone positions of equal associated area, heights
``z/r = (i - 1/2)/20``; ISO 3745:2012 Annex D tabulates the azimuths, which are replaced here by
a golden-angle spiral (assumed; same equal-area property). ``000`` 5.2 reports the SPL at its
field points, 59.3 dB(A) simulated and 60.6 dB(A) measured at the first harmonic.

Levels: ``L = 20 log10(p_rms / 20 uPa)`` per harmonic and point, A-weighted with IEC 61672-1
(:func:`pumpfdi.analysis.spectra.a_weighting_db`), energy-averaged over the points; the overall
level sums the harmonics' energies.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from pumpfdi.analysis.spectra import a_weighting_db
from pumpfdi.vibro.modal import ModalSet

FloatArray = npt.NDArray[np.float64]
P_REF_PA = 20e-6  # reference sound pressure (ISO 1683)
N_HEMISPHERE = 20  # ISO 3745 hemi-anechoic: 20 positions of equal area
_GOLDEN = math.pi * (3.0 - math.sqrt(5.0))


def hemisphere_points(modal: ModalSet, n: int = N_HEMISPHERE) -> dict[str, FloatArray]:
    """Field points ``h1 .. hN`` on the measurement hemisphere of a modal set.

    Parameters
    ----------
    modal : ModalSet
        Gives the floor plane ``y = floor_y_m``, the radius and the centre ``(x, z)``.
    n : int
        Number of points (equal-area heights ``(i - 1/2)/n``). [-]

    Returns
    -------
    dict
        Name -> ``(3,)`` position in the housing frame (``y`` up). [m]

    Examples
    --------
    >>> from pumpfdi.vibro.modal import load_modal
    >>> pts = hemisphere_points(load_modal("swash-9-71cc"))
    >>> len(pts), round(float(np.linalg.norm(pts["h1"] - [0.0, -0.25, 0.125])), 6)
    (20, 1.0)
    """
    ac = modal.spec.acoustics
    floor = ac.floor_y_m if ac.floor_y_m is not None else 0.0
    cx, cz = ac.hemisphere_centre_m
    r = ac.hemisphere_radius_m
    out = {}
    for i in range(n):
        h = (i + 0.5) / n
        rho = math.sqrt(1.0 - h * h)
        az = i * _GOLDEN
        out[f"h{i + 1}"] = np.array([cx + r * rho * math.cos(az), floor + r * h,
                                     cz + r * rho * math.sin(az)])  # fmt: skip
    return out


@dataclass(frozen=True)
class SoundLevels:
    """Sound pressure levels at the field points, per shaft-order harmonic.

    Attributes
    ----------
    frequency_hz : ndarray
        Harmonic frequencies. [Hz]
    orders : ndarray
        Their shaft orders. [-]
    spl_db : ndarray
        ``(n_points, n_harmonics)`` unweighted SPL [dB re 20 uPa].
    spl_dba : ndarray
        Same, A-weighted [dB(A)].
    points : tuple of str
        Field point names.
    """

    frequency_hz: FloatArray
    orders: FloatArray
    spl_db: FloatArray
    spl_dba: FloatArray
    points: tuple[str, ...]

    @property
    def mean_dba(self) -> FloatArray:
        """Energy mean over the points of each harmonic's A-weighted SPL [dB(A)]."""
        return np.asarray(10.0 * np.log10(np.mean(10.0 ** (self.spl_dba / 10.0), axis=0)))

    @property
    def overall_dba(self) -> float:
        """Energy sum over the harmonics of the point-averaged A-weighted SPL [dB(A)]."""
        return float(10.0 * np.log10(np.sum(10.0 ** (self.mean_dba / 10.0))))


def levels_db(pressure_pa: npt.NDArray[np.complex128], frequency_hz: FloatArray) -> tuple[
    FloatArray, FloatArray
]:  # fmt: skip
    """Unweighted and A-weighted SPL of complex pressure amplitudes (``exp(j omega t)``).

    Parameters
    ----------
    pressure_pa : ndarray
        Complex amplitudes, harmonics on the last axis. [Pa]
    frequency_hz : ndarray
        Frequencies of the last axis. [Hz]

    Returns
    -------
    tuple of ndarray
        ``(L, L_A)`` [dB re 20 uPa], [dB(A)].

    Examples
    --------
    >>> l, la = levels_db(np.array([np.sqrt(2) * 1.0]), np.array([1000.0]))  # 1 Pa rms
    >>> round(float(l[0]), 2), round(float(la[0]), 2)
    (93.98, 93.98)
    """
    prms = np.abs(pressure_pa) / math.sqrt(2.0)
    with np.errstate(divide="ignore"):
        spl = 20.0 * np.log10(np.maximum(prms, 1e-300) / P_REF_PA)
    return np.asarray(spl), np.asarray(spl + a_weighting_db(frequency_hz))
