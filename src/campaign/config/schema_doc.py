"""The campaign file reference of ``docs/workflow.md``, generated from ``config/schema.yaml``.

Every key of the schema becomes one row of a Markdown table: its dotted path (``scene.fill_depth``,
``regions[].amplitude``, ``figures.cases[].region``), its type, what values are allowed (range,
enum, pattern, item count), its default and its description. Keys are grouped by section: the
scalar keys of the top level first, then one section per top-level object or list of objects, in
the schema's order. ``$ref`` to ``#/definitions/...`` (or ``#/$defs/...``) is resolved as the
config check resolves it (``campaign.config.campaign_file``): the referenced node, overridden by the
keys written beside the ``$ref``.

The table lives in ``docs/workflow.md`` between the lines ``MARKER_START`` and ``MARKER_END``;
regenerate it in place with

    python -m campaign.config.schema_doc config/schema.yaml docs/workflow.md

(``--check`` only reports whether the document is up to date: exit status 1 when it is not).
"""

from __future__ import annotations

import argparse
import contextlib
import json
import math
import os
import re
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping, Sequence

import yaml

from campaign.config.campaign_file import load_schema, resolve_ref as _resolve
from campaign.errors import InputError

__all__ = [
    "MARKER_START",
    "MARKER_END",
    "KeyRow",
    "Section",
    "schema_sections",
    "schema_reference",
    "replace_generated",
    "generated_part",
    "update_document",
    "main",
]

MARKER_START = "<!-- schema-reference:start -->"
MARKER_END = "<!-- schema-reference:end -->"

_NOTICE = ("<!-- Generated from config/schema.yaml by `python -m campaign.config.schema_doc config/schema.yaml "
           "docs/workflow.md`; edit the schema, not this part. -->")

_PLURAL = {"number": "numbers", "integer": "integers", "string": "strings", "object": "objects",
           "boolean": "booleans", "array": "lists"}


@dataclass(frozen=True)
class KeyRow:
    """One key of the reference: dotted path and the four columns, as Markdown cell text."""

    key: str
    type: str
    allowed: str
    default: str
    description: str


@dataclass(frozen=True)
class Section:
    """A group of keys: the top-level scalars, or one top-level object or list of objects.

    ``key`` is the section's own key (empty for the top level); ``summary`` says what it is
    (type, whether it is required, its default) and ``description`` is its own description.
    """

    title: str
    key: str
    summary: str
    description: str
    rows: tuple[KeyRow, ...]


