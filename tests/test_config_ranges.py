"""One range per quantity: the campaign schema's bounds are those `campaign run` enforces."""

from pathlib import Path

import pytest

from campaign.config import build_run_config
from campaign.config.campaign_file import load_schema
from campaign.config.run import AMPLITUDE_MAX, PERIOD_RATIO_MAX, PERIODS_MAX
from campaign.errors import InputError

REPO = Path(__file__).resolve().parents[1]
SCHEMA = load_schema(REPO / "config" / "schema.yaml")


def test_schema_bounds_are_the_run_bounds():
    amplitude, period = SCHEMA["definitions"]["amplitude_axis"], SCHEMA["definitions"]["period_axis"]
    assert amplitude["maximum"] == amplitude["items"]["maximum"] == AMPLITUDE_MAX
    assert period["maximum"] == period["items"]["maximum"] == PERIOD_RATIO_MAX
    assert SCHEMA["properties"]["periods"]["maximum"] == PERIODS_MAX
    assert SCHEMA["properties"]["regions"]["items"]["properties"]["periods"]["maximum"] == PERIODS_MAX
    for case in ("amplitude", "period_ratio"):
        assert SCHEMA["properties"]["figures"]["properties"]["cases"]["items"]["properties"][case]["maximum"] == (
            AMPLITUDE_MAX if case == "amplitude" else PERIOD_RATIO_MAX)


@pytest.mark.parametrize("key, value", [("amplitude", AMPLITUDE_MAX * 1.01), ("period_ratio", PERIOD_RATIO_MAX * 1.01),
                                        ("periods", PERIODS_MAX * 1.01)])
def test_campaign_run_refuses_what_the_schema_refuses(key, value):
    options = {"model": "linear", "amplitude": 0.01, "period_ratio": 1.5, key: value}
    with pytest.raises(InputError, match=f"--{key.replace('_', '-')} = {value}"):
        build_run_config(options, None)
    build_run_config({**options, key: value / 1.01}, None)


@pytest.mark.parametrize("option, value", [("--amplitude", "0.31"), ("--period-ratio", "10.5")])
def test_campaign_fidelity_has_the_same_bounds(option, value, capsys):
    from campaign.cli import main

    args = {"--amplitude": "0.01", "--period-ratio": "1.5", option: value}
    assert main(["fidelity", *[w for kv in args.items() for w in kv]]) == 2
    assert f"{option} = {value}" in capsys.readouterr().err
