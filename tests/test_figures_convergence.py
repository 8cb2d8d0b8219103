"""Pareto figure and preset chooser of a speed-accuracy study, on synthetic convergence tables."""

import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from campaign.errors import InputError
from campaign.fidelity.convergence import convergence_table
from campaign.figures.convergence import (_colours, closest_candidate, plot_convergence, preset_candidates, presets_frame,
                                          recommend_presets, row_errors)
from campaign.figures.snapshot import save_figure

REPO = Path(__file__).resolve().parents[1]
RATIOS = (1.044, 1.5)
F_INF = {1.044: 0.1, 1.5: 0.01}
COST = {10: 1.0, 20: 8.0, 40: 64.0}


def _wefd(means, ratios=RATIOS):
    shape = (1, len(ratios), 1)
    values = np.asarray(means, float).reshape(shape)
    return xr.Dataset(
        {"eta_max_mean": (("amplitude", "period_ratio", "probe"), values),
         "eta_max_std": (("amplitude", "period_ratio", "probe"), np.zeros(shape)),
         "regime": (("amplitude", "period_ratio"), np.full(shape[:2], "periodic-monochromatic", object))},
        coords={"amplitude": [0.01], "period_ratio": list(ratios), "probe": ["eta5"]},
    )


def _study():
    """Resolution series f(N) = f_inf (1 + 5 / N^2) (Richardson gives f_inf: errors 5 %, 1.25 %, 0.3125 %)
    and knob regions with chosen relative errors and costs (CPU s per simulated s)."""
    tables = {f"n{n}_a01": _wefd([F_INF[r] * (1 + 5.0 / n**2) for r in RATIOS]) for n in COST}
    costs = {(f"n{n}_a01", 0.01, r): (c, 100.0) for n, c in COST.items() for r in RATIOS}
    knobs = {  # region: (relative error per scene, cost per scene)
        "verlet_a01": ((0.02, -0.015), (5.0, 5.0)),      # within 3 %, cheaper than N = 20
        "modal_a01": ((0.08, 0.12), (0.01, 0.01)),       # cheapest, but 12 % at T/T1 = 1.5
        "noles_a01": ((0.001, 0.001), (0.5, math.nan)),  # one cost unknown: judged on the other
    }
    for region, (errors, cost) in knobs.items():
        tables[region] = _wefd([F_INF[r] * (1 + e) for r, e in zip(RATIOS, errors)])
        costs.update({(region, 0.01, r): (c, 50.0) for r, c in zip(RATIOS, cost) if math.isfinite(c)})
    return tables, costs


def test_chooser_picks_the_cheapest_configuration_within_each_budget():
    table = convergence_table(*_study())
    presets = recommend_presets(table, {"quick": 0.10, "eng": 0.03, "paper": 0.004, "impossible": 1e-4})
    assert presets["quick"].configuration == "noles"          # 0.1 % at 0.5 CPU s/s (its known cost)
    assert presets["quick"].cost == pytest.approx(0.5)
    assert presets["quick"].error == pytest.approx(0.001, rel=1e-9)
    assert presets["impossible"] is None
    without_noles = convergence_table(*_drop(_study(), "noles_a01"))
    presets = recommend_presets(without_noles, {"quick": 0.10, "eng": 0.03, "paper": 0.004, "impossible": 1e-4})
    assert presets["quick"].configuration == "n10"            # 5 % at 1 CPU s/s; modal's worst is 12 %
    assert presets["quick"].error == pytest.approx(0.05, rel=1e-9)
    assert presets["eng"].configuration == "verlet"           # 2 % at 5, cheaper than N = 20 at 8
    assert presets["eng"].error == pytest.approx(0.02, rel=1e-9) and presets["eng"].cost == pytest.approx(5.0)
    assert presets["paper"].configuration == "n40"            # 0.3125 % at 64
    assert presets["paper"].error == pytest.approx(5.0 / 1600, rel=1e-9)
    assert presets["paper"].references == ("richardson",) and (presets["paper"].scenes, presets["paper"].scenes_total) == (2, 2)
    frame = presets_frame(presets)
    assert list(frame["preset"]) == ["quick", "eng", "paper", "impossible"]
    assert frame["configuration"].iloc[-1] == "none meets the budget" and math.isnan(frame["cost_cpu_s_per_s"].iloc[-1])
    assert (frame["closest"] == "").all()                     # no closest given: nothing named


