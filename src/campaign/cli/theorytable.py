"""Theory curves as WEFD tables (campaign.io.build_wefd_dataset), for ``campaign theory``.

- ``linear_table``: steady linear eta_max (std 0), docs/theory.md 2.2;
- ``duffing_table``: steady secular branches (extra ``branch`` dim, NaN where a branch does not
  exist), their stability, |beta1| and the fold periods, docs/theory.md 4;
- ``modal_table``: the multimodal ODEs integrated in time and reduced like a simulation
  (``campaign.analysis.wefd.maxima_statistics``: mean and std of the maxima after the transient).

Every table carries ``validity`` (flags of ``campaign.theory.validity``, "ok" when none) and,
where the theory has an alternative reading (modal: the other form; duffing: the other m
evaluation), the band ``eta_max_band_low`` / ``eta_max_band_high`` it spans. The table sits in
the cli layer because it joins theory (computation), analysis (reduction) and io (schema).
``modal_run_dataset`` turns one modal integration into a run file (model "modal"),
``write_modal_run`` integrates a scene and writes that file.
"""

from __future__ import annotations

import logging
import math
from dataclasses import replace
from pathlib import Path
from typing import Sequence

import numpy as np
import xarray as xr

from campaign.analysis.regimes import DEFAULT_THRESHOLDS, UNCLASSIFIED, classify
from campaign.analysis.wefd import DEFAULT_PROBE, maxima_statistics, table_attrs
from campaign.errors import WindowError
from campaign.io import build_run_dataset, build_wefd_dataset, write_netcdf
from campaign.scene import Probe, Scene, Tank
from campaign.theory.coefficients import forcing_coefficients, modal_coefficients, natural_frequencies
from campaign.theory.duffing import BRANCHES, M_AT, branch_eta_extrema, fold_period_ratios, secular_branches
from campaign.theory.linear import LINEAR_MODES, linear_eta_max, steady_amplitudes
from campaign.theory.modal import FORMS, ModalResult, ModalSettings, integrate_many
from campaign.theory.validity import DEFAULT_LIMITS, ValidityLimits, band, point_flags, relative_spread, resonance_ratios

__all__ = ["linear_table", "duffing_table", "modal_table", "modal_run_dataset", "write_modal_run", "STEADY_REGIME"]

log = logging.getLogger(__name__)

STEADY_REGIME = "steady-state-theory"
"""``regime`` of the steady theory curves (linear, duffing): not classified from a signal."""


def _base_attrs(model: str, tank: Tank, gravity: float, limits: ValidityLimits) -> dict:
    t1 = 2 * math.pi / natural_frequencies(1, tank.length, tank.fill_depth, gravity)[0]
    res = resonance_ratios(tank.length, tank.fill_depth, gravity)
    return {
        "title": f"{model} theory WEFD curves",
        "model": model,
        "fill_depth": tank.fill_depth,
        "tank_length": tank.length,
        "tank_height": tank.height,
        "gravity": gravity,
        "first_natural_period": t1,
        **{f"resonance_{k}_period_ratio": v for k, v in res.items()},
        **limits.to_attrs(),
        "validity_definition": "ok, or ';'-separated flags of campaign.theory.validity (docs/theory.md section 6)",
    }


def _steady_attrs() -> dict:
    return {
        "window_definition": "steady state of the theory: no time window",
        "maxima_method": "steady_state",
        "maxima_definition": "maximum of the steady periodic eta over one forcing period; std = 0",
        "n_maxima_definition": "1 where the steady prediction exists, 0 where it does not",
    }


