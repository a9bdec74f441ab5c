"""Unpack a :class:`~pumpfdi.params.ParameterSet` into the compiled model's arrays.

The model unpacks the parameter set; physics kernels never see it (STYLE.md 2). Quantities the
schema does not hold because they describe the *test set-up* (load, actuator) or a modelling
choice of the prototype (film stiffness, wall compliance, orifice laminar transition) are in
:class:`ModelOptions`, each default marked "assumed" with its reason.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, fields

import numpy as np

from pumpfdi.errors import ConfigError
from pumpfdi.params import ParameterSet
from pumpfdi.physics.bearings import BEARINGS, BearingType
from pumpfdi.physics.fluid import FluidProperties, fluid_properties
from pumpfdi.prototype import layout as L
from pumpfdi.prototype.layout import CompiledModel
from pumpfdi.prototype.parameters import PARAMETERS, Sources


@dataclass(frozen=True)
class ModelOptions:
    """Modelling choices of the prototype that are not pump parameters.

    Attributes
    ----------
    film_stiffness_n_per_m : float
        Linearised axial stiffness of the barrel/plate film about the nominal film height.
        Assumed 5e9 N/m: the hydrodynamic load support (tilt, roughness) that sets the film in
        a real pump is not modelled by ``003`` either ("considers the hydrostatic axial force
        only"); this value keeps the film within about 0.1 um of ``leakage.plate_film_m``
        under the hydrostatic/clamping imbalance, so the parameter *is* the operating film.
        [N/m]
    wall_bulk_modulus_pa : float
        Wall compliance of the power lines as an equivalent bulk modulus (series with the
        fluid). Assumed 2e10 Pa: rigid aluminium manifold and short steel tubes of an EHA
        (``003`` 3.1: "fluid and walls compliance"). [Pa]
    discharge_coefficient : float
        Orifice discharge coefficient of slots, valves and the load orifice, 0.7 (``002``
        eq. 17). [-]
    orifice_laminar_dp_pa : float
        Laminar-turbulent transition pressure of the orifice law. Assumed 1e3 Pa, the
        ``laminar_transition_dp_pa`` of a 1-20 mm2 passage at critical Reynolds 12-100. [Pa]
    accumulator_port_volume_m3 : float
        Fluid volume of the accumulator port and piping. Assumed 5e-6 m3. [m3]
    speed_smoothing_rad_s : float
        Regularisation width of friction laws through zero speed. Assumed 1 rad/s (about
        10 rpm, the low-speed limit of ``003`` 2.3). [rad/s]
    """

    film_stiffness_n_per_m: float = 5e9
    wall_bulk_modulus_pa: float = 2e10
    discharge_coefficient: float = 0.7
    orifice_laminar_dp_pa: float = 1e3
    accumulator_port_volume_m3: float = 5e-6
    speed_smoothing_rad_s: float = 1.0

    def as_dict(self) -> dict[str, float]:
        """Options as a plain dict (for Run metadata)."""
        return {f.name: float(getattr(self, f.name)) for f in fields(self)}


@dataclass(frozen=True)
class ActuatorSpec:
    """Double-acting EHA cylinder used by the ``actuator`` load.

    Defaults are assumed for a small flight-control EHA jack (balanced rod, 6 cm2 effective
    area, +-40 mm stroke, 20 kg moving mass referred to the rod).

    Attributes
    ----------
    area_a_m2, area_b_m2 : float
        Piston areas on the A and B sides. [m2]
    half_stroke_m : float
        Half the stroke; end stops at +-``half_stroke_m``. [m]
    mass_kg : float
        Moving mass. [kg]
    viscous_n_s_m : float
        Viscous friction coefficient. [N s/m]
    coulomb_n : float
        Coulomb (seal) friction force. [N]
    stop_stiffness_n_per_m : float
        End-stop contact stiffness. [N/m]
    """

    area_a_m2: float = 6e-4
    area_b_m2: float = 6e-4
    half_stroke_m: float = 0.04
    mass_kg: float = 20.0
    viscous_n_s_m: float = 2e3
    coulomb_n: float = 100.0
    stop_stiffness_n_per_m: float = 1e8


@dataclass(frozen=True)
class ModelArrays:
    """Everything the compiled right-hand side needs, as arrays."""

    n_pistons: int
    prm: np.ndarray
    clearance_m: np.ndarray
    eccentricity: np.ndarray
    displacement_m3_rad: float

    def compiled(
        self,
        pt: np.ndarray,
        pv: np.ndarray,
        load: int,
        drive: int,
        prm: np.ndarray | None = None,
    ) -> CompiledModel:
        """The model object of the compiled code for a profile, a load and a drive.

        Parameters
        ----------
        pt, pv : ndarray
            Profile knots and table (``Profile.table``). [s], [SI]
        load, drive : int
            Load and drive codes (``layout.LOAD_*``, ``layout.DRIVE_*``). [-]
        prm : ndarray or None
            A parameter vector replacing ``self.prm`` (the hydrostatic table follows it). [SI]

        Returns
        -------
        CompiledModel
            For :func:`pumpfdi.prototype.rhs.evaluate` and
            :func:`pumpfdi.prototype.integrate.integrate`.
        """
        from pumpfdi.prototype.rhs import hydrostatic_table

        p = self.prm if prm is None else np.ascontiguousarray(prm, dtype=np.float64)
        return CompiledModel(
            p,
            self.clearance_m,
            self.eccentricity,
            hydrostatic_table(p, self.n_pistons),
            np.ascontiguousarray(pt, dtype=np.float64),
            np.ascontiguousarray(pv, dtype=np.float64),
            int(load),
            int(drive),
        )


def build_arrays(
    pump: ParameterSet,
    options: ModelOptions | None = None,
    actuator: ActuatorSpec | None = None,
    *,
    fluid: FluidProperties | None = None,
    bearing: BearingType | None = None,
) -> ModelArrays:
    """Parameter vector and per-piston arrays of the model for one pump.

    Parameters
    ----------
    pump : ParameterSet
        Validated parameter set.
    options : ModelOptions or None
        Modelling choices (defaults when ``None``).
    actuator : ActuatorSpec or None
        Cylinder of the ``actuator`` load (defaults when ``None``).
    fluid : FluidProperties or None
        Fluid constants replacing the registry entry of ``pump.fluid.name`` (the ``fluid.``
        sources of the table; :func:`pumpfdi.prototype.sensitivity.field_jacobian` perturbs
        them). ``None`` reads the registry.
    bearing : BearingType or None
        Bearing-type constants replacing the registry entry of ``pump.bearings.type`` (the
        ``bearing.`` sources). ``None`` reads the registry.

    Returns
    -------
    ModelArrays
        Arrays for :func:`pumpfdi.prototype.rhs.evaluate`; the parameter vector packs the
        rows of :data:`pumpfdi.prototype.parameters.PARAMETERS` in order.
    """
    opt = options or ModelOptions()
    act = actuator or ActuatorSpec()
    brg = pump.bearings
    try:
        btype = BEARINGS[brg.type] if bearing is None else bearing
    except KeyError as exc:
        raise ConfigError(f"bearings.type: unknown bearing type {brg.type!r}") from exc
    c0 = getattr(brg, "static_load_rating_n", None) or 0.0
    if btype.kind == "deep-groove-ball" and c0 <= 0.0:
        raise ConfigError("bearings.static_load_rating_n: required for deep groove ball bearings")
    fl = fluid_properties(pump.fluid.name) if fluid is None else fluid
    src = Sources(pump, opt, act, fl, btype)
    prm = np.array([p.value(src) for p in PARAMETERS], dtype=np.float64)
    if not np.all(np.isfinite(prm)):
        bad = [name for name, v in zip(L.PARAM_NAMES, prm, strict=True) if not math.isfinite(v)]
        raise ConfigError(f"model parameters not finite: {', '.join(bad)}")
    lk = pump.leakage
    return ModelArrays(
        n_pistons=pump.geometry.n_pistons,
        prm=prm,
        clearance_m=np.asarray(lk.piston_clearance_m, dtype=np.float64),
        eccentricity=np.asarray(lk.piston_eccentricity_ratio, dtype=np.float64),
        displacement_m3_rad=pump.geometry.displacement_m3_rad,
    )


def slot_kinks_rad(pump: ParameterSet) -> np.ndarray:
    """Shaft angles in [0, 2 pi) where a kidney-slot opening has a slope discontinuity.

    For each piston ``i`` (port centre at ``theta + 2 pi i / n``) and each slot ``[s, e]`` with
    port width ``w`` and groove ``g``: the port's leading edge at ``s - g`` and ``s``, its
    trailing edge at ``s`` (fully open), the leading edge at ``e`` and the trailing edge at
    ``e`` (closed) (``pumpfdi.physics.orifices.kidney_slot_area_m2``), and the trailing edge at
    ``s - g`` (the port leaves the dead zone: a kink of the land layout,
    ``pumpfdi.physics.plate``). The integrator ends its steps on them.

    Parameters
    ----------
    pump : ParameterSet
        Parameter set.

    Returns
    -------
    ndarray
        Sorted unique angles. [rad]
    """
    g = pump.geometry
    w = g.port_width_rad
    out = []
    for s, e in ((g.slot_a_start_rad, g.slot_a_end_rad), (g.slot_b_start_rad, g.slot_b_end_rad)):
        # the groove start (s - g) is also the end of a dead zone: a port's trailing edge
        # crossing it changes the valve-plate land layout (physics.plate)
        sg = s - g.groove_angle_rad
        phis = [sg - w / 2, sg + w / 2, s - w / 2, s + w / 2, e - w / 2, e + w / 2]
        for i in range(g.n_pistons):
            out += [(p - 2 * math.pi * i / g.n_pistons) % (2 * math.pi) for p in phis]
    return np.unique(np.round(np.asarray(out), 12))


#: Per-piston parameters :func:`parameter_jacobian` accepts besides ``layout.PARAM_NAMES``
#: (``piston_clearance_m[i]``, ``piston_eccentricity_ratio[i]``, as in ``pump.leakage``).
PER_PISTON: tuple[str, ...] = ("piston_clearance_m", "piston_eccentricity_ratio")
#: Parameters the hydrostatic barrel-force table is computed from (``rhs.hydrostatic_table``).
_HS_INPUTS = frozenset(
    {"kidney_angle_rad", "hole_area_m2", "r1_m", "r2_m", "r3_m", "r4_m"}
)  # fmt: skip


def parameter_jacobian(
    model: CompiledModel,
    t: float,
    y: np.ndarray,
    names: Sequence[str],
    *,
    rel_step: float = 1e-5,
    outputs: bool = False,
) -> np.ndarray | tuple[np.ndarray, np.ndarray]:
    """Derivative of the right-hand side with respect to named parameters at a state.

    The hook of an extended Kalman filter that estimates model parameters (augmented state
    ``[y, theta]``: its state-transition Jacobian needs ``df/dy``, from
    :func:`pumpfdi.prototype.rhs.evaluate`, and ``df/dtheta``, from here).

    Parameters
    ----------
    model : CompiledModel
        The compiled model (:meth:`ModelArrays.compiled`).
    t : float
        Time (profile inputs are read there). [s]
    y : ndarray
        State (``layout.state_names``). [SI]
    names : sequence of str
        Names from ``layout.PARAM_NAMES`` (the rows of
        :data:`pumpfdi.prototype.parameters.PARAMETERS`) or ``piston_clearance_m[i]`` /
        ``piston_eccentricity_ratio[i]`` for piston ``i``.
    rel_step : float
        Relative step of the central differences; a parameter that is zero is stepped by
        ``rel_step`` in its SI unit. [-]
    outputs : bool
        Also return the derivative of the algebraic outputs (``layout.OUT_NAMES``).

    Returns
    -------
    ndarray or tuple of ndarray
        ``df/dtheta``, shape ``(n_states, len(names))``; with ``outputs`` also
        ``dout/dtheta``, shape ``(len(OUT_NAMES), len(names))``. [state units / parameter
        unit]

    Raises
    ------
    ConfigError
        An unknown name or a piston index out of range.

    Notes
    -----
    Central differences of the packed vector with relative steps: the derivative holds
    every other slot fixed, also the derived ones (``bridge_min_angle_rad`` does not follow
    ``film_reference_m``; the hydrostatic table does follow the plate radii). Truncation
    error ``O(rel_step^2)`` of the smooth (regularised) laws, rounding about
    ``1e-16 / rel_step`` of the right-hand side [1]_. This is the derivative the compiled
    code sees slot by slot; by a physical parameter (a ``ParameterSet`` field, derived slots
    following it) use :func:`pumpfdi.prototype.sensitivity.field_jacobian`, which equals the
    chain rule over these columns.

    References
    ----------
    .. [1] J. Nocedal and S. J. Wright, *Numerical Optimization*, 2nd ed., Springer, 2006,
       sec. 8.1.
    """
    check_rel_step(rel_step)
    from pumpfdi.prototype.rhs import hydrostatic_table

    n = model.clr.size
    columns = []
    for name in names:
        name, kind, slot = _parameter_slot(name, n)
        base = model.prm if kind == "prm" else model.clr if kind == "clr" else model.ecc
        v = float(base[slot])
        h = rel_step * abs(v) if v != 0.0 else rel_step
        stencil = []
        for weight, sign in ((0.5, 1.0), (-0.5, -1.0)):
            arr = base.copy()
            arr[slot] = v + sign * h
            if kind == "prm":
                hs = hydrostatic_table(arr, n) if name in _HS_INPUTS else model.hs_tab
                m = model._replace(prm=arr, hs_tab=hs)
            elif kind == "clr":
                m = model._replace(clr=arr)
            else:
                m = model._replace(ecc=arr)
            stencil.append((weight, m))
        columns.append((h, stencil))
    jf, jo = stencil_jacobian(t, y, columns)
    return (jf, jo) if outputs else jf


def check_rel_step(rel_step: float) -> None:
    """Raise :class:`~pumpfdi.errors.ConfigError` unless ``0 < rel_step < 0.1``. [-]"""
    if not (math.isfinite(rel_step) and 0.0 < rel_step < 0.1):
        raise ConfigError(f"rel_step: {rel_step!r} is not in (0, 0.1)")


def stencil_jacobian(
    t: float,
    y: np.ndarray,
    columns: Sequence[tuple[float, Sequence[tuple[float, CompiledModel]]]],
) -> tuple[np.ndarray, np.ndarray]:
    """Finite-difference columns of the right-hand side and its outputs over model variants.

    Parameters
    ----------
    t : float
        Time. [s]
    y : ndarray
        State. [SI]
    columns : sequence
        One ``(h, stencil)`` per column: the step ``h`` and ``(weight, model)`` pairs; the
        column is ``sum(weight * f(model)) / h``. [parameter unit], [-]

    Returns
    -------
    tuple of ndarray
        ``df/dtheta`` ``(n_states, n_columns)`` and ``dout/dtheta`` ``(N_OUT, n_columns)``.
        [state units / parameter unit]
    """
    from pumpfdi.prototype.rhs import evaluate

    y = np.ascontiguousarray(y, dtype=np.float64)
    ns = y.size
    jf = np.zeros((ns, len(columns)))
    jo = np.zeros((L.N_OUT, len(columns)))
    f = np.empty(ns)
    out = np.empty(L.N_OUT)
    jac = np.empty((0, 0))
    for k, (h, stencil) in enumerate(columns):
        for weight, m in stencil:
            evaluate(t, y, m, f, jac, out, False)
            jf[:, k] += weight * f
            jo[:, k] += weight * out
        jf[:, k] /= h
        jo[:, k] /= h
    return jf, jo


def _parameter_slot(name: str, n: int) -> tuple[str, str, int]:
    """``(name, array, slot)`` of a parameter name for :func:`parameter_jacobian`."""
    if name in L.PARAM_NAMES:
        return name, "prm", L.pidx(name)
    for kind, base in zip(("clr", "ecc"), PER_PISTON, strict=True):
        if name.startswith(base + "[") and name.endswith("]"):
            idx = name[len(base) + 1 : -1]
            if idx.isdigit() and int(idx) < n:
                return name, kind, int(idx)
            raise ConfigError(f"parameter {name!r}: piston index is not in 0..{n - 1}")
    raise ConfigError(
        f"parameter {name!r}: not a model parameter (layout.PARAM_NAMES, or "
        f"{PER_PISTON[0]}[i] / {PER_PISTON[1]}[i])"
    )
