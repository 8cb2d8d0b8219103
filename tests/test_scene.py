"""Scene: defaults, derived quantities and the error messages for bad values."""

import math

import numpy as np
import pytest

from campaign.errors import SceneError
from campaign.scene import Probe, Scene, Sway, Tank, default_probes, natural_angular_frequency


def test_defaults_are_the_reference_case():
    scene = Scene.from_ratios(amplitude=0.01, period_ratio=1.0)
    assert (scene.tank.length, scene.tank.height, scene.tank.fill_depth) == (1.0, 1.0, 0.35)
    assert scene.probe_names == ["eta1", "eta5", "eta50", "eta95", "eta99"]
    np.testing.assert_allclose(scene.probe_positions, [0.01, 0.05, 0.50, 0.95, 0.99])
    # T1 of the reference study (docs/theory.md section 1)
    assert scene.natural_period(1) == pytest.approx(1.26512, abs=5e-6)
    assert scene.period_ratio == pytest.approx(1.0)


def test_natural_frequency_closed_form():
    for n in range(1, 6):
        k = n * math.pi
        assert natural_angular_frequency(n, 1.0, 0.35, 9.81) == pytest.approx(math.sqrt(9.81 * k * math.tanh(0.35 * k)), rel=1e-14)


def test_sway_without_ramp_is_a_sine():
    sway = Sway(amplitude_ratio=0.02, period=1.3)
    t = np.linspace(0.0, 5.0, 101)
    w = 2 * math.pi / 1.3
    np.testing.assert_allclose(sway.displacement(t, 1.0), 0.02 * np.sin(w * t), atol=1e-15)
    np.testing.assert_allclose(sway.acceleration(t, 1.0), -0.02 * w**2 * np.sin(w * t), atol=1e-13)


def test_ramped_sway_derivatives_are_consistent():
    """Velocity and acceleration are the time derivatives of the displacement (central differences)."""
    sway = Sway(amplitude_ratio=0.03, period=1.1, ramp_periods=2.0)
    t = np.linspace(0.05, 4.0, 400)
    dt = 1e-5
    num_v = (sway.displacement(t + dt, 1.0) - sway.displacement(t - dt, 1.0)) / (2 * dt)
    num_a = (sway.velocity(t + dt, 1.0) - sway.velocity(t - dt, 1.0)) / (2 * dt)
    np.testing.assert_allclose(sway.velocity(t, 1.0), num_v, atol=1e-8)
    np.testing.assert_allclose(sway.acceleration(t, 1.0), num_a, atol=1e-7)
    # starts from rest with zero acceleration and reaches the full sine after the ramp
    assert sway.displacement(0.0, 1.0) == 0.0 and sway.velocity(0.0, 1.0) == 0.0
    assert sway.acceleration(0.0, 1.0) == 0.0
    late = np.linspace(2.2, 6.0, 50)
    np.testing.assert_allclose(sway.displacement(late, 1.0), 0.03 * np.sin(2 * math.pi * late / 1.1), atol=1e-15)


@pytest.mark.parametrize(
    "make, field, value",
    [
        (lambda: Tank(fill_depth=0.0), "tank.fill_depth", "0.0"),
        (lambda: Tank(fill_depth=1.0), "tank.fill_depth", "1.0"),
        (lambda: Tank(fill_depth=-0.2), "tank.fill_depth", "-0.2"),
        (lambda: Tank(length=0.0), "tank.length", "0.0"),
        (lambda: Sway(amplitude_ratio=-0.01, period=1.0), "sway.amplitude", "-0.01"),
        (lambda: Sway(amplitude_ratio=0.01, period=0.0), "sway.period", "0.0"),
        (lambda: Sway(amplitude_ratio=0.01, period=-1.0), "sway.period", "-1.0"),
        (lambda: Scene.from_ratios(0.01, 0.0), "sway.period_ratio", "0.0"),
        (lambda: Scene.from_ratios(0.01, 1.0, probes=(Probe("eta120", 1.2),)), "probes.eta120", "1.2"),
        (lambda: Scene.from_ratios(0.01, 1.0, probes=(Probe("bad", -0.1),)), "probes.bad", "-0.1"),
        (lambda: Scene.from_ratios(0.01, 1.0, gravity=0.0), "gravity", "0.0"),
    ],
)
def test_bad_values_name_field_value_and_range(make, field, value):
    with pytest.raises(SceneError) as info:
        make()
    message = str(info.value)
    assert message.startswith(f"{field} = {value}")
    assert "must" in message


def test_fill_depth_message_gives_the_allowed_range():
    with pytest.raises(SceneError, match=r"0 < fill_depth < tank.height = 1.0 m"):
        Tank(fill_depth=1.5)


def test_default_probes_are_named_in_centimetres():
    assert [p.name for p in default_probes()] == ["eta1", "eta5", "eta50", "eta95", "eta99"]
