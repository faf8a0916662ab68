"""The closed forms of lipm.py against numerical integration, finite differences and brute force."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from lipm_push_env.core import lipm

G = 9.81
RTOL = 1e-10
ATOL = 1e-12
# Powers of two keep k / m == g / z_b exact when k = m * (g / z_b), so w_f^2 is exactly zero.
MASSES_KG = (1.0, 2.0, 4.0, 32.0)


def integrate(acceleration, x0, v0, t_end, events=None):
    """solve_ivp of x'' = acceleration(x) from (x0, v0), far tighter than the tests' tolerance."""
    return solve_ivp(
        lambda _t, y: [y[1], acceleration(y[0])],
        (0.0, t_end),
        [x0, v0],
        method="DOP853",
        rtol=1e-12,
        atol=1e-14,
        events=events,
        dense_output=True,
    )


def push_acceleration(x_c, z_b, k, m):
    """Eq. 19 with eq. 21's force, written from the physics rather than from lipm.py."""
    return lambda x: G / z_b * x - k / m * (x - x_c)


def spring_for(regime, z_b, m, rng):
    """A COG stiffness k giving w_f^2 = g/z_b - k/m of the requested sign (or just off zero)."""
    critical = m * (G / z_b)
    if regime == "hyperbolic":
        return rng.uniform(0.0, 0.9) * critical
    if regime == "harmonic":
        return rng.uniform(1.1, 4.0) * critical
    if regime == "parabolic":
        return critical
    return critical * (1.0 + rng.choice([-1.0, 1.0]) * 10.0 ** rng.uniform(-14, -6))  # near zero


def random_contact(rng):
    return rng.uniform(-0.1, 0.1), rng.uniform(-0.5, 0.8), rng.uniform(0.3, 1.0), rng.choice(MASSES_KG)


@pytest.fixture
def rng():
    return np.random.default_rng(20261212)


def assert_state_close(state, sol):
    x_ref, v_ref = sol.y[:, -1]
    scale = max(1.0, abs(x_ref), abs(v_ref))
    assert state[0] == pytest.approx(x_ref, rel=RTOL, abs=ATOL * scale)
    assert state[1] == pytest.approx(v_ref, rel=RTOL, abs=ATOL * scale)


def test_lipm_state_matches_integration(rng):
    for _ in range(20):
        x0, v0 = rng.uniform(-0.2, 0.2), rng.uniform(-0.8, 0.8)
        z_b, t = rng.uniform(0.3, 1.0), rng.uniform(0.0, 1.5)
        assert_state_close(lipm.lipm_state(x0, v0, t, z_b), integrate(lambda x: G / z_b * x, x0, v0, t))


@pytest.mark.parametrize("regime", ["hyperbolic", "parabolic", "near_parabolic", "harmonic"])
def test_push_state_matches_integration(regime, rng):
    for _ in range(15):
        x_c, v_c, z_b, m = random_contact(rng)
        k = spring_for(regime, z_b, m, rng)
        if regime == "parabolic":
            assert G / z_b - k / m == 0.0
        t = rng.uniform(0.0, 1.5)
        sol = integrate(push_acceleration(x_c, z_b, k, m), x_c, v_c, t)
        assert_state_close(lipm.push_state(x_c, v_c, t, z_b, k, m), sol)


def test_push_state_without_spring_is_lipm(rng):
    x_c, v_c, t = -0.04, 0.35, rng.uniform(0.0, 1.0, 10)
    np.testing.assert_allclose(lipm.push_state(x_c, v_c, t, 0.55, 0.0, 35.6), lipm.lipm_state(x_c, v_c, t, 0.55))


def test_push_state_is_smooth_across_the_parabolic_boundary():
    """x(k) near k/m = g/z_b: no jump or cancellation noise, only the smooth dependence on k."""
    x_c, v_c, t, z_b, m = -0.03, 0.4, 1.2, 0.5, 4.0
    critical = m * G / z_b
    rel = np.concatenate([-np.logspace(-4, -15, 40), [0.0], np.logspace(-15, -4, 40)])
    x, v = lipm.push_state(x_c, v_c, t, z_b, critical * (1.0 + rel), m)
    x0, v0 = lipm.push_state(x_c, v_c, t, z_b, critical, m)
    assert x0 == pytest.approx(x_c + v_c * t + 0.5 * critical / m * x_c * t**2, rel=1e-14)
    for values, at_zero in ((x, x0), (v, v0)):
        slope = np.polyfit(rel, values, 1)[0]
        residual = values - (at_zero + slope * rel)
        # second order in rel (~1e-8 at rel = 1e-4) and otherwise rounding only
        assert np.max(np.abs(residual)) < 1e-6 * abs(at_zero)
        assert np.max(np.abs(residual[np.abs(rel) < 1e-8])) < 1e-13 * abs(at_zero)


