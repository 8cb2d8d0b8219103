"""fidelity: auto in a campaign: one model per grid point, the same in the grid and in campaign run,
recorded in the run file and in the WEFD table."""

import json

import pytest
import xarray as xr

from campaign.analysis.reduction import reduce_campaign_loop
from campaign.cli import main
from campaign.errors import InputError
from campaign.fidelity.campaign import auto_run_options, grid_choice
from campaign.grid import expand_runs
from campaign.scene import Scene


def _config(model="modal", fidelity="auto", **region):
    return {
        "name": "fid", "periods": 30, "transient_periods": 20, "scene": {},
        "regions": [{"name": "auto", "model": model, "fidelity": fidelity, "amplitude": [0.001, 0.01],
                     "period_ratio": [0.7, 1.5], **region}],
    }


def test_grid_points_get_their_level_and_run_lands_on_the_expected_path(tmp_path):
    specs = expand_runs(_config())
    models = {(s.amplitude, s.period_ratio): s.model for s in specs}
    for s in specs:
        expected = grid_choice(Scene.from_ratios(float(s.amplitude), float(s.period_ratio)), "modal").run_model
        assert s.model == expected
        assert s.ceiling == "modal" and s.arguments()[:2] == ["--model", "modal"]
        assert "--fidelity" in s.arguments()
    assert set(models.values()) == {"linear", "modal"}, models  # both levels occur on this grid
    paths = []
    for s in specs:
        out = tmp_path / s.path
        assert main(["run", *s.arguments(), "--out", str(out), "--quiet"]) == 0
        ds = xr.open_dataset(out)
        assert ds.attrs["model"] == s.model == ds.attrs["fidelity_level"]
        assert float(ds.attrs["setting_damping"]) == 0.01  # the theory runs are damped like the estimates
        assert ds.attrs["fingerprint"].startswith(s.fingerprint[:10])
        assert ds.attrs["fidelity_ceiling"] == "modal" and ds.attrs["fidelity_reason"].startswith(s.model)
        criteria = json.loads(ds.attrs["fidelity_criteria"])
        assert criteria and all("value" in c and "held" in c for c in criteria)
        ds.close()
        paths.append(out)
    table = reduce_campaign_loop(paths, transient_periods=20)
    for (a, r), model in models.items():
        point = table.sel(amplitude=float(a), period_ratio=float(r))
        assert str(point["fidelity_level"].values) == model == str(point["model"].values)
        assert str(point["fidelity_reason"].values).startswith(model)


def test_fixed_regions_are_unchanged_and_carry_no_level(tmp_path):
    specs = expand_runs(_config(fidelity="fixed"))
    assert {s.model for s in specs} == {"modal"}
    assert all("--fidelity" not in s.arguments() and s.ceiling == "" for s in specs)
    with pytest.raises(InputError, match="fidelity"):
        expand_runs(_config(fidelity="sometimes"))


def test_auto_options_drop_the_resolution_below_sph():
    options, numerics, attrs = auto_run_options({"model": "sph", "amplitude": 0.001, "period_ratio": 1.5,
                                                 "resolution": 20})
    assert options["model"] == "linear" and options["resolution"] is None
    assert numerics["linear"]["damping"] == numerics["modal"]["damping"] == 0.01
    _, numerics, _ = auto_run_options({"model": "modal", "amplitude": 0.001, "period_ratio": 1.5},
                                      {"modal": {"damping": 0.03}})
    assert numerics["linear"]["damping"] == 0.03
    assert attrs["fidelity_level"] == "linear" and attrs["fidelity_ceiling"] == "sph"
    options, _, attrs = auto_run_options({"model": "sph", "amplitude": 0.03, "period_ratio": 0.867, "resolution": 20})
    assert options["model"] == "sph" and options["resolution"] == 20
    assert "modal rejected" in attrs["fidelity_reason"]


def test_run_refuses_auto_with_from(capsys, tmp_path):
    assert main(["run", "--fidelity", "auto", "--from", str(tmp_path / "x.nc"), "--out", str(tmp_path / "y.nc")]) == 2
    assert "--fidelity" in capsys.readouterr().err


