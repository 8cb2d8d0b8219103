"""The automatic fidelity choice (campaign.fidelity): properties over the (A/L, T/T1) plane, the
criteria's values, overrides, and the chosen theory's WEFD against the modal ODEs."""

import json
import logging
import math
from dataclasses import replace

import numpy as np
import pytest

from campaign.cli import main
from campaign.errors import InputError
from campaign.fidelity import DEFAULT_THRESHOLDS, LEVEL_NAMES, FidelityThresholds, choose, level_criteria, scene_measures
from campaign.fidelity.physics import recommend_sph
from campaign.scene import Scene, Tank
from campaign.sph.settings import SPHSettings
from campaign.theory.coefficients import modal_coefficients, second_mode_coefficients
from campaign.theory.validity import resonance_ratios

RES = {"T1": 1.0, **resonance_ratios(1.0, 0.35, 9.81)}
SEED = 7


@pytest.fixture
def rng():
    """A fresh generator per test (seed 7): a test's inputs do not depend on which tests ran before."""
    return np.random.default_rng(SEED)


def _far_from_resonances(ratio: float, margin: float) -> bool:
    return all(abs(ratio - r) / r > margin for r in RES.values())


def _random_ratios(rng, n, lo=0.5, hi=1.6):
    return rng.uniform(lo, hi, n)


def test_tiny_amplitude_far_from_resonance_is_linear(rng):
    ratios = [r for r in _random_ratios(rng, 60) if _far_from_resonances(r, 0.08)]
    assert len(ratios) > 20
    for ratio in ratios:
        for amplitude in (1e-4, 3e-4):
            c = choose(Scene.from_ratios(amplitude, ratio))
            assert c.level == "linear", (amplitude, ratio, c.summary)
            assert c.valid and not c.rejected


@pytest.mark.parametrize("ratio", [0.96, 0.98, 1.0, 1.02, 1.04])
def test_near_T1_at_three_percent_is_neither_linear_nor_duffing(ratio):
    c = choose(Scene.from_ratios(0.03, ratio))
    assert c.level not in ("linear", "duffing"), c.summary
    assert {"linear", "duffing"} <= set(c.rejected)
    assert "linear" not in c.alternatives and "duffing" not in c.alternatives


@pytest.mark.parametrize("amplitude", [0.001, 0.01, 0.03])
@pytest.mark.parametrize("offset", [-0.015, 0.0, 0.015])
def test_near_2T2_is_not_duffing(amplitude, offset):
    ratio = RES["2T2"] * (1 + offset)
    c = choose(Scene.from_ratios(amplitude, ratio))
    assert c.level != "duffing"
    duffing = {k.name: k for k in level_criteria("duffing", c.measures)}
    assert not duffing["far_from_2T2"].held and duffing["far_from_2T2"].value == pytest.approx(abs(offset), abs=1e-9)
    assert "duffing" not in c.alternatives


def test_choice_is_the_cheapest_valid_level_and_reasons_carry_values(rng):
    for amplitude in (0.001, 0.003, 0.01, 0.03):
        for ratio in _random_ratios(rng, 12):
            c = choose(Scene.from_ratios(amplitude, ratio))
            order = LEVEL_NAMES.index(c.level)
            for name in LEVEL_NAMES[:order]:
                assert c.rejected[name] and not any(k.held for k in c.rejected[name])
            for name in c.alternatives:
                assert LEVEL_NAMES.index(name) > order or c.fallback
                assert all(k.held for k in level_criteria(name, c.measures, resolution=c.resolution))
            if not c.fallback:
                assert c.valid
            for k in c.reasons + tuple(x for v in c.rejected.values() for x in v):
                assert k.text and k.name
                if math.isfinite(k.value):
                    assert f"{k.value:.4g}" in k.text or f"{k.value:.3g}" in k.text
            record = json.loads(json.dumps(c.to_dict()))
            assert record["level"] == c.level and len(record["reasons"]) == len(c.reasons)


