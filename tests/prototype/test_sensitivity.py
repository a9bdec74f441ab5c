"""Derivatives by named input fields, derived slots following their sources (issue 10, item 3).

``field_jacobian`` rebuilds the packed vector through ``build_arrays`` for every perturbed
field; these tests check it against the annular-gap law (003 eq. 3), against the chain rule
through the table's derived slots (which the packed-slot ``parameter_jacobian`` misses),
against parameter sets rebuilt here by an independent path (``model_copy``), and its errors.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from pumpfdi.errors import PumpfdiError
from pumpfdi.params import load_pump
from pumpfdi.physics.fluid import fluid_properties
from pumpfdi.prototype import field_jacobian, parameter_jacobian
from pumpfdi.prototype import layout as L
from pumpfdi.prototype.model import ModelOptions, build_arrays
from pumpfdi.prototype.rhs import evaluate

TEMP_K = 313.15


def _profile(speed_rad_s):
    pv = np.zeros((1, len(L.PROFILE_COLUMNS)))
    cols = [L.C_SPEED, L.C_PA, L.C_PB, L.C_TEMP, L.C_ORIF]
    pv[0, cols] = [speed_rad_s, 153e5, 50e5, TEMP_K, 1.5e-6]
    return np.array([0.0]), pv


def _state(n, speed_rad_s, theta=0.37):
    # an operating point off the equilibrium, so every term is active (as test_parameters)
    rng = np.random.default_rng(3)
    y = np.zeros(L.n_states(n))
    i_pa, i_pb, i_pc, i_acc, i_xb, i_vb, _, _ = L.offsets(n)
    y[L.TH], y[L.OM] = theta, speed_rad_s
    y[L.P0 : L.P0 + n] = 100e5 + 30e5 * rng.standard_normal(n)
    y[[i_pa, i_pb, i_pc, i_acc]] = [153e5, 50e5, 50.2e5, 50e5]
    y[[i_xb, i_vb]] = [0.1e-6, 1e-4]
    return y


def _compiled(pump, speed_rad_s=900.0, load=L.LOAD_ORIFICE, **kw):
    pt, pv = _profile(speed_rad_s)
    return build_arrays(pump, **kw).compiled(pt, pv, load, L.DRIVE_SPEED)


def _rhs(cm, y):
    f = np.zeros(y.size)
    out = np.zeros(L.N_OUT)
    evaluate(0.0, y, cm, f, np.zeros((0, 0)), out, False)
    return f, out


# ------------------------------------------------------------------ the annular-gap law
@pytest.mark.parametrize("speed_rad_s", [0.0, 900.0])
def test_piston_gap_columns_follow_the_annular_gap_law(speed_rad_s):
    # 003 eq. 3 (physics.gaps.annular_gap_leakage_m3_s): Q = pi r h v + G(h) dp with
    # G = pi r h^3 (1 + 1.5 eps^2) / (6 eta L), eps = e/h a ratio independent of h. The
    # chamber row i is linear in Q_i (booked at the mean density of chamber and case), so it
    # is C + c (A h + B h^3) in h_i. Evaluating the packed model with h_i replaced by h/2 and
    # h/4 (independent of the rebuild) gives A h and B h^3, and d(row)/dh = c (A + 3 B h^2);
    # at rest (v = 0) the cube law alone: 3 (8/7) (f(h) - f(h/2)) / h.
    pump = load_pump("eha-mbd7")
    cm = _compiled(pump, speed_rad_s)
    n = cm.clr.size
    y = _state(n, speed_rad_s)
    names = [f"pump.leakage.piston_clearance_m[{i}]" for i in range(n)]
    jac = field_jacobian(cm, 0.0, y, names, pump)
    f_h = _rhs(cm, y)[0]
    for i in range(n):
        h = cm.clr[i]
        parts = []
        for h_i in (0.5 * h, 0.25 * h):
            clr = cm.clr.copy()
            clr[i] = h_i
            parts.append(_rhs(cm._replace(clr=clr), y)[0])
        u = f_h - parts[0]  # c (A h / 2 + 7/8 B h^3)
        w = parts[0] - parts[1]  # c (A h / 4 + 7/64 B h^3)
        bh3 = (u - 2.0 * w) * 64.0 / 42.0
        ah = 2.0 * (u - 0.875 * bh3)
        expected = (ah + 3.0 * bh3) / h  # c (A + 3 B h^2)
        row = L.P0 + i
        assert abs(u[row]) > 0.0
        # central difference at rel_step 1e-5: truncation ~ 1e-10 relative for the
        # polynomial law; 1e-7 allows the rounding of the differenced rows
        assert jac[row, i] == pytest.approx(expected[row], rel=1e-7)
        if speed_rad_s == 0.0:
            assert jac[row, i] == pytest.approx(3.0 * u[row] / (0.875 * h), rel=1e-7)
            assert abs(ah[row]) < 1e-9 * abs(bh3[row])  # no Couette term at rest
        else:
            # the Couette term matters at speed: the cube law alone would be off
            assert abs(ah[row]) > 1e-3 * abs(bh3[row])
        # the other chambers do not see piston i's gap
        others = [L.P0 + j for j in range(n) if j != i]
        assert np.all(jac[others, i] == 0.0)


# ------------------------------------------------------------------ derived slots follow
def _packed_slope(pump, path, rel=1e-6, **kw):
    """d(prm)/d(field) of the packing itself (build_arrays of two overridden sets)."""
    sec, key = path.split(".")
    v = float(getattr(getattr(pump, sec), key))
    h = rel * v
    hi = build_arrays(pump.with_overrides({path: v + h}), **kw).prm
    lo = build_arrays(pump.with_overrides({path: v - h}), **kw).prm
    return (hi - lo) / (2.0 * h)


def test_film_derivative_follows_the_bridge_slot_the_packed_one_misses():
    # leakage.plate_film_m is the source of film_reference_m and of the derived
    # bridge_min_angle_rad = h / ((r2 + r3) / 2) (parameters.PARAMETERS): the field
    # derivative is the chain rule over both packed slots; holding the bridge slot (the packed
    # derivative of issue 10's closing note) was off by about half of the largest entry
    pump = load_pump("eha-mbd7")
    cm = _compiled(pump)
    y = _state(cm.clr.size, 900.0)
    jf = field_jacobian(cm, 0.0, y, ["pump.leakage.plate_film_m"], pump)[:, 0]
    jp = parameter_jacobian(cm, 0.0, y, ["film_reference_m", "bridge_min_angle_rad"])
    g = pump.geometry
    chain = jp[:, 0] + jp[:, 1] / (0.5 * (g.r2_m + g.r3_m))
    scale = np.max(np.abs(jf))
    # two independent central differences at 1e-5: agreement to 1e-7 of the column
    np.testing.assert_allclose(jf, chain, rtol=0, atol=1e-7 * scale)
    # the old behaviour (bridge slot held) is far off: > 10 % of the column (0.54 measured)
    assert np.max(np.abs(jf - jp[:, 0])) > 0.1 * scale


CHAIN_FIELDS = [
    "leakage.plate_film_m",  # film_reference_m, bridge_min_angle_rad
    "geometry.piston_diameter_m",  # piston_area_m2, piston_radius_m
    "geometry.r2_m",  # r2_m, both land shape factors, bridge angle, hydrostatic table
    "bearings.load_offset_m",  # bearing_near_share, bearing_far_share
    "geometry.slot_a_end_rad",  # slot_a_end_rad, kidney_angle_rad (hydrostatic table)
]


@pytest.mark.parametrize("pid", ["eha-mbd7", "swash-10"])
def test_field_derivative_is_the_chain_rule_over_the_table(pid):
    # df/dfield = sum_j df/dprm_j dprm_j/dfield: the slopes of the packing differenced here,
    # the slot derivatives from parameter_jacobian (each slot alone); every listed field
    # feeds at least two slots (a derived one among them), checked
    pump = load_pump(pid)
    cm = _compiled(pump)
    y = _state(cm.clr.size, 900.0)
    names = [f"pump.{p}" for p in CHAIN_FIELDS]
    jf, jo = field_jacobian(cm, 0.0, y, names, pump, outputs=True)
    for k, path in enumerate(CHAIN_FIELDS):
        slope = _packed_slope(pump, path)
        slots = [L.PARAM_NAMES[j] for j in np.flatnonzero(slope)]
        assert len(slots) >= 2, (path, slots)
        pf, po = parameter_jacobian(cm, 0.0, y, slots, outputs=True)
        sl = slope[np.flatnonzero(slope)]
        scales = []
        for got, ref in ((jf[:, k], pf @ sl), (jo[:, k], po @ sl)):
            scale = np.max(np.abs(ref))
            scales.append(scale)
            # three central differences (1e-5, 1e-5, 1e-6): 1e-6 of the column's largest
            # entry covers their truncation and rounding (exact zeros where none acts: the
            # bearing shares move the shaft torque output, not a state of a speed drive)
            np.testing.assert_allclose(got, ref, rtol=0, atol=1e-6 * scale, err_msg=path)
        assert max(scales) > 0.0, path  # the field acts at all


# ------------------------------------------------------------------ independent rebuild
def _copy_with(pump, path, value):
    """The set with one field replaced by pydantic's model_copy (no override machinery)."""
    sec, key = path.split(".")
    section = getattr(pump, sec)
    if key.endswith("]"):
        key, idx = key[:-1].split("[")
        items = list(getattr(section, key))
        items[int(idx)] = value
        value = tuple(items)
    return pump.model_copy(update={sec: section.model_copy(update={key: value})})


