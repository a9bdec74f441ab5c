"""Sweep designs as data, their cases, and the content address of every case.

A sweep (issue 4, ``003_d91e7a90c08e2f43.txt`` sec. 1.2: simulate each fault as a parameter
drift over a grid of severities and test conditions) is the product

    fault modes (single, optionally pairs) x severities x operating conditions x noise seeds

under one named test profile. Severity 0 of every fault is the same simulation as the healthy
pump, so it is not repeated per fault: each condition x seed has one ``nominal`` case, and the
faulted cases take the severities above 0.

A design is a TOML file (or the CLI options that build one)::

    [sweep]
    pump = "eha-mbd7"              # built-in id or parameter-set .toml
    profile = "preflight"          # profile id or .toml file
    faults = ["piston_bore_wear"]  # default: every fault of the faults folder
    severities = [0.5, 1.0]        # [-]; 0 is the nominal case
    pairs = false                  # also every pair of two different faults
    pair_severities = [1.0]        # [-], both faults of a pair at the same severity
    pair_mixed_severities = [[0.25, 0.75]]  # [-] further pairs (first, second), one per
                                   # condition, the entries taking turns over the conditions
    seeds = 3                      # noise seeds 0..2 (or a list of seeds)
    nominal_seeds = 10             # seeds of the healthy cases (default: the same as seeds)
    calibration_healthy = 300      # healthy runs at conditions drawn between the grid's levels
    calibration_faulty = 300       # faulty runs (single faults and pairs) drawn the same way
    features = ["diagnosis"]       # per-case feature blocks computed by hooks (see below)
    sample_rate_hz = 20000.0
    sensors = "typical"            # typical | ideal
    rtol = 1e-4

    [conditions]                   # a grid (Cartesian product); every key optional
    speed_scale = [1.0, 0.75]      # [-] multiplies the profile's speed (knots kept)
    temp_degc = [40.0]             # fluid temperature
    orifice_area_mm2 = [1.5]       # load orifice (sets the pressure of orifice profiles)
    p_a_bar = [153.0]              # port A pressure of ports-load profiles

    [scopes]                       # optional: scope variants of a fault, rotated over cases
    piston_bore_wear = [{piston = 0}, {piston = 3}]

    [sensors.p_acc_pa]             # optional: this fleet's transducer on a channel, over the
    noise_std = 4e4                # sweep.sensors set (fields of analysis.sensors.SensorSpec,
    resolution = 610.35            # the channel's SI unit)

``nominal_seeds`` gives the healthy pump more noise seeds than the faults (a false-alarm
threshold needs many healthy runs). ``calibration_healthy = N`` adds N healthy runs at
conditions drawn uniformly inside the grid's box (every condition key with more than one level;
fixed draw, seeds from :data:`CALIBRATION_SEED0`, condition ids ``k0``, ``k1``, ...): runs
*between* the grid points, as a diagnosed pump's are, on which a detector's false-alarm
threshold can be calibrated without the grid's structure (the diagnosis layer does).
``calibration_faulty = N`` adds N faulty runs drawn the same way (condition ids ``kf0``, ...,
seeds from :data:`CALIBRATION_FAULTY_SEED0`): half single faults, half pairs, each fault at a
severity drawn uniformly between the design's smallest severity and 1 and in a scope variant
drawn from ``[scopes]``: known faults as a diagnosed pump has them, between the grid's
severities and conditions, on which a novelty threshold can be calibrated.
``[sensors]`` sets single channels' transducers (noise, resolution, bias, own sample rate)
over the named set, for a library that must match a fleet's logs: the diagnosis's thresholds
are its library's healthy scatter, hence its sensors' (docs/diagnosis.md, "The library's
sensors"). ``[scopes]`` lists scope variants of a fault (which piston
wears, which valve leaks); case ``j`` of that fault within a condition (counting seeds and
severities) takes variant ``(condition index + j) % n``, so every variant meets every severity
across the conditions. ``features`` names per-case feature blocks: functions of the Run and the
healthy ParameterSet returning ``{column: value}``, passed to :func:`.build.build_library` as
``feature_hooks`` by a higher layer (the diagnosis layer adds its condition estimates and EKF
health estimates this way; signatures never imports it).

Condition keys take an SI suffix or an edge unit converted through :mod:`pumpfdi.units`; a case
stores them in SI. The content address (:func:`case_key`) is a SHA-256 of the parameter hashes
(healthy and drifted), the fault records and drift definitions, the operating condition, the
seed, the profile content, the simulation settings and the code version (pumpfdi version and
indicator definitions version): a case whose key is already in a library is skipped.
"""

from __future__ import annotations

import functools
import hashlib
import itertools
import json
import math
import os
import tomllib
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from typing import Any, Final