def test_linear_validity_shrinks_with_amplitude(rng):
    for ratio in _random_ratios(rng, 20):
        held = [all(k.held for k in level_criteria("linear", scene_measures(Scene.from_ratios(a, ratio))))
                for a in (1e-4, 1e-3, 3e-3, 1e-2, 3e-2)]
        assert held == sorted(held, reverse=True), (ratio, held)


def test_second_order_ratio_is_the_mode2_response_over_mode1():
    scene = Scene.from_ratios(0.002, 0.75)
    m = scene_measures(scene)
    c = modal_coefficients(1.0, 0.35, 9.81)
    h0, h2 = second_mode_coefficients(scene.sway.angular_frequency, c)
    assert m.second_order_ratio == pytest.approx(m.linear_beta1 * (abs(h0) + abs(h2)), rel=1e-12)
    # proportional to A (a perturbation measure), the cubic ratio to A^2
    m2 = scene_measures(Scene.from_ratios(0.004, 0.75))
    assert m2.second_order_ratio / m.second_order_ratio == pytest.approx(2.0, rel=1e-9)
    assert m2.cubic_ratio / m.cubic_ratio == pytest.approx(4.0, rel=1e-9)
    assert m.resonance_distance["T1"] == pytest.approx(0.25, rel=1e-12)


def test_chosen_theory_is_within_the_tolerance_of_the_modal_odes():
    """Where linear or Duffing is chosen, its steady WEFD is within wefd_tolerance of the ODEs."""
    from campaign.analysis.wefd import maxima_statistics
    from campaign.theory.modal import ModalSettings, integrate_many

    points = [(0.003, 0.75), (0.003, 1.42), (0.01, 1.46), (0.01, 0.85), (0.01, 1.15), (0.003, 0.93)]
    choices = [choose(Scene.from_ratios(a, r)) for a, r in points]
    levels = {c.level for c in choices}
    assert {"linear", "duffing"} <= levels, [c.summary for c in choices]
    scenes = [Scene.from_ratios(a, r) for a, r in points]
    results = integrate_many(scenes, ModalSettings(damping=DEFAULT_THRESHOLDS.damping), 300, 50)
    for c, scene, res in zip(choices, scenes, results):
        stats = maxima_statistics(res.time, res.eta, scene.sway.period, transient_periods=250)
        ode = stats.eta_max_mean[1]  # eta5
        theory = c.measures.linear_eta[1] if c.level == "linear" else c.measures.duffing_eta[1]
        if c.level in ("linear", "duffing"):
            assert abs(theory / ode - 1) < DEFAULT_THRESHOLDS.wefd_tolerance, (c.summary, theory, ode)


def test_second_order_estimate_bounds_the_linear_error_against_the_odes(rng):
    """The linear criterion's value bounds |linear / ODE - 1| at every probe away from nodes."""
    from campaign.analysis.wefd import maxima_statistics
    from campaign.theory.modal import ModalSettings, integrate_many

    ratios = [r for r in rng.uniform(0.62, 1.5, 40) if _far_from_resonances(r, 0.06)][:5]
    points = [(a, r) for a in (0.003, 0.01) for r in ratios]
    scenes = [Scene.from_ratios(a, r) for a, r in points]
    results = integrate_many(scenes, ModalSettings(damping=DEFAULT_THRESHOLDS.damping), 300, 50)
    checked = 0
    for scene, res in zip(scenes, results):
        m = scene_measures(scene)
        ode = maxima_statistics(res.time, res.eta, scene.sway.period, transient_periods=250).eta_max_mean
        top = max(m.linear_eta)
        for p, lin in enumerate(m.linear_eta):
            if lin >= DEFAULT_THRESHOLDS.node_fraction * top:
                assert abs(lin / ode[p] - 1) <= m.second_order_amplitude / lin, (scene.period_ratio, p)
                checked += 1
    assert checked >= 30


