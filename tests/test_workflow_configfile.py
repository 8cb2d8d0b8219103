"""The campaign file given is the whole campaign, and a campaign never writes into another's folder.

A repository-like working directory holds a copy of the default campaign (config/config.yaml) so
that a workflow which still loaded it would merge it in: a user's minimal file would then inherit
the default's figures and name and write into results/default/.
"""

import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from campaign.errors import InputError
from campaign.io.ownership import OWNER_FILE, claim_results_folder

REPO = Path(__file__).resolve().parents[1]

MINIMAL = {"name": "mine", "regions": [{"name": "a", "model": "modal", "amplitude": 0.02, "period_ratio": [0.9]}]}


def _workdir(tmp_path: Path) -> Path:
    work = tmp_path / "work"
    (work / "config").mkdir(parents=True)
    shutil.copy(REPO / "config" / "config.yaml", work / "config" / "config.yaml")
    return work


def _write(path: Path, config: dict) -> Path:
    path.write_text(yaml.safe_dump(config), encoding="utf-8")
    return path


def _snakemake(work: Path, *args: str) -> subprocess.CompletedProcess:
    cmd = [sys.executable, "-m", "snakemake", "--snakefile", str(REPO / "Snakefile"), "--directory", str(work),
           "--cores", "1", *args]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=300, cwd=work)


def _sweep(work: Path, *args: str) -> subprocess.CompletedProcess:
    cmd = [sys.executable, "-m", "campaign", "sweep", "--snakefile", str(REPO / "Snakefile"), "--directory",
           str(work), *args]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=300, cwd=work)


def test_a_minimal_file_is_the_whole_campaign(tmp_path):
    work = _workdir(tmp_path)
    mine = _write(work / "mine.yaml", MINIMAL)
    result = _snakemake(work, "-n", "--configfile", str(mine))
    out = result.stdout + result.stderr
    assert result.returncode == 0, out[-3000:]
    assert "results/mine/runs/modal/A0.02-T0.9-" in out
    assert "results/default" not in out
    assert "signals-" not in out  # the default campaign's figure cases are not inherited


def test_a_file_without_name_is_refused(tmp_path):
    work = _workdir(tmp_path)
    nameless = _write(work / "nameless.yaml", {k: v for k, v in MINIMAL.items() if k != "name"})
    result = _snakemake(work, "-n", "--configfile", str(nameless))
    assert result.returncode != 0
    assert "name = None: required key is missing" in result.stdout + result.stderr
    swept = _sweep(work, "--configfile", str(nameless), "--dry-run")
    assert swept.returncode == 2
    assert swept.stderr.strip().splitlines()[-1] == "campaign sweep: error: name = None: required key is missing"


def test_no_configfile_is_an_error_not_the_default_campaign(tmp_path):
    work = _workdir(tmp_path)
    result = _snakemake(work, "-n")
    assert result.returncode != 0
    assert "--configfile = None: required" in result.stdout + result.stderr
    swept = _sweep(work, "--dry-run")
    assert swept.returncode == 2 and "--configfile" in swept.stderr


def test_missing_or_broken_campaign_file_is_one_line(tmp_path):
    work = _workdir(tmp_path)
    missing = _sweep(work, "--configfile", str(work / "missing.yaml"), "--dry-run")
    assert missing.returncode == 2
    assert missing.stderr.strip() == f"campaign sweep: error: --configfile = '{work / 'missing.yaml'}': no such file"
    broken = work / "broken.yaml"
    broken.write_text("name: [unclosed\n", encoding="utf-8")
    result = _sweep(work, "--configfile", str(broken), "--dry-run")
    assert result.returncode == 2
    assert result.stderr.strip().splitlines() == [
        f"campaign sweep: error: --configfile = '{broken}': must be a YAML campaign file (ParserError)"]


def test_a_second_file_with_the_same_name_cannot_write_into_the_first_ones_folder(tmp_path):
    work = _workdir(tmp_path)
    first = _write(work / "first.yaml", MINIMAL)
    second = _write(work / "second.yaml", {**MINIMAL, "periods": 150})
    folder = work / "results" / "mine"
    claim_results_folder(folder, [first])
    sentinel = folder / "wefd" / "a.csv"
    sentinel.parent.mkdir(parents=True)
    sentinel.write_text("computed\n")
    swept = _sweep(work, "--configfile", str(second), "--cores", "1")
    assert swept.returncode == 2
    assert "results of the campaign file" in swept.stderr and str(first) in swept.stderr
    direct = _snakemake(work, "--configfile", str(second))
    assert direct.returncode != 0 and "results of the campaign file" in direct.stdout + direct.stderr
    assert sentinel.read_text() == "computed\n"
    assert json.loads((folder / OWNER_FILE).read_text())["configfiles"] == [str(first.resolve())]
    # the owner's own file (edited) keeps its folder
    _write(first, {**MINIMAL, "periods": 120})
    assert _snakemake(work, "-n", "--configfile", str(first)).returncode == 0


def test_claim_records_the_first_owner_and_a_dry_run_writes_nothing(tmp_path):
    folder = tmp_path / "results" / "x"
    claim_results_folder(folder, [tmp_path / "a.yaml"], check_only=True)
    assert not (folder / OWNER_FILE).exists()
    claim_results_folder(folder, [tmp_path / "a.yaml"])
    claim_results_folder(folder, [tmp_path / "a.yaml"])
    with pytest.raises(InputError, match="results of the campaign file"):
        claim_results_folder(folder, [tmp_path / "b.yaml"], check_only=True)
    (folder / OWNER_FILE).write_text("not json")
    with pytest.raises(InputError, match="unreadable"):
        claim_results_folder(folder, [tmp_path / "a.yaml"])