@pytest.mark.parametrize("s", [4.0, 1e-12, 0.0, -1e-12, -9.0])
def test_affine_flow_scalar_path_matches_integration_and_the_array_path(s, rng):
    """The float path (math module, the control loop's) and the numpy path are the same function."""
    for _ in range(10):
        x0, v0, a = rng.uniform(-0.2, 0.2), rng.uniform(-0.8, 0.8), rng.uniform(-3.0, 3.0)
        t = rng.uniform(0.0, 1.5)
        x, v = lipm.affine_flow(x0, v0, t, s, a)
        assert type(x) is float and type(v) is float
        assert_state_close((x, v), integrate(lambda q: s * q + a, x0, v0, t))
        xs, vs = lipm.affine_flow(x0, v0, np.array([0.0, t]), s, a)
        assert (xs[0], vs[0]) == (pytest.approx(x0, abs=1e-15), pytest.approx(v0, abs=1e-15))
        assert xs[1] == pytest.approx(x, rel=1e-14, abs=1e-15) and vs[1] == pytest.approx(v, rel=1e-14, abs=1e-15)


def test_constant_force_state_matches_integration(rng):
    for _ in range(15):
        x_v, v_v, z_b, m = random_contact(rng)
        f_v, t = rng.uniform(-20.0, 20.0), rng.uniform(0.0, 1.5)
        sol = integrate(lambda x: G / z_b * x - f_v / m, x_v, v_v, t)
        assert_state_close(lipm.constant_force_state(x_v, v_v, t, z_b, f_v, m), sol)


def test_orbit_velocity_makes_the_step_periodic(rng):
    """Integrated over one period from -stride/2, eq. 11's orbit velocity reaches +stride/2 at the
    same speed: the next step starts as this one did."""
    for _ in range(10):
        stride, period, z_b = rng.uniform(0.02, 0.3), rng.uniform(0.3, 1.5), rng.uniform(0.3, 1.0)
        v0 = lipm.orbit_velocity(stride, period, z_b)
        x_end, v_end = integrate(lambda x: G / z_b * x, -0.5 * stride, v0, period).y[:, -1]
        assert x_end == pytest.approx(0.5 * stride, rel=RTOL)
        assert v_end == pytest.approx(v0, rel=RTOL)


def test_orbit_velocity_is_the_coth_form_and_broadcasts():
    stride, period, z_b = np.array([0.05, 0.1, 0.15]), np.array([[0.6], [1.2]]), 0.6
    w = math.sqrt(G / z_b)
    v = lipm.orbit_velocity(stride, period, z_b)
    assert v.shape == (2, 3)
    np.testing.assert_allclose(v, 0.5 * stride * w / np.tanh(0.5 * w * period), rtol=1e-14)
    assert lipm.orbit_velocity(0.0, 1.0, z_b) == 0.0


def test_orbital_energy_is_constant_along_lipm_trajectory(rng):
    x0, v0, z_b = -0.07, 0.4, 0.55
    sol = integrate(lambda x: G / z_b * x, x0, v0, 2.0)
    x, v = sol.sol(np.linspace(0.0, 2.0, 50))
    np.testing.assert_allclose(lipm.orbital_energy(x, v, z_b), 0.5 * v0**2 - 0.5 * G / z_b * x0**2, rtol=1e-9)


@pytest.mark.parametrize("regime", ["hyperbolic", "parabolic", "near_parabolic", "harmonic"])
def test_push_orbital_energy_is_constant_along_trajectory(regime, rng):
    x_c, v_c, z_b, m = random_contact(rng)
    k = spring_for(regime, z_b, m, rng)
    x, v = integrate(push_acceleration(x_c, z_b, k, m), x_c, v_c, 2.0).sol(np.linspace(0.0, 2.0, 50))
    energy = lipm.push_orbital_energy(x, v, x_c, z_b, k, m)
    np.testing.assert_allclose(energy, energy[0], rtol=1e-9, atol=1e-12)
    assert energy[0] == pytest.approx(0.5 * v_c**2 - 0.5 * G / z_b * x_c**2 - 0.5 * k / m * x_c**2, rel=1e-12)


