"""The closed forms of lipm.py against numerical integration and against each other."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from lipm_push_env import lipm

G = 9.81
RTOL = 1e-10
ATOL = 1e-12


def integrate(acceleration, x0, v0, t_end):
    """(x, v) at t_end of x'' = acceleration(x), by an adaptive RK at tight tolerance."""
    sol = solve_ivp(
        lambda _t, y: [y[1], acceleration(y[0])], (0.0, t_end), [x0, v0], method="DOP853", rtol=1e-12, atol=1e-14
    )
    return sol.y[0, -1], sol.y[1, -1]


@pytest.fixture
def rng():
    return np.random.default_rng(20261212)


def test_lipm_state_matches_integration(rng):
    for _ in range(20):
        x0, v0 = rng.uniform(-0.2, 0.2), rng.uniform(-0.8, 0.8)
        z_b, t = rng.uniform(0.3, 1.0), rng.uniform(0.0, 1.5)
        x, v = lipm.lipm_state(x0, v0, t, z_b)
        xi, vi = integrate(lambda x_: G / z_b * x_, x0, v0, t)
        assert x == pytest.approx(xi, rel=RTOL, abs=ATOL)
        assert v == pytest.approx(vi, rel=RTOL, abs=ATOL)


def test_lipm_state_broadcasts():
    x, v = lipm.lipm_state(np.array([-0.05, 0.0, 0.05]), 0.3, np.array([[0.0], [0.5]]), 0.6)
    assert x.shape == v.shape == (2, 3)
    np.testing.assert_array_equal(x[0], [-0.05, 0.0, 0.05])
    x_one, _ = lipm.lipm_state(0.05, 0.3, 0.5, 0.6)
    assert x[1, 2] == pytest.approx(x_one, rel=1e-15)


def test_orbital_energy_is_constant_along_lipm_trajectory(rng):
    x0, v0, z_b = -0.07, 0.4, 0.55
    t = np.sort(rng.uniform(0.0, 2.0, 50))
    x, v = lipm.lipm_state(x0, v0, t, z_b)
    energy = lipm.orbital_energy(x, v, z_b)
    np.testing.assert_allclose(energy, 0.5 * v0**2 - 0.5 * G / z_b * x0**2, rtol=1e-9)


@pytest.mark.parametrize(
    "kwargs, name",
    [
        (dict(x0=0.0, v0=0.1, t=0.1, z_b=0.0), "z_b"),
        (dict(x0=0.0, v0=0.1, t=0.1, z_b=-0.5), "z_b"),
        (dict(x0=0.0, v0=0.1, t=-0.1, z_b=0.5), "t"),
        (dict(x0=np.nan, v0=0.1, t=0.1, z_b=0.5), "x0"),
        (dict(x0=0.0, v0=np.inf, t=0.1, z_b=0.5), "v0"),
        (dict(x0=0.0, v0=0.1, t=0.1, z_b=0.5, g=0.0), "g"),
        (dict(x0=0.0, v0=0.1, t=np.array([0.1, -0.1]), z_b=0.5), "t"),
    ],
)
def test_lipm_state_rejects_invalid_input(kwargs, name):
    with pytest.raises(ValueError, match=rf"^{name} must be"):
        lipm.lipm_state(**kwargs)
