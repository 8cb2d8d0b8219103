"""Validity criteria of each fidelity level, in the terms of docs/theory.md section 6.

A level is valid for a scene when every one of its criteria holds. Each criterion compares one
measure of ``campaign.fidelity.measures`` with one threshold of :class:`FidelityThresholds`;
the flags of ``campaign.theory.validity.point_flags`` (roof impact, beyond the weakly nonlinear
range, near T3 / 2 T2 / 3 T3, near T1 for linear, outside the secular range, band spread) are
reused as they are, so a theory table and the fidelity choice never disagree on them.

The common principle: a level is valid where the leading term it leaves out is estimated below
``wefd_tolerance`` of its answer.

- linear: the nonlinear terms of modes 1 to 3 (second order, and mode 3 at 3 sigma) relative
  to the linear eta at every probe
  that is not near a node of the linear response (linear eta >= ``node_fraction`` of its
  largest value over the probes; the centre probe, where linear eta is 0, is never such a
  probe) and the cubic ratio below ``wefd_tolerance``; the validity flags for linear (near T1,
  T3, 2 T2, 3 T3, roof, |beta1|/L).
- duffing: inside the secular range, the validity flags for duffing (with the spread of the two
  m evaluations as its band), one stable branch (inside a hysteresis loop the state depends on
  the history: a time integration decides), and the spring type settled: m(sigma) and m(sigma1)
  of the same sign, or a backbone shift below the damping ratio (near the critical depth).
- modal: the validity flags for modal with the best amplitude prediction (|beta1|/L <= 0.1,
  steepness k1 |beta1| <= ~0.3, no roof impact, not near T3 / 2 T2 / 3 T3), the Moiseev ordering
  (|beta2| / |beta1| below ``ordering_tolerance``), mode 3 weakly nonlinear (its second-order
  ratio below ``wefd_tolerance``), and near the critical depth (|h/L - h_c/L| below
  ``critical_depth_margin``) either |T/T1 - 1| >= ``form_agreement_distance`` (where the
  implicit and explicit forms agree, docs/theory.md 6) or a backbone shift below the damping ratio.
- sph: the predicted wave height 2 eta_max L spans at least ``min_particles_per_height``
  particle spacings dr = h / N (a wave smaller than that is noise for SPH).
"""

from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass, field, fields

from campaign.errors import InputError
from campaign.fidelity.measures import SceneMeasures
from campaign.theory.validity import DEFAULT_LIMITS, ValidityLimits, point_flags

__all__ = ["FidelityThresholds", "DEFAULT_THRESHOLDS", "Criterion", "level_criteria"]


@dataclass(frozen=True)
class FidelityThresholds:
    """Every threshold of the automatic choice (dimensionless unless stated); recorded with it."""

    validity: ValidityLimits = field(default_factory=lambda: DEFAULT_LIMITS)
    """The theory validity limits (|beta1|/L 0.1 and 0.3, 2% from resonances, secular range
    0.8-1.24, 5% band spread): campaign.theory.validity."""
    damping: float = 0.01
    """Modal damping ratio of the estimates (the modal run's default)."""
    wefd_tolerance: float = 0.05
    """Largest estimated relative WEFD error of a level's leading neglected term."""
    node_fraction: float = 0.25
    """Probes whose linear eta is below this fraction of the largest one are near a node of the
    linear response and do not enter the linear criterion (their relative error is large on a
    small answer: the wall probes near T/T1 = 0.6, the centre probe always)."""
    ordering_tolerance: float = 0.5
    """Largest |beta2| / |beta1| of the Moiseev ordering beta2 = O(beta1^2) << beta1."""
    critical_depth_margin: float = 0.02
    """|h/L - h_c/L| below which the depth counts as close to the critical depth 0.3368."""
    form_agreement_distance: float = 0.06
    """|T/T1 - 1| beyond which the two modal forms agree within ~1.2% at h/L = 0.35 (docs/theory.md 6)."""
    sph_resolution: int = 40
    """N = h/dr of the SPH level when the caller does not give one."""
    min_particles_per_height: float = 4.0
    """Fewest particle spacings across the predicted wave height 2 eta_max L for SPH."""
    les_reynolds: float = 1.0e4
    """Reynolds number U h / nu above which a breaking flow can be turbulent (LES advice)."""
    breaking_steepness: float = 0.3
    """Wave slope max(k1 |beta1|, k3 |beta3|) from which waves steepen towards breaking (docs/theory.md 6;
    LES advice)."""
    shifting_slope: float = 0.1
    """Wave slope max(k1 |beta1|, k3 |beta3|) below which particle shifting is advised off: the
    particles' paths stay closed and close to their start lattice, while every shifting law gains
    energy over a long record (docs/fidelity.md, the SPH-term advice)."""

    def __post_init__(self) -> None:
        if not isinstance(self.validity, ValidityLimits):
            raise InputError("fidelity.validity", self.validity, "must be a campaign.theory.validity.ValidityLimits")
        for f in fields(self):
            if f.name == "validity":
                continue
            value = getattr(self, f.name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) or value <= 0:
                raise InputError(f"fidelity.{f.name}", value, "must be a finite number > 0")
        if not (isinstance(self.sph_resolution, int) and 4 <= self.sph_resolution <= 2000):
            raise InputError("fidelity.sph_resolution", self.sph_resolution, "must be an integer 4 ... 2000")
        if self.damping >= 1:
            raise InputError("fidelity.damping", self.damping, "must be a damping ratio 0 < xi < 1")

    def to_dict(self) -> dict:
        return asdict(self)

    @classmethod
    def from_dict(cls, data: dict) -> "FidelityThresholds":
        """Thresholds from a partial mapping (``validity`` a mapping of ValidityLimits fields)."""
        known = {f.name for f in fields(cls)}
        for key in data:
            if key not in known:
                raise InputError(f"fidelity.{key}", data[key], f"unknown threshold; known: {', '.join(sorted(known))}")
        values = dict(data)
        if isinstance(values.get("validity"), dict):
            v = values["validity"]
            if "secular_range" in v:
                v = {**v, "secular_range": tuple(v["secular_range"])}
            try:
                values["validity"] = ValidityLimits(**v)
            except TypeError as exc:
                raise InputError("fidelity.validity", v, f"fields of ValidityLimits ({exc})") from None
        return cls(**values)

    def to_attrs(self) -> dict[str, str]:
        return {"fidelity_thresholds": json.dumps(self.to_dict(), sort_keys=True)}