def test_walking_orbital_energy_is_eq_13_before_contact_and_eq_24_with_the_spring():
    x, v, z_b, x_c, k, m = np.array([-0.05, 0.01, 0.04]), np.array([0.3, 0.25, 0.1]), 0.6, -0.02, 150.0, 35.6
    free = 0.5 * v**2 - 0.5 * G / z_b * x**2
    # eq. 24 written out: v^2/2 - (g/z_b - k/m) x^2/2 - (k x_c / m) x
    pushed = 0.5 * v**2 - 0.5 * (G / z_b - k / m) * x**2 - k * x_c / m * x
    np.testing.assert_allclose(lipm.walking_orbital_energy(x, v, z_b), free, rtol=1e-13)
    np.testing.assert_allclose(lipm.walking_orbital_energy(x, v, z_b, (x_c, k, m)), pushed, rtol=1e-13)
    with pytest.raises(ValueError, match="^m must be > 0"):
        lipm.walking_orbital_energy(x, v, z_b, (x_c, k, 0.0))


def test_push_equilibrium_energy_is_the_energy_at_the_saddle(rng):
    for _ in range(10):
        x_c, _, z_b, m = random_contact(rng)
        k = spring_for("hyperbolic", z_b, m, rng)
        x_eq = (k / m * x_c) / (k / m - G / z_b)  # where eq. 19's acceleration vanishes
        assert push_acceleration(x_c, z_b, k, m)(x_eq) == pytest.approx(0.0, abs=1e-12)
        e_equi = lipm.push_equilibrium_energy(x_c, z_b, k, m)
        assert e_equi == pytest.approx(lipm.push_orbital_energy(x_eq, 0.0, x_c, z_b, k, m), rel=1e-10, abs=1e-15)
        h = 1e-6  # a saddle: E_f(x, 0) is stationary there
        e_ahead, e_behind = lipm.push_orbital_energy(x_eq + np.array([h, -h]), 0.0, x_c, z_b, k, m)
        assert (e_ahead - e_behind) / (2 * h) == pytest.approx(0.0, abs=1e-8)


@pytest.mark.parametrize("regime", ["parabolic", "harmonic"])
def test_push_equilibrium_energy_without_saddle_is_infinite(regime, rng):
    x_c, _, z_b, m = random_contact(rng)
    assert lipm.push_equilibrium_energy(x_c, z_b, spring_for(regime, z_b, m, rng), m) == np.inf


def stops(_t, y):
    """Event: the forward velocity falls through zero."""
    return y[1]


stops.terminal, stops.direction = True, -1


def _stop_and_saddle_events(x_eq):
    def crosses_saddle(_t, y):
        return y[0] - x_eq

    crosses_saddle.terminal, crosses_saddle.direction = True, 1
    return [stops, crosses_saddle]


def test_can_stop_matches_integration_in_the_papers_case(rng):
    """COG behind the saddle moving forward: does v reach 0 before x reaches the saddle?"""
    outcomes = []
    for _ in range(40):
        x_c, _, z_b, m = random_contact(rng)
        k = spring_for("hyperbolic", z_b, m, rng)
        x_eq = (k / m * x_c) / (k / m - G / z_b)
        x, v = x_eq - rng.uniform(0.01, 0.2), rng.uniform(0.05, 1.0)
        w = np.sqrt(G / z_b - k / m)
        if abs(w * (x - x_eq) + v) < 0.02:  # too close to the stable manifold to settle numerically
            continue
        sol = integrate(push_acceleration(x_c, z_b, k, m), x, v, 60.0, events=_stop_and_saddle_events(x_eq))
        stopped = sol.t_events[0].size == 1
        assert stopped != (sol.t_events[1].size == 1)
        assert bool(lipm.can_stop_without_step(x, v, x_c, z_b, k, m)) == stopped
        paper_test = lipm.push_orbital_energy(x, v, x_c, z_b, k, m) < lipm.push_equilibrium_energy(x_c, z_b, k, m)
        assert bool(paper_test) == stopped
        outcomes.append(stopped)
    assert any(outcomes) and not all(outcomes)


