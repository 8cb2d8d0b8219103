"""campaign.figures for the campaign report: resonance lines, Duffing jumps, WEFD overlay, summary page."""

import numpy as np
import pytest

from campaign.figures.summary import rule_wall_times, summary_html
from campaign.figures.wefd import jump_segments, plot_wefd, resonance_lines
from campaign.io import build_wefd_dataset


def test_resonance_lines_match_the_natural_periods_of_the_seed_tank():
    lines = resonance_lines(0.35, 1.0)
    # docs/theory.md section 1: T2/T1 = 0.64042, T3/T1 = 0.51721
    assert lines["T1"] == 1.0
    assert lines["T3"] == pytest.approx(0.51721, abs=1e-5)
    assert lines["2 T3"] == pytest.approx(2 * 0.51721, abs=2e-5)
    assert lines["2 T2"] == pytest.approx(2 * 0.64042, abs=2e-5)


def test_jumps_connect_the_ends_of_stable_branches_only():
    ratio = np.arange(6.0)
    nan = np.nan
    upper = [1.0, 2.0, 3.0, 4.0, nan, nan]      # ends at index 3
    lower = [nan, nan, 0.5, 0.4, 0.3, 0.2]      # starts at index 2
    middle = [nan, nan, 0.9, 1.5, nan, nan]     # unstable
    branches = np.array([upper, lower, middle])
    stable = np.array([[1, 1, 1, 1, 0, 0], [0, 0, 1, 1, 1, 1], [0, 0, 0, 0, 0, 0]], bool)
    jumps = jump_segments(ratio, branches, stable)
    assert sorted(jumps) == [(2.0, 0.5, 3.0), (3.0, 4.0, 0.4)]  # jump up at the lower fold, down at the upper
    assert jump_segments(ratio, branches[:1]) == []             # a single branch never jumps


def _table(mean, status):
    shape = (1, 3, 1)
    return build_wefd_dataset(
        [0.03], [0.9, 1.0, 1.1], ["eta5"], [0.05], eta_max_mean=np.array(mean).reshape(shape),
        eta_max_std=np.full(shape, 0.01), n_maxima=np.full(shape, 20),
        regime=np.array([["periodic-monochromatic", "chaotic", "unclassified"]], dtype=object),
        model=np.full((1, 3), "sph", dtype=object), attrs={"fill_depth": 0.35, "tank_length": 1.0},
    ).assign(status=(("amplitude", "period_ratio"), np.array([status], dtype=object)))


def test_wefd_figure_marks_regimes_and_failed_runs():
    table = _table([0.1, 0.3, np.nan], ["ok", "ok", "time step below limit"])
    fig = plot_wefd(0.03, {"sph": table}, {}, probe="eta5")
    labels = sorted(fig.axes[0].get_legend_handles_labels()[1])
    assert labels == ["sph: chaotic", "sph: failed run", "sph: periodic-monochromatic"]
    assert fig.axes[0].get_ylim()[1] == pytest.approx(1.15 * 0.31)
    # an amplitude the table does not hold draws nothing from it
    assert plot_wefd(0.01, {"sph": table}, {}).axes[0].get_legend_handles_labels()[0] == []


def test_summary_lists_failures_and_rule_times(tmp_path):
    bench = tmp_path / "benchmarks" / "run" / "sph"
    bench.mkdir(parents=True)
    for name, seconds in (("a", 2.5), ("b", 4.0)):
        (bench / f"{name}.tsv").write_text(f"s\th:m:s\tmax_rss\n{seconds}\t0:00:0{int(seconds)}\t100\n")
    times = rule_wall_times(tmp_path / "benchmarks")
    assert times == {"run": [2.5, 4.0]}
    page = summary_html("demo", [{"name": "sph", "model": "sph", "amplitude": [0.03], "period_ratio": [1.0]}],
                        {"a": {"status": "ok", "wall_time": 2.5}, "b": {"status": "diverged <at> t = 3", "wall_time": 4}},
                        times)
    assert "2 runs, 1 failed" in page and "diverged &lt;at&gt; t = 3" in page
    assert "<td>run</td><td>2</td><td>6.5</td><td>3.25</td><td>4.00</td>" in page


def test_summary_flags_the_runs_that_broke_a_stated_bound():
    statuses = {"a": {"status": "ok", "bounds_broken": "none", "energy_budget_fraction": 0.01},
                "b": {"status": "ok", "bounds_broken": "energy_budget_fraction", "energy_budget_fraction": 0.18,
                      "volume_drift": 2e-4, "max_density_deviation": 0.0104},
                "d": {"status": "ok", "bounds_broken": "mass_deviation", "energy_budget_fraction": -0.2,
                      "volume_drift": -1e-4, "max_density_deviation": 0.009, "mass_deviation": 0.61},
                "c": {"status": "ok"}}  # a theory run: nothing to check
    page = summary_html("demo", [], statuses, {})
    assert "4 runs, 0 failed, 2 broke a stated stability bound" in page
    assert ("<tr><td>b</td><td>energy_budget_fraction</td><td>+0.18</td><td>+0.0002</td><td>0.0104</td><td></td>"
            "<td></td></tr>" in page)  # no still level, no mass measure (a status written before it)
    assert ("<tr><td>d</td><td>mass_deviation</td><td>-0.2</td><td>-0.0001</td><td>0.009</td><td></td>"
            "<td>0.61</td></tr>" in page)
    assert "<td>a</td><td>energy_budget_fraction" not in page and "energy_budget_fraction 0.05" in page
