"""The theory models of ``campaign run``: linear and modal, each one call from scene to series.

Both are fast (seconds), so they neither checkpoint nor report progress beyond their end.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Callable

import numpy as np

from campaign.config import RunConfig

__all__ = ["ProgressInfo", "ModelOutput", "run_linear", "run_modal"]


@dataclass(frozen=True)
class ProgressInfo:
    """What a progress display needs: simulated ``time`` of ``t_end`` (s), solver ``steps``,
    ``wall`` seconds spent in this process and ``resumed_at`` (s, 0 for a fresh start)."""

    time: float
    t_end: float
    steps: int
    wall: float
    resumed_at: float = 0.0


ProgressCallback = Callable[[ProgressInfo], None]


@dataclass
class ModelOutput:
    """A model's results in memory: probe series, status ("ok" or the failure reason), solver steps,
    diagnostics (their own ``time`` axis), run attributes (failure time/step/particle included),
    the particle snapshots taken and (modal) the model state at every sample, ``state`` =
    {"beta": (n_modes, nt) m, "rate": (n_modes, nt) m/s}, whose last column the run file keeps."""

    time: np.ndarray
    eta: np.ndarray
    status: str = "ok"
    steps: int = 0
    diagnostics: dict[str, np.ndarray] | None = None
    attrs: dict[str, Any] = field(default_factory=dict)
    snapshots: list[dict[str, Any]] = field(default_factory=list)
    state: dict[str, np.ndarray] | None = None


def sample_times(config: RunConfig) -> np.ndarray:
    """Probe sample times k * output_interval (s), k = 0 .. n_samples - 1."""
    return np.arange(config.n_samples) * config.output_interval


def run_linear(config: RunConfig) -> ModelOutput:
    """Linear theory (campaign.theory.linear.linear_series) at the probe sample times."""
    from campaign.theory.linear import linear_series

    s = config.settings
    time = sample_times(config)
    eta = linear_series(config.scene, time, damping=s.damping, start=s.start, n_modes=s.n_modes)
    return ModelOutput(time=time, eta=np.asarray(eta), status="ok")


def run_modal(config: RunConfig) -> ModelOutput:
    """Nonlinear multimodal ODEs (campaign.theory.modal.integrate), RK4 from rest or, for a continued
    run, from the predecessor's final modal state (``config.start.state``)."""
    from campaign.theory.modal import integrate

    initial = None
    if config.start is not None:
        initial = (config.start.state["beta"], config.start.state["rate"])
    result = integrate(config.scene, config.settings, config.periods, config.samples_per_period, initial=initial)
    steps = int(round(config.periods * config.settings.steps_per_period))
    return ModelOutput(time=np.asarray(result.time), eta=np.asarray(result.eta), status=result.status, steps=steps,
                       state={"beta": np.asarray(result.beta), "rate": np.asarray(result.rate)})
