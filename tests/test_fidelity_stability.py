"""Stability at the extremes (issue 7): the row logic on synthetic inputs, the cheapest
cases at N = 10 (one stable, one that must stop with a named reason, the wall-time guard), the
workflow target, and every other case of the matrix as a slow test."""

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

from campaign.errors import InputError
from campaign.analysis.bounds import STILL_LEVEL_BOUND
from campaign.fidelity.stability import CASES, ROW_FIELDS, case_names, run_case, stability_table
from campaign.sph import SPHSettings

REPO = Path(__file__).resolve().parents[1]


# ----------------------------------------------------------------- rows, synthetic
def test_case_selection_and_unknown_names():
    assert case_names("all") == list(CASES)
    assert case_names(["roof", "resonant"]) == ["roof", "resonant"]
    for bad in ("some", ["roof", "rooff"]):
        with pytest.raises(InputError, match="stability.cases"):
            case_names(bad)
    with pytest.raises(InputError, match="case"):
        run_case("nope")


def test_every_case_is_documented_and_builds_its_scene_and_settings():
    for name, case in CASES.items():
        assert len(case.description) > 20, name
        scene = case.scene()
        settings = case.settings(12)
        assert settings.resolution == (case.resolution or 12)
        assert case.simulated_seconds(4.0) > 0
        assert scene.tank.fill_depth == case.fill_depth
    assert CASES["still-300s"].simulated_seconds(8.0) == 300.0


def test_table_has_one_entry_per_case_with_the_bounds():
    rows = [{k: (0.5 if k not in ("case", "outcome", "reason", "violated", "description", "dt_limited_by") else "x")
             for k in ROW_FIELDS} for _ in range(2)]
    rows[0]["case"], rows[1]["case"] = "a", "b"
    rows[1]["still_level_drift"] = math.nan
    table = stability_table(rows)
    assert list(table["case"].values) == ["a", "b"]
    assert np.isnan(table["still_level_drift"].values[1]) and table["time"].attrs["units"] == "s"
    assert table.attrs["bound_still_level_drift"] == STILL_LEVEL_BOUND
    with pytest.raises(InputError):
        stability_table([])


# ----------------------------------------------------------------- the cheapest cases, run
def test_c0_far_below_the_limit_stops_at_once_naming_reason_time_and_particle():
    row = run_case("c0-far-below", resolution=10, periods=1.0)
    assert row["outcome"] == "stopped"
    assert "weakly compressible rule broken" in row["reason"]
    assert row["time"] == 0.0 and row["step"] == 0
    assert 0 <= row["particle"] < row["particles_start"]
    # the hydrostatic lattice rho = rho0 exp(g (h - y) / c0^2) at the bottom row y = dr / 2
    c0, h, dr = CASES["c0-far-below"].numerics["sound_speed"], 0.35, 0.035
    assert row["max_density_deviation"] == pytest.approx(math.expm1(9.81 * (h - dr / 2) / c0**2), rel=1e-3)
    assert "max_density_deviation" in row["violated"].split(";")


def test_still_water_without_shifting_runs_stably_for_two_seconds():
    row = run_case("still-noshift", resolution=10, duration=2.0)
    assert row["outcome"] == "stable", row
    assert row["reason"] == "" and row["violated"] == ""
    assert row["time"] == pytest.approx(row["duration"]) == 2.0 and row["particle"] == -1
    assert row["particles_end"] == row["particles_start"] == 290 and row["particles_outside"] == 0
    assert abs(row["still_level_drift"]) <= STILL_LEVEL_BOUND
    assert row["dt_limited_by"] == "acoustic 1.00"


def test_the_wall_time_guard_ends_a_case_as_not_finished():
    row = run_case("still-300s", resolution=10, max_wall=1e-3)
    assert row["outcome"] == "not finished"
    assert "wall-time guard" in row["reason"]
    assert 0.0 < row["time"] < row["duration"] == 300.0


# ----------------------------------------------------------------- the workflow target
def _dry_run(tmp_path, stability):
    config = yaml.safe_load((REPO / "config" / "test.yaml").read_text())
    config["stability"] = stability
    path = tmp_path / "stability.yaml"
    path.write_text(yaml.safe_dump(config))
    cmd = [sys.executable, "-m", "snakemake", "--snakefile", str(REPO / "Snakefile"), "--configfile", str(path),
           "--directory", str(tmp_path), "-n", "stability_table"]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=300)


def test_stability_table_target_dry_runs_with_a_stability_section(tmp_path):
    result = _dry_run(tmp_path, {"resolution": 10, "periods": 2, "cases": ["resonant", "c0-far-below"]})
    assert result.returncode == 0, result.stderr[-3000:]
    out = result.stdout + result.stderr
    counts = {p[0]: int(p[1]) for p in (line.split() for line in out.splitlines()) if len(p) == 2 and p[1].isdigit()}
    assert counts.get("stability_case") == 2 and counts.get("stability_table") == 1