REBUILD_FIELDS = [
    "leakage.plate_film_m",
    "leakage.piston_clearance_m[2]",
    "geometry.piston_diameter_m",
    "geometry.r3_m",
    "fluid.air_fraction",
    "circuit.case_volume_m3",
    "barrel.spring_preload_n",
]


@pytest.mark.parametrize("pid", ["eha-mbd7", "swash-10"])
def test_field_jacobian_matches_rebuilt_parameter_sets(pid):
    # the brief's independent check: two sets made with model_copy(update=...), packed with
    # build_arrays, evaluated; a 1e-4 relative central difference. Truncation of the larger
    # step ~1e-8 relative: tolerance 1e-5 of the column's largest entry (as test_parameters)
    pump = load_pump(pid)
    cm = _compiled(pump)
    y = _state(cm.clr.size, 900.0)
    names = [f"pump.{p}" for p in REBUILD_FIELDS]
    jac = field_jacobian(cm, 0.0, y, names, pump)
    for k, path in enumerate(REBUILD_FIELDS):
        sec, key = path.split(".")
        if key.endswith("]"):
            base, idx = key[:-1].split("[")
            v = float(getattr(getattr(pump, sec), base)[int(idx)])
        else:
            v = float(getattr(getattr(pump, sec), key))
        h = 1e-4 * v
        hi = _rhs(_compiled(_copy_with(pump, path, v + h)), y)[0]
        lo = _rhs(_compiled(_copy_with(pump, path, v - h)), y)[0]
        fd = (hi - lo) / (2 * h)
        scale = np.max(np.abs(fd))
        assert scale > 0.0, path
        np.testing.assert_allclose(jac[:, k], fd, rtol=0, atol=1e-5 * scale, err_msg=path)