def test_auto_sph_points_get_the_advised_terms_and_record_them():
    """A quiet scene that still needs SPH (A/L = 0.01, T/T1 = 1.3, near 2 T2) runs without
    shifting and LES; the caller's sph section wins; the advice is in the run-file attributes."""
    options, numerics, attrs = auto_run_options({"model": "sph", "amplitude": 0.01, "period_ratio": 1.3,
                                                 "resolution": 20})
    assert options["model"] == "sph"
    assert numerics["sph"] == {"les": False, "van_driest": False, "shifting": "none"}
    advice = {a["name"]: a for a in json.loads(attrs["fidelity_sph_advice"])}
    assert advice["shifting"]["source"] == "auto" and "wave slope" in advice["shifting"]["reason"]
    _, numerics, attrs = auto_run_options({"model": "sph", "amplitude": 0.01, "period_ratio": 1.3,
                                           "resolution": 20}, {"sph": {"shifting": "sun2019_flow"}})
    assert numerics["sph"]["shifting"] == "sun2019_flow" and numerics["sph"]["les"] is False
    advice = {a["name"]: a for a in json.loads(attrs["fidelity_sph_advice"])}
    assert advice["shifting"]["source"] == "override"
    _, numerics, _ = auto_run_options({"model": "sph", "amplitude": 0.03, "period_ratio": 0.867, "resolution": 20})
    assert numerics["sph"] == {}  # a violent scene keeps every term of the reference preset


def test_grid_and_campaign_run_agree_on_an_auto_sph_point_with_advised_terms(tmp_path, capsys):
    """The grid's run id of an auto SPH point includes the advised terms, as ``campaign run
    --fidelity auto`` computes them from the region's numerics file (so the run lands on its path)."""
    import yaml

    config = _config(model="sph", resolution=10, amplitude=[0.01, 0.03], period_ratio=[0.867, 1.3])
    specs = {(s.amplitude, s.period_ratio): s for s in expand_runs(config)}
    terms = {}
    for point in (("0.01", "1.3"), ("0.03", "0.867")):
        s = specs[point]
        assert s.model == "sph"
        numerics = tmp_path / "numerics.yaml"
        numerics.write_text(yaml.safe_dump(dict(s.numerics)))
        assert main(["run", *s.arguments(), "--numerics", str(numerics), "--out", str(tmp_path / "x.nc"),
                     "--dry-run"]) == 0
        record = yaml.safe_load(capsys.readouterr().out)
        assert record["fingerprint"] == s.fingerprint
        terms[point] = (record["settings"]["shifting"], record["settings"]["les"])
    assert terms[("0.01", "1.3")] == ("none", False)  # quiet
    assert terms[("0.03", "0.867")][0] != "none" and terms[("0.03", "0.867")][1] is True  # violent: every term on


def test_physics_auto_keeps_sph_at_every_point_and_agrees_with_campaign_run(tmp_path, capsys):
    """``physics: auto`` (the long-run setting): SPH at every point, the terms advised for its scene,
    and ``campaign run --physics auto`` lands on the grid's run id; a modal region or fidelity auto
    with it is refused naming the key."""
    import yaml

    config = _config(model="sph", fidelity="fixed", resolution=10, amplitude=[0.01, 0.03],
                     period_ratio=[0.867, 1.3], physics="auto")
    specs = {(s.amplitude, s.period_ratio): s for s in expand_runs(config)}
    assert {s.model for s in specs.values()} == {"sph"} and len(specs) == 4
    terms = {}
    for point in (("0.01", "1.3"), ("0.03", "0.867")):
        s = specs[point]
        assert "--physics" in s.arguments() and "--fidelity" not in s.arguments()
        numerics = tmp_path / "numerics.yaml"
        numerics.write_text(yaml.safe_dump(dict(s.numerics)))
        assert main(["run", *s.arguments(), "--numerics", str(numerics), "--out", str(tmp_path / "x.nc"),
                     "--dry-run"]) == 0
        record = yaml.safe_load(capsys.readouterr().out)
        assert record["fingerprint"] == s.fingerprint and record["physics"] == "auto"
        terms[point] = (record["settings"]["shifting"], record["settings"]["les"])
    assert terms[("0.01", "1.3")] == ("none", False)  # quiet: no shifting, no LES
    assert terms[("0.03", "0.867")][0] != "none" and terms[("0.03", "0.867")][1] is True
    reference = {(s.amplitude, s.period_ratio): s for s in expand_runs({**config, "regions": [
        {**config["regions"][0], "physics": "reference"}]})}
    assert reference[("0.03", "0.867")].fingerprint == specs[("0.03", "0.867")].fingerprint  # nothing advised
    assert reference[("0.01", "1.3")].fingerprint != specs[("0.01", "1.3")].fingerprint
    for bad in ({"model": "modal", "resolution": None, "physics": "auto"}, {"fidelity": "auto", "physics": "auto"}):
        with pytest.raises(InputError, match=r"regions\[0\]\.physics = 'auto'"):
            expand_runs({**config, "regions": [{**config["regions"][0], **bad}]})
    assert main(["run", "--model", "modal", "--physics", "auto", "--out", str(tmp_path / "m.nc"), "--dry-run"]) == 2
