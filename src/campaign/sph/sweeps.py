"""One right-hand-side evaluation of delta-LES-SPH: two fused neighbour sweeps (docs/solver.md 13).

Sweep 1 (per fluid particle, over its candidates within R): renormalisation matrix M, kernel
gradient sum, raw density gradient, the velocity gradients (with no-slip ghosts for the
Smagorinsky |D|, with free-slip ghosts for the |D| of the dynamic density diffusion: like the
continuity equation it must not feel the unresolved wall shear, which at N = 20 made nu_delta ten
times larger next to the walls and collapsed the time step) and the shifting sum; then, still per
particle, L = M^-1, lambda, the normal, the scan test where lambda is ambiguous, |D|, nu_T
(Smagorinsky + van Driest), nu_delta and the shifting velocity with its free-surface rule (the
balanced law then removes the shift's net, terms.shifting.balance).
Ghosts then take their parents' mirrored values (with ``les_wall_stress: laminar`` the ghost pairs'
viscous stress leaves the eddy viscosity out). Sweep 2 sums the rates: continuity (+QL terms,
+density diffusion), momentum (pressure, viscous, QL terms) plus the body force and, with the
mass flux (delta-ALE-SPH), the masses' rate: the QL density flux times the particle's volume.

Numerical parameters travel in two arrays, ``prm`` (floats) and ``sw`` (switches), indexed by the
constants below (compile-time constants for numba); ``campaign.sph.model`` packs them.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from campaign.sph.budget import (C_DIFFUSION, C_DIVERGENCE, C_SHIFT_DIVERGENCE, C_SHIFT_FLUX, C_WALL_DIVERGENCE,
                                  M_ARTIFICIAL, M_EDDY, M_LAMINAR, M_PRESSURE, M_SHIFTING, M_WALL_ARTIFICIAL,
                                  M_WALL_EDDY, M_WALL_LAMINAR, M_WALL_PRESSURE)
from campaign.sph.freesurface import LAMBDA_INTERIOR, LAMBDA_SURFACE, inverse_2x2, min_eigenvalue_sym, scan_covers
from campaign.sph.kernels import grad_factor, kernel_w_and_factor
from campaign.sph.terms.continuity import (
    diffusion_antuono_pair,
    diffusion_molteni_pair,
    harmonic_mean,
    mass_pair,
    ql_mass_pair,
)
from campaign.sph.terms.les import eddy_viscosity, strain_rate_norm, van_driest
from campaign.sph.terms.momentum import VISCOUS_K, pressure_pair, ql_momentum_pair, viscous_pair
from campaign.sph.terms.shifting import (BAND_OFF, LAW_BALANCED, LAW_FLOW, balance, band_rule, flow_speed_ratio,
                                         in_band, shift_rule, shift_weight)
from campaign.sph.walls import fill_extended

__all__ = ["evaluate", "N_PRM", "N_SW", "DIFFUSION_CODES", "MODE_ALL", "MODE_CONTINUITY", "MODE_MOMENTUM"]

# float parameters
P_H, P_R, P_RHO0, P_C0, P_NU, P_DELTA, P_CDELTA, P_CS, P_VDA, P_FILTER = 0, 1, 2, 3, 4, 5, 6, 7, 8, 9
P_ALPHA, P_RT, P_WDR, P_CSH, P_CLIP, P_LENGTH, P_HEIGHT, P_HS = 10, 11, 12, 13, 14, 15, 16, 17
P_NUDCAP, P_USCALE = 18, 19
N_PRM = 20
# switches
S_DIFF, S_LES, S_VD, S_TIC, S_SHIFT, S_QL, S_FSP, S_NT, S_VP, S_MF, S_LWS, S_LWX = 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11
N_SW = 12

DIFFUSION_CODES = {"none": 0, "molteni": 1, "antuono": 2, "les": 3}

MODE_ALL, MODE_CONTINUITY, MODE_MOMENTUM = 0, 1, 2


@njit(cache=True, inline="always")
def _wall_distance(x, y, u, v, length, height):
    """Distance to the nearest wall (m) and the velocity component tangential to it (m/s)."""
    d = x
    ut = v
    if length - x < d:
        d = length - x
    if y < d:
        d = y
        ut = u
    if height - y < d:
        d = height - y
        ut = u
    return max(d, 0.0), ut


@njit(cache=True, parallel=True)
def evaluate(x, y, u, v, rho, mass, parent, mx, my, start, nbr, fx, fy, prm, sw, mode,
             out_x, out_y, out_u, out_v, out_rho, lam, surface, acc2, numax, nudmax, out_m, tu, tv, trho):
    """Rates (dx/dt, dy/dt, du/dt, dv/dt, drho/dt) of the fluid particles into the ``out_*`` arrays.

    ``mode``: MODE_ALL, MODE_CONTINUITY (only dx, dy, drho are filled) or MODE_MOMENTUM (only
    du, dv, acc2, numax), for integrators that use part of an evaluation.

    Also fills ``lam`` (Marrone lambda), ``surface`` (1 on the free surface), ``acc2`` (|a|^2),
    ``numax`` (the particle's momentum diffusivity nu + nu_T or the artificial one, m^2/s) and
    ``nudmax`` (its largest density diffusivity: delta h c0, or the largest pairwise delta_ij of the
    dynamic variant, m^2/s) for the time-step bounds, and with the mass flux switched on (``S_MF``)
    ``out_m``: dm/dt (kg/m/s), the particle's volume times the quasi-Lagrangian flux div(rho du).
    ``fx, fy``: body force at the evaluation time (m/s^2).

    Energy budget (sph.budget): when ``tu``/``tv`` have a column per fluid particle, each momentum
    term's acceleration goes into their rows (budget.M_*: pressure, viscosities, their ghost-pair
    parts, the quasi-Lagrangian term; sum + f = du/dt) and, with ``trho``, each continuity term's
    density rate (budget.C_*; sum = drho/dt). Zero-column arrays skip that work.
    """
    n = x.size
    nt = n + parent.size
    h = prm[P_H]
    r2max = prm[P_R] * prm[P_R]
    rho0 = prm[P_RHO0]
    c0 = prm[P_C0]
    nu = prm[P_NU]
    length = prm[P_LENGTH]
    height = prm[P_HEIGHT]
    hs = prm[P_HS]
    filt = prm[P_FILTER]
    diff = sw[S_DIFF]
    les = sw[S_LES] != 0
    shifting = sw[S_SHIFT] != 0
    balanced = sw[S_SHIFT] == LAW_BALANCED
    ql = sw[S_QL] != 0
    budget = tu.shape[1] == n and n > 0
    shift_scale = flow_speed_ratio(u, v, prm[P_USCALE]) if sw[S_SHIFT] == LAW_FLOW else 1.0
    csh = prm[P_CSH] * shift_scale
    clip = prm[P_CLIP] * shift_scale
    X = np.empty(nt)
    Y = np.empty(nt)
    U = np.empty(nt)
    V = np.empty(nt)
    UN = np.empty(nt)
    VN = np.empty(nt)
    RHO = np.empty(nt)
    P = np.empty(nt)
    VOL = np.empty(nt)
    GRX = np.zeros(nt)
    GRY = np.zeros(nt)
    NUT = np.zeros(nt)
    NUD = np.zeros(nt)
    DUX = np.zeros(nt)
    DUY = np.zeros(nt)
    NX = np.zeros(n)
    NY = np.zeros(n)
    FREE = np.zeros(n if balanced else 0, np.int8)  # balanced law: 1 where no free-surface rule applied
    fill_extended(x, y, u, v, rho, mass, parent, mx, my, length, height, fx, fy, c0, rho0,
                  X, Y, U, V, UN, VN, RHO, P, VOL)
    # the ghost velocity the Smagorinsky strain reads: no-slip (-u) or free-slip (sph.settings les_wall_strain)
    LU, LV = (U, V) if sw[S_LWS] != 0 else (UN, VN)

    # ---- sweep 1: first-order quantities, free surface, shifting
    for i in prange(n):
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
        for q in range(start[i], start[i + 1]):
            j = nbr[q]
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
                du = LU[j] - U[i]
                dv = LV[j] - V[i]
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
        if les:
            dnorm = strain_rate_norm(gxx * lxx + gxy * lxy, gxx * lyx + gxy * lyy,
                                     gyx * lxx + gyy * lxy, gyx * lyx + gyy * lyy)
            damp = 1.0
            if sw[S_VD] != 0:
                yw, ut = _wall_distance(xi, yi, U[i], V[i], length, height)
                damp = van_driest(yw, ut, nu, prm[P_VDA])
            NUT[i] = eddy_viscosity(prm[P_CS], filt, damp, dnorm)
        if diff == 3:
            dnorm = strain_rate_norm(fxx * lxx + fxy * lxy, fxx * lyx + fxy * lyy,
                                     fyx * lxx + fyy * lxy, fyx * lyx + fyy * lyy)
            nud = eddy_viscosity(prm[P_CDELTA], filt, 1.0, dnorm)
            if prm[P_NUDCAP] > 0.0 and nud > prm[P_NUDCAP]:
                nud = prm[P_NUDCAP]
            NUD[i] = nud
        fs = 0
        if lmin <= LAMBDA_SURFACE:
            fs = 1
        elif lmin <= LAMBDA_INTERIOR:
            fs = 1
            for q in range(start[i], start[i + 1]):
                j = nbr[q]
                dx = X[j] - xi
                dy = Y[j] - yi
                if dx * dx + dy * dy < r2max and scan_covers(dx, dy, nx, ny, hs):
                    fs = 0
                    break
        surface[i] = fs
        if shifting:
            DUX[i], DUY[i] = shift_rule(-csh * shx, -csh * shy, clip, lmin,
                                        fs == 1, nx, ny, sw[S_FSP])
            if balanced and (sw[S_FSP] == BAND_OFF or not in_band(lmin, fs == 1)):
                FREE[i] = 1

    # ---- free-surface vicinity: interior particles within R of a surface particle (outside the band)
    # get the vicinity rule (lose the normal part of their shift, or all of it), so shifting cannot
    # push the rows under the surface up through it nor restack them
    if shifting and sw[S_FSP] != 0 and sw[S_VP] != 0:
        for i in prange(n):
            if in_band(lam[i], surface[i] == 1):  # shift_rule applied the band rule already
                continue
            near = False
            for q in range(start[i], start[i + 1]):
                j = nbr[q]
                flag = surface[j] if j < n else surface[parent[j - n]]
                if flag == 1:
                    dx = X[j] - X[i]
                    dy = Y[j] - Y[i]
                    if dx * dx + dy * dy < r2max:
                        near = True
                        break
            if near:
                DUX[i], DUY[i] = band_rule(DUX[i], DUY[i], NX[i], NY[i], sw[S_VP])
                if balanced:
                    FREE[i] = 0
    if balanced:
        balance(DUX[:n], DUY[:n], mass, FREE)

    # ---- ghosts take their parents' first-order fields
    inv_c2 = 1.0 / (c0 * c0)
    for k in range(parent.size):
        p = parent[k]
        g = n + k
        sgx = -1.0 if mx[k] != 0 else 1.0
        sgy = -1.0 if my[k] != 0 else 1.0
        # gradient of rho_g(r_g) = rho_p(mirror of r_g) exp(f.(r_g - r_p)/c0^2), walls.fill_extended
        e = RHO[g] / RHO[p]
        GRX[g] = e * sgx * GRX[p] + (1.0 - sgx) * RHO[g] * fx * inv_c2
        GRY[g] = e * sgy * GRY[p] + (1.0 - sgy) * RHO[g] * fy * inv_c2
        NUT[g] = NUT[p]
        NUD[g] = NUD[p]
        DUX[g] = sgx * DUX[p]
        DUY[g] = sgy * DUY[p]

    # ---- sweep 2: rates
    mu = rho0 * nu
    kart = rho0 * prm[P_ALPHA] * h * c0
    dhc = prm[P_DELTA] * h * c0
    tic = sw[S_TIC] != 0
    do_cont = mode != MODE_MOMENTUM
    do_mom = mode != MODE_CONTINUITY
    mass_flux = sw[S_MF] != 0
    wall_eddy = sw[S_LWX] == 0  # sph.settings les_wall_stress: "ghost" (0) or "laminar" (1)
    for i in prange(n):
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
        # energy budget split (only with ``budget``): the ghost pairs' pressure and viscous sums, the
        # viscous sums without their coefficient (fluid and ghost pairs), the divergence of u and the
        # quasi-Lagrangian flux; the other parts follow at the end by difference
        gpx = gpy = gvx = gvy = bfx = bfy = bgx = bgy = 0.0
        bdiv = bwdiv = bflux = 0.0
        for q in range(start[i], start[i + 1]):
            j = nbr[q]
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
            if mass_flux:
                out_m[i] = VOL[i] * qlm
            if budget:
                diffusion = dhc * dif if diff == 1 or diff == 2 else dif
                trho[C_DIVERGENCE, i] = bdiv
                trho[C_WALL_DIVERGENCE, i] = bwdiv
                trho[C_SHIFT_FLUX, i] = bflux
                trho[C_DIFFUSION, i] = diffusion
                trho[C_SHIFT_DIVERGENCE, i] = out_rho[i] - diffusion - bflux - bdiv - bwdiv
        if do_mom:
            ax = (apx + avx + rho0 * aqx) / rhoi + fx
            ay = (apy + avy + rho0 * aqy) / rhoi + fy
            out_u[i] = ax
            out_v[i] = ay
            acc2[i] = ax * ax + ay * ay
            if budget:
                # the pair coefficient is K mu + kart (fixed) + K rho0 nu_T,ij (per pair): the fixed
                # parts from the coefficient-free sums, the eddy part by difference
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
