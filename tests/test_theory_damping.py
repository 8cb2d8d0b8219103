"""Damping estimates against docs/theory.md 2.4: laminar boundary layers and bulk viscous dissipation."""

import math

import numpy as np
import pytest

from campaign.errors import InputError
from campaign.theory.damping import bulk_damping, laminar_damping


def test_laminar_damping_of_the_seed_tank():
    """Water in the seed tank: xi_1 = 3.8e-4, xi_2 = 2.7e-4, xi_3 = 2.3e-4."""
    np.testing.assert_allclose(laminar_damping(3), [3.8e-4, 2.7e-4, 2.3e-4], atol=0.06e-4)


def test_laminar_damping_scales_with_sqrt_viscosity():
    np.testing.assert_allclose(laminar_damping(4, 4e-6) / laminar_damping(4, 1e-6), 2.0, rtol=1e-12)


def test_bulk_damping():
    """nu_eff = 1e-4 m^2/s gives xi_1 ~ 4e-4; xi_n grows like k_n^2 / sigma_n."""
    xi = bulk_damping(3, 1e-4)
    assert xi[0] == pytest.approx(4e-4, rel=0.01)
    sigma1 = math.sqrt(9.81 * math.pi * math.tanh(0.35 * math.pi))
    assert xi[0] == pytest.approx(2e-4 * math.pi**2 / sigma1, rel=1e-12)
    with pytest.raises(InputError, match="nu"):
        bulk_damping(3, 0.0)