def test_options_and_fluid_registry_fields():
    # ModelOptions.discharge_coefficient is the source of two slots (valves and kidney slots);
    # fluid.walther_b (registry viscosity constant) and bearing.k_z act through the packing
    # too; reference: dataclasses.replace + build_arrays here, 1e-4 central difference
    pump = load_pump("eha-mbd7")
    opts = ModelOptions()
    fl = fluid_properties(pump.fluid.name)
    cm = _compiled(pump)
    y = _state(cm.clr.size, 900.0)
    names = ["options.discharge_coefficient", "fluid.walther_b", "bearing.k_z"]
    jf, jo = field_jacobian(cm, 0.0, y, names, pump, outputs=True)
    from pumpfdi.physics.bearings import BEARINGS

    brg = BEARINGS[pump.bearings.type]
    for k, (kw, obj, key) in enumerate(
        [("options", opts, "discharge_coefficient"), ("fluid", fl, "walther_b"),
         ("bearing", brg, "k_z")]
    ):  # fmt: skip
        v = getattr(obj, key)
        h = 1e-4 * abs(v)
        res = [
            _rhs(_compiled(pump, **{kw: dataclasses.replace(obj, **{key: v + s * h})}), y)
            for s in (1.0, -1.0)
        ]
        for got, i in ((jf[:, k], 0), (jo[:, k], 1)):
            fd = (res[0][i] - res[1][i]) / (2 * h)
            scale = np.max(np.abs(fd))
            if i == 1:
                assert scale > 0.0, key  # every one of them moves an output (k_z: torque)
            np.testing.assert_allclose(got, fd, rtol=0, atol=1e-5 * scale, err_msg=key)
    # the discharge coefficient feeds both of its slots: not the slot derivative alone
    pj = parameter_jacobian(cm, 0.0, y, ["discharge_coefficient", "slot_discharge_coefficient"])
    np.testing.assert_allclose(jf[:, 0], pj.sum(axis=1), rtol=0, atol=1e-6 * np.abs(jf).max())
    assert np.max(np.abs(jf[:, 0] - pj[:, 1])) > 1e-3 * np.abs(jf[:, 0]).max()


