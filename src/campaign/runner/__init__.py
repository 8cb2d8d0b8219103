"""One scene end to end at one fidelity: configuration -> model (linear, modal, SPH) -> files.

``run_scene(config, out, controls, progress)`` runs and writes; ``config_from_run_file`` rebuilds
the configuration a run file recorded (``campaign run --from``); ``continue_from`` starts a
configuration from another run's final state (``--start-from``); ``apply_threads`` sets numba's
thread count. Setting ``STOP`` makes a running SPH run write its checkpoint and raise
``RunInterrupted`` at its next callback (what ``campaign run`` does on SIGTERM and SIGINT).
"""

from campaign.runner.continuation import continue_from
from campaign.runner.models import ModelOutput, ProgressInfo
from campaign.runner.run import RunOutcome, apply_threads, config_from_run_file, run_scene
from campaign.runner.sph import STOP, RunInterrupted

__all__ = [
    "ModelOutput", "ProgressInfo", "RunOutcome", "RunInterrupted", "STOP", "apply_threads", "config_from_run_file",
    "continue_from", "run_scene",
]
