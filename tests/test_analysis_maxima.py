"""WEFD maxima: exact maxima of known signals, the spike rule, the window, reduce_run."""

import numpy as np
import pytest

from campaign.analysis.maxima import SPIKE_RULE, peak_offsets, remove_spikes
from campaign.analysis.wefd import maxima_statistics, reduce_run
from campaign.analysis.window import select_window
from campaign.errors import InputError, WindowError
from campaign.io import build_run_dataset
from campaign.scene import Scene

T = 1.3
SPP = 40  # samples per period, divisible by 4: the crest of sin(2 pi t / T) falls on a sample


def _staircase(n_periods: int, levels: np.ndarray):
    """eta = a_k sin(2 pi t / T) in period k: its per-period maxima are exactly a_k."""
    t = np.arange(n_periods * SPP) * (T / SPP)
    a = np.repeat(levels, SPP)
    return t, a * np.sin(2 * np.pi * t / T)


def test_per_period_maxima_of_a_known_signal_are_exact():
    n, transient = 30, 10
    levels = 1.0 + 0.1 * (np.arange(n) % 3) + 0.01 * np.arange(n)
    t, eta = _staircase(n, levels)
    eta2 = np.vstack([eta, -0.5 * eta + 0.0])  # second probe: crests at t = 3T/4, height 0.5 a_k
    s = maxima_statistics(t, eta2, T, transient_periods=transient)
    window = levels[transient:]
    np.testing.assert_array_equal(s.n_maxima, [n - transient] * 2)
    np.testing.assert_allclose(s.maxima[0], window, rtol=0, atol=1e-12)
    np.testing.assert_allclose(s.eta_max_mean, [window.mean(), 0.5 * window.mean()], rtol=1e-12)
    np.testing.assert_allclose(s.eta_max_std, [window.std(), 0.5 * window.std()], rtol=1e-12)
    one = maxima_statistics(t, eta, T, transient_periods=transient)  # a 1D series is one probe
    assert one.eta_max_mean.shape == (1,) and one.eta_max_mean[0] == s.eta_max_mean[0]


def test_steady_sine_has_zero_std_and_refined_crests_between_samples():
    dt = T / 37.3  # crests never on a sample: the largest sample is up to 1 - cos(pi/37.3) = 3.5e-3 low
    t = np.arange(0, 40 * T, dt)
    eta = 0.02 * np.sin(2 * np.pi * t / T + 0.3)
    s = maxima_statistics(t, eta, T, transient_periods=5)
    edges = s.window.edges
    raw = np.array([eta[a:b].max() for a, b in zip(edges[:-1], edges[1:])])
    raw_error = np.abs(raw - 0.02).max()
    assert raw_error > 1e-4 * 0.02
    assert np.abs(s.maxima[0] - 0.02).max() < raw_error / 50
    assert s.eta_max_std[0] < 2e-5 * 0.02  # parabola error of a crest h = 2 pi / 37.3 rad wide: O(h^4 / 100)
    assert s.n_maxima[0] == 35  # the samples cover [0, 40 T): periods 5 ... 39


def test_peak_offsets_place_a_crest_between_samples_and_leave_edges_alone():
    """A cosine sampled 40 times a period with its crest a fraction f of a sample after sample i:
    the parabola puts it at i + f within 1e-3 sample (its error is third order in the spacing);
    an edge sample and a flat top get offset 0."""
    for fraction in (-0.4, -0.1, 0.0, 0.27, 0.49):
        k = np.arange(3 * SPP)
        y = np.cos(2 * np.pi * (k - SPP - fraction) / SPP)
        offset = peak_offsets(y, np.array([SPP, 2 * SPP]))
        assert offset == pytest.approx([fraction, fraction], abs=1e-3)
    flat = np.array([0.0, 1.0, 1.0, 0.0])
    assert list(peak_offsets(flat, np.array([0, 1, 3]))) == [0.0, 0.0, 0.0]


def test_single_sample_spike_does_not_set_the_maximum():
    t, eta = _staircase(20, np.ones(20))
    rng = np.random.default_rng(3)
    for noise in (0.0, 0.02):
        x = eta + noise * rng.standard_normal(eta.size)
        clean = maxima_statistics(t, x, T, transient_periods=2)
        spiky = x.copy()
        spiky[10 * SPP + 7] = 5.0  # splash: one sample five amplitudes up, in period 10
        s = maxima_statistics(t, spiky, T, transient_periods=2)
        assert s.n_spikes[0] == 1
        assert s.maxima[0][8] == pytest.approx(clean.maxima[0][8], abs=3 * noise + 1e-12)
        assert s.eta_max_mean[0] == pytest.approx(clean.eta_max_mean[0], abs=noise / 10 + 1e-12)
        assert clean.n_spikes[0] == 0  # noise alone is never a spike


