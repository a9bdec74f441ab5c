"""Accuracy of ``pumpfdi diagnose`` on a held-out campaign, beside a plain random forest.

    python benchmarks/bench_diagnosis.py [--library signatures/eha-mbd7-diagnosis]
        [--heldout /tmp/pumpfdi-heldout.parquet] [--markdown out.md]
        [--healthy-set OTHER.parquet ...] [--glr-variant PER_CLASS,COVARIANCE]

The held-out campaign (benchmarks/heldout_campaign.py: 200 healthy runs, 8 faults x 20 runs,
40 pairs; severities, pistons, valves, temperatures, charge pressures and seeds not in the
library) is simulated once and cached (``--heldout``; simulated when the file is absent).
Everything is fitted on the library only; the held-out rows are only ever predicted, and no
setting here was chosen by looking at them.

Reported (markdown on stdout, ``--markdown`` writes it too):

- false alarms on the healthy runs (target <= 1 % at the 1 % setting), by temperature band;
- detection, isolation (top candidate; and "in the reported ambiguity group"), severity MAE and
  interval coverage by severity band (0.15-0.25, 0.25-0.5, 0.5-1), single faults and pairs;
- novelty: each fault in turn left out of the fit, its held-out runs must come out ``unknown``;
- the same library through a plain random forest on the raw indicators (no residuals);
- confusion matrices of the single faults;
- the detection limits of the single faults (``Diagnoser.detection_limits``);
- ``--healthy-set``: the false alarms on further healthy runs (a set no setting was tuned
  on), split at 55 degC;
- ``--novelty-from-grid``: the novelty threshold from the grid rows' cross-fitted scores
  (``diagnoser.NOVELTY_FROM_CALIBRATION`` off, the fit cached apart);
- ``--glr-variant``: the GLR's per-class standardisation and whitening
  (``diagnoser.GLR_PER_CLASS``, ``GLR_COVARIANCE``) set for this run only, the fit cached
  apart (a variant measured against the shipped setting, same library and campaign);
- the speed of one warm diagnosis of a 0.5 s pre-flight Run (``--speed``), as a ratio to the
  Run's own duration and to the indicator reduction alone, in the same process.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

HERE = Path(__file__).resolve().parent
BANDS = ((0.15, 0.25), (0.25, 0.5), (0.5, 1.0001))


def band_of(s: float) -> str:
    for lo, hi in BANDS:
        if lo <= s < hi:
            return f"{lo:g}-{min(hi, 1.0):g}"
    return "<0.15"


def truth_label(row: pd.Series) -> str:
    from pumpfdi.diagnosis.classify import label_of

    return label_of([f for f in (row["fault_1"], row["fault_2"]) if isinstance(f, str) and f])


def evaluate(model: Any, rows: pd.DataFrame) -> pd.DataFrame:
    """Diagnose every held-out row; one result row each."""
    from pumpfdi.diagnosis.api import diagnose_row

    out = []
    for _, r in rows.iterrows():
        d = diagnose_row(model, r)
        top = d.top
        amb = d.ambiguity[0]["faults"] if d.ambiguity else []
        single = top is not None and not isinstance(top.severity, tuple)
        out.append(
            {
                "case": r["case"],
                "truth": truth_label(r),
                "state": d.state,
                "top": top.fault if top else d.state,
                "prob": top.probability if top else math.nan,
                "severity": top.severity if single else math.nan,
                "lo": top.severity_interval[0] if single else math.nan,
                "hi": top.severity_interval[1] if single else math.nan,
                "group": "|".join(amb),
            }
        )  # fmt: skip
    return pd.DataFrame(out)


def md_table(df: pd.DataFrame, index: bool = True, fmt: str = "{:.3f}") -> str:
    """A DataFrame as a markdown table (no tabulate dependency)."""
    cols = ([df.index.name or ""] if index else []) + [str(c) for c in df.columns]
    lines = ["| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    for idx, row in df.iterrows():
        cells = [str(idx)] if index else []
        for v in row:
            cells.append(fmt.format(v) if isinstance(v, float) else str(v))
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def _wavg(nov: pd.DataFrame) -> float:
    return float(np.average(nov["unknown"], weights=nov["n"])) if len(nov) else math.nan


def _pct(x: float) -> str:
    return "n/a" if not math.isfinite(x) else f"{100 * x:.1f} %"


def summarise(ev: pd.DataFrame, held: pd.DataFrame) -> dict[str, Any]:
    df = ev.merge(
        held[["case", "severity_1", "severity_2", "temp_k", "fault_2", "speed_scale"]], on="case"
    )
    df["smax"] = np.fmax(df["severity_1"], df["severity_2"].fillna(0.0))
    df["kind"] = np.where(df["truth"] == "healthy", "healthy",
                          np.where(df["fault_2"].fillna("") != "", "pair", "single"))  # fmt: skip
    h = df[df["kind"] == "healthy"]
    res: dict[str, Any] = {"n": len(df), "far": float((h["state"] != "healthy").mean())}
    res["far_by_temp"] = {
        f"{lo}-{lo + 10} degC": float((g["state"] != "healthy").mean())
        for lo, g in h.groupby((h["temp_k"] - 273.15) // 10 * 10)
    }
    # diagnostic (not a target): the library has speed scales 0.95 and 1.05 only
    near = (h["speed_scale"] - 0.95).abs().clip(upper=(h["speed_scale"] - 1.05).abs()) <= 0.01
    res["far_near_library_speed"] = (float((h.loc[near, "state"] != "healthy").mean()),
                                     int(near.sum()))  # fmt: skip
    res["far_between_speeds"] = (float((h.loc[~near, "state"] != "healthy").mean()),
                                 int((~near).sum()))  # fmt: skip
    rows = []
    for kind in ("single", "pair"):
        k = df[df["kind"] == kind]
        for b, g in k.groupby(k["smax"].map(band_of)):
            det = g["state"] != "healthy"
            exact = g["top"] == g["truth"]
            in_group = exact | g.apply(lambda r: r["truth"] in r["group"].split("|"), axis=1)
            ok_sev = g[exact & g["severity"].notna()]
            err = (ok_sev["severity"] - ok_sev["severity_1"]).abs()
            cov = (ok_sev["severity_1"] >= ok_sev["lo"]) & (ok_sev["severity_1"] <= ok_sev["hi"])
            rows.append(
                {
                    "kind": kind, "band": b, "n": len(g), "detected": det.mean(),
                    "isolated": exact.mean(), "in_group": in_group.mean(),
                    "unknown": (g["state"] == "unknown").mean(),
                    "sev_mae": err.mean() if len(err) else math.nan,
                    "coverage": cov.mean() if len(cov) else math.nan,
                }
            )  # fmt: skip
    res["bands"] = pd.DataFrame(rows)
    singles = df[df["kind"] == "single"]
    res["confusion"] = pd.crosstab(singles["truth"], singles["top"])
    ge = df[(df["kind"] == "single") & (df["smax"] >= 0.25)]
    res["single_ge_025"] = {
        "detected": float((ge["state"] != "healthy").mean()),
        "isolated": float((ge["top"] == ge["truth"]).mean()),
        "sev_mae": float(
            (ge.loc[ge["top"] == ge["truth"], "severity"] - ge.loc[ge["top"] == ge["truth"],
             "severity_1"]).abs().mean()
        ),
    }  # fmt: skip
    return res


def baseline(lib: pd.DataFrame, held: pd.DataFrame) -> dict[str, Any]:
    """The plain random forest on the raw indicators of the same library."""
    from pumpfdi.diagnosis.classify import make_baseline_classifier
    from pumpfdi.diagnosis.diagnoser import candidate_features, row_labels

    cols = candidate_features(lib)
    y = row_labels(lib)
    rf = make_baseline_classifier().fit(lib[cols].to_numpy(float), y)
    pred = rf.predict(held.reindex(columns=cols).to_numpy(float))
    ev = pd.DataFrame(
        {
            "case": held["case"].to_numpy(),
            "truth": held.apply(truth_label, axis=1).to_numpy(),
            "state": np.where(pred == "healthy", "healthy", "faulty"),
            "top": pred,
            "prob": np.nan,
            "severity": np.nan,
            "lo": np.nan,
            "hi": np.nan,
            "group": "",
        }
    )
    return summarise(ev, held)


def novelty(
    lib: Any, held: pd.DataFrame, rate: float, only: list[str] | None = None
) -> pd.DataFrame:
    """Each fault left out of the fit in turn: its held-out single runs should be unknown.

    The models come through ``fitted`` (cached on disk like the main one, keyed by the code and
    the left-out fault), so ``precompute_novelty`` can fit them before a campaign exists."""
    from pumpfdi.diagnosis.api import DiagnosisOptions, fitted

    out = []
    faults = only or sorted(f for f in held["fault_1"].unique() if f)
    for f in faults:
        model = fitted(lib, DiagnosisOptions(false_alarm_rate=rate, exclude_faults=(f,)))
        rows = held[(held["fault_1"] == f) & (held["fault_2"].fillna("") == "")]
        ev = evaluate(model, rows).merge(rows[["case", "severity_1"]], on="case")
        for b, g in ev.groupby(ev["severity_1"].map(band_of)):
            out.append(
                {
                    "left_out": f,
                    "band": b,
                    "n": len(g),
                    "unknown": float((g["state"] == "unknown").mean()),
                    "faulty_as_other": float((g["state"] == "faulty").mean()),
                    "healthy": float((g["state"] == "healthy").mean()),
                }
            )
        print(f"  novelty: {f} done", file=sys.stderr)
    return pd.DataFrame(out)


def speed(lib: Any) -> str:
    """Warm time of one diagnosis of a 0.5 s pre-flight Run, against same-process baselines."""
    import pumpfdi
    from pumpfdi.diagnosis.api import fitted
    from pumpfdi.signatures import indicators

    run = pumpfdi.simulate("eha-mbd7", "preflight", temp_k=328.15, seed=4242)
    fitted(lib)
    pumpfdi.diagnose(run, lib)  # warm: fitted model loaded, code imported
    reps = 5
    t0 = time.perf_counter()
    for _ in range(reps):
        pumpfdi.diagnose(run, lib)
    t_diag = (time.perf_counter() - t0) / reps
    t0 = time.perf_counter()
    for _ in range(reps):
        indicators(run)
    t_ind = (time.perf_counter() - t0) / reps
    return (
        f"| one warm `pumpfdi.diagnose` of a {run.duration_s:.1f} s pre-flight Run | "
        f"{t_diag:.3f} s | {t_diag / run.duration_s:.2f}x the Run's duration | "
        f"{t_diag / t_ind:.2f}x `indicators(run)` alone ({t_ind:.3f} s) |"
    )


def report(res: dict[str, Any], title: str) -> list[str]:
    lines = [f"**{title}**: false alarms on {int(res['n'])} runs' healthy share: "
             f"{_pct(res['far'])}; by temperature: "
             + ", ".join(f"{k} {_pct(v)}" for k, v in res["far_by_temp"].items()), ""]  # fmt: skip
    a, na = res["far_near_library_speed"]
    b_, nb = res["far_between_speeds"]
    lines += [f"Diagnostic split of the healthy runs by speed scale: within 0.01 of the library's "
              f"0.95/1.05: {_pct(a)} of {na}; between them: {_pct(b_)} of {nb}.", ""]  # fmt: skip
    b = res["bands"].copy()
    lines.append("| kind | severity band | runs | detected | isolated (top) | in ambiguity "
                 "group | unknown | severity MAE | interval coverage |")  # fmt: skip
    lines.append("|---|---|---|---|---|---|---|---|---|")
    for _, r in b.iterrows():
        lines.append(
            f"| {r['kind']} | {r['band']} | {r['n']} | {_pct(r['detected'])} | "
            f"{_pct(r['isolated'])} | {_pct(r['in_group'])} | {_pct(r['unknown'])} | "
            f"{'n/a' if not math.isfinite(r['sev_mae']) else f'{r.sev_mae:.3f}'} | "
            f"{_pct(r['coverage'])} |"
        )
    s = res["single_ge_025"]
    lines += ["", f"Single faults at severity >= 0.25: detected {_pct(s['detected'])}, isolated "
              f"{_pct(s['isolated'])}, severity MAE {s['sev_mae']:.3f}.", ""]  # fmt: skip
    return lines


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--library", default=str(HERE.parent / "signatures" / "eha-mbd7-diagnosis"))
    ap.add_argument("--heldout", type=Path, default=Path("/tmp/pumpfdi-heldout.parquet"))
    ap.add_argument("--markdown", type=Path)
    ap.add_argument("--rate", type=float, default=0.01)
    ap.add_argument("--no-novelty", action="store_true")
    ap.add_argument("--novelty-faults", nargs="*", help="faults left out in turn (default all)")
    ap.add_argument("--speed", action="store_true", help="also time one warm diagnosis")
    ap.add_argument(
        "--healthy-set",
        type=Path,
        nargs="*",
        default=[],
        help="further healthy runs (heldout_campaign rows): false alarms only",
    )
    ap.add_argument("--glr-variant", help="PER_CLASS,COVARIANCE of the GLR for this run")
    ap.add_argument(
        "--novelty-from-grid",
        action="store_true",
        help="novelty threshold from the grid rows' cross-fitted scores, not the faulty "
        "calibration runs (diagnoser.NOVELTY_FROM_CALIBRATION off for this run)",
    )
    args = ap.parse_args(argv)
    import pumpfdi
    from pumpfdi.diagnosis.api import DiagnosisOptions, fitted

    variant = ""
    if args.glr_variant:
        import os

        from pumpfdi.diagnosis import diagnoser
        from pumpfdi.diagnosis.api import _cache_dir
        from pumpfdi.diagnosis.glr import COVARIANCES, PER_CLASS

        per_class, _, cov = args.glr_variant.partition(",")
        if per_class not in PER_CLASS or cov not in COVARIANCES:
            ap.error(f"--glr-variant: PER_CLASS in {PER_CLASS}, COVARIANCE in {COVARIANCES}")
        diagnoser.GLR_PER_CLASS, diagnoser.GLR_COVARIANCE = per_class, cov  # type: ignore[misc]
        # the fit cache is keyed by the code, not these constants: a variant caches apart
        os.environ["PUMPFDI_CACHE_DIR"] = str(_cache_dir() / f"glr-{per_class}-{cov}")
        variant = f" (GLR variant per_class={per_class}, covariance={cov})"
    if args.novelty_from_grid:
        import os

        from pumpfdi.diagnosis import diagnoser
        from pumpfdi.diagnosis.api import _cache_dir

        diagnoser.NOVELTY_FROM_CALIBRATION = False  # type: ignore[misc]
        os.environ["PUMPFDI_CACHE_DIR"] = str(_cache_dir() / "novelty-from-grid")
        variant += " (novelty threshold from the grid rows)"

    if not args.heldout.is_file():
        sys.path.insert(0, str(HERE))
        import heldout_campaign

        heldout_campaign.main(["--out", str(args.heldout)])
    held = pd.read_parquet(args.heldout)
    lib = pumpfdi.open_library(args.library)
    t0 = time.perf_counter()
    model = fitted(lib, DiagnosisOptions(false_alarm_rate=args.rate))  # cached on disk
    t_fit = time.perf_counter() - t0
    ev = evaluate(model, held)
    ev.to_parquet(args.heldout.with_suffix(".eval.parquet"))
    ours = summarise(ev, held)
    rf = baseline(lib.table, held)
    lines = [
        f"Library `{Path(args.library).name}` ({len(lib.table)} cases), held-out campaign "
        f"{len(held)} runs; diagnoser fit (or cache load) {t_fit:.0f} s; false-alarm setting "
        f"{args.rate:g}{variant}.",
        "",
        f"Features selected: {len(model.features_)} of {len(model.candidates_)} "
        f"({', '.join(model.features_)}); conditions {', '.join(model.conditions_)}.",
        "",
    ]
    lines += report(ours, "pumpfdi diagnose")
    limits = model.detection_limits(model.submodel(tuple(model.features_)))
    lines += ["Detection limits (severity; `Diagnoser.detection_limits`): "
              + ", ".join(f"{k} {v:.2f}" for k, v in sorted(limits.items())), ""]  # fmt: skip
    for path in args.healthy_set:
        hs = pd.read_parquet(path)
        fa = (evaluate(model, hs)["state"] != "healthy").to_numpy()
        cold = (hs["temp_k"].to_numpy(dtype=float) - 273.15) < 55.0
        lines += [f"False alarms on the healthy set `{path.name}`: {_pct(float(fa.mean()))} of "
                  f"{len(fa)}; below 55 degC {_pct(float(fa[cold].mean()))} of {int(cold.sum())}, "
                  f"from 55 degC {_pct(float(fa[~cold].mean()))} of {int((~cold).sum())}.",
                  ""]  # fmt: skip
    lines += report(rf, "plain random forest, raw indicators, same library")
    lines += ["Confusion, single faults (rows: truth, columns: top candidate or state):", "",
              md_table(ours["confusion"]), "",
              "Random forest, same runs:", "", md_table(rf["confusion"]), ""]  # fmt: skip
    if not args.no_novelty:
        nov = novelty(lib, held, args.rate, args.novelty_faults)
        lines += ["Novelty (each fault left out of the fit; its held-out runs):", "",
                  md_table(nov, index=False), "",
                  f"Overall unknown: {_pct(_wavg(nov))}; at severity >= 0.25: "
                  f"{_pct(_wavg(nov[nov.band != '0.15-0.25']))}.", ""]  # fmt: skip
    if args.speed:
        lines += ["| what | time | ratio | ratio |", "|---|---|---|---|", speed(lib), ""]
    text = "\n".join(lines)
    print(text)
    if args.markdown:
        args.markdown.write_text(text + "\n", encoding="utf-8")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