DEFAULT_THRESHOLDS = FidelityThresholds()


@dataclass(frozen=True)
class Criterion:
    """One test of one level: ``name``, the measured ``value``, the ``limit`` it is compared with,
    whether it ``held`` and a one-line ``text`` (value, comparison, meaning)."""

    name: str
    value: float
    limit: float
    held: bool
    text: str

    def to_dict(self) -> dict:
        return {"name": self.name, "value": _json_number(self.value), "limit": _json_number(self.limit),
                "held": self.held, "text": self.text}


def _json_number(x: float):
    return x if math.isfinite(x) else str(x)


def _le(name: str, value: float, limit: float, what: str) -> Criterion:
    held = bool(value <= limit)  # NaN fails
    return Criterion(name, float(value), float(limit), held, f"{what} = {value:.4g} {'<=' if held else '>'} {limit:.4g}")


def _ge(name: str, value: float, limit: float, what: str) -> Criterion:
    held = bool(value >= limit)
    return Criterion(name, float(value), float(limit), held, f"{what} = {value:.4g} {'>=' if held else '<'} {limit:.4g}")


def _flag_criteria(model: str, m: SceneMeasures, th: FidelityThresholds, eta, beta1: float,
                   spread: float | None = None) -> list[Criterion]:
    """The validity flags of ``point_flags`` for ``model`` as criteria with their values."""
    lim = th.validity
    flags = set(point_flags(model, m.period_ratio, eta, beta1, m.freeboard,
                            {k: v for k, v in m.resonances.items() if k != "T1"}, lim, spread).split(";"))
    eta_top = float(max(eta)) if len(eta) else math.nan
    out = [
        Criterion("roof_impact", eta_top, m.freeboard, "roof_impact" not in flags,
                  f"eta_max = {eta_top:.4g} {'<=' if 'roof_impact' not in flags else '>'} freeboard (H_t - h)/L = {m.freeboard:.4g}"),
        Criterion("weakly_nonlinear", beta1, lim.weakly_nonlinear_beta1, "beyond_weakly_nonlinear" not in flags,
                  f"|beta1|/L = {beta1:.4g} (steepness k1|beta1| = {math.pi * beta1:.3g}) "
                  f"{'<=' if 'beyond_weakly_nonlinear' not in flags else '>'} {lim.weakly_nonlinear_beta1:g}"),
    ]
    names = ["T3", "2T2", "3T3"] + (["T1"] if model == "linear" else [])
    for name in names:
        d = m.resonance_distance[name]
        held = f"near_{name}" not in flags
        out.append(Criterion(f"far_from_{name}", d, lim.resonance_tolerance, held,
                             f"|T/T1 - {name}/T1| / ({name}/T1) = {d:.4g} {'>' if held else '<='} {lim.resonance_tolerance:g}"))
    if model == "duffing":
        lo, hi = lim.secular_range
        held = "outside_secular_range" not in flags
        out.insert(0, Criterion("secular_range", m.period_ratio, hi, held,
                                f"T/T1 = {m.period_ratio:.4g} {'inside' if held else 'outside'} [{lo:g}, {hi:g}]"))
        if spread is not None:
            out.append(Criterion("m_evaluation_spread", spread, lim.spread_tolerance, "band_spread" not in flags,
                                 f"eta_max spread between m(sigma) and m(sigma1) = {spread:.4g} "
                                 f"{'<=' if 'band_spread' not in flags else '>'} {lim.spread_tolerance:g}"))
    if "not_finite" in flags:
        out.append(Criterion("finite", math.nan, math.nan, False, "the prediction is not finite"))
    return out


