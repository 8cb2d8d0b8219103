"""The nonlinear multimodal equations (docs/theory.md 3.2-3.3) and their fixed-step RK4 integration.

Three nonlinear modes (Moiseev ordering: beta1 = O(eps^1/3), beta2 = O(eps^2/3), beta3 = O(eps))
plus linear modes 4 .. N, each with modal damping 2 xi sigma_n beta_n':

    beta1'' + sigma1^2 beta1 + d1 (beta1'' beta2 + beta1' beta2') + d2 (beta1'' beta1^2
            + beta1'^2 beta1) + d3 beta2'' beta1                                    = P1 x''
    beta2'' + sigma2^2 beta2 + d4 beta1'' beta1 + d5 beta1'^2                       = 0
    beta3'' + sigma3^2 beta3 + d6 beta1'' beta2 + d7 beta1'' beta1^2 + d8 beta1'^2 beta1
            + d9 beta2'' beta1 + d10 beta1' beta2'                                  = P3 x''
    betan'' + sigman^2 betan                                                        = Pn x''

Two forms of solving for the accelerations:

- "implicit" (as written): the system is linear in the accelerations and is solved exactly;
- "explicit" (consistently truncated): inside the nonlinear terms the accelerations are replaced
  by their leading-order values, a1 = P1 x'' - sigma1^2 b1 - 2 xi sigma1 b1' and
  a2 = -sigma2^2 b2 - 2 xi sigma2 b2' - d4 b1 a1 - d5 b1'^2 (beta2's quadratic forcing is of
  the same order as its linear part, so it stays in a2). Both forms agree to the order of the
  theory; their difference measures what lies beyond it.

Units: beta (m), t (s), x'' (m/s^2). Hot loops are numba-compiled and free of Python objects.
"""

from __future__ import annotations

import numpy as np
from numba import njit

__all__ = ["STATUS_OK", "STATUS_BLOWUP", "STATUS_NONFINITE", "modal_accelerations", "integrate_rk4"]

STATUS_OK = 0
STATUS_BLOWUP = 1
"""|beta_1| exceeded the blow-up limit (docs/theory.md 3.3: 0.8 L)."""
STATUS_NONFINITE = 2
"""The state stopped being finite."""


@njit(cache=True, inline="always")
def modal_accelerations(b, v, xdd, sigma, P, d, xi, explicit, out):
    """Write beta_n'' (m/s^2) of the modal system into ``out`` (one mode per entry).

    ``b``, ``v``: beta_n (m) and beta_n' (m/s); ``xdd``: tank acceleration (m/s^2); ``sigma``,
    ``P``: natural frequencies (rad/s) and forcing coefficients; ``d``: d1..d10; ``xi``: damping
    ratio; ``explicit``: True for the explicit-truncated form.
    """
    b1, b2, b3 = b[0], b[1], b[2]
    v1, v2, v3 = v[0], v[1], v[2]
    s1, s2, s3 = sigma[0], sigma[1], sigma[2]
    r1 = P[0] * xdd - s1 * s1 * b1 - d[0] * v1 * v2 - d[1] * b1 * v1 * v1 - 2.0 * xi * s1 * v1
    r2 = -s2 * s2 * b2 - d[4] * v1 * v1 - 2.0 * xi * s2 * v2
    r3 = P[2] * xdd - s3 * s3 * b3 - d[7] * b1 * v1 * v1 - d[9] * v1 * v2 - 2.0 * xi * s3 * v3
    if explicit:
        a1 = P[0] * xdd - s1 * s1 * b1 - 2.0 * xi * s1 * v1
        a2 = -s2 * s2 * b2 - 2.0 * xi * s2 * v2 - d[3] * b1 * a1 - d[4] * v1 * v1
        out[0] = r1 - d[0] * b2 * a1 - d[1] * b1 * b1 * a1 - d[2] * b1 * a2
        out[1] = r2 - d[3] * b1 * a1
        out[2] = r3 - (d[5] * b2 + d[6] * b1 * b1) * a1 - d[8] * b1 * a2
    else:
        acc1 = (r1 - d[2] * b1 * r2) / (1.0 + d[0] * b2 + (d[1] - d[2] * d[3]) * b1 * b1)
        acc2 = r2 - d[3] * b1 * acc1
        out[0] = acc1
        out[1] = acc2
        out[2] = r3 - (d[5] * b2 + d[6] * b1 * b1) * acc1 - d[8] * b1 * acc2
    for n in range(3, b.size):
        out[n] = P[n] * xdd - sigma[n] * sigma[n] * b[n] - 2.0 * xi * sigma[n] * v[n]


