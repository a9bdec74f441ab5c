"""Derivatives of the right-hand side with respect to named input fields (issue 10, item 3).

:func:`field_jacobian` differentiates the compiled right-hand side with respect to the fields
the model is *built from*: :class:`~pumpfdi.params.ParameterSet` fields
(``pump.leakage.piston_clearance_m[2]``), :class:`~pumpfdi.prototype.model.ModelOptions` and
:class:`~pumpfdi.prototype.model.ActuatorSpec` fields, and the constants of the fluid and
bearing-type registry entries (``fluid.walther_b``, ``bearing.k_z``). Each perturbed value is
packed again through :func:`~pumpfdi.prototype.model.build_arrays` (the one parameter table,
:data:`~pumpfdi.prototype.parameters.PARAMETERS`), so every derived slot (shape factors,
bridge length, bearing load shares, piston area and radius, the hydrostatic-force table)
follows its source. The names are the table's own source paths (its ``source`` column).

:func:`field_derivative` applies the same names, steps and rebuilds to any quantity computed
from the inputs (a leakage conductance of :func:`~pumpfdi.prototype.leakage_conductances`, a
diagnosis health equivalent). :func:`~pumpfdi.prototype.model.parameter_jacobian` is the
special case of one packed slot held against all others (what the compiled code sees,
without the derived-slot chain).
"""

from __future__ import annotations

import dataclasses
import difflib
import math
import re
import typing
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any, Final

import numpy as np

from pumpfdi.errors import ConfigError
from pumpfdi.params import ParameterSet
from pumpfdi.params.base import Interval
from pumpfdi.params.keys import split_edge
from pumpfdi.params.schema import GROUPS
from pumpfdi.physics.bearings import BEARINGS, BearingType
from pumpfdi.physics.fluid import FluidProperties, fluid_properties
from pumpfdi.prototype import layout as L
from pumpfdi.prototype.layout import CompiledModel
from pumpfdi.prototype.model import (
    _HS_INPUTS,
    ActuatorSpec,
    ModelArrays,
    ModelOptions,
    build_arrays,
    check_rel_step,
    stencil_jacobian,
)

#: Name spaces of :func:`field_jacobian` (the ``Sources`` of the parameter table).
SPACES: Final[tuple[str, ...]] = ("pump", "options", "actuator", "fluid", "bearing")
_NAME: Final = re.compile(
    r"^(?P<space>[a-z_]+)\.(?:(?P<group>[a-z_]+)\.)?(?P<key>[a-z0-9_]+)"
    r"(?:\[(?P<index>-?\d+)\])?$"
)
#: Finite-difference stencils ``(offset in steps, weight)``: central, and the second-order
#: one-sided ones used where a step to one side leaves the schema (Fornberg 1988).
_CENTRAL: Final = ((1.0, 0.5), (-1.0, -0.5))
_FORWARD: Final = ((0.0, -1.5), (1.0, 2.0), (2.0, -0.5))
_BACKWARD: Final = ((0.0, 1.5), (-1.0, -2.0), (-2.0, 0.5))
#: Slots the hydrostatic barrel-force table is computed from (``rhs.hydrostatic_table``).
_HS_SLOTS: Final = np.array(sorted(L.pidx(name) for name in _HS_INPUTS))


@dataclass(frozen=True)
class ModelInputs:
    """The objects a model is built from (the name spaces of :data:`SPACES`).

    Attributes
    ----------
    pump : ParameterSet
        Parameter set.
    options : ModelOptions
        Modelling choices.
    actuator : ActuatorSpec
        Cylinder of the ``actuator`` load.
    fluid : FluidProperties
        Fluid constants (registry entry of ``pump.fluid.name`` unless replaced).
    bearing : BearingType
        Bearing-type constants (registry entry of ``pump.bearings.type`` unless replaced).
    """

    pump: ParameterSet
    options: ModelOptions
    actuator: ActuatorSpec
    fluid: FluidProperties
    bearing: BearingType

    @classmethod
    def of(
        cls,
        pump: ParameterSet,
        options: ModelOptions | None = None,
        actuator: ActuatorSpec | None = None,
        fluid: FluidProperties | None = None,
        bearing: BearingType | None = None,
    ) -> ModelInputs:
        """The inputs with registry entries and defaults filled in."""
        fl = fluid or fluid_properties(pump.fluid.name)
        try:
            brg = bearing or BEARINGS[pump.bearings.type]
        except KeyError as exc:
            raise ConfigError(
                f"bearings.type: unknown bearing type {pump.bearings.type!r}"
            ) from exc
        return cls(pump, options or ModelOptions(), actuator or ActuatorSpec(), fl, brg)

    def arrays(self) -> ModelArrays:
        """The packed model arrays (:func:`~pumpfdi.prototype.model.build_arrays`)."""
        return build_arrays(
            self.pump, self.options, self.actuator, fluid=self.fluid, bearing=self.bearing
        )


