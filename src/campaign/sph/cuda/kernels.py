"""CUDA kernels of one right-hand-side evaluation (docs/solver.md 13, 14): the device twin of
``campaign.sph.sweeps.evaluate``, one thread per particle, double precision.

Every pair formula is the CPU's own: the kernels call the ``@njit(inline="always")`` functions of
``campaign.sph.kernels``, ``freesurface``, ``terms.*``, ``walls`` and ``checks``, which numba-cuda
compiles as device functions (it retargets a CPU dispatcher's Python function to the CUDA target),
so there is one copy of each formula. What is written here is only the sweeps' control flow, which
cannot be shared: ``evaluate`` is one ``prange`` function over host arrays, here each of its loops
is a kernel, and its two whole-array helpers become reductions on the device:

- ``flow_speed_ratio`` (law ``sun2019_flow``): the max of |u|^2 is a block reduction
  (``reduce_speed``), then ``terms.shifting.speed_ratio`` turns it into the factor;
- ``terms.shifting.balance`` (law ``sun2019_balanced``): its three sums are block sums
  (``reduce_balance``) and the correction ``du -= sum(m du) / sum_free(m)`` is applied by
  ``apply_balance``, a one-line copy of balance's last loop (balance itself loops over host arrays).

The sums over neighbours run in the CPU's order (the cell lists of ``sph.cuda.neighbours`` give
the same candidate order), so the device and the CPU differ by the order of the block sums of the
balanced law and the frame work, by fused multiply-adds and by the device's libm: round-off.

Array conventions: ``X ... DUY`` are the fluid-then-ghost arrays of ``walls.fill_extended`` with a
capacity of 4 n (at most three ghosts per particle); ``ctrl`` (int64) holds the device counters
(``C_*``); neighbours of fluid particle i are ``nbr[q * n + i]`` for q < ``cnt[i]`` (column-major,
so that neighbouring threads read neighbouring words).
"""

from __future__ import annotations

import math

from numba import cuda, float64

from campaign.sph.budget import (C_DIFFUSION, C_DIVERGENCE, C_SHIFT_DIVERGENCE, C_SHIFT_FLUX, C_WALL_DIVERGENCE,
                                  M_ARTIFICIAL, M_EDDY, M_LAMINAR, M_PRESSURE, M_SHIFTING, M_WALL_ARTIFICIAL,
                                  M_WALL_EDDY, M_WALL_LAMINAR, M_WALL_PRESSURE, N_CONTINUITY_TERMS,
                                  N_MOMENTUM_TERMS, N_RAW, R_FRAME, R_TRANSPORT)
from campaign.sph.checks import particle_code
from campaign.sph.freesurface import LAMBDA_INTERIOR, LAMBDA_SURFACE, inverse_2x2, min_eigenvalue_sym, scan_covers
from campaign.sph.kernels import LINE_KERNEL_TABLE, grad_factor, kernel_w_and_factor, line_kernel
from campaign.sph.sweeps import (MODE_CONTINUITY, MODE_MOMENTUM, P_ALPHA, P_C0, P_CDELTA, P_CLIP, P_CS, P_CSH,
                                 P_DELTA, P_FILTER, P_H, P_HEIGHT, P_HS, P_LENGTH, P_NU, P_NUDCAP, P_R, P_RHO0,
                                 P_RT, P_USCALE, P_VDA, P_WDR, S_DIFF, S_FSP, S_LES, S_LWS, S_LWX, S_MF, S_NT, S_QL,
                                 S_SHIFT, S_TIC, S_VD, S_VP, _wall_distance)
from campaign.sph.terms.continuity import (diffusion_antuono_pair, diffusion_molteni_pair, harmonic_mean, mass_pair,
                                           ql_mass_pair)
from campaign.sph.terms.forcing import ghost_density
from campaign.sph.terms.les import eddy_viscosity, strain_rate_norm, van_driest
from campaign.sph.terms.momentum import VISCOUS_K, pressure_pair, ql_momentum_pair, viscous_pair
from campaign.sph.terms.shifting import (BAND_OFF, LAW_BALANCED, LAW_FLOW, band_rule, in_band, shift_rule,
                                         shift_weight, speed_ratio)
from campaign.sph.walls import _mirror_back, ghost_position

TPB = 128
"""Threads per block of every kernel (a power of two: the block reductions halve it)."""

C_NG, C_REBUILD, C_BUILDS, C_NCAND, C_OVERFLOW, C_REFLECT, C_PERM = 0, 1, 2, 3, 4, 5, 6
N_CTRL = 7
"""``ctrl`` slots: ghosts in the current set, rebuild flag of this evaluation, builds since t = 0,
candidates of the last build, neighbour-list overflow (largest count seen), wall reflections, and
whether the last memory sort moved a particle."""

# slots of the per-step statistics (max reductions): speed^2, |a|^2, nu_max, nu_delta_max, rho, -first bad
ST_SPEED2, ST_ACC2, ST_NU, ST_NUD, ST_RHO, ST_BAD = 0, 1, 2, 3, 4, 5
N_STATS = 6


