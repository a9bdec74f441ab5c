"""Sensitivity of the shipped indicators to the model's uncertain constants (issue 10, item 4).

Each constant the prototype takes from a catalogue, a specification or an assumption is listed
in :data:`CONSTANTS` with its status (``verified`` against a reachable source, or ``assumed``),
the source or reason, and a relative uncertainty. :func:`perturbed_run` simulates a pump with
one constant scaled by a factor, :func:`sensitivity_table` reduces healthy and worn-piston runs
to the relative change of the shipped indicators (``pumpfdi.signatures.indicators``) and of the
worn-piston signature (worn minus healthy indicator).

How a constant is perturbed depends on where it lives:

- ``param``: a field of the :class:`~pumpfdi.params.ParameterSet` (``with_overrides``; the
  eccentricity law's constants, the bearing ``C0``);
- ``model``: an entry of the compiled model's parameter vector that comes from a registry, not
  from the parameter set (SKF geometry constants ``R1 .. S2``, ``K_Z``, ``K_rs``, ``mu_bl``,
  ``mu_EHL``): passed to ``pumpfdi.simulate(..., model_overrides=...)``, which replaces
  the packed values after packing and records them in the Run's metadata;
- ``viscosity``: one of the two specification points through which the Walther line of the
  fluid is fitted (``physics.fluid.fit_walther``), refitted and passed as ``model`` values.

The ``model`` route is an argument of the simulation, so it works in worker pools and threads
alike (it replaced a ``with`` block that swapped ``build_arrays`` for one process).

References
----------
.. [1] SKF Group, *General Catalogue*, 6000/I EN. Gothenburg, Sweden: SKF, 2008, pp. 87-103
   (frictional moment, tables 2a/2b).
.. [2] MIL-PRF-83282D, U.S. DoD, 1997, Table I (kinematic viscosity limits).
.. [3] J.-C. Maré et al., FPMC2014, Bath, 2014, doi: 10.1115/FPMC2014-7803
   (``003_d91e7a90c08e2f43.txt`` eq. 3, sec. 2.3: eccentricity trend, no law).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any, Final

import pandas as pd

from pumpfdi.errors import ConfigError
from pumpfdi.faults import apply_faults, parse_fault_args
from pumpfdi.params import ParameterSet, load_pump
from pumpfdi.physics.fluid import fit_walther, walther_kinematic_viscosity_m2_s
from pumpfdi.prototype import layout as L
from pumpfdi.prototype import model as _model
from pumpfdi.prototype.simulate import simulate as _simulate
from pumpfdi.run import Run
from pumpfdi.signatures.indicators import indicators

__all__ = [
    "CONSTANTS",
    "SHOWN_INDICATORS",
    "UncertainConstant",
    "constant",
    "perturbed_pump",
    "perturbed_run",
    "sensitivity_table",
]

_T40_K: Final = 313.15  # 40 degC, the first specification point of the Walther fit
_T100_K: Final = 373.15  # 100 degC, the second

#: Indicators reported (the shipped library's leakage, friction and order indicators).
SHOWN_INDICATORS: Final = (
    "q_drain_mean_m3_s",
    "volumetric_efficiency",
    "decay_tau_s",
    "unload_dp_pa",
    "torque_loss_n_m",
    "mechanical_efficiency",
    "breakaway_friction_torque_n_m",
    "q_a_ripple",
    "p_a_order1_amp_pa",
)
#: Indicators whose worn-minus-healthy difference is the one-piston (bore wear) signature.
SIGNATURE_INDICATORS: Final = ("q_drain_mean_m3_s", "decay_tau_s", "p_a_order1_amp_pa")

_SKF_TRANSCRIPTION = (
    "agrees with a public transcription of SKF table 2b found in this work (a Python module "
    "'SKF friction-model constants transcribed from the published SKF tables', stored-code "
    "id 67326125502 of the search index; its repository could not be resolved, so this is "
    "one secondary source, not the catalogue page)"
)


@dataclass(frozen=True)
class UncertainConstant:
    """One uncertain constant of the prototype and how to perturb it.

    Attributes
    ----------
    name : str
        Short label (table key).
    kind : {"param", "model", "viscosity"}
        Where it lives (module docstring).
    target : str
        ParameterSet path (``param``), compiled-parameter name of ``layout.PARAM_NAMES``
        (``model``) or ``"nu40"`` / ``"nu100"`` (``viscosity``).
    status : {"verified", "assumed"}
        Checked against a reachable source, or not.
    source : str
        The source, or the reason of the assumption.
    uncertainty : float
        Relative uncertainty (half-width) of the value. [-]
    affects : str
        What it can move (``"friction"``, ``"leakage"``, ``"all"``).
    """

    name: str
    kind: str
    target: str
    status: str
    source: str
    uncertainty: float
    affects: str


#: The uncertain constants of the eha-mbd7 model (deep groove ball bearings, MIL-PRF-83282).
CONSTANTS: Final[tuple[UncertainConstant, ...]] = (
    UncertainConstant("SKF R1", "model", "bearing_r1", "verified", _SKF_TRANSCRIPTION, 0.01,
                      "friction"),
    UncertainConstant("SKF R2", "model", "bearing_r2", "verified", _SKF_TRANSCRIPTION, 0.01,
                      "friction"),
    UncertainConstant("SKF S1", "model", "bearing_s1", "verified", _SKF_TRANSCRIPTION, 0.01,
                      "friction"),
    UncertainConstant("SKF S2", "model", "bearing_s2", "verified", _SKF_TRANSCRIPTION, 0.01,
                      "friction"),
    UncertainConstant("SKF K_Z", "model", "bearing_k_z", "verified", _SKF_TRANSCRIPTION, 0.01,
                      "friction"),
    UncertainConstant(
        "SKF K_rs", "model", "bearing_k_rs", "assumed",
        "assumed: 3e-8 (catalogue: oil jet / low-level oil bath); a flooded bearing is closer "
        "to the catalogue's normal-level bath, K_rs = 0 (same transcription): factor 0-1", 1.0,
        "friction",
    ),
    UncertainConstant(
        "SKF mu_bl", "model", "bearing_mu_bl", "assumed",
        "assumed: catalogue 'about 0.15', additive dependent", 0.2, "friction",
    ),
    UncertainConstant(
        "SKF mu_EHL", "model", "bearing_mu_ehl", "verified",
        "0.04 for synthetic oil (same transcription: 0.05 mineral, 0.04 synthetic)", 0.25,
        "friction",
    ),
    UncertainConstant(
        "bearing C0", "param", "bearings.static_load_rating_n", "assumed",
        "assumed: 2.36 kN for a 6001 as recalled from the SKF catalogue, not found in a "
        "reachable source", 0.1, "friction",
    ),
    UncertainConstant(
        "nu(40 degC)", "viscosity", "nu40", "assumed",
        "assumed: MIL-PRF-83282D Table I minimum 14.0 mm2/s as commonly quoted; the table was "
        "not reachable (only the spec's section 4.4.1 page was)", 0.05, "all",
    ),
    UncertainConstant(
        "nu(100 degC)", "viscosity", "nu100", "assumed",
        "assumed: MIL-PRF-83282D Table I minimum 3.45 mm2/s as commonly quoted (not reached)",
        0.05, "all",
    ),
    UncertainConstant(
        "ecc. at rest", "param", "leakage.piston_eccentricity_ratio", "assumed",
        "assumed: 0.2, pistons rest off-centre under the side load (003 gives no value)", 0.5,
        "leakage",
    ),
    UncertainConstant(
        "ecc. maximum", "param", "leakage.eccentricity_max_ratio", "assumed",
        "assumed: 0.9, the film never closes (003 Fig. 5)", 0.1, "leakage",
    ),
    UncertainConstant(
        "ecc. half-way speed", "param", "leakage.eccentricity_reference_speed_rad_s", "assumed",
        "assumed: 10000 rpm (003 sec. 2.3 describes the trend, no value)", 0.5, "leakage",
    ),
)  # fmt: skip


def _constant(name: str) -> UncertainConstant:
    for c in CONSTANTS:
        if c.name == name:
            return c
    known = ", ".join(c.name for c in CONSTANTS)
    raise ConfigError(f"constant {name!r} is unknown (known: {known})")


def perturbed_pump(
    pump: ParameterSet, constant: UncertainConstant, factor: float
) -> tuple[ParameterSet, dict[str, float]]:
    """The pump and compiled-model values with one constant scaled.

    Parameters
    ----------
    pump : ParameterSet
        Nominal set.
    constant : UncertainConstant
        The constant.
    factor : float
        Scale factor of its value (1 = nominal). [-]

    Returns
    -------
    tuple
        ``(parameter set, {compiled name: value})``, the values for
        ``pumpfdi.simulate(..., model_overrides=...)``.

    Raises
    ------
    ConfigError
        The scaled value is outside the parameter's schema interval.
    """
    if constant.kind == "param":
        group, key = constant.target.split(".")
        value = getattr(getattr(pump, group), key)
        new: Any = (
            tuple(float(v) * factor for v in value)
            if isinstance(value, tuple)
            else float(value) * factor
        )
        return pump.with_overrides({constant.target: new}), {}
    base = _model.build_arrays(pump).prm
    if constant.kind == "model":
        return pump, {constant.target: float(base[L.PARAM_NAMES.index(constant.target)]) * factor}
    if constant.kind == "viscosity":
        a, b = base[L.PARAM_NAMES.index("walther_a")], base[L.PARAM_NAMES.index("walther_b")]
        nu40 = float(walther_kinematic_viscosity_m2_s(_T40_K, a, b))
        nu100 = float(walther_kinematic_viscosity_m2_s(_T100_K, a, b))
        if constant.target == "nu40":
            nu40 *= factor
        else:
            nu100 *= factor
        a2, b2 = fit_walther(nu40, _T40_K, nu100, _T100_K)
        return pump, {"walther_a": a2, "walther_b": b2}
    raise ConfigError(f"constant {constant.name}: unknown kind {constant.kind!r}")


def perturbed_run(
    pump: ParameterSet | str,
    constant: UncertainConstant | str | None,
    factor: float = 1.0,
    *,
    profile: str = "preflight",
    worn: bool = False,
    overrides: Mapping[str, Any] | None = None,
    **simulate_kwargs: Any,
) -> Run:
    """Simulate a pump (ideal sensors, seed 0) with one constant scaled.

    Parameters
    ----------
    pump : ParameterSet or str
        Nominal set or built-in id.
    constant : UncertainConstant, str or None
        The constant (or its name); ``None`` for the nominal model.
    factor : float
        Scale factor of the constant. [-]
    profile : str
        Test profile.
    worn : bool
        Apply ``piston_bore_wear`` at severity 1 (one worn piston).
    overrides : mapping or None
        Further ParameterSet overrides applied first (e.g. an alternative eccentricity law).
    **simulate_kwargs
        Passed to :func:`pumpfdi.simulate` (``temp_k``, ``duration_s``, ...).

    Returns
    -------
    Run
        The simulated run.
    """
    pset = load_pump(pump) if isinstance(pump, str) else pump
    if overrides:
        pset = pset.with_overrides(dict(overrides))
    values: dict[str, float] = {}
    if constant is not None:
        const = _constant(constant) if isinstance(constant, str) else constant
        pset, values = perturbed_pump(pset, const, factor)
    if worn:
        pset = apply_faults(pset, parse_fault_args(["piston_bore_wear=1"]))
    kwargs = {"sensors": "ideal", "seed": 0, **simulate_kwargs}
    return _simulate(pset, profile, model_overrides=values or None, **kwargs)


def _row(run: Run) -> dict[str, float]:
    ind = indicators(run).iloc[0]
    return {k: float(ind[k]) for k in SHOWN_INDICATORS}


def _rel(new: float, ref: float) -> float:
    if not (math.isfinite(new) and math.isfinite(ref)) or ref == 0.0:
        return math.nan
    return new / ref - 1.0


def sensitivity_table(
    pump: str = "eha-mbd7",
    variants: Sequence[tuple[str, UncertainConstant | None, float, Mapping[str, Any]]] = (),
    *,
    profile: str = "preflight",
    signature: bool = True,
    **simulate_kwargs: Any,
) -> pd.DataFrame:
    """Relative change of the shipped indicators and of the worn-piston signature per variant.

    Parameters
    ----------
    pump : str
        Built-in pump id.
    variants : sequence of (label, constant or None, factor, overrides)
        The model variants; the nominal model is always computed first as the reference.
    profile : str
        Test profile.
    signature : bool
        Also simulate the worn piston and report the signature ratio
        ``(worn - healthy)_variant / (worn - healthy)_nominal - 1``.
    **simulate_kwargs
        Passed to :func:`pumpfdi.simulate`.

    Returns
    -------
    pandas.DataFrame
        One row per variant: ``variant`` and, per indicator ``x``, ``x`` (relative change of
        the healthy indicator) and ``sig:x`` (relative change of its worn-piston signature).
    """
    kw = {"profile": profile, **simulate_kwargs}
    ref = _row(perturbed_run(pump, None, **kw))
    ref_sig = _row(perturbed_run(pump, None, worn=True, **kw)) if signature else {}
    rows = []
    for label, const, factor, over in variants:
        new = _row(perturbed_run(pump, const, factor, overrides=over, **kw))
        row: dict[str, Any] = {"variant": label}
        row.update({k: _rel(new[k], ref[k]) for k in SHOWN_INDICATORS})
        if signature:
            worn = _row(perturbed_run(pump, const, factor, overrides=over, worn=True, **kw))
            for k in SIGNATURE_INDICATORS:
                row[f"sig:{k}"] = _rel(worn[k] - new[k], ref_sig[k] - ref[k])
        rows.append(row)
    out = pd.DataFrame(rows)
    out.attrs["reference"] = ref
    out.attrs["reference_signature"] = {k: ref_sig[k] - ref[k] for k in ref_sig}
    return out


def constant(name: str) -> UncertainConstant:
    """The entry of :data:`CONSTANTS` with this name.

    Parameters
    ----------
    name : str
        Its ``name``.

    Returns
    -------
    UncertainConstant
        The entry.

    Raises
    ------
    ConfigError
        Unknown name.

    Examples
    --------
    >>> constant("SKF K_Z").status
    'verified'
    """
    return _constant(name)
