"""``DeviceRun``: the time loop of a Simulation with ``backend: cuda`` (docs/solver.md 15).

The particles, their masses, lattice ids, the neighbour lists, the ghost set, the stage buffers and
what the integrator carries (Verlet's end-of-step rates) live on the device for the whole run. Per
step the host launches kernels and reads back one small array: the maxima of the time-step bounds
(max |u|^2, |a|^2, nu, nu_delta), the largest density and the first failing particle of the step
before, and the device counters; the checks of the step before are judged from it (so a failure is
reported with that step's time and number, as on the CPU). At each probe sample the volume probes
and the state's diagnostics are reduced on the device and only those numbers come back
(``sample``); for the threshold probe, a checkpoint, a failure or ``particles()`` the state is
copied back (``pull``) and the Simulation's CPU code reads it; ``push`` copies a host state (a
restart, a re-ordering, a clock restart) to the device.

The step is the CPU's (``integrators.RK4``, ``integrators.Verlet``, ``Simulation.step``) in the same
floating-point order; the time step is chosen by the Simulation's own ``_System.dt_from``. With the
energy budget (``Simulation(energy_budget=True)``, sph.budget) sweep 2 writes every term's share and
the stages' powers are reduced and integrated with the integrator's quadrature on the device.
"""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
from numba import cuda

from campaign.errors import SolverDivergence
from campaign.sph.cuda import kernels as K
from campaign.sph.cuda import neighbours as NB
from campaign.sph.budget import N_CONTINUITY_TERMS, N_MOMENTUM_TERMS, N_RAW
from campaign.sph.rates import Rates
from campaign.sph.sweeps import MODE_ALL, MODE_CONTINUITY, MODE_MOMENTUM, S_FSP, S_MF, S_SHIFT, S_VP
from campaign.sph.terms.shifting import LAW_BALANCED, LAW_FLOW
from campaign.sph.walls import REFLECT_DEPTH

__all__ = ["DeviceRun", "DeviceLists", "NEIGHBOUR_WIDTH_FACTOR"]

NEIGHBOUR_WIDTH_FACTOR = 2.5
"""Width of the neighbour table in units of the lattice count within R + skin (pi (reach/dr)^2):
2.5 times the candidates of a particle at rest. A particle with more (fluid compressed or
clustered 2.5 times) stops the run with a message saying so."""

RATE_FIELDS = ("dx", "dy", "du", "dv", "drho", "lam", "surface", "acc2", "numax", "nudmax", "dm")

TERM_FIELDS = ("tu", "tv", "trho")
"""The energy budget's term arrays of a Rates (rows: budget.M_* and budget.C_*, a column per particle)."""

# slots of the device scalars: the step statistics, then reduction results
SC_FLOW = K.N_STATS
SC_DISP = SC_FLOW + 1
SC_BALANCE = SC_DISP + 1  # three: sum m du_x, sum m du_y, free mass
SC_WORK = SC_BALANCE + 3
SC_MASS_ENERGY = SC_WORK + 1
SC_POWER = SC_MASS_ENERGY + 1  # N_RAW block sums of budget._raw_power
SC_DIAG_MAX = SC_POWER + N_RAW  # the state's diagnostics (kernels.D_*)
SC_DIAG_SUM = SC_DIAG_MAX + K.N_DIAG_MAX
N_SCALARS = SC_DIAG_SUM + K.N_DIAG_SUM


SIMULATOR_THREADS = 1
"""Threads of every launch under the simulator (one block; the kernels loop over their items with
a grid stride): the simulator pays per thread, the device wants one thread per item."""


def _buffers(n: int, names) -> SimpleNamespace:
    """Device arrays of ``n`` items by name (float64; int64 for the surface flags)."""
    return SimpleNamespace(**{f: cuda.device_array(n, np.int64 if f == "surface" else np.float64) for f in names})


def _rate_buffers(n: int, budget: bool) -> SimpleNamespace:
    """The fields of a rates.Rates on the device; the budget's term arrays have a column per
    particle with ``budget``, else one (unused: sweep2 writes them only with the budget)."""
    out = _buffers(n, RATE_FIELDS)
    columns = n if budget else 1
    out.tu = cuda.device_array((N_MOMENTUM_TERMS, columns), np.float64)
    out.tv = cuda.device_array((N_MOMENTUM_TERMS, columns), np.float64)
    out.trho = cuda.device_array((N_CONTINUITY_TERMS, columns), np.float64)
    return out


def _scan_threads(buckets: int) -> int:
    """Threads of the prefix sum: a power of two up to SCAN_THREADS, about 8 buckets each."""
    t = 1
    while t < NB.SCAN_THREADS and 8 * t < buckets:
        t *= 2
    return t