def blocks(n: int) -> int:
    """Blocks of TPB threads that cover n items (at least one)."""
    return max(1, (n + TPB - 1) // TPB)


def finish_threads(nb: int) -> int:
    """Threads of a finish_* launch over ``nb`` block results: a power of two up to TPB."""
    t = 1
    while t < TPB and t < nb:
        t *= 2
    return t


# ------------------------------------------------------------------ block reductions
# Each reduction kernel puts its threads' values in shared memory, waits once, and thread 0 reduces
# them in index order: one barrier per block (the simulator pays per barrier), a fixed order of
# summation (deterministic), and the finish kernels reduce the block results the same way.
@cuda.jit(device=True)
def _block_reduce(sh, nq, tid, is_sum):
    """Thread 0 reduces each sh[q, :blockDim] (a sum or a maximum, in thread order) into sh[q, 0]."""
    cuda.syncthreads()
    if tid == 0:
        for q in range(nq):
            acc = sh[q, 0]
            for t in range(1, cuda.blockDim.x):
                val = sh[q, t]
                if is_sum:
                    acc += val
                elif val > acc:
                    acc = val
            sh[q, 0] = acc


@cuda.jit(device=True)
def _store(sh, nq, tid, partials, slot):
    """partials[q, slot] = sh[q, 0] (thread 0), after _block_reduce."""
    if tid == 0:
        for q in range(nq):
            partials[q, slot] = sh[q, 0]


@cuda.jit
def finish(partials, nq, nb, is_sum, out, offset):
    """out[offset + q] = the sum or maximum of the ``nb`` block results partials[q, :] (one block)."""
    sh = cuda.shared.array((N_RAW, TPB), dtype=float64)
    tid = cuda.threadIdx.x
    for q in range(nq):
        acc = 0.0 if is_sum else -math.inf
        for b in range(tid, nb, cuda.blockDim.x):
            val = partials[q, b]
            if is_sum:
                acc += val
            elif val > acc:
                acc = val
        sh[q, tid] = acc
    _block_reduce(sh, nq, tid, is_sum)
    if tid == 0:
        for q in range(nq):
            out[offset + q] = sh[q, 0]


@cuda.jit
def reduce_stats(x, y, u, v, rho, acc2, numax, nudmax, length, height, rho0, partials):
    """Block maxima of the step's statistics (``ST_*``): the dt bounds' max |u|^2, |a|^2, nu, nu_delta
    and the checks' max rho and first failing particle (as -index; sph.checks.particle_code)."""
    sh = cuda.shared.array((N_STATS, TPB), dtype=float64)
    tid = cuda.threadIdx.x
    for q in range(N_STATS):
        sh[q, tid] = -math.inf
    for i in range(cuda.grid(1), x.size, cuda.gridsize(1)):
        sh[ST_SPEED2, tid] = max(sh[ST_SPEED2, tid], u[i] * u[i] + v[i] * v[i])
        sh[ST_ACC2, tid] = max(sh[ST_ACC2, tid], acc2[i])
        sh[ST_NU, tid] = max(sh[ST_NU, tid], numax[i])
        sh[ST_NUD, tid] = max(sh[ST_NUD, tid], nudmax[i])
        sh[ST_RHO, tid] = max(sh[ST_RHO, tid], rho[i])
        if particle_code(x[i], y[i], u[i], v[i], rho[i], length, height, rho0) != 0:
            sh[ST_BAD, tid] = max(sh[ST_BAD, tid], -float(i))
    _block_reduce(sh, N_STATS, tid, False)
    _store(sh, N_STATS, tid, partials, cuda.blockIdx.x)


@cuda.jit
def reduce_displacement(x, y, xb, yb, partials):
    """Block maxima of the squared displacement since the last build (the Verlet-list check)."""
    sh = cuda.shared.array((1, TPB), dtype=float64)
    tid = cuda.threadIdx.x
    sh[0, tid] = 0.0
    for i in range(cuda.grid(1), x.size, cuda.gridsize(1)):
        sh[0, tid] = max(sh[0, tid], (x[i] - xb[i]) ** 2 + (y[i] - yb[i]) ** 2)
    _block_reduce(sh, 1, tid, False)
    _store(sh, 1, tid, partials, cuda.blockIdx.x)


@cuda.jit
def decide_rebuild(scalars, slot, half_skin, ctrl):
    """Set the rebuild flag when sqrt(max displacement^2) > skin/2 (neighbours.NeighbourLists.update)."""
    if cuda.grid(1) == 0:
        ctrl[C_REBUILD] = 1 if math.sqrt(scalars[slot]) > half_skin else 0


@cuda.jit
def reduce_speed(u, v, partials):
    """Block maxima of |u|^2 (the flow shifting law's max |u|)."""
    sh = cuda.shared.array((1, TPB), dtype=float64)
    tid = cuda.threadIdx.x
    sh[0, tid] = 0.0
    for i in range(cuda.grid(1), u.size, cuda.gridsize(1)):
        sh[0, tid] = max(sh[0, tid], u[i] * u[i] + v[i] * v[i])
    _block_reduce(sh, 1, tid, False)
    _store(sh, 1, tid, partials, cuda.blockIdx.x)


@cuda.jit
def reduce_balance(DUX, DUY, mass, free, partials):
    """Block sums of sum(m du_x), sum(m du_y) and the freely shifted particles' mass (terms.shifting.balance)."""
    sh = cuda.shared.array((3, TPB), dtype=float64)
    tid = cuda.threadIdx.x
    for q in range(3):
        sh[q, tid] = 0.0
    for i in range(cuda.grid(1), mass.size, cuda.gridsize(1)):
        sh[0, tid] += mass[i] * DUX[i]
        sh[1, tid] += mass[i] * DUY[i]
        if free[i] != 0:
            sh[2, tid] += mass[i]
    _block_reduce(sh, 3, tid, True)
    _store(sh, 3, tid, partials, cuda.blockIdx.x)


@cuda.jit
def apply_balance(DUX, DUY, free, scalars, slot):
    """du -= sum(m du) / sum_free(m) on the freely shifted particles (the last loop of terms.shifting.balance)."""
    ms = scalars[slot + 2]
    if ms <= 0.0:
        return
    for i in range(cuda.grid(1), free.size, cuda.gridsize(1)):
        if free[i] != 0:
            DUX[i] -= scalars[slot] / ms
            DUY[i] -= scalars[slot + 1] / ms


@cuda.jit
def reduce_work(mass, u_old, u_new, partials):
    """Block sums of m (u_old + u_new) / 2: the frame force's work per unit f_x dt (solver.Simulation.step)."""
    sh = cuda.shared.array((1, TPB), dtype=float64)
    tid = cuda.threadIdx.x
    sh[0, tid] = 0.0
    for i in range(cuda.grid(1), mass.size, cuda.gridsize(1)):
        sh[0, tid] += mass[i] * (0.5 * (u_old[i] + u_new[i]))
    _block_reduce(sh, 1, tid, True)
    _store(sh, 1, tid, partials, cuda.blockIdx.x)


@cuda.jit
def add_work(scalars, slot, dt_fx, work):
    """work += dt f_x sum m (u_old + u_new)/2 (J/m)."""
    if cuda.grid(1) == 0:
        work[0] = work[0] + dt_fx * scalars[slot]


# ------------------------------------------------------------------ one evaluation
@cuda.jit
def fill_extended(x, y, u, v, rho, mass, ctrl, gparent, gmx, gmy, length, height, fx, fy, c0, rho0,
                  X, Y, U, V, UN, VN, RHO, P, VOL):
    """walls.fill_extended on the device: fluid then ghost fields (free-slip U, V; no-slip UN, VN;
    RHO and P extended by the body force; VOL = m/rho, the parent's for a ghost)."""
    n = x.size
    c2 = c0 * c0
    for k in range(cuda.grid(1), n + ctrl[C_NG], cuda.gridsize(1)):
        if k >= n:
            _fill_ghost(k, n, x, y, u, v, rho, mass, gparent, gmx, gmy, length, height, fx, fy, c0, rho0,
                        X, Y, U, V, UN, VN, RHO, P, VOL)
            continue
        X[k] = x[k]
        Y[k] = y[k]
        U[k] = u[k]
        V[k] = v[k]
        UN[k] = u[k]
        VN[k] = v[k]
        RHO[k] = rho[k]
        P[k] = c2 * (rho[k] - rho0)
        VOL[k] = mass[k] / rho[k]


@cuda.jit(device=True)
def _fill_ghost(k, n, x, y, u, v, rho, mass, gparent, gmx, gmy, length, height, fx, fy, c0, rho0,
                X, Y, U, V, UN, VN, RHO, P, VOL):
    """The fields of ghost point k (fill_extended's ghost loop)."""
    g = k - n
    i = gparent[g]
    xg, yg = ghost_position(x[i], y[i], gmx[g], gmy[g], length, height)
    X[k] = xg
    Y[k] = yg
    U[k] = -u[i] if gmx[g] != 0 else u[i]
    V[k] = -v[i] if gmy[g] != 0 else v[i]
    UN[k] = -u[i]
    VN[k] = -v[i]
    rg = ghost_density(rho[i], fx, fy, xg - x[i], yg - y[i], c0)
    RHO[k] = rg
    P[k] = c0 * c0 * (rg - rho0)
    VOL[k] = mass[i] / rho[i]


@cuda.jit
def sweep1(X, Y, U, V, UN, VN, RHO, VOL, cnt, nbr, prm, sw, scalars, flow_slot,
           lam, surface, NX, NY, GRX, GRY, NUT, NUD, DUX, DUY, free):
    """Sweep 1 of sweeps.evaluate per fluid particle: M, the kernel-gradient sum, the raw density
    gradient, the two velocity gradients and the shifting sum; then L = M^-1, lambda, the normal,
    the scan test, |D|, nu_T, nu_delta and the shift with its clip and free-surface rule."""
    n = lam.size
    h = prm[P_H]
    r2max = prm[P_R] * prm[P_R]
    diff = sw[S_DIFF]
    les = sw[S_LES] != 0
    shifting = sw[S_SHIFT] != 0
    no_slip_strain = sw[S_LWS] == 0
    for i in range(cuda.grid(1), n, cuda.gridsize(1)):
        xi = X[i]
        yi = Y[i]
        mxx = 0.0
        mxy = 0.0
        myy = 0.0
        sx = 0.0
        sy = 0.0
        rgx = 0.0
        rgy = 0.0
        gxx = 0.0
        gxy = 0.0
        gyx = 0.0
        gyy = 0.0
        fxx = 0.0
        fxy = 0.0
        fyx = 0.0
        fyy = 0.0
        shx = 0.0
        shy = 0.0
        for q in range(cnt[i]):
            j = nbr[q * n + i]
            dx = X[j] - xi
            dy = Y[j] - yi
            r2 = dx * dx + dy * dy
            if r2 >= r2max:
                continue
            r = math.sqrt(r2)
            w, f = kernel_w_and_factor(r, h)
            vj = VOL[j]
            gx = -f * dx * vj
            gy = -f * dy * vj
            mxx += dx * gx
            mxy += dx * gy
            myy += dy * gy
            sx += gx
            sy += gy
            drho = RHO[j] - RHO[i]
            rgx += drho * gx
            rgy += drho * gy
            if les:
                if no_slip_strain:
                    du = UN[j] - U[i]
                    dv = VN[j] - V[i]
                else:
                    du = U[j] - U[i]
                    dv = V[j] - V[i]
                gxx += du * gx
                gxy += du * gy
                gyx += dv * gx
                gyy += dv * gy
            if diff == 3:
                du = U[j] - U[i]
                dv = V[j] - V[i]
                fxx += du * gx
                fxy += du * gy
                fyx += dv * gx
                fyy += dv * gy
            if shifting:
                wt = shift_weight(w, prm[P_WDR], prm[P_RT], sw[S_NT])
                shx += wt * gx
                shy += wt * gy
        lxx, lxy, lyx, lyy = inverse_2x2(mxx, mxy, mxy, myy)
        lmin = min_eigenvalue_sym(mxx, mxy, myy)
        lam[i] = lmin
        nx = -(lxx * sx + lxy * sy)
        ny = -(lyx * sx + lyy * sy)
        nn = math.sqrt(nx * nx + ny * ny)
        if nn > 0.0:
            nx /= nn
            ny /= nn
        NX[i] = nx
        NY[i] = ny
        GRX[i] = lxx * rgx + lxy * rgy
        GRY[i] = lyx * rgx + lyy * rgy
        nut = 0.0
        if les:
            dnorm = strain_rate_norm(gxx * lxx + gxy * lxy, gxx * lyx + gxy * lyy,
                                     gyx * lxx + gyy * lxy, gyx * lyx + gyy * lyy)
            damp = 1.0
            if sw[S_VD] != 0:
                yw, ut = _wall_distance(xi, yi, U[i], V[i], prm[P_LENGTH], prm[P_HEIGHT])
                damp = van_driest(yw, ut, prm[P_NU], prm[P_VDA])
            nut = eddy_viscosity(prm[P_CS], prm[P_FILTER], damp, dnorm)
        NUT[i] = nut
        nud = 0.0
        if diff == 3:
            dnorm = strain_rate_norm(fxx * lxx + fxy * lxy, fxx * lyx + fxy * lyy,
                                     fyx * lxx + fyy * lxy, fyx * lyx + fyy * lyy)
            nud = eddy_viscosity(prm[P_CDELTA], prm[P_FILTER], 1.0, dnorm)
            if prm[P_NUDCAP] > 0.0 and nud > prm[P_NUDCAP]:
                nud = prm[P_NUDCAP]
        NUD[i] = nud
        fs = 0
        if lmin <= LAMBDA_SURFACE:
            fs = 1
        elif lmin <= LAMBDA_INTERIOR:
            fs = 1
            for q in range(cnt[i]):
                j = nbr[q * n + i]
                dx = X[j] - xi
                dy = Y[j] - yi
                if dx * dx + dy * dy < r2max and scan_covers(dx, dy, nx, ny, prm[P_HS]):
                    fs = 0
                    break
        surface[i] = fs
        dux = 0.0
        duy = 0.0
        fr = 0
        if shifting:
            scale = speed_ratio(scalars[flow_slot], prm[P_USCALE]) if sw[S_SHIFT] == LAW_FLOW else 1.0
            csh = prm[P_CSH] * scale
            dux, duy = shift_rule(-csh * shx, -csh * shy, prm[P_CLIP] * scale, lmin, fs == 1, nx, ny, sw[S_FSP])
            if sw[S_SHIFT] == LAW_BALANCED and (sw[S_FSP] == BAND_OFF or not in_band(lmin, fs == 1)):
                fr = 1
        DUX[i] = dux
        DUY[i] = duy
        free[i] = fr


@cuda.jit
def vicinity(X, Y, cnt, nbr, ctrl, gparent, lam, surface, NX, NY, sw, r2max, DUX, DUY, free):
    """The free-surface vicinity rule of sweeps.evaluate: interior particles within R of a surface
    particle (outside the band) get the vicinity rule; the balanced law then leaves them out."""
    n = lam.size
    for i in range(cuda.grid(1), n, cuda.gridsize(1)):
        if in_band(lam[i], surface[i] == 1):
            continue
        near = False
        for q in range(cnt[i]):
            j = nbr[q * n + i]
            flag = surface[j] if j < n else surface[gparent[j - n]]
            if flag == 1:
                dx = X[j] - X[i]
                dy = Y[j] - Y[i]
                if dx * dx + dy * dy < r2max:
                    near = True
                    break
        if near:
            DUX[i], DUY[i] = band_rule(DUX[i], DUY[i], NX[i], NY[i], sw[S_VP])
            if sw[S_SHIFT] == LAW_BALANCED:
                free[i] = 0


@cuda.jit
def ghost_fields(ctrl, gparent, gmx, gmy, n, fx, fy, c0, RHO, GRX, GRY, NUT, NUD, DUX, DUY):
    """Ghosts take their parents' first-order fields (sweeps.evaluate): the density gradient with its
    body-force part, nu_T, nu_delta and the mirrored shift."""
    inv_c2 = 1.0 / (c0 * c0)
    for k in range(cuda.grid(1), ctrl[C_NG], cuda.gridsize(1)):
        p = gparent[k]
        g = n + k
        sgx = -1.0 if gmx[k] != 0 else 1.0
        sgy = -1.0 if gmy[k] != 0 else 1.0
        e = RHO[g] / RHO[p]
        GRX[g] = e * sgx * GRX[p] + (1.0 - sgx) * RHO[g] * fx * inv_c2
        GRY[g] = e * sgy * GRY[p] + (1.0 - sgy) * RHO[g] * fy * inv_c2
        NUT[g] = NUT[p]
        NUD[g] = NUD[p]
        DUX[g] = sgx * DUX[p]
        DUY[g] = sgy * DUY[p]


@cuda.jit
def sweep2(X, Y, U, V, UN, VN, RHO, P, VOL, GRX, GRY, NUT, NUD, DUX, DUY, cnt, nbr, fx, fy, prm, sw, mode,
           out_x, out_y, out_u, out_v, out_rho, acc2, numax, nudmax, out_m, budget, tu, tv, trho):
    """Sweep 2 of sweeps.evaluate per fluid particle: continuity (+ quasi-Lagrangian flux, + density
    diffusion), momentum (pressure, viscous, quasi-Lagrangian; the eddy viscosity off the ghost pairs
    with ``les_wall_stress: laminar``) plus the body force, the masses' rate and the time-step data;
    with ``budget`` each term's share into the rows of ``tu, tv, trho`` (sph.budget, the split of
    sweeps.evaluate). Outputs outside ``mode`` are set to 0, as in a fresh rates.Rates."""
    n = out_x.size
    h = prm[P_H]
    r2max = prm[P_R] * prm[P_R]
    rho0 = prm[P_RHO0]
    c0 = prm[P_C0]
    nu = prm[P_NU]
    diff = sw[S_DIFF]
    ql = sw[S_QL] != 0
    mu = rho0 * nu
    kart = rho0 * prm[P_ALPHA] * h * c0
    dhc = prm[P_DELTA] * h * c0
    tic = sw[S_TIC] != 0
    do_cont = mode != MODE_MOMENTUM
    do_mom = mode != MODE_CONTINUITY
    mass_flux = sw[S_MF] != 0
    wall_eddy = sw[S_LWX] == 0  # sph.settings les_wall_stress: "ghost" (0) or "laminar" (1)
    for i in range(cuda.grid(1), n, cuda.gridsize(1)):
        xi = X[i]
        yi = Y[i]
        rhoi = RHO[i]
        pi_ = P[i]
        ui = U[i]
        vi = V[i]
        duxi = DUX[i]
        duyi = DUY[i]
        uhi = ui + duxi
        vhi = vi + duyi
        cont = 0.0
        qlm = 0.0
        dif = 0.0
        apx = 0.0
        apy = 0.0
        avx = 0.0
        avy = 0.0
        aqx = 0.0
        aqy = 0.0
        dmax = 0.0
        # energy budget split (sweeps.evaluate): ghost pairs' pressure and viscous sums, viscous sums
        # without their coefficient, the divergence of u and the quasi-Lagrangian flux
        gpx = 0.0
        gpy = 0.0
        gvx = 0.0
        gvy = 0.0
        bfx = 0.0
        bfy = 0.0
        bgx = 0.0
        bgy = 0.0
        bdiv = 0.0
        bwdiv = 0.0
        bflux = 0.0
        for q in range(cnt[i]):
            j = nbr[q * n + i]
            dx = X[j] - xi
            dy = Y[j] - yi
            r2 = dx * dx + dy * dy
            if r2 >= r2max:
                continue
            r = math.sqrt(r2)
            f = grad_factor(r, h)
            vj = VOL[j]
            gx = -f * dx
            gy = -f * dy
            if do_cont:
                cont += mass_pair(rhoi, U[j] + DUX[j] - uhi, V[j] + DUY[j] - vhi, gx, gy, vj)
                if budget:
                    div = mass_pair(rhoi, U[j] - ui, V[j] - vi, gx, gy, vj)
                    if j >= n:
                        bwdiv += div
                    else:
                        bdiv += div
                if ql:
                    flux = ql_mass_pair(rhoi, RHO[j], duxi, duyi, DUX[j], DUY[j], gx, gy, vj)
                    cont += flux
                    if budget:
                        bflux += flux
                    if mass_flux:
                        qlm += flux
                if diff == 1:
                    dif += diffusion_molteni_pair(rhoi, RHO[j], f, vj)
                elif diff == 2:
                    dif += diffusion_antuono_pair(rhoi, RHO[j], GRX[i], GRY[i], GRX[j], GRY[j], dx, dy, f, vj)
                elif diff == 3:
                    dij = harmonic_mean(NUD[i], NUD[j])
                    if dij > 0.0:
                        dif += dij * diffusion_antuono_pair(rhoi, RHO[j], GRX[i], GRY[i], GRX[j], GRY[j], dx, dy, f, vj)
            if do_mom:
                if ql:
                    qx, qy = ql_momentum_pair(ui, vi, U[j], V[j], duxi, duyi, DUX[j], DUY[j], gx, gy, vj)
                    aqx += qx
                    aqy += qy
                fp = pressure_pair(pi_, P[j], tic) * vj
                apx -= fp * gx
                apy -= fp * gy
                nut = 0.5 * (NUT[i] + NUT[j]) if wall_eddy or j < n else 0.0
                if diff == 3:
                    dmax = max(dmax, harmonic_mean(NUD[i], NUD[j]))
                kmu = VISCOUS_K * (mu + rho0 * nut) + kart
                pv = viscous_pair(kmu, UN[j] - ui, VN[j] - vi, dx, dy, r2) * vj
                avx += pv * gx
                avy += pv * gy
                if budget:
                    base = viscous_pair(1.0, UN[j] - ui, VN[j] - vi, dx, dy, r2) * vj
                    if j >= n:
                        gpx -= fp * gx
                        gpy -= fp * gy
                        gvx += pv * gx
                        gvy += pv * gy
                        bgx += base * gx
                        bgy += base * gy
                    else:
                        bfx += base * gx
                        bfy += base * gy
        if do_cont:
            out_x[i] = uhi
            out_y[i] = vhi
            out_rho[i] = cont + (dhc * dif if diff == 1 or diff == 2 else dif)
            out_m[i] = VOL[i] * qlm if mass_flux else 0.0
            if budget:
                diffusion = dhc * dif if diff == 1 or diff == 2 else dif
                trho[C_DIVERGENCE, i] = bdiv
                trho[C_WALL_DIVERGENCE, i] = bwdiv
                trho[C_SHIFT_FLUX, i] = bflux
                trho[C_DIFFUSION, i] = diffusion
                trho[C_SHIFT_DIVERGENCE, i] = out_rho[i] - diffusion - bflux - bdiv - bwdiv
        else:
            out_x[i] = 0.0
            out_y[i] = 0.0
            out_rho[i] = 0.0
            out_m[i] = 0.0
            if budget:
                for k in range(N_CONTINUITY_TERMS):
                    trho[k, i] = 0.0
        if do_mom:
            ax = (apx + avx + rho0 * aqx) / rhoi + fx
            ay = (apy + avy + rho0 * aqy) / rhoi + fy
            out_u[i] = ax
            out_v[i] = ay
            acc2[i] = ax * ax + ay * ay
            if budget:
                # the pair coefficient is K mu + kart (fixed) + K rho0 nu_T,ij (per pair): the fixed
                # parts from the coefficient-free sums, the eddy part by difference (sweeps.evaluate)
                inv = 1.0 / rhoi
                klam = VISCOUS_K * mu * inv
                kar = kart * inv
                tu[M_PRESSURE, i] = (apx - gpx) * inv
                tv[M_PRESSURE, i] = (apy - gpy) * inv
                tu[M_WALL_PRESSURE, i] = gpx * inv
                tv[M_WALL_PRESSURE, i] = gpy * inv
                tu[M_LAMINAR, i] = klam * bfx
                tv[M_LAMINAR, i] = klam * bfy
                tu[M_WALL_LAMINAR, i] = klam * bgx
                tv[M_WALL_LAMINAR, i] = klam * bgy
                tu[M_ARTIFICIAL, i] = kar * bfx
                tv[M_ARTIFICIAL, i] = kar * bfy
                tu[M_WALL_ARTIFICIAL, i] = kar * bgx
                tv[M_WALL_ARTIFICIAL, i] = kar * bgy
                tu[M_WALL_EDDY, i] = gvx * inv - (klam + kar) * bgx
                tv[M_WALL_EDDY, i] = gvy * inv - (klam + kar) * bgy
                tu[M_EDDY, i] = (avx - gvx) * inv - (klam + kar) * bfx
                tv[M_EDDY, i] = (avy - gvy) * inv - (klam + kar) * bfy
                tu[M_SHIFTING, i] = rho0 * aqx * inv
                tv[M_SHIFTING, i] = rho0 * aqy * inv
            nmax = nu + NUT[i]
            if kart / (VISCOUS_K * rho0) > nmax:
                nmax = kart / (VISCOUS_K * rho0)
            numax[i] = nmax
            nudmax[i] = dhc if diff == 1 or diff == 2 else dmax
        else:
            out_u[i] = 0.0
            out_v[i] = 0.0
            acc2[i] = 0.0
            numax[i] = 0.0
            nudmax[i] = 0.0
            if budget:
                for k in range(N_MOMENTUM_TERMS):
                    tu[k, i] = 0.0
                    tv[k, i] = 0.0


# ------------------------------------------------------------------ integrator arithmetic
@cuda.jit
def axpy5(x, y, u, v, rho, kx, ky, ku, kv, krho, scale, ox, oy, ou, ov, orho):
    """o = s + scale k for the five state arrays (integrators._axpy)."""
    for i in range(cuda.grid(1), x.size, cuda.gridsize(1)):
        ox[i] = x[i] + scale * kx[i]
        oy[i] = y[i] + scale * ky[i]
        ou[i] = u[i] + scale * ku[i]
        ov[i] = v[i] + scale * kv[i]
        orho[i] = rho[i] + scale * krho[i]


@cuda.jit
def rk4_accumulate(kx, ky, ku, kv, krho, km, weight, first, ax, ay, au, av, arho, am):
    """a = k (first stage) or a + weight k: the RK4 sum k1 + 2 k2 + 2 k3 in the CPU's order."""
    for i in range(cuda.grid(1), kx.size, cuda.gridsize(1)):
        if first:
            ax[i] = kx[i]
            ay[i] = ky[i]
            au[i] = ku[i]
            av[i] = kv[i]
            arho[i] = krho[i]
            am[i] = km[i]
        else:
            ax[i] = ax[i] + weight * kx[i]
            ay[i] = ay[i] + weight * ky[i]
            au[i] = au[i] + weight * ku[i]
            av[i] = av[i] + weight * kv[i]
            arho[i] = arho[i] + weight * krho[i]
            am[i] = am[i] + weight * km[i]


@cuda.jit
def rk4_finish(x, y, u, v, rho, kx, ky, ku, kv, krho, km, ax, ay, au, av, arho, am, w, ox, oy, ou, ov, orho, mrate):
    """o = s + dt/6 (k1 + 2 k2 + 2 k3 + k4) (integrators.RK4.step) and the step's mass rate
    (k1 + 2 k2 + 2 k3 + k4).dm / 6."""
    for i in range(cuda.grid(1), x.size, cuda.gridsize(1)):
        ox[i] = x[i] + w * (ax[i] + kx[i])
        oy[i] = y[i] + w * (ay[i] + ky[i])
        ou[i] = u[i] + w * (au[i] + ku[i])
        ov[i] = v[i] + w * (av[i] + kv[i])
        orho[i] = rho[i] + w * (arho[i] + krho[i])
        mrate[i] = (am[i] + km[i]) / 6.0


@cuda.jit
def advance_mass(mass, mrate, dt):
    """m += dt dm/dt after the step (solver.Simulation.step: the stages saw the step's start masses)."""
    for i in range(cuda.grid(1), mass.size, cuda.gridsize(1)):
        mass[i] = mass[i] + dt * mrate[i]


@cuda.jit
def verlet_kick(u, v, du, dv, half_dt, ou, ov):
    """u_half = u + dt/2 a (integrators.Verlet.step)."""
    for i in range(cuda.grid(1), u.size, cuda.gridsize(1)):
        ou[i] = u[i] + half_dt * du[i]
        ov[i] = v[i] + half_dt * dv[i]


@cuda.jit
def verlet_drift(x, y, rho, kx, ky, krho, dt, ox, oy, orho):
    """(x, rho)_n+1 = (x, rho)_n + dt rates(x_n, u_half, rho_n) (integrators.Verlet.step)."""
    for i in range(cuda.grid(1), x.size, cuda.gridsize(1)):
        ox[i] = x[i] + dt * kx[i]
        oy[i] = y[i] + dt * ky[i]
        orho[i] = rho[i] + dt * krho[i]


@cuda.jit
def reflect(x, y, u, v, length, height, depth, carried, ldx, ldy, ldu, ldv, terms, tu, tv, ctrl):
    """walls.reflect_crossings on the device: mirror a particle at most ``depth`` beyond a wall back,
    with its normal velocity and (``carried``: Verlet) the x or y components of its carried rates,
    their budget terms too with ``terms`` (rates.Rates.mirrored)."""
    for i in range(cuda.grid(1), x.size, cuda.gridsize(1)):
        x[i], u[i], flip_x = _mirror_back(x[i], u[i], length, depth)
        y[i], v[i], flip_y = _mirror_back(y[i], v[i], height, depth)
        if carried and flip_x:
            ldx[i] = -ldx[i]
            ldu[i] = -ldu[i]
            if terms:
                for k in range(tu.shape[0]):
                    tu[k, i] = -tu[k, i]
        if carried and flip_y:
            ldy[i] = -ldy[i]
            ldv[i] = -ldv[i]
            if terms:
                for k in range(tv.shape[0]):
                    tv[k, i] = -tv[k, i]
        if flip_x or flip_y:
            cuda.atomic.add(ctrl, C_REFLECT, 1)


@cuda.jit
def gather(src, order, dst):
    """dst = src[order] (re-sorting the particles in memory)."""
    for i in range(cuda.grid(1), order.size, cuda.gridsize(1)):
        dst[i] = src[order[i]]


@cuda.jit
def mark_permutation(order, ctrl):
    """ctrl[C_PERM] = 1 when ``order`` moves some particle (zeroed before by set_ctrl)."""
    for i in range(cuda.grid(1), order.size, cuda.gridsize(1)):
        if order[i] != i:
            ctrl[C_PERM] = 1


@cuda.jit
def set_ctrl(ctrl, slot, value, from_slot):
    """ctrl[slot] = ctrl[from_slot] (from_slot >= 0) or ``value`` (one thread)."""
    if cuda.grid(1) == 0:
        ctrl[slot] = ctrl[from_slot] if from_slot >= 0 else value


# ------------------------------------------------------------------ energy budget (sph.budget)
@cuda.jit
def reduce_power(tu, tv, trho, mass, u, v, rho_a, rho_b, mean, dy, p_coef, rho0, momentum, continuity, partials):
    """Block sums of budget._raw_power's per-particle products: m u.a_k per momentum row (with
    ``momentum``), m p/rho^2 drho_k per continuity row and m (dy - v) (with ``continuity``), m u
    (the frame's, with ``momentum``); rho is rho_a, or (rho_a + rho_b)/2 with ``mean`` (Verlet's drift)."""
    sh = cuda.shared.array((N_RAW, TPB), dtype=float64)
    tid = cuda.threadIdx.x
    for q in range(N_RAW):
        sh[q, tid] = 0.0
    for i in range(cuda.grid(1), mass.size, cuda.gridsize(1)):
        mi = mass[i]
        if momentum:
            mu_ = mi * u[i]
            mv_ = mi * v[i]
            for k in range(N_MOMENTUM_TERMS):
                sh[k, tid] += mu_ * tu[k, i] + mv_ * tv[k, i]
            sh[R_FRAME, tid] += mu_
        if continuity:
            rho = 0.5 * (rho_a[i] + rho_b[i]) if mean else rho_a[i]
            w = mi * p_coef * (rho - rho0) / (rho * rho)
            for k in range(N_CONTINUITY_TERMS):
                sh[N_MOMENTUM_TERMS + k, tid] += w * trho[k, i]
            sh[R_TRANSPORT, tid] += mi * (dy[i] - v[i])
    _block_reduce(sh, N_RAW, tid, True)
    _store(sh, N_RAW, tid, partials, cuda.blockIdx.x)


@cuda.jit
def stage_power(sums, slot, gravity, fx, momentum, continuity, weight, first, acc):
    """acc = (0 if ``first`` else acc) + weight p, p the raw power vector of one stage from the block
    sums at sums[slot:] (budget._raw_power: the frame's times fx, the transport's times g)."""
    if cuda.grid(1) != 0:
        return
    for k in range(N_RAW):
        p = sums[slot + k]
        if k == R_FRAME:
            p = fx * p if momentum else 0.0
        elif k == R_TRANSPORT:
            p = gravity * p if continuity else 0.0
        acc[k] = (0.0 if first else acc[k]) + weight * p


@cuda.jit
def add_budget(budget, acc, scale, drift, drift_scale):
    """budget += scale acc (RK4: dt/6 times the weighted stages) or, with ``drift_scale`` > 0,
    budget += scale (drift_scale acc + drift) (Verlet: dt (kicks/2 + drift)); NaN stays NaN."""
    if cuda.grid(1) != 0:
        return
    for k in range(N_RAW):
        energy = scale * (drift_scale * acc[k] + drift[k]) if drift_scale > 0.0 else scale * acc[k]
        budget[k] = budget[k] + energy


@cuda.jit
def reduce_mass_energy(mrate, u, v, y, rho, gravity, c2, rho0, partials):
    """Block sums of dm/dt (|u|^2/2 + g y + e(rho)): the mass flux's power (Simulation._mass_energy_rate)."""
    sh = cuda.shared.array((1, TPB), dtype=float64)
    tid = cuda.threadIdx.x
    sh[0, tid] = 0.0
    for i in range(cuda.grid(1), mrate.size, cuda.gridsize(1)):
        e = c2 * (math.log(rho[i] / rho0) + rho0 / rho[i] - 1.0)
        sh[0, tid] += mrate[i] * (0.5 * (u[i] * u[i] + v[i] * v[i]) + gravity * y[i] + e)
    _block_reduce(sh, 1, tid, True)
    _store(sh, 1, tid, partials, cuda.blockIdx.x)


@cuda.jit
def add_mass_energy(sums, slot, dt, out):
    """out += dt sum (one thread)."""
    if cuda.grid(1) == 0:
        out[0] = out[0] + dt * sums[slot]


# ------------------------------------------------------------------ probe samples (solver.Simulation._sample)
@cuda.jit
def reduce_column(X, VOL, n, ctrl, gmx, gmy, px, h, partials):
    """Block sums of V_j w1(x_p - x_j) over the fluid and the side-wall ghosts (probes.column_heights;
    kernels.line_kernel with its table, a global: constant memory on the device): the column-volume
    level at the probe x ``px`` (m)."""
    sh = cuda.shared.array((1, TPB), dtype=float64)
    tid = cuda.threadIdx.x
    sh[0, tid] = 0.0
    for k in range(cuda.grid(1), n + ctrl[C_NG], cuda.gridsize(1)):
        if k < n or (gmx[k - n] != 0 and gmy[k - n] == 0):
            sh[0, tid] += line_kernel(X[k] - px, h, LINE_KERNEL_TABLE) * VOL[k]
    _block_reduce(sh, 1, tid, True)
    _store(sh, 1, tid, partials, cuda.blockIdx.x)


# the state's diagnostics: maxima, then sums
D_DEVIATION, D_SPEED2, D_RATIO, D_NEG_RATIO = 0, 1, 2, 3
D_KINETIC, D_POTENTIAL, D_COMPRESSIBLE, D_VOLUME, D_SURFACE = 0, 1, 2, 3, 4
N_DIAG_MAX, N_DIAG_SUM = 4, 5


@cuda.jit
def reduce_state_max(u, v, rho, mass, ids, mass0, rho0, partials):
    """Block maxima of |rho/rho0 - 1|, |u|^2 and m/m0 and -m/m0 (m0: the particle's initial mass,
    by lattice id): the diagnostics max_density_deviation, max_speed, mass_ratio_max, mass_ratio_min."""
    sh = cuda.shared.array((N_DIAG_MAX, TPB), dtype=float64)
    tid = cuda.threadIdx.x
    for q in range(N_DIAG_MAX):
        sh[q, tid] = -math.inf
    for i in range(cuda.grid(1), u.size, cuda.gridsize(1)):
        ratio = mass[i] / mass0[ids[i]]
        sh[D_DEVIATION, tid] = max(sh[D_DEVIATION, tid], abs(rho[i] / rho0 - 1.0))
        sh[D_SPEED2, tid] = max(sh[D_SPEED2, tid], u[i] * u[i] + v[i] * v[i])
        sh[D_RATIO, tid] = max(sh[D_RATIO, tid], ratio)
        sh[D_NEG_RATIO, tid] = max(sh[D_NEG_RATIO, tid], -ratio)
    _block_reduce(sh, N_DIAG_MAX, tid, False)
    _store(sh, N_DIAG_MAX, tid, partials, cuda.blockIdx.x)


@cuda.jit
def reduce_state_sum(u, v, y, rho, mass, surface, rho0, partials):
    """Block sums of m |u|^2, m y, m (ln(rho/rho0) + rho0/rho - 1), m/rho and the surface flags: the
    diagnostics kinetic, potential and compressible energy (before their factors 1/2, g, c0^2),
    volume and free_surface_particles."""
    sh = cuda.shared.array((N_DIAG_SUM, TPB), dtype=float64)
    tid = cuda.threadIdx.x
    for q in range(N_DIAG_SUM):
        sh[q, tid] = 0.0
    for i in range(cuda.grid(1), u.size, cuda.gridsize(1)):
        m = mass[i]
        sh[D_KINETIC, tid] += m * (u[i] * u[i] + v[i] * v[i])
        sh[D_POTENTIAL, tid] += m * y[i]
        sh[D_COMPRESSIBLE, tid] += m * (math.log(rho[i] / rho0) + rho0 / rho[i] - 1.0)
        sh[D_VOLUME, tid] += m / rho[i]
        sh[D_SURFACE, tid] += float(surface[i])
    _block_reduce(sh, N_DIAG_SUM, tid, True)
    _store(sh, N_DIAG_SUM, tid, partials, cuda.blockIdx.x)
