"""The calibrated parameter set: same schema, provenance saying how it was obtained.

:func:`calibrated_set` takes the fitted set of a :class:`~pumpfdi.calibration.solve.
CalibrationResult` and gives it a new id, a ``[[meta.references]]`` entry ``calibrated``
(problem, data, date) and, for every fitted parameter, the provenance
``"calibrated from <data>, <date>, residual <rms> sigma (chi2/dof <x>), <value> +- <ci>"``.
Parameters the data did not determine keep their value and provenance.
:func:`write_parameter_file` writes it with the project's writer
(:func:`pumpfdi.params.to_toml`), atomically.
"""

from __future__ import annotations

import math
import re
from datetime import UTC, datetime
from os import PathLike
from pathlib import Path
from typing import Any

import numpy as np

from pumpfdi.atomic import atomic_output
from pumpfdi.calibration.solve import CalibrationResult
from pumpfdi.errors import ConfigError
from pumpfdi.params import ParameterSet, to_toml

REFERENCE_KEY = "calibrated"


def _fmt(value: float, unit: str | None) -> str:
    from pumpfdi.units import from_si

    v = float(from_si(value, unit)) if unit else value
    return f"{v:.4g}{' ' + unit if unit else ''}"


def calibrated_set(
    result: CalibrationResult,
    *,
    new_id: str,
    data: list[str],
    problem_id: str,
    date: str | None = None,
) -> ParameterSet:
    """The calibrated :class:`ParameterSet` with its provenance.

    Parameters
    ----------
    result : CalibrationResult
        A finished calibration.
    new_id : str
        ``meta.id`` of the new set (lower case, digits, ``.`` and ``-``).
    data : list of str
        Names of the data files.
    problem_id : str
        Id of the calibration problem.
    date : str or None
        ISO date (default: today, UTC).

    Returns
    -------
    ParameterSet
        Validated; the fitted values rounded as its file holds them (12 significant digits),
        so the file reads back with the same ``params_hash``.
    """
    if not re.match(r"^[a-z0-9][a-z0-9.-]*$", new_id):
        raise ConfigError(f"--id {new_id!r}: use lower-case letters, digits, '.' and '-'")
    date = date or datetime.now(UTC).strftime("%Y-%m-%d")
    base = result.calibrated
    dump: dict[str, Any] = base.model_dump(mode="python")
    rms = float(np.sqrt(np.mean(result.whitened() ** 2))) if result.residuals else math.nan
    names = ", ".join(Path(d).name for d in data)
    residual = f"residual rms {rms:.3g} sigma (chi2/dof {result.chi2_dof:.3g})"
    refs = [r for r in dump["meta"]["references"] if r["key"] != REFERENCE_KEY]
    refs.append(
        {
            "key": REFERENCE_KEY,
            "citation": f"pumpfdi calibrate, problem {problem_id}, data {names}, {date}; "
            f"{len(result.fitted)} parameter(s) fitted, {residual}",
        }
    )
    dump["meta"]["references"] = tuple(refs)
    dump["meta"]["id"] = new_id
    dump["meta"]["description"] = (
        f"{base.meta.description} Calibrated by pumpfdi calibrate from {names} ({date})."
    )
    for est in result.parameters:  # the values as the file will hold them (12 digits)
        if est.identifiable:
            group, key = _si_path(est.label).split(".")
            dump[group][key] = _as_written(dump[group][key], key)
    prov = dict(dump["provenance"])
    level = f"{result.confidence:.0%}"
    for est in result.parameters:
        if not est.identifiable:
            continue  # held at its start value: value and provenance of the start set
        half = 0.5 * (est.ci_high - est.ci_low)
        value = f"{est.label} = {_fmt(est.estimate, est.unit)} +- {_fmt(half, est.unit)} ({level})"
        key = _si_path(est.label)
        if prov.get(key, "").startswith(REFERENCE_KEY):  # a second item of the same array
            prov[key] += f"; {value}"
        else:
            prov[key] = f"{REFERENCE_KEY} from {names}, {date}, {residual}; {value}"
    dump["provenance"] = prov
    out = ParameterSet.model_validate(dump)
    return out


def _as_written(value: Any, key: str) -> Any:
    """``value`` rounded as :func:`pumpfdi.params.to_toml` writes it and the loader reads it
    back (12 significant digits in the field's display unit), so the set and its file have the
    same ``params_hash``."""
    from pumpfdi.params import display_unit
    from pumpfdi.units import from_si, to_si

    if isinstance(value, tuple):
        return tuple(_as_written(v, key) for v in value)
    unit = display_unit(key)
    shown = float(from_si(value, unit)) if unit else float(value)
    text = float(f"{shown:.12g}")
    return float(to_si(text, unit)) if unit else text


def _si_path(label: str) -> str:
    from pumpfdi.params import split_edge

    group, _, key = label.partition(".")
    key = key.split("[")[0]
    return f"{group}.{split_edge(key)[0]}"


def write_parameter_file(pset: ParameterSet, path: str | PathLike[str]) -> Path:
    """Write ``pset`` as TOML (:func:`pumpfdi.params.to_toml`), atomically.

    Parameters
    ----------
    pset : ParameterSet
        The set.
    path : str or path
        Output ``.toml``.

    Returns
    -------
    Path
        The written file.
    """
    target = Path(path)
    with atomic_output(target) as tmp:
        tmp.write_text(to_toml(pset), encoding="utf-8")
    return target