def test_one_sided_stencil_at_a_schema_bound():
    # piston_eccentricity_ratio[i] <= eccentricity_max_ratio and air_fraction >= 0 are schema
    # rules: at the bound the central step leaves the schema, the second-order one-sided
    # stencil (Fornberg 1988) is used; reference: the packed central difference (no schema)
    base = load_pump("eha-mbd7")
    pump = base.with_overrides(
        {"leakage.piston_eccentricity_ratio[0]": base.leakage.eccentricity_max_ratio}
    )
    cm = _compiled(pump)
    y = _state(cm.clr.size, 900.0)
    jf = field_jacobian(cm, 0.0, y, ["pump.leakage.piston_eccentricity_ratio[0]"], pump)
    jp = parameter_jacobian(cm, 0.0, y, ["piston_eccentricity_ratio[0]"])
    scale = np.max(np.abs(jp))
    assert scale > 0.0
    # O(h^2) of both stencils at h = 9e-6: 1e-6 of the column
    np.testing.assert_allclose(jf[:, 0], jp[:, 0], rtol=0, atol=1e-6 * scale)
    dry = base.with_overrides({"fluid.air_fraction": 0.0})
    cm = _compiled(dry)
    jf = field_jacobian(cm, 0.0, y, ["pump.fluid.air_fraction"], dry)
    jp = parameter_jacobian(cm, 0.0, y, ["air_fraction"], rel_step=2e-6)
    # the zero field is stepped by rel_step x its schema bound (0.2): h = 2e-6 both ways
    np.testing.assert_allclose(jf, jp, rtol=0, atol=1e-5 * np.max(np.abs(jp)))