def linear_table(amplitudes: Sequence[float], period_ratios: Sequence[float], tank: Tank, gravity: float,
                 probes: Sequence[Probe], damping: float = 0.0, n_modes: int = LINEAR_MODES,
                 limits: ValidityLimits = DEFAULT_LIMITS) -> xr.Dataset:
    """Steady linear WEFD curves: eta_max = |sum B_n cos(k_n s)| / L at every probe."""
    ratios = np.asarray(period_ratios, float)
    x = [p.x for p in probes]
    sigma = natural_frequencies(n_modes, tank.length, tank.fill_depth, gravity)
    P = forcing_coefficients(n_modes, tank.length, tank.fill_depth)
    periods = ratios * 2 * math.pi / sigma[0]
    res = resonance_ratios(tank.length, tank.fill_depth, gravity)
    mean = np.stack([linear_eta_max(tank.length, tank.fill_depth, gravity, a, periods, x, damping, n_modes)
                     for a in amplitudes])
    validity = np.empty(mean.shape[:2], dtype=object)
    for i, a in enumerate(amplitudes):
        b1 = np.abs(steady_amplitudes(a * tank.length, 2 * math.pi / periods, sigma[:1], P[:1], damping)[:, 0])
        for j, r in enumerate(ratios):
            validity[i, j] = point_flags("linear", r, mean[i, j], b1[j] / tank.length, tank.freeboard / tank.length, res, limits)
    finite = np.isfinite(mean)
    ds = build_wefd_dataset(
        amplitudes, ratios, [p.name for p in probes], x, mean, np.where(finite, 0.0, np.nan),
        finite.astype(np.int64), np.full(mean.shape[:2], STEADY_REGIME, object), np.full(mean.shape[:2], "linear", object),
        {**_base_attrs("linear", tank, gravity, limits), **_steady_attrs(), "damping": damping, "n_modes": n_modes},
    )
    ds["validity"] = (("amplitude", "period_ratio"), validity, {"long_name": "validity flags of the theory"})
    return ds


def duffing_table(amplitudes: Sequence[float], period_ratios: Sequence[float], tank: Tank, gravity: float,
                  probes: Sequence[Probe], damping: float = 0.0, m_at: str = "forcing",
                  n_modes: int = LINEAR_MODES, with_band: bool = True,
                  limits: ValidityLimits = DEFAULT_LIMITS) -> xr.Dataset:
    """Steady secular branches per probe (dims amplitude, period_ratio, branch, probe).

    Outside ``limits.secular_range`` the secular equation does not apply (m is singular at
    2 T2): those points are NaN and flagged ``outside_secular_range``.
    """
    ratios = np.asarray(period_ratios, float)
    coeffs = modal_coefficients(tank.length, tank.fill_depth, gravity, n_modes)
    lo, hi = limits.secular_range
    inside = (ratios >= lo) & (ratios <= hi)
    x = [p.x for p in probes]
    res = resonance_ratios(tank.length, tank.fill_depth, gravity)
    shape = (len(amplitudes), ratios.size, len(BRANCHES))
    alt_m = [m for m in M_AT if m != m_at][0]

    def solve(amplitude, which):
        mean = np.full(shape[1:] + (len(x),), np.nan)
        b1 = np.full(shape[1:], np.nan)
        stable = np.zeros(shape[1:], np.int8)
        if inside.any():
            sb = secular_branches(coeffs, amplitude, ratios[inside], damping, which)
            emax, _, bmax = branch_eta_extrema(coeffs, amplitude, np.repeat(ratios[inside], len(BRANCHES)),
                                               sb.a.ravel(), x, damping)
            exists = np.isfinite(sb.a.real).ravel()
            emax[~exists], bmax[~exists] = np.nan, np.nan
            mean[inside] = emax.reshape(-1, len(BRANCHES), len(x))
            b1[inside] = bmax.reshape(-1, len(BRANCHES))
            stable[inside] = sb.stable
        folds = fold_period_ratios(coeffs, amplitude, damping, which, lo, hi)
        return mean, b1, stable, folds

    out = [solve(a, m_at) for a in amplitudes]
    mean = np.stack([o[0] for o in out])
    beta1 = np.stack([o[1] for o in out]) / tank.length
    stable = np.stack([o[2] for o in out])
    folds = [o[3] for o in out]
    if with_band:
        other = np.stack([solve(a, alt_m)[0] for a in amplitudes])
        low, high = band(mean, other)
    validity = np.empty(shape, dtype=object)
    for i in range(shape[0]):
        for j, r in enumerate(ratios):
            for k in range(shape[2]):
                if not inside[j]:
                    validity[i, j, k] = "outside_secular_range"
                elif not np.isfinite(beta1[i, j, k]):
                    validity[i, j, k] = "no_branch"
                else:
                    spread = relative_spread(low[i, j, k], high[i, j, k]) if with_band else None
                    validity[i, j, k] = point_flags("duffing", r, mean[i, j, k], beta1[i, j, k],
                                                    tank.freeboard / tank.length, res, limits, spread)
    exists = np.isfinite(mean)
    attrs = {**_base_attrs("duffing", tank, gravity, limits), **_steady_attrs(), "damping": damping, "m_at": m_at,
             "n_modes": n_modes, "secular_range": np.asarray(limits.secular_range),
             "branch_definition": ("upper/lower: stable steady roots of the secular cubic (largest/smallest |beta1| "
                                   "where three coexist), unstable: the middle root; NaN where a branch does not exist"),
             "stability_definition": "slow-flow criterion (c + m u)(c + 3 m u) + delta^2 > 0, m frozen"}
    ds = build_wefd_dataset(
        amplitudes, ratios, [p.name for p in probes], x, mean, np.where(exists, 0.0, np.nan), exists.astype(np.int64),
        np.full(shape[:2], STEADY_REGIME, object), np.full(shape[:2], "duffing", object), attrs, branch=list(BRANCHES),
    )
    ds["stable"] = (("amplitude", "period_ratio", "branch"), stable,
                    {"long_name": "1 if the branch is stable (0 unstable or absent)", "units": "1"})
    ds["beta1_amplitude"] = (("amplitude", "period_ratio", "branch"), beta1,
                             {"long_name": "max |beta_1| over the period, over L", "units": "1"})
    n_fold = max([f.size for f in folds] + [1])
    fold_arr = np.full((len(amplitudes), n_fold), np.nan)
    for i, f in enumerate(folds):
        fold_arr[i, : f.size] = f
    ds["fold_period_ratio"] = (("amplitude", "fold"), fold_arr,
                               {"long_name": f"T/T1 of the folds (jump points) in the secular range, m at {m_at}",
                                "units": "1"})
    ds["validity"] = (("amplitude", "period_ratio", "branch"), validity, {"long_name": "validity flags of the theory"})
    if with_band:
        _add_band(ds, low, high, ("amplitude", "period_ratio", "branch", "probe"), f"m evaluated at {', '.join(M_AT)}")
    return ds


