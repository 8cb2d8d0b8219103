"""Time-step bounds (docs/solver.md 8.2) and the stability limit of the density-diffusion bound."""

import math

import numpy as np
import pytest

from campaign.sph.kernels import grad_factor
from campaign.sph.terms.continuity import diffusion_molteni_pair
from campaign.sph.timestep import laplacian_spectral_radius, laplacian_stability_coefficient, time_step_bound

RK4_INTERVAL = 2.785293563405282  # where |1 + z + z^2/2 + z^3/6 + z^4/24| = 1 on the negative real axis


def _rk4_amplification(z):
    return 1 + z + z**2 / 2 + z**3 / 6 + z**4 / 24


def test_rk4_interval_is_the_edge_of_its_stability_region():
    assert abs(_rk4_amplification(-RK4_INTERVAL)) == pytest.approx(1.0, abs=1e-9)
    assert abs(_rk4_amplification(-0.99 * RK4_INTERVAL)) < 1.0 < abs(_rk4_amplification(-1.01 * RK4_INTERVAL))


@pytest.mark.parametrize("ratio", [1.5, 2.0])
def test_spectral_radius_is_the_solver_operator_on_a_checkerboard(ratio):
    """The closed form equals the continuity equation's own Molteni sum (2 (rho_j - rho_i) F V,
    what every diffusion variant reduces to for a field with no mean gradient) applied to
    f = (-1)^(i+j) on a lattice, at an interior particle: L f_i = -radius / h^2 f_i."""
    dr = 0.01
    h = ratio * dr
    n = 2 * int(math.ceil(2 * ratio)) + 3
    i, j = np.meshgrid(np.arange(n), np.arange(n))
    x = i.ravel() * dr
    y = j.ravel() * dr
    f = np.where((i + j).ravel() % 2 == 0, 1.0, -1.0)
    c = (n // 2) * n + n // 2
    total = 0.0
    for k in range(x.size):
        r = math.hypot(x[k] - x[c], y[k] - y[c])
        if k != c and r < 2 * h:
            total += diffusion_molteni_pair(f[c], f[k], grad_factor(r, h), dr * dr)
    assert total / f[c] * h * h == pytest.approx(-laplacian_spectral_radius(ratio), rel=1e-12)


def _periodic_laplacian(ratio, n=16):
    """The continuity equation's Molteni sum as a matrix on a periodic n x n lattice (dr = 1,
    h = ratio): (L f)_i = sum_j diffusion_molteni_pair(f_i, f_j, F_ij, V_j), each row assembled from
    the solver's pair function applied to unit vectors."""
    h = ratio
    i, j = np.meshgrid(np.arange(n), np.arange(n), indexing="ij")
    x, y = i.ravel().astype(float), j.ravel().astype(float)
    lap = np.zeros((n * n, n * n))
    for a in range(n * n):
        dx = (x - x[a] + n / 2) % n - n / 2  # nearest periodic image
        dy = (y - y[a] + n / 2) % n - n / 2
        r = np.hypot(dx, dy)
        for b in np.flatnonzero((r > 0) & (r < 2 * h)):
            f = grad_factor(float(r[b]), h)
            lap[a, b] += diffusion_molteni_pair(0.0, 1.0, f, 1.0)  # d(L f)_a / d f_b
            lap[a, a] += diffusion_molteni_pair(1.0, 0.0, f, 1.0)  # d(L f)_a / d f_a
    return lap


def test_stability_coefficient_at_the_reference_kernel():
    """h/dr = 2. The spectral radius and the RK4 limit are derived here independently of the closed
    forms: the eigenvalues of the solver's Laplacian on a periodic lattice (numpy), and the largest
    C whose RK4 step dt = C R^2 / nu keeps every eigenmode's amplification <= 1 (bisection). They
    give |lambda| h^2 = 6.806, so RK4 is stable up to 0.102 R^2 / nu; the reference study's 0.031
    and the default density-diffusion coefficient 0.05 lie below it. 6.8063 and 0.1023 are
    regression values of laplacian_spectral_radius / laplacian_stability_coefficient (4 digits)."""
    ratio = 2.0
    h = ratio
    eig = np.linalg.eigvalsh(_periodic_laplacian(ratio))  # symmetric: the pair weight is symmetric
    assert eig.max() < 1e-9  # a diffusion: no growing mode
    radius = -eig.min() * h * h
    assert laplacian_spectral_radius(ratio) == pytest.approx(radius, rel=1e-10)
    assert laplacian_spectral_radius(ratio) == pytest.approx(6.8063, abs=1e-4)  # regression value

    def stable(c):  # dt = C R^2 / nu = 4 C h^2 / nu, z = lambda nu dt
        return np.abs(_rk4_amplification(eig * 4.0 * c * h * h)).max() <= 1.0 + 1e-12

    lo, hi = 0.01, 1.0
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if stable(mid) else (lo, mid)
    c_rk4 = laplacian_stability_coefficient(ratio, RK4_INTERVAL)
    assert c_rk4 == pytest.approx(lo, rel=1e-8)
    assert c_rk4 == pytest.approx(0.1023, abs=1e-4)  # regression value
    assert laplacian_stability_coefficient(ratio, RK4_INTERVAL, "smoothing") == pytest.approx(4 * c_rk4)
    assert stable(0.05) and stable(0.031) and not stable(1.01 * c_rk4)


def test_bounds_and_the_limiting_one():
    b = time_step_bound(0.02, 20.0, 1.0, 4.0, 1e-6, 0.1, 0.6, 0.3, 0.031, 0.05)
    assert b.acoustic == pytest.approx(0.6 * 0.02 / 21.0)
    assert b.force == pytest.approx(0.3 * math.sqrt(0.02 / 4.0))
    assert b.viscous == pytest.approx(0.031 * 0.02**2 / 1e-6)
    assert b.diffusion == pytest.approx(0.05 * 0.02**2 / 0.1)
    assert b.limiting == "diffusion" and b.dt == b.diffusion
    calm = time_step_bound(0.02, 20.0, 1.0, 0.0, 1e-6, 0.0, 0.6, 0.3, 0.031, 0.05)
    assert calm.force == math.inf and calm.diffusion == math.inf and calm.limiting == "acoustic"
