"""campaign.sph: 2D weakly compressible delta-LES-SPH for the swaying tank (numba, no file I/O).

``simulate(scene, settings, duration, output_interval)`` runs one scene and returns the probe
series and diagnostics; ``Simulation`` gives step-wise control, progress callbacks and
save/restore (``get_state``/``from_state``); ``SPHSettings`` holds every numerics knob with the
presets "reference" and "fast". Failures raise campaign.errors.SolverDivergence.
Method and constants: docs/solver.md.

Threads: numba's OpenMP layer busy-waits at the barriers between the parallel sweeps by default;
on a shared machine that made two threads 5x slower than one (benchmarks/sph_throughput.py).
Importing this package therefore sets OMP_WAIT_POLICY=passive unless the environment already
chooses a policy (it only acts if numba has not started its thread pool yet).
"""

import os

os.environ.setdefault("OMP_WAIT_POLICY", "passive")

from campaign.sph.settings import PRESETS, SPHSettings
from campaign.sph.solver import SPHResult, Simulation, simulate

__all__ = ["SPHSettings", "PRESETS", "Simulation", "simulate", "SPHResult"]
