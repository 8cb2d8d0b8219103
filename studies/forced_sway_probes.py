"""Forced sway T = 1.5 T1, A/L = 0.01 against linear theory, read three ways from one SPH run
(prints figures, asserts nothing).

Each output sample reads eta5 (5 cm from the left wall) with both probe methods (sph.probes:
the colour threshold and the column volume) and the fluid volume in the left half of the tank
from the particles' volumes m/rho and from their masses / rho0 (no probe at all; a linear ramp
over +-dr at x = L/2). The forced amplitude of each is the least-squares fit of a cos wt + b sin wt
+ c cos w1 t + d sin w1 t + e from the 5th period on, w1 the model's own first frequency (the
one of +-5 % around theory's that minimises the residual). Linear theory (201 modes) gives eta5
and the left-half volume; ``at the model's T1`` recomputes them with the fitted first period.

    python studies/forced_sway_probes.py [--resolution 20] [--periods 15] [--numerics '{"vicinity_shifting": "none"}']
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np

from campaign.cli.options import json_object
from campaign.scene import Scene
from campaign.sph import Simulation, SPHSettings
from campaign.theory.coefficients import mode_shapes
from campaign.theory.linear import linear_modal_amplitudes, natural_period

MODES = 201


class RecordingSimulation(Simulation):
    """A Simulation that also records, at every output sample, eta5 by both probe methods and the
    left half's volume and mass."""

    def __init__(self, *args, **kwargs):
        self.record = {"t": [], "threshold": [], "column": [], "left_volume": [], "left_mass": []}
        super().__init__(*args, **kwargs)

    def _sample(self) -> None:
        m = self.model
        eta5 = self.scene.probe_names.index("eta5")
        rec = self.record
        rec["t"].append(self.time)
        for method, key in (("volume", "column"), ("threshold", "threshold")):
            rec[key].append(float(self._probe_heights(method)[eta5]) - m.fill_depth)
        x, rho = self._state[0], self._state[4]
        weight = np.clip(0.5 + (0.5 * m.length - x) / (2 * m.dr), 0.0, 1.0)
        rec["left_volume"].append(float(np.sum(self.mass / rho * weight)))
        rec["left_mass"].append(float(np.sum(self.mass * weight)) / self.settings.density)
        super()._sample()


def fit(t, y, w, w1):
    """(forced amplitude, residual) of the five-term least squares."""
    A = np.stack([np.cos(w * t), np.sin(w * t), np.cos(w1 * t), np.sin(w1 * t), np.ones_like(t)], axis=1)
    coef = np.linalg.lstsq(A, y, rcond=None)[0]
    r = y - A @ coef
    return math.hypot(coef[0], coef[1]), float(r @ r)


def forced(t, y, w, w1):
    """Forced amplitude with the free mode at the best w1 within +-5 % of ``w1``; and that w1."""
    best = min(np.linspace(0.95, 1.05, 501), key=lambda s: fit(t, y, w, s * w1)[1])
    return fit(t, y, w, best * w1)[0], best * w1


def linear(period, first_period):
    """Linear steady amplitudes (eta5 in m, left-half volume in m^2) with the first mode's period
    set to ``first_period`` (s), for A = 0.01 m in the 1 m tank."""
    B = linear_modal_amplitudes(1.0, 0.35, 9.81, 0.01, period, n_modes=MODES, first_period=first_period)[0].real
    n = np.arange(1, MODES + 1)
    return abs(float(B @ mode_shapes(MODES, [0.05], 1.0)[0])), abs(float(np.sum(B * np.sin(n * np.pi / 2) / (n * np.pi))))


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--resolution", type=int, default=20)
    p.add_argument("--periods", type=float, default=15.0)
    p.add_argument("--numerics", type=json_object, default="{}", help="JSON overrides of the reference preset")
    args = p.parse_args(argv)
    scene = Scene.from_ratios(0.01, 1.5)
    period = scene.sway.period
    settings = SPHSettings.preset("reference", resolution=args.resolution, **args.numerics)
    sim = RecordingSimulation(scene, settings, period / 64)
    start = time.perf_counter()
    sim.advance(args.periods * period)
    wall = time.perf_counter() - start
    rec = {k: np.asarray(v) for k, v in sim.record.items()}
    sel = rec["t"] >= 4 * period
    t = rec["t"][sel]
    w, t1 = 2 * math.pi / period, natural_period(1)
    eta5, volume = linear(period, t1)
    print(f"T = 1.5 T1, A/L = 0.01, N = {args.resolution}, {args.periods:g} periods, overrides {args.numerics}: "
          f"{wall:.0f} wall s")
    fitted = {}
    for key in ("column", "threshold", "left_volume", "left_mass"):
        y = rec[key][sel] - (rec[key][0] if key.startswith("left") else 0.0)
        fitted[key] = forced(t, y, w, 2 * math.pi / t1)
    t1_model = 2 * math.pi / fitted["column"][1]
    eta5_m, volume_m = linear(period, t1_model)
    print(f"  model's first period {t1_model:.4f} s ({t1_model / t1 - 1:+.2%} from {t1:.4f} s)")
    for key, (amp, _) in fitted.items():
        ref, ref_m = (eta5, eta5_m) if key in ("column", "threshold") else (volume, volume_m)
        print(f"  {key:12s} forced {amp:.6g}: {amp / ref - 1:+.2%} against linear theory, "
              f"{amp / ref_m - 1:+.2%} at the model's T1")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
