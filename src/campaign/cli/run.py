"""``campaign run``: one scene with one model (linear, modal or SPH) into a CF netCDF run file.

Exit status: 0 when the run finished, 2 for bad input (one line naming the option), 3 when the
model failed (SPH divergence, modal blow-up): the run file and ``RUN.status.json`` then hold the
reason, the time it happened and the series up to it. SIGTERM or SIGINT stop an SPH run at its
next step boundary with a checkpoint (exit 128 + signal number); the same command resumes it.
"""

from __future__ import annotations

import argparse
import signal
import sys
from pathlib import Path

import yaml

from campaign.config import MODELS, RUN_DEFAULTS, SCENE_DEFAULTS, build_run_config, build_run_controls, read_numerics
from campaign.config.run import AMPLITUDE_MAX, PERIOD_RATIO_MAX, PERIODS_MAX
from campaign.errors import InputError
from campaign.runner import STOP, RunInterrupted, config_from_run_file, continue_from, run_scene
from campaign.runner.continuation import CONTINUATION_RAMP_PERIODS, not_run_reason, predecessor_failure
from campaign.cli import COMMANDS
from campaign.cli.options import number_list

__all__ = ["register", "EXIT_MODEL_FAILED"]

EXIT_MODEL_FAILED = 3
"""Exit status of a run whose model failed (its run file and status file are written)."""


def _number(text: str) -> float:
    try:
        return float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None


