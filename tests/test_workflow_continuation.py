"""Continuation sweeps in a campaign: chains of runs, their ids, a failed point, the branch table and figure."""

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

from campaign.analysis.reduction import reduce_campaign, reduce_campaign_loop
from campaign.analysis.stopping import CONTINUED_RULE
from campaign.cli import main
from campaign.config import build_run_config
from campaign.config.campaign_file import check_campaign_config, load_schema
from campaign.errors import InputError
from campaign.figures.wefd import plot_wefd, sweep_jumps
from campaign.grid import expand_runs
from campaign.io import read_run, read_status
from campaign.runner import continue_from, run_scene

REPO = Path(__file__).resolve().parents[1]
SCHEMA = load_schema(REPO / "config" / "schema.yaml")


def _config(**region):
    base = {"name": "t", "periods": 30, "transient_periods": 10,
            "regions": [{"name": "sweep", "model": "modal", "amplitude": [0.01], "period_ratio": [0.9, 1.0, 1.1],
                         "numerics": {"damping": 0.02}, "continuation": "both"}]}
    base["regions"][0].update(region)
    return base


def test_a_continuation_region_is_one_chain_per_sweep_and_fixed_value():
    specs = expand_runs(_config())
    assert [(s.branch, s.period_ratio) for s in specs] == [
        ("from_rest", "0.9"), ("up", "1"), ("up", "1.1"), ("from_rest", "1.1"), ("down", "1"), ("down", "0.9")]
    for previous, spec in zip(specs, specs[1:]):
        if spec.branch != "from_rest":
            assert spec.start_from == previous.path and "--adaptive-stop" in spec.arguments()
            assert spec.config.record()["start_from"] == {"fingerprint": previous.fingerprint}
            assert spec.arguments()[spec.arguments().index("--ramp-periods") + 1] == "2"
    # the first point of a chain is the run from rest of the same point: one id, one file
    rest = expand_runs(_config(continuation="none"))
    assert specs[0].run_id == rest[0].run_id and specs[3].run_id == rest[2].run_id
    by_amplitude = expand_runs(_config(continuation="up", continuation_axis="amplitude", amplitude=[0.01, 0.02],
                                       period_ratio=[0.9, 1.1]))
    assert [(s.amplitude, s.period_ratio, s.branch) for s in by_amplitude] == [
        ("0.01", "0.9", "from_rest"), ("0.02", "0.9", "up"), ("0.01", "1.1", "from_rest"), ("0.02", "1.1", "up")]


def test_a_changed_point_changes_the_ids_of_its_chain_from_there_on_only():
    before = expand_runs(_config(continuation="up", period_ratio=[0.9, 1.0, 1.1, 1.2]))
    after = expand_runs(_config(continuation="up", period_ratio=[0.9, 1.0, 1.05, 1.2]))
    assert [a.run_id == b.run_id for a, b in zip(before, after)] == [True, True, False, False]
    assert before[3].period_ratio == after[3].period_ratio == "1.2"  # same point, new predecessor: reruns
    assert not {s.run_id for s in before} & {s.run_id for s in expand_runs(
        _config(continuation="up", period_ratio=[0.9, 1.0, 1.1, 1.2], numerics={"damping": 0.03}))}


def test_continuation_is_checked_naming_the_key():
    with pytest.raises(InputError, match=r"regions\[0\]\.continuation = 'both': needs fidelity fixed and model "
                                         r"modal or sph"):
        expand_runs(_config(model="linear"))
    with pytest.raises(InputError, match=r"regions\[0\]\.continuation = 'both': needs fidelity fixed"):
        expand_runs(_config(fidelity="auto"))
    with pytest.raises(InputError, match=r"regions\[0\]\.continuation = 'sideways': .*none, up, down"):
        check_campaign_config(_config(continuation="sideways"), SCHEMA)
    with pytest.raises(InputError, match=r"regions\[0\]\.continuation_axis = 'depth'"):
        check_campaign_config(_config(continuation_axis="depth"), SCHEMA)


def test_campaign_run_names_a_chain_point_as_the_grid_does_and_a_failed_point_ends_the_chain(tmp_path, capsys):
    config = _config(continuation="up", period_ratio=[0.9, 1.0, 1.1])
    numerics = tmp_path / "numerics.yaml"
    numerics.write_text(yaml.safe_dump({"modal": {"damping": 0.02}}))
    first, second, third = expand_runs(config)
    paths = [tmp_path / Path(s.path).name for s in (first, second, third)]
    common = ["--numerics", str(numerics), "--quiet"]
    assert main(["run", *first.arguments(), *common, "--out", str(paths[0])]) == 0
    assert main(["run", *second.arguments(), *common, "--start-from", str(paths[0]), "--dry-run",
                 "--out", str(paths[1])]) == 0
    assert yaml.safe_load(capsys.readouterr().out)["fingerprint"] == second.fingerprint
    assert main(["run", *second.arguments(), *common, "--start-from", str(paths[0]), "--out", str(paths[1])]) == 0
    attrs = read_run(paths[1]).attrs
    assert attrs["fingerprint"] == second.fingerprint and attrs["branch"] == "up"
    assert attrs["start_from_run"] == first.run_id and "adaptive_stop" in attrs
    # a point that failed: the next one is not run, and says why; so is the one after it
    failing = tmp_path / "failing.yaml"
    failing.write_text(yaml.safe_dump({"modal": {"damping": 0.02, "blowup_ratio": 0.001}}))
    broken = [tmp_path / f"broken-{k}.nc" for k in range(3)]
    assert main(["run", *first.arguments(), "--numerics", str(failing), "--quiet", "--out", str(broken[0])]) == 3
    for k in (1, 2):
        assert main(["run", *[second, third][k - 1].arguments(), "--numerics", str(failing), "--quiet",
                     "--start-from", str(broken[k - 1]), "--out", str(broken[k])]) == 3
    one, two = (read_status(p.with_name(p.name[:-3] + ".status.json"))["status"] for p in broken[1:])
    assert one.startswith("not run: the run it continues, broken-0, ended with: invalid: |beta_1| > 0.001 L")
    assert two.startswith("not run: the chain ended before broken-1 (the run it continues, broken-0")
    assert read_run(broken[2]).sizes["time"] == 0


