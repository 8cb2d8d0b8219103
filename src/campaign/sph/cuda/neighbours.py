"""Neighbour search, wall ghosts and memory sorting on the device (docs/solver.md 8.3, 14).

A cell-sorted, GPU-built cell list: every point (fluid and ghost) gets its cell (side R + skin,
row-major from (-reach, -reach), clamped into the border cells as in ``sph.neighbours.cell_lists``),
a counting sort by cell (atomic histogram, a one-block prefix sum, atomic placement) and then, per
cell, an insertion sort by the point's key, so that the candidates of each particle come cell by
cell and, within a cell, in the CPU's index order: the sums over neighbours run in the CPU's order.
The key of fluid particle i is i; a ghost's is n + 3 parent + r, r its rank among its parent's
ghosts in the order of ``walls.build_ghosts`` (the ghost slots themselves are taken with an atomic
counter, in no fixed order). Candidates within R + skin go to a fixed-width table, ``nbr[q * n + i]``;
a particle with more than the width raises the overflow counter, and the backend grows the table
and repeats the step.

Every build kernel reads the rebuild flag ``ctrl[C_REBUILD]`` and returns at once when it is 0, so
the Verlet-list decision (``kernels.reduce_displacement``, ``kernels.decide_rebuild``) stays on the
device. ``strip_keys`` with the same bucket sort gives ``sph.neighbours.strip_order`` (column by
column, then by y, ties by index).
"""

from __future__ import annotations

import math

from numba import cuda, int64

from campaign.sph.cuda.kernels import C_BUILDS, C_NCAND, C_NG, C_OVERFLOW, C_REBUILD
from campaign.sph.walls import ghost_position

SCAN_THREADS = 1024
"""Most threads of the one-block prefix sum over the buckets (its shared array's size)."""


@cuda.jit
def begin_build(x, y, xb, yb, copy, ctrl, counts):
    """Start a build (when flagged): the build positions (the current ones, unless ``copy`` is 0: a
    restart builds from the positions its checkpoint recorded) and an empty cell histogram."""
    if ctrl[C_REBUILD] == 0:
        return
    for k in range(cuda.grid(1), max(x.size, counts.size), cuda.gridsize(1)):
        if copy and k < x.size:
            xb[k] = x[k]
            yb[k] = y[k]
        if k < counts.size:
            counts[k] = 0


@cuda.jit
def count_build(ctrl):
    """Count the build and reset the ghost and candidate counters (one thread)."""
    if cuda.grid(1) == 0 and ctrl[C_REBUILD] != 0:
        ctrl[C_BUILDS] += 1
        ctrl[C_NG] = 0
        ctrl[C_NCAND] = 0


@cuda.jit
def build_ghosts(xb, yb, length, height, reach, ctrl, gparent, gmx, gmy, key):
    """walls.build_ghosts on the device: the mirror images of each fluid particle within ``reach`` of
    a wall (across that wall, and across both near a corner), from the build positions."""
    n = xb.size
    for i in range(cuda.grid(1), n, cuda.gridsize(1)):
        if ctrl[C_REBUILD] == 0:
            continue
        xi = xb[i]
        yi = yb[i]
        nxm = (1 if xi < reach else 0) + (1 if xi > length - reach else 0)
        nym = (1 if yi < reach else 0) + (1 if yi > height - reach else 0)
        count = nxm + nym + nxm * nym
        if count == 0:
            continue
        base = cuda.atomic.add(ctrl, C_NG, count)
        r = 0
        for cx in range(1, 3):
            if (cx == 1 and xi < reach) or (cx == 2 and xi > length - reach):
                gparent[base + r] = i
                gmx[base + r] = cx
                gmy[base + r] = 0
                key[n + base + r] = n + 3 * i + r
                r += 1
        for cy in range(1, 3):
            if (cy == 1 and yi < reach) or (cy == 2 and yi > height - reach):
                gparent[base + r] = i
                gmx[base + r] = 0
                gmy[base + r] = cy
                key[n + base + r] = n + 3 * i + r
                r += 1
                for cx in range(1, 3):
                    if (cx == 1 and xi < reach) or (cx == 2 and xi > length - reach):
                        gparent[base + r] = i
                        gmx[base + r] = cx
                        gmy[base + r] = cy
                        key[n + base + r] = n + 3 * i + r
                        r += 1


@cuda.jit
def build_cells(xb, yb, ctrl, gparent, gmx, gmy, length, height, origin, cell, ncx, ncy, X, Y, key, cid, counts):
    """Build positions of every point (fluid, then ghosts as ``neighbours.points_with_ghosts``), its
    cell and the cell histogram (counts[c + 1])."""
    n = xb.size
    if ctrl[C_REBUILD] == 0:
        return
    for k in range(cuda.grid(1), n + ctrl[C_NG], cuda.gridsize(1)):
        if k < n:
            xk = xb[k]
            yk = yb[k]
            key[k] = k
        else:
            p = gparent[k - n]
            xk, yk = ghost_position(xb[p], yb[p], gmx[k - n], gmy[k - n], length, height)
        X[k] = xk
        Y[k] = yk
        cx = min(max(int((xk - origin) / cell), 0), ncx - 1)
        cy = min(max(int((yk - origin) / cell), 0), ncy - 1)
        c = cy * ncx + cx
        cid[k] = c
        cuda.atomic.add(counts, c + 1, 1)


