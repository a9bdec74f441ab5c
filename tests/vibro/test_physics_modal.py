"""000 eq. 1-2 and 4-6 kernels, the modal schema and one-mode superposition vs the SDOF."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from pumpfdi.errors import ConfigError
from pumpfdi.physics import vibroacoustics as va
from pumpfdi.vibro.modal import load_modal, modal_sets
from pumpfdi.vibro.response import modal_forces, time_response


def test_eq2_ratios_of_000() -> None:
    # 000 sec. 3.1: F_Z2/F_Z1 = -1, F_Y2/F_Z1 = tan beta, M_X2/M_X1 = -1/cos^2 beta,
    # M_Y2/M_Y1 = -1 (exact identities, tolerance = float rounding)
    rng = np.random.default_rng(0)
    p = rng.uniform(0, 1e7, (5, 9))
    th = rng.uniform(0, 2 * np.pi, (5, 9))
    b = 0.3
    fz1, mx1, my1 = va.valve_plate_loads(p, 3e-4, 0.04, th)
    fy2, fz2, mx2, my2 = va.swash_plate_loads(p, 3e-4, 0.04, th, b)
    np.testing.assert_allclose(fz2 / fz1, -1.0, rtol=1e-12)
    np.testing.assert_allclose(fy2 / fz1, math.tan(b), rtol=1e-12)
    np.testing.assert_allclose(mx2 / mx1, -1.0 / math.cos(b) ** 2, rtol=1e-12)
    np.testing.assert_allclose(my2 / my1, -1.0, rtol=1e-12)


def test_bent_axis_flange_torque_is_displacement_times_pressure() -> None:
    # mean hydraulic torque over a revolution with pistons at p on the delivery half
    # (cos theta < 0) = D dp, D = n A R sin(alpha) / pi (first-order bent axis); 1e-3 from
    # the 2000-point quadrature of the square-wave pressure
    n, a, r, al, dp = 7, 3.85e-5, 0.01465, math.radians(20), 1e7
    shaft = np.linspace(0, 2 * np.pi, 2000, endpoint=False)
    th = shaft[:, None] + 2 * np.pi * np.arange(n) / n + np.pi / 2
    p = np.where(np.cos(th) < 0, dp, 0.0)
    *_, mz = va.drive_flange_loads(p, a, r, th, al)
    assert -mz.mean() == pytest.approx(n * a * r * math.sin(al) / math.pi * dp, rel=1e-3)


def test_bearing_reactions_balance_force_and_moment() -> None:
    # statics: the housing's bearing loads sum to the shaft load, and their moment about the
    # load plane cancels the applied moment (exact up to rounding)
    fx, fy, mx, my, span, a = 120.0, -80.0, 3.0, -5.0, 0.1, 0.04
    nx, ny, fx2, fy2 = va.shaft_bearing_reactions_n(fx, fy, mx, my, span, a)
    assert nx + fx2 == pytest.approx(fx) and ny + fy2 == pytest.approx(fy)
    # shaft equilibrium about the load plane (z = a): M_y + sum (z_i - a) R_ix = 0 with the
    # reactions on the shaft R = -(housing loads)
    m_y = (0.0 - a) * nx + (-span - a) * fx2
    assert m_y == pytest.approx(my, abs=1e-9)


def _one_mode_set(tmp_path: Path, f_hz: float, zeta: float, m_kg: float) -> Path:
    text = f"""