def _literal(value: Any) -> str:
    """A YAML-like literal of a schema value: ``100``, ``fixed``, ``[0.01, 0.05]``, ``"0.5:1.6:0.01"``."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if value is None:
        return "null"
    if isinstance(value, float):
        return repr(value) if math.isfinite(value) else str(value)
    if isinstance(value, int):
        return str(value)
    if isinstance(value, str):
        return value if re.fullmatch(r"[A-Za-z_][A-Za-z0-9_.-]*", value) else json.dumps(value)
    if isinstance(value, Mapping):
        return "{" + ", ".join(f"{k}: {_literal(v)}" for k, v in value.items()) + "}"
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_literal(v) for v in value) + "]"
    return json.dumps(value, default=str)


def _code(text: str) -> str:
    """``text`` as a Markdown code span that survives a table cell."""
    text = text.replace("|", "\\|")
    fence = "``" if "`" in text else "`"
    pad = " " if text.startswith("`") or text.endswith("`") else ""
    return f"{fence}{pad}{text}{pad}{fence}"


def _prose(text: str) -> str:
    """A description as one line of Markdown table text (``<`` and ``|`` escaped)."""
    text = " ".join(str(text).split())
    for char in ("\\", "|", "<", "*"):
        text = text.replace(char, "\\" + char)
    return text


def _types(node: Mapping[str, Any]) -> list[str]:
    kinds = node.get("type")
    if kinds is None:
        if "enum" in node:
            found = {type(v).__name__ for v in node["enum"]}
            names = {"str": "string", "int": "integer", "float": "number", "bool": "boolean", "NoneType": "null"}
            return sorted(names.get(k, k) for k in found)
        if "properties" in node:
            return ["object"]
        if "items" in node:
            return ["array"]
        return []
    return list(kinds) if isinstance(kinds, list) else [kinds]


def _type_text(node: Mapping[str, Any], root: Mapping[str, Any]) -> str:
    parts = []
    for kind in _types(node):
        if kind == "array" and isinstance(node.get("items"), Mapping):
            items = _resolve(node["items"], root)
            inner = _types(items)
            parts.append(f"list of {' or '.join(_PLURAL.get(k, k) for k in inner)}" if inner else "list")
        elif kind == "object":
            parts.append("mapping" if not node.get("properties") else "object")
        else:
            parts.append(kind)
    if not parts:
        return "any"
    return parts[0] if len(parts) == 1 else ", ".join(parts[:-1]) + " or " + parts[-1]


def _count(number: int, noun: str) -> str:
    return f"{number} {noun}" if number == 1 else f"{number} {noun}s"


def _bounds(node: Mapping[str, Any]) -> list[str]:
    out = []
    for keyword, sign in (("exclusiveMinimum", ">"), ("minimum", ">="), ("exclusiveMaximum", "<"), ("maximum", "<=")):
        if keyword in node:
            out.append(f"{sign} {_literal(node[keyword])}")
    if "multipleOf" in node:
        out.append(f"a multiple of {_literal(node['multipleOf'])}")
    return out


def _enum(node: Mapping[str, Any]) -> list[str]:
    if "const" in node:
        return [f"exactly {_code(_literal(node['const']))}"]
    if "enum" in node:
        return ["one of " + ", ".join(_code(_literal(v)) for v in node["enum"])]
    return []


def _string_rules(node: Mapping[str, Any]) -> list[str]:
    out = []
    if "pattern" in node:
        out.append(f"matches {_code(node['pattern'])}")
    if "minLength" in node:
        out.append(f"at least {_count(node['minLength'], 'character')}")
    if "maxLength" in node:
        out.append(f"at most {_count(node['maxLength'], 'character')}")
    if "format" in node:
        out.append(f"format {node['format']}")
    return out


def _array_rules(node: Mapping[str, Any], root: Mapping[str, Any]) -> list[str]:
    out = []
    if "minItems" in node:
        out.append(f"at least {_count(node['minItems'], 'item')}")
    if "maxItems" in node:
        out.append(f"at most {_count(node['maxItems'], 'item')}")
    if node.get("uniqueItems"):
        out.append("no repeated items")
    items = node.get("items")
    if isinstance(items, Mapping):
        items = _resolve(items, root)
        if not items.get("properties"):
            rules = _enum(items) + _bounds(items) + _string_rules(items)
            if rules:
                out.append("each " + ", ".join(rules))
    return out


def _allowed_text(node: Mapping[str, Any], root: Mapping[str, Any]) -> str:
    """The allowed values: per type when the key takes several (each keyword binds its own type)."""
    kinds = _types(node)
    per_kind = {
        "number": _bounds(node), "integer": _bounds(node), "string": _string_rules(node),
        "array": _array_rules(node, root),
    }
    common = _enum(node)
    if len(kinds) <= 1:
        rules = per_kind.get(kinds[0], []) if kinds else _bounds(node) + _string_rules(node)
        return "; ".join(common + ([", ".join(rules)] if rules else []))
    label = {"array": "list"}
    parts = [f"{label.get(kind, kind)}: {', '.join(per_kind[kind])}" for kind in kinds if per_kind.get(kind)]
    return "; ".join(common + parts)


def _default_text(node: Mapping[str, Any], required: bool) -> str:
    if required:
        return "*required*"
    if "default" in node:
        return _code(_literal(node["default"]))
    return ""


def _rows(prefix: str, node: Mapping[str, Any], root: Mapping[str, Any]) -> list[KeyRow]:
    """Rows of every key under the object ``node`` (its own row first, then its children)."""
    rows: list[KeyRow] = []
    required = set(node.get("required", ()))
    for name, child in (node.get("properties") or {}).items():
        child = _resolve(child, root)
        key = f"{prefix}.{name}" if prefix else name
        rows.append(KeyRow(key=key, type=_type_text(child, root), allowed=_allowed_text(child, root),
                           default=_default_text(child, name in required),
                           description=_prose(child.get("description", ""))))
        rows.extend(_children(key, child, root))
    return rows


def _children(key: str, node: Mapping[str, Any], root: Mapping[str, Any]) -> list[KeyRow]:
    """Rows below ``key``: the keys of an object, or of the objects a list holds (``key[]``)."""
    if node.get("properties"):
        return _rows(key, node, root)
    items = node.get("items")
    if isinstance(items, Mapping):
        items = _resolve(items, root)
        if items.get("properties"):
            return _rows(f"{key}[]", items, root)
    return []


def _is_section(node: Mapping[str, Any], root: Mapping[str, Any]) -> bool:
    if node.get("properties"):
        return True
    items = node.get("items")
    return isinstance(items, Mapping) and bool(_resolve(items, root).get("properties"))


def schema_sections(schema: Mapping[str, Any]) -> list[Section]:
    """The reference's sections: top-level scalars first, then each top-level object or list of objects."""
    root = schema
    top = _resolve(schema, root)
    required = set(top.get("required", ()))
    scalars: list[KeyRow] = []
    groups: list[Section] = []
    for name, raw in (top.get("properties") or {}).items():
        node = _resolve(raw, root)
        row = KeyRow(key=name, type=_type_text(node, root), allowed=_allowed_text(node, root),
                     default=_default_text(node, name in required), description=_prose(node.get("description", "")))
        if not _is_section(node, root):
            scalars.append(row)
            continue
        summary = [row.type]
        if row.allowed:
            summary.append(row.allowed)
        if name in required:
            summary.append("required")
        elif "default" in node:
            summary.append(f"default {_code(_literal(node['default']))}")
        else:
            summary.append("optional")
        groups.append(Section(title=name, key=name, summary=", ".join(summary), description=row.description,
                              rows=tuple(_children(name, node, root))))
    head = [Section(title="Top level", key="", summary="", description=_prose(top.get("description", "")),
                    rows=tuple(scalars))] if scalars else []
    return head + groups


