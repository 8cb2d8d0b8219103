"""Campaign config files (``config/*.yaml``): schema check with errors that name key, value, range.

The Snakefile calls :func:`check_campaign_config` before ``snakemake.utils.validate`` (which
fills the schema's defaults): jsonschema's own messages are correct but long and do not say what
is allowed, so every violation is turned into an InputError ``<key> = <value>: <allowed>``,
where ``<key>`` is the dotted path in the config (``regions[0].amplitude[1]``) and ``<allowed>``
states the bound or the allowed keys, followed by the key's description from the schema.
The numerics of each region are checked afterwards by ``campaign.grid.expand_runs`` against
the model's settings class, so a misspelt solver knob also stops the campaign before any job.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Mapping

import jsonschema
import yaml

from campaign.errors import InputError

__all__ = ["load_schema", "load_campaign_file", "check_campaign_config", "config_key", "resolve_ref", "results_folder"]


def load_schema(path: str | Path) -> dict[str, Any]:
    """Read the YAML (or JSON) schema at ``path``."""
    with open(path, encoding="utf-8") as fh:
        return yaml.safe_load(fh)


def load_campaign_file(path: str | Path) -> dict[str, Any]:
    """Read a campaign file; InputError naming ``--configfile`` when it is missing or not a YAML mapping."""
    path = Path(path)
    if not path.is_file():
        raise InputError("--configfile", str(path), "no such file")
    try:
        with open(path, encoding="utf-8") as fh:
            config = yaml.safe_load(fh)
    except (OSError, UnicodeDecodeError, yaml.YAMLError) as exc:
        raise InputError("--configfile", str(path), f"must be a YAML campaign file ({type(exc).__name__})") from None
    if not isinstance(config, dict):
        raise InputError("--configfile", str(path), "must hold a YAML mapping of campaign keys (name, regions, ...)")
    return config


def config_key(path) -> str:
    """Dotted config key of a jsonschema instance path: ``regions[0].amplitude``."""
    out = ""
    for part in path:
        out += f"[{part}]" if isinstance(part, int) else (f".{part}" if out else str(part))
    return out or "<config>"


def resolve_ref(node: Mapping[str, Any], root: Mapping[str, Any]) -> dict[str, Any]:
    """``node`` with its local ``$ref`` followed (recursively); keys beside ``$ref`` win."""
    seen: list[str] = []
    out = dict(node)
    while isinstance(out.get("$ref"), str):
        ref = out.pop("$ref")
        if not ref.startswith("#/"):
            raise InputError("$ref", ref, "only references inside the schema (#/...) are supported")
        if ref in seen:
            raise InputError("$ref", ref, "circular reference")
        seen.append(ref)
        target: Any = root
        for part in ref[2:].split("/"):
            part = part.replace("~1", "/").replace("~0", "~")
            if not isinstance(target, Mapping) or part not in target:
                raise InputError("$ref", ref, "points to nothing in the schema")
            target = target[part]
        out = {**target, **out}
    return out


def _description(root: Mapping[str, Any], path) -> str:
    """Description of the deepest schema node along ``path`` that has one."""
    node: Mapping[str, Any] = root
    found = ""
    for part in path:
        node = resolve_ref(node, root)
        if isinstance(part, int):
            node = node.get("items", {})
        else:
            node = node.get("properties", {}).get(part, {})
        node = resolve_ref(node, root)
        found = node.get("description", found)
    return found


def _allowed(error: jsonschema.ValidationError) -> str:
    keyword, bound = error.validator, error.validator_value
    if keyword == "exclusiveMinimum":
        return f"must be > {bound}"
    if keyword == "minimum":
        return f"must be >= {bound}"
    if keyword == "maximum":
        return f"must be <= {bound}"
    if keyword == "exclusiveMaximum":
        return f"must be < {bound}"
    if keyword == "enum":
        return f"must be one of {', '.join(map(str, bound))}"
    if keyword == "type":
        kinds = bound if isinstance(bound, list) else [bound]
        return f"must be of type {' or '.join(kinds)}"
    if keyword == "pattern":
        return f"must match the pattern {bound}"
    if keyword == "minItems":
        return f"must list at least {bound} item(s)"
    return error.message


def _as_input_error(error: jsonschema.ValidationError, root: Mapping[str, Any]) -> InputError:
    path = list(error.absolute_path)
    if error.validator == "additionalProperties":
        allowed = sorted(error.schema.get("properties", {}))
        unknown = sorted(set(error.instance) - set(allowed))
        key = config_key(path + [unknown[0]])
        return InputError(key, error.instance[unknown[0]], f"unknown key; allowed here: {', '.join(allowed)}")
    if error.validator == "required":
        missing = error.message.split("'")[1] if "'" in error.message else error.message
        return InputError(config_key(path + [missing]), None, "required key is missing")
    text = _allowed(error)
    description = _description(root, path)
    if description:
        text = f"{text} ({description})"
    return InputError(config_key(path), error.instance, text)


def check_campaign_config(config: Mapping[str, Any], schema: Mapping[str, Any]) -> None:
    """Raise InputError for the first schema violation of ``config`` (ordered by key path).

    The values inside each region's ``numerics`` are checked by the model's settings class when
    ``campaign.grid.expand_runs`` resolves the runs (also before any job).
    """
    validator = jsonschema.Draft202012Validator(schema)
    errors = sorted(validator.iter_errors(config), key=lambda e: [str(p) for p in e.absolute_path])
    if errors:
        first = _as_input_error(errors[0], schema)
        more = f" (and {len(errors) - 1} more problem(s) in the config)" if len(errors) > 1 else ""
        raise InputError(first.field, first.value, first.allowed + more)


def results_folder(config: Mapping[str, Any]) -> str:
    """``results/<name>`` unless the config sets ``results`` explicitly."""
    return str(config.get("results") or f"results/{config['name']}")
