"""config/test.yaml through `snakemake --profile workflow/profiles/slurm` on a real one-node SLURM.

Marked slow and cluster: `make test-cluster` runs it (root, Debian's slurm and munge packages; see
tests/cluster/local_slurm.py). Every job must go through sbatch (the scheduler's own accounting
records show them with the region's threads, memory and runtime), and the WEFD tables and the
summary report must hold the same numbers as a local `--cores 2` run of the same campaign.
"""

import html.parser
import json
import os
import signal
import re
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import yaml

sys.path.insert(0, str(Path(__file__).resolve().parent))
from local_slurm import LocalSlurm, SchedulerError  # noqa: E402

from campaign.config.campaign_file import load_schema  # noqa: E402
from campaign.grid import NON_SPH_RUNTIME_MINUTES  # noqa: E402
from campaign.io import read_run, read_wefd  # noqa: E402

pytestmark = [pytest.mark.slow, pytest.mark.cluster]

REPO = Path(__file__).resolve().parents[2]
SNAKEMAKE = str(Path(sys.executable).parent / "snakemake")
CONFIG = yaml.safe_load((REPO / "config" / "test.yaml").read_text())
SCHEMA = load_schema(REPO / "config" / "schema.yaml")["properties"]
RESULTS = Path("results") / CONFIG["name"]


@pytest.fixture(scope="module", autouse=True)
def _selected(request):
    """Only where selected by marker (`make test-cluster`: -m cluster); `make test-all` skips, saying so."""
    expression = request.config.getoption("markexpr") or ""
    if "cluster" not in expression or "not cluster" in expression:
        pytest.skip("the cluster tests run with -m cluster (make test-cluster): root, Debian's SLURM")


@pytest.fixture(scope="module")
def slurm():
    try:
        with LocalSlurm() as cluster:
            yield cluster
    except SchedulerError as exc:  # one clear line, a failure, never a skip
        pytest.fail(f"the local SLURM cannot start: {exc}", pytrace=False)


def _snakemake(directory: Path, *extra: str) -> list[str]:
    # the documented command, run from the repository root; --directory keeps the results out of it
    return [SNAKEMAKE, "--profile", "workflow/profiles/slurm", "--configfile", "config/test.yaml",
            "--directory", str(directory), *extra]


@pytest.fixture(scope="module")
def local(tmp_path_factory) -> tuple[Path, float]:
    directory = tmp_path_factory.mktemp("local")
    start = time.monotonic()
    done = subprocess.run([SNAKEMAKE, "--cores", "2", "--configfile", "config/test.yaml", "--directory", str(directory)],
                          cwd=REPO, capture_output=True, text=True, timeout=900)
    assert done.returncode == 0, done.stderr[-4000:]
    return directory, time.monotonic() - start


@pytest.fixture(scope="module")
def on_slurm(slurm, tmp_path_factory) -> tuple[Path, float, str]:
    directory = tmp_path_factory.mktemp("slurm")
    start = time.monotonic()
    done = subprocess.run(_snakemake(directory), cwd=REPO, env=slurm.env, capture_output=True, text=True,
                          timeout=1800)
    wall = time.monotonic() - start
    assert done.returncode == 0, done.stderr[-6000:]
    return directory, wall, done.stdout + done.stderr


def _submitted(output: str) -> dict[str, str]:
    """SLURM job id -> Snakemake job, from the head's lines 'Job N has been submitted with SLURM jobid X'."""
    return dict((slurm_id, job) for job, slurm_id in
                re.findall(r"Job (\d+) has been submitted with SLURM jobid (\d+)", output))


def test_every_job_went_through_sbatch_with_its_resources(slurm, on_slurm):
    directory, _, output = on_slurm
    submitted = _submitted(output)
    records = {row["JobIDRaw"]: row for row in slurm.accounting()}
    assert submitted and set(submitted) <= set(records)
    mine = [records[job] for job in submitted]
    assert all(row["State"] == "COMPLETED" for row in mine), [(r["Comment"], r["State"]) for r in mine]
    assert all(row["Partition"] == slurm.partition and row["Account"] == slurm.account for row in mine)
    # no job ran outside the scheduler: Snakemake counted as many jobs as it submitted (but `all`)
    total = int(re.search(r"(\d+) of (\d+) steps \(100%\) done", output).group(2))
    assert len(submitted) == total - 1
    runs = [row for row in mine if row["Comment"].startswith("rule_run_wildcards_")]
    expected_runs = sum(len(np.atleast_1d(r["amplitude"])) * len(np.atleast_1d(r["period_ratio"]))
                        for r in CONFIG["regions"])
    assert len(runs) == expected_runs
    threads = CONFIG.get("threads", SCHEMA["threads"]["default"])
    mem = CONFIG.get("mem_mb", SCHEMA["mem_mb"]["default"])
    for row in runs:  # every region of config/test.yaml takes the campaign's values
        assert int(row["AllocCPUS"]) == threads
        assert row["ReqMem"] == f"{mem}M"
        assert row["Timelimit"] == f"{NON_SPH_RUNTIME_MINUTES // 60:02d}:{NON_SPH_RUNTIME_MINUTES % 60:02d}:00"
    (wefd,) = [row for row in mine if row["Comment"].startswith("rule_wefd_")][:1]
    assert wefd["ReqMem"] == "4000M"  # the profile's set-resources


