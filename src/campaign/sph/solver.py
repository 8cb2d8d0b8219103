"""The SPH run: initial lattice, time loop, probes, diagnostics, failure checks, save/restore.

``Simulation(scene, settings, output_interval)`` builds the hydrostatic lattice and ``advance``
steps it to a given time; probes are sampled every ``output_interval`` s from t = 0 (the step is
shortened to land on each sample time, so samples do not depend on dt). ``get_state`` returns
everything needed to continue bit for bit (``Simulation.from_state``); results do not depend on
the number of threads (every sweep writes per particle, no parallel reductions). No file I/O here.
Any failure raises campaign.errors.SolverDivergence; the series up to the failure stay readable.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Callable

import numpy as np

from campaign.errors import InputError, SolverDivergence
from campaign.scene import Scene
from campaign.sph.budget import BUDGET_TERMS, N_RAW, named_powers, raw_power
from campaign.sph.checks import REASONS, scan_state
from campaign.sph.integrators import INTEGRATORS
from campaign.sph.kernels import LINE_KERNEL_TABLE
from campaign.sph.model import Model
from campaign.sph.neighbours import NeighbourLists, strip_order
from campaign.sph.probes import column_heights, surface_heights
from campaign.sph.rates import Rates
from campaign.sph.settings import SPHSettings
from campaign.sph.state import ParticleState, lattice
from campaign.sph.sweeps import MODE_ALL, S_MF, evaluate
from campaign.sph.terms.forcing import BodyForce
from campaign.sph.timestep import TimeStepBound, time_step_bound
from campaign.sph.walls import REFLECT_DEPTH, fill_extended, reflect_crossings

__all__ = ["Simulation", "simulate", "SPHResult"]

log = logging.getLogger(__name__)

STATE_FORMAT = 1
PROGRESS_EVERY = 20
"""Steps between two progress callbacks."""

DIAGNOSTICS = (
    "time", "dt", "dt_acoustic", "dt_force", "dt_viscous", "dt_diffusion", "max_density_deviation", "max_speed",
    "kinetic_energy", "potential_energy", "compressible_energy", "frame_work", "volume",
    "mass_ratio_min", "mass_ratio_max", "free_surface_particles", "ghost_particles",
    "neighbours_per_particle", "evaluations", "neighbour_builds", "wall_reflections",
) + tuple(f"energy_{name}" for name in BUDGET_TERMS)
"""Keys of ``Simulation.diagnostics()``, sampled with the probes. Energies in J per metre of
breadth, tank frame: kinetic sum m u^2/2, potential sum m g y, compressible
sum m c0^2 (ln(rho/rho0) + rho0/rho - 1), and the work of the frame force int sum m u_x f_x dt
(midpoint rule per step); E_k + E_p + E_c - W_frame then shows the numerical dissipation.
``mass_ratio_min`` / ``mass_ratio_max``: the smallest and largest m_i(t) / m_i(0) over the fluid
(1 with fixed masses; settings.mass_flux lets them drift apart).
``wall_reflections``: particles mirrored back through a wall since t = 0 (settings.wall_crossing).
``energy_<term>``: the energy budget (sph.budget), each term's work on the fluid since t = 0 (J/m,
the integrator's quadrature of its stages; NaN without the budget), so that
E(t) - E(0) = sum of the energy_* terms + a remainder (docs/solver.md 14)."""


class _System:
    """Right-hand side and step choice of one run (what the integrators call)."""

    def __init__(self, sim: "Simulation"):
        self.sim = sim
        m = sim.model
        self.nlist = NeighbourLists(m.length, m.height, m.support, sim.settings.neighbour_skin * m.support)
        self.evaluations = 0
        self.cap = math.inf
        self.bound: TimeStepBound | None = None
        self.last_rates: Rates | None = None

    def rates(self, state, t: float, mode: int = MODE_ALL) -> Rates:
        x, y, u, v, rho = state
        self.nlist.update(x, y)
        fx, fy = self.sim.force(t)
        out = Rates.empty(x.size, self.sim.energy_budget)
        nl = self.nlist
        m = self.sim.model
        evaluate(x, y, u, v, rho, self.sim.mass, nl.parent, nl.mx, nl.my, nl.start, nl.nbr, fx, fy, m.prm, m.sw, mode,
                 out.dx, out.dy, out.du, out.dv, out.drho, out.lam, out.surface, out.acc2, out.numax, out.nudmax, out.dm,
                 out.tu, out.tv, out.trho)
        self.evaluations += 1
        self.last_rates = out
        return out

    def power(self, rates: Rates, u, v, rho, t: float, momentum: bool = True, continuity: bool = True) -> np.ndarray:
        """Raw energy-budget power vector (W/m, sph.budget.raw_power) of ``rates`` paired with the
        velocities ``u, v`` and densities ``rho`` the integrator's quadrature asks for, at time ``t``."""
        sim = self.sim
        return raw_power(rates, sim.mass, u, v, rho, sim.model.sound_speed, sim.settings.density, sim.scene.gravity,
                         sim.force(t)[0], momentum, continuity)

    def choose_dt(self, rates: Rates, state) -> float:
        speed = math.sqrt(float(np.max(state[2] ** 2 + state[3] ** 2)))
        return self.dt_from(speed, math.sqrt(float(rates.acc2.max())), float(rates.numax.max()),
                            float(rates.nudmax.max()), lambda: int(np.argmax(rates.acc2)))

    def dt_from(self, speed: float, acceleration: float, viscosity: float, diffusivity: float,
                particle: Callable[[], int]) -> float:
        """The step (s) from the largest speed (m/s), acceleration (m/s^2), momentum and density
        diffusivities (m^2/s) of the state and rates at the start of the step, shortened to land
        on the next sample (``cap``); ``particle()`` names the particle of a time-step failure.
        (The CUDA backend reduces the maxima on the device and calls this too.)"""
        s = self.sim.settings
        m = self.sim.model
        bound = time_step_bound(m.dt_length, m.sound_speed, speed, acceleration, viscosity, diffusivity,
                                s.cfl_acoustic, s.cfl_force, s.cfl_viscous, s.cfl_diffusion)
        self.bound = bound
        dt = bound.dt
        floor = s.min_dt_ratio * m.h / m.sound_speed
        if not math.isfinite(dt) or dt < floor:
            i = particle()
            raise SolverDivergence(f"time step {dt:.3g} s below {s.min_dt_ratio} h/c0 = {floor:.3g} s "
                                   f"(limited by the {bound.limiting} bound)", self.sim.time, self.sim.steps, i)
        cap = self.cap
        if dt >= cap:
            return cap
        if dt > 0.5 * cap:
            return 0.5 * cap
        return dt


