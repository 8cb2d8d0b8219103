"""campaign.config: typed run configuration, closed numerics, errors naming the option."""

import math

import pytest

from campaign.config import (
    LinearSettings,
    RunConfig,
    build_run_config,
    build_run_controls,
    read_numerics,
    settings_from_dict,
)
from campaign.errors import InputError
from campaign.scene import Scene

BASE = {"model": "modal", "amplitude": 0.01, "period_ratio": 1.044}


def test_defaults_give_the_reference_scene_and_documented_duration():
    config = build_run_config(BASE)
    assert config.scene == Scene.from_ratios(0.01, 1.044)
    assert config.periods == 100.0 and config.samples_per_period == 100
    assert config.duration == pytest.approx(100 * config.scene.sway.period)
    assert config.output_interval == pytest.approx(config.scene.sway.period / 100)
    assert config.n_samples == 100 * 100 + 1


@pytest.mark.parametrize(
    "change, option",
    [
        ({"amplitude": -0.01}, "--amplitude"),
        ({"amplitude": math.nan}, "--amplitude"),
        ({"period_ratio": 0.0}, "--period-ratio"),
        ({"fill_depth": 1.5}, "--fill-depth"),
        ({"tank_length": -1.0}, "--tank-length"),
        ({"gravity": 0.0}, "--gravity"),
        ({"probes": [0.5, 2.0]}, "--probes"),
        ({"periods": 0.0}, "--periods"),
        ({"samples_per_period": 2}, "--samples-per-period"),
        ({"samples_per_period": 7}, "--samples-per-period"),  # does not divide modal steps_per_period = 200
        ({"periods": 1.2345}, "--periods"),  # 123.45 samples is not a whole number
        ({"model": "fem"}, "--model"),
        ({"resolution": 40}, "--resolution"),  # resolution is an SPH option
        ({"amplitude": None}, "--amplitude"),
        ({"fill_dept": 0.3}, "--fill-dept"),  # unknown option
    ],
)
def test_bad_values_name_the_option(change, option):
    with pytest.raises(InputError) as info:
        build_run_config({**BASE, **change})
    assert info.value.field == option
    assert "\n" not in str(info.value)


def test_numerics_sections_override_defaults_and_unknown_keys_are_refused(tmp_path):
    path = tmp_path / "numerics.yaml"
    path.write_text("modal:\n  damping: 0.02\n  form: explicit\nlinear:\n  damping: 0.005\n")
    numerics = read_numerics(path)
    config = build_run_config(BASE, numerics)
    assert config.settings.damping == 0.02 and config.settings.form == "explicit"
    assert build_run_config({**BASE, "model": "linear"}, numerics).settings == LinearSettings(damping=0.005)
    with pytest.raises(InputError, match=r"modal\.dampng"):
        build_run_config(BASE, {"modal": {"dampng": 0.02}})
    with pytest.raises(InputError, match=r"modal\.damping"):
        build_run_config(BASE, {"modal": {"damping": 1.5}})
    path.write_text("fem:\n  order: 2\n")
    with pytest.raises(InputError, match="unknown section"):
        read_numerics(path)
    path.write_text("- a list\n")
    with pytest.raises(InputError, match="--numerics"):
        read_numerics(path)
    with pytest.raises(InputError, match="--numerics"):
        read_numerics(tmp_path / "missing.yaml")


def test_linear_settings_are_closed():
    with pytest.raises(InputError, match="linear.start"):
        settings_from_dict("linear", {"start": "sometime"})
    with pytest.raises(InputError, match="linear.n_modes"):
        LinearSettings(n_modes=0)
    with pytest.raises(InputError, match="linear.colour"):
        LinearSettings.from_dict({"colour": "blue"})
    assert LinearSettings.from_dict(LinearSettings().to_dict()) == LinearSettings()


def test_fingerprint_covers_every_result_setting_and_nothing_else():
    config = build_run_config(BASE)
    same = build_run_config(dict(BASE))
    assert config.fingerprint() == same.fingerprint()
    for change in ({"amplitude": 0.011}, {"period_ratio": 1.05}, {"periods": 50}, {"fill_depth": 0.3},
                   {"samples_per_period": 50}, {"probes": [0.05]}):
        assert build_run_config({**BASE, **change}).fingerprint() != config.fingerprint(), change
    damped = build_run_config(BASE, {"modal": {"damping": 0.02}})
    assert damped.fingerprint() != config.fingerprint()
    # run controls are not part of the configuration
    build_run_controls(config, checkpoint_every=1.0, threads=1)
    assert build_run_config(BASE).fingerprint() == config.fingerprint()


def test_options_over_a_recorded_config_keep_the_rest():
    base = build_run_config({**BASE, "fill_depth": 0.3, "periods": 20}, {"modal": {"damping": 0.03}})
    again = build_run_config({}, base=base)
    assert again == base
    longer = build_run_config({"periods": 40}, base=base)
    assert longer.periods == 40 and longer.scene == base.scene and longer.settings == base.settings
    other = build_run_config({"period_ratio": 0.9}, base=base)
    assert other.scene.period_ratio == pytest.approx(0.9) and other.scene.tank == base.scene.tank
    linear = build_run_config({"model": "linear"}, base=base)
    assert isinstance(linear.settings, LinearSettings) and linear.scene == base.scene


def test_controls_check_snapshot_times_and_threads():
    config = build_run_config(BASE)
    with pytest.raises(InputError, match="--snapshots"):
        build_run_controls(config, snapshots=[1.0])  # snapshots need the SPH model
    with pytest.raises(InputError, match="--threads"):
        build_run_controls(config, threads=0)
    with pytest.raises(InputError, match="--resume"):
        build_run_controls(config, resume="maybe")
    with pytest.raises(InputError, match="--checkpoint-every"):
        build_run_controls(config, checkpoint_every=-1.0)
    assert isinstance(config, RunConfig)


def test_a_later_setting_at_its_neutral_value_leaves_the_fingerprint_alone():
    """sph.mass_flux and sph.les_wall_strain came after run files existed: at the value of the solver
    before them they are not part of the record, so those runs keep their ids; at another value they
    enter the fingerprint like every setting."""
    sph = {**BASE, "model": "sph", "resolution": 10}
    plain = build_run_config(sph)
    off = build_run_config(sph, {"sph": {"mass_flux": False}})
    on = build_run_config(sph, {"sph": {"mass_flux": True}})
    assert "mass_flux" not in plain.record()["settings"] and plain.settings.mass_flux is False
    assert off.fingerprint() == plain.fingerprint()
    assert on.record()["settings"]["mass_flux"] is True and on.fingerprint() != plain.fingerprint()
    no_slip = build_run_config(sph, {"sph": {"les_wall_strain": "no_slip"}})
    free_slip = build_run_config(sph, {"sph": {"les_wall_strain": "free_slip"}})
    assert "les_wall_strain" not in plain.record()["settings"] and no_slip.fingerprint() == plain.fingerprint()
    assert free_slip.fingerprint() != plain.fingerprint()
