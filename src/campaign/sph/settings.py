"""Every numerics knob of the SPH solver in one frozen, validated dataclass.

``SPHSettings.preset("reference")`` is the reference study's delta-LES-SPH model (RK4, dynamic
density diffusion, Smagorinsky LES with van Driest damping, particle shifting with the
quasi-Lagrangian terms); ``preset("fast")`` is the cheap campaign model (a 2-stage symplectic
integrator, constant delta = 0.1, no LES, Verlet-list reuse). ``to_dict``/``from_dict`` give the
flat, JSON-able form the run records and the config validation use; unknown keys and bad values
raise :class:`campaign.errors.InputError` naming the key, the value and what is allowed.
Units: SI (m, s, kg); ratios are dimensionless. Constants and their sources:
docs/solver.md (section 10 lists every field).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, fields, replace

from campaign.errors import InputError
from campaign.sph.integrators import INTEGRATORS

__all__ = [
    "SPHSettings",
    "PRESETS",
    "DENSITY_DIFFUSION",
    "SHIFTING_LAWS",
    "SURFACE_SHIFTING",
    "VICINITY_SHIFTING",
    "LES_WALL_STRESS",
    "STARTUPS",
    "DT_LENGTHS",
    "PROBE_METHODS",
    "WALL_CROSSINGS",
    "BACKENDS",
    "INTEGRATORS",
]

DENSITY_DIFFUSION = {
    "none": "no density diffusion",
    "molteni": "Molteni-Colagrossi 2009: delta h c0 laplacian of rho (cheap, drifts from hydrostatics)",
    "antuono": "Antuono 2010 delta-SPH: renormalised-gradient corrected flux, constant delta",
    "les": "delta-LES-SPH: pairwise harmonic mean of (C_delta l)^2 |D| (space-time varying)",
}
"""Density diffusion variants (docs/solver.md 4.2)."""

SHIFTING_LAWS = {
    "none": "particles move with the fluid velocity",
    "sun2019": "Sun et al. 2019 shifting velocity with the free-surface projection (docs/solver.md 5)",
    "sun2019_balanced": "sun2019 less its mass-weighted mean over the freely shifted particles: shifting moves no mass net",
    "sun2019_flow": "sun2019 with U_max read from the flow at each evaluation, min(max|u|, velocity_scale): "
                    "the shift scales with the motion (Sun 2019's Ma; the delta+ code's variable_umax)",
}

SURFACE_SHIFTING = {
    "tangential": "the free-surface band keeps the tangential part of its shift (Sun 2019, docs/solver.md 5.2)",
    "none": "no shift in the free-surface band, so the top rows keep their stacking",
}
"""What shifting does to particles in the free-surface band."""

LES_WALL_STRAIN = {
    "no_slip": "the strain of nu_T sees the wall ghosts' no-slip velocity -u (the reference study)",
    "free_slip": "the strain of nu_T sees the ghosts' free-slip velocity: the unresolved wall shear stays out",
}
"""Which ghost velocity the Smagorinsky strain |D| reads at the walls (SPHSettings docstring says why)."""

LES_WALL_STRESS = {
    "ghost": "the wall ghost pairs' viscous stress carries mu + rho0 nu_T (the reference study)",
    "laminar": "the wall ghost pairs carry the laminar viscosity only: no eddy stress on the unresolved wall layer",
}
"""Whether the eddy viscosity acts across the wall (SPHSettings docstring says why, docs/solver.md 14)."""

VICINITY_SHIFTING = {
    "full": "no rule below the band: the rows under it are shifted in full (Sun 2019 as written, docs/solver.md 5.2)",
    "tangential": "interior particles within R of a free-surface particle keep the tangential part (Sun 2017)",
    "none": "interior particles within R of a free-surface particle are not shifted",
}
"""What shifting does to the vicinity of the free surface: interior particles within R of a
free-surface particle (docs/solver.md 5.2 measures the three rules)."""

STARTUPS = {
    "tank_rest": "fluid at rest in the tank frame at t = 0 (the scene's ramp, if any, smooths the start)",
    "lab_rest": "fluid at rest in the lab frame: relative velocity -x'(0) at t = 0",
}
"""Start-up choices; the scene's sway ramp (``ramp_periods``) applies on top of either."""

