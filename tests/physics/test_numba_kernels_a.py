"""Every kernel of kinematics, fluid, orifices and gaps compiles with numba.njit and agrees with
its NumPy evaluation for scalar float64 inputs (docs/physics_api.md: the prototype compiles
them with ``numba.njit(cache=True)``)."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numba
import numpy as np
import pytest

from pumpfdi.physics import _smooth, fluid, gaps, kinematics, orifices

MODULES = (kinematics, fluid, orifices, gaps)

# one representative scalar point per kernel, inside each law's validity range
SAMPLES: dict[str, tuple[float, ...]] = {
    "piston_position_m": (0.7, 6.4e-3),
    "piston_velocity_m_s": (0.7, 157.0, 6.4e-3),
    "chamber_volume_m3": (0.7, 6.4e-3, 1.65e-4, 2e-6),
    "chamber_volume_rate_m3_s": (0.7, 157.0, 6.4e-3, 1.65e-4),
    "displacement_m3_rad": (7.0, 2.8e-5, 2.0e-3),
    "walther_kinematic_viscosity_m2_s": (320.0, 9.12, 3.63),
    "barus_viscosity_factor": (2e7, 1.5e-8),
    "liquid_bulk_modulus_pa": (2e7, 330.0, 1.4e9, 8.0, 6e-3, 313.15),
    "bulk_modulus_at_temperature_pa": (330.0, 1.4e9, 6e-3, 313.15),
    "tangent_bulk_modulus_pa": (2e7, 1.3e9, 8.0),
    "liquid_density_ratio": (2e7, 101325.0, 1.3e9, 8.0),
    "density_kg_m3": (2e7, 330.0, 830.0, 101325.0, 313.15, 7.5e-4, 1.4e9, 8.0, 6e-3),
    "effective_bulk_modulus_pa": (3e6, 1.5e9, 0.01, 101325.0, 1.2),
    "orifice_flow_m3_s": (1.5e-6, -3e6, 850.0, 0.7, 1e3),
    "orifice_flow_slope_m3_s_pa": (1.5e-6, -3e6, 850.0, 0.7, 1e3),
    "laminar_transition_dp_pa": (1.5e-6, 850.0, 14e-6, 12.25),
    "kidney_slot_area_m2": (0.25, 0.3, 2.8, 0.4, 2e-5, 0.2, 2e-6),
    "annular_gap_conductance_m3_s_pa": (3e-3, 12e-6, 0.4, 15e-3, 0.012),
    "annular_gap_damping_n_s_m": (3e-3, 12e-6, 0.4, 15e-3, 0.012),
    "annular_gap_leakage_m3_s": (1e7, 1.5, 3e-3, 12e-6, 0.4, 15e-3, 0.012),
    "annular_gap_friction_force_n": (1e7, 1.5, 3e-3, 12e-6, 0.4, 15e-3, 0.012),
    "annular_gap_power_loss_w": (1e7, 1.5, 3e-3, 12e-6, 0.4, 15e-3, 0.012),
    "piston_eccentricity_ratio": (1000.0, 5e-3, 12e-3, 0.1, 0.9, 50.0),
    "land_leakage_m3_s": (1e7, 14e-6, 0.012, 3.0),
    "sector_land_shape_factor": (2.5, 0.012, 0.016),
    "kidney_land_shape_factor": (2.5, 0.010, 0.012, 0.016, 0.018),
    "bridge_land_shape_factor": (0.3, 0.012, 0.016),
    "barrel_viscous_moment_n_m": (-800.0, 14e-6, 0.012, 0.010, 0.012, 0.016, 0.018),
}

KERNELS: list[tuple[str, Callable[..., Any]]] = [
    (k.__name__, k) for m in MODULES for k in m.KERNELS
]


def test_every_kernel_has_a_sample_and_is_public() -> None:
    names = [n for n, _ in KERNELS]
    assert len(names) == len(set(names)), "kernel names must be unique across modules"
    assert set(names) == set(SAMPLES)
    for m in MODULES:
        for k in m.KERNELS:
            assert getattr(m, k.__name__) is k and k.__name__ in m.__all__


@pytest.mark.parametrize(("name", "kernel"), KERNELS, ids=[n for n, _ in KERNELS])
def test_kernel_compiles_and_matches_numpy(name: str, kernel: Callable[..., Any]) -> None:
    args = SAMPLES[name]
    expected = float(kernel(*args))
    compiled = numba.njit(kernel)
    got = compiled(*args)
    assert isinstance(got, float)
    assert np.isfinite(expected)
    # same IEEE operations in both paths; libm differences allowed to a few ulp -> 1e-13
    assert got == pytest.approx(expected, rel=1e-13, abs=1e-300)


def test_smooth_helpers_callable_from_compiled_code() -> None:
    def uses_all(x: float) -> float:
        return float(
            _smooth.smooth_abs(x, 0.1)
            + _smooth.smooth_sign(x, 0.1)
            + _smooth.smooth_max(x, 0.2, 0.1)
            + _smooth.smooth_min(x, 0.2, 0.1)
            + _smooth.smooth_positive(x, 0.1)
            + _smooth.smooth_clip(x, -1.0, 1.0, 0.1)
            + _smooth.smooth_step(x, 0.1)
        )

    compiled = numba.njit(uses_all)
    for x in (-2.0, -0.05, 0.0, 0.3, 5.0):
        assert compiled(x) == pytest.approx(uses_all(x), rel=1e-13)


def test_smooth_helpers_bounds() -> None:
    # _smooth.py module docstring: exact error bounds of the regularisations (the bound is
    # attained at a = b, so allow 1e-12 of round-off)
    x = np.linspace(-3.0, 3.0, 601)
    eps = 0.05
    assert np.all(np.abs(_smooth.smooth_abs(x, eps) - np.abs(x)) <= eps)
    smax = _smooth.smooth_max(x, 0.5, eps)
    assert np.all(smax >= np.maximum(x, 0.5)) and np.all(
        smax - np.maximum(x, 0.5) <= eps / 2 + 1e-12
    )
    smin = _smooth.smooth_min(x, 0.5, eps)
    assert np.all(smin <= np.minimum(x, 0.5)) and np.all(
        np.minimum(x, 0.5) - smin <= eps / 2 + 1e-12
    )
    assert np.all(np.abs(_smooth.smooth_sign(x, eps)) < 1.0)
    np.testing.assert_array_equal(_smooth.smooth_sign(-x, eps), -_smooth.smooth_sign(x, eps))
    step = _smooth.smooth_step(x, eps)
    assert np.all((step >= 0.0) & (step <= 1.0)) and np.all(np.diff(step) >= 0.0)
