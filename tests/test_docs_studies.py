"""The docs pages' tables are the study tables (docs/studies/*.csv), and their figures can be drawn from them."""

from __future__ import annotations

import csv
import importlib.util
import shutil
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
STUDIES = REPO / "docs" / "studies"
PROVENANCE = ("commit", "date", "machine", "command")


def _load_script():
    spec = importlib.util.spec_from_file_location("docs_figures", REPO / "studies" / "docs_figures.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="module")
def docs_figures():
    return _load_script()


def test_figures_are_drawn_and_pages_match_the_csv(docs_figures, tmp_path):
    assert docs_figures.main(["--figures", str(tmp_path), "--check"]) == 0
    drawn = sorted(p.name for p in tmp_path.glob("*.png"))
    assert drawn == sorted(["convergence_eta5.png", "cost_per_resolution.png", "mode_damping.png", "long_runs.png",
                            "fidelity_savings.png"])
    assert all((tmp_path / name).stat().st_size > 10_000 for name in drawn)
    for name in drawn:  # the committed figures are the ones the pages show
        assert (REPO / "docs" / "figures" / name).is_file()
        assert f"figures/{name}" in "".join((REPO / "docs" / p).read_text() for p in docs_figures.PAGES)


def test_a_changed_number_is_caught(docs_figures, tmp_path):
    docs = tmp_path / "docs"
    shutil.copytree(STUDIES, docs / "studies")
    for page in docs_figures.PAGES:
        shutil.copy(REPO / "docs" / page, docs / page)
    page = docs / "accuracy.md"
    page.write_text(page.read_text().replace("| 0.21679 |", "| 0.21680 |", 1))
    assert docs_figures.main(["--docs", str(docs), "--figures", str(tmp_path / "f"), "--check"]) == 1
    assert docs_figures.main(["--docs", str(docs), "--figures", str(tmp_path / "f")]) == 0
    assert "| 0.21679 |" in page.read_text()


def test_every_page_has_tables_and_every_study_table_is_shown(docs_figures):
    shown = set()
    for page in docs_figures.PAGES:
        specs = [m["spec"] for m in docs_figures.MARKER.finditer((REPO / "docs" / page).read_text())]
        assert specs, page
        shown |= {spec.split()[0] for spec in specs}
    assert shown == {p.name for p in STUDIES.glob("*.csv")}


@pytest.mark.parametrize("path", sorted(STUDIES.glob("*.csv")), ids=lambda p: p.name)
def test_every_row_carries_its_provenance(path):
    with path.open(newline="") as f:
        rows = list(csv.DictReader(f))
    assert rows
    assert list(rows[0])[-4:] == list(PROVENANCE)
    for row in rows:
        assert all(row[c].strip() for c in PROVENANCE), row
        assert len(row["commit"]) >= 7 and row["date"][:2] == "20"
        assert not any(word.startswith("/") for word in row["command"].split()), row["command"]  # repository-relative