[meta]
id = "one"
pump_id = "none"
schema_version = 1
description = "a single mode"
[[modes]]
frequency_hz = {f_hz}
damping_ratio = {zeta}
modal_mass_kg = {m_kg}
[[points]]
name = "p"
role = "valve_plate"
position_m = [0.0, 0.0, 0.0]
shape = [[0.0, 0.0, 1.0]]
rotation_1_m = [[0.0, 0.0, 0.0]]
axes = "z"
"""
    path = tmp_path / "one.toml"
    path.write_text(text)
    return path


def test_one_mode_superposition_equals_the_analytic_sdof(tmp_path: Path) -> None:
    # 000 eq. 4-6 with one mode is the SDOF m x'' + c x' + k x = F: steady-state acceleration
    # of a harmonic force is -w^2 F / (m (wn^2 - w^2 + 2 j zeta wn w)) (Ewins 2000 sec. 2.3);
    # the FFT-bin superposition with its periodic lead-in must reproduce it sample by sample
    # (tolerance 1e-6 relative: a whole number of periods in the record, lead-in transient
    # e^-8 decayed)
    fn, zeta, m = 500.0, 0.05, 2.0
    ms = load_modal(_one_mode_set(tmp_path, fn, zeta, m))
    fs, f, amp = 20000.0, 350.0, 100.0
    n = 4000  # 70 periods of 350 Hz
    t = np.arange(n) / fs
    load = np.zeros((n, 6))
    load[:, 2] = amp * np.cos(2 * np.pi * f * t)
    q = modal_forces(ms, {"valve_plate": load})
    acc, _ = time_response(ms, q, fs, accel=[("p", "z")], period_samples=int(fs / f * 7))
    w, wn = 2 * np.pi * f, 2 * np.pi * fn
    h = -(w**2) / (m * (wn**2 - w**2 + 2j * zeta * wn * w))
    want = np.real(amp * h * np.exp(1j * w * t))
    np.testing.assert_allclose(acc[0], want, rtol=0, atol=1e-6 * np.max(np.abs(want)))


def test_shipped_modal_sets_hold_000_table2_and_5_percent_damping() -> None:
    ms = load_modal("swash-9-71cc")
    # 000 Table 2 measured natural frequencies, exact; 000 sec. 4.2 global damping 5 %
    assert ms.frequency_hz.tolist() == [960.6, 1034.2, 1747.4, 2098.4, 2910.2]
    assert np.all(ms.damping == 0.05)
    assert set(modal_sets()) >= {"swash-9-71cc", "eha-mbd7"}
    for sid in modal_sets():
        m = load_modal(sid)
        assert m.role_point("valve_plate") is not None and m.accelerometers()


def test_shipped_modal_files_are_what_the_generator_writes(tmp_path: Path) -> None:
    # the shipped TOMLs are generated (pumpfdi.vibro.housing); a stale file fails here:
    # regenerate with `python -m pumpfdi.vibro.housing`
    from importlib.resources import files

    from pumpfdi.vibro.housing import write_shipped

    for path in write_shipped(tmp_path):
        shipped = files("pumpfdi.vibro").joinpath("data", path.name).read_text("utf-8")
        assert shipped == path.read_text("utf-8"), path.name


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (lambda s: s.replace("damping_ratio = 0.05", "damping_ratio = 1.5", 1), "damping_ratio"),
        (lambda s: s.replace("modal_mass_kg", "mass_kg", 1), "modes.0.modal_mass_kg: missing"),
        (lambda s: s.replace('role = "valve_plate"\n', "", 1), "valve_plate"),
        (
            lambda s: s.replace(
                "[[modes]]",
                "[[modes]]\nfrequency_hz = 10.0\ndamping_ratio = 0.1\n"
                "modal_mass_kg = 1.0\n[[modes]]",
                1,
            ),
            "rows, the set has 6 modes",
        ),
    ],
)
def test_modal_file_errors_are_one_line(tmp_path: Path, edit, message: str) -> None:
    from importlib.resources import files

    text = files("pumpfdi.vibro").joinpath("data", "modal_swash-9-71cc.toml").read_text("utf-8")
    bad = tmp_path / "bad.toml"
    bad.write_text(edit(text))
    with pytest.raises(ConfigError) as err:
        load_modal(bad)
    msg = str(err.value)
    assert message in msg and "\n" not in msg and str(bad) in msg
