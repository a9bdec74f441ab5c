"""A 20 % error in each uncertain constant, and what it does to the shipped indicators.

Issue 10 item 4: the SKF constants, K_Z, the bearing C0, the MIL fluid viscosity points and the
eccentricity law. Each test perturbs one constant of eha-mbd7 on the 003 Fig. 7 operating point
(``constant`` profile: ports load, 153/50 bar, 10366 rpm, 40 degC; 0.05 s, 8.6 revolutions)
and checks the documented effect against a reference computed in the test from the physics
kernels or from the linearity of the law; the full table over the preflight profile is
``benchmarks/constants_sensitivity.py`` (docs/validation.md).
"""

from __future__ import annotations

import math
from functools import cache

import pytest

from pumpfdi.params import builtin_sets, load_pump
from pumpfdi.physics.bearings import BEARINGS, kinematic_replenishment_factor
from pumpfdi.physics.fluid import walther_kinematic_viscosity_m2_s
from pumpfdi.physics.gaps import piston_eccentricity_ratio
from pumpfdi.prototype import layout as L
from pumpfdi.prototype.model import build_arrays
from pumpfdi.signatures import uncertain as U
from pumpfdi.signatures.indicators import indicators

_KW = {"profile": "constant", "duration_s": 0.05}
_T77_K = 350.15  # 77 degC, the hottest shipped-library temperature (issue 10 item 2 table)
_LEAK = ("q_drain_mean_m3_s", "volumetric_efficiency")


@cache
def _ind(name: str | None, factor: float = 1.0, worn: bool = False, **extra: float) -> dict:
    over = {k.replace("__", "."): v for k, v in extra.items() if k != "temp_k"}
    kw = dict(_KW)
    if "temp_k" in extra:
        kw["temp_k"] = extra["temp_k"]
    run = U.perturbed_run("eha-mbd7", name, factor, worn=worn, overrides=over or None, **kw)
    row = indicators(run).iloc[0]
    return {k: float(row[k]) for k in row.index if isinstance(row[k], float)}


def _prm(name: str) -> float:
    return float(build_arrays(load_pump("eha-mbd7")).prm[L.PARAM_NAMES.index(name)])


def test_bearing_constants_move_friction_not_leakage() -> None:
    nom = _ind(None)
    # bearing torque of the run: the torque loss minus that with the bearings removed
    t_bearing = (
        nom["torque_loss_n_m"] - _ind(None, bearings__friction_multiplier=0.0)["torque_loss_n_m"]
    )
    assert 0.01 < t_bearing < nom["torque_loss_n_m"]  # a real share of the friction
    d = {}
    for name in ("SKF R1", "SKF S1", "SKF K_Z", "bearing C0"):
        new = _ind(name, 1.2)
        # speed drive: the bearing torque is an output, it feeds back into no state, so every
        # flow and pressure is unchanged to round-off
        for k in _LEAK:
            assert new[k] == pytest.approx(nom[k], rel=1e-12), (name, k)
        d[name] = new["torque_loss_n_m"] - nom["torque_loss_n_m"]
    # SKF: the rolling moment is linear in R1, the sliding moment in S1, so +20 % on both is
    # +20 % of the bearing torque (round-off tolerance)
    assert d["SKF R1"] + d["SKF S1"] == pytest.approx(0.2 * t_bearing, rel=1e-6)
    assert 0.0 < d["SKF R1"] < 0.2 * t_bearing and 0.0 < d["SKF S1"] < 0.2 * t_bearing
    # K_Z enters only phi_rs: dT = T_rolling (phi_rs(1.2 K_Z)/phi_rs(K_Z) - 1), T_rolling =
    # dT(R1 + 20 %)/0.2; constant speed and viscosity, so exact up to the solver (1e-3)
    om, nu = nom["speed_mean_rad_s"], _nu(313.15)
    d_in, d_out, k_rs, k_z = (_prm(n) for n in ("bearing_bore_m", "bearing_outer_diameter_m",
                                               "bearing_k_rs", "bearing_k_z"))  # fmt: skip
    ratio = kinematic_replenishment_factor(om, nu, d_in, d_out, k_rs, 1.2 * k_z, 1.0) / (
        kinematic_replenishment_factor(om, nu, d_in, d_out, k_rs, k_z, 1.0)
    )
    assert d["SKF K_Z"] == pytest.approx(d["SKF R1"] / 0.2 * (ratio - 1.0), rel=1e-3)
    assert d["SKF K_Z"] < 0.0 and abs(d["SKF K_Z"]) < 1e-2 * t_bearing  # K_Z: < 1 % of it
    # C0 enters the DGBB contact angle alpha_F = 24.6 (Fa/C0)^0.24: a larger C0 lowers it and
    # raises the axial terms R2 Fa/sin(alpha_F), S2 Fa^4/sin(alpha_F); bounded by the bearing
    # torque's own +20 %
    assert 0.0 < d["bearing C0"] < 0.2 * t_bearing


