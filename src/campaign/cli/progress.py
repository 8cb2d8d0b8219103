"""Progress of a long run: a tqdm bar on a terminal, a log line every few percent otherwise.

The bar shows simulated time against the run's end, the percentage, steps per second and the
ETA; in a non-interactive log (Snakemake job logs, CI) one INFO line per ``every_percent``
percent says the same. ``quiet`` turns both off.
"""

from __future__ import annotations

import contextlib
import logging
import sys
from typing import ContextManager, TextIO

from tqdm import tqdm
from tqdm.contrib.logging import logging_redirect_tqdm

from campaign.runner import ProgressInfo

__all__ = ["ProgressReporter", "format_duration"]

log = logging.getLogger("campaign.progress")


def format_duration(seconds: float) -> str:
    """``3725`` -> ``1h02m05s``; ``65`` -> ``1m05s``; ``4.2`` -> ``4s``."""
    if seconds != seconds or seconds == float("inf"):
        return "?"
    s = int(round(seconds))
    h, rest = divmod(s, 3600)
    m, s = divmod(rest, 60)
    return f"{h}h{m:02d}m{s:02d}s" if h else (f"{m}m{s:02d}s" if m else f"{s}s")


class _Bar(tqdm):
    """tqdm with a free-text ``info`` field in its bar format (tqdm's own postfix adds a comma)."""

    info = ""

    @property
    def format_dict(self):
        return {**super().format_dict, "info": self.info}


class ProgressReporter:
    """Callable taking ProgressInfo; call ``close()`` when the run ends."""

    def __init__(self, quiet: bool = False, stream: TextIO | None = None, every_percent: float = 5.0):
        self.quiet = quiet
        self.stream = stream or sys.stderr
        self.interactive = bool(getattr(self.stream, "isatty", lambda: False)())
        self.every = every_percent
        self.next_percent = 0.0
        self.bar: _Bar | None = None
        self.first_steps: int | None = None

    def _rates(self, info: ProgressInfo) -> tuple[float, float]:
        """(steps per wall second, wall seconds left) in this process."""
        if self.first_steps is None:
            self.first_steps = info.steps
        steps_per_s = (info.steps - self.first_steps) / info.wall if info.wall > 0 else 0.0
        done = info.time - info.resumed_at
        eta = (info.t_end - info.time) * info.wall / done if done > 0 else float("inf")
        return steps_per_s, eta

    def __call__(self, info: ProgressInfo) -> None:
        if self.quiet or info.t_end <= 0:
            return
        steps_per_s, eta = self._rates(info)
        percent = 100.0 * min(info.time / info.t_end, 1.0)
        if self.interactive:
            if self.bar is None:
                self.bar = _Bar(total=round(info.t_end, 6), initial=round(info.resumed_at, 6), unit="s",
                                desc="simulated", file=self.stream, dynamic_ncols=True,
                                bar_format="{desc} {n:.3f}/{total:.3f} s {percentage:3.0f}%|{bar}| {info}")
            self.bar.n = round(min(info.time, info.t_end), 6)
            self.bar.info = f"{steps_per_s:.0f} steps/s, ETA {format_duration(eta)}"
            self.bar.refresh()
        elif percent >= self.next_percent:
            log.info("t = %.4g of %.4g s (%.0f%%), %d steps, %.0f steps/s, ETA %s",
                     info.time, info.t_end, percent, info.steps, steps_per_s, format_duration(eta))
            self.next_percent = (int(percent // self.every) + 1) * self.every

    def redirect_logging(self) -> ContextManager:
        """While the bar is shown, log records go through tqdm.write so they do not break the bar."""
        if self.interactive and not self.quiet:
            return logging_redirect_tqdm()
        return contextlib.nullcontext()

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()
            self.bar = None