def test_where_no_configuration_meets_a_budget_the_closest_one_is_named_with_its_worst_scene():
    """n40 (0.3125 % at 64) has the smallest worst error of the qualifying configurations; verlet's
    worst (2 %) is at T/T1 = 1.044, modal's (12 %) at 1.5. Only the row without a preset names it."""
    table = convergence_table(*_drop(_study(), "noles_a01"))
    closest = closest_candidate(table)
    assert closest.name == "closest" and closest.configuration == "n40"
    assert closest.error == pytest.approx(5.0 / 1600, rel=1e-9) and closest.cost == pytest.approx(64.0)
    candidates = {c.configuration: c for c in preset_candidates(table)}
    assert candidates["verlet"].worst_scene == (0.01, 1.044) and candidates["modal"].worst_scene == (0.01, 1.5)
    frame = presets_frame(recommend_presets(table, {"eng": 0.03, "impossible": 1e-4}), closest)
    assert frame["closest"].iloc[0] == ""
    scene = f"A/L 0.01, T/T1 {closest.worst_scene[1]:g}"    # n40's two errors are equal up to rounding
    assert frame["closest"].iloc[1] == f"n40: worst error 0.3 % at {scene}, 64 CPU s per simulated s"
    assert frame["worst_scene"].iloc[0] == "A/L 0.01, T/T1 1.044" and frame["worst_scene"].iloc[1] == ""
    assert closest_candidate(table, min_scenes=3) is None     # two scenes in the study: nothing qualifies


def test_a_configuration_whose_run_broke_a_stated_bound_is_not_recommended():
    """verlet is the engineering preset (2 % at 5 CPU s/s) until one of its runs gains energy beyond
    the stated bound: then N = 20 (1.25 % at 8) is; a run "not checked" excludes nothing."""
    tables, costs = _drop(_study(), "noles_a01")
    tables["verlet_a01"]["bounds_broken"] = (("amplitude", "period_ratio"),
                                             np.array([["none", "not checked"]], dtype=object))
    assert recommend_presets(convergence_table(tables, costs), {"eng": 0.03})["eng"].configuration == "verlet"
    tables["verlet_a01"]["bounds_broken"] = (("amplitude", "period_ratio"),
                                             np.array([["none", "energy_budget_fraction"]], dtype=object))
    table = convergence_table(tables, costs)
    assert row_errors(table).groupby("configuration")["broke_bounds"].any().to_dict() == {
        "modal": False, "n10": False, "n20": False, "n40": False, "verlet": True}
    assert recommend_presets(table, {"eng": 0.03})["eng"].configuration == "n20"
    labels = [t.get_text() for t in plot_convergence(table).legends[0].get_texts()]
    assert "run broke a stated stability bound (never a preset)" in labels


def _drop(study, region):
    tables, costs = study
    return ({k: v for k, v in tables.items() if k != region}, {k: v for k, v in costs.items() if k[0] != region})