def _integer(text: str) -> int:
    try:
        return int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not an integer") from None


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "run",
        help=COMMANDS["run"],
        description=__doc__.split("\n\n")[0],
        epilog="Exit status: 0 done, 2 bad input, 3 the model failed (run and status files written).",
    )
    p.add_argument("--model", choices=MODELS, help="linear theory, nonlinear modal ODEs or the SPH solver")
    p.add_argument("--amplitude", type=_number, help=f"sway amplitude A/L (0 ... {AMPLITUDE_MAX:g}; 0: still water)")
    p.add_argument("--period-ratio", type=_number, help=f"sway period T/T1 (0 < T/T1 <= {PERIOD_RATIO_MAX:g}; T1: first natural period)")
    p.add_argument("--fill-depth", type=_number, help=f"still-water depth h (m; default {SCENE_DEFAULTS['fill_depth']})")
    p.add_argument("--tank-length", type=_number, help=f"tank length L (m; default {SCENE_DEFAULTS['tank_length']})")
    p.add_argument("--tank-height", type=_number, help=f"tank height (m; default {SCENE_DEFAULTS['tank_height']})")
    p.add_argument("--ramp-periods", type=_number, help="start-up ramp of the sway in periods (default 0: abrupt)")
    p.add_argument("--gravity", type=_number, help=f"g (m/s^2; default {SCENE_DEFAULTS['gravity']})")
    p.add_argument("--probes", type=number_list, help="probe distances from the left wall (m; default 0.01,0.05,0.5,0.95,0.99)")
    p.add_argument("--periods", type=_number, help=f"duration in forcing periods (0 < periods <= {PERIODS_MAX:g}; default {RUN_DEFAULTS['periods']:g})")
    p.add_argument("--samples-per-period", type=_integer,
                   help=f"probe samples per forcing period (default {RUN_DEFAULTS['samples_per_period']})")
    p.add_argument("--resolution", type=_integer, help="SPH resolution N = fill depth / particle spacing (default 40)")
    p.add_argument("--backend", choices=("cpu", "cuda"),
                   help="where the SPH solver runs (default: the numerics' backend, cpu): cuda needs the extra "
                        ".[cuda] and a GPU; the same physics and run id (docs/solver.md 15)")
    p.add_argument("--numerics", type=Path, metavar="FILE.yaml", help="model settings: sections sph:, modal:, linear:")
    p.add_argument("--from", dest="from_run", type=Path, metavar="RUN.nc",
                   help="rerun the configuration recorded in a run file (other options override it)")
    p.add_argument("--start-from", type=Path, metavar="RUN.nc",
                   help="start from the final state of a finished run (modal; SPH: its RUN.nc.end) of the same tank, "
                        "probes and settings "
                        "(its configuration is the default of every other option); the sway ramps from its sine "
                        "to the new one over --ramp-periods (default 2) with x, dx/dt continuous")
    p.add_argument("--out", type=Path, required=True, metavar="RUN.nc", help="run file to write")
    p.add_argument("--checkpoint-every", type=_number, metavar="SECONDS",
                   help="simulated seconds between checkpoints (default: every --checkpoint-wall wall seconds)")
    p.add_argument("--checkpoint-wall", type=_number, default=300.0, metavar="SECONDS",
                   help="wall seconds between checkpoints when --checkpoint-every is not given (default 300)")
    resume = p.add_mutually_exclusive_group()
    resume.add_argument("--resume", dest="resume", action="store_const", const="always", default="auto",
                        help="continue from RUN.nc.ckpt, fail without one (default: continue when it matches)")
    resume.add_argument("--restart", dest="resume", action="store_const", const="never",
                        help="ignore any checkpoint and start over")
    p.add_argument("--snapshots", type=number_list, default=[], metavar="T1,T2,...",
                   help="simulated times (s) of particle snapshots, written to RUN.snap.nc (SPH)")
    p.add_argument("--snapshot-every", type=_number, metavar="SECONDS", help="a particle snapshot every SECONDS (SPH)")
    p.add_argument("--vtk", action="store_true", help="also write the snapshots as VTK (RUN.snap.pvd + .vtu)")
    p.add_argument("--threads", type=_integer, help="numba threads (Snakemake's {threads}; default: numba's)")
    p.add_argument("--quiet", action="store_true", help="no progress bar or progress log lines")
    p.add_argument("--fidelity", choices=("fixed", "auto"), default="fixed",
                   help="auto: --model is the most expensive model allowed; the cheapest valid one for the scene "
                        "runs (campaign.fidelity; the choice and its reasons go into the run file)")
    p.add_argument("--physics", choices=("reference", "auto"), default="reference",
                   help="SPH terms: reference (as the settings say) or auto (LES and shifting follow the scene, "
                        "campaign.fidelity.physics; the long-run setting, docs/stability.md; the advice goes into "
                        "the run file)")
    p.add_argument("--adaptive-stop", action="store_true",
                   help="stop once the running mean of the per-period maxima has converged and the free mode has "
                        "decayed (campaign.analysis.stopping; SPH: judged against the run's own particle noise); "
                        "--periods is the maximum duration")
    p.add_argument("--stop-tolerance", type=_number, default=0.005,
                   help="relative change of the trailing mean of the maxima that counts as converged; SPH: also "
                        "the largest standard error of that mean (default 0.005)")
    p.add_argument("--stop-window", type=_integer,
                   help="periods of the trailing window of maxima (default 20; 6 with --start-from; SPH: the "
                        "shortest, grown until the noise allows the tolerance)")
    p.add_argument("--stop-min-periods", type=_number,
                   help="never stop before this many periods (default 40, 12 with --start-from; keep it >= the "
                        "WEFD transient + window)")
    p.add_argument("--dry-run", action="store_true",
                   help="print the resolved configuration (YAML, every default filled in) and its fingerprint; run nothing")
    p.set_defaults(func=main)


SCENE_OPTIONS = ("model", "amplitude", "period_ratio", "fill_depth", "tank_length", "tank_height", "ramp_periods",
                 "gravity", "probes", "periods", "samples_per_period", "resolution", "backend")