@dataclass(frozen=True)
class _Field:
    """One resolved field name: its value, its step scale and how to set it."""

    name: str
    value: float
    scale: float
    setter: Callable[[ModelInputs, float], ModelInputs]


def field_jacobian(
    model: CompiledModel,
    t: float,
    y: np.ndarray,
    names: Sequence[str],
    pump: ParameterSet,
    options: ModelOptions | None = None,
    actuator: ActuatorSpec | None = None,
    *,
    fluid: FluidProperties | None = None,
    bearing: BearingType | None = None,
    rel_step: float = 1e-5,
    outputs: bool = False,
) -> np.ndarray | tuple[np.ndarray, np.ndarray]:
    """Derivative of the right-hand side with respect to named input fields at a state.

    Every perturbed field is packed again through ``build_arrays`` (the one parameter table),
    so a derived slot follows its source: ``pump.leakage.plate_film_m`` moves the film
    reference *and* the shortest-bridge angle, ``pump.geometry.piston_diameter_m`` the piston
    area and radius, ``pump.geometry.r2_m`` the land shape factors and the hydrostatic table.

    Parameters
    ----------
    model : CompiledModel
        The compiled model built from ``pump``, ``options``, ``actuator`` (``build_arrays(pump,
        options, actuator).compiled(pt, pv, load, drive)``); its profile, load and drive are
        kept for every variant.
    t : float
        Time (profile inputs are read there). [s]
    y : ndarray
        State (``layout.state_names``). [SI]
    names : sequence of str
        Source paths as in the parameter table: ``pump.<group>.<key>`` or
        ``pump.<group>.<key>[i]`` (SI keys of :class:`~pumpfdi.params.ParameterSet`, e.g.
        ``pump.leakage.piston_clearance_m[2]``), ``options.<field>``, ``actuator.<field>``,
        ``fluid.<field>`` (:class:`~pumpfdi.physics.fluid.FluidProperties` of the set's
        fluid) or ``bearing.<field>`` (:class:`~pumpfdi.physics.bearings.BearingType`).
    pump : ParameterSet
        The set ``model`` was built from.
    options : ModelOptions or None
        Modelling choices ``model`` was built with (defaults when ``None``).
    actuator : ActuatorSpec or None
        Cylinder ``model`` was built with (defaults when ``None``).
    fluid : FluidProperties or None
        Fluid constants (the registry entry of ``pump.fluid.name`` when ``None``).
    bearing : BearingType or None
        Bearing-type constants (the registry entry of ``pump.bearings.type`` when ``None``).
    rel_step : float
        Relative step ``h = rel_step |v|`` of a field of value ``v``; a zero field is stepped
        by ``rel_step`` times its schema upper bound (1 in its SI unit without one). [-]
    outputs : bool
        Also return the derivative of the algebraic outputs (``layout.OUT_NAMES``).

    Returns
    -------
    ndarray or tuple of ndarray
        ``df/dtheta``, shape ``(n_states, len(names))``; with ``outputs`` also
        ``dout/dtheta``, shape ``(len(OUT_NAMES), len(names))``. [state units / field unit]

    Raises
    ------
    ConfigError
        One line naming the field: an unknown name (with the nearest valid key), an edge-unit
        key, a non-numeric, integer, unset (``None``) or derived (property) field, a whole
        per-piston array without ``[i]``, an index out of range, a field that cannot be
        stepped to either side within the schema, a ``model`` not built from these inputs, or
        ``rel_step`` outside ``(0, 0.1)``.

    Notes
    -----
    Central differences ``(f(v + h) - f(v - h)) / 2h`` (truncation ``O(h^2)`` for the smooth,
    regularised laws; rounding about ``1e-16 / rel_step`` of the right-hand side), the step
    relative to the value as recommended for forward-mode differences of scaled variables
    [1]_ (``rel_step = 1e-5`` is near the optimum ``eps^(1/3)`` of central differences).
    Where one side leaves the parameter-set schema (a field at a bound, such as
    ``piston_eccentricity_ratio[i] = eccentricity_max_ratio`` or ``air_fraction = 0``), the
    second-order one-sided stencil ``(-3 f(v) + 4 f(v + h) - f(v + 2h)) / 2h`` (or its mirror)
    is used [2]_. ParameterSet fields are perturbed with
    :meth:`~pumpfdi.params.ParameterSet.with_overrides` (validated, so a step never builds a
    set the schema rejects); the others with :func:`dataclasses.replace`.

    This is the ``df/dtheta`` block of an augmented-state extended Kalman filter that
    estimates physical parameters (state ``[y, theta]``) [3]_; ``df/dy`` is the analytic
    Jacobian of :func:`pumpfdi.prototype.rhs.evaluate`.

    References
    ----------
    .. [1] J. Nocedal and S. J. Wright, *Numerical Optimization*, 2nd ed., Springer, 2006,
       sec. 8.1 (finite-difference derivative approximations, choice of the step).
    .. [2] B. Fornberg, "Generation of finite difference formulas on arbitrarily spaced
       grids", *Math. Comp.* 51(184), 699-706, 1988, doi: 10.1090/S0025-5718-1988-0935077-0.
    .. [3] D. Simon, *Optimal State Estimation*, Wiley, 2006, ch. 13 (extended Kalman filter,
       parameter estimation by state augmentation).

    Examples
    --------
    >>> import numpy as np
    >>> import pumpfdi
    >>> from pumpfdi.prototype import layout as L
    >>> from pumpfdi.prototype.model import build_arrays
    >>> pump = pumpfdi.load_pump("eha-mbd7")
    >>> pv = np.zeros((1, len(L.PROFILE_COLUMNS)))
    >>> pv[0, [L.C_SPEED, L.C_PA, L.C_PB, L.C_TEMP]] = [900.0, 100e5, 5e5, 313.15]
    >>> cm = build_arrays(pump).compiled(np.zeros(1), pv, L.LOAD_PORTS, L.DRIVE_SPEED)
    >>> y = np.zeros(L.n_states(7))
    >>> y[L.P0 : L.P0 + 7] = 100e5
    >>> y[L.P0 + 7 : L.P0 + 11] = [100e5, 5e5, 5e5, 5e5]
    >>> jac = field_jacobian(cm, 0.0, y, ["pump.leakage.piston_clearance_m[0]"], pump)
    >>> bool(jac[L.P0, 0] < 0.0)  # a wider gap drains chamber 0 faster (003 eq. 3)
    True
    """
    check_rel_step(rel_step)
    base = ModelInputs.of(pump, options, actuator, fluid, bearing)
    _check_model(model, base.arrays())
    fields = [_resolve(name, base) for name in names]
    columns = [
        _stencil(fld, base, rel_step, lambda inputs: _variant(model, inputs), model)
        for fld in fields
    ]
    jf, jo = stencil_jacobian(t, y, columns)
    return (jf, jo) if outputs else jf