def test_nan_errors_and_the_finest_fallback():
    """Two resolutions only: no Richardson, errors against the finest (whose own error is unknown,
    so it is never recommended); a configuration without a measured error or cost never qualifies."""
    tables, costs = _drop(_drop(_study(), "n40_a01"), "noles_a01")
    tables["cheap_a01"] = _wefd([0.1, 0.01])
    costs.update({("cheap_a01", 0.01, r): (math.nan, 1.0) for r in RATIOS})  # no benchmark: cost unknown
    tables["extra_a01"] = _wefd([0.2], ratios=(0.55,))        # a scene without a resolution series
    costs[("extra_a01", 0.01, 0.55)] = (0.1, 1.0)
    table = convergence_table(tables, costs)
    frame = row_errors(table)
    assert set(frame["reference"]) == {"finest", "none"}
    assert frame.loc[frame["region"] == "extra_a01", "error"].isna().all()
    finest = frame[frame["region"] == "n20_a01"]
    assert finest["is_reference"].all() and finest["error"].isna().all()
    n10 = frame[frame["region"] == "n10_a01"]["error"].to_numpy()
    assert n10 == pytest.approx([(1 + 5 / 100) / (1 + 5 / 400) - 1] * 2, rel=1e-9)
    presets = recommend_presets(table, {"tight": 0.03, "tighter": 0.02})
    # n10 is 3.7 % off N = 20, verlet 2.7 % (0.985 / 1.0125); n20 has no measured error, cheap no cost
    assert presets["tight"].configuration == "verlet"
    assert presets["tight"].error == pytest.approx(1 - 0.985 / 1.0125, rel=1e-9)
    assert presets["tight"].references == ("finest",) and (presets["tight"].scenes, presets["tight"].scenes_total) == (2, 3)
    assert presets["tighter"] is None
    with pytest.raises(InputError, match="budgets"):
        recommend_presets(table, {"bad": math.nan})


def test_figure_is_written_with_one_panel_per_scene_and_knob_joined_to_its_resolution(tmp_path):
    table = convergence_table(*_study())
    fig = plot_convergence(table, {"verlet_a01": 20, "noles_a01": 40, "modal_a01": None})
    axes = [ax for ax in fig.axes if ax.get_visible()]
    assert len(axes) == len(RATIOS)
    assert all("Richardson" in ax.get_title() for ax in axes)
    ax = axes[0]
    joins = [line for line in ax.lines if len(line.get_xdata()) == 2]
    # verlet (cost 5) joined to N = 20 (cost 8); noles (0.5) to N = 40 (64); modal joined to nothing
    assert sorted(tuple(line.get_xdata()) for line in joins) == [(8.0, 5.0), (64.0, 0.5)]
    series = [line for line in ax.lines if list(line.get_xdata()) == [COST[10], COST[20], COST[40]]]
    assert len(series) == 1 and list(series[0].get_ydata()) == pytest.approx([0.05, 0.0125, 0.003125], rel=1e-9)
    assert ax.get_xscale() == "log" and ax.get_yscale() == "log"
    assert "no cost" in " ".join(t.get_text() for t in axes[1].texts)  # noles has no cost at T/T1 = 1.5
    out = save_figure(fig, tmp_path / "convergence.png", dpi=60)
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_dry_run_of_the_convergence_target(tmp_path):
    cmd = [sys.executable, "-m", "snakemake", "--snakefile", str(REPO / "Snakefile"), "--configfile",
           str(REPO / "config" / "convergence.yaml"), "--directory", str(tmp_path), "-n", "convergence"]
    result = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stderr[-3000:]
    counts = {p[0]: int(p[1]) for p in (line.split() for line in result.stdout.splitlines())
              if len(p) == 2 and p[1].isdigit()}
    assert counts.get("convergence_table") == 1 and counts.get("convergence_figure") == 1


def test_a_configuration_measured_on_one_scene_only_does_not_qualify():
    """A knob whose second run failed (no WEFD point) rests on one scene: below min_scenes = 2 it is
    not recommended however small that one error, and with min_scenes = 1 it would be."""
    tables, costs = _drop(_study(), "noles_a01")
    tables["lucky_a01"] = _wefd([F_INF[RATIOS[1]] * 1.0001], ratios=(RATIOS[1],))
    costs[("lucky_a01", 0.01, RATIOS[1])] = (0.2, 1.0)
    table = convergence_table(tables, costs)
    assert recommend_presets(table, {"quick": 0.10})["quick"].configuration == "n10"
    assert recommend_presets(table, {"quick": 0.10}, min_scenes=1)["quick"].configuration == "lucky"
    with pytest.raises(InputError, match="min_scenes"):
        recommend_presets(table, min_scenes=0)


def test_knob_colours_stay_distinct_beyond_ten_knobs():
    """The study has more than ten knob configurations: each still gets its own colour."""
    for n in (3, 12, 20):
        colours = _colours({f"knob{i}" for i in range(n)})
        assert len(set(colours.values())) == n