@pytest.mark.parametrize("regime", ["hyperbolic", "parabolic", "harmonic"])
def test_can_stop_matches_integration_from_any_state(regime, rng):
    """Over a long horizon the forward travel is bounded (no new maximum of x late on) iff True."""
    horizon = 20.0
    outcomes = []
    for _ in range(30):
        x_c, v_c, z_b, m = random_contact(rng)
        x, v = x_c + rng.uniform(-0.1, 0.1), rng.uniform(-0.8, 0.8)
        if regime == "hyperbolic":
            k = m * rng.uniform(0.0, G / z_b - 2.0)  # w_f^2 >= 2 / s^2: settles within the horizon
            w = np.sqrt(G / z_b - k / m)
            if abs(w * (x - (k / m * x_c) / (k / m - G / z_b)) + v) < 0.05:
                continue
        else:
            k = spring_for(regime, z_b, m, rng)
            if regime == "parabolic" and abs(x_c) < 0.02:  # a tiny a_f turns back too late
                continue
        sol = integrate(push_acceleration(x_c, z_b, k, m), x, v, horizon)
        early, late = np.split(sol.sol(np.linspace(0, horizon, 4000))[0], 2)
        # the grid misses a harmonic peak by ~1e-6 of its swing; runaways exceed it by orders
        bounded = late.max() <= early.max() + 1e-4 * (early.max() - early.min())
        assert bool(lipm.can_stop_without_step(x, v, x_c, z_b, k, m)) == bounded
        outcomes.append(bounded)
    assert all(outcomes) if regime == "harmonic" else any(outcomes) and not all(outcomes)


def test_can_stop_is_false_after_contact_past_the_ankle():
    """x_c > 0 with a weak spring puts the saddle behind the ankle: forward motion never stops."""
    z_b, m, k, x_c, v_c = 0.55, 35.6, 150.0, 0.01, 0.02
    sol = integrate(push_acceleration(x_c, z_b, k, m), x_c, v_c, 5.0)
    assert np.all(sol.y[1] > 0)
    assert not lipm.can_stop_without_step(x_c, v_c, x_c, z_b, k, m)
    # the paper's test alone would wrongly pass here
    assert lipm.push_orbital_energy(x_c, v_c, x_c, z_b, k, m) < lipm.push_equilibrium_energy(x_c, z_b, k, m)


def test_can_stop_broadcasts():
    result = lipm.can_stop_without_step(-0.05, np.array([0.1, 5.0]), -0.05, 0.55, np.array([[150.0], [1e4]]), 35.6)
    np.testing.assert_array_equal(result, [[True, False], [True, True]])


def test_next_step_length_makes_eq_28_vanish(rng):
    for _ in range(20):
        l_rest, v0, z_b, m = rng.uniform(0.0, 0.1), rng.uniform(0.0, 0.8), rng.uniform(0.3, 1.0), rng.uniform(5, 80)
        k = rng.uniform(0.0, 2.0) * m * G / z_b
        l_stop = lipm.next_step_length(l_rest, v0, z_b, k, m)
        assert l_stop >= 0.0
        # eq. 28 at x_hat = -l_stop with the spring's rest point l_stop + l_rest behind the new foot
        e_hat = lipm.push_orbital_energy(-l_stop, v0, -(l_stop + l_rest), z_b, k, m)
        assert e_hat == pytest.approx(0.0, abs=1e-14)


def test_next_step_length_brings_the_cog_to_rest_above_the_new_foot(rng):
    for _ in range(10):
        l_rest, v0, z_b, m = rng.uniform(0.0, 0.1), rng.uniform(0.1, 0.8), rng.uniform(0.3, 1.0), 35.6
        k = rng.uniform(0.1, 0.9) * m * G / z_b  # k > 0: v crosses zero, not just tends to it
        l_stop = lipm.next_step_length(l_rest, v0, z_b, k, m)
        sol = integrate(push_acceleration(-(l_stop + l_rest), z_b, k, m), -l_stop, v0, 30.0, events=stops)
        assert sol.y_events[0][0][0] == pytest.approx(0.0, abs=1e-9)