def test_two_sample_crest_is_real_and_kept():
    t, eta = _staircase(20, np.ones(20))
    eta[10 * SPP + 7: 10 * SPP + 9] = 3.0  # two equal samples: neither stands above both neighbours
    s = maxima_statistics(t, eta, T, transient_periods=2)
    assert s.n_spikes[0] == 0
    assert s.maxima[0][8] == pytest.approx(3.0)


def test_spike_rule_leaves_smooth_and_triangle_signals_alone():
    x = np.linspace(0, 20 * np.pi, 2001)
    for signal in (np.sin(x), 2 / np.pi * np.arcsin(np.sin(x))):  # smooth and sharp-cornered
        cleaned, n = remove_spikes(signal, SPIKE_RULE)
        assert n == 0 and np.array_equal(cleaned, signal)


def test_local_method_counts_secondary_crests():
    t = np.arange(40 * SPP) * (T / SPP)
    w = 2 * np.pi / T
    eta = np.sin(w * t) + 0.8 * np.sin(2 * w * t + 0.5)  # two crests per period
    per = maxima_statistics(t, eta, T, transient_periods=5)
    loc = maxima_statistics(t, eta, T, transient_periods=5, method="local")
    assert per.n_maxima[0] == 35
    assert loc.n_maxima[0] == 70
    assert loc.eta_max_mean[0] < per.eta_max_mean[0]  # the secondary crests lower the mean
    assert per.eta_max_std[0] < 1e-6 and loc.eta_max_std[0] > 0.1


def test_too_short_run_is_rejected_naming_both_numbers():
    t = np.arange(50 * SPP) * (T / SPP)
    eta = np.sin(2 * np.pi * t / T)
    with pytest.raises(WindowError) as err:
        maxima_statistics(t, eta, T, transient_periods=80.0)
    message = str(err.value)
    assert "transient_periods = 80.0" in message
    assert "104 s" in message and "49.98 periods" in message
    assert isinstance(err.value, InputError)
    with pytest.raises(InputError, match="method"):
        maxima_statistics(t, eta, T, transient_periods=1, method="peaks")


def test_window_periods_cover_whole_periods_from_the_transient():
    t = np.arange(30 * SPP) * (T / SPP)
    w = select_window(t, T, 7.5)
    assert w.n_periods == 22
    assert np.all(np.diff(w.edges) == SPP)
    assert t[w.start] == pytest.approx(7.5 * T)
    cut = select_window(t[: int(29.4 * SPP)], T, 7.5)  # the partial last period [28.5 T, 29.4 T) is dropped
    assert cut.n_periods == 21 and cut.stop == int(28.5 * SPP)


def test_reduce_run_per_probe_and_failed_status():
    scene = Scene.from_ratios(0.02, 0.9)
    period = scene.sway.period
    t = np.arange(60 * SPP) * (period / SPP)
    eta = np.outer(np.arange(1, 6) * 0.01, np.sin(2 * np.pi * t / period))
    r = reduce_run(build_run_dataset(scene, "modal", t, eta), transient_periods=20)
    np.testing.assert_allclose(r["eta_max_mean"].values, np.arange(1, 6) * 0.01, rtol=1e-12)
    assert list(r["n_maxima"].values) == [40] * 5
    assert str(r["regime"].values) == "periodic-monochromatic"
    assert float(r["amplitude"]) == 0.02 and float(r["period_ratio"]) == pytest.approx(0.9)
    failed = reduce_run(build_run_dataset(scene, "sph", t, eta, status="diverged at t = 3 s"), transient_periods=20)
    assert np.all(np.isnan(failed["eta_max_mean"].values)) and np.all(failed["n_maxima"].values == 0)
    assert str(failed["status"].values) == "diverged at t = 3 s"
    assert str(failed["regime"].values) == "unclassified"
    with pytest.raises(InputError, match="probe = 'eta7'"):
        reduce_run(build_run_dataset(scene, "modal", t, eta), transient_periods=20, probe="eta7")


def test_campaign_reduction_names_a_missing_probe(tmp_path):
    from campaign.analysis.reduction import reduce_campaign
    from campaign.io import write_netcdf

    scene = Scene.from_ratios(0.02, 0.9)
    t = np.arange(30 * SPP) * (scene.sway.period / SPP)
    path = write_netcdf(build_run_dataset(scene, "modal", t, np.zeros((5, t.size))), tmp_path / "run.nc")
    with pytest.raises(InputError, match="probe = 'eta7': must be one of the run's probes eta1"):
        reduce_campaign([path], transient_periods=2, probe="eta7")