class DeviceLists:
    """The host's view of the device's neighbour lists, in the shape of ``sph.neighbours.NeighbourLists``
    (what the Simulation reads: ghosts, counts, build positions), filled by ``DeviceRun.pull``."""

    def __init__(self, run: "DeviceRun"):
        self._run = run
        self.x_built = None
        self.y_built = None
        self.builds = 0
        self.parent = np.empty(0, np.int64)
        self.mx = np.empty(0, np.int8)
        self.my = np.empty(0, np.int8)
        self.ghosts = 0
        self.candidates = 0

    def update(self, x, y) -> None:
        """The Verlet-list check on the device at the current positions (``x, y`` are the host copy
        of them), then the lists copied back."""
        self._run.update_lists(self._run.S)
        self._run.pull_lists()

    def rebuild(self, x, y) -> None:
        """Build the lists from the positions ``x, y`` (m) at the next push."""
        self.x_built = np.array(x, dtype=float, copy=True)
        self.y_built = np.array(y, dtype=float, copy=True)
        self._run.build_from_host = True

    @property
    def n_ghosts(self) -> int:
        """Ghosts of the last build."""
        return int(self.ghosts)

    @property
    def n_candidates(self) -> int:
        """Candidates (within R + skin) of the last build."""
        return int(self.candidates)