def test_next_step_length_without_spring_is_the_capture_point():
    z_b, v0 = 0.55, 0.4
    assert lipm.next_step_length(0.05, v0, z_b, 0.0, 35.6) == pytest.approx(v0 / np.sqrt(G / z_b), rel=1e-14)
    assert lipm.next_step_length(0.0, 0.0, z_b, 0.0, 35.6) == 0.0


def test_stop_stiffness_makes_eq_24_vanish_and_stops_above_the_ankle(rng):
    for _ in range(10):
        z_b, m = rng.uniform(0.3, 1.0), 35.6
        x_c = -rng.uniform(0.01, 0.1)
        v_c = rng.uniform(1.05, 3.0) * np.sqrt(G / z_b) * abs(x_c)  # LIPM alone would pass the ankle
        k_stop = lipm.stop_stiffness(x_c, v_c, z_b, m)
        assert k_stop > 0
        assert lipm.push_orbital_energy(x_c, v_c, x_c, z_b, k_stop, m) == pytest.approx(0.0, abs=1e-14)
        sol = integrate(push_acceleration(x_c, z_b, k_stop, m), x_c, v_c, 30.0, events=stops)
        assert sol.y_events[0][0][0] == pytest.approx(0.0, abs=1e-9)


def test_arm_jacobian_matches_finite_differences(rng):
    h = 1e-6
    for _ in range(10):
        (q1, q2), (l1, l2) = rng.uniform(-np.pi, np.pi, 2), rng.uniform(0.1, 0.4, 2)
        numeric = np.column_stack(
            [
                (lipm.arm_tip_position(q1 + h, q2, l1, l2) - lipm.arm_tip_position(q1 - h, q2, l1, l2)) / (2 * h),
                (lipm.arm_tip_position(q1, q2 + h, l1, l2) - lipm.arm_tip_position(q1, q2 - h, l1, l2)) / (2 * h),
            ]
        )
        np.testing.assert_allclose(lipm.arm_jacobian(q1, q2, l1, l2), numeric, atol=1e-9)


def test_arm_tip_position_follows_the_angle_convention():
    """theta1 from the forward axis, positive downward: +90 deg points the upper arm straight down."""
    np.testing.assert_allclose(lipm.arm_tip_position(0.0, 0.0, 0.2, 0.23, (0.1, 0.9)), [0.53, 0.9], atol=1e-15)
    np.testing.assert_allclose(lipm.arm_tip_position(np.pi / 2, 0.0, 0.2, 0.23), [0.0, -0.43], atol=1e-15)
    np.testing.assert_allclose(lipm.arm_tip_position(np.pi / 2, -np.pi / 2, 0.2, 0.23), [0.23, -0.2], atol=1e-15)


def test_arm_functions_broadcast(rng):
    q1 = rng.uniform(-1, 1, (4, 3))
    assert lipm.arm_tip_position(q1, 0.3, 0.2, 0.23).shape == (4, 3, 2)
    assert lipm.arm_jacobian(q1, 0.3, 0.2, 0.23).shape == (4, 3, 2, 2)
    assert lipm.arm_torques(q1, 0.3, 0.2, 0.23, 10.0).shape == (4, 3, 2)
    assert lipm.max_arm_force(q1, 0.3, 0.2, 0.23, (3.0, 2.0)).shape == (4, 3)


def test_arm_torques_are_jacobian_transpose_and_eq_9(rng):
    q1, q2 = rng.uniform(-np.pi, np.pi, 20), rng.uniform(-np.pi, np.pi, 20)
    l1, l2, f_x, shoulder = 0.2, 0.23, rng.uniform(-20, 20, 20), (0.05, 0.9)
    tau = lipm.arm_torques(q1, q2, l1, l2, f_x)
    force = np.stack([f_x, np.zeros_like(f_x)], axis=-1)
    np.testing.assert_allclose(tau, np.einsum("nij,ni->nj", lipm.arm_jacobian(q1, q2, l1, l2), force), atol=1e-14)
    z_tip = lipm.arm_tip_position(q1, q2, l1, l2, shoulder)[:, 1]
    np.testing.assert_allclose(tau[:, 0], (z_tip - shoulder[1]) * f_x, atol=1e-13)
    np.testing.assert_allclose(tau[:, 1], -l2 * np.sin(q1 + q2) * f_x, atol=1e-14)


