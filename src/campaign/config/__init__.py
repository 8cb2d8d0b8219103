"""Typed, closed configuration: scenes and model numerics from options and YAML files.

Defaults are written once, each with its unit and meaning; unknown keys and out-of-range values
raise InputError naming the key or option, the value and the allowed range.
"""

from campaign.config.numerics import MODELS, LinearSettings, default_settings, read_numerics, settings_class, settings_from_dict
from campaign.config.run import (
    RUN_DEFAULTS,
    SCENE_DEFAULTS,
    RunConfig,
    RunControls,
    StartFrom,
    build_run_config,
    build_run_controls,
    scene_record,
)

__all__ = [
    "MODELS",
    "LinearSettings",
    "default_settings",
    "read_numerics",
    "settings_class",
    "settings_from_dict",
    "RUN_DEFAULTS",
    "SCENE_DEFAULTS",
    "RunConfig",
    "RunControls",
    "StartFrom",
    "build_run_config",
    "build_run_controls",
    "scene_record",
]