from pumpfdi._version import __version__
from pumpfdi.errors import ConfigError, where
from pumpfdi.params.keys import split_edge
from pumpfdi.tomlio import read_toml
from pumpfdi.units import to_si

#: Condition keys (SI) a sweep may vary, and the simulate() keyword each one sets.
CONDITION_KEYS: Final[dict[str, str | None]] = {
    "speed_scale": None,  # scales the profile's speed (its knots or constant)
    "temp_k": "temp_k",
    "orifice_area_m2": "orifice_area_m2",
    "p_a_pa": "p_a_pa",
    "p_b_pa": "p_b_pa",
    "charge_pa": "charge_pa",
}
NOMINAL: Final = "nominal"
PAIR_SEP: Final = "__"
_SWEEP_KEYS: Final = {
    "pump",
    "profile",
    "faults",
    "severities",
    "pairs",
    "pair_severities",
    "pair_mixed_severities",
    "seeds",
    "sample_rate_hz",
    "sensors",
    "rtol",
    "vibration",
    "nominal_seeds",
    "calibration_healthy",
    "calibration_faulty",
    "features",
}
#: Condition-id prefix of the calibration (off-grid healthy) cases. [-]
CALIBRATION_PREFIX: Final = "k"
#: First noise seed of the calibration cases (above any grid seed a design uses). [-]
CALIBRATION_SEED0: Final = 1_000_000
#: Seed of the draw of the calibration conditions (fixed: the cases, hence their keys, stay). [-]
CALIBRATION_DRAW_SEED: Final = 20261218
#: Condition-id prefix of the faulty calibration cases. [-]
CALIBRATION_FAULTY_PREFIX: Final = "kf"
#: First noise seed of the faulty calibration cases. [-]
CALIBRATION_FAULTY_SEED0: Final = 2_000_000
#: Seed of the draw of the faulty calibration cases (conditions, faults, severities, scopes). [-]
CALIBRATION_FAULTY_DRAW_SEED: Final = 20261219


