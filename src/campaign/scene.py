"""The physical problem: a 2D rectangular tank swaying horizontally, and the wave probes in it.

Pure physics in SI units: no numerics, no files, no imports from the rest of the package.
Conventions (docs/theory.md section 0): ``s`` is the distance from the left wall (m), the
still water level is z = 0, the tank displacement is x(t) = r(t) A sin(2 pi t / T + phi) (m,
positive to the right) where r(t) is a start-up ramp that goes smoothly from 0 to 1 over
``ramp_periods`` forcing periods and phi is the sway's phase (0 for a run from rest), and a probe
at ``s`` reads eta = (h_probe - h) / L (dimensionless). A continued run (one started from another
run's final state) ramps from the predecessor's sine to its own instead of from rest (``Sway``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from campaign.errors import SceneError

__all__ = [
    "STANDARD_GRAVITY",
    "DEFAULT_PROBE_POSITIONS",
    "Tank",
    "Sway",
    "Probe",
    "Scene",
    "default_probes",
    "probe_name",
    "natural_angular_frequency",
]

STANDARD_GRAVITY = 9.81
"""Gravity of the reference study (m/s^2)."""

DEFAULT_PROBE_POSITIONS = (0.01, 0.05, 0.50, 0.95, 0.99)
"""Probe distances from the left wall (m) of the reference study."""


def natural_angular_frequency(mode: int, length: float, depth: float, gravity: float) -> float:
    """Linear natural angular frequency sigma_n (rad/s) of sloshing mode ``mode`` >= 1.

    sigma_n^2 = g k_n tanh(k_n h) with k_n = n pi / L (docs/theory.md section 1).
    """
    if mode < 1:
        raise SceneError("mode", mode, "must be an integer >= 1")
    k = mode * math.pi / length
    return math.sqrt(gravity * k * math.tanh(k * depth))


def _check_positive(name: str, value: float, unit: str) -> None:
    if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
        raise SceneError(name, value, f"must be a finite number > 0 {unit}".rstrip())


@dataclass(frozen=True)
class Tank:
    """Rectangular 2D tank: ``length`` L and ``height`` (m), still-water ``fill_depth`` h (m)."""

    length: float = 1.0
    height: float = 1.0
    fill_depth: float = 0.35

    def __post_init__(self) -> None:
        _check_positive("tank.length", self.length, "m")
        _check_positive("tank.height", self.height, "m")
        if not (math.isfinite(self.fill_depth) and 0.0 < self.fill_depth < self.height):
            raise SceneError(
                "tank.fill_depth",
                self.fill_depth,
                f"must satisfy 0 < fill_depth < tank.height = {self.height} m",
            )

    @property
    def depth_ratio(self) -> float:
        """h / L (dimensionless)."""
        return self.fill_depth / self.length

    @property
    def freeboard(self) -> float:
        """Distance from the still level to the roof (m)."""
        return self.height - self.fill_depth


def _ramp(s: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Quintic smoothstep r(s) = 10 s^3 - 15 s^4 + 6 s^5 on [0, 1] and its first two derivatives.

    r, r' and r'' vanish at s = 0 and r = 1, r' = r'' = 0 at s = 1, so the tank acceleration is
    continuous when the ramp starts and ends.
    """
    s = np.clip(s, 0.0, 1.0)
    r = s**3 * (10.0 - 15.0 * s + 6.0 * s**2)
    dr = 30.0 * s**2 * (1.0 - s) ** 2
    ddr = 60.0 * s * (1.0 - s) * (1.0 - 2.0 * s)
    return r, dr, ddr