def field_derivative(
    func: Callable[[ModelInputs], Any],
    names: Sequence[str],
    pump: ParameterSet,
    options: ModelOptions | None = None,
    actuator: ActuatorSpec | None = None,
    *,
    fluid: FluidProperties | None = None,
    bearing: BearingType | None = None,
    rel_step: float = 1e-5,
) -> np.ndarray:
    """Derivative of any quantity computed from the model inputs by named input fields.

    The names, the step rule and the stencils are those of :func:`field_jacobian`; ``func``
    is evaluated on the inputs with one field perturbed (a new validated parameter set, or a
    replaced dataclass). For instance the sensitivity of a leakage conductance of
    :func:`~pumpfdi.prototype.leakage_conductances` (what a diagnosis health parameter is
    mapped from) to a fault's drifted field.

    Parameters
    ----------
    func : callable
        ``ModelInputs -> float or array``; a :class:`~pumpfdi.errors.ConfigError` it raises
        at a perturbed point marks that side as outside the schema. [-]
    names : sequence of str
        Source paths (:func:`field_jacobian`).
    pump : ParameterSet
        Parameter set.
    options : ModelOptions or None
        Modelling choices (defaults when ``None``).
    actuator : ActuatorSpec or None
        Cylinder (defaults when ``None``).
    fluid : FluidProperties or None
        Fluid constants (the registry entry when ``None``).
    bearing : BearingType or None
        Bearing-type constants (the registry entry when ``None``).
    rel_step : float
        Relative step (:func:`field_jacobian`). [-]

    Returns
    -------
    ndarray
        Shape ``(*shape of func's value, len(names))``. [func unit / field unit]

    Raises
    ------
    ConfigError
        As :func:`field_jacobian`.

    Notes
    -----
    Central differences, or the second-order one-sided stencils at a schema bound, with
    ``h = rel_step |v|`` (``rel_step`` times the schema upper bound for a zero field); see
    :func:`field_jacobian` and its References.

    Examples
    --------
    >>> import pumpfdi
    >>> from pumpfdi.prototype import leakage_conductances
    >>> pump = pumpfdi.load_pump("eha-mbd7")
    >>> def gap0(inputs):
    ...     lc = leakage_conductances(inputs.pump, 313.15, options=inputs.options)
    ...     return lc.piston_gap_m3_s_pa[0]
    >>> d = field_derivative(gap0, ["pump.leakage.piston_clearance_m[0]"], pump)
    >>> h0 = pump.leakage.piston_clearance_m[0]
    >>> round(float(d[0]) * h0 / gap0(ModelInputs.of(pump)), 6)  # G ~ h^3 (003 eq. 3)
    3.0
    """
    check_rel_step(rel_step)
    base = ModelInputs.of(pump, options, actuator, fluid, bearing)
    f0 = np.asarray(func(base), dtype=np.float64)
    fields = [_resolve(name, base) for name in names]

    def evaluate(inputs: ModelInputs) -> np.ndarray:
        return np.asarray(func(inputs), dtype=np.float64)

    out = np.zeros((*f0.shape, len(fields)))
    for k, fld in enumerate(fields):
        h, stencil = _stencil(fld, base, rel_step, evaluate, f0)
        out[..., k] = sum(w * v for w, v in stencil) / h
    return out