def test_override_is_recorded_and_warns_when_invalid(caplog):
    scene = Scene.from_ratios(0.03, 1.0)
    with caplog.at_level(logging.WARNING, logger="campaign.fidelity.choice"):
        c = choose(scene, override="linear")
    assert c.level == "linear" and c.overridden and not c.valid
    assert "override" in caplog.text and "linear fails" in caplog.text
    auto = choose(scene, override="auto")
    assert not auto.overridden and auto.level == "sph"
    with pytest.raises(InputError, match="fidelity"):
        choose(scene, override="cfd")
    with pytest.raises(InputError, match="levels considered"):
        choose(scene, levels=("linear", "modal"), override="sph")


def test_levels_restrict_the_choice_and_fall_back_to_the_top():
    c = choose(Scene.from_ratios(0.03, 1.0), levels=("linear", "modal"))
    assert c.level == "modal" and c.fallback and not c.valid
    assert c.considered == ("linear", "modal")


def test_sph_needs_the_wave_resolved():
    scene = Scene.from_ratios(0.001, 1.5)
    small = {k.name: k for k in level_criteria("sph", scene_measures(scene), resolution=40)}["wave_resolved"]
    m = scene_measures(scene)
    assert small.value == pytest.approx(2 * m.eta_max / (0.35 / 40), rel=1e-12)
    assert not small.held
    need = math.ceil(DEFAULT_THRESHOLDS.min_particles_per_height * 0.35 / (2 * m.eta_max))
    assert level_criteria("sph", m, resolution=need)[0].held
    assert not level_criteria("sph", m, resolution=need - 1)[0].held


def test_critical_depth_rule_of_the_modal_level():
    m = scene_measures(Scene.from_ratios(0.01, 1.03))
    near = replace(m, critical_distance=0.001, frequency_shift=5 * m.damping)
    crit = {k.name: k for k in level_criteria("modal", near)}["critical_depth"]
    assert not crit.held
    assert {k.name: k for k in level_criteria("modal", replace(near, frequency_shift=0.5 * m.damping))}["critical_depth"].held
    assert {k.name: k for k in level_criteria("modal", replace(near, critical_distance=0.05))}["critical_depth"].held
    far = replace(near, resonance_distance={**near.resonance_distance, "T1": 0.1})
    assert {k.name: k for k in level_criteria("modal", far)}["critical_depth"].held


def test_depth_enters_the_measures():
    deep = scene_measures(Scene.from_ratios(0.01, 0.9, tank=Tank(fill_depth=0.5)))
    seed = scene_measures(Scene.from_ratios(0.01, 0.9))
    assert deep.critical_distance == pytest.approx(seed.critical_distance + 0.15, abs=1e-12)
    assert deep.m_natural < seed.m_natural < 0  # softer spring deeper (docs/theory.md 4.3)


def test_thresholds_are_validated_and_recorded():
    with pytest.raises(InputError, match="fidelity.wefd_tolerance"):
        FidelityThresholds(wefd_tolerance=-1.0)
    with pytest.raises(InputError, match="fidelity.nope"):
        FidelityThresholds.from_dict({"nope": 1})
    th = FidelityThresholds.from_dict({"wefd_tolerance": 0.1, "validity": {"resonance_tolerance": 0.05}})
    assert th.validity.resonance_tolerance == 0.05
    assert json.loads(th.to_attrs()["fidelity_thresholds"])["wefd_tolerance"] == 0.1
    loose = choose(Scene.from_ratios(0.01, 0.7), th)
    strict = choose(Scene.from_ratios(0.01, 0.7))
    assert LEVEL_NAMES.index(loose.level) <= LEVEL_NAMES.index(strict.level)


def test_les_follows_the_steepness():
    calm = Scene.from_ratios(0.005, 1.5)
    steep = Scene.from_ratios(0.03, 0.87)
    a_calm = recommend_sph(calm, scene_measures(calm))
    a_steep = recommend_sph(steep, scene_measures(steep))
    assert a_calm.settings.les is False and a_calm.settings.van_driest is False
    assert a_steep.settings.les is True
    base = SPHSettings.preset("reference", resolution=40)
    changed = {k for k, v in a_calm.settings.to_dict().items() if v != base.to_dict()[k]}
    assert changed == {"les", "van_driest", "shifting"}
    forced = recommend_sph(calm, scene_measures(calm), overrides={"les": True})
    assert forced.settings.les is True
    assert [a.source for a in forced.advice if a.name == "les"] == ["override"]
    assert a_steep.reynolds > DEFAULT_THRESHOLDS.les_reynolds > 0


