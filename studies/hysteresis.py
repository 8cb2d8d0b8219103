"""Both branches of the resonance with continued modal sweeps, against the Duffing folds and from-rest runs.

For each A/L, the modal model (default settings: 61 modes, xi = 0.01, h/L = 0.35) is swept over
T/T1 = 0.90 ... 1.20 (step 0.01) upwards and downwards, each point continued from the previous
one's final state (``campaign run --start-from``, the adaptive stop with CONTINUED_RULE) and the
first from rest (the adaptive stop with DEFAULT_RULE); every point is also run from rest (the
adaptive stop with DEFAULT_RULE, the same tolerance 0.005). Each run's WEFD (mean per-period
maximum at eta5 over its trailing stop window) is compared with a reference on its own branch:
the run continued at the same forcing for REFERENCE_PERIODS more periods, reduced over the last
half. ``--tolerances`` repeats the study at other stop tolerances (both rules' ``tolerance``; the
windows stay), which gives each approach's cost at equal WEFD accuracy: the periods a sweep needs
at the loosest tolerance that keeps its points within a given error. A sweep's turning points are
where its WEFD jumps between neighbouring points (by a factor 1.5 or more:
``campaign.figures.wefd.sweep_jumps``, what the WEFD figure draws); the Duffing folds are
``campaign.theory.duffing.fold_period_ratios`` (m at the forcing frequency) with the same damping
and undamped. The cost is counted in forcing periods, what an SPH run would pay
(the modal runner integrates the whole ``--periods`` and cuts the series at the stop, so its wall
time barely changes).

Writes docs/studies/hysteresis.csv (one row per tolerance, amplitude and sweep: up, down,
from_rest) and prints the per-point numbers.

    python studies/hysteresis.py [--amplitudes 0.01,0.03] [--tolerances 0.005] [--out docs/studies/hysteresis.csv]
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

from campaign.analysis.maxima import per_period_maxima
from campaign.analysis.stopping import CONTINUED_RULE, DEFAULT_RULE
from campaign.analysis.window import select_window
from campaign.config import build_run_config
from campaign.figures.wefd import sweep_jumps
from campaign.io import read_run
from campaign.runner import continue_from, run_scene
from campaign.theory.coefficients import modal_coefficients
from campaign.theory.duffing import fold_period_ratios
from provenance import REPO, git_commit, number_list, stamp, write_rows

RATIOS = [round(0.90 + 0.01 * k, 2) for k in range(31)]
MAX_PERIODS = 300.0
REFERENCE_PERIODS = 200.0
PROBE = 1  # eta5
AMPLITUDES = [0.01, 0.03]
TOLERANCES = [0.005]  # the stop rules' own


def wefd(path: Path) -> float:
    """Mean per-period maximum at eta5 over the run's trailing stop window (or its last 100 periods)."""
    ds = read_run(path)
    period = float(ds.attrs["period"])
    n = int(round(float(ds.attrs["simulated_time"]) / period))
    start = float(ds.attrs.get("adaptive_stop_window_start", n - 100))
    window = select_window(ds["time"].values, period, start, min_periods=1)
    return float(per_period_maxima(ds["eta"].values[PROBE], window.edges).mean())


def run(folder: Path, name: str, amplitude: float, ratio: float, start: Path | None, rule) -> tuple[Path, float]:
    options = {"model": "modal", "amplitude": amplitude, "period_ratio": ratio, "periods": MAX_PERIODS}
    if start is not None:
        options["ramp_periods"] = 2.0
    config = build_run_config(options)
    if start is not None:
        config = continue_from(config, start)
    out = folder / f"{name}.nc"
    began = time.perf_counter()
    outcome = run_scene(config, out, stopping=rule)
    if not outcome.ok:
        raise SystemExit(f"{out.name}: {outcome.status}")
    return out, time.perf_counter() - began


def reference(folder: Path, path: Path) -> float:
    """WEFD of ``path``'s run continued at its own forcing for REFERENCE_PERIODS, over the last half."""
    ds = read_run(path)
    config = continue_from(build_run_config({"model": "modal", "amplitude": float(ds.attrs["amplitude"]),
                                             "period_ratio": float(ds.attrs["period_ratio"]),
                                             "periods": REFERENCE_PERIODS, "ramp_periods": 2.0}), path)
    out = folder / f"ref-{path.name}"
    run_scene(config, out)
    ref = read_run(out)
    period = float(ref.attrs["period"])
    window = select_window(ref["time"].values, period, REFERENCE_PERIODS / 2, min_periods=1)
    return float(per_period_maxima(ref["eta"].values[PROBE], window.edges).mean())


