"""docs/workflow.md's campaign file reference is generated from config/schema.yaml and kept in step.

The first tests fail when the schema changed and the document was not regenerated
(``python -m campaign.config.schema_doc config/schema.yaml docs/workflow.md``); the others test
the generator on a small schema.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from campaign.config.campaign_file import load_schema
from campaign.config.schema_doc import (
    MARKER_END,
    MARKER_START,
    generated_part,
    main,
    replace_generated,
    schema_reference,
    schema_sections,
    update_document,
)
from campaign.errors import InputError

ROOT = Path(__file__).resolve().parents[1]
SCHEMA = ROOT / "config" / "schema.yaml"
DOC = ROOT / "docs" / "workflow.md"
REGENERATE = "python -m campaign.config.schema_doc config/schema.yaml docs/workflow.md"


def test_workflow_doc_matches_the_schema():
    text = DOC.read_text(encoding="utf-8")
    assert generated_part(text, str(DOC)) == schema_reference(load_schema(SCHEMA)), (
        f"docs/workflow.md's campaign file reference differs from config/schema.yaml: run {REGENERATE}")
    assert replace_generated(text, schema_reference(load_schema(SCHEMA))) == text, f"run {REGENERATE}"


def _schema_keys(node, root, prefix=""):
    """Every dotted key of the schema, walked independently of the generator."""
    keys = []
    for name, child in (node.get("properties") or {}).items():
        if "$ref" in child:
            target = root
            for part in child["$ref"][2:].split("/"):
                target = target[part]
            child = {**target, **child}
        key = f"{prefix}.{name}" if prefix else name
        keys.append(key)
        keys += _schema_keys(child, root, key)
        if isinstance(child.get("items"), dict) and child["items"].get("properties"):
            keys += _schema_keys(child["items"], root, key + "[]")
    return keys


def test_every_schema_key_is_documented():
    schema = load_schema(SCHEMA)
    sections = schema_sections(schema)
    documented = [row.key for section in sections for row in section.rows] + [s.key for s in sections if s.key]
    assert sorted(documented) == sorted(_schema_keys(schema, schema))
    text = DOC.read_text(encoding="utf-8")
    for key in ("regions[].amplitude", "scene.fill_depth", "figures.cases[].region"):
        assert f"| `{key}` |" in text


SMALL = {
    "type": "object",
    "additionalProperties": False,
    "required": ["name", "parts"],
    "definitions": {
        "axis": {"description": "an axis: a number or a list", "type": ["number", "array"], "exclusiveMinimum": 0,
                 "maximum": 2, "minItems": 1, "items": {"type": "number", "exclusiveMinimum": 0, "maximum": 2}},
    },
    "properties": {
        "name": {"description": "the name; goes to out/<name>/", "type": "string", "pattern": "^[a-z|A-Z]+$"},
        "count": {"description": "how many", "type": "integer", "minimum": 1, "maximum": 9, "default": 3},
        "box": {
            "description": "a nested object",
            "type": "object",
            "default": {},
            "properties": {
                "kind": {"description": "which kind", "enum": ["big", "small"], "default": "big"},
                "inner": {"type": "object", "properties": {"depth": {"type": "number", "default": 0.5}}},
                "span": {"$ref": "#/definitions/axis", "default": "0.1:1:0.1"},
            },
        },
        "parts": {
            "description": "a list of objects",
            "type": "array",
            "minItems": 1,
            "items": {
                "type": "object",
                "required": ["axis"],
                "properties": {
                    "axis": {"$ref": "#/definitions/axis"},
                    "tags": {"type": "array", "items": {"enum": ["a", "b"]}, "default": ["a"]},
                },
            },
        },
    },
}


def _rows(schema=SMALL):
    return {row.key: row for section in schema_sections(schema) for row in section.rows}


def test_sections_top_level_first_then_objects_and_lists_in_schema_order():
    sections = schema_sections(SMALL)
    assert [s.title for s in sections] == ["Top level", "box", "parts"]
    assert [r.key for r in sections[0].rows] == ["name", "count"]
    assert sections[1].summary == "object, default `{}`"
    assert sections[2].summary == "list of objects, at least 1 item, required"


def test_range_default_and_required():
    rows = _rows()
    assert rows["count"].type == "integer"
    assert rows["count"].allowed == ">= 1, <= 9"
    assert rows["count"].default == "`3`"
    assert rows["count"].description == "how many"
    assert rows["name"].default == "*required*"


def test_enum_and_list_of_enum():
    rows = _rows()
    assert rows["box.kind"].type == "string"
    assert rows["box.kind"].allowed == "one of `big`, `small`"
    assert rows["box.kind"].default == "`big`"
    assert rows["parts[].tags"].type == "list of strings"
    assert rows["parts[].tags"].allowed == "each one of `a`, `b`"
    assert rows["parts[].tags"].default == "`[a]`"


def test_nested_object_and_array_of_objects():
    rows = _rows()
    assert "box.inner" in rows and rows["box.inner"].type == "object"
    assert rows["box.inner.depth"].default == "`0.5`"
    assert list(rows).index("box.inner") < list(rows).index("box.inner.depth")
    assert rows["parts[].axis"].default == "*required*"


def test_ref_resolved_with_keys_beside_it_winning():
    rows = _rows()
    for key in ("box.span", "parts[].axis"):
        assert rows[key].description == "an axis: a number or a list"
        assert rows[key].type == "number or list of numbers"
        assert rows[key].allowed == "number: > 0, <= 2; list: at least 1 item, each > 0, <= 2"
    assert rows["box.span"].default == '`"0.1:1:0.1"`'
    assert rows["parts[].axis"].default == "*required*"


def test_markdown_escapes_pipes_and_angle_brackets():
    text = schema_reference(SMALL)
    assert "out/\\<name>/" in text
    assert "`^[a-z\\|A-Z]+$`" in text
    for line in text.splitlines():
        if line.startswith("| `"):
            assert line.replace("\\|", "").count("|") == 6, line


def test_bad_ref_is_an_input_error():
    with pytest.raises(InputError, match="points to nothing"):
        schema_sections({"properties": {"a": {"$ref": "#/definitions/missing"}}})


def test_replace_generated_keeps_the_text_around_the_markers():
    doc = f"# Title\n\nbefore\n\n{MARKER_START}\nold table\n{MARKER_END}\n\nafter\n"
    new = replace_generated(doc, schema_reference(SMALL))
    assert new.startswith("# Title\n\nbefore\n\n" + MARKER_START + "\n")
    assert new.endswith(MARKER_END + "\n\nafter\n")
    assert "old table" not in new
    assert generated_part(new) == schema_reference(SMALL)
    assert replace_generated(new, schema_reference(SMALL)) == new


@pytest.mark.parametrize("doc", ["no markers\n", f"{MARKER_START}\n{MARKER_START}\n{MARKER_END}\n",
                                 f"{MARKER_END}\n{MARKER_START}\n"])
def test_markers_missing_repeated_or_swapped(doc):
    with pytest.raises(InputError):
        replace_generated(doc, "x\n")


def test_entry_point_rewrites_in_place_and_checks(tmp_path, capsys):
    import yaml

    schema = tmp_path / "schema.yaml"
    schema.write_text(yaml.safe_dump(SMALL, sort_keys=False))
    doc = tmp_path / "workflow.md"
    doc.write_text(f"# Doc\n\n{MARKER_START}\n{MARKER_END}\n")
    assert main([str(schema), str(doc), "--check"]) == 1
    assert main([str(schema), str(doc)]) == 0
    assert generated_part(doc.read_text()) == schema_reference(SMALL)
    assert main([str(schema), str(doc), "--check"]) == 0
    assert update_document(schema, doc) is False
    assert sorted(p.name for p in tmp_path.iterdir()) == ["schema.yaml", "workflow.md"]  # no temp file left
    doc.write_text("# Doc without markers\n")
    assert main([str(schema), str(doc)]) == 2
    assert "exactly once" in capsys.readouterr().err