@pytest.mark.parametrize("section, message", [
    ({"cases": ["resonant", "nope"]}, "stability.cases = 'nope'"),
    ({"resolutoin": 10}, "stability.resolutoin = 10: unknown key"),
    ({"physics": "fast"}, "stability.physics = 'fast'"),
])
def test_bad_stability_section_stops_naming_the_key(tmp_path, section, message):
    result = _dry_run(tmp_path, section)
    assert result.returncode != 0 and message in result.stdout + result.stderr


def test_default_campaign_has_no_stability_jobs(tmp_path):
    cmd = [sys.executable, "-m", "snakemake", "--snakefile", str(REPO / "Snakefile"), "--configfile",
           str(REPO / "config" / "test.yaml"), "--directory", str(tmp_path), "-n"]
    result = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stderr[-3000:]
    assert "stability" not in result.stdout + result.stderr


# ----------------------------------------------------------------- the rest of the matrix (slow)
FAST = {"c0-far-below"}
RULE = "weakly compressible rule broken"
DT_FLOOR = "time step"

EXPECTED = {
    "resonant": ("stable", ""),
    "A0.05-T1": ("stable", ""),
    "A0.05-T0.5": ("stable", ""),
    "A0.05-T1.6": ("stable", ""),
    "coarsest-N10": ("stable", ""),
    "violent-300s": ("stable", ""),
    "still-noshift": ("stable", ""),
    "still-300s-mass-flux": ("stable", ""),
    "c0-limit": ("stable", ""),
    "c0-below": ("stopped", RULE),
    "c0-far-below": ("stopped", RULE),
    "cfl-acoustic-0.6": ("stable", ""),
    "cfl-acoustic-1.5": ("stable", ""),
    "cfl-diffusion-0.1": ("stopped", DT_FLOOR),
    "cfl-diffusion-0.2": ("stopped", RULE),
    "fill-0.1": ("stable", ""),
    "fill-0.6": ("stable", ""),
    "roof": ("stopped", RULE),
    "still-300s": ("violated", "energy_budget_fraction"),
    "forced-300s": ("violated", "energy_budget_fraction"),
    "forced-300s-mass-flux": ("violated", "energy_budget_fraction"),
}
"""The outcome each case must have with the reference preset's terms at N = 10, 8 periods: "stable"
(its full duration, every stated bound kept), "stopped" with the named reason (a fragment of the
SolverDivergence message), or "violated" with the named bound among those broken (the known
findings, KNOWN_VIOLATIONS). From docs/stability.md, the short cases re-run with
this test's solver (docs/testing.md says which), the 300 s cases as measured there. Beyond their limits
a named stop is what the matrix asks for: c0 at 0.7 and 0.3 of the rule (rule broken at 2.95 s and
at once), the uncapped diffusion factors 0.1 (dt floor at 3.49 s) and 0.2 (rule broken at 0.73 s),
the roof (rule broken at 1.03 s). The acoustic CFL 1.5 runs through with the reference terms (LES's
viscosity damps it; energy +0.043): with the auto terms (no LES) it stops, AUTO_EXPECTED."""

KNOWN_VIOLATIONS = {
    "still-300s": "particle shifting (sun2019) drives a slow circulation in still water (1.4 cm/s at N = 10) and "
                  "the particles' mean height rises steadily (+0.08 dr in 300 s) with their densities unchanged: "
                  "measured (solver of 2ba41ee, vicinity_shifting none, column probe) an energy gain of 0.82 of "
                  "the energy scale (bound 0.05) and a level drift of 0.022 dr (bound 0.1); with shifting off "
                  "(still-noshift) both stay within their bounds",
    "forced-300s": "the same lift under forcing: 300 s of the linear scene A/L = 0.01, T/T1 = 1.5 at N = 10 gain "
                   "+0.695 of the energy scale (bound 0.05; the balanced shifting law +0.401), slowing down (a "
                   "campaign run of the scene: +3.5, +2.8, +1.0, +0.85, +0.34, -0.09 J/m per 50 s) with the "
                   "probes' mean level within 0.005 dr (solver of 93bc456)",
    "forced-300s-mass-flux": "the masses carrying the shift's flux remove most of forced-300s's gain but not all: "
                             "+0.134 of the energy scale (bound 0.05; +0.145 with another order of sums, "
                             "sort_interval 49), against +0.695 with fixed masses (solver of 7b56d3f)",
}
"""Cases that break a stated bound with the reference preset's terms (issue 7 findings), expected
as "violated" with that bound (EXPECTED): a fixed solver turns them into failures that ask for this
list to shrink, and a case that stops or breaks another way fails too. All three are quiet scenes;
with the terms that follow the scene (physics="auto") they run without shifting and keep every
bound (AUTO_EXPECTED); docs/testing.md says which settings keep a 300 s run within bounds."""