@dataclass(frozen=True)
class SweepDesign:
    """What a sweep simulates (all values SI; see the module docstring for the TOML form).

    Attributes
    ----------
    pump : str
        Built-in parameter-set id or path of a parameter-set TOML.
    profile : str
        Profile id or TOML path.
    faults : tuple of str
        Fault ids; empty means every fault of ``faults_dir``.
    severities : tuple of float
        Severities of single faults, each in [0, 1]; 0 maps to the nominal case. [-]
    pairs : bool
        Also simulate every unordered pair of two different faults.
    pair_severities : tuple of float
        Severities of pairs (both faults at the same value). [-]
    pair_mixed_severities : tuple of tuple of float
        Further pairs at unequal severities ``(s_first, s_second)`` (the first fault in the
        design's order): condition ``i`` of the grid takes entry ``i % len`` for every pair,
        so each entry covers an even share of the conditions at one case per pair and
        condition (a held-out pair with one small and one large fault lies between a pair's
        equal-severity cases and the single faults). [-]
    seeds : tuple of int
        Sensor-noise seeds. [-]
    conditions : tuple of dict
        Operating conditions, each a mapping of :data:`CONDITION_KEYS` to SI values. [SI]
    sample_rate_hz : float
        Output sample rate. [Hz]
    sensors : str
        Sensor set (``typical`` or ``ideal``).
    rtol : float
        Integrator relative tolerance. [-]
    faults_dir : str or None
        Fault-definition folder; ``None`` is the shipped ``faults/``.
    vibration : bool
        Add the vibroacoustic chain (``pumpfdi.vibro.add_vibration``) to every Run, so that
        the vibration indicators (and the bearing-defect faults) enter the library.
    nominal_seeds : tuple of int
        Seeds of the nominal (healthy) cases; empty means ``seeds``. [-]
    scopes : dict
        Fault id -> scope variants (tuple of dicts) rotated over that fault's cases.
    features : tuple of str
        Per-case feature blocks (computed by the ``feature_hooks`` of ``build_library``).
    calibration_healthy : int
        Healthy cases at conditions drawn between the grid's levels (:func:`calibration_cases`).
    calibration_faulty : int
        Faulty cases drawn between the grid's levels and severities
        (:func:`calibration_faulty_cases`).
    sensor_overrides : dict
        Channel -> fields of :class:`pumpfdi.analysis.sensors.SensorSpec` over the ``sensors``
        set (the design's ``[sensors]`` table; empty: the set as it is). [SI]
    """

    pump: str = "eha-mbd7"
    profile: str = "preflight"
    faults: tuple[str, ...] = ()
    severities: tuple[float, ...] = (0.5, 1.0)
    pairs: bool = False
    pair_severities: tuple[float, ...] = (1.0,)
    pair_mixed_severities: tuple[tuple[float, float], ...] = ()
    seeds: tuple[int, ...] = (0, 1, 2)
    conditions: tuple[dict[str, float], ...] = field(default_factory=lambda: ({},))
    sample_rate_hz: float = 20000.0
    sensors: str = "typical"
    rtol: float = 1e-4
    faults_dir: str | None = None
    vibration: bool = False
    nominal_seeds: tuple[int, ...] = ()
    scopes: dict[str, tuple[dict[str, int | str], ...]] = field(default_factory=dict)
    features: tuple[str, ...] = ()
    calibration_healthy: int = 0
    calibration_faulty: int = 0
    sensor_overrides: dict[str, dict[str, float]] = field(default_factory=dict)

    def __post_init__(self) -> None:
        for name in ("severities", "pair_severities"):
            for s in getattr(self, name):
                if not (isinstance(s, (int, float)) and 0.0 <= float(s) <= 1.0):
                    raise ConfigError(f"sweep.{name}: {s!r} is not a severity in [0, 1]")
        for mix in self.pair_mixed_severities:
            ok = isinstance(mix, (tuple, list)) and len(mix) == 2
            if not (ok and all(isinstance(s, (int, float)) and 0.0 < float(s) <= 1.0 for s in mix)):
                raise ConfigError(
                    f"sweep.pair_mixed_severities: {mix!r} is not a pair of severities in (0, 1]"
                )
        if self.pair_mixed_severities and not self.pairs:
            raise ConfigError("sweep.pair_mixed_severities: needs pairs = true")
        if not self.seeds:
            raise ConfigError("sweep.seeds: at least one seed is required")
        for name in ("seeds", "nominal_seeds"):
            seeds = getattr(self, name)
            if len(set(seeds)) != len(seeds):
                raise ConfigError(f"sweep.{name}: repeated seed in {list(seeds)}")
            if any(not isinstance(x, int) or isinstance(x, bool) or x < 0 for x in seeds):
                raise ConfigError(f"sweep.{name}: seeds must be integers >= 0, got {list(seeds)}")
        if len(set(self.faults)) != len(self.faults):  # would run every case twice
            raise ConfigError(f"sweep.faults: repeated fault in {list(self.faults)}")
        for fid, variants in self.scopes.items():
            if not variants or not all(isinstance(v, dict) and v for v in variants):
                raise ConfigError(f"scopes.{fid}: a non-empty list of scope tables is required")
        for name in ("calibration_healthy", "calibration_faulty"):
            c = getattr(self, name)
            if not isinstance(c, int) or isinstance(c, bool) or not 0 <= c <= MAX_SEEDS:
                raise ConfigError(f"sweep.{name}: {c!r} must be an integer in [0, {MAX_SEEDS}]")
        if self.calibration_faulty and not any(s > 0.0 for s in self.severities):
            raise ConfigError("sweep.calibration_faulty: needs a severity > 0 in sweep.severities")
        if len(set(self.features)) != len(self.features):
            raise ConfigError(f"sweep.features: repeated name in {list(self.features)}")
        if not (math.isfinite(self.sample_rate_hz) and self.sample_rate_hz > 0.0):
            raise ConfigError(f"sweep.sample_rate_hz: {self.sample_rate_hz!r} must be > 0")
        if not (math.isfinite(self.rtol) and 0.0 < self.rtol < 1.0):
            raise ConfigError(f"sweep.rtol: {self.rtol!r} must be in (0, 1)")
        if self.sensors not in ("typical", "ideal"):
            raise ConfigError(f"sweep.sensors: {self.sensors!r} is not 'typical' or 'ideal'")
        if self.sensor_overrides:
            from pumpfdi.analysis.sensors import TYPICAL, sensor_specs

            for name in self.sensor_overrides:
                if name not in TYPICAL:
                    known = ", ".join(TYPICAL)
                    raise ConfigError(f"sensors.{name}: not a measured channel (known: {known})")
            sensor_specs(list(TYPICAL), self.sensors, self.sensor_overrides)  # the fields
        if not self.conditions:
            raise ConfigError("sweep.conditions: at least one condition is required")
        for cond in self.conditions:
            for key, value in cond.items():
                if key not in CONDITION_KEYS:
                    known = ", ".join(CONDITION_KEYS)
                    raise ConfigError(f"sweep.conditions.{key}: unknown (known: {known})")
                if not (math.isfinite(value) and value > 0.0):
                    raise ConfigError(f"sweep.conditions.{key}: {value!r} must be > 0")

    def to_dict(self) -> dict[str, Any]:
        """JSON-able form (stored in the library manifest)."""
        d = asdict(self)
        for k, v in d.items():
            if isinstance(v, tuple):
                d[k] = list(v)
        d["scopes"] = {k: [dict(x) for x in v] for k, v in self.scopes.items()}
        d["pair_mixed_severities"] = [list(m) for m in self.pair_mixed_severities]
        for k in (
            "pair_mixed_severities",
            "nominal_seeds",
            "scopes",
            "features",
            "calibration_healthy",
            "calibration_faulty",
            "sensor_overrides",
        ):  # absent when unused
            if not d[k]:
                del d[k]
        return d

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> SweepDesign:
        """The design stored by :meth:`to_dict` (e.g. a library manifest's ``design``)."""
        kw = dict(data)
        for k in ("faults", "severities", "pair_severities", "seeds", "nominal_seeds",
                  "features"):  # fmt: skip
            if k in kw:
                kw[k] = tuple(kw[k])
        kw["pair_mixed_severities"] = tuple(
            (float(m[0]), float(m[1])) for m in kw.get("pair_mixed_severities", [])
        )
        kw["conditions"] = tuple(dict(c) for c in kw.get("conditions", [{}]))
        kw["scopes"] = {k: tuple(dict(x) for x in v) for k, v in kw.get("scopes", {}).items()}
        kw["sensor_overrides"] = {k: dict(v) for k, v in kw.get("sensor_overrides", {}).items()}
        return cls(**kw)

    @property
    def healthy_seeds(self) -> tuple[int, ...]:
        """Seeds of the nominal cases. [-]"""
        return self.nominal_seeds or self.seeds


