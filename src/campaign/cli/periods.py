"""``campaign periods``: natural sloshing periods of the tank and the critical depth ratio.

Prints, for modes 1..N, the period T_n (s) and T_n/T1 of sigma_n^2 = g k_n tanh(k_n h),
k_n = n pi / L, then the resonances inside the studied range and the critical depth ratio h/L
where the first mode's cubic coefficient changes sign (docs/theory.md 1 and 4.3).
"""

from __future__ import annotations

import argparse

from campaign.cli.options import positive_float, integer_in
from campaign.errors import InputError
from campaign.scene import STANDARD_GRAVITY, Tank
from campaign.theory import critical_depth_ratio
from campaign.theory.linear import natural_periods
from campaign.theory.validity import resonance_ratios
from campaign.cli import COMMANDS

__all__ = ["register"]


def register(subparsers) -> None:
    p = subparsers.add_parser("periods", help=COMMANDS["periods"],
                              description=__doc__.split("\n\n")[0])
    p.add_argument("--fill-depth", type=positive_float, default=0.35, help="still-water depth h (m; default 0.35)")
    p.add_argument("--length", "--tank-length", dest="length", type=positive_float, default=1.0,
                   help="tank length L (m; default 1.0)")
    p.add_argument("--height", "--tank-height", dest="height", type=positive_float, default=1.0,
                   help="tank height (m; default 1.0; only checked against the fill depth)")
    p.add_argument("--gravity", type=positive_float, default=STANDARD_GRAVITY, help="g (m/s^2; default 9.81)")
    p.add_argument("--modes", type=integer_in(1, 1000, "a number of modes"), default=5, help="number of modes listed (default 5)")
    p.set_defaults(func=main)


def main(args: argparse.Namespace) -> int:
    tank = Tank(length=args.length, height=args.height, fill_depth=args.fill_depth)
    if args.gravity <= 0:
        raise InputError("--gravity", args.gravity, "must be > 0 m/s^2")
    periods = natural_periods(args.modes, tank.length, tank.fill_depth, args.gravity)
    print(f"tank L = {tank.length:g} m, h = {tank.fill_depth:g} m (h/L = {tank.depth_ratio:.5g}), g = {args.gravity:g} m/s^2")
    print(f"{'mode':>4}  {'period (s)':>11}  {'T_n/T1':>8}")
    for n, t in enumerate(periods, start=1):
        print(f"{n:>4}  {t:>11.5f}  {t / periods[0]:>8.5f}")
    res = resonance_ratios(tank.length, tank.fill_depth, args.gravity)
    print("resonances (T/T1): " + ", ".join(f"{k} = {v:.4f}" for k, v in res.items()))
    print(f"critical depth ratio h/L = {critical_depth_ratio():.6f} (cubic coefficient m(sigma1) = 0; "
          "hard spring below, soft above)")
    return 0
