"""Fluid properties: Walther viscosity, density, bulk modulus with entrained air."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from pumpfdi.errors import ConfigError
from pumpfdi.physics import fluid as fl
from pumpfdi.units import to_si

T40 = float(to_si(40.0, "degC"))
T100 = float(to_si(100.0, "degC"))


@pytest.mark.parametrize(
    ("name", "nu40_cst", "nu100_cst"),
    # spec minima the fits go through (fluid.py provenance: MIL-PRF-83282D, MIL-PRF-5606H)
    [("MIL-PRF-83282", 14.0, 3.45), ("MIL-PRF-5606", 13.2, 4.90)],
)
def test_walther_fit_reproduces_spec_points(name: str, nu40_cst: float, nu100_cst: float) -> None:
    nu = fl.kinematic_viscosity_m2_s([T40, T100], name)
    # a two-point fit passes through both points: float round-off only -> 1e-10
    np.testing.assert_allclose(nu * 1e6, [nu40_cst, nu100_cst], rtol=1e-10)


def test_83282_cold_extrapolation_near_spec_maximum() -> None:
    # MIL-PRF-83282D: <= 2200 mm2/s at -40 degC; a 40/100 degC Walther line is known to land
    # near it (fluid.py provenance: 2530, +15 %) -> accept 0.9..1.25 x 2200
    nu = float(fl.kinematic_viscosity_m2_s(float(to_si(-40.0, "degC")), "MIL-PRF-83282"))
    assert 0.9 * 2200 < nu * 1e6 < 1.25 * 2200


def test_viscosity_falls_with_temperature_and_range_is_enforced() -> None:
    for name in fl.fluid_methods():
        lo, hi = fl.FLUIDS[name].temp_range_k
        nu = fl.kinematic_viscosity_m2_s(np.linspace(lo, hi, 50), name)
        assert np.all(np.diff(nu) < 0.0)
        with pytest.raises(ConfigError, match="temp_k"):
            fl.kinematic_viscosity_m2_s(hi + 1.0, name)
    with pytest.raises(ConfigError, match="fluid"):
        fl.kinematic_viscosity_m2_s(T40, "skydrol")


def test_dynamic_viscosity_is_nu_times_rho() -> None:
    p = fl.FLUIDS["MIL-PRF-83282"]
    nu = float(fl.kinematic_viscosity_m2_s(T40, "MIL-PRF-83282"))
    # at T_ref and atmospheric pressure the density is the reference density (definition)
    eta = float(fl.dynamic_viscosity_pa_s(T40, "MIL-PRF-83282"))
    assert eta == pytest.approx(nu * p.density_ref_kg_m3, rel=1e-12)


def _rho(p_pa: float, t_k: float) -> float:
    f = fl.FLUIDS["MIL-PRF-83282"]
    return float(
        fl.density_kg_m3(
            p_pa,
            t_k,
            f.density_ref_kg_m3,
            101325.0,
            f.temp_ref_k,
            f.thermal_expansion_1_k,
            f.bulk_modulus_ref_pa,
            f.bulk_modulus_slope,
            f.bulk_modulus_temp_coeff_1_k,
        )
    )


def test_density_consistent_with_tangent_bulk_modulus() -> None:
    f = fl.FLUIDS["MIL-PRF-83282"]
    # K = rho dp/drho by central differences (step 1e4 Pa: truncation ~1e-10 relative)
    for p in (1e6, 10e6, 35e6):
        h = 1e4
        k_num = _rho(p, T40) * 2 * h / (_rho(p + h, T40) - _rho(p - h, T40))
        k = float(
            fl.liquid_bulk_modulus_pa(
                p,
                T40,
                f.bulk_modulus_ref_pa,
                f.bulk_modulus_slope,
                f.bulk_modulus_temp_coeff_1_k,
                f.temp_ref_k,
            )
        )
        assert k_num == pytest.approx(k, rel=1e-6)


def test_density_hand_values() -> None:
    f = fl.FLUIDS["MIL-PRF-83282"]
    rho0 = f.density_ref_kg_m3
    # hand: ((1.4e9 + 8*35e6)/(1.4e9 + 8*101325))^(1/8) = 1.199306^(1/8) = 1.02298 -> 1e-5
    assert _rho(35e6, T40) / rho0 == pytest.approx(1.02298, rel=1e-5)
    # hand: exp(-7.5e-4 * 60) = 0.95600 at 100 degC, atmospheric -> 1e-5
    assert _rho(101325.0, T100) / rho0 == pytest.approx(0.95600, rel=1e-5)


def test_effective_bulk_modulus_limits_and_hand_value() -> None:
    k_l = 1.5e9
    # air fraction -> 0 gives the liquid modulus exactly (brief; algebra)
    for p in (1e5, 5e6, 35e6):
        assert float(fl.effective_bulk_modulus_pa(p, k_l, 0.0, 1e5, 1.2)) == pytest.approx(
            k_l, rel=1e-14
        )
        # tiny air fraction: continuous approach to the liquid value
        k_small = float(fl.effective_bulk_modulus_pa(p, k_l, 1e-12, 1e5, 1.2))
        assert k_small == pytest.approx(k_l, rel=1e-4)
    # pure gas: K = n p (polytropic gas modulus); the 1 kPa smooth pressure floor shifts p by
    # about (1e3)^2/(4 p) = 0.125 Pa at 2 MPa -> 1e-7 relative
    assert float(fl.effective_bulk_modulus_pa(2e6, k_l, 1.0, 1e5, 1.4)) == pytest.approx(
        1.4 * 2e6, rel=1e-7
    )
    # hand: 1 % air at 1 bar, isothermal: 1/(0.99/1.5e9 + 0.01/1e5) = 9.9340e6 Pa (5 digits)
    k = float(fl.effective_bulk_modulus_pa(1e5, k_l, 0.01, 1e5, 1.0))
    assert k == pytest.approx(9.9340e6, rel=1e-4)


@given(
    p=st.floats(2e5, 40e6),
    x1=st.floats(0.0, 0.2),
    dx=st.floats(1e-4, 0.1),
    n=st.floats(1.0, 1.4),
)
def test_effective_bulk_modulus_falls_with_air_and_stays_below_liquid(
    p: float, x1: float, dx: float, n: float
) -> None:
    k_l = 1.4e9
    k1 = float(fl.effective_bulk_modulus_pa(p, k_l, x1, 1e5, n))
    k2 = float(fl.effective_bulk_modulus_pa(p, k_l, x1 + dx, 1e5, n))
    assert k2 < k1 <= k_l * (1 + 1e-12)
    # more pressure compresses the air: stiffer mixture
    assert float(fl.effective_bulk_modulus_pa(1.5 * p, k_l, x1 + dx, 1e5, n)) > k2


def test_barus_factor() -> None:
    # exp(1.5e-8 * 35e6) = exp(0.525) = 1.69046 (hand) -> 1e-5
    assert float(fl.barus_viscosity_factor(35e6, 1.5e-8)) == pytest.approx(1.69046, rel=1e-5)


def test_registry_entries_complete() -> None:
    # STYLE.md 4: every registry entry loads and carries provenance for its coefficients
    for name in fl.fluid_methods():
        f = fl.fluid_properties(name)
        assert f.name == name
        for key in ("walther_a", "density_ref_kg_m3", "bulk_modulus_ref_pa"):
            assert f.provenance[key]
    with pytest.raises(ConfigError):
        fl.fit_walther(1e-6, 300.0, 5e-6, 350.0)


def test_density_ratio_is_the_integral_of_the_tangent_modulus():
    # d ln(rho) / dp = 1 / K(p): the ratio kernel differentiated numerically equals the inverse
    # tangent modulus (central difference, truncation ~ (dp / K)^2 -> rel 1e-9 allowed)
    from pumpfdi.physics.fluid import liquid_density_ratio, tangent_bulk_modulus_pa

    for p in (1e5, 5e6, 3e7):
        dp = 1e3
        up = liquid_density_ratio(p + dp, 101325.0, 1.3e9, 8.0)
        dn = liquid_density_ratio(p - dp, 101325.0, 1.3e9, 8.0)
        dlnrho = (np.log(up) - np.log(dn)) / (2 * dp)
        assert dlnrho == pytest.approx(1.0 / tangent_bulk_modulus_pa(p, 1.3e9, 8.0), rel=1e-9)
    # and it is 1 at the reference pressure exactly
    assert liquid_density_ratio(101325.0, 101325.0, 1.3e9, 8.0) == 1.0