def test_max_arm_force_matches_brute_force(rng):
    forces = np.linspace(0.0, 300.0, 300001)
    for _ in range(10):
        q1, q2 = rng.uniform(-1.5, 1.5), rng.uniform(-2.5, 0.5)
        tau_max = rng.uniform(0.5, 5.0, 2)
        tau = lipm.arm_torques(q1, q2, 0.2, 0.23, forces)
        feasible = forces[np.all(np.abs(tau) <= tau_max, axis=-1)]
        expected = feasible.max() if feasible.max() < forces[-1] else np.inf
        got = lipm.max_arm_force(q1, q2, 0.2, 0.23, tau_max)
        if np.isfinite(expected):
            assert got == pytest.approx(expected, abs=forces[1])
        else:
            assert got >= forces[-1]
        both = lipm.max_arm_force(q1, q2, 0.2, 0.23, tau_max.min())
        assert both == pytest.approx(lipm.max_arm_force(q1, q2, 0.2, 0.23, (tau_max.min(),) * 2))


def test_max_arm_force_of_a_straight_horizontal_arm_is_unlimited():
    assert lipm.max_arm_force(0.0, 0.0, 0.2, 0.23, 1.0) == np.inf
    assert lipm.max_arm_force(0.0, 0.0, 0.2, 0.23, 0.0) == np.inf


def test_cog_force_balances_the_moment_about_the_ankle():
    f_push, tip, cog = 12.0, np.array([0.3, 0.0, 0.85]), np.array([0.02, 0.0, 0.55])
    f = lipm.cog_force(f_push, tip[2], cog[2])
    moment_of_push = np.cross(tip, [f_push, 0.0, 0.0])
    np.testing.assert_allclose(np.cross(cog, [f, 0.0, 0.0]), moment_of_push, rtol=1e-14)


def test_arm_spring_reaches_f_max_when_the_front_surface_meets_the_obstacle():
    f_max, x_obstacle, l_r, x_c = 15.0, 0.35, 0.2, 0.05
    k_arm = lipm.arm_spring_coefficient(f_max, x_obstacle, l_r, x_c)
    assert k_arm * ((x_obstacle - l_r) - x_c) == pytest.approx(f_max, rel=1e-14)
    assert k_arm == pytest.approx(150.0)


def test_arm_spring_rejects_a_front_surface_at_the_obstacle():
    with pytest.raises(ValueError, match="front surface is already at or past the obstacle"):
        lipm.arm_spring_coefficient(15.0, 0.25, 0.2, 0.05)