def test_tables_and_report_equal_a_local_run(local, on_slurm):
    local_dir, _ = local
    cluster_dir, _, _ = on_slurm
    for region in [r["name"] for r in CONFIG["regions"]]:
        a = read_wefd(cluster_dir / RESULTS / "wefd" / f"{region}.nc")
        b = read_wefd(local_dir / RESULTS / "wefd" / f"{region}.nc")
        assert set(a.variables) == set(b.variables)
        for name in a.variables:
            np.testing.assert_array_equal(a[name].values, b[name].values, err_msg=f"{region}: {name}")
        assert (cluster_dir / RESULTS / "wefd" / f"{region}.csv").read_text() == \
            (local_dir / RESULTS / "wefd" / f"{region}.csv").read_text()
    assert _report_numbers(cluster_dir / RESULTS / "summary.html") == _report_numbers(local_dir / RESULTS / "summary.html")


def test_logs_are_where_the_docs_say(on_slurm):
    directory, _, output = on_slurm
    results = directory / RESULTS
    for run in (results / "runs").glob("*/*.status.json"):
        model, run_id = run.parent.name, run.name.removesuffix(".status.json")
        assert (results / "logs" / "run" / model / f"{run_id}.log").stat().st_size > 0
        assert (results / "benchmarks" / "run" / model / f"{run_id}.tsv").exists()
    # one log per job under results/<name>/logs/, as on a workstation
    assert len(list((results / "logs").rglob("*.log"))) == len(_submitted(output))
    assert list((directory / ".snakemake" / "log").glob("*.snakemake.log"))
    # the scheduler's own job logs: the plugin deletes those of successful jobs (failed ones stay,
    # test_scancel_and_drain_resume_from_the_checkpoint)
    assert not list((directory / ".snakemake" / "slurm_logs").rglob("*.log"))


def test_overhead_per_job(local, on_slurm, capsys):
    """Not a bound: the measured cost of the scheduler path, printed for docs/workflow.md."""
    _, local_wall = local
    _, cluster_wall, output = on_slurm
    jobs = len(_submitted(output))
    with capsys.disabled():
        print(f"\n[cluster] {jobs} jobs: --cores 2 {local_wall:.1f} s, SLURM profile {cluster_wall:.1f} s, "
              f"overhead {(cluster_wall - local_wall) / jobs:.1f} s per job")


class _Tables(html.parser.HTMLParser):
    def __init__(self):
        super().__init__()
        self.tables, self.text, self._cell = [], [], None

    def handle_starttag(self, tag, attrs):
        if tag == "table":
            self.tables.append([])
        elif tag == "tr":
            self.tables[-1].append([])
        elif tag in ("td", "th"):
            self._cell = ""

    def handle_endtag(self, tag):
        if tag in ("td", "th"):
            self.tables[-1][-1].append(self._cell.strip())
            self._cell = None

    def handle_data(self, data):
        if self._cell is not None:
            self._cell += data
        else:
            self.text.append(data)


def _report_numbers(path: Path):
    """The summary page without its wall times (they differ between any two runs)."""
    parser = _Tables()
    parser.feed(path.read_text())
    kept = []
    for table in parser.tables:
        header = table[0]
        drop = {i for i, name in enumerate(header) if name.startswith(("wall", "total (s)", "mean (s)", "max (s)"))}
        kept.append([[cell for i, cell in enumerate(row) if i not in drop] for row in table])
    text = re.sub(r"[\d.]+ s of job wall time", "", " ".join(parser.text))
    return text, kept


# -- faults ----------------------------------------------------------------------------------------

def _sph_campaign(tmp_path: Path) -> Path:
    """One SPH run (N = 10, 4 periods, a checkpoint every wall second), long enough to cancel."""
    config = yaml.safe_load((REPO / "config" / "test.yaml").read_text())
    config.update(name="faults", checkpoint_wall=1, theory={"models": ["linear"], "period_ratio": "0.9:1.1:0.1"},
                  figures={"probe": "eta5", "cases": []})
    config["regions"] = [{"name": "sph", "model": "sph", "amplitude": 0.01, "period_ratio": 1.044, "resolution": 10,
                          "periods": 4, "transient_periods": 1, "runtime": 20, "mem_mb": 1500}]
    path = tmp_path / "faults.yaml"
    path.write_text(yaml.safe_dump(config))
    return path


def _wait_for(predicate, timeout, what):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        value = predicate()
        if value:
            return value
        time.sleep(0.5)
    raise AssertionError(f"timed out waiting for {what}")


