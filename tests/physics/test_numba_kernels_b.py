"""Every kernel of barrel.py, bearings.py and components.py compiles with numba.njit and agrees
with its NumPy evaluation for float64 scalar inputs (docs/physics_api.md)."""

from __future__ import annotations

import inspect
from collections.abc import Callable
from types import ModuleType
from typing import Any

import numba
import numpy as np
import pytest

from pumpfdi.physics import barrel, bearings, components

MODULES: tuple[ModuleType, ...] = (barrel, bearings, components)

# One representative float64 value per argument name (SI), chosen inside the interesting
# branch of each law (valve in its opening band, ports partly over a slot, Fa > 0 ...).
SAMPLE: dict[str, Any] = {
    # barrel
    "p_kidney_pa": 210e5, "p_drain_pa": 3e5, "sector_angle_rad": 2.1, "r1_m": 0.010,
    "r2_m": 0.012, "r3_m": 0.016, "r4_m": 0.018, "port_angle_rad": 2.5,
    "port_width_rad": 0.36, "slot_centre_rad": 1.5707963267948966, "slot_angle_rad": 2.2,
    "p0_pa": 3e5, "p1_pa": 250e5, "p2_pa": 50e5, "hole_area_m2": 20e-6,
    "barrel_angle_rad": 0.21, "n_pistons": 7, "p_chamber_pa": 180e5, "piston_area_m2": 1e-4,
    "viscosity_pa_s": 0.012, "film_height_m": 14e-6, "r_inner_m": 0.010, "r_outer_m": 0.012,
    # bearings
    "shaft_speed_rad_s": -523.6, "kinematic_viscosity_m2_s": 30e-6, "mean_diameter_m": 0.0335,
    "speed_smoothing_rad_s": 1.0, "bore_m": 0.020, "outer_diameter_m": 0.047, "k_rs": 3e-8,
    "k_z": 3.1, "mu_bl": 0.15, "mu_ehl": 0.04, "radial_load_n": 2000.0, "axial_load_n": -500.0,
    "static_load_rating_n": 6550.0, "axial_load_factor": 1.6, "r1": 4e-7, "r2": 1.7,
    "r3": 1.9e-12, "s1": 3.2e-3, "s2": 30.0, "s3": 1.9e-12, "rolling_torque_n_m": 0.03,
    "sliding_variable_n_m": 0.6, "piston_thrust_n": 4.2e3, "piston_thrust_x_n": -1.1e3,
    "piston_thrust_y_n": 2.6e3, "tilt_angle_rad": 0.218, "pitch_radius_m": 0.01465,
    "bearing_span_m": 0.025, "load_offset_m": 0.010, "force_x_n": 120.0, "force_y_n": -830.0,
    "moment_x_n_m": 14.0, "moment_y_n_m": -9.5,
    # components
    "p_pa": 100e5, "precharge_pressure_pa": 50e5, "gas_volume_m3": 0.5e-3,
    "polytropic_index": 1.3, "smoothing_pa": 1e4, "fluid_volume_m3": 0.2e-3, "dp_pa": 1.2e5,
    "cracking_pressure_pa": 0.5e5, "full_open_pressure_pa": 2.5e5, "p_tank_pa": 5e5,
    "set_pressure_pa": 90e5, "opening": 0.3, "opening_target": 0.8, "time_constant_s": 4e-3,
    "full_open_area_m2": 5e-6, "leak_area_m2": 0.2e-6,
}  # fmt: skip

KERNELS: list[tuple[str, Callable[..., Any]]] = [
    (f"{m.__name__.rsplit('.', 1)[1]}.{k.__name__}", k) for m in MODULES for k in m.KERNELS
]


@pytest.mark.parametrize("module", MODULES, ids=lambda m: m.__name__)
def test_kernels_are_public_functions_of_their_module(module: ModuleType) -> None:
    assert module.KERNELS, f"{module.__name__} lists no kernels"
    for k in module.KERNELS:
        assert inspect.isfunction(k) and not k.__name__.startswith("_")
        assert getattr(module, k.__name__) is k and k.__name__ in module.__all__


@pytest.mark.parametrize("name,kernel", KERNELS, ids=[n for n, _ in KERNELS])
def test_kernel_compiles_and_matches_numpy(name: str, kernel: Callable[..., Any]) -> None:
    params = inspect.signature(kernel).parameters
    assert all(p.default is inspect.Parameter.empty for p in params.values()), name
    args = [SAMPLE[p] for p in params]
    expected = kernel(*args)
    got = numba.njit(kernel)(*args)
    exp_t = expected if isinstance(expected, tuple) else (expected,)
    got_t = got if isinstance(got, tuple) else (got,)
    assert len(got_t) == len(exp_t)
    for e, g in zip(exp_t, got_t, strict=True):
        assert np.isfinite(e), f"{name}: sample point gives a non-finite value"
        # Same arithmetic in both paths; numba may fuse or reorder operations (ulp level).
        assert float(g) == pytest.approx(float(e), rel=1e-12, abs=1e-300)