OK = dict(x=0.0, v=0.1, t=0.1, z_b=0.55, k=150.0, m=35.6, g=G)
INVALID_CALLS = [
    (lipm.lipm_state, dict(x0=0.0, v0=0.1, t=0.1, z_b=0.0), "z_b"),
    (lipm.lipm_state, dict(x0=0.0, v0=0.1, t=-0.1, z_b=0.5), "t"),
    (lipm.lipm_state, dict(x0=np.nan, v0=0.1, t=0.1, z_b=0.5), "x0"),
    (lipm.lipm_state, dict(x0=0.0, v0=np.inf, t=0.1, z_b=0.5), "v0"),
    (lipm.lipm_state, dict(x0=0.0, v0=0.1, t=np.array([0.1, -0.1]), z_b=0.5), "t"),
    (lipm.lipm_state, dict(x0=0.0, v0=0.1, t=0.1, z_b=0.5, g=0.0), "g"),
    (lipm.orbital_energy, dict(x=0.0, v=0.1, z_b=-0.5), "z_b"),
    (lipm.orbit_velocity, dict(stride=0.1, period=0.0, z_b=0.5), "period"),
    (lipm.orbit_velocity, dict(stride=-0.1, period=1.0, z_b=0.5), "stride"),
    (lipm.push_state, dict(x_c=0.0, v_c=0.1, t=0.1, z_b=0.5, k=-1.0, m=35.6), "k"),
    (lipm.push_state, dict(x_c=0.0, v_c=0.1, t=0.1, z_b=0.5, k=1.0, m=0.0), "m"),
    (lipm.push_state, dict(x_c=0.0, v_c=np.nan, t=0.1, z_b=0.5, k=1.0, m=1.0), "v_c"),
    (lipm.push_orbital_energy, dict(x=0.0, v=0.1, x_c=np.nan, z_b=0.5, k=1.0, m=1.0), "x_c"),
    (lipm.push_equilibrium_energy, dict(x_c=0.0, z_b=0.5, k=1.0, m=-2.0), "m"),
    (lipm.can_stop_without_step, dict(x=0.0, v=0.1, x_c=0.0, z_b=0.0, k=1.0, m=1.0), "z_b"),
    (lipm.next_step_length, dict(l_rest=-0.01, v0=0.1, z_b=0.5, k=1.0, m=1.0), "l_rest"),
    (lipm.next_step_length, dict(l_rest=0.01, v0=0.1, z_b=0.5, k=-1.0, m=1.0), "k"),
    (lipm.stop_stiffness, dict(x_c=0.0, v_c=0.1, z_b=0.5, m=1.0), "x_c"),
    (lipm.stop_stiffness, dict(x_c=-0.1, v_c=0.1, z_b=0.5, m=0.0), "m"),
    (lipm.constant_force_state, dict(x_v=0.0, v_v=0.1, t=0.1, z_b=0.5, f_v=np.nan, m=1.0), "f_v"),
    (lipm.constant_force_state, dict(x_v=0.0, v_v=0.1, t=-1.0, z_b=0.5, f_v=1.0, m=1.0), "t"),
    (lipm.cog_force, dict(f_push=1.0, z_tip=0.8, z_b=0.0), "z_b"),
    (lipm.cog_force, dict(f_push=1.0, z_tip=-0.8, z_b=0.5), "z_tip"),
    (lipm.arm_spring_coefficient, dict(f_max=-1.0, x_obstacle=0.5, l_r=0.2, x_c=0.0), "f_max"),
    (lipm.arm_spring_coefficient, dict(f_max=1.0, x_obstacle=np.nan, l_r=0.2, x_c=0.0), "x_obstacle"),
    (lipm.arm_spring_coefficient, dict(f_max=1.0, x_obstacle=0.5, l_r=-0.2, x_c=0.0), "l_r"),
    (lipm.arm_tip_position, dict(theta1=0.1, theta2=0.2, l1=0.0, l2=0.2), "l1"),
    (lipm.arm_tip_position, dict(theta1=0.1, theta2=0.2, l1=0.2, l2=0.2, shoulder=(0.0, np.nan)), "shoulder"),
    (lipm.arm_jacobian, dict(theta1=0.1, theta2=0.2, l1=0.2, l2=-0.1), "l2"),
    (lipm.arm_torques, dict(theta1=np.nan, theta2=0.2, l1=0.2, l2=0.2, f_x=1.0), "theta1"),
    (lipm.max_arm_force, dict(theta1=0.1, theta2=0.2, l1=0.2, l2=0.2, tau_max=-1.0), "tau_max"),
    (lipm.max_arm_force, dict(theta1=0.1, theta2=0.2, l1=0.2, l2=0.2, tau_max=(1.0, -1.0)), "tau_max"),
]


@pytest.mark.parametrize("function, kwargs, name", INVALID_CALLS, ids=lambda p: getattr(p, "__name__", None))
def test_invalid_input_raises_naming_the_argument(function, kwargs, name):
    with pytest.raises(ValueError, match=rf"^{name} must be"):
        function(**kwargs)


def test_validated_checks_scalars_and_arrays_alike_and_takes_a_rule_override():
    x, z_b = lipm.validated(x=-0.1, z_b=np.array([0.5, 0.6]))
    assert x == -0.1 and isinstance(x, np.float64)
    np.testing.assert_array_equal(z_b, [0.5, 0.6])
    for z_b in (0.0, np.array([0.5, -0.6])):
        with pytest.raises(ValueError, match=r"^z_b must be > 0"):
            lipm.validated(x=0.1, z_b=z_b)
    with pytest.raises(ValueError, match=r"^k must be >= 0"):
        lipm.validated(k=-1)
    with pytest.raises(ValueError, match=r"^x must be finite"):
        lipm.validated(x=math.inf)
    with pytest.raises(ValueError, match=r"^x_c must be nonzero"):
        lipm.validated({"x_c": "nonzero"}, x_c=0.0)
    assert lipm.validated(x_c=0.0) == (0.0,)  # finite is all it needs without the override
