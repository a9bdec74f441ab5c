"""The registry of fault indicators: name, unit, inputs, targeted faults, definition, source.

``INDICATORS`` is data: the signature-library manifest stores ``indicator_definitions()`` with
``INDICATORS_VERSION`` so that a library says exactly which indicator code made it. Bump the
version whenever a definition, a window rule or a default changes.

Inputs are canonical channels (``run.CHANNELS``); an entry ``"a|b"`` means either channel will
do, ``"accel_*"`` any channel of that pattern. ``meta`` lists the Run metadata keys an
indicator needs (``displacement_m3_rad``).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any, Final

#: Version of the indicator definitions (semantic: major = incompatible values).
INDICATORS_VERSION: Final = "1.1.0"  # 1.1: vibration indicators (pumpfdi.vibro)

_SPEED: Final = "shaft_speed_rad_s|shaft_angle_rad"


@dataclass(frozen=True)
class Indicator:
    """Definition of one indicator column.

    Attributes
    ----------
    name : str
        Column name (unit suffix from ``units.SUFFIX_UNITS``; no suffix = dimensionless).
    unit : str
        SI unit, ``"-"`` for dimensionless.
    channels : tuple of str
        Required canonical channels (``"a|b"``: either).
    meta : tuple of str
        Required Run metadata keys.
    targets : tuple of str
        Fault ids (``faults/*.toml``) the indicator is designed to detect; empty for
        test-condition columns.
    definition : str
        What is computed, on which window.
    source : str
        Seed file and equation/figure.
    """

    name: str
    unit: str
    channels: tuple[str, ...]
    meta: tuple[str, ...]
    targets: tuple[str, ...]
    definition: str
    source: str


_BORE = ("piston_bore_wear",)
_LEAKS = ("piston_bore_wear", "piston_bore_wear_all", "distribution_plate_wear")
_ORDER_DEF = (
    "noise-debiased power of shaft orders 1..3k that are not multiples of k (k = "
    "run.meta['n_pistons'], default 7) over the power of all orders 1..3k, from the "
    "synchronous average of the channel resampled to uniform shaft angle over the longest "
    "one-direction stretch with |speed| > 20 % of its maximum"
)
_RIPPLE_DEF = (
    "(max - min) / max|x| of the synchronously averaged revolution (orders up to the time "
    "sampling's Nyquist order that stand 3 noise sigmas above their bin's residual noise) "
    "over the same window as the order spectrum"
)
_TP = (
    "over the test-point window: the longest stretch with speed within 3 % of its most "
    "frequent value, first 20 % dropped as settling, cut to whole shaft revolutions"
)


def _entries() -> list[Indicator]:
    out = [
        Indicator("duration_s", "s", (), (), (), "length of the analysed window", "-"),
        Indicator("speed_mean_rad_s", "rad/s", (_SPEED,), (), (), f"mean speed {_TP}", "-"),
        Indicator(
            "dp_mean_pa", "Pa", ("p_a_pa", "p_b_pa", _SPEED), (), (), f"mean p_a - p_b {_TP}", "-"
        ),
        Indicator("temp_mean_k", "K", ("temp_fluid_k",), (), (), "mean fluid temperature", "-"),
    ]
    for ch, unit in (
        ("q_a", "m3/s"),
        ("q_b", "m3/s"),
        ("q_drain", "m3/s"),
        ("p_a", "Pa"),
        ("p_b", "Pa"),
    ):
        full = f"{ch}_{'m3_s' if unit == 'm3/s' else 'pa'}"
        out.append(
            Indicator(
                f"{ch}_order_asym",
                "-",
                (full, _SPEED),
                (),
                _BORE,
                f"piston-asymmetry ratio of {full}: {_ORDER_DEF}",
                "003_d91e7a90c08e2f43.txt 3.2 Fig. 7; SA: 001_5fed4d758220a839.txt 3.5",
            )
        )
        if ch != "q_drain":
            out.append(
                Indicator(
                    f"{ch}_ripple",
                    "-",
                    (full, _SPEED),
                    (),
                    (*_BORE, "fluid_aeration"),
                    f"ripple rate of {full}: {_RIPPLE_DEF}",
                    "002_32ae803d20fa2a0a.txt eq. 14",
                )
            )
    for ch, suffix in (("q_a", "m3_s"), ("p_a", "pa")):
        full = f"{ch}_{suffix}"
        for label, which in (("order1", "1"), ("order_k", "k")):
            out.append(
                Indicator(
                    f"{ch}_{label}_amp_{suffix}",
                    "m3/s" if suffix == "m3_s" else "Pa",
                    (full, _SPEED),
                    (),
                    _BORE,
                    f"single-sided amplitude of shaft order {which} of {full} (SA)",
                    "003_d91e7a90c08e2f43.txt Fig. 7",
                )
            )
    out += [
        Indicator(
            "q_drain_mean_m3_s",
            "m3/s",
            ("q_drain_m3_s", _SPEED),
            (),
            _LEAKS,
            f"mean case drain flow {_TP}",
            "003_d91e7a90c08e2f43.txt 1.4, 3.1",
        ),
        Indicator(
            "volumetric_efficiency",
            "-",
            ("q_a_m3_s|q_b_m3_s", _SPEED),
            ("displacement_m3_rad",),
            (*_LEAKS, "fluid_aeration"),
            f"delivered flow (q_a forward, -q_b reverse) / (D |speed|) {_TP}",
            "002_32ae803d20fa2a0a.txt eq. 9 (D omega as the theoretical flow)",
        ),
        Indicator(
            "torque_mean_n_m", "N m", ("torque_shaft_nm", _SPEED), (), (), f"mean torque {_TP}", "-"
        ),
        Indicator(
            "torque_loss_n_m",
            "N m",
            ("torque_shaft_nm", "p_a_pa", "p_b_pa", _SPEED),
            ("displacement_m3_rad",),
            ("bearing_degradation",),
            f"sign(speed) * (T - D (p_a - p_b)) {_TP}",
            "003_d91e7a90c08e2f43.txt 2.3 (bearing and viscous friction torques)",
        ),
        Indicator(
            "mechanical_efficiency",
            "-",
            ("torque_shaft_nm", "p_a_pa", "p_b_pa", _SPEED),
            ("displacement_m3_rad",),
            ("bearing_degradation",),
            f"D (p_a - p_b) / T {_TP}",
            "003_d91e7a90c08e2f43.txt 2.3",
        ),
        Indicator(
            "decay_tau_s",
            "s",
            ("p_a_pa|p_b_pa", _SPEED),
            (),
            (*_LEAKS, "refeed_check_valve_leak", "fluid_aeration"),
            "time constant of p(t) = p_inf + (p0 - p_inf) exp(-t/tau) fitted (least squares) "
            "to the mean port pressure over the longest still stretch (|speed| < 5 % of its "
            "maximum) that follows motion (the unloading)",
            "003_d91e7a90c08e2f43.txt 3.1 Fig. 6",
        ),
        Indicator(
            "decay_p_inf_pa",
            "Pa",
            ("p_a_pa|p_b_pa", _SPEED),
            (),
            ("accumulator_precharge_loss", "refeed_check_valve_leak"),
            "asymptote p_inf of the same fit (the charge pressure the lines decay to)",
            "003_d91e7a90c08e2f43.txt 3.1 Fig. 6",
        ),
        Indicator(
            "unload_dp_pa",
            "Pa",
            ("p_a_pa|p_b_pa", _SPEED),
            (),
            (*_LEAKS, "refeed_check_valve_leak"),
            "mean port pressure at the start of the unloading stretch (median of its first 5 "
            "samples) minus its final level (median of the last 5 %): the pressure the pump "
            "still holds when it stops delivering; defined even when the decay is too fast or "
            "too small to fit",
            "003_d91e7a90c08e2f43.txt 3.1 Fig. 6",
        ),
        Indicator(
            "p_ab_still_offset_pa",
            "Pa",
            ("p_a_pa", "p_b_pa", _SPEED),
            (),
            ("pressure_sensor_bias",),
            "median of p_a - p_b over the second half of the unloading still stretch, where "
            "the physics makes the two port pressures equal",
            "003_d91e7a90c08e2f43.txt 3.1 ('pressures in the power lines become equal')",
        ),
        Indicator(
            "p_acc_mean_pa",
            "Pa",
            ("p_acc_pa",),
            (),
            ("accumulator_precharge_loss",),
            "mean accumulator pressure over the window",
            "003_d91e7a90c08e2f43.txt 3.1",
        ),
        Indicator(
            "p_acc_change_pa",
            "Pa",
            ("p_acc_pa",),
            (),
            ("accumulator_precharge_loss", "refeed_check_valve_leak"),
            "least-squares slope of p_acc(t) times the window length (drift over the window)",
            "003_d91e7a90c08e2f43.txt 3.1",
        ),
        Indicator(
            "p_acc_rms_pa",
            "Pa",
            ("p_acc_pa",),
            (),
            ("accumulator_precharge_loss", "refeed_check_valve_leak"),
            "RMS deviation of p_acc from its mean after a moving mean over 1 % of the window, "
            "the white sensor noise left in it subtracted (how far the charge pressure swings "
            "as fluid is exchanged with the lines; a stiffer gas spring swings more)",
            "003_d91e7a90c08e2f43.txt 3.1",
        ),
        Indicator(
            "breakaway_torque_n_m",
            "N m",
            ("torque_shaft_nm", _SPEED),
            (),
            ("bearing_degradation",),
            "max |T| (5-sample moving mean) over the low-speed samples (|speed| <= max(2 % of "
            "max, 1 rad/s)) of a still stretch followed by motion",
            "003_d91e7a90c08e2f43.txt 2.3 (friction around null velocity)",
        ),
        Indicator(
            "breakaway_friction_torque_n_m",
            "N m",
            ("torque_shaft_nm", "p_a_pa", "p_b_pa", _SPEED),
            ("displacement_m3_rad",),
            ("bearing_degradation",),
            "same as breakaway_torque_n_m on T - D (p_a - p_b) (hydraulic torque removed)",
            "003_d91e7a90c08e2f43.txt 2.3",
        ),
    ]
    return out


def _vibration_entries() -> list[Indicator]:
    """Vibration indicators of :mod:`pumpfdi.vibro.indicators` (hook: computed when the Run has
    ``accel_*`` channels)."""
    from pumpfdi.vibro.indicators import INDICATOR_SPECS

    return [Indicator(**spec) for spec in INDICATOR_SPECS]


#: Indicator name -> definition, in column order.
INDICATORS: Final[dict[str, Indicator]] = {i.name: i for i in _entries() + _vibration_entries()}


def indicator_definitions() -> dict[str, Any]:
    """The registry as plain JSON data (for the signature-library manifest).

    Returns
    -------
    dict
        ``{"version": INDICATORS_VERSION, "indicators": [ {name, unit, ...}, ... ]}``.

    Examples
    --------
    >>> d = indicator_definitions()
    >>> d["version"] == INDICATORS_VERSION, d["indicators"][0]["name"]
    (True, 'duration_s')
    """
    rows = []
    for ind in INDICATORS.values():
        row = asdict(ind)
        row["channels"] = list(ind.channels)
        row["meta"] = list(ind.meta)
        row["targets"] = list(ind.targets)
        rows.append(row)
    return {"version": INDICATORS_VERSION, "indicators": rows}
