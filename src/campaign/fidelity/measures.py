"""What the theories predict for a scene before anything is run: the numbers the criteria test.

Every measure is dimensionless and comes from the closed forms of ``campaign.theory`` (no time
integration, a few milliseconds per scene), in the terms of docs/theory.md:

- ``linear_beta1`` = |B_1| / L and ``linear_eta_max`` (max over the probes) of the damped steady
  linear response (docs/theory.md 2.2), ``mode3_beta`` = |B_3| / L;
- ``second_order_ratio`` = |a| (|h0| + |h2|): the mode-2 response a^2 (h0 + h2 cos 2 theta)
  (docs/theory.md 4.1) relative to the mode-1 amplitude a = B_1. It is the leading term linear theory
  leaves out (the beta2 set-up and the crest-trough asymmetry); the WEFD error of linear theory
  against the modal ODEs was measured at 0.7 - 1.0 times this ratio (docs/fidelity.md);
  it is singular at T = 2 T2 (h2), so it also measures the closeness to that secondary resonance;
- ``mode3_second_order`` = k3 |B3| (|E3 + 1/E3| + |1/E3 - 3/E3^3|) / 8: Tadjbakhsh-Keller's
  second-order terms of a mode-3 standing wave (docs/theory.md 5) relative to its amplitude; large
  near T = T3, where the modal system has no mode-3 self-nonlinearity (docs/theory.md 6);
- ``superharmonic3`` = |F3| / |sigma3^2 - 9 sigma^2 + 6 i xi sigma3 sigma| / L: the mode-3
  response at 3 sigma forced by the cubic terms of the beta3 equation (docs/theory.md 3.2) with
  beta1 = a cos theta, beta2 = a^2 (h0 + h2 cos 2 theta):
  F3 = sigma^2 a^3 [(d7 + d8)/4 + h2 (d6/2 + 2 d9 + d10)]; resonant at T = 3 T3;
- ``second_order_amplitude`` = (|B1| ``second_order_ratio`` + |B3| ``mode3_second_order``) / L
  + ``superharmonic3``: the size of the nonlinear terms of modes 1 to 3 that linear theory leaves
  out (same units as eta); divided by the linear eta at a probe it bounded the measured WEFD
  error of linear theory against the modal ODEs at every probe and grid point tried away from
  nodes of the linear response (docs/fidelity.md);
- ``cubic_ratio`` = |m(sigma)| a^2 / |sigma1^2 - sigma^2|: the cubic term of the secular
  equation against its linear detuning term (docs/theory.md 4.1), infinite at T = T1;
- ``frequency_shift`` = max(|m(sigma)|, |m(sigma1)|) a^2 / (2 sigma1^2): the backbone shift of
  the first natural frequency (docs/theory.md 4.1), compared with the damping ratio (the half-width of
  the linear peak) near the critical depth, where the sign of m is uncertain (docs/theory.md 4.3);
- the secular branches (damped, m at the forcing and at the natural frequency) inside the secular
  range: ``duffing_beta1`` (largest |a| / L of the stable branches), ``duffing_eta_max``,
  ``stable_branches`` (2 inside a hysteresis loop), ``duffing_spread`` (relative spread of the two
  m evaluations, campaign.theory.validity.relative_spread);
- ``beta1`` and ``eta_max``: the best prediction (secular where it exists, linear otherwise),
  ``steepness`` = k1 |beta1| = pi beta1 (docs/theory.md 6: potential theory stops near 0.3);
- ``wave_slope`` = max(k1 |beta1|, k3 |beta3|) = pi max(beta1, 3 mode3_beta): the largest slope
  of the two modes the sway forces at first order (odd modes; mode 3 resonates at T3 ~ 0.52 T1,
  where k1 |beta1| alone misses a wave three times steeper than mode 1's). A standing wave's
  slope is also the amplitude of the strain its particles undergo, so it measures how far one
  period moves them from their neighbours (the SPH shifting advice of campaign.fidelity.physics);
- ``resonance_distance``: |T/T1 - R| / R for R = T1, T3, 2T2, 3T3; ``critical_distance`` =
  h/L - h_c/L with h_c/L = 0.33680 (m(sigma1) = 0); ``freeboard`` = (H_t - h)/L.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from campaign.scene import Scene
from campaign.theory import critical_depth_ratio
from campaign.theory.coefficients import cubic_coefficient, modal_coefficients, second_mode_coefficients
from campaign.theory.duffing import branch_eta_extrema, secular_branches
from campaign.theory.linear import linear_eta_max, steady_amplitudes
from campaign.theory.validity import relative_spread, resonance_ratios

__all__ = ["SceneMeasures", "scene_measures", "ESTIMATE_MODES"]

ESTIMATE_MODES = 61
"""Modes of the linear and secular estimates (the modal run's default; 0.1-0.4% at the walls)."""

_CRITICAL = critical_depth_ratio()


@dataclass(frozen=True)
class SceneMeasures:
    """The predicted amplitudes and nonlinearity measures of one scene (see the module docstring)."""

    amplitude: float
    period_ratio: float
    depth_ratio: float
    damping: float
    freeboard: float
    linear_beta1: float
    linear_eta_max: float
    linear_eta: tuple[float, ...]
    mode3_beta: float
    second_order_ratio: float
    mode3_second_order: float
    superharmonic3: float
    second_order_amplitude: float
    cubic_ratio: float
    frequency_shift: float
    m_forcing: float
    m_natural: float
    in_secular_range: bool
    stable_branches: int
    duffing_beta1: float
    duffing_eta_max: float
    duffing_eta: tuple[float, ...]
    duffing_spread: float
    beta1: float
    eta_max: float
    steepness: float
    wave_slope: float
    critical_distance: float
    resonance_distance: dict[str, float]
    resonances: dict[str, float]

    def to_dict(self) -> dict:
        """JSON-able form (lists for tuples; inf and nan as the strings "inf", "nan")."""
        def plain(value):
            if isinstance(value, (tuple, list)):
                return [plain(v) for v in value]
            if isinstance(value, dict):
                return {k: plain(v) for k, v in value.items()}
            if isinstance(value, float):
                return float(value) if math.isfinite(value) else str(value)
            return value

        return {key: plain(value) for key, value in asdict(self).items()}


def _secular(coeffs, scene: Scene, damping: float, secular_range) -> tuple[int, float, float, np.ndarray, float]:
    """Stable branches, their largest |a|/L and eta_max (and per probe), spread of the m evaluations."""
    ratio = scene.period_ratio
    lo, hi = secular_range
    nan = np.full(len(scene.probes), np.nan)
    if not lo <= ratio <= hi:
        return 0, math.nan, math.nan, nan, math.nan
    A = scene.sway.amplitude_ratio
    x = scene.probe_positions
    found = []
    for m_at in ("forcing", "natural"):
        sb = secular_branches(coeffs, A, [ratio], damping, m_at)
        a = sb.a[0]
        keep = np.isfinite(a.real) & sb.stable[0]
        if not keep.any():
            found.append((0, math.nan, nan))
            continue
        emax, _, bmax = branch_eta_extrema(coeffs, A, np.full(int(keep.sum()), ratio), a[keep], x, damping)
        top = int(np.argmax(bmax))
        found.append((int(keep.sum()), float(bmax[top]) / coeffs.length, emax[top]))
    n, beta1, eta = found[0]
    other = found[1][2]
    if n and not found[1][0]:
        spread = math.inf  # the other m evaluation has no stable branch: the two readings disagree entirely
    else:
        spread = relative_spread(*np.sort(np.stack([eta, other]), axis=0)) if np.all(np.isfinite(other)) else math.nan
    return n, beta1, float(np.nanmax(eta)) if n else math.nan, eta, spread


def scene_measures(scene: Scene, damping: float = 0.01, secular_range=(0.8, 1.24)) -> SceneMeasures:
    """Measures of ``scene`` with the modal damping ratio ``damping`` in every estimate.

    ``secular_range`` is where the secular (Duffing) branches are solved (T/T1; m is singular at
    2 T2), normally ``ValidityLimits.secular_range``.
    """
    tank = scene.tank
    L, h, g = tank.length, tank.fill_depth, scene.gravity
    coeffs = modal_coefficients(L, h, g, ESTIMATE_MODES)
    ratio = scene.period_ratio
    omega = scene.sway.angular_frequency
    s1 = coeffs.sigma[0]
    B = steady_amplitudes(scene.amplitude, omega, coeffs.sigma, coeffs.P, damping)
    a1, a3 = float(abs(B[0])), float(abs(B[2]))
    eta_lin = linear_eta_max(L, h, g, scene.sway.amplitude_ratio, [scene.sway.period], scene.probe_positions,
                             damping, ESTIMATE_MODES)[0]
    h0, h2 = second_mode_coefficients(omega, coeffs)
    second = a1 * (abs(float(h0)) + abs(float(h2)))
    e3 = math.tanh(3 * math.pi * h / L)
    k3 = 3 * math.pi / L
    mode3 = k3 * a3 * (abs(e3 + 1 / e3) + abs(1 / e3 - 3 / e3**3)) / 8
    d = coeffs.d
    f3 = omega**2 * a1**3 * abs((d[6] + d[7]) / 4 + float(h2) * (d[5] / 2 + 2 * d[8] + d[9]))
    s3 = coeffs.sigma[2]
    super3 = f3 / abs(s3**2 - 9 * omega**2 + 6j * damping * s3 * omega) / L
    m_f = float(cubic_coefficient(omega, coeffs))
    m_n = float(cubic_coefficient(s1, coeffs))
    detune = abs(s1**2 - omega**2)
    cubic = abs(m_f) * a1**2 / detune if detune > 0 else math.inf
    n_branch, d_beta1, d_eta, d_eta_probe, spread = _secular(coeffs, scene, damping, secular_range)
    beta1 = d_beta1 if n_branch else a1 / L
    eta_max = d_eta if n_branch else float(np.max(eta_lin))
    shift = max(abs(m_f), abs(m_n)) * (beta1 * L) ** 2 / (2 * s1**2)
    res = {"T1": 1.0, **resonance_ratios(L, h, g)}
    return SceneMeasures(
        amplitude=scene.sway.amplitude_ratio, period_ratio=ratio, depth_ratio=h / L, damping=damping,
        freeboard=tank.freeboard / L, linear_beta1=a1 / L, linear_eta_max=float(np.max(eta_lin)),
        linear_eta=tuple(float(v) for v in eta_lin), mode3_beta=a3 / L, second_order_ratio=second,
        mode3_second_order=mode3, superharmonic3=super3,
        second_order_amplitude=(a1 * second + a3 * mode3) / L + super3, cubic_ratio=cubic, frequency_shift=shift, m_forcing=m_f / s1**2,
        m_natural=m_n / s1**2, in_secular_range=bool(secular_range[0] <= ratio <= secular_range[1]),
        stable_branches=n_branch, duffing_beta1=d_beta1, duffing_eta_max=d_eta,
        duffing_eta=tuple(float(v) for v in d_eta_probe), duffing_spread=spread, beta1=beta1, eta_max=eta_max,
        steepness=math.pi * beta1, wave_slope=math.pi * max(beta1, 3.0 * a3 / L), critical_distance=h / L - _CRITICAL,
        resonance_distance={k: abs(ratio - v) / v for k, v in res.items()}, resonances=res,
    )
