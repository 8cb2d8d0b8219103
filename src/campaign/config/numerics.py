"""Model numerics: which settings dataclass each model reads, and the --numerics YAML file.

Each model has one frozen settings dataclass with ``to_dict()`` and ``from_dict(d)`` (unknown keys
and out-of-range values raise InputError): ``LinearSettings`` here, ``ModalSettings`` in
``campaign.theory.modal`` and ``SPHSettings`` in ``campaign.sph.settings``. The --numerics YAML
file holds one optional section per model, so one file serves every model of a campaign::

    sph:   {resolution: 40, ...}     # keys of SPHSettings.to_dict()
    modal: {damping: 0.01, ...}      # keys of ModalSettings.to_dict()
    linear: {damping: 0.0, start: rest, n_modes: 201}

The solver modules are imported only when their model is asked for (numba start-up is slow).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any, Mapping

import yaml

from campaign.errors import InputError
from campaign.theory.linear import LINEAR_MODES, STARTS, check_damping

__all__ = ["MODELS", "LinearSettings", "settings_class", "default_settings", "settings_from_dict", "read_numerics"]

MODELS = ("linear", "modal", "sph")
"""Models ``campaign run`` can run (the run file's ``model`` attribute)."""

@dataclass(frozen=True)
class LinearSettings:
    """Linear modal theory (docs/theory.md section 2): the forced response summed over the modes."""

    damping: float = 0.0
    """Damping ratio xi of every mode (dimensionless, 0 <= xi < 1); inviscid theory has 0."""
    start: str = "rest"
    """"rest": fluid at rest in the tank at t = 0, free modes included; "impulsive": fluid at rest
    in the lab frame; "steady": the steady state only (campaign.theory.linear.STARTS)."""
    n_modes: int = LINEAR_MODES
    """Modes summed (the series converges like 1/n^2; theory.linear.LINEAR_MODES)."""

    def __post_init__(self) -> None:
        object.__setattr__(self, "damping", check_damping(self.damping, "linear.damping"))
        if self.start not in STARTS:
            raise InputError("linear.start", self.start, f"must be one of {', '.join(STARTS)}")
        if not (isinstance(self.n_modes, int) and not isinstance(self.n_modes, bool) and 1 <= self.n_modes <= 10_000):
            raise InputError("linear.n_modes", self.n_modes, "must be an integer in [1, 10000]")

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> "LinearSettings":
        known = set(cls.__dataclass_fields__)
        for key in d:
            if key not in known:
                raise InputError(f"linear.{key}", d[key], f"unknown key; allowed: {', '.join(sorted(known))}")
        return cls(**dict(d))


def settings_class(model: str) -> type:
    """The settings dataclass of ``model`` (imports the solver package on first use)."""
    if model == "linear":
        return LinearSettings
    if model == "modal":
        from campaign.theory.modal import ModalSettings

        return ModalSettings
    if model == "sph":
        from campaign.sph.settings import SPHSettings

        return SPHSettings
    raise InputError("--model", model, f"must be one of {', '.join(MODELS)}")


def default_settings(model: str) -> Any:
    """The documented defaults of ``model`` (SPH: the "reference" preset)."""
    if model == "sph":
        return settings_class("sph").preset("reference")
    return settings_class(model)()


def settings_from_dict(model: str, values: Mapping[str, Any]) -> Any:
    """Settings of ``model``: its defaults overridden by ``values`` (a partial mapping is fine).

    Raises InputError naming ``<model>.<key>`` for unknown keys and bad values.
    """
    base = default_settings(model).to_dict()
    try:
        return settings_class(model).from_dict({**base, **dict(values)})
    except InputError as exc:
        field = exc.field if exc.field.startswith(f"{model}.") else f"{model}.{exc.field}"
        raise InputError(field, exc.value, exc.allowed) from None


def read_numerics(path: str | Path) -> dict[str, dict[str, Any]]:
    """Read a --numerics YAML file: ``{model: {key: value}}`` with only known model sections.

    Raises InputError naming ``--numerics`` (unreadable file, not a mapping, unknown section).
    The keys inside each section are checked when the settings are built.
    """
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as exc:
        raise InputError("--numerics", str(path), f"cannot be read ({exc.strerror})") from None
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise InputError("--numerics", str(path), f"is not valid YAML ({exc})") from None
    if data is None:
        return {}
    if not isinstance(data, dict):
        raise InputError("--numerics", str(path), f"must be a mapping with sections {', '.join(MODELS)}")
    out: dict[str, dict[str, Any]] = {}
    for section, values in data.items():
        if section not in MODELS:
            raise InputError(f"--numerics {path}: {section}", values, f"unknown section; allowed: {', '.join(MODELS)}")
        if values is None:
            values = {}
        if not isinstance(values, dict):
            raise InputError(f"--numerics {path}: {section}", values, "must be a mapping of setting: value")
        out[section] = dict(values)
    return out