@pytest.mark.parametrize(
    ("name", "match"),
    [
        ("pump.leakage.plate_flim_m", "did you mean pump.leakage.plate_film_m"),
        ("leakage.plate_film_m", "named pump.leakage.plate_film_m"),
        ("pump.leakage.plate_film_um", "SI key pump.leakage.plate_film_m"),
        ("pump.geometry.piston_area_m2", "derived from other fields"),
        ("pump.geometry.kinematics", "not a number"),
        ("pump.geometry.n_pistons", "integer count"),
        ("pump.fluid.bulk_modulus_liquid_pa", r"not set in this set \(None\)"),
        ("pump.leakage.piston_clearance_m", r"name one item .*\[i\]"),
        ("pump.leakage.piston_clearance_m[7]", "out of range 0..6"),
        ("pump.leakage.plate_film_m[0]", "not an array"),
        ("bearing.moments", "not a number"),
        ("options.film_stiffnes_n_per_m", "did you mean options.film_stiffness_n_per_m"),
        ("shaft.inertia_kg_m2", "named pump.shaft.inertia_kg_m2"),
        ("model.prm", "unknown name space"),
        ("piston_clearance_m", "expected a source path"),
    ],
)
def test_bad_field_names_give_one_line(name, match):
    pump = load_pump("eha-mbd7")
    cm = _compiled(pump)
    y = _state(cm.clr.size, 900.0)
    with pytest.raises(PumpfdiError, match=match) as err:
        field_jacobian(cm, 0.0, y, [name], pump)
    assert "\n" not in str(err.value)
    assert name in str(err.value) or name.split(".")[0] in str(err.value)


def test_model_from_other_inputs_is_refused():
    pump = load_pump("eha-mbd7")
    cm = _compiled(pump.with_overrides({"leakage.plate_film_um": 17}))
    y = _state(cm.clr.size, 900.0)
    with pytest.raises(PumpfdiError, match="parameter vector differs"):
        field_jacobian(cm, 0.0, y, ["pump.leakage.plate_film_m"], pump)
    with pytest.raises(PumpfdiError, match="rel_step"):
        field_jacobian(_compiled(pump), 0.0, y, ["pump.leakage.plate_film_m"], pump,
                       rel_step=math.inf)  # fmt: skip


def test_actuator_fields_against_the_rod_equation():
    # rod equation of the actuator load (rhs._load): m dv/dt = p_a A_a - p_b A_b - F - c v
    # - F_c tanh(v / v_t) - stops, nothing else depends on m or c:
    # d(dv/dt)/dm = -(dv/dt) / m and d(dv/dt)/dc = -v / m, in the rod-velocity row only
    pump = load_pump("eha-mbd7")
    cm = _compiled(pump, load=L.LOAD_ACTUATOR)
    n = cm.clr.size
    y = _state(n, 900.0)
    *_, i_xr, i_vr = L.offsets(n)
    y[[i_xr, i_vr]] = [0.01, 0.05]
    f = _rhs(cm, y)[0]
    act = cm.prm[[L.ACT_M, L.ACT_C]]
    jac = field_jacobian(cm, 0.0, y, ["actuator.mass_kg", "actuator.viscous_n_s_m"], pump)
    assert f[i_vr] != 0.0
    # central differences at 1e-5: 1/m is smooth, truncation 1e-10 relative; c v is linear
    assert jac[i_vr, 0] == pytest.approx(-f[i_vr] / act[0], rel=1e-8)
    assert jac[i_vr, 1] == pytest.approx(-y[i_vr] / act[0], rel=1e-8)
    assert np.count_nonzero(jac[:, 0]) == 1 and np.count_nonzero(jac[:, 1]) == 1


