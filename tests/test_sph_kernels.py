"""Wendland C2 kernel: normalisation, derivative, lattice moments, and the viscous operator that pins K.

Reference lattice values are the independent numpy numbers of docs/solver.md 2 and 12.1.
"""

import math

import numpy as np
import pytest
from scipy.integrate import quad

from campaign.sph.kernels import LINE_KERNEL_TABLE, grad_factor, kernel_dwdr, kernel_w, line_kernel
from campaign.sph.terms.continuity import diffusion_molteni_pair
from campaign.sph.terms.momentum import VISCOUS_K, viscous_pair


def lattice_neighbours(ratio, dr=1.0):
    """Offsets d = r_j - r_i of an infinite square lattice within the support 2h, h = ratio dr."""
    h = ratio * dr
    k = int(2 * ratio) + 2
    ii, jj = np.meshgrid(np.arange(-k, k + 1), np.arange(-k, k + 1), indexing="ij")
    d = np.stack([ii.ravel(), jj.ravel()], axis=1) * dr
    r = np.hypot(d[:, 0], d[:, 1])
    keep = (r < 2 * h) & (r > 0)
    return d[keep], r[keep], h


@pytest.mark.parametrize("h", [0.5, 0.0175])
def test_kernel_integrates_to_one(h):
    total, _ = quad(lambda r: kernel_w(r, h) * 2 * math.pi * r, 0.0, 2 * h, epsabs=1e-13)
    assert total == pytest.approx(1.0, abs=1e-6)
    assert kernel_w(2 * h, h) == 0.0 and kernel_w(3 * h, h) == 0.0


def test_derivative_matches_finite_differences():
    h = 0.3
    for r in np.linspace(0.01, 0.59, 13):
        eps = 1e-6
        fd = (kernel_w(r + eps, h) - kernel_w(r - eps, h)) / (2 * eps)
        assert kernel_dwdr(r, h) == pytest.approx(fd, rel=1e-6, abs=1e-9)
        assert grad_factor(r, h) == pytest.approx(kernel_dwdr(r, h) / r, rel=1e-12)


@pytest.mark.parametrize("ratio, sum_w, m_diag, n_nb", [(2.0, 1.0012, 0.9992, 44), (1.33, 1.0090, 0.979, 20)])
def test_lattice_moments(ratio, sum_w, m_diag, n_nb):
    d, r, h = lattice_neighbours(ratio)
    assert d.shape[0] == n_nb
    w = np.array([kernel_w(x, h) for x in r])
    f = np.array([grad_factor(x, h) for x in r])
    grad = -f[:, None] * d  # grad_i W_ij = -F (r_j - r_i)
    assert kernel_w(0.0, h) + w.sum() == pytest.approx(sum_w, abs=6e-4)
    np.testing.assert_allclose(grad.sum(axis=0), 0.0, atol=1e-13)
    m = np.einsum("ka,kb->ab", d, grad)
    np.testing.assert_allclose(m, m_diag * np.eye(2), atol=6e-4)


def test_brookshaw_laplacian_of_x_squared():
    """The solver's pair function (terms.continuity.diffusion_molteni_pair: -2 (f_j - f_i) F V_j, the
    Brookshaw form) summed over the lattice for f = x^2 at the origin: lap f = 2 sum_j d_x^2 (-F) dr^2
    = 1.998 (exact 2; sph-method.md 12.1's independent numpy value)."""
    d, r, h = lattice_neighbours(2.0)
    lap = sum(diffusion_molteni_pair(0.0, d[k, 0] ** 2, grad_factor(r[k], h), 1.0) for k in range(d.shape[0]))
    assert lap == pytest.approx(1.998, abs=1e-3)
    # the same sum written out here, so a pair function that changed its form would differ
    assert lap == pytest.approx(np.sum(2 * d[:, 0] ** 2 * -np.array([grad_factor(x, h) for x in r])), rel=1e-12)


@pytest.mark.parametrize("field, component, expected", [("y2", 0, 1.92), ("x2", 0, 6.08)])
def test_viscous_operator_pins_k(field, component, expected):
    """K mu pi_ij grad W V with mu = 1, rho = 1 gives lap u + 2 grad div u: 1.92 (exact 2) and 6.08 (6)."""
    d, r, h = lattice_neighbours(2.0)
    assert VISCOUS_K == 8.0
    u = d[:, 1] ** 2 if field == "y2" else d[:, 0] ** 2  # u_x(r_j) - u_x(0), u_y = 0
    acc = np.zeros(2)
    for k in range(d.shape[0]):
        f = grad_factor(r[k], h)
        pv = viscous_pair(VISCOUS_K * 1.0, u[k], 0.0, d[k, 0], d[k, 1], r[k] ** 2)
        acc += pv * (-f * d[k])
    assert acc[component] == pytest.approx(expected, abs=0.01)
    assert acc[1] == pytest.approx(0.0, abs=1e-12)


def test_fused_kernel_matches_the_separate_functions():
    from campaign.sph.kernels import kernel_w_and_factor

    h = 0.02
    for r in np.linspace(0.0, 0.045, 19):
        w, f = kernel_w_and_factor(r, h)
        assert w == pytest.approx(kernel_w(r, h), rel=1e-14, abs=1e-14)
        assert f == pytest.approx(grad_factor(r, h), rel=1e-14, abs=1e-14)


@pytest.mark.parametrize("s", [0.0, 0.3, 1.0, 1.7, 1.99])
def test_line_kernel_is_the_kernel_integrated_along_a_vertical(s):
    """w1(xi) = int W(sqrt(xi^2 + eta^2)) d eta, against scipy's adaptive quadrature of kernel_w."""
    h = 0.07
    xi = s * h
    direct, _ = quad(lambda eta: kernel_w(math.hypot(xi, eta), h), -2 * h, 2 * h, epsabs=1e-12, limit=200)
    # the table's stated accuracy: linear interpolation errs by about 1e-7 of w1(0)
    assert abs(line_kernel(xi, h, LINE_KERNEL_TABLE) - direct) < 1e-7 * line_kernel(0.0, h, LINE_KERNEL_TABLE)
    assert line_kernel(-xi, h, LINE_KERNEL_TABLE) == line_kernel(xi, h, LINE_KERNEL_TABLE)
    assert line_kernel(2 * h, h, LINE_KERNEL_TABLE) == 0.0


def test_line_kernel_integrates_to_one():
    h = 0.0175
    total, _ = quad(lambda xi: line_kernel(xi, h, LINE_KERNEL_TABLE), -2 * h, 2 * h, epsabs=1e-12, limit=400)
    assert total == pytest.approx(1.0, abs=1e-6)


@pytest.mark.parametrize("offset, expected", [(0.0, 4.887e-4), (0.25, -1.45e-5), (0.5, -4.577e-4)])
def test_line_kernel_lattice_sum(offset, expected):
    """dr sum_k w1((k - offset) dr) - 1 at h = 2 dr: the column probe's error on a square lattice,
    by where the probe falls between columns (numpy Gauss-Legendre values, sph.probes docstring)."""
    dr = 0.01
    total = dr * sum(line_kernel((k - offset) * dr, 2 * dr, LINE_KERNEL_TABLE) for k in range(-10, 11))
    assert total - 1.0 == pytest.approx(expected, abs=2e-6)