class Simulation:
    """One SPH run of ``scene`` with ``settings``, probes sampled every ``output_interval`` s.

    Keyword-only extras: ``tank_acceleration(t)`` (m/s^2) replaces the scene's sway acceleration
    (steady lateral acceleration checks); ``initial_elevation(x)`` (m) perturbs the initial still
    surface (standing-wave checks); ``energy_budget`` (default True) records the term-resolved
    energy budget (sph.budget; benchmarks/energy_budget.py measures its cost).

    With ``settings.backend == "cuda"`` the particles live on the GPU (sph.cuda.backend.DeviceRun:
    ``step`` runs there, the host arrays are refreshed only when read, docs/solver.md 15) and
    ``device`` is the GPU's name ("cpu" otherwise); the public methods behave the same.
    """

    def __init__(self, scene: Scene, settings: SPHSettings, output_interval: float, *,
                 tank_acceleration: Callable[[float], float] | None = None,
                 initial_elevation: Callable[[np.ndarray], np.ndarray] | None = None,
                 energy_budget: bool = True):
        if not (isinstance(output_interval, (int, float)) and math.isfinite(output_interval) and output_interval > 0):
            raise InputError("output_interval", output_interval, "must be a finite number of seconds > 0")
        if not isinstance(settings, SPHSettings):
            raise InputError("settings", settings, "must be a campaign.sph.SPHSettings")
        self.scene = scene
        self.settings = settings
        self.output_interval = float(output_interval)
        self.energy_budget = bool(energy_budget)
        self.model = Model.build(scene, settings)
        self.force = BodyForce(scene, tank_acceleration)
        velocity = -float(scene.sway.velocity(0.0, scene.tank.length)) if settings.startup == "lab_rest" else 0.0
        st = lattice(self.model, settings.density, initial_elevation, velocity)
        self.mass = st.mass
        self._initial_mass = st.mass.copy()  # lattice order: the particle at memory slot k is _ids[k]
        self._mass_flux = bool(self.model.sw[S_MF])
        self._state = (st.x, st.y, st.u, st.v, st.rho)
        self._ids = np.arange(st.x.size)  # lattice index of the particle now at each memory slot
        self.time = 0.0
        self.steps = 0
        self._n_out = 0
        self._series_t: list[float] = []
        self._series_eta: list[np.ndarray] = []
        self._diag: dict[str, list] = {k: [] for k in DIAGNOSTICS}
        self._system = _System(self)
        self.integrator = INTEGRATORS[settings.integrator]()
        self._last_dt = 0.0
        self._work = 0.0
        self._budget = np.zeros(N_RAW) if self.energy_budget else np.full(N_RAW, math.nan)
        self._budget_mass_flux = 0.0 if self.energy_budget else math.nan
        self._reflections = 0
        self._flipped = np.zeros(st.x.size, np.int8)
        self._device = None
        self.device = "cpu"
        if settings.backend == "cuda":  # numba.cuda is imported only here (campaign.sph.cuda)
            from campaign.sph.cuda.backend import DeviceRun

            self._device = DeviceRun(self)
            self.device = self._device.device
        self._sample()

    # ----------------------------------------------------------------- public API
    @property
    def n_fluid(self) -> int:
        return int(self.mass.size)

    @property
    def n_ghosts(self) -> int:
        self._sync()
        nl = self._system.nlist
        return nl.n_ghosts if nl.x_built is not None else 0

    @property
    def evaluations(self) -> int:
        """Right-hand-side evaluations since t = 0 (restored with the state)."""
        return self._system.evaluations

    def advance(self, t_end: float, progress: Callable[["Simulation"], None] | None = None) -> None:
        """Step until ``time == t_end`` (s), sampling the probes on the output grid on the way."""
        if not (math.isfinite(t_end)):
            raise InputError("t_end", t_end, "must be a finite time in s")
        self._check()
        while self.time < t_end - 1e-12 * max(1.0, t_end):
            self.step(t_end)
            if progress is not None and self.steps % PROGRESS_EVERY == 0:
                progress(self)
        self._sync()  # the CUDA backend judges the last step's checks here
        if progress is not None:
            progress(self)

    def step(self, t_limit: float = math.inf) -> float:
        """One time step (not beyond ``t_limit`` s nor the next sample time); returns dt (s)."""
        if self._device is not None:
            return self._device.step(self, t_limit)
        interval = self.settings.sort_interval
        if interval and self.steps % interval == 0:
            self._sort_in_memory()
        next_out = (self._n_out + 1) * self.output_interval
        target = min(next_out, t_limit)
        self._system.cap = target - self.time
        u_old = self._state[2]
        new, dt, _, mass_rate, energy = self.integrator.step(self._system, self._state, self.time)
        fx, _ = self.force(self.time + 0.5 * dt)
        # np.sum, not np.dot: a BLAS dot of a long vector starts OpenBLAS's own threads, whose
        # busy-waiting took the second core from numba's threads (N = 80 on two threads: 1.32x one
        # thread with np.dot, 1.85x without; benchmarks/sph_throughput.py)
        self._work += dt * fx * float(np.sum(self.mass * (0.5 * (u_old + new[2]))))
        if self.energy_budget:
            # a step without term arrays (continued from a checkpoint written without the budget)
            # leaves the budget unknown from there on: NaN, not a silently missing step
            self._budget = self._budget + energy if energy is not None else np.full(N_RAW, math.nan)
        if self._mass_flux:
            # the stages saw the step's start masses: within a step a mass changes by a fraction of
            # order |du| dt / dr (at most ~1e-5 per step in the linear scene at N = 10), so the
            # stages need not follow it (forced-300s-mass-flux: energy budget +0.130 with stages
            # that see their masses, +0.134 without, +0.137 at half the time step; docs/stability.md)
            if self.energy_budget:
                self._budget_mass_flux += dt * self._mass_energy_rate(new, mass_rate)
            self.mass = self.mass + dt * mass_rate
        if self.settings.wall_crossing == "reflect":
            self._reflect(new)
        landed = dt == self._system.cap
        self._state = new
        self.time = target if landed else self.time + dt
        self.steps += 1
        self._last_dt = dt
        self._check()
        if landed and target == next_out:
            self._n_out += 1
            self._sample()
        return dt

    def series(self) -> tuple[np.ndarray, np.ndarray]:
        """(time (nt,) in s, eta (n_probes, nt)) sampled every output_interval from t = 0."""
        t = np.array(self._series_t)
        eta = np.array(self._series_eta).T.reshape(len(self.scene.probes), len(t))
        return t, eta

    def diagnostics(self) -> dict[str, np.ndarray]:
        """Run diagnostics on the probe time axis (``time``): see DIAGNOSTICS for the keys."""
        return {k: np.array(v) for k, v in self._diag.items()}

    def particles(self) -> dict[str, np.ndarray]:
        """Fluid particles now, in lattice order (particle k is the k-th of the initial lattice,
        whatever memory order the solver keeps): x, y (m), u, v (m/s, tank frame), p (Pa),
        rho (kg/m^3), mass (kg/m)."""
        self._sync()
        x, y, u, v, rho = (self._in_lattice_order(a) for a in self._state)
        c2 = self.model.sound_speed**2
        return {"x": x, "y": y, "u": u, "v": v, "p": c2 * (rho - self.settings.density), "rho": rho,
                "mass": self._in_lattice_order(self.mass)}

    def particles_outside(self) -> int:
        """Fluid particles now outside the tank [0, L] x [0, H] (the solver stops on any, so a
        running simulation has none; a stability check counts them anyway)."""
        self._sync()
        x, y = self._state[0], self._state[1]
        m = self.model
        return int(np.count_nonzero((x < 0.0) | (x > m.length) | (y < 0.0) | (y > m.height)))

    def restart_clock(self) -> None:
        """Make the current state the start of a new run (a run continued from this one's end,
        docs/theory.md 3.6): time, steps, the probe series, the diagnostics, the frame work and the
        wall reflections start again from 0, with a first sample of this state at t = 0 s. The
        particles, their masses and the integrator's carried rates are kept."""
        self.time = 0.0
        self.steps = 0
        self._n_out = 0
        self._series_t = []
        self._series_eta = []
        self._diag = {k: [] for k in DIAGNOSTICS}
        self._sync()
        self._work = 0.0
        if self.energy_budget:
            self._budget = np.zeros(N_RAW)
            self._budget_mass_flux = 0.0
        self._reflections = 0
        if self._device is not None:
            self._device.push(self)
        self._sample()

    def get_state(self) -> dict:
        """Everything needed to continue bit for bit (arrays, floats and ints only)."""
        self._sync()
        x, y, u, v, rho = self._state
        nl = self._system.nlist
        t, eta = self.series()
        state = {
            "format": STATE_FORMAT, "time": self.time, "steps": self.steps, "n_out": self._n_out,
            "last_dt": self._last_dt, "frame_work": self._work, "wall_reflections": self._reflections,
            "budget_raw": self._budget.copy(), "budget_mass_flux": self._budget_mass_flux,
            "evaluations": self._system.evaluations, "neighbour_builds": nl.builds,
            "x": x.copy(), "y": y.copy(), "u": u.copy(), "v": v.copy(), "rho": rho.copy(), "mass": self.mass.copy(),
            "ids": self._ids.copy(),
            "series_time": t, "series_eta": eta,
            "x_built": (nl.x_built if nl.x_built is not None else np.empty(0)).copy(),
            "y_built": (nl.y_built if nl.y_built is not None else np.empty(0)).copy(),
        }
        for k, vals in self._diag.items():
            state[f"diag_{k}"] = np.array(vals)
        state.update(self.integrator.extra_state())
        return state

    @classmethod
    def from_state(cls, scene: Scene, settings: SPHSettings, output_interval: float, state: dict, **kwargs) -> "Simulation":
        """A Simulation continuing ``state`` (from get_state of a run with the same inputs)."""
        sim = cls(scene, settings, output_interval, **kwargs)
        if state.get("format") != STATE_FORMAT or np.asarray(state["x"]).size != sim.n_fluid:
            raise InputError("state", "(sph state)", f"a get_state() dict of format {STATE_FORMAT} with "
                             f"{sim.n_fluid} particles (same scene and resolution)")
        sim._state = tuple(np.array(state[k], dtype=float, copy=True) for k in ("x", "y", "u", "v", "rho"))
        sim.mass = np.array(state["mass"], dtype=float, copy=True)
        sim._ids = np.array(state.get("ids", np.arange(sim.n_fluid)), dtype=np.int64, copy=True)
        sim.time = float(state["time"])
        sim.steps = int(state["steps"])
        sim._n_out = int(state["n_out"])
        sim._last_dt = float(state["last_dt"])
        sim._work = float(state["frame_work"])
        if sim.energy_budget:  # a checkpoint from before the budget existed: unknown from here on
            sim._budget = np.array(state.get("budget_raw", np.full(N_RAW, math.nan)), dtype=float, copy=True)
            sim._budget_mass_flux = float(state.get("budget_mass_flux", math.nan))
        sim._reflections = int(state["wall_reflections"])
        eta = np.asarray(state["series_eta"])
        sim._series_t = [float(v) for v in state["series_time"]]
        sim._series_eta = [eta[:, k].copy() for k in range(eta.shape[1])]
        samples = len(np.asarray(state["diag_time"]))
        # a checkpoint written before a diagnostic existed has none of its samples: NaN (not measured)
        sim._diag = {k: list(np.asarray(state[f"diag_{k}"])) if f"diag_{k}" in state else [math.nan] * samples
                     for k in DIAGNOSTICS}
        if np.asarray(state["x_built"]).size:
            sim._system.nlist.rebuild(np.array(state["x_built"], dtype=float), np.array(state["y_built"], dtype=float))
        sim._system.evaluations = int(state["evaluations"])
        sim._system.nlist.builds = int(state["neighbour_builds"])
        sim.integrator.restore(state)
        if sim._device is not None:
            sim._device.push(sim)
        return sim

    # ----------------------------------------------------------------- internals
    def _mass_energy_rate(self, state, mass_rate: np.ndarray) -> float:
        """Power (W/m) of the masses' change (sph mass_flux): sum dm/dt (|u|^2/2 + g y + e(rho))."""
        _, y, u, v, rho = state
        rho0 = self.settings.density
        e = self.model.sound_speed**2 * (np.log(rho / rho0) + rho0 / rho - 1.0)
        return float(np.sum(mass_rate * (0.5 * (u * u + v * v) + self.scene.gravity * y + e)))  # no BLAS threads

    def _reflect(self, state) -> None:
        """Mirror the particles that drifted through a wall back inside (walls.reflect_crossings),
        with the rates the integrator carries over."""
        x, y, u, v, _ = state
        m = self.model
        count = reflect_crossings(x, y, u, v, m.length, m.height, REFLECT_DEPTH * m.dr, self._flipped)
        if count:
            self._reflections += count
            self.integrator.mirror(self._flipped)

    def _in_lattice_order(self, values: np.ndarray) -> np.ndarray:
        """A copy of per-particle ``values`` (memory order) in lattice order."""
        out = np.empty_like(values)
        out[self._ids] = values
        return out

    def _sort_in_memory(self) -> None:
        """Reorder the particles in memory column by column (``sort_interval``, neighbours.strip_order)."""
        order = strip_order(self._state[0], self._state[1], self.model.dr)
        if not np.array_equal(order, np.arange(order.size)):
            self._permute(order)

    def reorder(self, order: np.ndarray) -> None:
        """Put the particles in memory order ``order`` (a permutation of 0 ... n_fluid - 1): state,
        masses, lattice ids, the rates the integrator carries; then rebuild the neighbour lists.
        The physics is the same; results change only by the order of the sums (round-off)."""
        order = np.asarray(order, dtype=np.int64)
        if order.shape != (self.n_fluid,) or not np.array_equal(np.sort(order), np.arange(self.n_fluid)):
            raise InputError("order", f"(array of {order.size})", f"a permutation of 0 ... {self.n_fluid - 1}")
        self._sync()
        self._permute(order)
        if self._device is not None:
            self._device.push(self)

    def _permute(self, order: np.ndarray) -> None:
        """``reorder`` without the check (the column sort's order is a permutation by construction)."""
        self._state = tuple(a[order] for a in self._state)
        self.mass = self.mass[order]
        self._ids = self._ids[order]
        self.integrator.permute(order)
        if self._system.last_rates is not None:
            self._system.last_rates = self._system.last_rates.permuted(order)
        self._system.nlist.rebuild(self._state[0], self._state[1])

    def _extended(self):
        """Fluid-then-ghost positions and volumes at the current time, and the neighbour lists (for
        the probes)."""
        self._sync()
        x, y, u, v, rho = self._state
        nl = self._system.nlist
        nl.update(x, y)
        nt = x.size + nl.n_ghosts
        arrays = [np.empty(nt) for _ in range(9)]
        fx, fy = self.force(self.time)
        m = self.model
        fill_extended(x, y, u, v, rho, self.mass, nl.parent, nl.mx, nl.my, m.length, m.height, fx, fy,
                      m.sound_speed, self.settings.density, *arrays)
        return arrays[0], arrays[1], arrays[8], nl

    def _probe_heights(self, method: str | None = None) -> np.ndarray:
        """Surface height (m) at each probe by ``method`` (a key of PROBE_METHODS; default the
        settings' probe_method, sph.probes)."""
        X, Y, VOL, nl = self._extended()
        m = self.model
        if (method or self.settings.probe_method) == "volume":
            n = self.n_fluid
            side = (nl.mx != 0) & (nl.my == 0)  # side-wall mirrors only, with their parents' volumes
            xs = np.concatenate((X[:n], X[n:][side]))
            vs = np.concatenate((VOL[:n], VOL[:n][nl.parent[side]]))
            return column_heights(self.scene.probe_positions, xs, vs, m.h, LINE_KERNEL_TABLE)
        return surface_heights(self.scene.probe_positions, X, Y, VOL, m.h, self.settings.probe_threshold,
                               self.settings.probe_step * m.dr, 1e-6 * m.dr)

    def _state_diagnostics(self) -> dict:
        """The diagnostics of the particles now (DIAGNOSTICS: density, speed, energies, volume,
        mass ratios, free-surface count; the CUDA backend reduces the same on the device)."""
        m = self.model
        x, y, u, v, rho = self._state
        rho0 = self.settings.density
        r = self._system.last_rates
        mass_ratio = self.mass / self._initial_mass[self._ids]
        return {
            "max_density_deviation": float(np.max(np.abs(rho / rho0 - 1.0))),
            "max_speed": float(np.sqrt(np.max(u * u + v * v))),
            "kinetic_energy": float(0.5 * np.sum(self.mass * (u * u + v * v))),
            "potential_energy": float(self.scene.gravity * np.sum(self.mass * y)),
            "compressible_energy": float(m.sound_speed**2 * np.sum(self.mass * (np.log(rho / rho0) + rho0 / rho - 1.0))),
            "volume": float(np.sum(self.mass / rho)),
            "mass_ratio_min": float(np.min(mass_ratio)), "mass_ratio_max": float(np.max(mass_ratio)),
            "free_surface_particles": int(r.surface.sum()) if r is not None else -1,
        }

    def _sample(self) -> None:
        m = self.model
        if self._device is not None and self.settings.probe_method == "volume":
            ys, state = self._device.sample(self)  # on the device: only the sample comes back
        else:
            ys = self._probe_heights()
            state = self._state_diagnostics()
        self._series_t.append(self.time)
        self._series_eta.append((ys - m.fill_depth) / m.length)
        b = self._system.bound
        nl = self._system.nlist
        values = {
            "time": self.time, "dt": self._last_dt,
            "dt_acoustic": b.acoustic if b else math.nan, "dt_force": b.force if b else math.nan,
            "dt_viscous": b.viscous if b else math.nan, "dt_diffusion": b.diffusion if b else math.nan,
            **state,
            "frame_work": self._work,
            "ghost_particles": nl.n_ghosts,
            "neighbours_per_particle": nl.n_candidates / max(self.n_fluid, 1),
            "evaluations": self._system.evaluations, "neighbour_builds": nl.builds,
            "wall_reflections": self._reflections,
        }
        for name, value in zip(BUDGET_TERMS, named_powers(self._budget, self._budget_mass_flux)):
            values[f"energy_{name}"] = float(value)
        for k in DIAGNOSTICS:
            self._diag[k].append(values[k])

    def _sync(self) -> None:
        """With the CUDA backend: judge the last step's checks and copy the device state into the
        host arrays (``_state``, ``mass``, ``_ids``, the lists and counters) when they are stale."""
        if self._device is not None:
            self._device.pull(self)

    def _check(self) -> None:
        if self._device is not None:
            self._device.check(self)
            return
        umax = self._scan()
        self._compressibility(umax, float(self._state[4].max()))

    def _scan(self) -> float:
        """The failure scan of the host state (sph.checks.scan_state); returns max |u| (m/s)."""
        x, y, u, v, rho = self._state
        m = self.model
        code, i, umax, _ = scan_state(x, y, u, v, rho, m.length, m.height, self.settings.density)
        if code:
            raise SolverDivergence(REASONS[code], self.time, self.steps, int(self._ids[i]))
        return umax

    def _compressibility(self, umax: float, rho_max: float) -> None:
        """The weakly compressible rule from max |u| (m/s) and max rho (kg/m^3)."""
        m = self.model
        s = self.settings
        pmax = m.sound_speed**2 * (rho_max - s.density)
        need = s.sound_speed_factor * max(umax, math.sqrt(max(pmax, 0.0) / s.density))
        if need > s.compressibility_margin * m.sound_speed:
            if self._device is not None:
                self._device.pull(self)
            x, y, u, v, rho = self._state
            i = int(np.argmax(np.maximum(u * u + v * v, (m.sound_speed**2 * (rho - s.density)) / s.density)))
            raise SolverDivergence(
                f"weakly compressible rule broken: {s.sound_speed_factor:g} max(|u|, sqrt(p/rho0)) = {need:.3g} m/s "
                f"> {s.compressibility_margin:g} c0 = {s.compressibility_margin * m.sound_speed:.3g} m/s",
                self.time, self.steps, int(self._ids[i]))


class SPHResult:
    """Probe series and diagnostics of a finished run (in memory)."""

    def __init__(self, sim: Simulation):
        self.time, self.eta = sim.series()
        self.diagnostics = sim.diagnostics()
        self.settings = sim.settings.to_dict()
        self.sound_speed = sim.model.sound_speed
        self.n_fluid = sim.n_fluid
        self.steps = sim.steps


def simulate(scene: Scene, settings: SPHSettings, duration: float, output_interval: float,
             progress: Callable[[Simulation], None] | None = None) -> SPHResult:
    """Run ``scene`` for ``duration`` s and return the series (raises SolverDivergence on failure)."""
    if not (isinstance(duration, (int, float)) and math.isfinite(duration) and duration > 0):
        raise InputError("duration", duration, "must be a finite number of seconds > 0")
    sim = Simulation(scene, settings, output_interval)
    sim.advance(float(duration), progress)
    return SPHResult(sim)