def test_scancel_and_drain_resume_from_the_checkpoint(slurm, tmp_path):
    configfile = _sph_campaign(tmp_path)
    reference, faulty = tmp_path / "reference", tmp_path / "faulty"
    done = subprocess.run([SNAKEMAKE, "--cores", "2", "--configfile", str(configfile), "--directory", str(reference)],
                          cwd=REPO, capture_output=True, text=True, timeout=900)
    assert done.returncode == 0, done.stderr[-4000:]
    command = [SNAKEMAKE, "--profile", "workflow/profiles/slurm", "--configfile", str(configfile),
               "--directory", str(faulty)]
    head = subprocess.Popen(command, cwd=REPO, env=slurm.env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                            text=True, start_new_session=True)
    try:
        runs = faulty / "results/faults/runs/sph"

        def running_sph():
            for job, _, state, comment in slurm.queue():
                if state == "RUNNING" and comment.startswith("rule_run_") and list(runs.glob("*.nc.ckpt")):
                    return job
            return None
        job = _wait_for(running_sph, 600, "the SPH job running with a checkpoint")
        slurm.run("scontrol", "update", f"nodename={slurm.node}", "state=drain", "reason=campaign-test")
        slurm.run("scancel", job)
        # the profile's retry is queued, and waits: the node is drained
        _wait_for(lambda: any(j != job and s == "PENDING" for j, _, s, _ in slurm.queue()), 300, "the retry queued")
        time.sleep(3)
        assert all(s == "PENDING" for _, _, s, _ in slurm.queue())
        slurm.run("scontrol", "update", f"nodename={slurm.node}", "state=resume")
        output, _ = head.communicate(timeout=900)
    finally:
        slurm.run("scontrol", "update", f"nodename={slurm.node}", "state=resume", check=False)
        if head.poll() is None:
            os.killpg(head.pid, signal.SIGKILL)
            head.wait()
            slurm.run("scancel", "-u", "root", check=False)
    assert head.returncode == 0, output[-6000:]
    records = [r for r in slurm.accounting() if r["Comment"].startswith("rule_run_wildcards_sph_")]
    assert [r["State"].split()[0] for r in records] == ["CANCELLED", "COMPLETED"], records
    assert all(r["Timelimit"] == "00:20:00" and r["ReqMem"] == "1500M" for r in records)
    (status,) = runs.glob("*.status.json")
    assert json.loads(status.read_text())["resumed_from_time"] > 0  # continued from its checkpoint
    (run,) = [p for p in runs.glob("*.nc") if not p.name.endswith(".snap.nc")]
    a, b = read_run(run), read_run(reference / "results/faults/runs/sph" / run.name)
    assert set(a.variables) == set(b.variables)
    for name in a.variables:
        np.testing.assert_array_equal(a[name].values, b[name].values, err_msg=name)
    # the cancelled job's scheduler log is kept (the plugin deletes only those of successful jobs)
    assert list((faulty / ".snakemake" / "slurm_logs").rglob(f"{records[0]['JobIDRaw']}.log"))


def _completed_runs(directory: Path) -> dict[str, float]:
    return {p.name: p.stat().st_mtime for p in (directory / RESULTS / "runs").glob("*/*.status.json")}


def test_kill_the_head_and_rerun(slurm, tmp_path):
    """The head dies mid-campaign (its jobs run on); the same command again redoes nothing completed."""
    directory = tmp_path / "killed"
    head = subprocess.Popen(_snakemake(directory), cwd=REPO, env=slurm.env, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL, start_new_session=True)
    try:
        _wait_for(lambda: len(_completed_runs(directory)) >= 1, 600, "a first run finished")
    finally:
        os.killpg(head.pid, signal.SIGKILL)
        head.wait()
    jobs_before = {r["JobIDRaw"] for r in slurm.accounting()}
    # what the head left running finishes on the cluster (docs/workflow.md: wait for it, or scancel it)
    _wait_for(lambda: not slurm.queue(), 600, "the killed head's jobs to end")
    done_before = _completed_runs(directory)
    assert done_before and not (directory / RESULTS / "summary.html").exists(), "the kill should land mid-campaign"
    unlock = subprocess.run(_snakemake(directory, "--unlock"), cwd=REPO, env=slurm.env, capture_output=True,
                            text=True, timeout=300)
    assert unlock.returncode == 0, unlock.stderr[-4000:]
    again = subprocess.run(_snakemake(directory), cwd=REPO, env=slurm.env, capture_output=True, text=True,
                           timeout=1800)
    assert again.returncode == 0, again.stderr[-6000:]
    after = _completed_runs(directory)
    assert len(after) == 5 and all(after[name] == mtime for name, mtime in done_before.items())
    rerun = [r for r in slurm.accounting() if r["JobIDRaw"] not in jobs_before]
    done_ids = {name.removesuffix(".status.json") for name in done_before}
    assert rerun and all(r["State"] == "COMPLETED" for r in rerun)  # the rest of the campaign, through sbatch
    assert not [r for r in rerun if r["Comment"].startswith("rule_run_")
                and any(r["Comment"].endswith(run_id) for run_id in done_ids)]
    assert (directory / RESULTS / "summary.html").exists()