class DeviceRun:
    """The device side of one Simulation (``sim``): buffers, one evaluation, one step, pull and push."""

    def __init__(self, sim):
        from campaign.sph.cuda import require

        self.device = require()
        # Under the simulator, which pays per launched thread, every launch has one thread and the
        # host reads the rebuild flag to skip the build kernels when it is 0; on a GPU they are
        # launched and return at once (no round trip per evaluation), unless ``gate_on_host`` is
        # set (benchmarks/gpu_check.py measures both). The kernels that run are the same.
        self.simulator = bool(cuda.config.ENABLE_CUDASIM)
        self.gate_on_host = self.simulator
        m = sim.model
        s = sim.settings
        n = sim.n_fluid
        self.n = n
        self.cap = 4 * n  # fluid + at most three ghosts each
        self.prm = cuda.to_device(m.prm)
        self.sw = cuda.to_device(m.sw)
        self.law = int(m.sw[S_SHIFT])
        self.vicinity = self.law != 0 and int(m.sw[S_FSP]) != 0 and int(m.sw[S_VP]) != 0
        self.mass_flux = bool(m.sw[S_MF])
        self.verlet = s.integrator == "verlet"
        self.have_last = False
        self.length, self.height = m.length, m.height
        self.reach = m.support + s.neighbour_skin * m.support
        self.half_skin = 0.5 * s.neighbour_skin * m.support
        self.ncx = int((m.length + 2 * self.reach) / self.reach) + 1
        self.ncy = int((m.height + 2 * self.reach) / self.reach) + 1
        self.width = max(8, int(math.ceil(NEIGHBOUR_WIDTH_FACTOR * math.pi * (self.reach / m.dr) ** 2)))
        self.nstrips = int(math.floor(m.length / m.dr)) + 1
        self.built = False
        self.build_from_host = False
        self.check_pending = False
        self.stale = False
        z = cuda.device_array
        self.S, self.T, self.N = (_buffers(n, ("x", "y", "u", "v", "rho")) for _ in range(3))
        self.mass = z(n, np.float64)
        self.ids = z(n, np.int64)
        self.budget_on = sim.energy_budget
        self.last_budget = False  # whether Verlet's carried rates hold the budget's terms
        self.K = _rate_buffers(n, self.budget_on)
        self.L = _rate_buffers(n, self.budget_on) if self.verlet else None
        self.budget = cuda.to_device(np.asarray(sim._budget, dtype=float))
        self.budget_mf = cuda.to_device(np.array([sim._budget_mass_flux], dtype=float))
        self.acc = z(N_RAW, np.float64)
        self.drift = z(N_RAW, np.float64)
        self.A = _buffers(n, ("dx", "dy", "du", "dv", "drho", "dm"))
        self.mrate = z(n, np.float64)
        self.scratch = z(n, np.float64)
        self.iscratch = z(n, np.int64)
        cap = self.cap
        self.E = _buffers(cap, ("X", "Y", "U", "V", "UN", "VN", "RHO", "P", "VOL", "GRX", "GRY", "NUT", "NUD", "DUX",
                                "DUY"))
        self.NX, self.NY = z(n, np.float64), z(n, np.float64)
        self.free = z(n, np.int8)
        self.gparent = z(3 * n, np.int64)
        self.gmx = z(3 * n, np.int8)
        self.gmy = z(3 * n, np.int8)
        self.key = z(cap, np.int64)
        self.cid = z(cap, np.int64)
        self.items = z(cap, np.int64)
        self.zeros = cuda.to_device(np.zeros(cap))
        ncells = self.ncx * self.ncy
        self.counts = z(ncells + 1, np.int64)
        self.fill = z(ncells, np.int64)
        self.cnt = cuda.to_device(np.zeros(n, np.int32))
        self.nbr = z(self.width * n, np.int32)
        self.xb, self.yb = z(n, np.float64), z(n, np.float64)
        self.scounts = z(self.nstrips + 1, np.int64)
        self.sfill = z(self.nstrips, np.int64)
        self.sprimary = z(n, np.float64)
        self.ctrl = cuda.to_device(np.zeros(K.N_CTRL, np.int64))
        self.scalars = cuda.to_device(np.zeros(N_SCALARS))
        self.work = cuda.to_device(np.zeros(1))
        self.levels = cuda.device_array(len(sim.scene.probe_positions), np.float64)
        self.partials = z((max(K.N_STATS, N_RAW), K.blocks(cap)), np.float64)
        self.mass0 = cuda.to_device(np.ascontiguousarray(sim._initial_mass, dtype=float))
        self.probe_x = [float(px) for px in sim.scene.probe_positions]
        self.lists = DeviceLists(self)
        sim._system.nlist = self.lists
        self.push(sim)

    def _grid(self, n: int) -> tuple[int, int]:
        """(blocks, threads) of a launch over ``n`` items: one thread per item on a device."""
        return (1, SIMULATOR_THREADS) if self.simulator else (K.blocks(n), K.TPB)

    def _nb(self, n: int) -> int:
        """Blocks of a launch over ``n`` items (the block results a reduction leaves)."""
        return self._grid(n)[0]

    # ------------------------------------------------------------------ host <-> device
    def push(self, sim) -> None:
        """Copy the Simulation's host state to the device: particles, masses, ids, the carried
        Verlet rates, the counters; the lists are built again from the recorded build positions."""
        for f, a in zip(("x", "y", "u", "v", "rho"), sim._state):
            getattr(self.S, f).copy_to_device(np.ascontiguousarray(a, dtype=float))
        self.mass.copy_to_device(np.ascontiguousarray(sim.mass, dtype=float))
        self.ids.copy_to_device(np.ascontiguousarray(sim._ids, dtype=np.int64))
        last = getattr(sim.integrator, "_last", None)
        if self.verlet:
            self.have_last = last is not None
            if last is not None:
                for f in RATE_FIELDS:
                    dtype = np.int64 if f == "surface" else np.float64
                    getattr(self.L, f).copy_to_device(np.ascontiguousarray(getattr(last, f), dtype=dtype))
                self.last_budget = self.budget_on and last.has_budget
                if self.last_budget:
                    for f in TERM_FIELDS:
                        getattr(self.L, f).copy_to_device(np.ascontiguousarray(getattr(last, f), dtype=float))
        self.work.copy_to_device(np.array([sim._work]))
        self.budget.copy_to_device(np.asarray(sim._budget, dtype=float))
        self.budget_mf.copy_to_device(np.array([sim._budget_mass_flux], dtype=float))
        ctrl = self.ctrl.copy_to_host()
        ctrl[K.C_REFLECT] = sim._reflections
        self.ctrl.copy_to_device(ctrl)
        nl = self.lists
        if self.build_from_host and nl.x_built is not None:
            self.xb.copy_to_device(nl.x_built)
            self.yb.copy_to_device(nl.y_built)
            K.set_ctrl[1, 1](self.ctrl, K.C_REBUILD, 1, -1)
            self._build(self.xb, self.yb, copy=0)
            self.built = True
        self.build_from_host = False
        ctrl = self.ctrl.copy_to_host()
        ctrl[K.C_BUILDS] = nl.builds
        self.ctrl.copy_to_device(ctrl)
        self.stale = False

    def pull(self, sim) -> None:
        """Judge a pending check, then copy the device state back into the Simulation's host
        mirrors (particles, masses, ids, carried rates, counters, lists, the last surface flags)."""
        if self.check_pending:
            self.check(sim)
        if self.stale:
            self._download(sim)

    def _download(self, sim) -> None:
        """Copy the device state into the Simulation's host mirrors (no check: pull judges first)."""
        sim._state = tuple(getattr(self.S, f).copy_to_host() for f in ("x", "y", "u", "v", "rho"))
        sim.mass = self.mass.copy_to_host()
        sim._ids = self.ids.copy_to_host()
        sim._work = float(self.work.copy_to_host()[0])
        sim._budget = self.budget.copy_to_host()
        sim._budget_mass_flux = float(self.budget_mf.copy_to_host()[0])
        last = self.L if self.verlet else self.K
        with_terms = self.budget_on and (self.last_budget or not self.verlet)
        terms = {f: (getattr(last, f).copy_to_host() if with_terms else np.zeros((getattr(last, f).shape[0], 0)))
                 for f in TERM_FIELDS}
        rates = Rates(**{f: getattr(last, f).copy_to_host() for f in RATE_FIELDS}, **terms)
        if self.verlet and self.have_last:
            sim.integrator._last = rates
        sim._system.last_rates = rates if sim.evaluations else None
        self.pull_lists()
        sim._reflections = int(self.ctrl_host[K.C_REFLECT])
        self.stale = False

    def pull_lists(self) -> None:
        """Copy the ghost set (in the CPU's order: by key), the build positions and the counts back."""
        ctrl = self.ctrl.copy_to_host()
        self.ctrl_host = ctrl
        nl = self.lists
        ng = int(ctrl[K.C_NG])
        if self.built:
            order = np.argsort(self.key[self.n:self.n + ng].copy_to_host(), kind="stable")
            nl.parent = self.gparent[:ng].copy_to_host()[order] if ng else np.empty(0, np.int64)
            nl.mx = self.gmx[:ng].copy_to_host()[order] if ng else np.empty(0, np.int8)
            nl.my = self.gmy[:ng].copy_to_host()[order] if ng else np.empty(0, np.int8)
            nl.x_built = self.xb.copy_to_host()
            nl.y_built = self.yb.copy_to_host()
        self._counters(ctrl)

    def _counters(self, ctrl: np.ndarray) -> None:
        """The host's copies of the device counters ``ctrl`` (ghosts, builds, candidates)."""
        nl = self.lists
        nl.ghosts = int(ctrl[K.C_NG]) if self.built else 0
        nl.builds = int(ctrl[K.C_BUILDS])
        nl.candidates = int(ctrl[K.C_NCAND])

    # ------------------------------------------------------------------ lists and sorting
    def _build(self, x, y, copy: int) -> None:
        """The build kernels from the positions ``x, y`` (each kernel returns at once unless
        ctrl[C_REBUILD] is set); ``copy`` 0 builds from the recorded build positions xb, yb."""
        n = self.n
        E = self.E
        if self.gate_on_host and self.ctrl.copy_to_host()[K.C_REBUILD] == 0:
            return
        NB.count_build[1, 1](self.ctrl)
        NB.begin_build[self._grid(n)](x, y, self.xb, self.yb, copy, self.ctrl, self.counts)
        NB.build_ghosts[self._grid(n)](self.xb, self.yb, self.length, self.height, self.reach, self.ctrl,
                                  self.gparent, self.gmx, self.gmy, self.key)
        NB.build_cells[self._grid(n)](self.xb, self.yb, self.ctrl, self.gparent, self.gmx, self.gmy, self.length,
                                   self.height, -self.reach, self.reach, self.ncx, self.ncy, E.X, E.Y, self.key,
                                   self.cid, self.counts)
        NB.prefix_sum[1, _scan_threads(self.counts.size)](self.ctrl, K.C_REBUILD, self.counts, self.fill)
        NB.place[self._grid(n)](self.ctrl, K.C_REBUILD, n, self.cid, self.fill, self.items)
        NB.sort_buckets[self._grid(min(n, self.fill.size))](self.ctrl, K.C_REBUILD, self.counts, self.items, self.zeros, self.key)
        NB.candidates[self._grid(n)](E.X, E.Y, self.ctrl, self.cid, self.counts, self.items, self.ncx, self.ncy,
                                self.reach * self.reach, self.width, self.cnt, self.nbr)

    def update_lists(self, st) -> None:
        """NeighbourLists.update on the device for the positions of ``st``: rebuild when there is no
        list yet, the skin is 0 or a particle moved more than skin/2 since the build."""
        n = self.n
        if not self.built or self.half_skin == 0.0:
            K.set_ctrl[1, 1](self.ctrl, K.C_REBUILD, 1, -1)
            self.built = True
        else:
            K.reduce_displacement[self._grid(n)](st.x, st.y, self.xb, self.yb, self.partials)
            K.finish[1, K.finish_threads(self._nb(n))](self.partials, 1, self._nb(n), False, self.scalars, SC_DISP)
            K.decide_rebuild[1, 1](self.scalars, SC_DISP, self.half_skin, self.ctrl)
        self._build(st.x, st.y, copy=1)

    def sort(self, sim) -> None:
        """neighbours.strip_order on the device, then the particles, masses, ids and carried rates
        gathered into that order; when it moved any particle, the lists are rebuilt (Simulation._permute)."""
        n = self.n
        NB.zero_counts[self._grid(min(n, self.scounts.size))](self.scounts)
        NB.strip_keys[self._grid(n)](self.S.x, self.S.y, sim.model.dr, self.nstrips, self.cid, self.scounts,
                                self.sprimary, self.key)
        NB.prefix_sum[1, _scan_threads(self.scounts.size)](self.ctrl, -1, self.scounts, self.sfill)
        NB.place[self._grid(n)](self.ctrl, -1, n, self.cid, self.sfill, self.items)
        NB.sort_buckets[self._grid(min(n, self.sfill.size))](self.ctrl, -1, self.scounts, self.items, self.sprimary, self.key)
        order = self.items[:n]
        K.set_ctrl[1, 1](self.ctrl, K.C_PERM, 0, -1)
        K.mark_permutation[self._grid(n)](order, self.ctrl)
        arrays = [getattr(self.S, f) for f in ("x", "y", "u", "v", "rho")] + [self.mass]
        if self.verlet and self.have_last:
            arrays += [getattr(self.L, f) for f in RATE_FIELDS if f != "surface"]
            if self.last_budget:
                arrays += [getattr(self.L, f)[k] for f in TERM_FIELDS for k in range(getattr(self.L, f).shape[0])]
        for a in arrays:
            K.gather[self._grid(n)](a, order, self.scratch)
            a.copy_to_device(self.scratch)
        ints = [self.ids] + ([self.L.surface] if self.verlet and self.have_last else [])
        for a in ints:
            K.gather[self._grid(n)](a, order, self.iscratch)
            a.copy_to_device(self.iscratch)
        K.set_ctrl[1, 1](self.ctrl, K.C_REBUILD, 0, K.C_PERM)
        self._build(self.S.x, self.S.y, copy=1)

    # ------------------------------------------------------------------ one evaluation
    def rates(self, sim, st, t: float, mode: int, out) -> None:
        """One right-hand-side evaluation at state ``st`` and time ``t`` (s) into the rate buffers ``out``."""
        n = self.n
        E = self.E
        fx, fy = sim.force(t)
        m = sim.model
        self.update_lists(st)
        K.fill_extended[self._grid(n)](st.x, st.y, st.u, st.v, st.rho, self.mass, self.ctrl, self.gparent, self.gmx,
                                    self.gmy, m.length, m.height, fx, fy, m.sound_speed, sim.settings.density,
                                    E.X, E.Y, E.U, E.V, E.UN, E.VN, E.RHO, E.P, E.VOL)
        if self.law == LAW_FLOW:
            K.reduce_speed[self._grid(n)](st.u, st.v, self.partials)
            K.finish[1, K.finish_threads(self._nb(n))](self.partials, 1, self._nb(n), False, self.scalars, SC_FLOW)
        K.sweep1[self._grid(n)](E.X, E.Y, E.U, E.V, E.UN, E.VN, E.RHO, E.VOL, self.cnt, self.nbr, self.prm, self.sw,
                           self.scalars, SC_FLOW, out.lam, out.surface, self.NX, self.NY, E.GRX, E.GRY, E.NUT,
                           E.NUD, E.DUX, E.DUY, self.free)
        if self.vicinity:
            K.vicinity[self._grid(n)](E.X, E.Y, self.cnt, self.nbr, self.ctrl, self.gparent, out.lam, out.surface,
                                 self.NX, self.NY, self.sw, m.support * m.support, E.DUX, E.DUY, self.free)
        if self.law == LAW_BALANCED:
            K.reduce_balance[self._grid(n)](E.DUX, E.DUY, self.mass, self.free, self.partials)
            K.finish[1, K.finish_threads(self._nb(n))](self.partials, 3, self._nb(n), True, self.scalars, SC_BALANCE)
            K.apply_balance[self._grid(n)](E.DUX, E.DUY, self.free, self.scalars, SC_BALANCE)
        K.ghost_fields[self._grid(n)](self.ctrl, self.gparent, self.gmx, self.gmy, n, fx, fy, m.sound_speed, E.RHO,
                                     E.GRX, E.GRY, E.NUT, E.NUD, E.DUX, E.DUY)
        K.sweep2[self._grid(n)](E.X, E.Y, E.U, E.V, E.UN, E.VN, E.RHO, E.P, E.VOL, E.GRX, E.GRY, E.NUT, E.NUD, E.DUX,
                           E.DUY, self.cnt, self.nbr, fx, fy, self.prm, self.sw, mode, out.dx, out.dy, out.du,
                           out.dv, out.drho, out.acc2, out.numax, out.nudmax, out.dm, self.budget_on, out.tu,
                           out.tv, out.trho)
        sim._system.evaluations += 1

    def _power(self, sim, rates, u, v, rho, rho_b, t: float, weight: float, first: bool, acc, momentum: bool = True,
               continuity: bool = True) -> None:
        """acc = (0 if first else acc) + weight x the raw power vector (budget.raw_power) of ``rates``
        paired with the velocities ``u, v`` and densities ``rho`` (or the mean of ``rho`` and
        ``rho_b``) at time ``t`` (s): the integrator's quadrature of the energy budget on the device."""
        n = self.n
        m = sim.model
        mean = rho_b is not None
        K.reduce_power[self._grid(n)](rates.tu, rates.tv, rates.trho, self.mass, u, v, rho, rho_b if mean else rho,
                                      mean, rates.dy, m.sound_speed * m.sound_speed, sim.settings.density, momentum,
                                      continuity, self.partials)
        K.finish[1, K.finish_threads(self._nb(n))](self.partials, N_RAW, self._nb(n), True, self.scalars, SC_POWER)
        K.stage_power[1, 1](self.scalars, SC_POWER, sim.scene.gravity, sim.force(t)[0], momentum, continuity, weight,
                            first, acc)

    # ------------------------------------------------------------------ probe samples
    def sample(self, sim) -> tuple[np.ndarray, dict]:
        """Simulation._sample on the device, for the volume probes: the lists updated as
        NeighbourLists.update would, the extended fields of now, each probe's column level
        (probes.column_heights) and the state's diagnostics reduced on the device; one small array
        comes back with the counters, the frame work and the energy budget. Returns (probe heights
        (m), the state's diagnostics: the keys of Simulation._state_diagnostics)."""
        n = self.n
        m = sim.model
        st = self.S
        E = self.E
        self.update_lists(st)
        fx, fy = sim.force(sim.time)
        K.fill_extended[self._grid(n)](st.x, st.y, st.u, st.v, st.rho, self.mass, self.ctrl, self.gparent, self.gmx,
                                       self.gmy, m.length, m.height, fx, fy, m.sound_speed, sim.settings.density,
                                       E.X, E.Y, E.U, E.V, E.UN, E.VN, E.RHO, E.P, E.VOL)
        nb = self._nb(n)
        threads = K.finish_threads(nb)
        for k, px in enumerate(self.probe_x):
            K.reduce_column[self._grid(n)](E.X, E.VOL, n, self.ctrl, self.gmx, self.gmy, px, m.h, self.partials)
            K.finish[1, threads](self.partials, 1, nb, True, self.levels, k)
        rho0 = sim.settings.density
        last = self.L if self.verlet and self.have_last else self.K
        K.reduce_state_max[self._grid(n)](st.u, st.v, st.rho, self.mass, self.ids, self.mass0, rho0, self.partials)
        K.finish[1, threads](self.partials, K.N_DIAG_MAX, nb, False, self.scalars, SC_DIAG_MAX)
        K.reduce_state_sum[self._grid(n)](st.u, st.v, st.y, st.rho, self.mass, last.surface, rho0, self.partials)
        K.finish[1, threads](self.partials, K.N_DIAG_SUM, nb, True, self.scalars, SC_DIAG_SUM)
        ys = self.levels.copy_to_host()
        sc = self.scalars.copy_to_host()
        self.ctrl_host = self.ctrl.copy_to_host()
        self._counters(self.ctrl_host)
        sim._work = float(self.work.copy_to_host()[0])
        sim._budget = self.budget.copy_to_host()
        sim._budget_mass_flux = float(self.budget_mf.copy_to_host()[0])
        sim._reflections = int(self.ctrl_host[K.C_REFLECT])
        mx, sm = sc[SC_DIAG_MAX:SC_DIAG_MAX + K.N_DIAG_MAX], sc[SC_DIAG_SUM:SC_DIAG_SUM + K.N_DIAG_SUM]
        values = {
            "max_density_deviation": float(mx[K.D_DEVIATION]),
            "max_speed": float(np.sqrt(mx[K.D_SPEED2])),
            "kinetic_energy": float(0.5 * sm[K.D_KINETIC]),
            "potential_energy": float(sim.scene.gravity * sm[K.D_POTENTIAL]),
            "compressible_energy": float(m.sound_speed**2 * sm[K.D_COMPRESSIBLE]),
            "volume": float(sm[K.D_VOLUME]),
            "mass_ratio_min": float(-mx[K.D_NEG_RATIO]), "mass_ratio_max": float(mx[K.D_RATIO]),
            "free_surface_particles": int(sm[K.D_SURFACE]) if sim.evaluations else -1,
        }
        return ys, values

    # ------------------------------------------------------------------ checks
    def _stats(self, sim, rates) -> np.ndarray:
        """The step statistics (kernels.ST_*) of the state S and ``rates``, read back with the counters."""
        n = self.n
        st = self.S
        m = sim.model
        K.reduce_stats[self._grid(n)](st.x, st.y, st.u, st.v, st.rho, rates.acc2, rates.numax, rates.nudmax, m.length,
                                 m.height, sim.settings.density, self.partials)
        K.finish[1, K.finish_threads(self._nb(n))](self.partials, K.N_STATS, self._nb(n), False, self.scalars, 0)
        self.ctrl_host = self.ctrl.copy_to_host()
        return self.scalars[:K.N_STATS].copy_to_host()

    def _judge(self, sim, stats: np.ndarray) -> None:
        """The checks of Simulation._check from the statistics; the state is copied back to name the
        particle when one fails."""
        self.check_pending = False
        if stats[K.ST_BAD] > -math.inf:
            self._download(sim)
            sim._scan()
        overflow = int(self.ctrl_host[K.C_OVERFLOW])
        if overflow:
            raise SolverDivergence(f"neighbour list overflow: a particle has {overflow} candidates within R + skin, "
                                   f"more than the device table's {self.width} ({NEIGHBOUR_WIDTH_FACTOR:g} times the "
                                   f"lattice count): the fluid is compressed or clustered", sim.time, sim.steps)
        sim._compressibility(math.sqrt(stats[K.ST_SPEED2]), float(stats[K.ST_RHO]))

    def check(self, sim) -> None:
        """Simulation._check for the state on the device."""
        self._judge(sim, self._stats(sim, self.L if self.verlet and self.have_last else self.K))

    # ------------------------------------------------------------------ one step
    def step(self, sim, t_limit: float) -> float:
        """Simulation.step on the device; returns dt (s)."""
        interval = sim.settings.sort_interval
        if interval and sim.steps % interval == 0:
            self.sort(sim)
        next_out = (sim._n_out + 1) * sim.output_interval
        target = min(next_out, t_limit)
        sim._system.cap = target - sim.time
        dt = self._rk4(sim) if not self.verlet else self._verlet(sim)
        fx, _ = sim.force(sim.time + 0.5 * dt)
        n = self.n
        K.reduce_work[self._grid(n)](self.mass, self.S.u, self.N.u, self.partials)
        K.finish[1, K.finish_threads(self._nb(n))](self.partials, 1, self._nb(n), True, self.scalars, SC_WORK)
        K.add_work[1, 1](self.scalars, SC_WORK, dt * fx, self.work)
        mrate = self.mrate if not self.verlet else self.K.dm
        if self.mass_flux and self.budget_on:  # Simulation._mass_energy_rate of the new state, before the reflections
            m = sim.model
            K.reduce_mass_energy[self._grid(n)](mrate, self.N.u, self.N.v, self.N.y, self.N.rho, sim.scene.gravity,
                                                m.sound_speed**2, sim.settings.density, self.partials)
            K.finish[1, K.finish_threads(self._nb(n))](self.partials, 1, self._nb(n), True, self.scalars, SC_MASS_ENERGY)
            K.add_mass_energy[1, 1](self.scalars, SC_MASS_ENERGY, dt, self.budget_mf)
        if self.mass_flux:
            K.advance_mass[self._grid(n)](self.mass, mrate, dt)
        if sim.settings.wall_crossing == "reflect":
            L = self.L if self.verlet else self.K
            m = sim.model
            K.reflect[self._grid(n)](self.N.x, self.N.y, self.N.u, self.N.v, m.length, m.height, REFLECT_DEPTH * m.dr,
                                self.verlet, L.dx, L.dy, L.du, L.dv, self.verlet and self.last_budget, L.tu, L.tv,
                                self.ctrl)
        self.S, self.N = self.N, self.S
        landed = dt == sim._system.cap
        sim.time = target if landed else sim.time + dt
        sim.steps += 1
        sim._last_dt = dt
        self.stale = True
        self.check_pending = True
        if landed and target == next_out:
            sim._n_out += 1
            self.check(sim)
            sim._sample()
        return dt

    def _choose_dt(self, sim, rates) -> float:
        """The step (s): the statistics of S and ``rates`` read back, the step before judged, then
        the CPU's _System.dt_from."""
        stats = self._stats(sim, rates)
        if self.check_pending:
            self._judge(sim, stats)
        return sim._system.dt_from(math.sqrt(stats[K.ST_SPEED2]), math.sqrt(stats[K.ST_ACC2]),
                                   float(stats[K.ST_NU]), float(stats[K.ST_NUD]),
                                   lambda: int(np.argmax(rates.acc2.copy_to_host())))

    def _rk4(self, sim) -> float:
        """integrators.RK4.step on the device: k1 at S, the three stages through T, the sum into N;
        returns dt (s)."""
        S, T, Kb, A = self.S, self.T, self.K, self.A
        n = self.n
        t = sim.time
        self.rates(sim, S, t, MODE_ALL, Kb)
        dt = self._choose_dt(sim, Kb)
        g = self._grid(n)
        if self.budget_on:  # integrators.RK4.step: each stage's power at its own state, RK4's weights
            self._power(sim, Kb, S.u, S.v, S.rho, None, t, 1.0, True, self.acc)
        for stage, (c, weight, tc) in enumerate(((0.5, 1.0, 0.5), (0.5, 2.0, 0.5), (1.0, 2.0, 1.0))):
            K.rk4_accumulate[g](Kb.dx, Kb.dy, Kb.du, Kb.dv, Kb.drho, Kb.dm, weight, stage == 0,
                                A.dx, A.dy, A.du, A.dv, A.drho, A.dm)
            K.axpy5[g](S.x, S.y, S.u, S.v, S.rho, Kb.dx, Kb.dy, Kb.du, Kb.dv, Kb.drho, c * dt,
                       T.x, T.y, T.u, T.v, T.rho)
            self.rates(sim, T, t + tc * dt, MODE_ALL, Kb)
            if self.budget_on:
                self._power(sim, Kb, T.u, T.v, T.rho, None, t + tc * dt, 2.0 if stage < 2 else 1.0, False, self.acc)
        if self.budget_on:
            K.add_budget[1, 1](self.budget, self.acc, dt / 6.0, self.drift, 0.0)
        K.rk4_finish[g](S.x, S.y, S.u, S.v, S.rho, Kb.dx, Kb.dy, Kb.du, Kb.dv, Kb.drho, Kb.dm, A.dx, A.dy, A.du,
                        A.dv, A.drho, A.dm, dt / 6.0, self.N.x, self.N.y, self.N.u, self.N.v, self.N.rho, self.mrate)
        return dt

    def _verlet(self, sim) -> float:
        """integrators.Verlet.step on the device: kick into T, drift into N, the end evaluation into
        the carried L, the last kick into N; returns dt (s)."""
        S, T, N, Kb, L = self.S, self.T, self.N, self.K, self.L
        n = self.n
        t = sim.time
        if not self.have_last:
            self.rates(sim, S, t, MODE_ALL, L)
            self.have_last = True
            self.last_budget = self.budget_on
        dt = self._choose_dt(sim, L)
        g = self._grid(n)
        K.verlet_kick[g](S.u, S.v, L.du, L.dv, 0.5 * dt, T.u, T.v)
        budget = self.budget_on and self.last_budget  # integrators.Verlet.step: kicks at u_half, drift at the mean rho
        if budget:
            self._power(sim, L, T.u, T.v, S.rho, None, t, 1.0, True, self.acc, continuity=False)
        mid = SimpleNamespace(x=S.x, y=S.y, u=T.u, v=T.v, rho=S.rho)
        self.rates(sim, mid, t + 0.5 * dt, MODE_CONTINUITY, Kb)
        K.verlet_drift[g](S.x, S.y, S.rho, Kb.dx, Kb.dy, Kb.drho, dt, N.x, N.y, N.rho)
        end = SimpleNamespace(x=N.x, y=N.y, u=T.u, v=T.v, rho=N.rho)
        self.rates(sim, end, t + dt, MODE_MOMENTUM, L)
        K.verlet_kick[g](T.u, T.v, L.du, L.dv, 0.5 * dt, N.u, N.v)
        if budget:
            self._power(sim, L, T.u, T.v, N.rho, None, t + dt, 1.0, False, self.acc, continuity=False)
            self._power(sim, Kb, T.u, T.v, S.rho, N.rho, t + 0.5 * dt, 1.0, True, self.drift, momentum=False)
            K.add_budget[1, 1](self.budget, self.acc, dt, self.drift, 0.5)
        elif self.budget_on:  # carried rates without the budget's terms (a checkpoint from before it): unknown
            self.budget.copy_to_device(np.full(N_RAW, math.nan))
        self.last_budget = self.budget_on
        return dt