PROBE_METHODS = {
    "threshold": "highest y where the kernel-sum colour crosses probe_threshold (docs/solver.md 9)",
    "volume": "column volume sum V_j w1(x_p - x_j): the level of the volume continuity conserves (probes.py)",
}
"""How a probe reads the surface (sph.probes)."""

WALL_CROSSINGS = {
    "reflect": "a particle that drifts through a wall (at most dr/2 in one step) is mirrored back, "
               "swapping it with its ghost, and counted (diagnostic wall_reflections)",
    "stop": "any particle beyond a wall stops the run (particle outside the tank)",
}
"""What a particle crossing a mirror wall does (walls.reflect_crossings)."""

BACKENDS = {
    "cpu": "numba on the CPU cores (parallel sweeps, --threads)",
    "cuda": "numba-cuda on one NVIDIA GPU, the state kept on the device (needs the optional extra .[cuda] and a "
            "CUDA driver; docs/solver.md 15)",
}
"""Where the solver runs. The same equations and settings on either: the backend is left out of the
run's fingerprint (``FINGERPRINT_EXCLUDED``), so a campaign can mix CPU and GPU jobs and a checkpoint
of one resumes on the other."""

DT_LENGTHS = {
    "support": "time-step bounds written with the kernel support R = 2h (the reference study's form)",
    "smoothing": "time-step bounds written with the smoothing length h",
}