def _spring_type(m: SceneMeasures, th: FidelityThresholds) -> Criterion:
    same = m.m_forcing * m.m_natural > 0
    weak = m.frequency_shift <= m.damping
    held = bool(same or weak)
    return Criterion(
        "critical_depth", m.critical_distance, th.critical_depth_margin, held,
        f"h/L - h_c/L = {m.critical_distance:.4g}; m/sigma1^2 = {m.m_forcing:.3g} (forcing), {m.m_natural:.3g} (natural): "
        f"{'same sign' if same else 'opposite signs'}; backbone shift {m.frequency_shift:.3g} "
        f"{'<=' if weak else '>'} damping {m.damping:g}",
    )


def _second_order_error(m: SceneMeasures, th: FidelityThresholds) -> float:
    """Largest second-order amplitude / linear eta over the probes away from nodes."""
    eta = [e for e in m.linear_eta if math.isfinite(e)]
    top = max(eta) if eta else math.nan
    if not (math.isfinite(top) and top > 0):
        return math.inf
    return max(m.second_order_amplitude / e for e in eta if e >= th.node_fraction * top)


def _linear(m: SceneMeasures, th: FidelityThresholds) -> list[Criterion]:
    tol = th.wefd_tolerance
    return [
        _le("second_order", _second_order_error(m, th), tol, "nonlinear terms (modes 1-3) / linear eta"),
        _le("cubic", m.cubic_ratio, tol, "cubic ratio |m| a^2 / |sigma1^2 - sigma^2|"),
        *_flag_criteria("linear", m, th, m.linear_eta, m.linear_beta1),
    ]


def _duffing(m: SceneMeasures, th: FidelityThresholds) -> list[Criterion]:
    if not m.in_secular_range:
        return _flag_criteria("duffing", m, th, m.linear_eta, m.linear_beta1)
    spread = None if math.isnan(m.duffing_spread) else m.duffing_spread
    out = _flag_criteria("duffing", m, th, m.duffing_eta, m.duffing_beta1, spread)
    out.append(Criterion("single_branch", float(m.stable_branches), 1.0, m.stable_branches == 1,
                         f"{m.stable_branches} stable secular branch(es); exactly 1 needed "
                         "(2: hysteresis, the history decides)"))
    out.append(_spring_type(m, th))
    return out


def _modal(m: SceneMeasures, th: FidelityThresholds) -> list[Criterion]:
    eta = m.duffing_eta if m.stable_branches else m.linear_eta
    out = _flag_criteria("modal", m, th, eta, m.beta1)
    ordering = m.second_order_ratio * (m.beta1 / m.linear_beta1 if m.linear_beta1 > 0 else 1.0)
    out.append(_le("moiseev_ordering", ordering, th.ordering_tolerance, "|beta2|/|beta1| = |a|(|h0|+|h2|)"))
    out.append(_le("mode3_second_order", m.mode3_second_order, th.wefd_tolerance, "mode-3 second-order ratio"))
    near_critical = abs(m.critical_distance) < th.critical_depth_margin
    off_peak = m.resonance_distance["T1"] >= th.form_agreement_distance
    weak = m.frequency_shift <= m.damping
    held = bool(not near_critical or off_peak or weak)
    out.append(Criterion(
        "critical_depth", abs(m.critical_distance), th.critical_depth_margin, held,
        f"|h/L - h_c/L| = {abs(m.critical_distance):.4g} {'<' if near_critical else '>='} {th.critical_depth_margin:g}; "
        f"|T/T1 - 1| = {m.resonance_distance['T1']:.4g} {'>=' if off_peak else '<'} {th.form_agreement_distance:g}; "
        f"backbone shift {m.frequency_shift:.3g} {'<=' if weak else '>'} damping {m.damping:g}",
    ))
    return out


def _sph(m: SceneMeasures, th: FidelityThresholds, resolution: int) -> list[Criterion]:
    dr = m.depth_ratio / resolution  # in units of L
    height = 2.0 * m.eta_max / dr if math.isfinite(m.eta_max) else math.inf
    return [_ge("wave_resolved", height, th.min_particles_per_height,
                f"wave height 2 eta_max L / dr at N = {resolution}")]


def level_criteria(name: str, m: SceneMeasures, th: FidelityThresholds = DEFAULT_THRESHOLDS,
                   resolution: int | None = None) -> list[Criterion]:
    """The criteria of level ``name`` for the scene measured by ``m`` (all evaluated, in order)."""
    if name == "linear":
        return _linear(m, th)
    if name == "duffing":
        return _duffing(m, th)
    if name == "modal":
        return _modal(m, th)
    if name == "sph":
        return _sph(m, th, resolution or th.sph_resolution)
    raise InputError("fidelity", name, "must be one of linear, duffing, modal, sph")
