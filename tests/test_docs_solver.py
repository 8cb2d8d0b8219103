"""The settings tables of docs/solver.md and docs/theory.md against the settings classes.

Every field of ``SPHSettings`` (docs/solver.md 10.1), ``LinearSettings`` and ``ModalSettings``
(docs/theory.md 10.1, 10.2) must have a row whose default is the class's; every preset must have a
column in the presets table (docs/solver.md 10.2) with the values it sets; every field of
``ValidityLimits`` must be listed (docs/theory.md 10.3); and every ``tests/<file>.py::<test>`` the
pages cite must exist. Reads the classes only: no solver is compiled or run.
"""

from __future__ import annotations

import dataclasses
import math
import re
from pathlib import Path

import pytest

from campaign.config.numerics import LinearSettings
from campaign.sph.settings import PRESETS, SPHSettings
from campaign.theory.modal import ModalSettings
from campaign.theory.validity import ValidityLimits

ROOT = Path(__file__).resolve().parents[1]


def _sections(path: Path) -> list[tuple[str, list[str]]]:
    """(heading, lines) of every section of a Markdown page, split at each heading line."""
    out: list[tuple[str, list[str]]] = [("", [])]
    fence = False
    for line in path.read_text().splitlines():
        if line.startswith("```"):
            fence = not fence
        if not fence and line.startswith("#"):
            out.append((line, []))
        else:
            out[-1][1].append(line)
    return out


def _cells(line: str) -> list[str]:
    """Cells of one table row, escaped pipes kept inside their cell."""
    body = line.strip().strip("|")
    return [c.strip().replace("\\|", "|") for c in re.split(r"(?<!\\)\|", body)]


def _tables(lines: list[str]) -> list[list[dict[str, str]]]:
    """Tables of a section as lists of {header: cell} rows (the separator row dropped)."""
    tables, block = [], []
    for line in lines + [""]:
        if line.lstrip().startswith("|"):
            block.append(line)
            continue
        if len(block) >= 2:
            header = [h.lower() for h in _cells(block[0])]
            rows = [_cells(r) for r in block[2:]]
            tables.append([dict(zip(header, r)) for r in rows])
        block = []
    return tables


def _rows(path: Path, heading_part: str) -> dict[str, dict[str, str]]:
    """Rows by their first cell (backticks removed) in the tables of the section whose heading
    contains ``heading_part``."""
    matches = [lines for heading, lines in _sections(path) if heading_part in heading]
    assert len(matches) == 1, f"{path.name}: expected one section headed with {heading_part!r}, found {len(matches)}"
    rows = {}
    for table in _tables(matches[0]):
        for row in table:
            first = next(iter(row.values()), "")
            rows[first.strip("`")] = row
    return rows


def _value(cell: str):
    """A table cell as a Python value: true/false, numbers, else the text without backticks."""
    text = cell.strip().strip("`").strip()
    if text in ("true", "false"):
        return text == "true"
    for kind in (int, float):
        try:
            return kind(text)
        except ValueError:
            pass
    return text


def _same(documented, actual) -> bool:
    if isinstance(actual, bool) or isinstance(documented, bool):
        return documented is actual
    if isinstance(actual, (int, float)) and isinstance(documented, (int, float)):
        return math.isclose(float(documented), float(actual), rel_tol=1e-12, abs_tol=0.0)
    return documented == actual


SETTINGS_TABLES = [
    (SPHSettings, ROOT / "docs/solver.md", "`campaign.sph.settings.SPHSettings`"),
    (LinearSettings, ROOT / "docs/theory.md", "`campaign.config.numerics.LinearSettings`"),
    (ModalSettings, ROOT / "docs/theory.md", "`campaign.theory.modal.ModalSettings`"),
]


@pytest.mark.parametrize("cls, page, heading", SETTINGS_TABLES, ids=lambda v: getattr(v, "__name__", None))
def test_every_setting_is_documented_with_its_default(cls, page, heading):
    rows = _rows(page, heading)
    missing = [f.name for f in dataclasses.fields(cls) if f.name not in rows]
    assert not missing, f"{page.name}: settings of {cls.__name__} missing from its table: {', '.join(missing)}"
    wrong = []
    for f in dataclasses.fields(cls):
        row = rows[f.name]
        assert "default" in row, f"{page.name}: the {cls.__name__} table needs a 'default' column"
        documented = _value(row["default"])
        if not _same(documented, f.default):
            wrong.append(f"{f.name}: documented {row['default']!r}, code {f.default!r}")
    assert not wrong, f"{page.name}: defaults of {cls.__name__} differ: " + "; ".join(wrong)
    extra = [name for name in rows if name not in {f.name for f in dataclasses.fields(cls)}]
    assert not extra, f"{page.name}: {cls.__name__} has no fields {', '.join(extra)}"


def test_every_preset_is_documented_with_its_values():
    rows = _rows(ROOT / "docs/solver.md", "Presets")
    changed = sorted({key for values in PRESETS.values() for key in values})
    assert changed, "the presets change nothing?"
    for key in changed:
        assert key in rows, f"docs/solver.md presets table lacks the row {key!r}"
        for name in PRESETS:
            assert name in rows[key], f"docs/solver.md presets table lacks the column {name!r}"
            expected = getattr(SPHSettings.preset(name), key)
            assert _same(_value(rows[key][name]), expected), \
                f"docs/solver.md presets table: {name}.{key} is {rows[key][name]!r}, code {expected!r}"


def test_validity_thresholds_are_listed():
    rows = _rows(ROOT / "docs/theory.md", "`campaign.theory.validity.ValidityLimits`")
    missing = [f.name for f in dataclasses.fields(ValidityLimits) if f.name not in rows]
    assert not missing, f"docs/theory.md 10.3 lacks {', '.join(missing)}"


@pytest.mark.parametrize("page", ["docs/solver.md", "docs/theory.md"])
def test_cited_tests_exist(page):
    text = (ROOT / page).read_text()
    cited = set(re.findall(r"(tests/[\w/]+\.py)::(\w+)", text))
    assert cited, f"{page} cites no tests"
    absent = []
    for path, name in sorted(cited):
        source = ROOT / path
        if not source.is_file() or not re.search(rf"^def {name}\(", source.read_text(), re.M):
            absent.append(f"{path}::{name}")
    assert not absent, f"{page} cites tests that do not exist: {', '.join(absent)}"