_T = typing.TypeVar("_T")


def _stencil(
    fld: _Field,
    base: ModelInputs,
    rel_step: float,
    make: Callable[[ModelInputs], _T | None],
    at_value: _T,
) -> tuple[float, list[tuple[float, _T]]]:
    """Step and ``(weight, value)`` pairs of one field's difference (central, else one-sided
    where a side leaves the schema)."""
    h = rel_step * (abs(fld.value) if fld.value != 0.0 else fld.scale)
    variants: dict[float, _T | None] = {0.0: at_value}
    for candidate in (_CENTRAL, _FORWARD, _BACKWARD):
        if any(k in variants and variants[k] is None for k, _ in candidate):
            continue
        for k, _ in candidate:
            if k not in variants:
                try:
                    variants[k] = make(fld.setter(base, fld.value + k * h))
                except ConfigError:
                    variants[k] = None
        if all(variants[k] is not None for k, _ in candidate):
            return h, [(w, typing.cast(_T, variants[k])) for k, w in candidate]
    raise ConfigError(
        f"{fld.name}: cannot step {fld.value:g} by {h:g} to either side within the "
        f"parameter-set schema (try a smaller rel_step)"
    )


def _check_model(model: CompiledModel, arrays: ModelArrays) -> None:
    for label, a, b in (
        ("parameter vector", model.prm, arrays.prm),
        ("piston clearances", model.clr, arrays.clearance_m),
        ("piston eccentricities", model.ecc, arrays.eccentricity),
    ):
        if a.shape != b.shape or not np.array_equal(a, b):
            raise ConfigError(
                f"model: its {label} differs from build_arrays(pump, options, actuator); "
                f"pass the inputs the model was built from"
            )


def _variant(model: CompiledModel, inputs: ModelInputs) -> CompiledModel:
    """``model`` with the parameters of ``inputs`` (profile, load and drive kept)."""
    arrays = inputs.arrays()
    if all(arrays.prm[_HS_SLOTS] == model.prm[_HS_SLOTS]):  # the hydrostatic table holds
        return model._replace(prm=arrays.prm, clr=arrays.clearance_m, ecc=arrays.eccentricity)
    return arrays.compiled(model.pt, model.pv, model.load, model.drive)