@dataclass(frozen=True)
class Case:
    """One simulation of a sweep.

    Attributes
    ----------
    faults : tuple of (str, float)
        ``(fault id, severity)`` pairs; empty for the nominal case. [-]
    condition : dict
        Operating condition (keys of :data:`CONDITION_KEYS`). [SI]
    condition_id : str
        ``c0``, ``c1``, ... in design order.
    seed : int
        Sensor-noise seed. [-]
    scopes : tuple
        ``(fault id, ((key, value), ...))`` for the faults whose scope the design sets.
    """

    faults: tuple[tuple[str, float], ...]
    condition: dict[str, float]
    condition_id: str
    seed: int
    scopes: tuple[tuple[str, tuple[tuple[str, int | str], ...]], ...] = ()

    def scope_of(self, fault_id: str) -> dict[str, int | str]:
        """The scope this case sets for ``fault_id`` (empty: the fault file's own)."""
        return dict(dict(self.scopes).get(fault_id, ()))

    @property
    def fault_mode(self) -> str:
        """``nominal``, a fault id, or two ids joined by ``__`` (the partition value)."""
        return PAIR_SEP.join(f for f, _ in self.faults) if self.faults else NOMINAL


def _grid(raw: Mapping[str, Any], source: str) -> tuple[dict[str, float], ...]:
    axes: list[tuple[str, list[float]]] = []
    for key, values in raw.items():
        vals = values if isinstance(values, list) else [values]
        if not vals or not all(
            isinstance(v, (int, float)) and not isinstance(v, bool) for v in vals
        ):
            raise ConfigError(f"{where(source, 'conditions.' + key)}: a number or list of numbers")
        si, unit = split_edge(key)
        if si not in CONDITION_KEYS:
            known = ", ".join(CONDITION_KEYS)
            raise ConfigError(f"{where(source, 'conditions.' + key)}: unknown (known: {known})")
        axes.append((si, [float(to_si(float(v), unit)) if unit else float(v) for v in vals]))
    if not axes:
        return ({},)
    names = [a for a, _ in axes]
    return tuple(
        dict(zip(names, combo, strict=True)) for combo in itertools.product(*[v for _, v in axes])
    )


def parse_conditions(
    raw: Mapping[str, Any], source: str = "conditions"
) -> tuple[dict[str, float], ...]:
    """Operating conditions of a ``[conditions]`` grid (edge units converted to SI).

    Parameters
    ----------
    raw : mapping
        Key (SI suffix or edge unit, e.g. ``temp_degc``) -> value or list of values. [edge]
    source : str
        Origin for error messages.

    Returns
    -------
    tuple of dict
        The Cartesian product, each condition keyed by SI names. [SI]

    Examples
    --------
    >>> parse_conditions({"speed_scale": [1.0, 0.5], "temp_degc": 40.0})
    ({'speed_scale': 1.0, 'temp_k': 313.15}, {'speed_scale': 0.5, 'temp_k': 313.15})
    """
    return _grid(raw, source)


