"""The study scripts under studies/ on a small real run file (a modal run: seconds)."""

import csv
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def modal_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("stop") / "modal.nc"
    done = subprocess.run([sys.executable, "-m", "campaign", "run", "--model", "modal", "--amplitude", "0.01",
                           "--period-ratio", "1.2", "--periods", "150", "--quiet", "--out", str(out)],
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    return out


def test_stop_noise_scores_the_noise_aware_rule(modal_run, tmp_path):
    table, stops = tmp_path / "noise.csv", tmp_path / "stops.csv"
    done = subprocess.run([sys.executable, str(REPO / "studies" / "stop_noise.py"), str(modal_run), "--periods", "48,100",
                           "--csv", str(table), "--stop-csv", str(stops), "--tolerances", "0.005,0.02",
                           "--reference-periods", "50"], capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    rows = list(csv.DictReader(stops.open()))
    assert [r["tolerance"] for r in rows] == ["0.005", "0.02"]
    for row in rows:
        # a noise-free run: the rule stops before the end, with the shortest window, and its WEFD lies
        # within the tolerance of the run's own last 50 periods
        assert row["stopped"] == "yes" and int(row["stop_periods"]) < 150 and int(row["window"]) == 20
        assert float(row["error_max_pct"]) < 100 * float(row["tolerance"])
        assert row["commit"] and row["machine"]
    assert list(csv.DictReader(table.open()))[0]["start"] == "rest"


def test_stop_noise_names_a_bad_argument(modal_run):
    bad = subprocess.run([sys.executable, str(REPO / "studies" / "stop_noise.py"), str(modal_run), "--tolerances", "2"],
                         capture_output=True, text=True, timeout=60)
    assert bad.returncode == 2 and "outside the allowed range" in bad.stderr


def test_sweep_points_tabulates_a_chain(modal_run, tmp_path):
    nxt = tmp_path / "up.nc"
    done = subprocess.run([sys.executable, "-m", "campaign", "run", "--start-from", str(modal_run), "--period-ratio",
                           "1.21", "--periods", "100", "--adaptive-stop", "--quiet", "--out", str(nxt)],
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    table = tmp_path / "points.csv"
    done = subprocess.run([sys.executable, str(REPO / "studies" / "sweep_points.py"), str(nxt), str(modal_run),
                           "--csv", str(table)], capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    rest, up = list(csv.DictReader(table.open()))
    assert (rest["branch"], rest["start"], rest["periods"], rest["window_periods"]) == ("from_rest", "rest", "150", "100")
    assert rest["stated_error_pct"] == rest["stop_tolerance"] == "" and rest["stop_reason"] == "off"
    # the continued point: stopped by the noise-free rule (modal), over its own window
    assert (up["branch"], up["start"]) == ("up", "T/T1 1.2") and "converged" in up["stop_reason"]
    assert int(up["periods"]) < 100 and int(up["window_periods"]) == 6 and up["stated_error_pct"] == "0.00"
    assert up["stop_tolerance"] == "0.005"
    assert abs(float(up["eta5"]) / float(rest["eta5"]) - 1) < 0.2  # neighbouring forcing: a nearby answer
