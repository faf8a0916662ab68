"""The contact-time decision against numerical integration of the pushed LIPM (eqs. 19-21)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from lipm_push_env.core import lipm
from lipm_push_env.core.params import PushParams, Residual
from lipm_push_env.control.stopping import STEP, STOP_ON_STANCE, plan_stop, push_through_step

Z_B, M, T = 0.55, 35.6, 1.0


def _pushed(z_b, k, m, x_anchor, f_const=0.0):
    """Right-hand side of eq. 19 with the spring of eq. 21 anchored at ``x_anchor``."""
    return lambda t, y: [y[1], lipm.G / z_b * y[0] - (k * (y[0] - x_anchor) + f_const) / m]


def _integrate(fun, y0, t_end, **kwargs):
    return solve_ivp(fun, (0.0, t_end), y0, rtol=1e-11, atol=1e-13, dense_output=True, **kwargs)


def _contact(t_c, stride=0.1):
    """A contact during steady walking: the COG state t_c into a periodic step."""
    w = np.sqrt(lipm.G / Z_B)
    v0 = 0.5 * stride * w / np.tanh(0.5 * w * T)
    return (float(a) for a in lipm.lipm_state(-0.5 * stride, v0, t_c, Z_B))


@pytest.mark.parametrize("t_c", [0.55, 0.7, 0.9])
@pytest.mark.parametrize("tip_ratio", [0.9, 1.0, 1.3])
def test_step_plan_brings_cog_to_rest_above_new_foot(t_c, tip_ratio):
    x_c, v_c = _contact(t_c)
    push = PushParams()
    plan = plan_stop(x_c, v_c, t_c, T, Z_B, M, x_obstacle=x_c + push.front_surface_m + 0.1, z_tip=tip_ratio * Z_B)
    assert plan.mode == STEP and not plan.used_k_stop
    assert plan.k_arm_n_m == pytest.approx(push.f_max_n / 0.1)
    assert plan.k_n_m == pytest.approx(tip_ratio * plan.k_arm_n_m)
    first = _integrate(_pushed(Z_B, plan.k_n_m, M, x_c), [x_c, v_c], plan.t_rest_s)
    np.testing.assert_allclose(first.y[:, -1], [plan.x_rest_m, plan.v_rest_m_s], rtol=1e-8, atol=1e-10)
    assert plan.l_rest_m == pytest.approx(plan.x_rest_m - x_c)
    # The next step, in the new foot's frame, with the spring still anchored at the contact point.
    foot = plan.next_foot_x_m
    assert foot == pytest.approx(plan.x_rest_m + plan.l_stop_m)
    stopped = lambda t, y: y[1]  # noqa: E731
    stopped.terminal = True
    second = _integrate(_pushed(Z_B, plan.k_n_m, M, x_c - foot), [plan.x_rest_m - foot, plan.v_rest_m_s], 5.0,
                        events=stopped)
    assert second.status == 1, "the COG never came to rest"
    assert second.y_events[0][0][0] == pytest.approx(0.0, abs=1e-7)  # at rest right above the new ankle


def test_contact_before_the_ankle_with_a_stiff_arm_uses_k_stop():
    x_c, v_c = _contact(0.2)
    assert x_c < 0
    # The hand touches close ahead of the front surface: a stiff spring that would push the COG back.
    plan = plan_stop(x_c, v_c, 0.2, T, Z_B, M, x_obstacle=x_c + 0.2 + 0.02, z_tip=Z_B)
    assert plan.mode == STOP_ON_STANCE and plan.used_k_stop
    assert plan.k_n_m == pytest.approx(float(lipm.stop_stiffness(x_c, v_c, Z_B, M)))
    assert plan.orbital_energy == pytest.approx(0.0, abs=1e-12)
    assert plan.next_foot_x_m == 0.0 and plan.l_stop_m == 0.0
    stopped = lambda t, y: y[1]  # noqa: E731
    stopped.terminal = True
    sol = _integrate(_pushed(Z_B, plan.k_n_m, M, x_c), [x_c, v_c], 10.0, events=stopped)
    assert sol.status == 1
    assert sol.y_events[0][0][0] == pytest.approx(0.0, abs=1e-7)


def test_contact_past_the_ankle_with_a_stiff_arm_stops_on_stance_without_k_stop():
    x_c, v_c = _contact(0.8)
    assert x_c > 0
    plan = plan_stop(x_c, v_c, 0.8, T, Z_B, M, x_obstacle=x_c + 0.2 + 0.005, z_tip=Z_B)
    assert plan.k_n_m / M > lipm.G / Z_B  # harmonic: the spring always wins
    assert plan.mode == STOP_ON_STANCE and not plan.used_k_stop


def test_no_arm_force_stops_at_the_capture_point():
    x_c, v_c = _contact(0.55)
    plan = plan_stop(x_c, v_c, 0.55, T, Z_B, M, x_obstacle=x_c + 0.3, z_tip=Z_B, push=PushParams(use_arm_force=False))
    assert plan.k_arm_n_m == 0.0 and plan.k_n_m == 0.0
    x_T, v_T = lipm.lipm_state(x_c, v_c, T - 0.55, Z_B)
    assert plan.x_rest_m == pytest.approx(float(x_T))
    assert plan.l_stop_m == pytest.approx(float(v_T) / np.sqrt(lipm.G / Z_B))


def test_residual_scales_k_arm_and_shifts_l_stop():
    x_c, v_c = _contact(0.55)
    args = (x_c, v_c, 0.55, T, Z_B, M)
    kw = dict(x_obstacle=x_c + 0.3, z_tip=Z_B)
    base = plan_stop(*args, **kw)
    assert plan_stop(*args, **kw, residual=Residual()) == base
    scaled = plan_stop(*args, **kw, residual=Residual(k_arm_scale=1.5))
    assert scaled.k_arm_n_m == pytest.approx(1.5 * base.k_arm_n_m)
    reference = plan_stop(*args, **kw, push=PushParams(f_max_n=1.5 * PushParams().f_max_n))
    assert scaled.l_stop_m == pytest.approx(reference.l_stop_m)
    shifted = plan_stop(*args, **kw, residual=Residual(l_stop_shift_m=0.02))
    assert shifted.l_stop_m == pytest.approx(base.l_stop_m + 0.02)
    assert shifted.next_foot_x_m == pytest.approx(base.next_foot_x_m + 0.02)


@pytest.mark.parametrize("t_in_step", [-0.01, 1.01])
def test_contact_time_outside_the_step_is_rejected(t_in_step):
    with pytest.raises(ValueError, match="t_in_step_s"):
        plan_stop(0.0, 0.3, t_in_step, T, Z_B, M, x_obstacle=0.5, z_tip=Z_B)


def test_obstacle_inside_the_front_surface_is_rejected():
    with pytest.raises(ValueError):
        plan_stop(0.0, 0.3, 0.5, T, Z_B, M, x_obstacle=0.15, z_tip=Z_B)


@pytest.mark.parametrize("f_v", [0.0, 5.0, 12.0])
@pytest.mark.parametrize("x0, v0", [(0.03, 0.13), (-0.025, 0.17), (-0.05, 0.25)])
def test_push_through_step_rejoins_the_nominal_orbit(f_v, x0, v0):
    stride = 0.1
    w2 = lipm.G / Z_B
    w = np.sqrt(w2)
    v_nom = 0.5 * stride * w / np.tanh(0.5 * w * T)
    d = f_v / (M * w2)
    step = push_through_step(x0 + d, v0, Z_B, f_v, M, stride, T, min_duration_s=0.05, max_duration_s=1.5)
    assert step is not None and step.rejoins_orbit
    # Integrate the pushed LIPM (eq. 19 with the constant force) for the step's duration.
    sol = _integrate(_pushed(Z_B, 0.0, M, 0.0, f_const=f_v), [x0 + d, v0], step.duration_s)
    x_end, v_end = sol.y[:, -1]
    assert v_end == pytest.approx(v_nom, rel=1e-7)
    # The next step starts stride/2 behind the pivot's ankle-relative point: exactly on the orbit.
    assert x_end - step.foothold_x_m - d == pytest.approx(-0.5 * stride, abs=1e-8)


def test_push_through_step_on_the_orbit_repeats_the_nominal_step():
    stride, f_v = 0.1, 5.0
    w2 = lipm.G / Z_B
    w = np.sqrt(w2)
    v_nom = 0.5 * stride * w / np.tanh(0.5 * w * T)
    d = f_v / (M * w2)
    step = push_through_step(d - 0.5 * stride, v_nom, Z_B, f_v, M, stride, T, 0.3, 1.5)
    assert step.duration_s == pytest.approx(T, abs=1e-6)
    assert step.foothold_x_m == pytest.approx(stride, abs=1e-6)


def test_push_through_step_keeps_the_energy_when_the_timing_is_bounded():
    stride, f_v = 0.1, 5.0
    w2 = lipm.G / Z_B
    w = np.sqrt(w2)
    v_nom = 0.5 * stride * w / np.tanh(0.5 * w * T)
    nominal_energy = 0.5 * v_nom**2 - 0.5 * w2 * (0.5 * stride) ** 2
    d = f_v / (M * w2)
    step = push_through_step(d + 0.04, 0.3, Z_B, f_v, M, stride, T, 0.3, 1.5)  # fast: v_nom passed
    assert not step.rejoins_orbit and step.duration_s == 0.3
    y_end, v_end = lipm.lipm_state(0.04, 0.3, 0.3, Z_B)
    y_next = float(y_end) + d - step.foothold_x_m - d
    assert 0.5 * float(v_end) ** 2 - 0.5 * w2 * y_next**2 == pytest.approx(nominal_energy, rel=1e-9)


@pytest.mark.parametrize("x0, v0", [(-0.05, 0.05), (-0.02, -0.1)])
def test_push_through_step_is_none_when_the_cog_falls_back(x0, v0):
    assert push_through_step(x0, v0, Z_B, 5.0, M, 0.1, T, 0.3, 1.5) is None