@njit(cache=True)
def integrate_rk4(acc, dt, sigma, P, d, xi, explicit, stride, blowup, beta0, rate0, beta_out, rate_out,
                  status, fail_step):
    """Classical RK4 from beta = ``beta0[s]`` (m), beta' = ``rate0[s]`` (m/s) for every scene (zeros:
    from rest), sampling beta and beta' every ``stride`` steps.

    Per scene ``s``: ``acc[s]`` is x'' at t = k dt[s] / 2, k = 0 .. 2 n_steps (m/s^2);
    ``sigma[s]``, ``P[s]`` (n_modes,) and ``d[s]`` (10,) its coefficients; ``blowup[s]`` the
    |beta_1| limit (m). Writes ``beta_out[s]`` and ``rate_out[s]`` (n_modes, n_steps // stride + 1;
    sample 0 at t = 0), ``status[s]`` (STATUS_*) and ``fail_step[s]`` (the step where it failed,
    else -1); after a failure the remaining samples are NaN.
    """
    n_scenes, n_modes, n_samples = beta_out.shape
    n_steps = (acc.shape[1] - 1) // 2
    for s in range(n_scenes):
        b = beta0[s].copy()
        v = rate0[s].copy()
        bt = np.empty(n_modes)
        vt = np.empty(n_modes)
        k1 = np.empty(n_modes)
        k2 = np.empty(n_modes)
        k3 = np.empty(n_modes)
        k4 = np.empty(n_modes)
        h = dt[s]
        sig = sigma[s]
        pp = P[s]
        dd = d[s]
        status[s] = STATUS_OK
        fail_step[s] = -1
        for n in range(n_modes):
            beta_out[s, n, 0] = b[n]
            rate_out[s, n, 0] = v[n]
        for step in range(n_steps):
            a0 = acc[s, 2 * step]
            am = acc[s, 2 * step + 1]
            a_end = acc[s, 2 * step + 2]
            modal_accelerations(b, v, a0, sig, pp, dd, xi, explicit, k1)
            for n in range(n_modes):
                bt[n] = b[n] + 0.5 * h * v[n]
                vt[n] = v[n] + 0.5 * h * k1[n]
            modal_accelerations(bt, vt, am, sig, pp, dd, xi, explicit, k2)
            for n in range(n_modes):
                bt[n] = b[n] + 0.5 * h * (v[n] + 0.5 * h * k1[n])
                vt[n] = v[n] + 0.5 * h * k2[n]
            modal_accelerations(bt, vt, am, sig, pp, dd, xi, explicit, k3)
            for n in range(n_modes):
                bt[n] = b[n] + h * (v[n] + 0.5 * h * k2[n])
                vt[n] = v[n] + h * k3[n]
            modal_accelerations(bt, vt, a_end, sig, pp, dd, xi, explicit, k4)
            finite = True
            for n in range(n_modes):
                b[n] += h * (v[n] + h * (k1[n] + k2[n] + k3[n]) / 6.0)
                v[n] += h * (k1[n] + 2.0 * k2[n] + 2.0 * k3[n] + k4[n]) / 6.0
                if not (np.isfinite(b[n]) and np.isfinite(v[n])):
                    finite = False
            if not finite or abs(b[0]) > blowup[s]:
                status[s] = STATUS_BLOWUP if finite else STATUS_NONFINITE
                fail_step[s] = step + 1
                first = (step + 1 + stride - 1) // stride
                for j in range(first, n_samples):
                    for n in range(n_modes):
                        beta_out[s, n, j] = np.nan
                        rate_out[s, n, j] = np.nan
                break
            if (step + 1) % stride == 0:
                j = (step + 1) // stride
                for n in range(n_modes):
                    beta_out[s, n, j] = b[n]
                    rate_out[s, n, j] = v[n]