def main(args: argparse.Namespace) -> int:
    from campaign.cli.progress import ProgressReporter

    options = {name: getattr(args, name) for name in SCENE_OPTIONS}
    numerics = read_numerics(args.numerics) if args.numerics else None
    fidelity_attrs = {}
    if args.fidelity == "auto":
        if args.from_run is not None or args.start_from is not None:
            raise InputError("--fidelity", "auto", "chooses the model of a new scene; --from and --start-from "
                                                   "keep the recorded model")
        from campaign.fidelity.campaign import auto_run_options

        options, numerics, fidelity_attrs = auto_run_options(options, numerics)
    if args.physics == "auto":
        if args.fidelity == "auto" or args.from_run is not None or args.start_from is not None:
            raise InputError("--physics", "auto", "advises the terms of a new SPH scene; --fidelity auto advises "
                                                  "them itself, --from and --start-from keep the recorded terms")
        from campaign.fidelity.campaign import physics_run_options

        numerics, fidelity_attrs = physics_run_options(options, numerics)
    continued = args.start_from is not None
    if continued and options["ramp_periods"] is None:
        options["ramp_periods"] = CONTINUATION_RAMP_PERIODS
    base = args.from_run if args.from_run is not None else args.start_from
    if base is not None:
        config = config_from_run_file(base, options, numerics, continued=continued)
    else:
        config = build_run_config(options, numerics)
    for option, path in (("--from", args.from_run), ("--start-from", args.start_from)):
        if path is not None and path.resolve() == args.out.resolve():
            raise InputError("--out", str(args.out), f"must differ from {option} (that run would be overwritten)")
    not_run = predecessor_failure(args.start_from) if continued else None
    if not_run is not None:
        not_run = not_run_reason(args.start_from, not_run)
    elif continued:
        config = continue_from(config, args.start_from)
    controls = build_run_controls(
        config, checkpoint_every=args.checkpoint_every, checkpoint_wall=args.checkpoint_wall, resume=args.resume,
        snapshots=args.snapshots, snapshot_every=args.snapshot_every, vtk=args.vtk, threads=args.threads,
    )
    stopping = None
    if args.adaptive_stop:
        from campaign.analysis.stopping import CONTINUED_RULE, DEFAULT_RULE, NOISE_Z, StoppingRule

        rule = CONTINUED_RULE if continued else DEFAULT_RULE
        window = args.stop_window if args.stop_window is not None else rule.window_periods
        minimum = args.stop_min_periods if args.stop_min_periods is not None else rule.min_periods
        try:
            stopping = StoppingRule(tolerance=args.stop_tolerance, window_periods=window,
                                    min_periods=min(minimum, config.periods), max_periods=config.periods,
                                    spectral_periods=rule.spectral_periods,
                                    noise_z=NOISE_Z if config.model == "sph" else 0.0)
        except InputError as exc:
            raise InputError("--" + exc.field.replace("stop.", "stop-").replace("_periods", "-periods")
                             .replace("window-periods", "window"), exc.value, exc.allowed) from None
    estimate = {}
    if config.model == "sph" and config.settings.backend == "cuda":
        if not args.dry_run:  # fail in one line before anything runs; no CPU calibration for a GPU run
            from campaign.sph.cuda import require

            require()
    elif config.model == "sph":
        estimate = _sph_estimate(config, controls.threads, quiet=args.quiet and not args.dry_run)
    if args.dry_run:
        print(yaml.safe_dump({**config.record(), "fingerprint": config.fingerprint(), **fidelity_attrs, **estimate},
                             sort_keys=False), end="")
        return 0
    reporter = ProgressReporter(quiet=args.quiet)
    received: list[int] = []

    def _stop(signum, _frame):
        received.append(signum)
        STOP.set()
        signal.signal(signum, signal.SIG_DFL)  # a second signal stops at once

    previous = {sig: signal.signal(sig, _stop) for sig in (signal.SIGTERM, signal.SIGINT)}
    try:
        with reporter.redirect_logging():
            outcome = run_scene(config, args.out, controls, progress=reporter,
                                extra_attrs={**fidelity_attrs, **estimate}, stopping=stopping, not_run=not_run)
    except RunInterrupted as exc:
        reporter.close()
        print(f"campaign run: interrupted: {exc}", file=sys.stderr)
        return 128 + received[0]
    finally:
        reporter.close()
        for sig, handler in previous.items():
            signal.signal(sig, handler)
        STOP.clear()
    if not args.quiet:
        predicted = f" (estimated {estimate['estimated_wall_time']:.0f} s)" if estimate else ""
        print(f"{outcome.path}: {config.model} run, status {outcome.status}, {outcome.steps} steps, "
              f"{outcome.wall_time:.1f} s wall{predicted}")
    return 0 if outcome.ok else EXIT_MODEL_FAILED


def _sph_estimate(config, threads: int | None, quiet: bool) -> dict:
    """Print the SPH run's estimated wall time (campaign.runner.cost) and return its run-file attributes."""
    import numba

    from campaign.runner import apply_threads
    from campaign.runner.cost import estimate_on_this_machine

    apply_threads(threads)
    used = numba.get_num_threads()
    cost, reason = estimate_on_this_machine(config, used)
    if cost is None:
        if not quiet:
            print(f"campaign run: no cost estimate: the calibration run stopped ({reason})", file=sys.stderr)
        return {}
    if not quiet:
        print(f"campaign run: {cost.summary(config.settings.resolution, used)}", file=sys.stderr)
    return cost.attrs()
