"""Per-Run feature blocks of the diagnosis layer, beside the indicators of a library row.

One function of a Run (and the healthy ParameterSet) per block, used in two places with the
same code: the signature sweep calls them as feature hooks on every simulated case
(:func:`pumpfdi.signatures.build.build_library` ``feature_hooks``), and
:func:`pumpfdi.diagnosis.diagnose` calls them on the Run it diagnoses. A block returns
``{column: value}``; a value it cannot compute (missing channel) is NaN, never invented.

Blocks
------
``conditions`` (:func:`condition_features`)
    The operating condition the Run was measured at, from its own channels: charge pressure
    from the accumulator before the pump has exchanged fluid with the lines, the load orifice
    from the delivered flow and the pressure it makes. Temperature and speed come from the
    indicators (``temp_mean_k``, ``speed_mean_rad_s``).
``compliance`` (:func:`compliance_features`)
    Physics-referred estimates of the circuit's capacitances: the unloading decay time
    constant referred to the fluid's reference viscosity and to a standstill with every
    chamber open to a port (``phys_decay_tau_ref_s``).
``ekf`` (:class:`EkfBlock`)
    The health-parameter estimates of the extended Kalman filter
    (``pumpfdi.diagnosis.estimate.health_features``: each estimate relative to the healthy
    pump's equivalent at the run's conditions, NaN when the filter diverged).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from typing import Any, Final

import numpy as np
import numpy.typing as npt

from pumpfdi.run import Run

#: Window at the start of a run whose accumulator pressure is the charge pressure (assumed:
#: within 5 ms of the start the pump has moved a few percent of a revolution's flow, and the
#: accumulator's pressure moves far less than its sensor noise). [s]
CHARGE_WINDOW_S: Final = 5e-3
#: Discharge coefficient of the load orifice (002_32ae803d20fa2a0a.txt eq. 17, Cd = 0.7).
ORIFICE_CD: Final = 0.7
#: Speed band of the load estimate: samples within 3 % of the 90th percentile |speed|
#: (the steady high-speed holds of a test profile; assumed, as the indicators' test point).
_STEADY_BAND: Final = 0.03
#: Version of the feature definitions (enters library case keys through the hooks).
FEATURES_VERSION: Final = "1.0.0"

Block = Callable[[Run, Any], dict[str, float]]


def charge_pressure_pa(run: Run) -> float:
    """Charge pressure of a Run: median accumulator pressure over its first 5 ms. [Pa]

    Parameters
    ----------
    run : Run
        A run that starts with the pump at rest or starting (a pre-flight check).

    Returns
    -------
    float
        Median of ``p_acc_pa`` over ``t - t0 < CHARGE_WINDOW_S``; NaN without that channel. [Pa]

    Notes
    -----
    The charge accumulator holds the circuit at its charge pressure before the pump moves
    fluid (``003_d91e7a90c08e2f43.txt`` 3.1: the re-feeding check valves open from it). Later
    in the run the accumulator pressure swings as fluid is exchanged, and a faulty pump (lost
    pre-charge, leaking valve) swings it more, so only the start measures the condition and
    not the fault.

    Examples
    --------
    >>> import pandas as pd
    >>> t = np.linspace(0.0, 0.1, 1001)
    >>> r = Run(pd.DataFrame({"time_s": t, "p_acc_pa": 50e5 + 1e7 * t}))
    >>> round(charge_pressure_pa(r) / 1e5, 3)  # median of the first 5 ms: t = 2.45 ms
    50.245
    """
    if "p_acc_pa" not in run.data.columns or len(run.data) == 0:
        return math.nan
    t = run.time_s
    p = run["p_acc_pa"][(t - t[0]) < CHARGE_WINDOW_S]
    p = p[np.isfinite(p)]
    return float(np.median(p)) if p.size else math.nan


def load_orifice_area_m2(run: Run, density_kg_m3: float) -> float:
    """Effective load-orifice area seen by the pump at its steady high-speed holds. [m2]

    Parameters
    ----------
    run : Run
        Needs ``shaft_speed_rad_s``, ``p_a_pa``, ``p_b_pa`` and the delivered flow
        (``q_a_m3_s`` forward, ``q_b_m3_s`` reverse).
    density_kg_m3 : float
        Fluid density. [kg/m3]

    Returns
    -------
    float
        ``A = |Q| / (Cd sqrt(2 |dp| / rho))`` averaged over the steady samples; NaN without
        the channels. [m2]

    Notes
    -----
    Orifice equation ``Q = Cd A sqrt(2 dp / rho)`` (``002_32ae803d20fa2a0a.txt`` eq. 17,
    ``Cd = 0.7``), inverted for ``A`` with the measured delivered flow, so the pump's own
    leakage (a fault) does not enter the load estimate.
    """
    need = ("shaft_speed_rad_s", "p_a_pa", "p_b_pa", "q_a_m3_s")
    if any(c not in run.data.columns for c in need) or len(run.data) < 10:
        return math.nan
    w = run["shaft_speed_rad_s"]
    ok = np.isfinite(w)
    if not ok.any():
        return math.nan
    top = float(np.percentile(np.abs(w[ok]), 90.0))
    if not top > 0.0:
        return math.nan
    steady = ok & (np.abs(np.abs(w) - top) <= _STEADY_BAND * top)
    q = np.where(w > 0.0, run["q_a_m3_s"], run["q_b_m3_s"] if "q_b_m3_s" in run.data else np.nan)
    dp = np.abs(run["p_a_pa"] - run["p_b_pa"])
    sel = steady & np.isfinite(q) & np.isfinite(dp) & (dp > 1e5)
    if sel.sum() < 10:
        return math.nan
    q_mean, dp_mean = float(np.mean(np.abs(q[sel]))), float(np.mean(dp[sel]))
    return q_mean / (ORIFICE_CD * math.sqrt(2.0 * dp_mean / density_kg_m3))


def condition_features(run: Run, pump: Any) -> dict[str, float]:
    """The ``conditions`` block: charge pressure and load orifice measured on the Run.

    Parameters
    ----------
    run : Run
        Simulated or replayed run.
    pump : ParameterSet
        Healthy parameter set (its fluid density at the run's temperature for the load).

    Returns
    -------
    dict
        ``cond_charge_pa`` [Pa] and ``cond_orifice_area_m2`` [m2] (NaN when not measurable).
    """
    from pumpfdi.physics.fluid import density_kg_m3, fluid_properties

    rho = math.nan
    charge = charge_pressure_pa(run)
    if "temp_fluid_k" in run.data.columns and math.isfinite(charge) and len(run.data):
        tk = run["temp_fluid_k"]
        temp = float(np.median(tk[np.isfinite(tk)])) if np.isfinite(tk).any() else math.nan
        fl = fluid_properties(pump.fluid.name)
        rho_ref = pump.fluid.density_kg_m3 or fl.density_ref_kg_m3
        p_ref = 101325.0  # reference pressure of the FLUIDS registry data: 1 atm
        rho = float(
            density_kg_m3(
                charge, temp, rho_ref, p_ref, fl.temp_ref_k, fl.thermal_expansion_1_k,
                fl.bulk_modulus_ref_pa, fl.bulk_modulus_slope, fl.bulk_modulus_temp_coeff_1_k,
            )
        )  # fmt: skip
    return {
        "cond_charge_pa": charge,
        "cond_orifice_area_m2": load_orifice_area_m2(run, rho) if math.isfinite(rho) else math.nan,
    }


condition_features.version = f"conditions/{FEATURES_VERSION}"  # type: ignore[attr-defined]


# ------------------------------------------------------------------ compliance block
#: Version of the ``compliance`` block's definitions (enters library case keys).
COMPLIANCE_VERSION: Final = "1.1.0"  # 1.1: referred to every chamber open (issue 8)
#: Channels each block column is computed from (the diagnosis names them when a column would
#: separate two candidates).
BLOCK_CHANNELS: Final = {
    "phys_decay_tau_ref_s": (
        "shaft_speed_rad_s",
        "shaft_angle_rad",
        "p_a_pa|p_b_pa",
        "temp_fluid_k",
    ),
}


def _run_temp_k(run: Run) -> float:
    if "temp_fluid_k" not in run.data.columns or len(run.data) == 0:
        return math.nan
    tk = run["temp_fluid_k"]
    tk = tk[np.isfinite(tk)]
    return float(np.median(tk)) if tk.size else math.nan


def viscosity_ratio(run: Run, pump: Any) -> float:
    """``eta(T_ref) / eta(T)``: the fluid's viscosity at its reference temperature over the
    viscosity at the Run's median fluid temperature. [-]

    Parameters
    ----------
    run : Run
        Needs ``temp_fluid_k``.
    pump : ParameterSet
        Its fluid (name, reference temperature).

    Returns
    -------
    float
        The ratio; NaN without a temperature channel or outside the fluid law's range. [-]

    Notes
    -----
    Viscosity from the fluid's Walther law (ASTM D341, :func:`pumpfdi.physics.fluid.
    dynamic_viscosity_pa_s`), the same law the prototype's gap flows use.
    """
    from pumpfdi.errors import PumpfdiError
    from pumpfdi.physics.fluid import dynamic_viscosity_pa_s

    temp = _run_temp_k(run)
    if not math.isfinite(temp):
        return math.nan
    try:
        eta = float(dynamic_viscosity_pa_s(temp, pump.fluid.name))
        eta_ref = float(dynamic_viscosity_pa_s(pump.fluid.reference_temp_k, pump.fluid.name))
    except PumpfdiError:
        return math.nan
    return eta_ref / eta


def standstill_angle_rad(run: Run) -> float:
    """Shaft angle at which the pump stands still during the unloading. [rad]

    Parameters
    ----------
    run : Run
        A run with an unloading (:func:`pumpfdi.signatures.indicators.unloading_window`) and
        ``shaft_angle_rad``.

    Returns
    -------
    float
        Circular mean of ``shaft_angle_rad`` over the second half of the unloading window,
        in ``[0, 2 pi)``; NaN without the window or the channel. [rad]
    """
    from pumpfdi.signatures.indicators import unloading_window

    w = unloading_window(run)
    if w is None or "shaft_angle_rad" not in run.data.columns:
        return math.nan
    th = run["shaft_angle_rad"][(w.start + w.stop) // 2 : w.stop]
    th = th[np.isfinite(th)]
    if th.size == 0:
        return math.nan
    return float(np.arctan2(np.mean(np.sin(th)), np.mean(np.cos(th))) % (2.0 * math.pi))


def open_chambers(pump: Any, theta_rad: float) -> npt.NDArray[np.bool_]:
    """Which displacement chambers have a kidney-slot opening at a shaft angle. [-]

    Parameters
    ----------
    pump : ParameterSet
        Parameter set (valve-plate geometry).
    theta_rad : float
        Shaft angle. [rad]

    Returns
    -------
    ndarray of bool
        Per chamber ``i`` (at ``theta_rad + 2 pi i / n``, as the prototype's right-hand side):
        a non-zero opening to slot A or B
        (:func:`pumpfdi.physics.orifices.kidney_slot_area_m2`). [-]
    """
    from pumpfdi.physics.orifices import kidney_slot_area_m2
    from pumpfdi.prototype import layout as lay
    from pumpfdi.prototype.model import build_arrays

    arrays = build_arrays(pump)
    prm, n = arrays.prm, arrays.n_pistons
    phi = theta_rad + 2.0 * math.pi * np.arange(n) / n
    slot = (prm[lay.PORT_W], prm[lay.SLOT_AREA], prm[lay.GROOVE_ANG], prm[lay.GROOVE_AREA])
    area_a = np.asarray(kidney_slot_area_m2(phi, prm[lay.SA0], prm[lay.SA1], *slot))
    area_b = np.asarray(kidney_slot_area_m2(phi, prm[lay.SB0], prm[lay.SB1], *slot))
    out: npt.NDArray[np.bool_] = (area_a > 0.0) | (area_b > 0.0)
    return out


def lines_volume_per_conductance_pa_s(pump: Any, temp_k: float, theta_rad: float) -> float:
    """Effective volume over conductance of the unloaded power lines at a standstill shaft
    angle: their decay time constant times the fluid's bulk modulus. [Pa s]

    Parameters
    ----------
    pump : ParameterSet
        Parameter set (valve plate, chambers, lines, gaps).
    temp_k : float
        Fluid temperature (the gap conductances' viscosity). [K]
    theta_rad : float
        Shaft angle at standstill. [rad]

    Returns
    -------
    float
        ``V_eff / G_eff``: ``tau = C_eff / G_eff`` with ``C = V / K`` and the bulk modulus
        ``K`` left out (a common factor, assumed equal for lines and chambers). [Pa s]

    Notes
    -----
    The lines A and B (tied by the load orifice) are one node of volume ``V_A + V_B`` that
    leaks to the case through the lands of the kidney ring (``G_land,A``, ``G_land,B``) and,
    for each chamber open to a kidney slot at ``theta_rad`` (opening from
    :func:`pumpfdi.physics.orifices.kidney_slot_area_m2`, as the prototype's right-hand
    side), through its piston gap (``003_d91e7a90c08e2f43.txt`` eq. 3) and its barrel land;
    the open chamber's volume ``V_i = V_0 + S a (1 + cos phi_i)``
    (:func:`pumpfdi.physics.kinematics.chamber_volume_m3`) adds to the lines'. A chamber with
    no slot opening (a piston at a dead centre, over the land between the kidneys) is a node
    of its own, coupled to the lines only through the circumferential bridges of the dead zone
    (``b_j``) and leaking through ``g_j`` (gap and land). Its own time constant
    ``C_j / (b_j + g_j)`` is far below the lines' (~0.1 ms against 4-12 ms), so it follows the
    lines quasi-statically, ``p_j = b_j / (b_j + g_j) p_L``, and loads them with the series
    conductance and the scaled capacitance

    .. math:: G_j = \\frac{b_j g_j}{b_j + g_j}, \\qquad
              V_j^{eff} = V_j \\frac{b_j}{b_j + g_j}

    All conductances from :func:`pumpfdi.prototype.leakage_conductances` at ``theta_rad``.
    """
    from pumpfdi.physics.kinematics import chamber_volume_m3
    from pumpfdi.prototype import layout as lay
    from pumpfdi.prototype import leakage_conductances
    from pumpfdi.prototype.model import build_arrays

    arrays = build_arrays(pump)
    prm, n = arrays.prm, arrays.n_pistons
    phi = theta_rad + 2.0 * math.pi * np.arange(n) / n
    is_open = open_chambers(pump, theta_rad)
    vol = np.asarray(chamber_volume_m3(phi, prm[lay.STROKE], prm[lay.A_P], prm[lay.V_DEAD]))
    g = leakage_conductances(pump, temp_k, theta_rad=theta_rad)
    leak = np.add(g.piston_gap_m3_s_pa, g.chamber_land_m3_s_pa)
    pairs = g.chamber_port_bridge_m3_s_pa
    bridge = np.array([a + b for a, b in pairs]) if pairs else np.zeros(n)
    share = np.where(is_open, 1.0, bridge / np.fmax(bridge + leak, 1e-300))
    v_eff = prm[lay.V_LA] + prm[lay.V_LB] + float(np.sum(vol * share))
    g_eff = g.port_case_land_m3_s_pa + g.port_b_case_land_m3_s_pa + float(np.sum(leak * share))
    return float(v_eff / g_eff)


#: Shaft angles per piston pitch of the reference :func:`chamber_referral` refers to. [-]
REFERRAL_ANGLES: Final = 48


def chamber_referral(pump: Any, temp_k: float, theta_rad: float) -> float:
    """Factor that refers a decay time constant measured at a standstill angle to the
    pump's typical standstill (the median over the angles of a piston pitch). [-]

    Parameters
    ----------
    pump : ParameterSet
        Healthy parameter set.
    temp_k : float
        Fluid temperature. [K]
    theta_rad : float
        Shaft angle at standstill (:func:`standstill_angle_rad`). [rad]

    Returns
    -------
    float
        ``median_theta' tau(theta') / tau(theta)`` of :func:`lines_volume_per_conductance_pa_s`
        (``theta'`` over one pitch ``2 pi / n``, the layout's period); exactly 1 when every
        chamber is open at ``theta_rad``; NaN when the angle or the temperature is not
        finite. [-]

    Notes
    -----
    ``003_d91e7a90c08e2f43.txt`` 3.1, Fig. 6: ``tau = C / G``. Where the shaft stops is a
    nuisance of the test (the motor's stop, the profile's speed scale), not of the pump's
    health; a piston stopped at a dead centre is cut off from the lines and the decay is up
    to 3 % slower on eha-mbd7 (4-10 healthy seed-sigmas of the feature; benchmarks/
    RESULTS.md "Decay tail"). The median is the open-chamber value (the trapped angles are
    a few degrees of each pitch).
    """
    if not (math.isfinite(theta_rad) and math.isfinite(temp_k)):
        return math.nan
    if open_chambers(pump, theta_rad).all():
        return 1.0  # every open stop has the same C / G (measured: to 1e-4 over a pitch)
    n = int(pump.geometry.n_pistons)
    ref = [
        lines_volume_per_conductance_pa_s(pump, temp_k, 2.0 * math.pi * i / (n * REFERRAL_ANGLES))
        for i in range(REFERRAL_ANGLES)
    ]
    return float(np.median(ref)) / lines_volume_per_conductance_pa_s(pump, temp_k, theta_rad)


def decay_tau_ref_s(run: Run, pump: Any) -> float:
    """Unloading decay time constant referred to the fluid's reference viscosity and to every
    chamber open to a port. [s]

    Parameters
    ----------
    run : Run
        A run with an unloading (the indicators' ``decay_tau_s``), ``temp_fluid_k`` and
        ``shaft_angle_rad``.
    pump : ParameterSet
        Healthy parameter set (its fluid, valve plate and gaps).

    Returns
    -------
    float
        ``tau_ref = tau (eta(T_ref) / eta(T)) k_theta`` (``k_theta``:
        :func:`chamber_referral` at the standstill angle); NaN when the decay, the temperature
        or the standstill angle is not measurable. [s]

    Notes
    -----
    The decay of the unloaded lines is first order with ``tau = C / G``: the capacitance of
    fluid and walls over the conductance of the pump gaps (``003_d91e7a90c08e2f43.txt`` 3.1,
    Fig. 6). Laminar gap flow is ``Q = h^3 w dP / (12 eta L)`` (``003`` eq. 3), so
    ``G ~ 1 / eta`` and ``tau ~ eta``: dividing by the viscosity law removes the steep
    temperature dependence (12 ms at 30 degC, 4 ms at 80 degC on the pre-flight profile)
    and leaves the capacitance ``C = V / K_eff`` (aeration: ``K_eff`` falls) and the gap
    geometry (wear: ``h`` grows) at a near-constant value. The healthy surrogate then has
    only the small remaining dependence (bulk modulus ~0.6 %/K, gap heights with thermal
    expansion) to fit, and its interpolation error between the library's temperatures no
    longer dominates the healthy scatter (measured on the 1.3.0 library: out-of-condition
    aeration residual at severity 0.2: 2.3 -> 3.3 healthy sigmas, docs/diagnosis.md).

    Where the shaft stops sets which chambers are on the lines during the decay: a piston
    stopped at a dead centre is cut off and the decay is up to 3 % slower
    (:func:`chamber_referral`). The stopping angle is a nuisance of the test (the motor's
    stop, the speed scale), not of the pump's health, so ``tau`` is referred to every chamber
    open (compliance 1.1; before, the trapped-chamber runs were the 5.9-10.3 sigma healthy
    tail of this feature, benchmarks/RESULTS.md "Decay tail").
    """
    from pumpfdi.signatures.indicators import unloading_decay

    tau = unloading_decay(run)[0]
    if not math.isfinite(tau):
        return math.nan
    k_theta = chamber_referral(pump, _run_temp_k(run), standstill_angle_rad(run))
    return tau * viscosity_ratio(run, pump) * k_theta


def compliance_features(run: Run, pump: Any) -> dict[str, float]:
    """The ``compliance`` block: :func:`decay_tau_ref_s` (column ``phys_decay_tau_ref_s``).

    Parameters
    ----------
    run : Run
        Simulated or replayed run.
    pump : ParameterSet
        Healthy parameter set.

    Returns
    -------
    dict
        ``{"phys_decay_tau_ref_s": ...}`` [s] (NaN when not measurable).
    """
    return {"phys_decay_tau_ref_s": decay_tau_ref_s(run, pump)}


compliance_features.version = f"compliance/{COMPLIANCE_VERSION}"  # type: ignore[attr-defined]


class EkfBlock:
    """The ``ekf`` block: :func:`pumpfdi.diagnosis.estimate.health_features` of the EKF
    health estimate of the Run (``ekf_*`` columns; NaN when the filter diverged, or when the
    Run lacks the channels the filter needs). A picklable callable with a ``version``
    (imported lazily: the filter's compiled model loads on first use)."""

    @property
    def version(self) -> str:
        """``ekf/<estimator version>`` (enters library case keys)."""
        from pumpfdi.diagnosis.estimate import ESTIMATOR_VERSION

        return f"ekf/{ESTIMATOR_VERSION}"

    def __call__(self, run: Run, pump: Any) -> dict[str, float]:
        from pumpfdi.diagnosis.estimate import estimate_health, health_features
        from pumpfdi.errors import PumpfdiError

        try:
            return dict(health_features(estimate_health(run, pump)))
        except PumpfdiError:  # a Run the filter cannot take: no EKF columns (NaN in a library)
            return {}


ekf_features = EkfBlock()


def feature_blocks() -> dict[str, Block]:
    """The feature blocks of this installation (name -> function).

    Returns
    -------
    dict
        ``{"conditions": condition_features, "compliance": compliance_features,
        "ekf": ekf_features}``.
    """
    blocks: dict[str, Block] = {
        "conditions": condition_features,
        "compliance": compliance_features,
        "ekf": ekf_features,
    }
    return blocks


def run_features(
    run: Run, pump: Any, blocks: Mapping[str, Block] | None = None
) -> dict[str, float]:
    """Every block's columns for one Run (the diagnosis-time twin of the sweep hooks).

    Parameters
    ----------
    run : Run
        The run.
    pump : ParameterSet
        Healthy parameter set.
    blocks : mapping or None
        Blocks to compute; default :func:`feature_blocks`.

    Returns
    -------
    dict
        Column -> value.
    """
    out: dict[str, float] = {}
    for fn in (feature_blocks() if blocks is None else blocks).values():
        out.update(fn(run, pump))
    return out


def measure(run: Run, pump: Any, blocks: Mapping[str, Block] | None = None) -> dict[str, Any]:
    """A Run reduced to the columns of a library row: indicators plus the feature blocks.

    The same functions make the library's rows (the sweep's indicators and feature hooks), so
    a diagnosed Run and a library case are measured alike.

    Parameters
    ----------
    run : Run
        Simulated or replayed run.
    pump : ParameterSet
        Healthy parameter set (``n_pistons``/displacement default from it when the Run's
        metadata lacks them).
    blocks : mapping or None
        Feature blocks; default :func:`feature_blocks`.

    Returns
    -------
    dict
        Indicator name -> value (NaN when not computable), ``unavailable`` (comma-separated
        indicator names the Run's channels cannot give), and the blocks' columns.
    """
    from pumpfdi.signatures.indicators import indicators

    k = run.meta.get("n_pistons", pump.geometry.n_pistons)
    d = run.meta.get("displacement_m3_rad", pump.geometry.displacement_m3_rad)
    row = indicators(run, n_pistons=int(k), displacement_m3_rad=float(d)).iloc[0].to_dict()
    out: dict[str, Any] = {
        str(key): v for key, v in row.items() if key not in ("segment", "t0_s", "t1_s")
    }
    out.update(run_features(run, pump, blocks))
    return out
