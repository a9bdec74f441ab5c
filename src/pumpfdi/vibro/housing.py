"""Assumed modal sets of a box-shaped pump housing: the generator of the shipped modal files.

Neither seed gives mode shapes (``000_d20ade2252bb5709.txt`` Table 2 gives five measured
natural frequencies, sec. 4.2 a 5 % global damping). The shipped sets therefore combine those
frequencies with analytic shapes of a documented, assumed housing, written out by
:func:`write_shipped` (``python -m pumpfdi.vibro.housing``; a test checks the shipped files
are what this code writes):

* the housing is a thin-walled box ``Lx x Ly x Lz`` (shaft along ``z``, valve plate near
  ``z = 0`` in the rear cover, the mounting flange at ``z = Lz``), its mass spread uniformly
  over its surface; each face is cut into ``n x n`` radiating patches;
* five global shapes, assigned to the modes in frequency order: (1) bending in the ``xz`` plane
  and (2) in the ``yz`` plane as a cantilever from the flange (``u = s^2``, ``s = 1 - z/Lz``,
  plane sections), (3) axial motion of the cover end (``u_z = s``), (4) torsion about the shaft
  (rotation ``s``), (5) breathing of the side walls (``x`` walls out, ``y`` walls in, amplitude
  ``sin(pi z/Lz)`` along the housing and linear across each wall; zero on the shaft axis, so
  the axial loads leave it alone: a thick, valve-plate-backed cover is assumed to have no
  plate mode in the band, since a point-loaded cover drum mode gave implausible levels, over
  1000 m/s2);
* modal masses ``m_n = sum mu S |psi_n|^2`` over the patches (consistent with the shapes and
  the assumed mass), damping 5 % for every mode (``000`` sec. 4.2);
* load points on the shaft axis take the beam field there (translations and the section
  rotations), accelerometer positions are face centres.

This is a design-stage stand-in for a finite-element model of a real housing, good to the
order of magnitude of the response (docs/vibro.md: what to replace it with).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

_SHAPES = ("bending-xz", "bending-yz", "axial", "torsion", "breathing")


@dataclass(frozen=True)
class BoxHousing:
    """An assumed box housing (SI).

    Attributes
    ----------
    set_id, pump_id, description : str
        Identity of the modal set.
    lx_m, ly_m, lz_m : float
        Box dimensions. [m]
    mass_kg : float
        Housing and cover mass, spread over the surface. [kg]
    frequencies_hz : tuple of float
        Natural frequencies of the five shapes, in order. [Hz]
    damping_ratio : float
        Modal damping of every mode. [-]
    load_z_m : dict
        Role -> axial position of the load point on the shaft axis. [m]
    floor_gap_m : float
        Height of the box bottom above the reflecting floor. [m]
    n_patch : int
        Patches per face edge. [-]
    references, assumptions : tuple of str
        Written into the file's meta.
    """

    set_id: str
    pump_id: str
    description: str
    lx_m: float
    ly_m: float
    lz_m: float
    mass_kg: float
    frequencies_hz: tuple[float, ...]
    damping_ratio: float
    load_z_m: dict[str, float]
    floor_gap_m: float
    n_patch: int = 3
    references: tuple[str, ...] = ()
    assumptions: tuple[str, ...] = field(default_factory=tuple)


def _field(h: BoxHousing, xyz: np.ndarray, cover: bool) -> tuple[np.ndarray, np.ndarray]:
    """Translations (5, 3) and rotations (5, 3) of the five shapes at a point."""
    x, y, z = (float(v) for v in xyz)
    s = 1.0 - z / h.lz_m
    u = np.zeros((5, 3))
    r = np.zeros((5, 3))
    # (1) bending in xz: u_x = s^2, section rotation theta_y = du_x/dz = -2 s / Lz, u_z = -theta_y x
    th_y = -2.0 * s / h.lz_m
    u[0] = (s * s, 0.0, -th_y * x)
    r[0] = (0.0, th_y, 0.0)
    # (2) bending in yz: u_y = s^2, theta_x = -du_y/dz = 2 s / Lz, u_z = theta_x y
    th_x = 2.0 * s / h.lz_m
    u[1] = (0.0, s * s, th_x * y)
    r[1] = (th_x, 0.0, 0.0)
    # (3) axial motion of the cover end
    u[2] = (0.0, 0.0, s)
    # (4) torsion: rotation s about z
    u[3] = (-s * y, s * x, 0.0)
    r[3] = (0.0, 0.0, s)
    # (5) breathing of the side walls: x walls out, y walls in, sin(pi z / Lz) along the
    # housing, linear across each wall (zero on the shaft axis: the axial loads do not drive it)
    b = math.sin(math.pi * z / h.lz_m)
    u[4] = (2.0 * x / h.lx_m * b, -2.0 * y / h.ly_m * b, 0.0)
    _ = cover
    return u, r


def _patches(h: BoxHousing) -> list[dict[str, Any]]:
    """Face patches: name, centre, outward normal, area, on-cover flag."""
    n = h.n_patch
    half = (0.5 * h.lx_m, 0.5 * h.ly_m)
    out: list[dict[str, Any]] = []
    faces = (  # name, normal, (axis index of the two in-face coordinates), fixed coordinate
        ("xp", (1.0, 0.0, 0.0)),
        ("xm", (-1.0, 0.0, 0.0)),
        ("yp", (0.0, 1.0, 0.0)),
        ("ym", (0.0, -1.0, 0.0)),
        ("zm", (0.0, 0.0, -1.0)),  # rear cover (valve plate side)
        ("zp", (0.0, 0.0, 1.0)),  # front (mounting flange side)
    )
    lo = np.array([-half[0], -half[1], 0.0])
    hi = np.array([half[0], half[1], h.lz_m])
    for name, normal in faces:
        k = int(np.flatnonzero(np.array(normal))[0])
        free = [i for i in range(3) if i != k]
        fixed = hi[k] if normal[k] > 0 else lo[k]
        da = (hi[free[0]] - lo[free[0]]) / n
        db = (hi[free[1]] - lo[free[1]]) / n
        for i in range(n):
            for j in range(n):
                c = np.zeros(3)
                c[k] = fixed
                c[free[0]] = lo[free[0]] + (i + 0.5) * da
                c[free[1]] = lo[free[1]] + (j + 0.5) * db
                out.append(
                    {
                        "name": f"{name}{i}{j}",
                        "position": c,
                        "normal": normal,
                        "area": da * db,
                        "cover": name == "zm",
                    }
                )
    return out


def modal_document(h: BoxHousing) -> dict[str, Any]:
    """The modal-file content (a dict in the TOML layout of :mod:`.modal`)."""
    patches = _patches(h)
    total_area = sum(p["area"] for p in patches)
    mu = h.mass_kg / total_area
    masses = np.zeros(5)
    points: list[dict[str, Any]] = []
    for p in patches:
        u, _ = _field(h, p["position"], p["cover"])
        masses += mu * p["area"] * np.sum(u * u, axis=1)
    for role, z in h.load_z_m.items():
        cover = role == "valve_plate" and z <= 0.1 * h.lz_m
        u, r = _field(h, np.array([0.0, 0.0, z]), cover)
        points.append({"name": role.replace("_", ""), "role": role, "position_m": [0.0, 0.0, z],
                       "shape": u, "rotation_1_m": r})  # fmt: skip
    mid = 0.5 * h.lz_m
    sensors = (
        ("top", (0.0, 0.5 * h.ly_m, mid), "y", False),
        ("side", (0.5 * h.lx_m, 0.0, mid), "x", False),
        ("cover", (0.0, 0.0, 0.0), "z", True),
    )
    for name, xyz, axes, cover in sensors:
        u, _ = _field(h, np.array(xyz), cover)
        points.append({"name": name, "position_m": list(xyz), "shape": u, "axes": axes})
    if "bearing_near" in h.load_z_m:
        zb = h.load_z_m["bearing_near"]
        u, _ = _field(h, np.array([0.0, 0.5 * h.ly_m, zb]), False)
        points.append({"name": "brg", "position_m": [0.0, 0.5 * h.ly_m, zb], "shape": u,
                       "axes": "y"})  # fmt: skip
    for p in patches:
        u, _ = _field(h, p["position"], p["cover"])
        points.append({"name": p["name"], "position_m": list(p["position"]), "shape": u,
                       "normal": list(p["normal"]), "area_m2": p["area"]})  # fmt: skip
    modes = [
        {
            "frequency_hz": f,
            "damping_ratio": h.damping_ratio,
            "modal_mass_kg": float(m),
            "description": d,
        }
        for f, m, d in zip(h.frequencies_hz, masses, _SHAPES, strict=True)
    ]
    return {
        "meta": {
            "id": h.set_id,
            "pump_id": h.pump_id,
            "schema_version": 1,
            "description": h.description,
            "references": list(h.references),
            "assumptions": list(h.assumptions),
            "generator": "pumpfdi.vibro.housing (python -m pumpfdi.vibro.housing)",
        },
        "modes": modes,
        "points": points,
        "acoustics": {
            "air_density_kg_m3": 1.29,
            "sound_speed_m_s": 340.0,
            "floor_y_m": -(0.5 * h.ly_m + h.floor_gap_m),
            "hemisphere_radius_m": 1.0,
            "hemisphere_centre_m": [0.0, 0.5 * h.lz_m],
        },
    }


def _fmt(v: Any) -> str:
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    if isinstance(v, (float, np.floating)):
        x = float(v)
        x = 0.0 if abs(x) < 1e-12 else x
        return f"{x:.6g}" if "e" in f"{x:.6g}" or "." in f"{x:.6g}" else f"{x:.6g}.0"
    if isinstance(v, np.ndarray):
        return _fmt(v.tolist())
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_fmt(x) for x in v) + "]"
    raise TypeError(type(v))


def to_toml(doc: dict[str, Any]) -> str:
    """Write a modal document as TOML (the layout :func:`pumpfdi.vibro.load_modal` reads)."""
    lines = [f"# Modal set {doc['meta']['id']}: written by {doc['meta']['generator']}.", ""]
    lines.append("[meta]")
    for k, v in doc["meta"].items():
        lines.append(f"{k} = {_fmt(v)}")
    for m in doc["modes"]:
        lines += ["", "[[modes]]"] + [f"{k} = {_fmt(v)}" for k, v in m.items()]
    for p in doc["points"]:
        lines += ["", "[[points]]"] + [f"{k} = {_fmt(v)}" for k, v in p.items()]
    lines += ["", "[acoustics]"] + [f"{k} = {_fmt(v)}" for k, v in doc["acoustics"].items()]
    return "\n".join(lines) + "\n"


_COMMON = (
    "housing = thin-walled box, mass spread uniformly over its surface (docs/vibro.md)",
    "shapes: bending xz and yz as a cantilever from the mounting flange (u = s^2, plane "
    "sections), axial cover motion (u_z = s), torsion (rotation s), breathing of the side "
    "walls (sin(pi z/Lz)); s = 1 - z/Lz; assigned to the modes in frequency order",
    "modal masses = sum over the patches of (areal density x area x |psi|^2)",
    "radiation: each face cut into 3 x 3 patches, monopole equivalent sources with floor image",
)

SWASH_9_71CC = BoxHousing(
    set_id="swash-9-71cc",
    pump_id="swash-9-71cc",
    description="Assumed housing of the 9-piston 71 cm3/rev pump of seed 000: measured natural "
    "frequencies of 000 Table 2, 5 % damping (000 sec. 4.2), analytic box-housing shapes.",
    lx_m=0.20,
    ly_m=0.20,
    lz_m=0.25,
    mass_kg=24.0,
    frequencies_hz=(960.6, 1034.2, 1747.4, 2098.4, 2910.2),
    damping_ratio=0.05,
    load_z_m={"valve_plate": 0.02, "drive": 0.17, "bearing_near": 0.20, "bearing_far": 0.10},
    floor_gap_m=0.15,
    references=(
        "000_d20ade2252bb5709.txt Table 2 (measured natural frequencies), sec. 4.2 (5 % global "
        "damping, excitation points P1 valve plate and P2 swash plate), sec. 5.1 (air 1.29 "
        "kg/m3, 340 m/s)",
    ),
    assumptions=(
        *_COMMON,
        "box 0.20 x 0.20 x 0.25 m and 24 kg of malleable cast iron housing and cover (assumed "
        "for a 71 cm3/rev industrial pump; 000 gives no dimensions or masses)",
        "P1 (valve plate) at z = 0.02 m in the cover, P2 (swash plate) at z = 0.17 m, shaft "
        "bearings at z = 0.20 m (near the block) and 0.10 m (assumed)",
        "pump axis 0.25 m above the reflecting floor (box bottom 0.15 m above it)",
    ),
)

EHA_MBD7 = BoxHousing(
    set_id="eha-mbd7",
    pump_id="eha-mbd7",
    description="Assumed housing of the 7-piston bent-axis EHA pump of seed 003: the 000 Table 2 "
    "frequencies scaled by similitude to a 0.10 m aluminium housing, 5 % damping, analytic "
    "box-housing shapes.",
    lx_m=0.08,
    ly_m=0.08,
    lz_m=0.10,
    mass_kg=0.8,
    # f ~ c / L: (0.25 / 0.10) x (c_Al / c_cast-iron = sqrt(2.59e7 / 2.37e7) = 1.045) = 2.61
    frequencies_hz=(2510.0, 2700.0, 4560.0, 5480.0, 7600.0),
    damping_ratio=0.05,
    load_z_m={"valve_plate": 0.008, "drive": 0.060, "bearing_near": 0.070, "bearing_far": 0.095},
    floor_gap_m=0.10,
    references=(
        "000_d20ade2252bb5709.txt Table 2 (frequencies, scaled), sec. 4.2 (5 % damping)",
        "003_d91e7a90c08e2f43.txt sec. II (7-piston bent-axis pump of an EHA)",
    ),
    assumptions=(
        *_COMMON,
        "box 0.08 x 0.08 x 0.10 m, 0.8 kg aluminium housing and cover (assumed: 003 gives no "
        "housing data)",
        "frequencies = 000 Table 2 x 2.61 (geometric similitude f ~ c/L, L 0.25 -> 0.10 m, "
        "aluminium vs cast-iron bar speed 1.045), rounded",
        "valve plate (yoke) at z = 0.008 m, drive flange at z = 0.060 m, bearings 10 mm "
        "(near) and 35 mm (far) beyond the flange as in the eha-mbd7 bearing span",
    ),
)


def write_shipped(folder: Path | None = None) -> list[Path]:
    """Write the shipped modal files (``vibro/data/modal_<id>.toml``) and return their paths."""
    folder = folder or Path(__file__).resolve().parent / "data"
    out = []
    for h in (SWASH_9_71CC, EHA_MBD7):
        path = folder / f"modal_{h.set_id}.toml"
        path.write_text(to_toml(modal_document(h)), encoding="utf-8")
        out.append(path)
    return out


if __name__ == "__main__":  # pragma: no cover
    for p in write_shipped():
        print(p)