def load_design(path: str | Path, **overrides: Any) -> SweepDesign:
    """Read a sweep design TOML; ``overrides`` (non-``None``) replace its fields.

    Parameters
    ----------
    path : str or Path
        Design file (tables ``[sweep]`` and ``[conditions]``).
    **overrides
        Field values of :class:`SweepDesign` that win over the file's.

    Returns
    -------
    SweepDesign
        Validated design.

    Raises
    ------
    ConfigError
        Unreadable file, unknown table or key, bad value (one line naming the file and key).
    """
    p = Path(path)
    try:
        data = read_toml(p)
    except OSError as exc:
        raise ConfigError(f"{p}: cannot read sweep design ({exc.strerror or exc})") from exc
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{p}: not valid TOML ({exc})") from exc
    bad = set(data) - {"sweep", "conditions", "scopes", "sensors"}
    if bad:
        raise ConfigError(
            f"{where(p, sorted(bad)[0])}: unknown table "
            "(use [sweep], [conditions], [scopes], [sensors])"
        )
    sweep = data.get("sweep", {})
    unknown = set(sweep) - _SWEEP_KEYS
    if unknown:
        raise ConfigError(f"{where(p, 'sweep.' + sorted(unknown)[0])}: unknown key")
    kw: dict[str, Any] = {}
    try:
        for key, value in sweep.items():
            if key in ("faults", "severities", "pair_severities", "features"):
                if not isinstance(value, list):
                    raise ConfigError(f"{where(p, 'sweep.' + key)}: a list is required")
                kw[key] = tuple(value)
            elif key == "pair_mixed_severities":
                if not isinstance(value, list) or not all(isinstance(m, list) for m in value):
                    raise ConfigError(
                        f"{where(p, 'sweep.' + key)}: a list of [s_first, s_second] is required"
                    )
                kw[key] = tuple(tuple(m) for m in value)
            elif key in ("seeds", "nominal_seeds"):
                kw[key] = seed_list(value, f"{p}: sweep.{key}")
            elif key in ("sample_rate_hz", "rtol"):
                kw[key] = float(value)
            elif key in ("pairs", "vibration"):
                kw[key] = bool(value)
            elif key in ("calibration_healthy", "calibration_faulty"):
                if not isinstance(value, int) or isinstance(value, bool):
                    raise ConfigError(f"{where(p, 'sweep.' + key)}: an integer count is required")
                kw[key] = value
            else:
                kw[key] = str(value)
    except (TypeError, ValueError) as exc:
        raise ConfigError(f"{p}: sweep.{key}: {exc}") from exc
    kw["conditions"] = _grid(data.get("conditions", {}), str(p))
    scopes = data.get("scopes", {})
    if not isinstance(scopes, dict) or not all(isinstance(v, list) for v in scopes.values()):
        raise ConfigError(f"{where(p, 'scopes')}: each entry is a list of scope tables")
    kw["scopes"] = {str(k): tuple(dict(x) for x in v) for k, v in scopes.items()}
    sensors = data.get("sensors", {})
    for ch, spec in sensors.items():
        if not isinstance(spec, dict):
            raise ConfigError(f"{where(p, 'sensors.' + str(ch))}: a table of sensor fields needed")
    kw["sensor_overrides"] = {str(k): dict(v) for k, v in sensors.items()}
    kw.update({k: v for k, v in overrides.items() if v is not None})
    try:
        return SweepDesign(**kw)
    except ConfigError as exc:
        raise ConfigError(f"{p}: {exc}") from None


#: Most noise seeds one design may ask for (a count beyond it is taken for a typo). [-]
MAX_SEEDS: Final = 100_000


def seed_list(value: Any, what: str = "seeds") -> tuple[int, ...]:
    """Seeds from a count ``N`` (seeds 0..N-1) or an explicit list.

    Examples
    --------
    >>> seed_list(3), seed_list([7, 9])
    ((0, 1, 2), (7, 9))
    """
    if isinstance(value, bool):
        raise ConfigError(f"{what}: {value!r} is not a count or a list of integers")
    if isinstance(value, int):
        if value < 1:
            raise ConfigError(f"{what}: the count must be >= 1, got {value}")
        if value > MAX_SEEDS:  # a typo must not allocate gigabytes before anything runs
            raise ConfigError(f"{what}: {value} seeds is more than {MAX_SEEDS} (a typo?)")
        return tuple(range(value))
    if isinstance(value, list) and value and all(isinstance(v, int) for v in value):
        return tuple(int(v) for v in value)
    raise ConfigError(f"{what}: {value!r} is not a count or a list of integers")


def fault_ids(design: SweepDesign, known: Sequence[str]) -> tuple[str, ...]:
    """The design's fault ids, checked against the known ones (all when the design lists none)."""
    for fid in design.faults:
        if fid not in known:
            raise ConfigError(f"sweep.faults: unknown fault {fid!r} (known: {', '.join(known)})")
    return tuple(design.faults) if design.faults else tuple(sorted(known))


