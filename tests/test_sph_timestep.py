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


def test_stability_coefficient_at_the_reference_kernel():
    """h/dr = 2: |lambda| h^2 = 6.806, so RK4 is stable up to 0.102 R^2 / nu; the reference
    study's 0.031 and the default density-diffusion coefficient 0.05 lie below it."""
    assert laplacian_spectral_radius(2.0) == pytest.approx(6.8063, abs=1e-4)
    c_rk4 = laplacian_stability_coefficient(2.0, RK4_INTERVAL)
    assert c_rk4 == pytest.approx(0.1023, abs=1e-4)
    assert laplacian_stability_coefficient(2.0, RK4_INTERVAL, "smoothing") == pytest.approx(4 * c_rk4)
    # the amplification of the checkerboard mode over one RK4 step of dt = C R^2 / nu
    for c, stable in [(0.05, True), (0.99 * c_rk4, True), (1.01 * c_rk4, False)]:
        z = -laplacian_spectral_radius(2.0) * 4.0 * c  # -|lambda| nu dt, dt = C R^2 / nu = 4 C h^2 / nu
        assert (abs(_rk4_amplification(z)) < 1.0) is stable


def test_bounds_and_the_limiting_one():
    b = time_step_bound(0.02, 20.0, 1.0, 4.0, 1e-6, 0.1, 0.6, 0.3, 0.031, 0.05)
    assert b.acoustic == pytest.approx(0.6 * 0.02 / 21.0)
    assert b.force == pytest.approx(0.3 * math.sqrt(0.02 / 4.0))
    assert b.viscous == pytest.approx(0.031 * 0.02**2 / 1e-6)
    assert b.diffusion == pytest.approx(0.05 * 0.02**2 / 0.1)
    assert b.limiting == "diffusion" and b.dt == b.diffusion
    calm = time_step_bound(0.02, 20.0, 1.0, 0.0, 1e-6, 0.0, 0.6, 0.3, 0.031, 0.05)
    assert calm.force == math.inf and calm.diffusion == math.inf and calm.limiting == "acoustic"
