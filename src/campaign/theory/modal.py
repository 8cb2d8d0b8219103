"""Time integration of the nonlinear multimodal sloshing equations under the scene's sway.

``integrate(scene, settings, n_periods)`` starts from rest (beta = beta' = 0 relative to the
tank) or from a given modal state (``initial``: beta_n and beta_n' of another run's end), drives the system with the scene's own sway acceleration (its start-up ramp included),
steps it with fixed-step RK4 (``steps_per_period`` steps per forcing period) and rebuilds eta at
the probes from the modal coordinates, eta(s, t) = sum_n beta_n(t) cos(n pi s / L) / L
(docs/theory.md 3.4). ``integrate_many`` does the same for many scenes in one compiled loop, which is
how a 111-point WEFD curve is computed. A run whose |beta_1| exceeds ``blowup_ratio`` L, or whose
state stops being finite, is flagged in ``status`` and NaN from then on (docs/theory.md 3.3).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, fields
from typing import Any, Mapping, Sequence

import numpy as np

from campaign.errors import InputError
from campaign.scene import Scene
from campaign.theory.coefficients import mode_shapes, modal_coefficients
from campaign.theory.linear import check_damping
from campaign.theory.modal_equations import STATUS_BLOWUP, STATUS_OK, integrate_rk4

__all__ = ["FORMS", "ModalSettings", "ModalResult", "integrate", "integrate_many"]

FORMS = ("implicit", "explicit")
"""Forms of the modal system: solved exactly as written, or explicit-truncated (modal_equations)."""


def _int_field(name: str, value: Any, low: int, what: str) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < low:
        raise InputError(name, value, f"must be an integer >= {low} ({what})")
    return int(value)


@dataclass(frozen=True)
class ModalSettings:
    """Numerics and model choices of the multimodal ODE run (all recorded in its run file)."""

    damping: float = 0.01
    """Modal damping ratio xi, the same for every mode (docs/theory.md 2.4); 0 <= xi < 1."""
    form: str = "implicit"
    """"implicit" (as written) or "explicit" (consistently truncated), docs/theory.md 3.3."""
    n_modes: int = 61
    """Modes kept: 1..3 nonlinear, 4..n_modes linear (>= 3). 61 modes put the wall probes' WEFD
    within 0.1% (s = 0.05 m) and 0.4% (s = 0.01 m) of 201 modes; 15 (the reference setup of
    docs/theory.md 3.3) leave 1-2% there."""
    steps_per_period: int = 200
    """RK4 steps per forcing period (a multiple of the output samples per period)."""
    blowup_ratio: float = 0.8
    """|beta_1| / L beyond which the run is declared invalid (docs/theory.md 3.3)."""

    def __post_init__(self) -> None:
        object.__setattr__(self, "damping", check_damping(self.damping, "damping"))
        if self.form not in FORMS:
            raise InputError("form", self.form, f"must be one of {', '.join(FORMS)}")
        object.__setattr__(self, "n_modes", _int_field("n_modes", self.n_modes, 3, "modes 1..3 are nonlinear"))
        object.__setattr__(self, "steps_per_period",
                           _int_field("steps_per_period", self.steps_per_period, 8, "RK4 steps per forcing period"))
        ratio = self.blowup_ratio
        if isinstance(ratio, bool) or not isinstance(ratio, (int, float)) or not (math.isfinite(ratio) and ratio > 0):
            raise InputError("blowup_ratio", ratio, "must be a finite |beta_1|/L > 0")
        object.__setattr__(self, "blowup_ratio", float(ratio))

    def to_dict(self) -> dict[str, Any]:
        """Flat dict of every setting (for run-file attributes)."""
        return asdict(self)

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> "ModalSettings":
        """Settings from a dict; unknown keys and bad values raise InputError naming the key."""
        known = {f.name for f in fields(cls)}
        for key in data:
            if key not in known:
                raise InputError(f"modal.{key}", data[key], f"unknown setting; known: {', '.join(sorted(known))}")
        return cls(**dict(data))


@dataclass(frozen=True)
class ModalResult:
    """One modal run: ``time`` (s from the start of motion, (nt,)), ``eta`` (n_probes, nt),
    ``beta`` (n_modes, nt; m), ``rate`` = beta' (n_modes, nt; m/s) and ``status`` ("ok" or why it
    became invalid)."""

    time: np.ndarray
    eta: np.ndarray
    beta: np.ndarray
    status: str
    rate: np.ndarray | None = None


def _sampling(settings: ModalSettings, n_periods: float, samples_per_period: int) -> tuple[int, int]:
    samples_per_period = _int_field("samples_per_period", samples_per_period, 1, "output samples per period")
    if settings.steps_per_period % samples_per_period:
        raise InputError("samples_per_period", samples_per_period,
                         f"must divide steps_per_period = {settings.steps_per_period}")
    if not (isinstance(n_periods, (int, float)) and math.isfinite(n_periods) and n_periods > 0):
        raise InputError("n_periods", n_periods, "must be a finite number of forcing periods > 0")
    stride = settings.steps_per_period // samples_per_period
    n_samples = int(round(n_periods * samples_per_period))
    if abs(n_samples - n_periods * samples_per_period) > 1e-6 or n_samples < 1:
        raise InputError("n_periods", n_periods, f"times samples_per_period = {samples_per_period} must be a whole number >= 1")
    return stride, n_samples


def _status_text(code: int, fail_step: int, dt: float, settings: ModalSettings) -> str:
    if code == STATUS_OK:
        return "ok"
    t = fail_step * dt
    if code == STATUS_BLOWUP:
        return f"invalid: |beta_1| > {settings.blowup_ratio:g} L at t = {t:.4g} s"
    return f"invalid: modal state not finite at t = {t:.4g} s"


def _initial_state(initial, n_scenes: int, n_modes: int) -> tuple[np.ndarray, np.ndarray]:
    """beta0, rate0 (n_scenes, n_modes) from ``initial`` (None: rest; else one (beta, rate) or None
    per scene, each of n_modes finite values in m and m/s)."""
    beta0 = np.zeros((n_scenes, n_modes))
    rate0 = np.zeros((n_scenes, n_modes))
    if initial is None:
        return beta0, rate0
    initial = list(initial)
    if len(initial) != n_scenes:
        raise InputError("initial", len(initial), f"must give one state (or None) per scene ({n_scenes})")
    for i, state in enumerate(initial):
        if state is None:
            continue
        beta, rate = (np.asarray(x, dtype=float) for x in state)
        if beta.shape != (n_modes,) or rate.shape != (n_modes,):
            raise InputError("initial", f"shapes {beta.shape}, {rate.shape}", f"must be ({n_modes},) each: n_modes")
        if not (np.all(np.isfinite(beta)) and np.all(np.isfinite(rate))):
            raise InputError("initial", "non-finite values", "must be a finite modal state")
        beta0[i], rate0[i] = beta, rate
    return beta0, rate0


def integrate_many(scenes: Sequence[Scene], settings: ModalSettings, n_periods: float,
                   samples_per_period: int = 100, initial: Sequence[Any] | None = None) -> list[ModalResult]:
    """Integrate every scene over ``n_periods`` of its own forcing period, in one compiled loop.

    ``initial``: None (every scene from rest) or per scene None or (beta, beta') of n_modes values
    (m, m/s), the modal state at t = 0.
    """
    if not isinstance(settings, ModalSettings):
        raise InputError("settings", settings, "must be a ModalSettings")
    scenes = list(scenes)
    if not scenes:
        return []
    beta0, rate0 = _initial_state(initial, len(scenes), settings.n_modes)
    stride, n_samples = _sampling(settings, n_periods, samples_per_period)
    n_steps = n_samples * stride
    nm = settings.n_modes
    k_half = np.arange(2 * n_steps + 1)
    dt = np.array([sc.sway.period / settings.steps_per_period for sc in scenes])
    acc = np.empty((len(scenes), k_half.size))
    sigma = np.empty((len(scenes), nm))
    P = np.empty((len(scenes), nm))
    d = np.empty((len(scenes), 10))
    blowup = np.empty(len(scenes))
    for i, sc in enumerate(scenes):
        acc[i] = sc.tank_acceleration(k_half * (0.5 * dt[i]))
        c = modal_coefficients(sc.tank.length, sc.tank.fill_depth, sc.gravity, nm)
        sigma[i], P[i], d[i] = c.sigma, c.P, c.d
        blowup[i] = settings.blowup_ratio * sc.tank.length
    beta = np.empty((len(scenes), nm, n_samples + 1))
    rate = np.empty_like(beta)
    status = np.zeros(len(scenes), dtype=np.int64)
    fail = np.zeros(len(scenes), dtype=np.int64)
    integrate_rk4(acc, dt, sigma, P, d, settings.damping, settings.form == "explicit", stride,
                  blowup, beta0, rate0, beta, rate, status, fail)
    results = []
    for i, sc in enumerate(scenes):
        time = np.arange(n_samples + 1) * (stride * dt[i])
        shapes = mode_shapes(nm, sc.probe_positions, sc.tank.length)
        eta = shapes @ beta[i] / sc.tank.length
        results.append(ModalResult(time=time, eta=eta, beta=beta[i], rate=rate[i],
                                   status=_status_text(int(status[i]), int(fail[i]), dt[i], settings)))
    return results


def integrate(scene: Scene, settings: ModalSettings, n_periods: float, samples_per_period: int = 100,
              initial: tuple[Any, Any] | None = None) -> ModalResult:
    """Integrate one scene over ``n_periods`` forcing periods, from rest or from ``initial`` =
    (beta, beta') (m, m/s; see module docstring)."""
    return integrate_many([scene], settings, n_periods, samples_per_period,
                          None if initial is None else [initial])[0]
