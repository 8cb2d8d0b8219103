"""`snakemake -n` on every shipped config; bad configs stop before any job with key, value, range."""

import importlib.util
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

REPO = Path(__file__).resolve().parents[1]


def _snakemake(directory: Path, configfile: Path, *args: str) -> subprocess.CompletedProcess:
    cmd = [sys.executable, "-m", "snakemake", "--snakefile", str(REPO / "Snakefile"), "--configfile", str(configfile),
           "--directory", str(directory), *args]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=300)


@pytest.mark.parametrize("name", ["config", "test", "paper", "example", "stability"])
def test_dry_run_of_every_shipped_config(tmp_path, name):
    config = yaml.safe_load((REPO / "config" / f"{name}.yaml").read_text())
    result = _snakemake(tmp_path, REPO / "config" / f"{name}.yaml", "-n")
    assert result.returncode == 0, result.stderr[-3000:]
    out = result.stdout + result.stderr
    assert "This was a dry-run" in out
    expected_runs = sum(len(_axis(r["amplitude"])) * len(_axis(r["period_ratio"])) for r in config["regions"])
    assert _job_count(out, "run") == expected_runs
    assert _job_count(out, "theory") == len(config.get("theory", {}).get("models", ["linear", "duffing", "modal"]))


def _axis(spec):
    if isinstance(spec, str):
        start, stop, step = map(float, spec.split(":"))
        return range(int((stop - start) / step + 1e-9) + 1)
    return spec if isinstance(spec, list) else [spec]


def _job_count(out: str, rule: str) -> int:
    for line in out.splitlines():
        parts = line.split()
        if len(parts) == 2 and parts[0] == rule and parts[1].isdigit():
            return int(parts[1])
    return 0


def _bad(tmp_path: Path, edit) -> Path:
    config = yaml.safe_load((REPO / "config" / "test.yaml").read_text())
    edit(config)
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(config))
    return path


@pytest.mark.parametrize(
    "edit, message",
    [
        (lambda c: c["regions"][0].update(dampnig=0.1), "regions[0].dampnig = 0.1: unknown key; allowed here: amplitude,"),
        (lambda c: c["regions"][0].update(amplitude=[-0.01, 0.03]),
         "regions[0].amplitude[0] = -0.01: must be > 0 (A/L (dimensionless), 0 < A/L <= 0.3"),
        (lambda c: c["regions"][0].update(period_ratio=[0, 1.3]),
         "regions[0].period_ratio[0] = 0: must be > 0 (T/T1 (dimensionless), 0 < T/T1 <= 10"),
        (lambda c: c["regions"][0].update(period_ratio="0:1.3:0.1"),
         "regions[0].period_ratio = 0.0: every value must be a finite number > 0"),
    ],
)
def test_bad_config_stops_before_any_job_naming_key_value_and_range(tmp_path, edit, message):
    result = _snakemake(tmp_path, _bad(tmp_path, edit), "--cores", "1")
    assert result.returncode != 0
    out = result.stdout + result.stderr
    assert message in out, out[-3000:]
    assert "rule run:" not in out and not (tmp_path / "results").exists()


def test_slurm_profile_uses_only_snakemake_options():
    profile = yaml.safe_load((REPO / "workflow" / "profiles" / "slurm" / "config.yaml").read_text())
    assert profile["executor"] == "slurm" and profile["keep-going"] is True and profile["retries"] >= 1
    help_text = subprocess.run([sys.executable, "-m", "snakemake", "--help"], capture_output=True, text=True).stdout
    plugin = importlib.util.find_spec("snakemake_executor_plugin_slurm") is not None
    for key in profile:
        if key.startswith("slurm-") and not plugin:
            continue  # a setting of the SLURM executor plugin (the cluster extra), absent here
        assert f"--{key}" in help_text, key
