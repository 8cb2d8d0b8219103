"""``campaign theory``: theory WEFD curves (linear, Duffing-like steady branches, modal ODEs).

Writes a WEFD table (netCDF, plus CSV beside it) over every --amplitude and --period-ratio:
linear and duffing give the predicted steady maximum of eta at each probe (std 0; duffing with a
``branch`` dimension, NaN where a branch does not exist), modal integrates the nonlinear modal
equations from rest and reduces them like a simulation (mean and std of the maxima after the
transient). Points outside the theory's validity are kept and flagged in ``validity``.
"""

from __future__ import annotations

import argparse
import time
from collections import Counter
from pathlib import Path

from campaign.cli.options import float_range, nonnegative_float, positive_float, positive_int, number_list
from campaign.errors import InputError
from campaign.io import ensure_writable_folder, write_wefd
from campaign.scene import STANDARD_GRAVITY, Probe, Scene, Tank, default_probes, probe_name
from campaign.theory.duffing import M_AT
from campaign.theory.linear import LINEAR_MODES
from campaign.theory.modal import FORMS, ModalSettings
from campaign.cli import COMMANDS

__all__ = ["register", "THEORY_MODELS"]

THEORY_MODELS = ("linear", "duffing", "modal")
MODAL_MODES = ModalSettings().n_modes


def _damping(text: str) -> float:
    value = nonnegative_float(text)
    if value >= 1.0:
        raise argparse.ArgumentTypeError(f"{text!r} must be a damping ratio 0 <= xi < 1")
    return value


def register(subparsers) -> None:
    p = subparsers.add_parser("theory", help=COMMANDS["theory"],
                              description=__doc__.split("\n\n")[0])
    p.add_argument("--model", choices=THEORY_MODELS, required=True,
                   help="linear steady response, duffing steady branches, or modal ODEs in time")
    p.add_argument("--amplitude", type=positive_float, action="append", required=True,
                   help="sway amplitude A/L (dimensionless); repeat for several")
    p.add_argument("--period-ratio", type=float_range, default=float_range("0.5:1.6:0.01"),
                   help="sway periods T/T1: start:stop:step or a comma list (default 0.5:1.6:0.01)")
    p.add_argument("--out", type=Path, required=True, metavar="FILE.nc", help="WEFD table to write (CSV beside it)")
    p.add_argument("--fill-depth", type=positive_float, default=0.35, help="still-water depth h (m; default 0.35)")
    p.add_argument("--length", "--tank-length", dest="length", type=positive_float, default=1.0,
                   help="tank length L (m; default 1.0)")
    p.add_argument("--height", "--tank-height", dest="height", type=positive_float, default=1.0,
                   help="tank height H_t (m; default 1.0; roof-impact flag above (H_t - h)/L)")
    p.add_argument("--gravity", type=positive_float, default=STANDARD_GRAVITY, help="g (m/s^2; default 9.81)")
    p.add_argument("--probes", type=number_list, help="probe distances from the left wall (m; default 0.01,0.05,0.5,0.95,0.99)")
    p.add_argument("--damping", type=_damping, default=0.01,
                   help="modal damping ratio xi of every mode (default 0.01; 0: inviscid)")
    p.add_argument("--modes", type=positive_int,
                   help=f"number of modes (default {LINEAR_MODES} for linear/duffing, {MODAL_MODES} for modal)")
    p.add_argument("--form", choices=FORMS, default="implicit",
                   help="modal: modal equations solved as written (implicit) or explicit-truncated (default implicit)")
    p.add_argument("--m-at", choices=M_AT, default="forcing",
                   help="duffing: cubic coefficient m at the forcing or the natural frequency (default forcing)")
    p.add_argument("--no-band", dest="band", action="store_false",
                   help="skip the uncertainty band (modal: other form; duffing: other m evaluation)")
    p.add_argument("--periods", type=positive_float, default=120.0,
                   help="modal: forcing periods integrated (default 120)")
    p.add_argument("--transient-periods", type=nonnegative_float, default=80.0,
                   help="modal: forcing periods skipped before the maxima window (default 80)")
    p.add_argument("--ramp-periods", type=nonnegative_float, default=0.0,
                   help="modal: start-up ramp of the sway in forcing periods (default 0: abrupt start)")
    p.add_argument("--steps-per-period", type=positive_int, default=200, help="modal: RK4 steps per forcing period (default 200)")
    p.add_argument("--samples-per-period", type=positive_int, default=100,
                   help="modal: eta samples per forcing period (default 100; must divide --steps-per-period)")
    p.add_argument("--maxima", choices=("per_period", "local"), default="per_period",
                   help="modal: maxima rule of the WEFD reduction (default per_period)")
    p.add_argument("--runs-dir", type=Path, metavar="DIR", help="modal: also write every integration as a run file in DIR")
    p.set_defaults(func=main)


def _probes(positions: list[float] | None) -> tuple[Probe, ...]:
    if positions is None:
        return default_probes()
    if not positions:
        raise InputError("--probes", positions, "must list at least one position (m)")
    return tuple(Probe(probe_name(x), x) for x in positions)


def main(args: argparse.Namespace) -> int:
    from campaign.cli.theorytable import duffing_table, linear_table, modal_table  # heavy: analysis, xarray

    tank = Tank(length=args.length, height=args.height, fill_depth=args.fill_depth)
    probes = _probes(args.probes)
    Scene.from_ratios(args.amplitude[0], args.period_ratio[0], tank, 0.0, probes, args.gravity)  # validates probes
    ensure_writable_folder(args.out, "--out")
    amplitudes = sorted(set(args.amplitude))
    start = time.perf_counter()
    if args.model == "linear":
        ds = linear_table(amplitudes, args.period_ratio, tank, args.gravity, probes, args.damping,
                          args.modes or LINEAR_MODES)
    elif args.model == "duffing":
        ds = duffing_table(amplitudes, args.period_ratio, tank, args.gravity, probes, args.damping, args.m_at,
                           args.modes or LINEAR_MODES, args.band)
    else:
        try:
            settings = ModalSettings(damping=args.damping, form=args.form, n_modes=args.modes or MODAL_MODES,
                                     steps_per_period=args.steps_per_period)
        except InputError as exc:
            option = {"n_modes": "--modes"}.get(exc.field, "--" + exc.field.replace("_", "-"))
            raise InputError(option, exc.value, exc.allowed) from None
        if args.steps_per_period % args.samples_per_period:
            raise InputError("--samples-per-period", args.samples_per_period,
                             f"must divide --steps-per-period = {args.steps_per_period}")
        if args.transient_periods >= args.periods:
            raise InputError("--transient-periods", args.transient_periods,
                             f"must be shorter than --periods = {args.periods:g}")
        ds = modal_table(amplitudes, args.period_ratio, tank, args.gravity, probes, settings, args.periods,
                         args.transient_periods, args.samples_per_period, args.ramp_periods, args.maxima,
                         args.band, args.runs_dir)
    wall = time.perf_counter() - start
    ds.attrs["wall_time"] = wall
    write_wefd(ds, args.out)
    flags = Counter(f for v in ds["validity"].values.ravel() for f in str(v).split(";") if f != "ok")
    summary = ", ".join(f"{k} {n}" for k, n in flags.most_common()) or "none"
    print(f"{args.out}: {args.model} theory, {len(amplitudes)} amplitude(s) x {len(args.period_ratio)} periods "
          f"in {wall:.2f} s; validity flags: {summary}")
    return 0