def _table(rows: Sequence[KeyRow]) -> list[str]:
    lines = ["| key | type | allowed | default | description |", "|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {_code(r.key)} | {r.type} | {r.allowed} | {r.default} | {r.description} |")
    return lines


def schema_reference(schema: Mapping[str, Any], heading_level: int = 3) -> str:
    """The Markdown reference of ``schema``: one heading and one table per section (ends in a newline)."""
    if not 1 <= heading_level <= 6:
        raise InputError("heading_level", heading_level, "must be 1 to 6")
    hashes = "#" * heading_level
    lines: list[str] = []
    for section in schema_sections(schema):
        lines.append(f"{hashes} {_code(section.key) if section.key else section.title}")
        lines.append("")
        if section.key:
            text = f"{_code(section.key)} ({section.summary})"
            lines.append(f"{text}: {section.description}" if section.description else text + ".")
            lines.append("")
        if section.rows:
            lines.extend(_table(section.rows))
            lines.append("")
    return "\n".join(lines).rstrip("\n") + "\n"


def generated_part(text: str, path: str = "document") -> str:
    """What lies between the markers of ``text`` (without the marker lines and the notice)."""
    start, end = _marker_span(text, path)
    inner = text[start:end].strip("\n")
    if inner.startswith(_NOTICE):
        inner = inner[len(_NOTICE):]
    return inner.strip("\n") + "\n" if inner.strip() else ""


def _marker_span(text: str, path: str) -> tuple[int, int]:
    lines = text.splitlines()
    for marker in (MARKER_START, MARKER_END):
        count = sum(line.strip() == marker for line in lines)
        if count != 1:
            raise InputError(path, marker, f"the document must hold this marker line exactly once (found {count})")
    start = text.index(MARKER_START) + len(MARKER_START)
    end = text.index(MARKER_END)
    if end < start:
        raise InputError(path, MARKER_END, f"must come after {MARKER_START}")
    return start, end


def replace_generated(text: str, reference: str, path: str = "document") -> str:
    """``text`` with the part between its markers replaced by ``reference`` (markers kept)."""
    start, end = _marker_span(text, path)
    body = f"\n{_NOTICE}\n\n{reference.strip(chr(10))}\n\n"
    return text[:start] + body + text[end:]


def _write_atomic(path: Path, text: str) -> None:
    """Write ``text`` to a temporary file beside ``path``, then rename it over ``path``."""
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w", encoding="utf-8", newline="") as fh:
            fh.write(text)
            fh.flush()
            os.fsync(fh.fileno())
        if path.exists():
            os.chmod(tmp, path.stat().st_mode & 0o7777)
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise


def update_document(schema_path: str | Path, doc_path: str | Path, check: bool = False) -> bool:
    """Rewrite the generated part of ``doc_path`` from ``schema_path``; return whether it changed.

    With ``check`` nothing is written. InputError when the document lacks its marker lines.
    """
    doc_path = Path(doc_path)
    text = doc_path.read_text(encoding="utf-8")
    new = replace_generated(text, schema_reference(load_schema(schema_path)), str(doc_path))
    if new == text:
        return False
    if not check:
        _write_atomic(doc_path, new)
    return True


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m campaign.config.schema_doc SCHEMA DOC [--check]``: 0 done / up to date, 1 out of date (--check), 2 bad input."""
    parser = argparse.ArgumentParser(prog="python -m campaign.config.schema_doc",
                                     description="Regenerate the campaign file reference between the markers of DOC.")
    parser.add_argument("schema", type=Path, help="the JSON schema of campaign files (config/schema.yaml)")
    parser.add_argument("doc", type=Path, help="the Markdown document to update (docs/workflow.md)")
    parser.add_argument("--check", action="store_true", help="write nothing; exit 1 when DOC is out of date")
    args = parser.parse_args(argv)
    try:
        changed = update_document(args.schema, args.doc, check=args.check)
    except (InputError, OSError, yaml.YAMLError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    if args.check:
        if changed:
            print(f"{args.doc} is out of date with {args.schema}: run python -m campaign.config.schema_doc "
                  f"{args.schema} {args.doc}", file=sys.stderr)
        return 1 if changed else 0
    print(f"{args.doc}: {'updated' if changed else 'already up to date'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
