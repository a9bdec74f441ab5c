"""Modal forced response (``000_d20ade2252bb5709.txt`` eq. 4-6) and radiation transfer.

Modal force ``q_n = psi_n^T F`` summed over the load points (translations against forces,
rotations against moments), modal coordinate ``P_n(j omega) = H_n(omega) q_n(j omega)`` with the
receptance of :func:`pumpfdi.physics.vibroacoustics.modal_receptance_m_n` (``000`` eq. 4),
displacement ``u = sum_n psi_n P_n`` (eq. 5), velocity ``j omega u`` and acceleration
``-omega^2 u`` (eq. 6).

Time histories (any speed profile, bearing impacts) are computed bin by bin on the FFT of the
whole record: the frequency-domain superposition of eq. 4-6 evaluated on every FFT bin. The
static part of the loads (their mean) is removed (it deflects the housing without
accelerating it) and the record is preceded by a lead-in that repeats its first shaft
revolution for at least twelve decay times of the slowest mode, so that the response starts in
the periodic steady state instead of ringing from rest; the circular convolution then leaves no
wrap-around inside the record.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np
import numpy.typing as npt

from pumpfdi.physics.vibroacoustics import modal_receptance_m_n, monopole_pressure_pa
from pumpfdi.vibro.modal import ModalSet

FloatArray = npt.NDArray[np.float64]
ComplexArray = npt.NDArray[np.complex128]
#: Lead-in length in decay times ``1 / (zeta omega_n)`` of the slowest-decaying mode (assumed:
#: e^-12 = 6e-6 of a transient left).
LEAD_DECAY_TIMES = 12.0


def modal_forces(modal: ModalSet, loads: Mapping[str, FloatArray]) -> FloatArray:
    """Generalised forces ``q_n(t) = sum_points psi_n^T F`` (``000`` eq. 4 numerator).

    Parameters
    ----------
    modal : ModalSet
        The structure.
    loads : mapping
        Role or point name -> ``(n, 6)`` loads ``[Fx, Fy, Fz, Mx, My, Mz]``. Roles without a
        point in the set are ignored (a set may omit the bearings). [N, N m]

    Returns
    -------
    ndarray
        ``(n_modes, n)``. [N]
    """
    out: FloatArray | None = None
    for key, f in loads.items():
        point = modal.role_point(key)
        if point is None and key in modal.point_names:
            point = modal.point(key)
        if point is None:
            continue
        psi = modal.shape6(point.name)  # (modes, 6)
        q = psi @ np.asarray(f, dtype=np.float64).T
        out = q if out is None else out + q
    if out is None:
        n = next(iter(loads.values())).shape[0] if loads else 0
        return np.zeros((modal.frequency_hz.size, n))
    return out


def receptance(modal: ModalSet, omega_rad_s: FloatArray) -> ComplexArray:
    """``(n_modes, n_freq)`` receptances ``H_n(omega)`` (``000`` eq. 4). [m/N]"""
    w = np.asarray(omega_rad_s, dtype=np.float64)[None, :]
    return np.asarray(
        modal_receptance_m_n(
            w, modal.omega_rad_s[:, None], modal.damping[:, None], modal.modal_mass_kg[:, None]
        )
    )


def pressure_transfer(
    modal: ModalSet, omega_rad_s: FloatArray, positions_m: FloatArray
) -> ComplexArray:
    """Sound pressure at field points per unit modal coordinate.

    Parameters
    ----------
    modal : ModalSet
        Structure with radiating patches and acoustics settings.
    omega_rad_s : ndarray
        Angular frequencies. [rad/s]
    positions_m : ndarray
        ``(n_points, 3)`` field points. [m]

    Returns
    -------
    ndarray
        ``(n_points, n_modes, n_freq)`` complex: ``T = sum_patches G(omega, R) j omega
        psi_n S`` with the monopole ``G`` of
        :func:`pumpfdi.physics.vibroacoustics.monopole_pressure_pa` and, over a reflecting
        floor, the patch's image source. [Pa/m]
    """
    pos, area, psi = modal.patches
    ac = modal.spec.acoustics
    w = np.asarray(omega_rad_s, dtype=np.float64)
    pts = np.atleast_2d(np.asarray(positions_m, dtype=np.float64))
    out = np.zeros((pts.shape[0], psi.shape[0], w.size), dtype=np.complex128)
    if pos.shape[0] == 0:
        return out
    images = [pos]
    if ac.floor_y_m is not None:
        img = pos.copy()
        img[:, 1] = 2.0 * ac.floor_y_m - pos[:, 1]
        images.append(img)
    for i, x in enumerate(pts):
        g = np.zeros((pos.shape[0], w.size), dtype=np.complex128)
        for src in images:
            r = np.linalg.norm(src - x[None, :], axis=1)
            g += monopole_pressure_pa(
                w[None, :], 1.0, r[:, None], ac.air_density_kg_m3, ac.sound_speed_m_s
            )
        # volume velocity of patch j per unit modal coordinate: j omega psi_nj S_j
        out[i] = (psi * area[None, :]) @ g * (1j * w)[None, :]
    return out


def _lead_in(x: FloatArray, n_pre: int, period: int) -> FloatArray:
    """``x`` (``(m, n)``) preceded by ``n_pre`` samples repeating its first ``period``."""
    if period < 2 or period > x.shape[1]:
        return np.concatenate([np.zeros((x.shape[0], n_pre)), x], axis=1)
    reps = -(-n_pre // period)
    head = np.tile(x[:, :period], reps)[:, -n_pre:] if n_pre else x[:, :0]
    return np.concatenate([head, x], axis=1)


def _lead_out(x: FloatArray, n_post: int, period: int) -> FloatArray:
    """``x`` followed by ``n_post`` samples repeating its last ``period``."""
    if period < 2 or period > x.shape[1]:
        return np.concatenate([x, np.zeros((x.shape[0], n_post))], axis=1)
    reps = -(-n_post // period)
    tail = np.tile(x[:, -period:], reps)[:, :n_post]
    return np.concatenate([x, tail], axis=1)


def lead_samples(modal: ModalSet, sample_rate_hz: float, n: int) -> int:
    """Lead-in length: ``LEAD_DECAY_TIMES`` decay times of the slowest mode. [-]"""
    tau = 1.0 / float(np.min(modal.damping * modal.omega_rad_s))
    need = math.ceil(LEAD_DECAY_TIMES * tau * sample_rate_hz)
    return need


def time_response(
    modal: ModalSet,
    q: FloatArray,
    sample_rate_hz: float,
    *,
    accel: list[tuple[str, str]],
    mic_positions_m: FloatArray | None = None,
    period_samples: int = 0,
) -> tuple[FloatArray, FloatArray]:
    """Accelerations at points and sound pressures at field points from modal forces.

    Parameters
    ----------
    modal : ModalSet
        Structure.
    q : ndarray
        ``(n_modes, n)`` modal forces (:func:`modal_forces`). [N]
    sample_rate_hz : float
        Uniform sample rate of ``q``. [Hz]
    accel : list of (point, axis)
        Accelerometer channels.
    mic_positions_m : ndarray or None
        ``(n_mics, 3)`` microphone positions. [m]
    period_samples : int
        Samples in the first shaft revolution (the lead-in repeats it; 0 = zeros). [-]

    Returns
    -------
    tuple of ndarray
        ``(acceleration (n_accel, n) [m/s2], pressure (n_mics, n) [Pa])``.
    """
    from scipy.fft import irfft, rfft

    n = q.shape[1]
    qc = q - q.mean(axis=1, keepdims=True)
    n_pre = lead_samples(modal, sample_rate_hz, n)
    # lead-out: the FFT-bin receptance is the band-limited response, whose Gibbs tail reaches
    # a little before the impulse; a periodic lead-out keeps that tail off the wrapped lead-in
    from scipy.fft import next_fast_len

    n_post = int(next_fast_len(n + n_pre + n_pre // 4, real=True)) - n - n_pre
    x = _lead_out(_lead_in(qc, n_pre, period_samples), n_post, period_samples)
    big = x.shape[1]
    w = np.asarray(2.0 * math.pi * np.fft.rfftfreq(big, 1.0 / sample_rate_hz), dtype=np.float64)
    eta = receptance(modal, w) * rfft(x, axis=1)  # (modes, nf)
    acc = np.zeros((len(accel), n))
    axis_index = {"x": 0, "y": 1, "z": 2}
    for i, (pt, ax) in enumerate(accel):
        psi = modal.shape6(pt)[:, axis_index[ax]]
        spec = -(w**2) * (psi @ eta)
        acc[i] = irfft(spec, big)[n_pre : n_pre + n]
    mics = np.zeros((0, n))
    if mic_positions_m is not None and len(mic_positions_m):
        eta_dd = np.array([irfft(-(w**2) * e, big) for e in eta])  # modal accelerations
        mics = pressure_time(modal, eta_dd, sample_rate_hz, mic_positions_m)[:, n_pre : n_pre + n]
    return acc, mics


def pressure_time(
    modal: ModalSet, modal_accel: FloatArray, sample_rate_hz: float, positions_m: FloatArray
) -> FloatArray:
    """Sound pressure histories at field points from the modal accelerations.

    Parameters
    ----------
    modal : ModalSet
        Structure with radiating patches.
    modal_accel : ndarray
        ``(n_modes, n)`` modal accelerations ``d2 P_n / dt2``. [m/s2]
    sample_rate_hz : float
        Sample rate. [Hz]
    positions_m : ndarray
        ``(n_points, 3)`` field points. [m]

    Returns
    -------
    ndarray
        ``(n_points, n)`` pressures. [Pa]

    Notes
    -----
    The time-domain form of :func:`pressure_transfer`: a monopole of volume velocity
    ``Q = v_n S`` radiates ``p(t) = rho S a_n(t - R/c) / (4 pi R)`` (the inverse transform of
    ``j omega rho Q e^{-jkR} / (4 pi R)``), with the patch's normal acceleration ``a_n``
    delayed by ``R/c`` (linear interpolation between samples: -0.3 dB at a tenth of the sample
    rate, assumed acceptable against the model's own uncertainty) and the floor image likewise.
    """
    pos, area, psi = modal.patches
    ac = modal.spec.acoustics
    pts = np.atleast_2d(np.asarray(positions_m, dtype=np.float64))
    n = modal_accel.shape[1]
    out = np.zeros((pts.shape[0], n))
    if pos.shape[0] == 0:
        return out
    a_patch = psi.T @ modal_accel  # (patches, n) normal accelerations
    srcs = [pos]
    if ac.floor_y_m is not None:
        img = pos.copy()
        img[:, 1] = 2.0 * ac.floor_y_m - pos[:, 1]
        srcs.append(img)
    idx = np.arange(n, dtype=np.float64)
    for i, x in enumerate(pts):
        for src in srcs:
            r = np.linalg.norm(src - x[None, :], axis=1)
            delay = r / ac.sound_speed_m_s * sample_rate_hz
            gain = ac.air_density_kg_m3 * area / (4.0 * math.pi * r)
            for j in range(pos.shape[0]):
                out[i] += gain[j] * np.interp(idx - delay[j], idx, a_patch[j], left=0.0)
    return out