def cases(design: SweepDesign, known_faults: Sequence[str]) -> list[Case]:
    """Every case of a design, in a fixed order (condition, seed, fault mode, severity).

    Parameters
    ----------
    design : SweepDesign
        The sweep.
    known_faults : sequence of str
        Fault ids available in the fault folder.

    Returns
    -------
    list of Case
        Nominal cases first within each condition and seed; no duplicates.

    Examples
    --------
    >>> d = SweepDesign(faults=("fluid_aeration", "bearing_degradation"), severities=(0, 1),
    ...                 pairs=True, seeds=(0,))
    >>> [c.fault_mode for c in cases(d, ["bearing_degradation", "fluid_aeration"])]
    ['nominal', 'fluid_aeration', 'bearing_degradation', 'fluid_aeration__bearing_degradation']
    """
    ids = fault_ids(design, known_faults)
    for fid in design.scopes:
        if fid not in ids:
            raise ConfigError(f"scopes.{fid}: not a fault of this design")
    sev = sorted({float(s) for s in design.severities if s > 0.0})
    pair_sev = sorted({float(s) for s in design.pair_severities if s > 0.0})
    healthy = set(design.healthy_seeds)
    faulted = set(design.seeds)
    counter: dict[str, int] = {}

    def scoped(ci: int, fids: Sequence[str]) -> tuple[tuple[str, tuple[Any, ...]], ...]:
        out_s = []
        for fid in fids:
            variants = design.scopes.get(fid)
            if variants:
                j = counter.get(fid, 0)
                counter[fid] = j + 1
                v = variants[(ci + j) % len(variants)]
                out_s.append((fid, tuple(sorted(v.items()))))
        return tuple(out_s)

    out: list[Case] = []
    for ci, cond in enumerate(design.conditions):
        counter.clear()
        for seed in sorted(healthy | faulted, key=list(design.seeds + design.nominal_seeds).index):
            c = dict(cond)
            cid = f"c{ci}"
            if seed in healthy:
                out.append(Case((), c, cid, int(seed)))
            if seed not in faulted:
                continue
            for fid in ids:
                out.extend(Case(((fid, s),), c, cid, int(seed), scoped(ci, [fid])) for s in sev)
            if design.pairs:
                for a, b in itertools.combinations(ids, 2):
                    out.extend(
                        Case(((a, s), (b, s)), c, cid, int(seed), scoped(ci, [a, b]))
                        for s in pair_sev
                    )
                mix = design.pair_mixed_severities
                if mix:  # after the equal-severity pairs: their scopes' rotation is unchanged
                    s1, s2 = (float(x) for x in mix[ci % len(mix)])
                    out.extend(
                        Case(((a, s1), (b, s2)), c, cid, int(seed), scoped(ci, [a, b]))
                        for a, b in itertools.combinations(ids, 2)
                    )
    out.extend(calibration_cases(design))
    out.extend(calibration_faulty_cases(design, ids))
    return out


def _draw_condition(design: SweepDesign, rng: Any) -> dict[str, float]:
    """One condition drawn uniformly inside the box of the design's grid: each condition key
    between its smallest and largest level (a key with one level keeps it). [SI]"""
    keys = sorted({k for c in design.conditions for k in c})
    lo = {k: min(c[k] for c in design.conditions if k in c) for k in keys}
    hi = {k: max(c[k] for c in design.conditions if k in c) for k in keys}
    u = rng.uniform(size=len(keys))
    return {k: float(lo[k] + (hi[k] - lo[k]) * u[j]) for j, k in enumerate(keys)}


def calibration_cases(design: SweepDesign) -> list[Case]:
    """The design's healthy cases between its grid points (``calibration_healthy``).

    Each varying condition key is drawn uniformly between its smallest and largest grid level
    (a fixed draw: the same design gives the same cases and keys).

    Examples
    --------
    >>> d = SweepDesign(conditions=({"temp_k": 303.15}, {"temp_k": 353.15}),
    ...                 calibration_healthy=2)
    >>> [(c.condition_id, c.seed, 303.15 < c.condition["temp_k"] < 353.15)
    ...  for c in calibration_cases(d)]
    [('k0', 1000000, True), ('k1', 1000001, True)]
    """
    import numpy as np

    if not design.calibration_healthy:
        return []
    rng = np.random.default_rng(CALIBRATION_DRAW_SEED)
    out = []
    for i in range(design.calibration_healthy):
        cond = _draw_condition(design, rng)
        out.append(Case((), cond, f"{CALIBRATION_PREFIX}{i}", CALIBRATION_SEED0 + i))
    return out


