"""Labelled measured runs joining a signature library (``signatures build --from-runs``).

A test bench's or a fleet's runs with known health (a healthy pump, a pump with a worn piston
found at overhaul) are reduced by the same :func:`~pumpfdi.signatures.indicators` and feature
hooks as the simulated cases and stored as rows with ``source = "measured"`` beside them. The
labels come from a CSV file, one row per run::

    file,fault_1,severity_1,fault_2,severity_2,condition_id
    bench_001.blf,,,,,
    bench_002.blf,piston_bore_wear,0.6,,,bench-2026-11
    bench_003.parquet,distribution_plate_wear,1.0,bearing_degradation,0.5,

``file`` is relative to the runs folder; an empty ``fault_1`` (or ``healthy``) is a healthy
run; ``condition_id`` groups runs measured at one operating condition (default: each run its
own). A measured row's key is the SHA-256 of the file's bytes and its label, so adding the same
runs again changes nothing, and a compacting simulated build keeps them.

Reading a log needs the replay layer, which signatures does not import: the caller passes a
``load(path) -> Run`` function (``pumpfdi signatures build`` passes ``pumpfdi.read_log``
through ``--map``).
"""

from __future__ import annotations

import csv
import hashlib
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from pumpfdi.errors import ConfigError, InputError, PumpfdiError, one_line
from pumpfdi.signatures import library as lib_io
from pumpfdi.signatures.sweep import PAIR_SEP, SweepDesign

_COLUMNS = ("file", "fault_1", "severity_1", "fault_2", "severity_2", "condition_id")


@dataclass(frozen=True)
class Label:
    """The known health of one measured run.

    Attributes
    ----------
    file : str
        Path relative to the runs folder.
    faults : tuple of (str, float)
        ``(fault id, severity)``; empty when healthy. [-]
    condition_id : str
        Group of runs at one operating condition.
    """

    file: str
    faults: tuple[tuple[str, float], ...]
    condition_id: str


def read_labels(path: str | Path, known_faults: Mapping[str, Any]) -> list[Label]:
    """Parse and check a labels CSV (see the module docstring).

    Raises
    ------
    ConfigError
        Unreadable file, missing ``file`` column, unknown fault, bad severity (one line naming
        the file, line and column).
    """
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except OSError as exc:
        raise ConfigError(f"--labels {p}: cannot read ({exc.strerror or exc})") from exc
    reader = csv.DictReader(text.splitlines())
    if reader.fieldnames is None or "file" not in reader.fieldnames:
        raise ConfigError(f"--labels {p}: needs a header with a 'file' column ({_COLUMNS})")
    bad = set(reader.fieldnames) - set(_COLUMNS)
    if bad:
        raise ConfigError(f"--labels {p}: unknown column {sorted(bad)[0]!r} (known: {_COLUMNS})")
    out = []
    for line, row in enumerate(reader, start=2):
        file = (row.get("file") or "").strip()
        if not file:
            raise ConfigError(f"--labels {p}: line {line}: empty 'file'")
        faults = []
        for i in (1, 2):
            fid = (row.get(f"fault_{i}") or "").strip()
            if fid in ("", "healthy", "nominal"):
                continue
            if fid not in known_faults:
                raise ConfigError(
                    f"--labels {p}: line {line}: fault_{i} {fid!r} is not a known fault "
                    f"(known: {', '.join(sorted(known_faults))})"
                )
            try:
                sev = float((row.get(f"severity_{i}") or "").strip())
            except ValueError:
                raise ConfigError(
                    f"--labels {p}: line {line}: severity_{i} must be a number in [0, 1]"
                ) from None
            if not 0.0 <= sev <= 1.0:
                raise ConfigError(f"--labels {p}: line {line}: severity_{i} {sev:g} not in [0, 1]")
            faults.append((fid, sev))
        cid = (row.get("condition_id") or "").strip() or f"m:{file}"
        out.append(Label(file, tuple(faults), cid))
    if not out:
        raise ConfigError(f"--labels {p}: no runs listed")
    return out


def _key(data: bytes, label: Label) -> str:
    h = hashlib.sha256(data)
    h.update(repr((label.faults, label.condition_id)).encode())
    return "m" + h.hexdigest()[:23]