@pytest.mark.parametrize("speed_rad_s", [0.0, 900.0])
def test_field_derivative_of_the_leakage_conductances(speed_rad_s):
    # the conductances the diagnosis health mapping is computed from (leakage_conductances):
    # G_i = pi r h_i^3 (1 + 1.5 eps^2) / (6 eta L) (003 eq. 3), eps = e/h a ratio of the
    # speed: dG_i/dh_i = 3 G_i / h_i, dG_i/dL = -G_i / L, nothing for j != i; the port-A
    # drain G_pc + sum_i f_i (G_gap,i + G_land,i) then moves by f_i 3 G_i / h_i
    from pumpfdi.prototype import field_derivative, leakage_conductances

    pump = load_pump("eha-mbd7")
    n = pump.geometry.n_pistons

    def conductances(inputs):
        lc = leakage_conductances(
            inputs.pump, TEMP_K, speed_rad_s, options=inputs.options, angle_points=360
        )
        return np.array([*lc.piston_gap_m3_s_pa, lc.port_drain_m3_s_pa("a")])

    lc = leakage_conductances(pump, TEMP_K, speed_rad_s, angle_points=360)
    g = np.array(lc.piston_gap_m3_s_pa)
    h = np.array(pump.leakage.piston_clearance_m)
    names = [f"pump.leakage.piston_clearance_m[{i}]" for i in range(n)]
    d = field_derivative(conductances, [*names, "pump.geometry.piston_length_m"], pump)
    # central differences at 1e-5 of a cubic: truncation 1e-10 relative
    np.testing.assert_allclose(np.diag(d[:n, :n]), 3.0 * g / h, rtol=1e-8)
    assert np.all(d[:n, :n][~np.eye(n, dtype=bool)] == 0.0)
    np.testing.assert_allclose(d[:n, n], -g / pump.geometry.piston_length_m, rtol=1e-8)
    frac = np.array(lc.port_a_fraction)
    assert np.any(frac > 0.0)
    np.testing.assert_allclose(d[n, :n], frac * 3.0 * g / h, rtol=1e-8, atol=1e-30)


@pytest.mark.parametrize(
    "fault",
    ["piston_bore_wear", "piston_bore_wear_all", "distribution_plate_wear", "fluid_aeration",
     "refeed_check_valve_leak"],
)  # fmt: skip
def test_fault_severity_sensitivity_by_the_chain_rule(fault):
    # a fault's targets are override paths: "pump." + target names the field. The
    # sensitivity of the right-hand side to the severity s is then sum_k df/dfield_k
    # dfield_k/ds; reference: the faulted sets at s +- 1e-4 rebuilt by apply_fault.
    # (refeed_check_valve_leak drifts an unset optional from its nominal; at s = 0.5 it is set)
    from pumpfdi.faults import load_faults
    from pumpfdi.faults.apply import apply_fault, drifted_values

    spec = load_faults()[fault]
    nominal = load_pump("eha-mbd7")
    s, ds = 0.5, 1e-4
    pump = apply_fault(nominal, spec, s)
    cm = _compiled(pump)
    y = _state(cm.clr.size, 900.0)

    def values(sev):
        out = {}
        for path, v in drifted_values(nominal, spec, sev).items():
            if isinstance(v, tuple):  # "[*]": the whole per-piston tuple
                out.update({f"{path}[{i}]": float(x) for i, x in enumerate(v)})
            else:
                out[path] = float(v)
        return out

    hi, lo = values(s + ds), values(s - ds)
    paths = sorted(hi)
    slope = np.array([(hi[p] - lo[p]) / (2 * ds) for p in paths])
    jac = field_jacobian(cm, 0.0, y, [f"pump.{p}" for p in paths], pump)
    chain = jac @ slope
    f_hi = _rhs(_compiled(apply_fault(nominal, spec, s + ds)), y)[0]
    f_lo = _rhs(_compiled(apply_fault(nominal, spec, s - ds)), y)[0]
    fd = (f_hi - f_lo) / (2 * ds)
    scale = np.max(np.abs(fd))
    assert scale > 0.0  # the fault acts on the state derivative at this point
    # two central differences (field 1e-5 relative, severity 1e-4 of a range of 1): the
    # drift laws are smooth in s, 1e-5 of the column covers both truncations
    np.testing.assert_allclose(chain, fd, rtol=0, atol=1e-5 * scale)
