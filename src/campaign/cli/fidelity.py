"""``campaign fidelity``: the level the automatic fidelity choice makes for one scene, and why.

Prints the chosen level of the ladder linear -> duffing -> modal -> sph(N), every criterion of
that level with its value and limit (held or failed), the failed criteria of each cheaper level,
the other valid levels and, for SPH, the advised physics terms (LES on or off and why).
``--json`` prints the whole record (measures and thresholds included) as one JSON document.
"""

from __future__ import annotations

import argparse
import json
from dataclasses import replace

from campaign.cli.options import nonnegative_float, positive_float, integer_in
from campaign.config.run import AMPLITUDE_MAX, PERIOD_RATIO_MAX
from campaign.errors import InputError
from campaign.fidelity import AUTO, DEFAULT_THRESHOLDS, LEVEL_NAMES, choose, levels_up_to
from campaign.fidelity.physics import recommend_sph
from campaign.scene import STANDARD_GRAVITY, Scene, Tank
from campaign.sph.settings import SPHSettings
from campaign.cli import COMMANDS

__all__ = ["register"]


def register(subparsers) -> None:
    p = subparsers.add_parser("fidelity", help=COMMANDS["fidelity"],
                              description=__doc__.split("\n\n")[0])
    p.add_argument("--amplitude", type=nonnegative_float, required=True,
                   help=f"sway amplitude A/L (0 ... {AMPLITUDE_MAX:g}, as campaign run)")
    p.add_argument("--period-ratio", type=positive_float, required=True,
                   help=f"sway period T/T1 (0 < T/T1 <= {PERIOD_RATIO_MAX:g}, as campaign run)")
    p.add_argument("--fill-depth", type=positive_float, default=0.35, help="still-water depth h (m; default 0.35)")
    p.add_argument("--tank-length", type=positive_float, default=1.0, help="tank length L (m; default 1.0)")
    p.add_argument("--tank-height", type=positive_float, default=1.0, help="tank height (m; default 1.0)")
    p.add_argument("--gravity", type=positive_float, default=STANDARD_GRAVITY, help="g (m/s^2; default 9.81)")
    p.add_argument("--damping", type=positive_float, default=DEFAULT_THRESHOLDS.damping,
                   help=f"modal damping ratio of the estimates (default {DEFAULT_THRESHOLDS.damping:g})")
    p.add_argument("--resolution", type=integer_in(4, 2000, "an SPH resolution N = h/dr"), default=DEFAULT_THRESHOLDS.sph_resolution,
                   help=f"SPH resolution N of the sph level (default {DEFAULT_THRESHOLDS.sph_resolution})")
    p.add_argument("--max-level", choices=LEVEL_NAMES, default=LEVEL_NAMES[-1],
                   help="most expensive level considered (default sph)")
    p.add_argument("--override", choices=(AUTO,) + LEVEL_NAMES, default=AUTO,
                   help="force a level and report how its criteria fare (default auto)")
    p.add_argument("--json", action="store_true", help="print the whole choice as JSON")
    p.set_defaults(func=main)


def main(args: argparse.Namespace) -> int:
    if args.damping >= 1:
        raise InputError("--damping", args.damping, "must be a damping ratio 0 < xi < 1")
    if args.amplitude > AMPLITUDE_MAX:
        raise InputError("--amplitude", args.amplitude, f"must be a finite number in [0, {AMPLITUDE_MAX:g}] (as campaign run)")
    if args.period_ratio > PERIOD_RATIO_MAX:
        raise InputError("--period-ratio", args.period_ratio,
                         f"must be a finite number in (0, {PERIOD_RATIO_MAX:g}] (as campaign run)")
    tank = Tank(length=args.tank_length, height=args.tank_height, fill_depth=args.fill_depth)
    scene = Scene.from_ratios(args.amplitude, args.period_ratio, tank=tank, gravity=args.gravity)
    thresholds = replace(DEFAULT_THRESHOLDS, damping=args.damping)
    levels = levels_up_to(args.max_level)
    if args.override != AUTO and args.override not in levels:
        raise InputError("--override", args.override, f"must be one of the levels up to --max-level: {', '.join(levels)}")
    choice = choose(scene, thresholds, levels=levels, override=args.override, resolution=args.resolution)
    advice = None
    if choice.level == "sph":
        base = SPHSettings.preset("reference", resolution=args.resolution)
        advice = recommend_sph(scene, choice.measures, base=base, thresholds=thresholds)
    if args.json:
        record = choice.to_dict()
        if advice is not None:
            record["sph_advice"] = advice.to_dict()
        print(json.dumps(record, indent=2, sort_keys=False))
        return 0
    m = choice.measures
    print(f"scene: A/L = {m.amplitude:g}, T/T1 = {m.period_ratio:g}, h/L = {m.depth_ratio:.4g}; "
          f"estimates with damping {m.damping:g}")
    print(f"level: {choice.level}" + (f" (N = {choice.resolution})" if choice.level == "sph" else "")
          + (" [override]" if choice.overridden else "") + (" [fallback: no level valid]" if choice.fallback else ""))
    for c in choice.reasons:
        print(f"  {'held  ' if c.held else 'FAILED'} {c.name}: {c.text}")
    for name, failed in choice.rejected.items():
        print(f"rejected {name}:")
        for c in failed:
            print(f"  FAILED {c.name}: {c.text}")
    print(f"also valid: {', '.join(choice.alternatives) if choice.alternatives else 'none'}")
    if advice is not None:
        for a in advice.advice:
            print(f"sph.{a.name} = {a.value} ({a.source}): {a.reason}")
    return 0