@dataclass(frozen=True)
class SPHSettings:
    """Numerics of one SPH run (the physics of the problem lives in :class:`campaign.scene.Scene`).

    resolution: N = fill depth / particle spacing dr (reference study: up to 200).
    smoothing_ratio: h / dr; the Wendland C2 support radius is R = 2h.
    density: reference density rho0 (kg/m^3); viscosity: kinematic nu (m^2/s).
    sound_speed: c0 (m/s); 0 picks c0 = sound_speed_factor * max(velocity_scale, sqrt(g h)).
    velocity_scale: a-priori maximum fluid speed U_max (m/s): c0 rule, shifting coefficient and clip.
    integrator: a key of INTEGRATORS. density_diffusion: a key of DENSITY_DIFFUSION, with
    ``delta`` (constant variants) and ``c_delta`` (dynamic variant); ``c_delta_cap`` > 0 caps the
    dynamic coefficient at c_delta_cap h c0 (0: no cap, the reference study's published law).
    The default cap 0.1 is the classical delta-SPH level (delta = 0.1). Why: nu_delta =
    (C_delta R)^2 |D| grows as R^2, so at campaign resolutions (N = 10-40) it reaches 5-20 times
    delta h c0 in motion; its stable time step C_d R^2 / nu_delta = C_d / (C_delta^2 |D|) does not
    shrink with R while the acoustic one does, and uncapped runs stopped on the dt floor
    (0.05 h/c0): A/L = 0.01, T/T1 = 0.55 at N = 20 (t = 4.6 s with no Verlet skin, 7.8 s with
    the Verlet integrator), the seed scene T/T1 = 1.044 at N = 20 with C_d = 0.031 (t = 4.8 s),
    A/L = 0.03, T/T1 = 0.867 at N = 10 (t = 1.5 s). At the reference study's N = 200 the
    uncapped nu_delta stays below the cap for |D| < 4 1/s, so the cap reproduces its balance
    between the dynamic and the acoustic scales; with it the diffusion bound (>= 2 h/c0 at
    C_d = 0.05) never undercuts the acoustic one (1.2 h/c0).
    les / smagorinsky / van_driest / van_driest_a: Smagorinsky sub-grid viscosity nu_T = (Cs l f_vD)^2 |D|.
    les_wall_strain: a key of LES_WALL_STRAIN. With "no_slip" a particle dr/2 from a wall sees the
    shear 2u/dr of its mirror ghost, so nu_T ~ (Cs R)^2 2u/dr and the wall stress rho nu_T 2u/dr ~
    2 rho (Cs R/dr)^2 u^2 (f_vD = 0.8-0.9 at y+ = 40-60): a drag that does not fall with dr, where
    the physical boundary layer (sqrt(2 nu/sigma1) = 0.6 mm) is unresolved at any campaign N
    (studies/mode_damping.py: mode 1's damping at a = 0.1 m is 0.019 at N = 10 and 20 with LES,
    0.013 and 0.011 with "free_slip", 0.005 and 0.009 without LES). "free_slip" computes |D| from the free-slip ghosts instead; the viscous term
    keeps the no-slip wall either way.
    les_wall_stress: a key of LES_WALL_STRESS. With "ghost" the pair of a particle and its no-slip
    ghost carries mu + rho0 nu_T, so the wall stress is rho (nu + nu_T) 2u/dr: at a campaign N the
    boundary layer (0.6 mm) is far below dr, y+ of the first row is 40-60, van Driest's damping
    stays near 1, and the energy budget (docs/solver.md 14) puts 68 % of mode 1's loss at a = 0.1 m
    (N = 20) in that wall eddy stress. "laminar" leaves nu_T out of the ghost pairs only: the
    fluid pairs keep the sub-grid model, the wall keeps the no-slip laminar stress.
    filter_length_ratio: LES filter length l in kernel supports R.
    artificial_viscosity: alpha of the Monaghan-type viscosity rho0 alpha h c0 (0: off).
    tensile_correction: Sun 2018 switch p_j - p_i where p_i < 0.
    shifting / shifting_rt / shifting_nt / shifting_clip: shifting law, its anti-clustering
    coefficient and exponent, and the clip of |du| in units of U_max. "sun2019_balanced" removes
    the net sum(m du) from the particles no free-surface rule touched (terms.shifting.balance):
    with fixed masses a net shift moves mass, and in still water it lifts the centre of mass.
    "sun2019_flow" reads U_max of C_sh and of the clip from the flow at each evaluation,
    min(max|u|, velocity_scale) (terms.shifting.flow_speed_ratio): Sun 2019's Ma = U_max / c0 is
    the flow's Mach number, and the a-priori 2 m/s overshifts quiet scenes by tens of times.
    quasi_lagrangian: keep the shifting (ALE) terms in continuity and momentum.
    mass_flux: let the particle masses carry the quasi-Lagrangian flux (delta-ALE-SPH, Antuono et
    al. 2021): dm_i/dt = V_i sum_j (rho_j du_j + rho_i du_i).grad_i W_ij V_j (kg/m/s), the share of
    the density rate that is the fluid's mass crossing the shifted particle's boundary, so the
    volume m/rho follows the particle's own motion and the mass stays where the fluid is. With fixed
    masses (False, Sun 2019) a shift carries its particle's mass with it: long runs lift the mass
    centre and gain energy (docs/stability.md). Needs quasi_lagrangian; no effect without shifting.
    free_surface_projection: apply the free-surface rule to the shifting (docs/solver.md 5.2), and
    surface_shifting: which rule (a key of SURFACE_SHIFTING) in the band lambda <= 0.75 or flagged.
    vicinity_shifting: a key of VICINITY_SHIFTING (with free_surface_projection). "none" (default)
    takes the dispersion error out (docs/solver.md 5.2): at T = 1.5 T1,
    A/L = 0.01 the first period -2.1 % -> -0.1 % at N = 10 and forced eta5 -8.5 % -> -2.5 %,
    -7.4 % -> -1.7 % at N = 20, -3.0 % -> -0.4 % at N = 40, against "full" (Sun 2019 as written).
    Without the vicinity's shift, contact-line particles drift through the side walls: the
    default wall_crossing "reflect" is what makes it usable.
    cfl_acoustic / cfl_force / cfl_viscous / cfl_diffusion with dt_length:
    dt = min(Ca l/c0, Cf sqrt(l/|a|), Cv l^2/nu, Cd l^2/nu_delta), nu the momentum diffusivity
    (nu + nu_T: the reference study's viscous bound) and nu_delta the density diffusivity
    (sph.timestep; Cd = 0.05 R^2 is half of RK4's stability limit for the SPH Laplacian, 0.102 R^2).
    neighbour_skin: Verlet skin in units of R (0: the cell lists are rebuilt at every evaluation).
    sort_interval: steps between re-sorting the particles in memory column by column (0: never),
    so that neighbours stay near in memory as the fluid mixes (a speed knob; the physics is the
    same up to the order of floating-point sums).
    startup: a key of STARTUPS. probe_method: a key of PROBE_METHODS. probe_threshold: colour
    level of the free surface and probe_step: vertical sampling step in units of dr (both for
    the threshold method only).
    wall_crossing: a key of WALL_CROSSINGS. "reflect" (default) mirrors a particle that has drifted
    through a wall back inside (walls.py says why the mirror wall lets it) and counts it; a particle
    thrown more than dr/2 beyond a wall in one step still stops the run.
    compressibility_margin: the run fails when 10 max(|u|, sqrt(p/rho0)) exceeds this times c0.
    min_dt_ratio: the run fails when the bound on dt falls below this times h / c0.
    backend: a key of BACKENDS: where the solver runs (the same physics; not in the fingerprint).
    """

    resolution: int = 40
    smoothing_ratio: float = 2.0
    density: float = 1000.0
    viscosity: float = 1.0e-6
    sound_speed: float = 0.0
    sound_speed_factor: float = 10.0
    velocity_scale: float = 2.0
    integrator: str = "rk4"
    density_diffusion: str = "les"
    delta: float = 0.1
    c_delta: float = 6.0
    c_delta_cap: float = 0.1
    les: bool = True
    smagorinsky: float = 0.18
    van_driest: bool = True
    van_driest_a: float = 26.0
    les_wall_strain: str = "no_slip"
    les_wall_stress: str = "ghost"
    filter_length_ratio: float = 1.0
    artificial_viscosity: float = 0.0
    tensile_correction: bool = False
    shifting: str = "sun2019"
    shifting_rt: float = 0.2
    shifting_nt: int = 4
    shifting_clip: float = 0.5
    quasi_lagrangian: bool = True
    mass_flux: bool = False
    free_surface_projection: bool = True
    surface_shifting: str = "tangential"
    vicinity_shifting: str = "none"
    cfl_acoustic: float = 0.6
    cfl_force: float = 0.3
    cfl_viscous: float = 0.031
    cfl_diffusion: float = 0.05
    dt_length: str = "support"
    neighbour_skin: float = 0.1
    sort_interval: int = 50
    startup: str = "tank_rest"
    probe_method: str = "volume"
    probe_threshold: float = 0.5
    probe_step: float = 0.25
    wall_crossing: str = "reflect"
    compressibility_margin: float = 1.5
    min_dt_ratio: float = 0.05
    backend: str = "cpu"

    FINGERPRINT_EXCLUDED = ("backend",)
    """Fields that never change the results (where the solver runs): a run's fingerprint
    (campaign.config.RunConfig.record) leaves them out at every value, so a run computed on a GPU has
    the id of the same run on the CPU, and either's checkpoint resumes on the other."""

    FINGERPRINT_NEUTRAL = {"mass_flux": False, "les_wall_strain": "no_slip", "les_wall_stress": "ghost"}
    """Fields added after run files existed, at the value that reproduces the solver before them: a
    run's fingerprint (campaign.config.RunConfig.record) leaves them out at that value, so the ids of
    the runs already computed stay valid; any other value enters the fingerprint like every field."""

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            kind = f.type
            if kind == "bool" and not isinstance(value, bool):
                raise InputError(f"sph.{f.name}", value, "must be true or false")
            if kind == "int" and (isinstance(value, bool) or not isinstance(value, int)):
                raise InputError(f"sph.{f.name}", value, "must be an integer")
            if kind == "float":
                if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
                    raise InputError(f"sph.{f.name}", value, "must be a finite number")
                object.__setattr__(self, f.name, float(value))
            if kind == "str" and not isinstance(value, str):
                raise InputError(f"sph.{f.name}", value, "must be a string")
        choices = {
            "integrator": INTEGRATORS,
            "density_diffusion": DENSITY_DIFFUSION,
            "shifting": SHIFTING_LAWS,
            "surface_shifting": SURFACE_SHIFTING,
            "vicinity_shifting": VICINITY_SHIFTING,
            "les_wall_strain": LES_WALL_STRAIN,
            "les_wall_stress": LES_WALL_STRESS,
            "startup": STARTUPS,
            "dt_length": DT_LENGTHS,
            "probe_method": PROBE_METHODS,
            "wall_crossing": WALL_CROSSINGS,
            "backend": BACKENDS,
        }
        for name, registry in choices.items():
            if getattr(self, name) not in registry:
                raise InputError(f"sph.{name}", getattr(self, name), f"one of {', '.join(sorted(registry))}")
        if self.mass_flux and not self.quasi_lagrangian:
            raise InputError("sph.mass_flux", True, "needs sph.quasi_lagrangian: true (the masses carry the "
                                                    "quasi-Lagrangian density flux)")
        ranges = {
            "resolution": (4, 2000, "an integer 4 ... 2000 (fill depth / dr)"),
            "smoothing_ratio": (1.0, 4.0, "1 <= h/dr <= 4"),
            "density": (1e-3, 1e5, "> 0 kg/m^3"),
            "viscosity": (0.0, 1.0, "0 <= nu <= 1 m^2/s"),
            "sound_speed": (0.0, 1e4, "0 (from the weakly compressible rule) or c0 > 0 m/s"),
            "sound_speed_factor": (1.0, 100.0, "1 ... 100"),
            "velocity_scale": (1e-3, 100.0, "> 0 m/s"),
            "delta": (0.0, 1.0, "0 <= delta <= 1"),
            "c_delta": (0.0, 100.0, "0 <= C_delta <= 100"),
            "c_delta_cap": (0.0, 100.0, "0 (no cap) ... 100, in units of h c0"),
            "smagorinsky": (0.0, 1.0, "0 <= Cs <= 1"),
            "van_driest_a": (1.0, 1000.0, "A+ > 0"),
            "filter_length_ratio": (0.1, 10.0, "0.1 ... 10 kernel supports"),
            "artificial_viscosity": (0.0, 1.0, "0 <= alpha <= 1"),
            "shifting_rt": (0.0, 10.0, "0 ... 10"),
            "shifting_nt": (1, 16, "an integer 1 ... 16"),
            "shifting_clip": (0.0, 10.0, "0 ... 10 (units of U_max)"),
            "cfl_acoustic": (1e-4, 10.0, "> 0"),
            "cfl_force": (1e-4, 10.0, "> 0"),
            "cfl_viscous": (1e-4, 10.0, "> 0"),
            "cfl_diffusion": (1e-4, 10.0, "> 0"),
            "neighbour_skin": (0.0, 1.0, "0 <= skin <= 1 (units of R)"),
            "sort_interval": (0, 1_000_000, "an integer 0 (never) ... 1000000 steps"),
            "probe_threshold": (0.05, 0.95, "0.05 ... 0.95"),
            "probe_step": (0.01, 1.0, "0.01 ... 1 (units of dr)"),
            "compressibility_margin": (1.0, 100.0, ">= 1"),
            "min_dt_ratio": (0.0, 1.0, "0 ... 1 (units of h/c0)"),
        }
        for name, (lo, hi, allowed) in ranges.items():
            value = getattr(self, name)
            if not lo <= value <= hi:
                raise InputError(f"sph.{name}", value, allowed)
        if 0.0 < self.sound_speed < 1e-3:
            raise InputError("sph.sound_speed", self.sound_speed, allowed="0 or c0 >= 1e-3 m/s")

    @classmethod
    def preset(cls, name: str, resolution: int = 40, **overrides) -> "SPHSettings":
        """Named preset ("reference" or "fast") at ``resolution``, with optional field overrides."""
        if name not in PRESETS:
            raise InputError("sph.preset", name, f"one of {', '.join(sorted(PRESETS))}")
        return cls.from_dict({**PRESETS[name], "resolution": resolution, **overrides})

    def to_dict(self) -> dict:
        """Flat dict of every field (str, int, float, bool), for run records."""
        return asdict(self)

    @classmethod
    def from_dict(cls, data: dict) -> "SPHSettings":
        """Settings from a (partial) dict; missing keys take the defaults, unknown keys raise."""
        if not isinstance(data, dict):
            raise InputError("sph", data, "must be a mapping of setting names to values")
        known = {f.name for f in fields(cls)}
        for key in data:
            if key not in known:
                raise InputError(f"sph.{key}", data[key], f"unknown setting; known: {', '.join(sorted(known))}")
        return cls(**data)

    def replace(self, **changes) -> "SPHSettings":
        """A copy with some fields changed (validated again)."""
        return replace(self, **changes)


PRESETS = {
    "reference": {},
    "fast": {
        "integrator": "verlet",
        "density_diffusion": "antuono",
        "les": False,
        "van_driest": False,
        "cfl_acoustic": 0.4,
    },
}
"""Named presets: field values that differ from the defaults (the defaults are the reference)."""
