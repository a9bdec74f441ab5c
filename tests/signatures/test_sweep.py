"""Sweep designs, case enumeration and content addresses (no simulation: fast)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from pumpfdi.errors import ConfigError
from pumpfdi.signatures.sweep import (
    SweepDesign,
    case_key,
    cases,
    load_design,
    parse_conditions,
    scaled_profile,
)

FAULTS = ["bearing_degradation", "fluid_aeration", "pressure_sensor_bias"]


def test_case_count_is_the_product_of_the_design() -> None:
    d = SweepDesign(
        severities=(0.0, 0.5, 1.0),
        pairs=True,
        pair_severities=(1.0,),
        seeds=(0, 1),
        conditions=({"temp_k": 313.15}, {"temp_k": 343.15}),
    )
    got = cases(d, FAULTS)
    # per condition and seed: 1 nominal + 3 faults x 2 severities above 0 + C(3,2) pairs x 1
    # (severity 0 is the nominal case, not repeated per fault) -> (1 + 6 + 3) x 2 x 2 = 40
    assert len(got) == 40
    assert sum(c.fault_mode == "nominal" for c in got) == 4
    assert {c.fault_mode for c in got if len(c.faults) == 2} == {
        "bearing_degradation__fluid_aeration",
        "bearing_degradation__pressure_sensor_bias",
        "fluid_aeration__pressure_sensor_bias",
    }


def test_mixed_severity_pairs_take_turns_over_the_conditions_and_keep_the_other_cases() -> None:
    conds = tuple({"temp_k": t} for t in (303.15, 318.15, 333.15, 348.15))
    kw = {"severities": (0.5, 1.0), "pairs": True, "pair_severities": (0.5,), "seeds": (0,)}
    base = SweepDesign(conditions=conds, **kw)
    mix = ((0.25, 0.75), (0.75, 0.25))
    mixed = SweepDesign(conditions=conds, pair_mixed_severities=mix, **kw)
    old, new = cases(base, FAULTS), cases(mixed, FAULTS)
    extra = [c for c in new if c not in old]
    # one extra case per pair (C(3,2) = 3) and condition (4); every base case is still there
    assert len(new) == len(old) + 12 and all(c in new for c in old)
    by_cond = {c.condition_id: {s for _, s in c.faults} for c in extra}
    # condition i takes entry i % 2: (0.25, 0.75) at c0 and c2, (0.75, 0.25) at c1 and c3
    firsts = [next(c.faults[0][1] for c in extra if c.condition_id == f"c{i}") for i in range(4)]
    assert firsts == [0.25, 0.75, 0.25, 0.75]
    assert all(v == {0.25, 0.75} for v in by_cond.values())
    assert SweepDesign.from_dict(mixed.to_dict()) == mixed
    with pytest.raises(ConfigError, match="pair_mixed_severities"):
        SweepDesign(pairs=True, pair_mixed_severities=((0.5, 1.5),))
    with pytest.raises(ConfigError, match="needs pairs = true"):
        SweepDesign(pair_mixed_severities=((0.25, 0.75),))


def test_unknown_fault_and_bad_values_are_one_line_errors() -> None:
    with pytest.raises(ConfigError, match="unknown fault 'nope'"):
        cases(SweepDesign(faults=("nope",)), FAULTS)
    with pytest.raises(ConfigError, match="severities"):
        SweepDesign(severities=(1.5,))
    with pytest.raises(ConfigError, match="repeated seed"):
        SweepDesign(seeds=(1, 1))
    with pytest.raises(ConfigError, match=r"conditions\.speed_rpm"):
        parse_conditions({"speed_rpm": [1000.0]})


def _keys(design: SweepDesign, profile: dict | None = None) -> list[str]:
    prof = profile or {"id": "p", "knots": {"time_s": [0.0, 1.0]}}
    return [
        case_key(
            c,
            params_hash="h",
            faulted_params_hash="h" + c.fault_mode,
            fault_definitions=[],
            profile=prof,
            design=design,
        )
        for c in cases(design, FAULTS)
    ]


def test_keys_are_unique_stable_and_follow_every_input(monkeypatch) -> None:
    d = SweepDesign(severities=(0.5, 1.0), seeds=(0, 1))
    keys = _keys(d)
    assert len(set(keys)) == len(keys)
    assert keys == _keys(SweepDesign(severities=(0.5, 1.0), seeds=(0, 1)))
    # the profile's content (not only its id), the settings and the code version enter the key
    assert _keys(d, {"id": "p", "knots": {"time_s": [0.0, 2.0]}})[0] != keys[0]
    assert _keys(SweepDesign(severities=(0.5, 1.0), seeds=(0, 1), rtol=1e-5))[0] != keys[0]
    import pumpfdi.signatures.registry as reg

    monkeypatch.setattr(reg, "INDICATORS_VERSION", "999.0.0")
    assert _keys(d)[0] != keys[0]


def test_design_toml_converts_edge_units(tmp_path: Path) -> None:
    f = tmp_path / "d.toml"
    f.write_text(
        '[sweep]\nfaults = ["fluid_aeration"]\nseeds = 2\nseverities = [1.0]\n'
        "[conditions]\ntemp_degc = [40.0, 60.0]\norifice_area_mm2 = 1.2\n",
        encoding="utf-8",
    )
    d = load_design(f, profile="constant")
    assert d.profile == "constant" and d.seeds == (0, 1)
    # 40 degC = 313.15 K, 1.2 mm2 = 1.2e-6 m2 (exact unit conversions)
    assert [c["temp_k"] for c in d.conditions] == pytest.approx([313.15, 333.15])
    assert d.conditions[0]["orifice_area_m2"] == pytest.approx(1.2e-6)
    f.write_text("[sweep]\nseed = 2\n", encoding="utf-8")
    with pytest.raises(ConfigError, match=r"d.toml: sweep.seed: unknown key"):
        load_design(f)


def test_speed_scale_keeps_the_profile_shape() -> None:
    from pumpfdi.prototype.profiles import load_profile

    p = load_profile("preflight")
    q = scaled_profile(p, 0.5)
    np.testing.assert_allclose(q.knots["speed_rad_s"], 0.5 * p.knots["speed_rad_s"])
    np.testing.assert_array_equal(q.knots["time_s"], p.knots["time_s"])
    c = scaled_profile(load_profile("constant"), 0.5)
    # constant profile: 10366 rpm (003 Fig. 7) halved
    assert c.operating_point["speed_rad_s"] == pytest.approx(0.5 * 10366.0 * math.pi / 30.0)


def test_nominal_seeds_scopes_and_features_of_a_design(tmp_path: Path) -> None:
    # healthy cases at their own seeds, scope variants rotated over a fault's cases, and the
    # feature blocks entering the case keys (diagnosis library design, issue 8)
    design = SweepDesign(
        faults=("piston_bore_wear", "fluid_aeration"),
        severities=(0.5, 1.0),
        seeds=(0,),
        nominal_seeds=(0, 1, 2, 3),
        conditions=({"temp_k": 313.15}, {"temp_k": 343.15}),
        scopes={"piston_bore_wear": ({"piston": 0}, {"piston": 3})},
    )
    got = cases(design, [*FAULTS, "piston_bore_wear"])
    # per condition: 4 nominal + 2 faults x 2 severities at seed 0 -> (4 + 4) x 2 = 16
    assert len(got) == 16
    assert sum(c.fault_mode == "nominal" for c in got) == 8
    pistons = [(c.condition_id, c.faults[0][1], c.scope_of("piston_bore_wear")["piston"])
               for c in got if c.fault_mode == "piston_bore_wear"]  # fmt: skip
    # condition 0 starts at variant 0, condition 1 at variant 1: each severity meets both
    assert pistons == [("c0", 0.5, 0), ("c0", 1.0, 3), ("c1", 0.5, 3), ("c1", 1.0, 0)]
    assert all(c.scopes == () for c in got if c.fault_mode == "fluid_aeration")
    # the design round-trips through its manifest form, and the TOML form reads the same
    assert SweepDesign.from_dict(design.to_dict()) == design
    toml = tmp_path / "d.toml"
    toml.write_text(
        '[sweep]\nfaults = ["piston_bore_wear", "fluid_aeration"]\nseverities = [0.5, 1.0]\n'
        "seeds = [0]\nnominal_seeds = 4\n[conditions]\ntemp_degc = [40.0, 70.0]\n"
        "[scopes]\npiston_bore_wear = [{piston = 0}, {piston = 3}]\n"
    )
    assert load_design(toml) == design
    # a design without the new fields keeps its old dictionary (and so its case keys)
    assert "scopes" not in SweepDesign().to_dict() and "features" not in SweepDesign().to_dict()
    c = got[0]
    prof = {"id": "p", "knots": {"time_s": [0.0, 1.0]}}
    kw = dict(params_hash="h", faulted_params_hash="h", fault_definitions=[], profile=prof,
              design=design)  # fmt: skip
    assert case_key(c, **kw) == case_key(c, **kw, features={})
    assert case_key(c, **kw) != case_key(c, **kw, features={"conditions": "conditions/1.0.0"})
    with pytest.raises(ConfigError, match=r"scopes\.fluid_aeration"):
        SweepDesign(scopes={"fluid_aeration": ()})


def test_a_design_with_feature_blocks_needs_their_hooks(tmp_path: Path) -> None:
    from pumpfdi.signatures.build import build_library

    design = SweepDesign(faults=("fluid_aeration",), seeds=(0,), features=("conditions",))
    with pytest.raises(ConfigError, match="block 'conditions' needs its feature hook"):
        build_library(design, tmp_path / "lib", progress=False)
    assert not (tmp_path / "lib").exists()  # refused before anything is written


def test_calibration_healthy_runs_lie_between_the_grid_levels(tmp_path: Path) -> None:
    # issue 8: healthy runs at conditions drawn between the grid's levels, on which a
    # detector's false-alarm threshold is set; adding them leaves every grid case and key as
    # it was (a library resumes with only the new cases to run)
    from pumpfdi.signatures.sweep import CALIBRATION_SEED0, calibration_cases

    grid = dict(
        faults=("fluid_aeration",), severities=(1.0,), seeds=(0,),
        conditions=tuple({"temp_k": t, "charge_pa": c, "speed_scale": 1.0}
                         for t in (303.15, 353.15) for c in (47e5, 53e5)),
    )  # fmt: skip
    base = SweepDesign(**grid)
    design = SweepDesign(**grid, calibration_healthy=50)
    got = cases(design, FAULTS)
    assert got[: len(cases(base, FAULTS))] == cases(base, FAULTS)
    cal = got[len(cases(base, FAULTS)) :]
    assert cal == calibration_cases(design) == calibration_cases(design)  # a fixed draw
    assert [c.condition_id for c in cal] == [f"k{i}" for i in range(50)]
    assert [c.seed for c in cal] == list(range(CALIBRATION_SEED0, CALIBRATION_SEED0 + 50))
    assert all(c.fault_mode == "nominal" for c in cal)
    t = np.array([c.condition["temp_k"] for c in cal])
    ch = np.array([c.condition["charge_pa"] for c in cal])
    assert 303.15 < t.min() < 310 and 346 < t.max() < 353.15  # spread over the box
    assert ch.min() > 47e5 and ch.max() < 53e5
    assert all(c.condition["speed_scale"] == 1.0 for c in cal)  # one level: kept
    assert len({round(x, 6) for x in t}) == 50  # none on the grid, none twice
    # manifest and TOML forms; the old dictionary without it
    assert SweepDesign.from_dict(design.to_dict()) == design
    assert "calibration_healthy" not in base.to_dict()
    toml = tmp_path / "d.toml"
    toml.write_text("[sweep]\ncalibration_healthy = 7\n")
    assert load_design(toml).calibration_healthy == 7
    toml.write_text('[sweep]\ncalibration_healthy = "many"\n')
    with pytest.raises(ConfigError, match=r"sweep\.calibration_healthy: an integer count"):
        load_design(toml)
    with pytest.raises(ConfigError, match=r"sweep\.calibration_healthy: -1 must be"):
        SweepDesign(calibration_healthy=-1)


def test_calibration_faulty_runs_lie_between_the_grid_levels_and_severities(
    tmp_path: Path,
) -> None:
    # issue 8: known faults (singles and pairs) at conditions and severities drawn between the
    # grid's, on which a novelty threshold is set; the grid and the healthy calibration runs
    # keep their cases and keys
    from pumpfdi.signatures.sweep import CALIBRATION_FAULTY_SEED0, calibration_faulty_cases

    grid = dict(
        faults=("fluid_aeration", "bearing_degradation", "pressure_sensor_bias"),
        severities=(0.2, 0.6, 1.0), seeds=(0,), pairs=True, calibration_healthy=5,
        conditions=tuple({"temp_k": t, "charge_pa": 50e5} for t in (303.15, 353.15)),
        scopes={"bearing_degradation": ({"bearing": 0},), "pressure_sensor_bias": (
            {"channel": "p_a_pa"}, {"channel": "p_b_pa"})},
    )  # fmt: skip
    base = SweepDesign(**grid)
    design = SweepDesign(**grid, calibration_faulty=400)
    got = cases(design, FAULTS)
    assert got[: len(cases(base, FAULTS))] == cases(base, FAULTS)
    cal = got[len(cases(base, FAULTS)) :]
    assert cal == calibration_faulty_cases(design, design.faults)  # a fixed draw
    assert [c.condition_id for c in cal] == [f"kf{i}" for i in range(400)]
    seed0 = CALIBRATION_FAULTY_SEED0
    assert [c.seed for c in cal] == list(range(seed0, seed0 + 400))
    n_faults = np.array([len(c.faults) for c in cal])
    assert set(n_faults) == {1, 2} and 0.4 < np.mean(n_faults == 2) < 0.6  # even odds
    sev = np.array([s for c in cal for _, s in c.faults])
    assert sev.min() >= 0.2 and sev.max() <= 1.0 and sev.min() < 0.23 and sev.max() > 0.97
    assert not np.isin(np.round(sev, 9), [0.2, 0.6, 1.0]).any()  # between the levels
    assert all(len({f for f, _ in c.faults}) == len(c.faults) for c in cal)  # two different
    t = np.array([c.condition["temp_k"] for c in cal])
    assert 303.15 < t.min() < 306 and 350 < t.max() < 353.15
    assert all(c.condition["charge_pa"] == 50e5 for c in cal)
    biased = [c for c in cal if "pressure_sensor_bias" in dict(c.faults)]
    channels = {c.scope_of("pressure_sensor_bias")["channel"] for c in biased}
    assert channels == {"p_a_pa", "p_b_pa"}  # scope variants drawn from the design's
    assert all(not c.scope_of("fluid_aeration") for c in cal)  # no variants: none set
    assert {c.fault_mode for c in cal if len(c.faults) == 1} == set(design.faults)
    # the manifest and TOML forms, and the errors
    assert SweepDesign.from_dict(design.to_dict()) == design
    assert "calibration_faulty" not in base.to_dict()
    toml = tmp_path / "d.toml"
    toml.write_text("[sweep]\ncalibration_faulty = 7\n")
    assert load_design(toml).calibration_faulty == 7
    with pytest.raises(ConfigError, match=r"sweep\.calibration_faulty: -1 must be"):
        SweepDesign(calibration_faulty=-1)
    with pytest.raises(ConfigError, match=r"sweep\.calibration_faulty: needs a severity > 0"):
        SweepDesign(severities=(0.0,), calibration_faulty=3)


def test_a_design_sets_single_channels_sensors(tmp_path: Path) -> None:
    # [sensors]: a fleet's transducer on a channel over the named set. It enters the case keys
    # (a library simulated with other sensors is another library) and the manifest form; a
    # design without it keeps its old dictionary and keys
    toml = tmp_path / "d.toml"
    toml.write_text(
        '[sweep]\nfaults = ["fluid_aeration"]\nseverities = [1.0]\nseeds = 1\n'
        "[sensors.p_acc_pa]\nnoise_std = 4e4\nresolution = 610.35\n",
        encoding="utf-8",
    )
    d = load_design(toml)
    assert d.sensor_overrides == {"p_acc_pa": {"noise_std": 4e4, "resolution": 610.35}}
    assert SweepDesign.from_dict(d.to_dict()) == d
    plain = SweepDesign(faults=d.faults, severities=d.severities, seeds=d.seeds)
    assert "sensor_overrides" not in plain.to_dict()
    assert _keys(d)[0] != _keys(plain)[0]
    other = SweepDesign(faults=d.faults, severities=d.severities, seeds=d.seeds,
                        sensor_overrides={"p_acc_pa": {"noise_std": 2e4}})  # fmt: skip
    assert _keys(other)[0] not in (_keys(d)[0], _keys(plain)[0])
    # bad input: one line naming the file and the key
    for body, match in (
        ("[sensors.p_nope_pa]\nnoise_std = 1.0\n", r"d.toml: sensors.p_nope_pa: not a measured"),
        ("[sensors.p_acc_pa]\nnoise = 1.0\n", r"d.toml: sensors.p_acc_pa.noise: unknown"),
        ("[sensors.p_acc_pa]\nnoise_std = -1.0\n", r"d.toml: sensors.p_acc_pa: noise_std"),
        ("[sensors]\np_acc_pa = 3.0\n", r"d.toml: sensors.p_acc_pa: a table"),
    ):
        toml.write_text('[sweep]\nfaults = ["fluid_aeration"]\n' + body, encoding="utf-8")
        with pytest.raises(ConfigError, match=match):
            load_design(toml)


def test_a_case_is_simulated_through_the_designs_sensors() -> None:
    # the [sensors] table reaches the simulation: the accumulator channel of a case carries
    # the design's 40 kPa noise instead of the typical 10 kPa (white noise read off the first
    # differences: within 10 % at 2000 samples)
    from pumpfdi.analysis.sensors import white_noise_std
    from pumpfdi.signatures.execute import simulate_case

    case = {"key": "k", "faults": [], "condition": {}, "condition_id": "c0", "seed": 3}
    noise = {}
    for over in ({}, {"p_acc_pa": {"noise_std": 4e4}}):
        d = SweepDesign(profile="constant", faults=("fluid_aeration",), severities=(1.0,),
                        seeds=(3,), sensor_overrides=over).to_dict()  # fmt: skip
        _, run = simulate_case({**d, "profile": "constant"}, case)
        noise[bool(over)] = white_noise_std(run["p_acc_pa"])
        assert run.meta["sensors"]["specs"]["p_acc_pa"]["noise_std"] == (4e4 if over else 1e4)
    assert noise[False] == pytest.approx(1e4, rel=0.1)
    assert noise[True] == pytest.approx(4e4, rel=0.1)


def test_the_source_digest_follows_code_not_docstrings_or_comments() -> None:
    # sources_digest hashes code_text: a docstring or comment edit keeps a library current, a
    # code edit (also inside a string) does not
    from pumpfdi.signatures.sweep import code_text

    src = (
        '"""Module doc."""\n\nX = "a # not a comment"  # a comment\n\n\n'
        "class K:\n"
        "    '''Class doc, 50 \u00b0C.'''\n\n"
        "    def f(self, y):\n"
        '        """Method doc\n        over two lines."""\n'
        "        return y + 1  # plus one\n"
    )
    base = code_text(src)
    assert "doc" not in base and "# a comment" not in base and "plus one" not in base
    assert '"a # not a comment"' in base and "return y + 1" in base
    edits_kept = (
        src.replace("Module doc.", "Module doc, edited."),
        src.replace("50 \u00b0C", "60 \u00b0C"),
        src.replace("over two lines.", "over\n        three lines."),
        src.replace("# plus one", "# plus one, i.e. the successor"),
        src.replace("\n\n\nclass", "\nclass"),
    )
    assert all(code_text(e) == base for e in edits_kept)
    edits_seen = (
        src.replace("y + 1", "y + 2"),
        src.replace("a # not", "b # not"),
        src.replace("    def f", "    @staticmethod\n    def f"),
    )
    assert all(code_text(e) != base for e in edits_seen)


def test_the_shipped_libraries_were_made_by_this_code() -> None:
    # a change of the code that makes the numbers (prototype, physics, indicators, ...) must
    # land with a rebuild of the shipped libraries (signatures/README.md), else every
    # diagnosis notes "library made by other model/indicator sources"
    import json

    from pumpfdi.resources import signatures_dir
    from pumpfdi.signatures.sweep import sources_digest

    for name in ("eha-mbd7", "eha-mbd7-diagnosis"):
        manifest = json.loads((Path(str(signatures_dir())) / name / "manifest.json").read_text())
        assert manifest["sources_sha256"] == sources_digest(), (
            f"signatures/{name} was built by other model sources: rebuild it"
        )