def _check_outcome(row, expected):
    """``row`` ended as ``expected`` = (outcome, reason fragment or bound name)."""
    outcome, detail = expected
    summary = (row["outcome"], row["reason"], row["violated"], row["time"])
    assert row["outcome"] == outcome, summary
    if outcome == "stable":
        assert row["reason"] == "" and row["violated"] == "", summary
        assert row["time"] == pytest.approx(row["duration"]) and row["particle"] == -1
    elif outcome == "stopped":
        assert detail in row["reason"], summary
        assert 0.0 <= row["time"] < row["duration"] and row["step"] >= 0, summary
    else:
        assert detail in row["violated"].split(";"), summary
        assert row["time"] == pytest.approx(row["duration"]), summary


def test_every_case_has_an_expected_outcome():
    assert set(EXPECTED) == set(CASES)
    assert set(KNOWN_VIOLATIONS) == {name for name, (outcome, _) in EXPECTED.items() if outcome == "violated"}
    assert set(_auto_params()) <= set(AUTO_EXPECTED)
    assert EXPECTED["c0-far-below"] == ("stopped", RULE)  # test_c0_far_below_the_limit_stops_at_once_...


@pytest.mark.slow
@pytest.mark.parametrize("name", [name for name in CASES if name not in FAST])
def test_case_ends_as_expected(name):
    row = run_case(name, resolution=10, periods=8.0)
    json.dumps(row)  # a row is a plain record
    _check_outcome(row, EXPECTED[name])


AUTO_EXPECTED = {
    "A0.05-T1.6": ("stable", ""),
    "still-300s": ("stable", ""),
    "forced-300s": ("stable", ""),
    "cfl-acoustic-0.6": ("stable", ""),
    "cfl-acoustic-1.5": ("stopped", RULE),
    "fill-0.1": ("stable", ""),
}
"""The outcome of each distinct auto-terms run (``_auto_params``), from docs/stability.md ("With the terms that
follow the scene"): every case stable but the acoustic CFL 1.5, 2.5 times its limit, which stops on
the weakly compressible rule (at 4.59 s) without LES; still-300s (energy -0.005) and forced-300s
(+0.0275) keep every bound."""


def _auto_params():
    """The cases whose auto terms differ from the reference preset's, each distinct run once (the
    mass flux carries the shift's flux, so without shifting it is off: sph.model)."""
    seen, names = set(), []
    for name, case in CASES.items():
        auto = case.settings(10, physics="auto")
        runs = auto.replace(mass_flux=False) if auto.shifting == "none" else auto
        key = (case.amplitude, case.period_ratio, case.fill_depth, case.tank_height, case.periods, case.duration,
               tuple(sorted(runs.to_dict().items())))
        if auto != case.settings(10) and key not in seen and name not in FAST:
            seen.add(key)
            names.append(name)
    return names


@pytest.mark.slow
@pytest.mark.parametrize("name", _auto_params())
def test_case_with_auto_physics_ends_as_expected(name):
    """With the terms a fidelity: auto campaign gives each scene no case breaks a stated bound: the
    quiet long runs, which every shifting law breaks with fixed masses (KNOWN_VIOLATIONS), run
    without shifting."""
    row = run_case(name, resolution=10, periods=8.0, physics="auto")
    assert row["physics"].startswith("auto:")
    _check_outcome(row, AUTO_EXPECTED[name])


def test_auto_physics_follows_each_case_scene_under_its_own_settings():
    """physics="auto": the quiet cases (still water, the linear forced scene) run without shifting
    and LES, the violent ones keep the reference terms; a case's own settings stay overrides."""
    reference = SPHSettings.preset("reference", resolution=10)
    for name in ("still-300s", "forced-300s", "cfl-acoustic-0.6"):
        s = CASES[name].settings(10, physics="auto")
        assert s.shifting == "none" and s.les is False, name
    for name in ("violent-300s", "A0.05-T1", "A0.05-T0.5", "roof"):
        s = CASES[name].settings(10, physics="auto")
        assert s.shifting == reference.shifting and s.les is True, name
    assert CASES["forced-300s-mass-flux"].settings(10, physics="auto").mass_flux is True
    assert CASES["forced-300s"].settings(10, {"shifting": "sun2019_flow"}, physics="auto").shifting == "sun2019_flow"
    assert CASES["forced-300s"].settings(10).shifting == reference.shifting
    with pytest.raises(InputError, match="stability.physics"):
        CASES["resonant"].settings(10, physics="sometimes")


def test_matrix_wide_settings_yield_to_a_case_own():
    """A matrix-wide override (run_case numerics) applies to every case unless the case sets the
    same field: still-noshift stays a no-shift control under a shifting override."""
    base = {"shifting": "sun2019_balanced", "cfl_acoustic": 0.5}
    assert CASES["still-300s"].settings(10, base).shifting == "sun2019_balanced"
    control = CASES["still-noshift"].settings(10, base)
    assert control.shifting == "none" and control.cfl_acoustic == 0.5
    assert CASES["still-300s"].settings(10).shifting == SPHSettings.preset("reference", resolution=10).shifting
