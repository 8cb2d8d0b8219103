"""Benchmark scripts refuse a folder that holds no campaign instead of printing zeros."""

import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]


def _workflow_cost(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, str(REPO / "benchmarks" / "workflow_cost.py"), *args],
                          capture_output=True, text=True, timeout=120)


def test_workflow_cost_names_a_missing_or_empty_folder(tmp_path):
    missing = _workflow_cost(str(tmp_path / "nowhere"))
    assert missing.returncode == 2 and missing.stdout == ""
    assert missing.stderr.strip() == f"workflow_cost.py: error: {tmp_path / 'nowhere'} does not exist"
    plain = _workflow_cost(str(tmp_path))
    assert plain.returncode == 2 and "has no benchmarks/ folder" in plain.stderr
    (tmp_path / "benchmarks").mkdir()
    empty = _workflow_cost(str(tmp_path))
    assert empty.returncode == 2 and "holds no benchmark files" in empty.stderr


def test_workflow_cost_prints_the_rules_of_a_campaign(tmp_path):
    bench = tmp_path / "benchmarks" / "run" / "modal"
    bench.mkdir(parents=True)
    header = "s\th:m:s\tmax_rss\tmax_vms\tmax_uss\tmax_pss\tio_in\tio_out\tmean_load\tcpu_time\n"
    for i, seconds in enumerate((2.0, 4.0)):
        (bench / f"r{i}.tsv").write_text(header + f"{seconds}\t0:00:0{int(seconds)}\t1\t1\t1\t1\t0\t0\t1\t1\n")
    done = _workflow_cost(str(tmp_path))
    assert done.returncode == 0, done.stderr
    row = next(line.split() for line in done.stdout.splitlines() if line.startswith("run "))
    assert row == ["run", "2", "6.0", "3.00", "4.00"]