def sweep(folder: Path, amplitude: float, branch: str, tolerance: float) -> list[dict]:
    """One sweep (``up``, ``down`` or every point ``from_rest``) with both stop rules at ``tolerance``."""
    rest_rule = replace(DEFAULT_RULE, tolerance=tolerance)
    continued_rule = replace(CONTINUED_RULE, tolerance=tolerance)
    ratios = RATIOS if branch != "down" else RATIOS[::-1]
    rows, previous = [], None
    for ratio in ratios:
        continued = branch != "from_rest" and previous is not None
        path, wall = run(folder, f"{branch}-A{amplitude}-T{ratio}-tol{tolerance}", amplitude, ratio,
                         previous if continued else None, continued_rule if continued else rest_rule)
        attrs = read_run(path).attrs
        value = wefd(path)
        ref = reference(folder, path)
        rows.append({"ratio": ratio, "periods": int(attrs.get("adaptive_stop_periods", MAX_PERIODS)), "wall": wall,
                     "wefd": value, "error_pct": 100 * abs(value - ref) / ref, "continued": continued})
        previous = path
    return rows


def turning_points(rows: list[dict], direction: str) -> str:
    """The sweep's jumps (``campaign.figures.wefd.sweep_jumps``: neighbouring WEFD values a factor
    JUMP_FACTOR apart) as "T/T1 before -> after (eta5 before -> after)", or "none"."""
    ratio = np.array([r["ratio"] for r in rows])
    values = np.array([r["wefd"] for r in rows])
    jumps = sweep_jumps(ratio, values, "down" if direction == "down" else "up")
    return "; ".join(f"{a:.2f} -> {b:.2f} ({u:.3f} -> {v:.3f})" for a, b, u, v in jumps) or "none"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--amplitudes", type=number_list(float, 0.0, 0.3), default=AMPLITUDES,
                        help="comma-separated A/L, 0 to 0.3 (default 0.01,0.03)")
    parser.add_argument("--tolerances", type=number_list(float, 0.0, 1.0), default=TOLERANCES,
                        help="comma-separated stop tolerances, 0 to 1, to run the study at (default: the rules' 0.005)")
    parser.add_argument("--out", type=Path, default=REPO / "docs" / "studies" / "hysteresis.csv")
    args = parser.parse_args(argv)
    commit = git_commit()
    coeffs = modal_coefficients(1.0, 0.35, 9.81, 61)
    command = "python studies/hysteresis.py" + "".join(
        f" {flag} " + ",".join(f"{v:g}" for v in values)
        for flag, values, default in (("--amplitudes", args.amplitudes, AMPLITUDES),
                                      ("--tolerances", args.tolerances, TOLERANCES))
        if values != default)
    out_rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for tolerance, amplitude in ((t, a) for t in args.tolerances for a in args.amplitudes):
            folds = fold_period_ratios(coeffs, amplitude, 0.01, "forcing")
            undamped = fold_period_ratios(coeffs, amplitude, 0.0, "forcing")
            for branch in ("up", "down", "from_rest"):
                rows = sweep(Path(tmp), amplitude, branch, tolerance)
                cont = [r for r in rows if r["continued"]] or rows
                print(f"tolerance {tolerance} A/L {amplitude} {branch}: " + " ".join(
                    f"{r['ratio']:.2f}:{r['periods']}:{r['wefd']:.4f}:{r['error_pct']:.2f}%" for r in rows), flush=True)
                out_rows.append({
                    "tolerance": tolerance, "amplitude": amplitude, "sweep": branch, "points": len(rows),
                    "jumps": turning_points(rows, branch),
                    "duffing_folds_xi": " ".join(f"{f:.4f}" for f in folds) or "none",
                    "duffing_folds_undamped": " ".join(f"{f:.4f}" for f in undamped) or "none",
                    "periods_total": sum(r["periods"] for r in rows),
                    "periods_median": f"{np.median([r['periods'] for r in cont]):.0f}",
                    "periods_min": min(r["periods"] for r in cont), "periods_max": max(r["periods"] for r in cont),
                    "wall_s": f"{sum(r['wall'] for r in rows):.1f}",
                    "error_median_pct": f"{np.median([r['error_pct'] for r in rows]):.3f}",
                    "error_max_pct": f"{max(r['error_pct'] for r in rows):.3f}",
                })
    write_rows(args.out, stamp(out_rows, command, commit))
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