def add_measured_runs(
    runs_dir: str | Path,
    labels: str | Path,
    out: str | Path,
    load: Callable[[Path], Any],
    *,
    design: SweepDesign | None = None,
    feature_hooks: Mapping[str, Callable[[Any, Any], Mapping[str, float]]] | None = None,
) -> dict[str, Any]:
    """Measure labelled runs and add them to the library ``out`` (created when absent).

    Parameters
    ----------
    runs_dir : path
        Folder of the runs/logs named in ``labels``.
    labels : path
        Labels CSV.
    out : path
        Library folder: an existing (simulated) library, or a new one.
    load : callable
        ``load(path) -> Run``.
    design : SweepDesign or None
        For a new library: its pump and feature blocks (default ``SweepDesign()``).
    feature_hooks : mapping or None
        Feature hooks of the library's ``features`` blocks (as ``build_library``).

    Returns
    -------
    dict
        ``{"added", "skipped", "failed": [{"file", "error"}]}``.

    Raises
    ------
    InputError
        The runs folder is missing.
    """
    from pumpfdi.faults import load_faults
    from pumpfdi.signatures.build import _hooks, _manifest, _now, hook_version
    from pumpfdi.signatures.execute import load_inputs
    from pumpfdi.signatures.indicators import indicators

    folder = Path(runs_dir)
    if not folder.is_dir():
        raise InputError(f"--from-runs {folder}: no such folder")
    path = Path(out)
    if (path / lib_io.MANIFEST).is_file():
        manifest = lib_io.read_manifest(path)
        d = SweepDesign.from_dict(manifest["design"])
    else:
        d = design or SweepDesign()
        manifest = _manifest(d, 0, _now(), _hooks(d, feature_hooks))
        manifest["status"] = "measured only"
    hooks = _hooks(d, feature_hooks)
    versions = {name: hook_version(h) for name, h in hooks}
    if manifest.get("features", {}) != versions:
        raise ConfigError(
            f"--out {path}: its feature blocks {manifest.get('features')} differ from this "
            f"pumpfdi's {versions}; rebuild the library first"
        )
    pump, _, _ = load_inputs(d.to_dict())
    have = lib_io.done_keys(path) if path.is_dir() else set()
    rows, failed, skipped = [], [], 0
    records = list(manifest.get("measured_runs", []))
    for lab in read_labels(labels, load_faults(d.faults_dir)):
        file = folder / lab.file
        try:
            data = file.read_bytes()
        except OSError as exc:
            failed.append({"file": lab.file, "error": f"cannot read ({exc.strerror or exc})"})
            continue
        key = _key(data, lab)
        if key in have:
            skipped += 1
            continue
        try:
            run = load(file)
            k = run.meta.get("n_pistons", pump.geometry.n_pistons)
            disp = run.meta.get("displacement_m3_rad", pump.geometry.displacement_m3_rad)
            ind = indicators(run, n_pistons=int(k), displacement_m3_rad=float(disp)).iloc[0]
            values = {
                str(c): v for c, v in ind.to_dict().items() if c not in ("segment", "t0_s", "t1_s")
            }
            for _, hook in hooks:
                values.update(hook(run, pump))
        except PumpfdiError as exc:  # a bad run is reported, the others are added
            failed.append({"file": lab.file, "error": one_line(exc)})
            continue
        f = lab.faults
        row: dict[str, Any] = {
            "case_key": key,
            "fault_mode": PAIR_SEP.join(x for x, _ in f) if f else "nominal",
            "fault_1": f[0][0] if f else "",
            "severity_1": float(f[0][1]) if f else 0.0,
            "fault_2": f[1][0] if len(f) > 1 else "",
            "severity_2": float(f[1][1]) if len(f) > 1 else math.nan,
            "scope_1": "",
            "scope_2": "",
            "source": "measured",
            "condition_id": lab.condition_id,
            "seed": -1,
            "run_file": lab.file,
            **values,
        }
        rows.append(row)
        records.append({"file": lab.file, "case_key": key, "faults": [list(x) for x in f]})
    if rows:
        lib_io.write_part(path, rows)
    manifest["measured_runs"] = records
    manifest["updated_utc"] = _now()
    lib_io.write_json(path / lib_io.MANIFEST, manifest)
    return {"added": len(rows), "skipped": skipped, "failed": failed}