@dataclass(frozen=True)
class Sway:
    """Horizontal sway x(t) = r(t) A sin(2 pi t / T + phase), or a ramp from a previous sine.

    ``amplitude_ratio`` is A/L (dimensionless, >= 0), ``period`` is T (s, > 0), ``ramp_periods``
    is the length of the ramp r(t) in forcing periods (0: no ramp, the motion starts at full
    amplitude with the velocity jump A omega of a pure sine) and ``phase`` is phi (rad).

    With ``previous`` (the sine the tank was following when this motion begins, itself with no
    ramp and no previous), the motion blends from it: x(t) = p(t) + r(t) (s(t) - p(t)), p the
    previous sine and s this one. r, r' and r'' vanish at t = 0, so x, x' and x'' continue the
    previous motion exactly; they reach this sine's at the end of the ramp, which must be > 0.
    """

    amplitude_ratio: float
    period: float
    ramp_periods: float = 0.0
    phase: float = 0.0
    previous: "Sway | None" = None

    def __post_init__(self) -> None:
        if not (math.isfinite(self.amplitude_ratio) and self.amplitude_ratio >= 0.0):
            raise SceneError("sway.amplitude", self.amplitude_ratio, "must be a finite A/L >= 0")
        _check_positive("sway.period", self.period, "s")
        if not (math.isfinite(self.ramp_periods) and self.ramp_periods >= 0.0):
            raise SceneError("sway.ramp_periods", self.ramp_periods, "must be a finite number of periods >= 0")
        if not (isinstance(self.phase, (int, float)) and math.isfinite(self.phase)):
            raise SceneError("sway.phase", self.phase, "must be a finite angle (rad)")
        if self.previous is not None:
            prev = self.previous
            if not isinstance(prev, Sway) or prev.previous is not None or prev.ramp_periods != 0.0:
                raise SceneError("sway.previous", prev, "must be a pure sine: a Sway with no ramp and no previous")
            if self.ramp_periods <= 0.0:
                raise SceneError("sway.ramp_periods", self.ramp_periods,
                                 "must be > 0 when the sway continues a previous one (the ramp joins them)")

    @property
    def angular_frequency(self) -> float:
        """omega = 2 pi / T (rad/s)."""
        return 2.0 * math.pi / self.period

    @property
    def ramp_duration(self) -> float:
        """Length of the start-up ramp (s)."""
        return self.ramp_periods * self.period

    def phase_at(self, t: float) -> float:
        """The sine's phase omega t + phi at time ``t`` (s), reduced to [0, 2 pi) (rad); within
        1e-9 rad of a whole turn it is 0 (a run that ends on whole periods ends at phase 0)."""
        turn = 2.0 * math.pi
        phase = math.fmod(self.angular_frequency * t + self.phase, turn) % turn
        return 0.0 if min(phase, turn - phase) < 1e-9 else phase

    def _envelope(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        if self.ramp_periods == 0.0:
            one = np.ones_like(t)
            return one, np.zeros_like(t), np.zeros_like(t)
        tr = self.ramp_duration
        r, dr, ddr = _ramp(t / tr)
        return r, dr / tr, ddr / tr**2

    def _sine(self, t: np.ndarray, length: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The pure sine A sin(omega t + phi) (m) and its first two time derivatives."""
        w = self.angular_frequency
        a = self.amplitude_ratio * length
        sin, cos = np.sin(w * t + self.phase), np.cos(w * t + self.phase)
        return a * sin, a * w * cos, -a * w**2 * sin

    def _blend(self, t: np.ndarray, length: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """x, x', x'' of the ramp from ``previous`` to this sine (class docstring)."""
        p, dp, ddp = self.previous._sine(t, length)
        s, ds, dds = self._sine(t, length)
        r, dr, ddr = self._envelope(t)
        return (p + r * (s - p), dp + dr * (s - p) + r * (ds - dp),
                ddp + ddr * (s - p) + 2.0 * dr * (ds - dp) + r * (dds - ddp))

    def displacement(self, t, length: float) -> np.ndarray:
        """x(t) in m for a tank of the given ``length`` (A = amplitude_ratio * length)."""
        t = np.asarray(t, dtype=float)
        if self.previous is not None:
            return self._blend(t, length)[0]
        r, _, _ = self._envelope(t)
        return r * self.amplitude_ratio * length * np.sin(self.angular_frequency * t + self.phase)

    def velocity(self, t, length: float) -> np.ndarray:
        """x'(t) in m/s."""
        t = np.asarray(t, dtype=float)
        if self.previous is not None:
            return self._blend(t, length)[1]
        w = self.angular_frequency
        a = self.amplitude_ratio * length
        r, dr, _ = self._envelope(t)
        wt = w * t + self.phase
        return a * (dr * np.sin(wt) + r * w * np.cos(wt))

    def acceleration(self, t, length: float) -> np.ndarray:
        """x''(t) in m/s^2: what the fluid feels (as -x'' along x) in the tank frame."""
        t = np.asarray(t, dtype=float)
        if self.previous is not None:
            return self._blend(t, length)[2]
        w = self.angular_frequency
        a = self.amplitude_ratio * length
        r, dr, ddr = self._envelope(t)
        wt = w * t + self.phase
        return a * (ddr * np.sin(wt) + 2.0 * dr * w * np.cos(wt) - r * w**2 * np.sin(wt))


def probe_name(x: float) -> str:
    """Probe name from its distance to the left wall: ``eta`` + whole centimetres (0.05 m -> eta5)."""
    cm = x * 100.0
    if abs(cm - round(cm)) < 1e-9:
        return f"eta{int(round(cm))}"
    return "eta" + f"{cm:.3f}".rstrip("0").replace(".", "p")


@dataclass(frozen=True)
class Probe:
    """A vertical wave probe ``x`` metres from the left wall; ``name`` labels its series."""

    name: str
    x: float


def default_probes() -> tuple[Probe, ...]:
    """The reference study's probes eta1 eta5 eta50 eta95 eta99."""
    return tuple(Probe(probe_name(x), x) for x in DEFAULT_PROBE_POSITIONS)


@dataclass(frozen=True)
class Scene:
    """One physical problem: tank, sway, probes and gravity (SI units)."""

    tank: Tank
    sway: Sway
    probes: tuple[Probe, ...] = field(default_factory=default_probes)
    gravity: float = STANDARD_GRAVITY

    def __post_init__(self) -> None:
        _check_positive("gravity", self.gravity, "m/s^2")
        if len(self.probes) == 0:
            raise SceneError("probes", self.probes, "must list at least one probe")
        names = [p.name for p in self.probes]
        if len(set(names)) != len(names):
            raise SceneError("probes", names, "probe names must be unique")
        for p in self.probes:
            if not (math.isfinite(p.x) and 0.0 <= p.x <= self.tank.length):
                raise SceneError(
                    f"probes.{p.name}",
                    p.x,
                    f"probe position must satisfy 0 <= x <= tank.length = {self.tank.length} m",
                )

    @classmethod
    def from_ratios(
        cls,
        amplitude: float,
        period_ratio: float,
        tank: Tank | None = None,
        ramp_periods: float = 0.0,
        probes: tuple[Probe, ...] | None = None,
        gravity: float = STANDARD_GRAVITY,
    ) -> "Scene":
        """Scene from A/L and T/T1, with T1 the first natural period of ``tank`` under ``gravity``."""
        tank = tank or Tank()
        if not (math.isfinite(period_ratio) and period_ratio > 0):
            raise SceneError("sway.period_ratio", period_ratio, "must be a finite T/T1 > 0")
        _check_positive("gravity", gravity, "m/s^2")
        t1 = 2.0 * math.pi / natural_angular_frequency(1, tank.length, tank.fill_depth, gravity)
        sway = Sway(amplitude_ratio=amplitude, period=period_ratio * t1, ramp_periods=ramp_periods)
        return cls(tank=tank, sway=sway, probes=probes or default_probes(), gravity=gravity)

    def natural_period(self, mode: int = 1) -> float:
        """T_n (s) of the tank's sloshing mode ``mode``."""
        return 2.0 * math.pi / natural_angular_frequency(mode, self.tank.length, self.tank.fill_depth, self.gravity)

    @property
    def period_ratio(self) -> float:
        """T / T1 (dimensionless)."""
        return self.sway.period / self.natural_period(1)

    @property
    def amplitude(self) -> float:
        """A in m."""
        return self.sway.amplitude_ratio * self.tank.length

    @property
    def probe_positions(self) -> np.ndarray:
        """Probe distances from the left wall (m), in probe order."""
        return np.array([p.x for p in self.probes])

    @property
    def probe_names(self) -> list[str]:
        return [p.name for p in self.probes]

    def tank_acceleration(self, t) -> np.ndarray:
        """x''(t) (m/s^2), the sway acceleration of this scene."""
        return self.sway.acceleration(t, self.tank.length)

    def tank_displacement(self, t) -> np.ndarray:
        """x(t) (m)."""
        return self.sway.displacement(t, self.tank.length)
