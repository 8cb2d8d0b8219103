"""SPHSettings: presets, round trip, and errors that name the key, the value and what is allowed."""

import pytest

from campaign.errors import InputError
from campaign.sph.integrators import INTEGRATORS
from campaign.sph.settings import DENSITY_DIFFUSION, PRESETS, STARTUPS, SPHSettings


def test_presets_differ_where_the_issue_says():
    ref = SPHSettings.preset("reference", resolution=40)
    fast = SPHSettings.preset("fast", resolution=40)
    assert ref.integrator == "rk4" and ref.density_diffusion == "les" and ref.les and ref.van_driest
    assert INTEGRATORS[fast.integrator].evaluations_per_step == 2
    assert fast.density_diffusion == "antuono" and not fast.les
    assert ref.smagorinsky == 0.18
    assert (ref.cfl_acoustic, ref.cfl_force, ref.cfl_viscous, ref.dt_length) == (0.6, 0.3, 0.031, "support")
    assert set(PRESETS) == {"reference", "fast"}


def test_round_trip():
    s = SPHSettings.preset("fast", resolution=20, delta=0.05)
    d = s.to_dict()
    assert SPHSettings.from_dict(d) == s
    assert d["resolution"] == 20 and d["delta"] == 0.05


@pytest.mark.parametrize(
    "data, field",
    [
        ({"integrator": "euler"}, "sph.integrator"),
        ({"density_diffusion": "fourtakas"}, "sph.density_diffusion"),
        ({"startup": "jump"}, "sph.startup"),
        ({"resolution": 2}, "sph.resolution"),
        ({"resolution": 20.5}, "sph.resolution"),
        ({"les": "yes"}, "sph.les"),
        ({"cfl_acoustic": -1.0}, "sph.cfl_acoustic"),
        ({"viscosity": float("nan")}, "sph.viscosity"),
        ({"nonsense": 1}, "sph.nonsense"),
        ({"les_wall_strain": "partial"}, "sph.les_wall_strain"),
    ],
)
def test_bad_values_name_the_key(data, field):
    with pytest.raises(InputError) as err:
        SPHSettings.from_dict(data)
    assert err.value.field == field
    assert field in str(err.value)


def test_mass_flux_needs_the_quasi_lagrangian_terms():
    with pytest.raises(InputError, match="quasi_lagrangian") as err:
        SPHSettings.from_dict({"mass_flux": True, "quasi_lagrangian": False})
    assert err.value.field == "sph.mass_flux"


def test_unknown_preset():
    with pytest.raises(InputError, match="sph.preset"):
        SPHSettings.preset("medium")


def test_registries_are_documented():
    for registry in (INTEGRATORS, DENSITY_DIFFUSION, STARTUPS):
        assert len(registry) >= 2
    for cls in INTEGRATORS.values():
        assert cls.description and cls.evaluations_per_step in (2, 4)
