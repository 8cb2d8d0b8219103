"""campaign.sph: 2D weakly compressible delta-LES-SPH for the swaying tank (numba, no file I/O).

``simulate(scene, settings, duration, output_interval)`` runs one scene and returns the probe
series and diagnostics; ``Simulation`` gives step-wise control, progress callbacks and
save/restore (``get_state``/``from_state``); ``SPHSettings`` holds every numerics knob with the
presets "reference" and "fast". Failures raise campaign.errors.SolverDivergence.
Method and constants: ../shared/sph-method.md (kept beside the repository).
"""

from campaign.sph.settings import PRESETS, SPHSettings
from campaign.sph.solver import SPHResult, Simulation, simulate

__all__ = ["SPHSettings", "PRESETS", "Simulation", "simulate", "SPHResult"]
