"""campaign.grid and the campaign config check: fixed-string axes, content-named runs, clear errors."""

import copy

import pytest

from campaign.config.campaign_file import check_campaign_config, load_schema
from campaign.errors import InputError
from campaign.grid import expand_runs, format_value, parse_axis, theory_amplitudes

SCHEMA = load_schema("config/schema.yaml")


def _config(**region):
    base = {
        "name": "t", "periods": 30, "transient_periods": 10, "scene": {"fill_depth": 0.35},
        "regions": [{"name": "modal", "model": "modal", "amplitude": [0.01], "period_ratio": "0.9:1.1:0.1",
                     "numerics": {"damping": 0.02}}],
    }
    base["regions"][0].update(region)
    return base


def test_axis_values_are_fixed_strings_without_float_noise():
    assert parse_axis("0.1:0.3:0.1", "x") == ["0.1", "0.2", "0.3"]  # 0.1 + 2 * 0.1 = 0.30000000000000004
    assert parse_axis("0.5:1.6:0.01", "x")[-1] == "1.6" and len(parse_axis("0.5:1.6:0.01", "x")) == 111
    assert parse_axis([1.2, 0.9, 1.2], "x") == ["0.9", "1.2"]
    assert format_value(0.1 + 0.2) == "0.3"


@pytest.mark.parametrize("spec", ["0:1:0.5", [0.5, 0.0], -0.01, "1:0.5:0.1", "a:b:c", []])
def test_axis_rejects_values_that_are_not_positive_naming_the_key(spec):
    with pytest.raises(InputError, match=r"regions\[0\]\.period_ratio"):
        parse_axis(spec, "regions[0].period_ratio")


def test_run_ids_are_deterministic_and_follow_result_changing_settings():
    runs = expand_runs(_config())
    assert [r.run_id for r in runs] == [r.run_id for r in expand_runs(_config())]
    assert [(r.amplitude, r.period_ratio) for r in runs] == [("0.01", "0.9"), ("0.01", "1"), ("0.01", "1.1")]
    assert all(r.run_id.startswith(f"A{r.amplitude}-T{r.period_ratio}-") for r in runs)
    assert len({r.run_id for r in runs}) == 3
    # a numerics change, a scene change or a longer run: new ids for every point
    for changed in (_config(numerics={"damping": 0.03}), _config(periods=40)):
        assert not {r.run_id for r in runs} & {r.run_id for r in expand_runs(changed)}
    other_depth = copy.deepcopy(_config())
    other_depth["scene"]["fill_depth"] = 0.3
    assert not {r.run_id for r in runs} & {r.run_id for r in expand_runs(other_depth)}
    # the WEFD window and the threads do not change the series: same runs
    same = _config(transient_periods=15, threads=2)
    assert [r.run_id for r in expand_runs(same)] == [r.run_id for r in runs]
    # extending the grid keeps the old points' ids
    extended = {r.run_id for r in expand_runs(_config(period_ratio="0.9:1.3:0.1"))}
    assert {r.run_id for r in runs} < extended


def test_run_arguments_carry_the_fixed_strings():
    run = expand_runs(_config())[0]
    args = run.arguments()
    assert args[:6] == ["--model", "modal", "--amplitude", "0.01", "--period-ratio", "0.9"]
    assert args[args.index("--periods") + 1] == "30" and args[args.index("--fill-depth") + 1] == "0.35"
    assert run.path == f"runs/modal/{run.run_id}.nc"


def test_expand_rejects_bad_regions_naming_the_key():
    with pytest.raises(InputError, match=r"regions\[0\]\.periods = 30.0: must exceed the transient window"):
        expand_runs(_config(transient_periods=29.5))
    with pytest.raises(InputError, match=r"regions\[0\]\.resolution"):
        expand_runs(_config(model="sph", numerics={}))
    with pytest.raises(InputError, match=r"regions\[0\] \(modal\.damping\) = -0.5"):
        expand_runs(_config(numerics={"damping": -0.5}))
    with pytest.raises(InputError, match=r"regions\[0\] \(modal\.dampnig\).*unknown setting; known: .*damping"):
        expand_runs(_config(numerics={"dampnig": 0.1}))


def test_theory_amplitudes_default_to_every_region():
    config = _config()
    config["regions"].append({"name": "b", "model": "linear", "amplitude": [0.03, 0.01], "period_ratio": 1.2})
    assert theory_amplitudes(config) == ["0.01", "0.03"]


@pytest.mark.parametrize(
    "edit, key, value, allowed",
    [
        (lambda c: c.update(colour="red"), "colour", "'red'", "unknown key; allowed here: "),
        (lambda c: c["regions"][0].update(amplitude=[0.01, -0.02]), r"regions[0].amplitude[1]", "-0.02", "must be > 0"),
        (lambda c: c["regions"][0].update(period_ratio=0), r"regions[0].period_ratio", "0", "must be > 0"),
        (lambda c: c["regions"][0].update(model="cfd"), r"regions[0].model", "'cfd'", "must be one of linear, modal, sph"),
        (lambda c: c["regions"][0].update(resolution=2), r"regions[0].resolution", "2", "must be >= 4"),
    ],
)
def test_schema_errors_name_key_value_and_allowed_range(edit, key, value, allowed):
    config = _config()
    edit(config)
    with pytest.raises(InputError) as info:
        check_campaign_config(config, SCHEMA)
    assert str(info.value).startswith(f"{key} = {value}: {allowed}")