def test_cli_prints_level_and_reasons(capsys):
    assert main(["fidelity", "--amplitude", "0.01", "--period-ratio", "1.5"]) == 0
    out = capsys.readouterr().out
    assert "level: linear" in out and "second_order" in out and "held" in out
    assert main(["fidelity", "--amplitude", "0.03", "--period-ratio", "0.867", "--json"]) == 0
    record = json.loads(capsys.readouterr().out)
    assert record["level"] == "sph" and record["rejected"]["modal"] and "sph_advice" in record
    assert main(["fidelity", "--amplitude", "0.03", "--period-ratio", "1.0", "--override", "sph",
                 "--max-level", "modal"]) == 2
    assert "--override" in capsys.readouterr().err


def test_cli_fill_depth_and_resolution_reach_the_choice(capsys):
    assert main(["fidelity", "--amplitude", "0.03", "--period-ratio", "0.867", "--fill-depth", "0.5",
                 "--resolution", "20", "--json"]) == 0
    record = json.loads(capsys.readouterr().out)
    assert record["measures"]["depth_ratio"] == 0.5
    assert record["measures"]["critical_distance"] == pytest.approx(0.5 - 0.336801, abs=1e-5)
    assert record["resolution"] == 20
    assert record["level"] == "sph" and record["sph_advice"]["settings"]["resolution"] == 20


def test_wave_slope_is_the_steeper_of_the_two_forced_modes():
    """Near T3 (T/T1 = 0.52) mode 3 is the steep wave: the slope is k3 |beta3| there, k1 |beta1| at T1."""
    near_t3 = scene_measures(Scene.from_ratios(0.01, 0.55))
    assert near_t3.wave_slope == pytest.approx(3 * math.pi * near_t3.mode3_beta)
    assert near_t3.wave_slope > 5 * near_t3.steepness
    near_t1 = scene_measures(Scene.from_ratios(0.01, 1.044))
    assert near_t1.wave_slope == pytest.approx(near_t1.steepness) and near_t1.wave_slope > 3 * math.pi * near_t1.mode3_beta
    assert scene_measures(Scene.from_ratios(0.0, 1.0)).wave_slope == 0.0


def test_shifting_follows_the_wave_slope():
    """Shifting off below shifting_slope (still water, the linear scene), the base law above it;
    LES on near T3 too, where the steep wave is mode 3's (k1|beta1| = 0.05, k3|beta3| = 0.30); an
    override wins."""
    limit = DEFAULT_THRESHOLDS.shifting_slope
    for amplitude, ratio in ((0.0, 1.0), (0.01, 1.5)):
        scene = Scene.from_ratios(amplitude, ratio)
        m = scene_measures(scene)
        advice = recommend_sph(scene, m)
        assert m.wave_slope < limit and advice.settings.shifting == "none"
        assert [a.reason for a in advice.advice if a.name == "shifting"][0].startswith("shifting off")
    for amplitude, ratio in ((0.01, 0.55), (0.03, 0.867), (0.01, 1.044)):
        scene = Scene.from_ratios(amplitude, ratio)
        m = scene_measures(scene)
        advice = recommend_sph(scene, m)
        assert m.wave_slope >= limit and advice.settings.shifting == SPHSettings().shifting != "none"
        assert advice.settings.les is True
    calm = Scene.from_ratios(0.01, 1.5)
    kept = recommend_sph(calm, scene_measures(calm), overrides={"shifting": "sun2019_flow"})
    assert kept.settings.shifting == "sun2019_flow"
    assert [a.source for a in kept.advice if a.name == "shifting"] == ["override"]
    looser = recommend_sph(calm, scene_measures(calm), thresholds=replace(DEFAULT_THRESHOLDS, shifting_slope=0.01))
    assert looser.settings.shifting == SPHSettings().shifting