def _nu(temp_k: float) -> float:
    return float(walther_kinematic_viscosity_m2_s(temp_k, _prm("walther_a"), _prm("walther_b")))


def test_viscosity_points_scale_leakage_as_laminar_flow() -> None:
    nom = _ind(None)
    new = _ind("nu(40 degC)", 1.2)
    # laminar gaps (003 eq. 3, plane Poiseuille lands): Q ~ 1/mu; at 40 degC the refitted line
    # passes through 1.2 nu40, so the pressure-driven leakage falls to 1/1.2. The Couette drag
    # of the pistons does not scale (a few % of the drain flow): 2 % band
    assert new["q_drain_mean_m3_s"] / nom["q_drain_mean_m3_s"] == pytest.approx(1 / 1.2, rel=0.02)
    assert new["torque_loss_n_m"] > nom["torque_loss_n_m"]  # viscous friction grows
    # the 100 degC point does not move the 40 degC viscosity (both lines pass through nu40:
    # exact up to round-off), so the leakage stays; what is left of it in the indicators is
    # that round-off carried through the step-size control, which can take another step
    # sequence within the solver's error control (rtol 1e-4; 2e-6 measured with the
    # flow-referred chamber scale of rtf5, under 1e-6 before it)
    _, v100 = U.perturbed_pump(load_pump("eha-mbd7"), U.constant("nu(100 degC)"), 1.2)
    nu40 = float(walther_kinematic_viscosity_m2_s(313.15, v100["walther_a"], v100["walther_b"]))
    assert nu40 == pytest.approx(_nu(313.15), rel=1e-12)
    same = _ind("nu(100 degC)", 1.2)
    for k in _LEAK:
        assert same[k] == pytest.approx(nom[k], rel=1e-4)
    # at 77 degC it does, by the ratio of the two Walther lines there
    hot, hot_new = _ind(None, temp_k=_T77_K), _ind("nu(100 degC)", 1.2, temp_k=_T77_K)
    _, vals = U.perturbed_pump(load_pump("eha-mbd7"), U.constant("nu(100 degC)"), 1.2)
    nu_new = float(walther_kinematic_viscosity_m2_s(_T77_K, vals["walther_a"], vals["walther_b"]))
    expected = _nu(_T77_K) / nu_new
    assert 0.8 < expected < 0.9  # +20 % at 100 degC is about +14 % at 77 degC
    got = hot_new["q_drain_mean_m3_s"] / hot["q_drain_mean_m3_s"]
    assert got == pytest.approx(expected, rel=0.02)


@pytest.mark.parametrize(("name", "factor"), [("ecc. at rest", 1.2), ("ecc. maximum", 0.8)])
def test_eccentricity_law_scales_worn_piston_signature(name: str, factor: float) -> None:
    nom, nom_w = _ind(None), _ind(None, worn=True)
    new, new_w = _ind(name, factor), _ind(name, factor, worn=True)
    sig = (new_w["q_drain_mean_m3_s"] - new["q_drain_mean_m3_s"]) / (
        nom_w["q_drain_mean_m3_s"] - nom["q_drain_mean_m3_s"]
    )
    # the worn-minus-healthy drain flow is (G(60 um) - G(12 um)) dp with the gap conductance
    # G ~ (1 + 1.5 e^2) (003 eq. 3); the ports load fixes dp, so the signature scales with the
    # eccentricity factor at the run's speed; the piston's Couette drag flow does not scale
    # with it (measured: the signature moves 2.2-2.4 % less than the factor; band 5 %)
    pump = load_pump("eha-mbd7")
    om = nom["speed_mean_rad_s"]
    m, r = pump.geometry.piston_mass_kg, pump.geometry.pitch_radius_m
    lk = pump.leakage
    f_ref = m * r * lk.eccentricity_reference_speed_rad_s**2
    e0 = piston_eccentricity_ratio(om, m, r, lk.piston_eccentricity_ratio[0],
                                   lk.eccentricity_max_ratio, f_ref)  # fmt: skip
    rest = lk.piston_eccentricity_ratio[0] * (factor if name == "ecc. at rest" else 1.0)
    emax = lk.eccentricity_max_ratio * (factor if name == "ecc. maximum" else 1.0)
    e1 = piston_eccentricity_ratio(om, m, r, rest, emax, f_ref)
    expected = (1.0 + 1.5 * e1 * e1) / (1.0 + 1.5 * e0 * e0)
    assert abs(expected - 1.0) > 0.01  # the law matters at 10366 rpm
    assert sig - 1.0 == pytest.approx(expected - 1.0, rel=0.05)


def test_unverified_bearing_types_are_unused_by_shipped_sets() -> None:
    # the angular-contact and tapered-roller constants cannot move a shipped indicator: no
    # shipped parameter set uses those types (a set that does must add them to the table)
    kinds = {BEARINGS[load_pump(i).bearings.type].kind for i in builtin_sets()}
    assert kinds == {"deep-groove-ball"}
    assert all(math.isfinite(c.uncertainty) and c.uncertainty > 0 for c in U.CONSTANTS)