def _add_band(ds: xr.Dataset, low, high, dims, definition: str) -> None:
    ds["eta_max_band_low"] = (dims, low, {"long_name": "lower edge of the theory's uncertainty band of eta_max_mean", "units": "1"})
    ds["eta_max_band_high"] = (dims, high, {"long_name": "upper edge of the theory's uncertainty band of eta_max_mean", "units": "1"})
    ds.attrs["band_definition"] = f"min and max of eta_max_mean over {definition}"


def modal_run_dataset(scene: Scene, settings: ModalSettings, result: ModalResult) -> xr.Dataset:
    """Run-file dataset (model "modal") of one integration; the settings make it reproducible."""
    return build_run_dataset(scene, "modal", result.time, result.eta, settings=settings.to_dict(),
                             status=result.status, extra_attrs={"start": "rest (beta = beta' = 0)"})


def write_modal_run(scene: Scene, settings: ModalSettings, n_periods: float, path: Path,
                    samples_per_period: int = 100) -> ModalResult:
    """Integrate ``scene`` over ``n_periods`` and write its run file at ``path`` (atomic)."""
    result = integrate_many([scene], settings, n_periods, samples_per_period)[0]
    write_netcdf(modal_run_dataset(scene, settings, result), path)
    return result


def _reduce(scene: Scene, result: ModalResult, transient: float, method: str, probe_index: int | None):
    """eta_max mean/std/n per probe, regime label (of probe ``probe_index``; None: not classified)
    and max |beta1|/L in the window of one run."""
    n_probes = len(scene.probes)
    if result.status != "ok":
        return np.full(n_probes, np.nan), np.full(n_probes, np.nan), np.zeros(n_probes, np.int64), UNCLASSIFIED, np.nan
    stats = maxima_statistics(result.time, result.eta, scene.sway.period, transient, method)
    beta1 = float(np.abs(result.beta[0, stats.window.start:stats.window.stop]).max()) / scene.tank.length
    if probe_index is None:
        return stats.eta_max_mean, stats.eta_max_std, stats.n_maxima, UNCLASSIFIED, beta1
    try:
        regime = classify(result.time, result.eta[probe_index], scene.sway.period, scene.natural_period(1),
                          transient).label
    except WindowError as exc:
        log.warning("A/L = %g, T/T1 = %g: %s; regime left unclassified", scene.sway.amplitude_ratio,
                    scene.period_ratio, exc)
        regime = UNCLASSIFIED
    return stats.eta_max_mean, stats.eta_max_std, stats.n_maxima, regime, beta1