def _resolve(name: str, base: ModelInputs) -> _Field:
    """Value, step scale and setter of a field name (one ConfigError line otherwise)."""
    m = _NAME.match(name)
    if m is None:
        raise ConfigError(
            f"parameter {name!r}: expected a source path such as "
            f"pump.leakage.piston_clearance_m[0], options.<field> or fluid.<field>"
        )
    space, group, key, index = m["space"], m["group"], m["key"], m["index"]
    if space not in SPACES:
        if space in GROUPS and group is None:
            raise ConfigError(
                f"parameter {name!r}: ParameterSet fields are named pump.{name} (the "
                f"parameter table's source paths)"
            )
        raise ConfigError(f"parameter {name!r}: unknown name space {space!r} ({', '.join(SPACES)})")
    if space == "pump":
        return _resolve_pump(name, base, group, key, index)
    if group is not None:
        raise ConfigError(f"parameter {name!r}: {space}.<field> has no group")
    if index is not None:
        raise ConfigError(f"parameter {name!r}: {space}.{key} is not a per-piston array")
    obj = getattr(base, space)
    known = [f.name for f in dataclasses.fields(obj)]
    if key not in known:
        raise ConfigError(f"parameter {name!r}: unknown field{_near(key, known, space)}")
    value = _number(name, getattr(obj, key))

    def setter(inputs: ModelInputs, v: float) -> ModelInputs:
        new = dataclasses.replace(getattr(inputs, space), **{key: v})
        return dataclasses.replace(inputs, **{space: new})

    return _Field(name, value, 1.0, setter)


def _resolve_pump(
    name: str, base: ModelInputs, group: str | None, key: str, index: str | None
) -> _Field:
    if group is None or group not in GROUPS:
        raise ConfigError(
            f"parameter {name!r}: expected pump.<group>.<key> with a group of {', '.join(GROUPS)}"
        )
    section = getattr(base.pump, group)
    known = list(type(section).model_fields)
    if key not in known:
        si_key, unit = split_edge(key)
        if unit is not None and si_key in known:
            raise ConfigError(
                f"parameter {name!r}: derivatives are per SI unit, name the SI key "
                f"pump.{group}.{si_key}"
            )
        if isinstance(getattr(type(section), key, None), property):
            raise ConfigError(
                f"parameter {name!r}: derived from other fields of pump.{group}; "
                f"differentiate by the fields it is computed from"
            )
        raise ConfigError(f"parameter {name!r}: unknown key{_near(key, known, f'pump.{group}')}")
    raw = getattr(section, key)
    path = f"{group}.{key}"
    if isinstance(raw, tuple):
        if index is None:
            raise ConfigError(
                f"parameter {name!r}: a per-piston array, name one item pump.{path}[i]"
            )
        i = int(index)
        if not 0 <= i < len(raw):
            raise ConfigError(f"parameter {name!r}: index {i} out of range 0..{len(raw) - 1}")
        raw = raw[i]
        path = f"{path}[{i}]"
    elif index is not None:
        raise ConfigError(f"parameter {name!r}: pump.{group}.{key} is not an array")
    value = _number(name, raw)
    bound = _upper_bound(type(section).model_fields[key].annotation, type(section), key)

    def setter(inputs: ModelInputs, v: float) -> ModelInputs:
        return dataclasses.replace(inputs, pump=inputs.pump.with_overrides({path: v}))

    return _Field(name, value, bound, setter)


def _number(name: str, raw: Any) -> float:
    if raw is None:
        raise ConfigError(f"parameter {name!r}: not set in this set (None), nothing to perturb")
    if isinstance(raw, bool) or not isinstance(raw, int | float):
        raise ConfigError(f"parameter {name!r}: not a number ({type(raw).__name__} {raw!r})")
    if isinstance(raw, int):
        raise ConfigError(f"parameter {name!r}: an integer count ({raw}), not differentiable")
    if not math.isfinite(raw):
        raise ConfigError(f"parameter {name!r}: not finite ({raw!r})")
    return float(raw)


def _upper_bound(annotation: Any, owner: Any, key: str) -> float:
    """The finite upper bound of a field's schema interval (1 when it has none). [SI]"""
    metadata = list(owner.model_fields[key].metadata)
    stack = [annotation]
    while stack:  # Interval metadata of nested Annotated types (per-piston arrays, optionals)
        tp = stack.pop()
        metadata.extend(getattr(tp, "__metadata__", ()))
        stack.extend(typing.get_args(tp))
    for meta in metadata:
        if isinstance(meta, Interval) and meta.right is not None and math.isfinite(meta.right):
            return float(meta.right)
    return 1.0


def _near(key: str, known: Sequence[str], where: str) -> str:
    near = difflib.get_close_matches(key, known, n=1)
    return f"; did you mean {where}.{near[0]}?" if near else f" of {where}"