@pytest.fixture(scope="module")
def sweeps(tmp_path_factory):
    """A/L = 0.01, T/T1 = 0.95 ... 0.98 up and down (default modal settings): a hysteresis loop."""
    folder = tmp_path_factory.mktemp("sweeps")
    ratios = [0.95, 0.96, 0.97, 0.98]
    for direction, order in (("up", ratios), ("down", ratios[::-1])):
        previous = None
        for r in order:
            config = build_run_config({"model": "modal", "amplitude": 0.01, "period_ratio": r, "periods": 200.0,
                                       "ramp_periods": None if previous is None else 2.0})
            if previous is not None:
                config = continue_from(config, previous)
            out = folder / f"{direction}-{r}.nc"
            assert run_scene(config, out, stopping=None if previous is None else CONTINUED_RULE).ok
            previous = out
    return folder


def test_the_wefd_table_of_sweeps_has_a_branch_dimension(sweeps, tmp_path):
    table = reduce_campaign([sweeps], tmp_path / "wefd.nc", transient_periods=100, workers=1)
    assert table["eta_max_mean"].dims == ("amplitude", "period_ratio", "branch", "probe")
    assert list(table["branch"].values) == ["from_rest", "up", "down"]
    eta5 = table["eta_max_mean"].sel(probe="eta5", amplitude=0.01)
    assert np.isfinite(eta5.sel(branch="from_rest").values).tolist() == [True, False, False, True]
    assert table["status"].sel(amplitude=0.01, branch="from_rest").values.tolist() == ["ok", "not run", "not run", "ok"]
    # inside the loop the down sweep stays on the upper branch, the up sweep on the lower one
    for r in (0.96, 0.97):
        assert eta5.sel(branch="down", period_ratio=r) > 2 * eta5.sel(branch="up", period_ratio=r)
    assert float(eta5.sel(branch="up", period_ratio=0.98)) == pytest.approx(
        float(eta5.sel(branch="from_rest", period_ratio=0.98)), rel=0.01)
    loop = reduce_campaign_loop([sweeps], transient_periods=100)
    np.testing.assert_allclose(loop["eta_max_mean"].values, table["eta_max_mean"].values, rtol=1e-12)
    csv = (tmp_path / "wefd.csv").read_text().splitlines()
    assert csv[0].startswith("amplitude,period_ratio,branch,probe") and "status" in csv[0]
    assert sum(",not run" in line for line in csv) == 4 * 5  # two points x two branches x five probes
    # the figure: both sweeps, a jump in each where the table has one
    ratio = table["period_ratio"].values
    assert [j[:2] for j in sweep_jumps(ratio, eta5.sel(branch="up").values, "up")] == [(0.97, 0.98)]
    assert [j[:2] for j in sweep_jumps(ratio, eta5.sel(branch="down").values, "down")] == [(0.96, 0.95)]
    fig = plot_wefd(0.01, {"sweep": table}, {})
    labels = fig.axes[0].get_legend_handles_labels()[1]
    assert "sweep: up sweep" in labels and "sweep: down sweep" in labels


def test_dry_run_of_the_hysteresis_campaign_chains_its_sweeps(tmp_path):
    config = yaml.safe_load((REPO / "config" / "hysteresis.yaml").read_text())
    specs = expand_runs(config)
    assert {s.branch for s in specs} == {"from_rest", "up", "down"}
    cmd = [sys.executable, "-m", "snakemake", "--snakefile", str(REPO / "Snakefile"), "--configfile",
           str(REPO / "config" / "hysteresis.yaml"), "--directory", str(tmp_path), "-n"]
    result = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stderr[-3000:]
    out = result.stdout + result.stderr
    runs = [int(line.split()[1]) for line in out.splitlines() if line.split()[:1] == ["run"]
            and len(line.split()) == 2 and line.split()[1].isdigit()]
    # modal: 2 amplitudes x 31 points from rest, and the up and down chains, whose first points are
    # runs from rest; SPH: the up and down chains over 2 x 16 points
    assert runs[0] == len({s.run_id for s in specs}) == 3 * 62 - 4 + 2 * 32
