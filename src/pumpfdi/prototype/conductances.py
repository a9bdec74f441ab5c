"""Laminar conductances of the prototype's leakage paths, as its right-hand side books them.

Model-based diagnosis estimates lumped health parameters (an internal leakage conductance, a
drain conductance) with a reduced-order model, and must compare them with the pump they came
from. :func:`leakage_conductances` gives the conductance of every leakage path of the
piston-level prototype for a parameter set, a fluid temperature and a speed, computed from the
same parameter vector (:func:`pumpfdi.prototype.model.build_arrays`) and the same physics
kernels that :func:`pumpfdi.prototype.rhs.evaluate` uses, so that a change of the leakage
model in one place changes both (``tests/prototype/test_conductances.py`` checks this against
the right-hand side itself, path by path).

Each conductance ``G`` is ``dQ/d(dp)`` of the path's laminar law at zero sliding speed
(Poiseuille part only: the Couette drag of a moving piston carries no pressure dependence).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from pumpfdi.params import ParameterSet
from pumpfdi.physics._smooth import smooth_positive
from pumpfdi.physics.fluid import density_kg_m3, walther_kinematic_viscosity_m2_s
from pumpfdi.physics.gaps import annular_gap_conductance_m3_s_pa, piston_eccentricity_ratio
from pumpfdi.physics.orifices import kidney_slot_area_m2
from pumpfdi.physics.plate import NODE_A, NODE_B, max_bridges, plate_land_layout
from pumpfdi.prototype import layout as L
from pumpfdi.prototype.model import ModelOptions, build_arrays


@dataclass(frozen=True)
class LeakageConductances:
    """Conductances of the prototype's leakage paths at one temperature and speed.

    Attributes
    ----------
    piston_gap_m3_s_pa : tuple of float
        Eccentric annular gap of each piston, chamber -> case (``003`` eq. 3, first row,
        pressure term). [m3/(s Pa)]
    chamber_land_m3_s_pa : tuple of float
        Radial valve-plate land of each chamber's port, chamber -> case, over the part of the
        port outside the slots (``physics.plate``): at ``theta_rad``, or the revolution mean.
        [m3/(s Pa)]
    port_case_land_m3_s_pa : float
        Radial land of port A's slot region, A -> case (at ``theta_rad`` or the revolution
        mean; ``port_b_case_land_m3_s_pa`` for B). [m3/(s Pa)]
    port_port_land_m3_s_pa : float
        Direct A <-> B bridges (a dead zone with no barrel port in it), circumferential;
        at ``theta_rad`` or the revolution mean. [m3/(s Pa)]
    port_a_fraction : tuple of float
        Fraction of a revolution during which each chamber is open to port A (its kidney-slot
        area is positive). [-]
    port_b_fraction : tuple of float
        Same for port B. [-]
    viscosity_pa_s : float
        Dynamic viscosity at the temperature (atmospheric pressure). [Pa s]
    film_m : float
        Barrel/plate film height at zero lift, as regularised in the model. [m]
    port_b_case_land_m3_s_pa : float
        Radial land of port B's slot region, B -> case. [m3/(s Pa)]
    chamber_port_bridge_m3_s_pa : tuple of tuple of float
        Per chamber: ``(to A, to B)`` circumferential bridge conductance of its port in a dead
        zone (at ``theta_rad`` or the revolution mean). [m3/(s Pa)]
    theta_rad : float or None
        Shaft angle of the values, ``None`` for revolution means. [rad]
    """

    piston_gap_m3_s_pa: tuple[float, ...]
    chamber_land_m3_s_pa: tuple[float, ...]
    port_case_land_m3_s_pa: float
    port_port_land_m3_s_pa: float
    port_a_fraction: tuple[float, ...]
    port_b_fraction: tuple[float, ...]
    viscosity_pa_s: float
    film_m: float
    port_b_case_land_m3_s_pa: float = 0.0
    chamber_port_bridge_m3_s_pa: tuple[tuple[float, float], ...] = ()
    theta_rad: float | None = None

    def port_drain_m3_s_pa(self, port: str) -> float:
        """Revolution-mean conductance from one power port to the case. [m3/(s Pa)]

        The port's own land plus, for each chamber, its gap and land weighted by the fraction
        of a revolution the chamber is open to that port (its pressure is then the port's).

        Parameters
        ----------
        port : {"a", "b"}
            The power port.

        Returns
        -------
        float
            ``G_pc + sum_i f_i (G_gap,i + G_land,i)``. [m3/(s Pa)]
        """
        if port not in ("a", "b"):
            raise ValueError(f"port must be 'a' or 'b', got {port!r}")
        frac = self.port_a_fraction if port == "a" else self.port_b_fraction
        own = self.port_case_land_m3_s_pa if port == "a" else self.port_b_case_land_m3_s_pa
        per = np.add(self.piston_gap_m3_s_pa, self.chamber_land_m3_s_pa)
        return float(own + np.dot(frac, per))


def leakage_conductances(
    pump: ParameterSet,
    temp_k: float,
    speed_rad_s: float = 0.0,
    *,
    theta_rad: float | None = None,
    options: ModelOptions | None = None,
    angle_points: int = 3600,
) -> LeakageConductances:
    """Conductances of every leakage path of the prototype for one pump.

    Parameters
    ----------
    pump : ParameterSet
        Parameter set (faults already applied, if any).
    temp_k : float
        Fluid temperature. [K]
    speed_rad_s : float
        Shaft speed, which sets the pistons' eccentricity (``physics.gaps``). [rad/s]
    theta_rad : float or None
        Shaft angle of the valve-plate land values; ``None`` gives their revolution means. [rad]
    options : ModelOptions or None
        Modelling choices of the prototype (defaults when ``None``).
    angle_points : int
        Shaft-angle samples per revolution for the fractions and means. [-]

    Returns
    -------
    LeakageConductances
        Per-path conductances and the port-connection fractions.

    Notes
    -----
    Piston gap, ``003_d91e7a90c08e2f43.txt`` eq. 3 (first row, pressure term):

    .. math:: G_{gap} = \\frac{\\pi r h_0^3}{6 \\eta L} \\left(1 + 1.5 \\varepsilon^2\\right)

    valve-plate lands (``physics.plate``, the arcs of the kidney ring at the shaft angle):
    radial ``G = K_r phi h^3 / (12 eta)`` over an arc ``phi``, circumferential
    ``G = ln(R3/R2) h^3 / (12 eta (dphi + delta))`` across a bridge ``dphi``; film ``h`` and the
    viscosity ``eta`` from the Walther law and the density at atmospheric pressure
    (``physics.fluid``), exactly as the right-hand side does.

    Examples
    --------
    >>> from pumpfdi.params import load_pump
    >>> g = leakage_conductances(load_pump("eha-mbd7"), 313.15)
    >>> len(g.piston_gap_m3_s_pa), bool(g.port_drain_m3_s_pa("a") > g.port_case_land_m3_s_pa)
    (7, True)
    """
    arrays = build_arrays(pump, options)
    prm = arrays.prm
    n = arrays.n_pistons
    nu = walther_kinematic_viscosity_m2_s(temp_k, prm[L.WAL_A], prm[L.WAL_B])
    rho = density_kg_m3(
        prm[L.P_ATM], temp_k, prm[L.RHO_REF], prm[L.P_ATM], prm[L.T_REF], prm[L.RHO_TC],
        prm[L.BETA_L], prm[L.BETA_PC], prm[L.BETA_TC],
    )  # fmt: skip
    mu = float(nu * rho)
    hmin = prm[L.H_MIN]
    h = smooth_positive(prm[L.H_REF] - 0.2 * hmin, 0.2 * hmin) + 0.2 * hmin  # rhs, zero lift
    land = h**3 / (12.0 * mu)
    rp, lgap = prm[L.R_P], prm[L.L_GAP]
    f_ref = prm[L.M_PISTON] * prm[L.PITCH_R] * prm[L.ECC_WREF] ** 2
    gaps: list[float] = []
    for i in range(n):
        e = piston_eccentricity_ratio(
            speed_rad_s, prm[L.M_PISTON], prm[L.PITCH_R], arrays.eccentricity[i],
            prm[L.ECC_MAX], f_ref,
        )  # fmt: skip
        h0 = arrays.clearance_m[i]
        gaps.append(float(annular_gap_conductance_m3_s_pa(rp, h0, e, lgap, mu)))
    th = np.linspace(0.0, 2.0 * math.pi, int(angle_points), endpoint=False)
    frac_a: list[float] = []
    frac_b: list[float] = []
    for i in range(n):
        phi = th + 2.0 * math.pi * i / n
        for s0, s1, out in ((L.SA0, L.SA1, frac_a), (L.SB0, L.SB1, frac_b)):
            area = kidney_slot_area_m2(
                phi, prm[s0], prm[s1], prm[L.PORT_W], prm[L.SLOT_AREA], prm[L.GROOVE_ANG],
                prm[L.GROOVE_AREA],
            )  # fmt: skip
            out.append(float(np.mean(np.asarray(area) > 0.0)))
    angles = th if theta_rad is None else np.array([float(theta_rad)])
    g_rad = prm[L.SF_RAD] * land
    g_c = prm[L.SF_BR] * land
    ch_land = np.zeros(n)
    bridge = np.zeros((n, 2))
    ga = gb = gab = 0.0
    arc = np.empty(n)
    bl = np.empty(max_bridges(n), dtype=np.int64)
    br = np.empty(max_bridges(n), dtype=np.int64)
    bw = np.empty(max_bridges(n))
    args = (prm[L.SA0], prm[L.SA1], prm[L.SB0], prm[L.SB1], prm[L.GROOVE_ANG], prm[L.PORT_W])
    for t in angles:
        arc_a, arc_b, m = _layout(float(t), n, *args, arc, bl, br, bw)
        ch_land += g_rad * arc
        ga += g_rad * arc_a
        gb += g_rad * arc_b
        for j in range(m):
            g = g_c / (bw[j] + prm[L.BR_MIN])
            left, right = int(bl[j]), int(br[j])
            if {left, right} == {NODE_A, NODE_B}:
                gab += g
            for a_node, b_node in ((left, right), (right, left)):
                if a_node >= 0 and b_node in (NODE_A, NODE_B):
                    bridge[a_node, 0 if b_node == NODE_A else 1] += g
    k = float(angles.size)
    return LeakageConductances(
        piston_gap_m3_s_pa=tuple(float(g) for g in gaps),
        chamber_land_m3_s_pa=tuple(float(x / k) for x in ch_land),
        port_case_land_m3_s_pa=ga / k,
        port_port_land_m3_s_pa=gab / k,
        port_a_fraction=tuple(frac_a),
        port_b_fraction=tuple(frac_b),
        viscosity_pa_s=mu,
        film_m=float(h),
        port_b_case_land_m3_s_pa=gb / k,
        chamber_port_bridge_m3_s_pa=tuple((float(a / k), float(b / k)) for a, b in bridge),
        theta_rad=None if theta_rad is None else float(theta_rad),
    )


_layout = njit(cache=True)(plate_land_layout)
