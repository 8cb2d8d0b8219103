"""One scene end to end at one fidelity: configuration -> model (linear, modal, SPH) -> files.

``run_scene(config, out, controls, progress)`` runs and writes; ``config_from_run_file`` rebuilds
the configuration a run file recorded (``campaign run --from``); ``apply_threads`` sets numba's
thread count.
"""

from campaign.runner.models import ModelOutput, ProgressInfo
from campaign.runner.run import RunOutcome, apply_threads, config_from_run_file, run_scene

__all__ = ["ModelOutput", "ProgressInfo", "RunOutcome", "apply_threads", "config_from_run_file", "run_scene"]