@cuda.jit
def prefix_sum(ctrl, flag_slot, counts, fill):
    """counts = running sum of counts (bucket c's size at c + 1, so counts[c] becomes bucket c's
    start) and fill = counts[:-1], skipped unless ctrl[flag_slot] is set (or flag_slot < 0): one
    block of at most SCAN_THREADS threads, each summing a contiguous chunk, then a scan of the
    chunk totals in shared memory."""
    if flag_slot >= 0 and ctrl[flag_slot] == 0:
        return
    sh = cuda.shared.array(SCAN_THREADS, dtype=int64)
    tid = cuda.threadIdx.x
    nt = cuda.blockDim.x
    m = counts.size
    chunk = (m + nt - 1) // nt
    lo = min(tid * chunk, m)
    hi = min(lo + chunk, m)
    s = 0
    for c in range(lo, hi):
        s += counts[c]
    sh[tid] = s
    cuda.syncthreads()
    if tid == 0:
        run = 0
        for t in range(nt):
            here = sh[t]
            sh[t] = run
            run += here
    cuda.syncthreads()
    run = sh[tid]
    for c in range(lo, hi):
        run += counts[c]
        counts[c] = run
        if c < m - 1:
            fill[c] = run


@cuda.jit
def place(ctrl, flag_slot, npts, cid, fill, items):
    """Counting-sort placement: items[slot] = k with slot taken atomically in k's bucket."""
    if flag_slot >= 0 and ctrl[flag_slot] == 0:
        return
    total = npts + (ctrl[C_NG] if flag_slot >= 0 else 0)
    for k in range(cuda.grid(1), total, cuda.gridsize(1)):
        items[cuda.atomic.add(fill, cid[k], 1)] = k


@cuda.jit
def sort_buckets(ctrl, flag_slot, counts, items, primary, key):
    """Insertion sort of each bucket's items by (primary, key): the atomics' arbitrary placement
    becomes the CPU's deterministic order."""
    if flag_slot >= 0 and ctrl[flag_slot] == 0:
        return
    for c in range(cuda.grid(1), counts.size - 1, cuda.gridsize(1)):
        lo = counts[c]
        hi = counts[c + 1]
        for a in range(lo + 1, hi):
            item = items[a]
            pa = primary[item]
            ka = key[item]
            b = a - 1
            while b >= lo and (primary[items[b]] > pa or (primary[items[b]] == pa and key[items[b]] > ka)):
                items[b + 1] = items[b]
                b -= 1
            items[b + 1] = item


@cuda.jit
def zero_counts(counts):
    """counts = 0 (the strip histogram before a sort)."""
    for k in range(cuda.grid(1), counts.size, cuda.gridsize(1)):
        counts[k] = 0


@cuda.jit
def candidates(X, Y, ctrl, cid, counts, items, ncx, ncy, reach2, width, cnt, nbr):
    """Per fluid particle, the points within R + skin (never itself) over the 3 x 3 cells around its
    own, cell by cell (rows then columns, as sph.neighbours.candidate_lists), into the fixed-width
    table; a count above ``width`` is recorded in ctrl[C_OVERFLOW] (the backend then grows it)."""
    n = cnt.size
    for i in range(cuda.grid(1), n, cuda.gridsize(1)):
        if ctrl[C_REBUILD] == 0:
            continue
        c = cid[i]
        cx0 = c % ncx
        cy0 = c // ncx
        m = 0
        xi = X[i]
        yi = Y[i]
        for cy in range(max(cy0 - 1, 0), min(cy0 + 2, ncy)):
            for cx in range(max(cx0 - 1, 0), min(cx0 + 2, ncx)):
                cc = cy * ncx + cx
                for q in range(counts[cc], counts[cc + 1]):
                    j = items[q]
                    dx = X[j] - xi
                    dy = Y[j] - yi
                    if j != i and dx * dx + dy * dy < reach2:
                        if m < width:
                            nbr[m * n + i] = j
                        m += 1
        cnt[i] = min(m, width)
        cuda.atomic.add(ctrl, C_NCAND, m)
        if m > width:
            cuda.atomic.max(ctrl, C_OVERFLOW, m)


@cuda.jit
def strip_keys(x, y, strip, nstrips, cid, counts, primary, key):
    """Bucket (vertical strip floor(x/strip), clamped) and keys (y, then the memory index) of each
    fluid particle, and the strip histogram (zeroed before): neighbours.strip_order as a bucket sort."""
    for i in range(cuda.grid(1), x.size, cuda.gridsize(1)):
        s = min(max(int(math.floor(x[i] / strip)), 0), nstrips - 1)
        cid[i] = s
        primary[i] = y[i]
        key[i] = i
        cuda.atomic.add(counts, s + 1, 1)