def calibration_faulty_cases(design: SweepDesign, fault_ids: Sequence[str]) -> list[Case]:
    """The design's faulty cases between its grid points (``calibration_faulty``).

    Case ``i`` draws (one fixed draw, so the same design gives the same cases and keys) its
    condition as :func:`calibration_cases` does; a single fault or, with even odds when the
    design has pairs and two faults or more, a pair of two different faults; each fault's
    severity uniformly between the design's smallest positive severity and 1; each scoped
    fault's variant from ``design.scopes``.

    Examples
    --------
    >>> d = SweepDesign(conditions=({"temp_k": 303.15}, {"temp_k": 353.15}),
    ...                 severities=(0.2, 1.0), calibration_faulty=2)
    >>> [(c.condition_id, c.seed, c.fault_mode, 0.2 <= c.faults[0][1] <= 1.0)
    ...  for c in calibration_faulty_cases(d, ["fluid_aeration"])]
    [('kf0', 2000000, 'fluid_aeration', True), ('kf1', 2000001, 'fluid_aeration', True)]
    """
    import numpy as np

    n = design.calibration_faulty
    if not n or not fault_ids:
        return []
    s_min = min(float(s) for s in design.severities if s > 0.0)
    ids = list(fault_ids)
    pairs = list(itertools.combinations(ids, 2)) if design.pairs else []
    rng = np.random.default_rng(CALIBRATION_FAULTY_DRAW_SEED)
    out = []
    for i in range(n):
        cond = _draw_condition(design, rng)
        if pairs and rng.uniform() < 0.5:
            fids: Sequence[str] = pairs[int(rng.integers(len(pairs)))]
        else:
            fids = (ids[int(rng.integers(len(ids)))],)
        faults = tuple((f, float(rng.uniform(s_min, 1.0))) for f in fids)
        scopes = []
        for f in fids:
            variants = design.scopes.get(f)
            if variants:
                v = variants[int(rng.integers(len(variants)))]
                scopes.append((f, tuple(sorted(v.items()))))
        out.append(Case(faults, cond, f"{CALIBRATION_FAULTY_PREFIX}{i}",
                        CALIBRATION_FAULTY_SEED0 + i, tuple(scopes)))  # fmt: skip
    return out


def code_version() -> dict[str, str]:
    """The code version that enters every case key: pumpfdi and indicator definitions."""
    from pumpfdi.signatures.registry import INDICATORS_VERSION

    return {"pumpfdi": __version__, "indicators": INDICATORS_VERSION}


#: Source folders/files (relative to the package) whose code makes a case's numbers.
_RESULT_SOURCES: Final = (
    "physics",
    "prototype",
    "params",
    "faults",
    "run.py",
    "signatures/indicators.py",
    "vibro",
    "analysis",
    "signatures/registry.py",
)


def code_text(source: str) -> str:
    r"""A Python module's code without its docstrings, comments and blank lines.

    Parameters
    ----------
    source : str
        Module source.

    Returns
    -------
    str
        The source with every docstring (the first string statement of a module, class or
        function, located by :mod:`ast`) and every comment (:mod:`tokenize`) cut out, trailing
        blanks stripped and blank lines dropped: what the interpreter runs, in the file's own
        layout. Editing a docstring or a comment leaves it unchanged; editing code does not.

    Examples
    --------
    >>> a = 'def f(x):\n    "Twice x."\n    return 2 * x  # doubled\n'
    >>> b = 'def f(x):\n    "Twice x. [m]"\n\n    return 2 * x\n'
    >>> code_text(a) == code_text(b), code_text(a) == code_text(a.replace("2 *", "3 *"))
    (True, False)
    """
    import ast
    import io
    import tokenize

    lines = source.splitlines()
    cut: dict[int, list[tuple[int, int]]] = {}  # line (1-based) -> character spans to drop

    def drop(l0: int, c0: int, l1: int, c1: int) -> None:
        for ln in range(l0, l1 + 1):
            a = c0 if ln == l0 else 0
            b = c1 if ln == l1 else len(lines[ln - 1])
            cut.setdefault(ln, []).append((a, b))

    def chars(ln: int, byte_col: int) -> int:  # ast columns are UTF-8 byte offsets
        return len(lines[ln - 1].encode()[:byte_col].decode(errors="ignore"))

    docs = (ast.Module, ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef)
    for node in ast.walk(ast.parse(source)):
        body = getattr(node, "body", None) if isinstance(node, docs) else None
        first = body[0] if body else None
        if (
            isinstance(first, ast.Expr)
            and isinstance(first.value, ast.Constant)
            and isinstance(first.value.value, str)
            and first.end_lineno is not None
            and first.end_col_offset is not None
        ):
            drop(first.lineno, chars(first.lineno, first.col_offset), first.end_lineno,
                 chars(first.end_lineno, first.end_col_offset))  # fmt: skip
    for tok in tokenize.generate_tokens(io.StringIO(source).readline):
        if tok.type == tokenize.COMMENT:
            drop(tok.start[0], tok.start[1], tok.end[0], tok.end[1])
    out = []
    for ln, text in enumerate(lines, start=1):
        for a, b in sorted(cut.get(ln, ()), reverse=True):
            text = text[:a] + text[b:]
        text = text.rstrip()
        if text:
            out.append(text)
    return "\n".join(out)


