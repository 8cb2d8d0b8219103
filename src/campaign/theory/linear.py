"""Linear sloshing theory (docs/theory.md sections 1-2): natural periods and the forced response.

Each mode obeys beta_n'' + 2 xi sigma_n beta_n' + sigma_n^2 beta_n = P_n x''(t) (beta_n in m,
xi the modal damping ratio, the same for every mode), and the free surface at a probe s (m from
the left wall) is eta(s, t) = sum_n beta_n(t) cos(n pi s / L) / L (dimensionless).

- steady state of x = A sin(omega t): beta_n = Im(B_n e^{i omega t}),
  B_n = P_n A omega^2 / (omega^2 - sigma_n^2 - 2 i xi sigma_n omega);
- from a start at t = 0: steady + free modes fixed by the starting state ("rest": relative fluid
  at rest, beta = beta' = 0; "impulsive": beta' = P_n x'(0), fluid at rest in the inertial frame).
  A start-up ramp of the sway (``scene.sway.ramp_periods``) is integrated accurately (DOP853,
  rtol 1e-10) over the ramp; past it the solution is steady + free again, in closed form.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.optimize import brentq

from campaign.errors import InputError
from campaign.scene import Scene
from campaign.theory.coefficients import (
    forcing_coefficients,
    mode_shapes,
    natural_frequencies,
)

__all__ = [
    "LINEAR_MODES",
    "STARTS",
    "natural_period",
    "natural_periods",
    "compressible_period_ratio",
    "linear_modal_amplitudes",
    "steady_amplitudes",
    "linear_eta_max",
    "linear_series",
    "check_damping",
]

LINEAR_MODES = 201
"""Default number of modes: at the wall probe s = 0.01 m, 51 modes leave a 7e-4 relative error
(A/L = 0.01, T/T1 = 0.9), 201 modes 3e-5; the series converges like 1/n^2 (docs/theory.md 2.2)."""

STARTS = ("rest", "impulsive", "steady")
"""Starting conditions of ``linear_series``."""


def check_damping(damping: float, field: str = "damping") -> float:
    """Return ``damping`` as a float if 0 <= xi < 1 (a modal damping ratio), else InputError."""
    try:
        value = float(damping)
    except (TypeError, ValueError):
        raise InputError(field, damping, "must be a damping ratio 0 <= xi < 1") from None
    if not (math.isfinite(value) and 0.0 <= value < 1.0):
        raise InputError(field, damping, "must be a damping ratio 0 <= xi < 1")
    return value


def natural_period(mode: int, length: float = 1.0, depth: float = 0.35, gravity: float = 9.81) -> float:
    """T_n = 2 pi / sigma_n (s) of sloshing mode ``mode`` >= 1."""
    if not (isinstance(mode, (int, np.integer)) and mode >= 1):
        raise InputError("mode", mode, "must be an integer >= 1")
    return float(2.0 * math.pi / natural_frequencies(int(mode), length, depth, gravity)[-1])


def natural_periods(n_modes: int, length: float = 1.0, depth: float = 0.35, gravity: float = 9.81) -> np.ndarray:
    """T_n (s) for n = 1 .. n_modes."""
    return 2.0 * math.pi / natural_frequencies(n_modes, length, depth, gravity)


def compressible_period_ratio(mode: int, sound_speed: float, length: float = 1.0, depth: float = 0.35,
                              gravity: float = 9.81) -> float:
    """T_n(c0) / T_n: how much a fluid of sound speed ``sound_speed`` (c0, m/s) lengthens mode
    ``mode``'s natural period against the incompressible T_n (a weakly compressible solver's own
    period, not an error of it).

    Linear potential flow with d^2 phi / dt^2 = c0^2 lap(phi) and the free-surface condition
    phi_tt + g phi_z = 0 gives phi ~ cos(k x) cosh(m (z + h)) with m^2 = k^2 - omega^2 / c0^2, so
    omega^2 = g m tanh(m h), k = n pi / L (the hydrostatic density variation, g h / c0^2, is left
    out). For large c0 the ratio is 1 + G omega^2 / (4 k^2 c0^2), G = 1 + 2 k h / sinh(2 k h): at the
    reference scene +0.23 % for c0 = 20 m/s, +0.015 % for 80 m/s.
    """
    omega = 2.0 * math.pi / natural_period(mode, length, depth, gravity)  # checks ``mode``
    k = mode * math.pi / length
    if not (math.isfinite(sound_speed) and sound_speed > omega / k):
        raise InputError("sound_speed", sound_speed, f"must exceed the mode's phase speed {omega / k:.4g} m/s")

    def residual(w: float) -> float:  # increasing in w: w^2 grows, g m tanh(m h) falls
        m = math.sqrt(max(k * k - (w / sound_speed) ** 2, 0.0))
        return w * w - gravity * m * math.tanh(m * depth)

    return omega / brentq(residual, 0.0, k * sound_speed, xtol=1e-14, rtol=1e-15)


def steady_amplitudes(amplitude: float, omega, sigma: np.ndarray, P: np.ndarray, damping: float = 0.0) -> np.ndarray:
    """Complex steady modal amplitudes B_n (m) for x = A sin(omega t), A = ``amplitude`` (m).

    ``omega`` (rad/s) may be an array: the result has shape omega.shape + (n_modes,).
    Undamped and exactly at omega = sigma_n the amplitude is infinite (numpy inf/nan).
    """
    w = np.asarray(omega, dtype=float)[..., None]
    with np.errstate(divide="ignore", invalid="ignore"):
        return P * amplitude * w**2 / (w**2 - sigma**2 - 2j * damping * sigma * w)


def linear_modal_amplitudes(length: float, depth: float, gravity: float, amplitude_ratio: float, periods,
                            damping: float = 0.0, n_modes: int = LINEAR_MODES,
                            first_period: float | None = None) -> np.ndarray:
    """Complex steady modal amplitudes B_n (m), shape (n_periods, n_modes), at forcing ``periods`` (s).

    ``first_period`` (s) replaces the first mode's natural period: linear theory for a discrete
    model whose first mode is detuned (an SPH run's dispersion error), the higher modes as theory's.
    """
    damping = check_damping(damping)
    sigma = natural_frequencies(n_modes, length, depth, gravity).copy()
    if first_period is not None:
        if not (isinstance(first_period, (int, float)) and 0 < first_period < math.inf):
            raise InputError("first_period", first_period, "a finite period in s > 0, or None")
        sigma[0] = 2.0 * math.pi / first_period
    P = forcing_coefficients(n_modes, length, depth)
    omega = 2.0 * math.pi / np.atleast_1d(np.asarray(periods, dtype=float))
    return steady_amplitudes(amplitude_ratio * length, omega, sigma, P, damping)


def linear_eta_max(length: float, depth: float, gravity: float, amplitude_ratio: float, periods,
                   probe_x, damping: float = 0.0, n_modes: int = LINEAR_MODES,
                   first_period: float | None = None) -> np.ndarray:
    """Steady linear WEFD: eta_max(s) = |sum_n B_n cos(k_n s)| / L, shape (n_periods, n_probes).

    ``periods`` are forcing periods T (s), ``amplitude_ratio`` is A/L; eta_max_std is 0;
    ``first_period`` as in linear_modal_amplitudes.
    """
    B = linear_modal_amplitudes(length, depth, gravity, amplitude_ratio, periods, damping, n_modes, first_period)
    shapes = mode_shapes(n_modes, probe_x, length)
    with np.errstate(invalid="ignore"):
        return np.abs(B @ shapes.T) / length


def _free_part(t, t0, y0, v0, sigma, damping):
    """Damped free oscillation with y(t0) = y0, y'(t0) = v0; t (nt,), mode arrays (n_modes,)."""
    sd = sigma * math.sqrt(1.0 - damping**2)
    c = y0
    d = (v0 + damping * sigma * c) / sd
    tau = (np.asarray(t) - t0)[None, :]
    env = np.exp(-damping * sigma[:, None] * tau)
    return env * (c[:, None] * np.cos(sd[:, None] * tau) + d[:, None] * np.sin(sd[:, None] * tau))


def _ramp_state(scene: Scene, sigma, P, damping, t_eval):
    """Integrate the linear modal ODEs from rest over the ramp; beta at ``t_eval`` and the end state."""
    from scipy.integrate import solve_ivp

    t_ramp = scene.sway.ramp_duration
    n = sigma.size

    def rhs(t, y):
        b, v = y[:n], y[n:]
        acc = P * float(scene.tank_acceleration(t)) - sigma**2 * b - 2.0 * damping * sigma * v
        return np.concatenate([v, acc])

    scale = max(scene.amplitude, 1e-12)
    step = 0.05 * 2.0 * math.pi / sigma.max()
    sol = solve_ivp(rhs, (0.0, t_ramp), np.zeros(2 * n), method="DOP853", rtol=1e-10,
                    atol=1e-13 * scale, dense_output=True, max_step=step)
    beta = sol.sol(t_eval)[:n] if t_eval.size else np.zeros((n, 0))
    end = sol.y[:, -1]
    return beta, end[:n], end[n:]


def linear_series(scene: Scene, time, damping: float = 0.0, start: str = "rest",
                  n_modes: int = LINEAR_MODES) -> np.ndarray:
    """eta(probe, t) of linear theory at ``time`` (s from the start of motion): (n_probes, nt).

    ``start``: "rest" (beta = beta' = 0 at t = 0, free modes included), "impulsive"
    (beta' = P_n x'(0)) or "steady" (the steady state only). The scene's ramp is honoured.
    """
    damping = check_damping(damping)
    if start not in STARTS:
        raise InputError("start", start, f"must be one of {', '.join(STARTS)}")
    if not (isinstance(n_modes, (int, np.integer)) and n_modes >= 1):
        raise InputError("n_modes", n_modes, "must be an integer >= 1")
    t = np.asarray(time, dtype=float)
    tank = scene.tank
    sigma = natural_frequencies(n_modes, tank.length, tank.fill_depth, scene.gravity)
    P = forcing_coefficients(n_modes, tank.length, tank.fill_depth)
    w = scene.sway.angular_frequency
    B = steady_amplitudes(scene.amplitude, w, sigma, P, damping)

    def steady(tt):
        ph = np.exp(1j * w * np.asarray(tt))[None, :]
        return np.imag(B[:, None] * ph), np.imag(1j * w * B[:, None] * ph)

    beta, _ = steady(t)
    if start != "steady":
        t0 = scene.sway.ramp_duration  # 0 without a ramp
        if scene.sway.ramp_periods > 0:
            inside = t < t0
            b_ramp, b0, v0 = _ramp_state(scene, sigma, P, damping, t[inside])
        else:
            inside = np.zeros(t.shape, dtype=bool)
            b0 = np.zeros(n_modes)
            v0 = P * float(scene.sway.velocity(0.0, tank.length)) if start == "impulsive" else np.zeros(n_modes)
        s0, sv0 = steady(np.array([t0]))
        beta = beta + _free_part(t, t0, b0 - s0[:, 0], v0 - sv0[:, 0], sigma, damping)
        if inside.any():
            beta[:, inside] = b_ramp
    return mode_shapes(n_modes, scene.probe_positions, tank.length) @ beta / tank.length