def modal_table(amplitudes: Sequence[float], period_ratios: Sequence[float], tank: Tank, gravity: float,
                probes: Sequence[Probe], settings: ModalSettings, n_periods: float, transient_periods: float = 80.0,
                samples_per_period: int = 100, ramp_periods: float = 0.0, method: str = "per_period",
                with_band: bool = True, runs_dir: Path | None = None, chunk: int = 32,
                limits: ValidityLimits = DEFAULT_LIMITS) -> xr.Dataset:
    """Modal ODE WEFD curves: each (A/L, T/T1) integrated from rest and reduced like a simulation.

    With ``with_band`` the other form is integrated too and spans ``eta_max_band_*``; with
    ``runs_dir`` every integration of ``settings`` is also written as a run file there.
    """
    ratios = np.asarray(period_ratios, float)
    scenes = [Scene.from_ratios(a, r, tank, ramp_periods, tuple(probes), gravity) for a in amplitudes for r in ratios]
    names = [p.name for p in probes]
    probe_index = names.index(DEFAULT_PROBE) if DEFAULT_PROBE in names else 0
    alt = replace(settings, form=[f for f in FORMS if f != settings.form][0])
    shape = (len(amplitudes), ratios.size, len(probes))
    mean, std = np.full(shape, np.nan), np.full(shape, np.nan)
    count = np.zeros(shape, np.int64)
    other = np.full(shape, np.nan)
    regime = np.empty(shape[:2], object)
    status = np.empty(shape[:2], object)
    beta1 = np.full(shape[:2], np.nan)
    for start in range(0, len(scenes), chunk):
        batch = scenes[start:start + chunk]
        results = integrate_many(batch, settings, n_periods, samples_per_period)
        alt_results = integrate_many(batch, alt, n_periods, samples_per_period) if with_band else [None] * len(batch)
        for k, (scene, result, alt_result) in enumerate(zip(batch, results, alt_results)):
            i, j = divmod(start + k, ratios.size)
            mean[i, j], std[i, j], count[i, j], regime[i, j], beta1[i, j] = _reduce(scene, result, transient_periods,
                                                                                  method, probe_index)
            status[i, j] = result.status
            if alt_result is not None:
                other[i, j] = _reduce(scene, alt_result, transient_periods, method, None)[0]
            if runs_dir is not None:
                path = Path(runs_dir) / f"modal-A{scene.sway.amplitude_ratio:g}-T{ratios[j]:.6g}.nc"
                write_netcdf(modal_run_dataset(scene, settings, result), path)
    low, high = band(mean, other) if with_band else (None, None)
    res = resonance_ratios(tank.length, tank.fill_depth, gravity)
    validity = np.empty(shape[:2], object)
    for i in range(shape[0]):
        for j, r in enumerate(ratios):
            spread = relative_spread(low[i, j], high[i, j]) if with_band else None
            validity[i, j] = point_flags("modal", r, mean[i, j], beta1[i, j], tank.freeboard / tank.length, res,
                                         limits, spread, status[i, j])
    attrs = {**_base_attrs("modal", tank, gravity, limits),
             **table_attrs(transient_periods, method, names[probe_index], DEFAULT_THRESHOLDS),
             **{f"modal_{k}": v for k, v in settings.to_dict().items()},
             "periods": float(n_periods), "samples_per_period": samples_per_period, "ramp_periods": ramp_periods,
             "start": "rest (beta = beta' = 0)"}
    ds = build_wefd_dataset(amplitudes, ratios, names, [p.x for p in probes], mean, std, count, regime,
                            np.full(shape[:2], "modal", object), attrs)
    ds["status"] = (("amplitude", "period_ratio"), status, {"long_name": "status of the modal run"})
    ds["beta1_amplitude"] = (("amplitude", "period_ratio"), beta1, {"long_name": "max |beta_1| / L in the window", "units": "1"})
    ds["validity"] = (("amplitude", "period_ratio"), validity, {"long_name": "validity flags of the theory"})
    if with_band:
        _add_band(ds, low, high, ("amplitude", "period_ratio", "probe"), f"the forms {', '.join(FORMS)}")
    return ds