def sources_digest() -> str:
    """SHA-256 (16 hex digits) of the code of the source files that make a case's numbers.

    Stored in the library manifest (not in case keys, which follow the version numbers): a
    library whose digest differs from the running code was made by other code, which
    ``signatures show`` and a resumed build point out. The digest is of :func:`code_text`, so
    a docstring or a comment edited under ``prototype/`` or ``physics/`` leaves a freshly built
    library current; a code edit does not (before 2026-12-18 it was of the files' bytes, and
    every docstring fix flagged the shipped libraries).
    """
    return _sources_digest(tuple(_RESULT_SOURCES))


@functools.lru_cache(maxsize=1)
def _sources_digest(items: tuple[str, ...]) -> str:
    # parsing the sources takes about 0.7 s: the digest is kept on disk under the files'
    # sizes and modification times, and recomputed when any of them changes
    root = Path(__file__).resolve().parents[1]
    files = []
    for item in items:
        path = root / item
        files += sorted(path.rglob("*.py")) if path.is_dir() else [path]
    files = [f for f in files if f.is_file()]
    stamp = hashlib.sha256()
    for f in files:
        st = f.stat()
        stamp.update(f"{f.relative_to(root).as_posix()}:{st.st_size}:{st.st_mtime_ns};".encode())
    from pumpfdi.resources import cache_dir

    memo = cache_dir() / "sources-digest.txt"  # "<stamp> <digest>" of the last computation
    key = stamp.hexdigest()[:24]
    try:
        got = memo.read_text(encoding="ascii").split()
        if len(got) == 2 and got[0] == key and len(got[1]) == 16:
            return got[1]
    except (OSError, UnicodeDecodeError):
        pass
    h = hashlib.sha256()
    for f in files:
        h.update(f.relative_to(root).as_posix().encode())
        h.update(code_text(f.read_text(encoding="utf-8")).encode())
    digest = h.hexdigest()[:16]
    try:  # best effort (a read-only home): the digest is then recomputed per process
        memo.parent.mkdir(parents=True, exist_ok=True)
        tmp = memo.with_suffix(f".{os.getpid()}.tmp")
        tmp.write_text(f"{key} {digest}", encoding="ascii")
        tmp.replace(memo)
    except OSError:
        pass
    return digest


def case_key(
    case: Case,
    *,
    params_hash: str,
    faulted_params_hash: str,
    fault_definitions: Sequence[Mapping[str, Any]],
    profile: Mapping[str, Any],
    design: SweepDesign,
    features: Mapping[str, str] | None = None,
) -> str:
    """Content address of one case (hex SHA-256, 24 characters).

    Parameters
    ----------
    case : Case
        The case.
    params_hash : str
        Hash of the healthy parameter set.
    faulted_params_hash : str
        Hash of the parameter set with the case's pump faults applied.
    fault_definitions : sequence of mapping
        The fault specs' contents (drift laws, scope, kind), one per fault of the case.
    profile : mapping
        ``Profile.describe()`` of the profile (its content, not only its id).
    design : SweepDesign
        Simulation settings (sample rate, sensors, rtol) are taken from it.
    features : mapping or None
        Feature block name -> version of its hook (the blocks' columns enter the row).

    Returns
    -------
    str
        24 hex digits.
    """
    payload = {
        "params_hash": params_hash,
        "faulted_params_hash": faulted_params_hash,
        "faults": [[f, float(s)] for f, s in case.faults],
        "fault_definitions": list(fault_definitions),
        "condition": dict(sorted(case.condition.items())),
        "seed": case.seed,
        "profile": {k: v for k, v in profile.items() if k != "source"},
        "settings": [design.sample_rate_hz, design.sensors, design.rtol]
        + (["vibration"] if design.vibration else []),
        "code": code_version(),
    }
    if design.sensor_overrides:  # keys of designs without it are unchanged
        payload["sensor_overrides"] = {
            k: dict(sorted(v.items())) for k, v in sorted(design.sensor_overrides.items())
        }
    if case.scopes:  # keys of designs without scopes or features are unchanged
        payload["scopes"] = [[f, dict(v)] for f, v in case.scopes]
    if features:
        payload["features"] = dict(sorted(features.items()))
    text = json.dumps(payload, sort_keys=True, default=str, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()[:24]


def scaled_profile(profile: Any, speed_scale: float) -> Any:
    """A copy of a Profile with its speed (knots or constant) multiplied by ``speed_scale``."""
    if speed_scale == 1.0:
        return profile
    knots = dict(profile.knots)
    op = dict(profile.operating_point)
    if "speed_rad_s" in knots:
        knots["speed_rad_s"] = knots["speed_rad_s"] * speed_scale
    else:
        from pumpfdi.prototype.profiles import OPERATING_DEFAULTS

        op["speed_rad_s"] = float(op.get("speed_rad_s") or OPERATING_DEFAULTS["speed_rad_s"] or 0.0)
        op["speed_rad_s"] *= speed_scale
    return replace(profile, knots=knots, operating_point=op)
