"""config/numerics/<model>.yaml lists every setting of its model with the default, each commented.

The files are what a user copies to write a --numerics file, so they must not drift from the code:
a setting added, removed or re-defaulted in a settings class fails here until its file follows.
"""

from pathlib import Path

import pytest
import yaml

from campaign.config import build_run_config
from campaign.config.numerics import MODELS, default_settings, read_numerics

REPO = Path(__file__).resolve().parents[1]


@pytest.mark.parametrize("model", MODELS)
def test_every_setting_is_listed_with_its_default(model):
    path = REPO / "config" / "numerics" / f"{model}.yaml"
    section = read_numerics(path)[model]
    defaults = default_settings(model).to_dict()
    assert list(section) == list(defaults)
    assert section == defaults


@pytest.mark.parametrize("model", MODELS)
def test_every_key_has_a_comment_above_it(model):
    lines = (REPO / "config" / "numerics" / f"{model}.yaml").read_text().splitlines()
    for i, line in enumerate(lines):
        if line.startswith("  ") and not line.strip().startswith("#"):
            assert lines[i - 1].strip().startswith("#"), f"{model}.yaml: {line.strip()} has no comment"


@pytest.mark.parametrize("model", MODELS)
def test_the_file_runs_as_the_defaults_do(model):
    options = {"model": model, "amplitude": 0.01, "period_ratio": 1.5}
    if model == "sph":
        options["resolution"] = 10
    with_file = build_run_config(options, read_numerics(REPO / "config" / "numerics" / f"{model}.yaml"))
    assert with_file.fingerprint() == build_run_config(options, None).fingerprint()
    assert yaml.safe_load((REPO / "config" / "numerics" / f"{model}.yaml").read_text()).keys() == {model}
