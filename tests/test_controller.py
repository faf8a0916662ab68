"""The analytic controller's contact, stop and push-through modes in the MuJoCo simulation."""

from __future__ import annotations

import math

import numpy as np
import pytest

from lipm_push_env.core import lipm
from lipm_push_env.control.controller import BipedController, Mode, orbital_energies
from lipm_push_env.core.params import ObstacleParams, PushParams, Residual
from lipm_push_env.experiments.reproduce import Experiment, wall_position
from lipm_push_env.sim.simulation import Simulation

TOUCH_S = 4.53
"""When the hand reaches the wall; the observer detects it one or two control periods later."""


@pytest.fixture(scope="module")
def wall_x() -> float:
    """Where the hand's front is at TOUCH_S when walking freely (the walk is deterministic)."""
    return wall_position(Experiment(n_steps=8, touch_time_s=TOUCH_S))


def _run(wall_x, duration_s=8.5, residual=Residual(), push=PushParams(), obstacle=None):
    sim = Simulation(8, push=push)
    sim.configure_obstacle(obstacle or ObstacleParams(kind="wall", x_m=wall_x))
    sim.reset_standing()
    sim.controller.residual = residual
    log = []
    while sim.data.time < duration_s:
        m = sim.advance()
        log.append((m, sim.controller.mode))
        if m.fell:
            break
    return sim, log


@pytest.fixture(scope="module")
def wall_run(wall_x):
    return _run(wall_x)


def test_wall_contact_stop_and_stand(wall_run):
    sim, log = wall_run
    c = sim.controller
    modes = [mode for _, mode in log]
    assert modes[0] is Mode.WALK and modes[-1] is Mode.STAND
    assert Mode.PUSH in modes and Mode.PUSH_THROUGH not in modes
    assert c.contact_time_s == pytest.approx(TOUCH_S + 0.02, abs=0.015)
    assert not any(m.fell or m.collided for m, _ in log)
    last = log[-1][0]
    assert abs(last.com_vx_m_s) < 0.01
    # Standing, pushing with the spring of eq. 20 at the COG's travel since contact, below f_max.
    travel = last.com_x_m - c.status.spring_anchor_x_m
    assert last.push_force_true_n == pytest.approx(c.stop_plan.k_arm_n_m * travel, rel=0.05)
    assert max(m.push_force_true_n for m, _ in log) <= PushParams().f_max_n + 0.5
    assert min(m.zmp_margin_m for m, _ in log) > 0.02


def test_eq29_foothold_is_the_one_landed_on(wall_run):
    sim, _ = wall_run
    c = sim.controller
    sc = c.step_change
    assert sc["l_stop"] == pytest.approx(float(lipm.next_step_length(sc["l_rest"], sc["v"], sc["z_b"], sc["k"], sc["m"])))
    step = sim.plan.steps[c.contact_step_index]
    stride = step.landing_x - step.stance_x
    assert stride == pytest.approx(c.stop_plan.next_foot_x_m, abs=1e-9)
    assert stride == pytest.approx(0.077, abs=0.01)  # the paper's measured modified stride


def test_observer_estimate_follows_the_true_push(wall_run):
    _, log = wall_run
    pushing = [(m.push_force_est_n, m.push_force_true_n) for m, mode in log if mode is not Mode.WALK]
    est, true = np.array(pushing).T
    assert np.sqrt(np.mean((est - true) ** 2)) < 0.5
    walking = [m.push_force_est_n for m, mode in log if mode is Mode.WALK and m.time_s < TOUCH_S]
    assert max(abs(f) for f in walking) < PushParams().contact_threshold_n


def test_residual_scales_k_arm_and_shifts_the_foothold(wall_x, wall_run):
    base, _ = wall_run
    sim, _ = _run(wall_x, duration_s=6.0, residual=Residual(k_arm_scale=1.4, l_stop_shift_m=0.01))
    c, b = sim.controller, base.controller
    assert c.stop_plan.k_arm_n_m == pytest.approx(1.4 * b.stop_plan.k_arm_n_m, rel=0.02)
    assert c.status.k_arm_n_m == pytest.approx(b.stop_plan.k_arm_n_m, rel=0.02)  # the analytic value
    sc = c.step_change
    eq29 = float(lipm.next_step_length(sc["l_rest"], sc["v"], sc["z_b"], sc["k"], sc["m"]))
    assert sc["l_stop"] == pytest.approx(eq29 + 0.01)
    step = sim.plan.steps[c.contact_step_index]
    assert step.landing_x - step.stance_x == pytest.approx(sc["x"] + eq29 + 0.01, abs=1e-9)


def test_without_arm_force_the_step_goes_to_the_capture_point(wall_x):
    sim, log = _run(wall_x, duration_s=6.0, push=PushParams(use_arm_force=False))
    c = sim.controller
    assert c.stop_plan.k_arm_n_m == 0.0 and c.status.push_force_cmd_n == 0.0
    sc = c.step_change
    assert sc["l_stop"] == pytest.approx(sc["v"] / math.sqrt(lipm.G / sc["z_b"]))
    assert max(m.push_force_true_n for m, mode in log if mode is not Mode.WALK) < 2.0


@pytest.mark.parametrize("mass_kg, friction", [(1.5, 0.1), (2.0, 0.1), (1.0, 0.2), (1.0, 0.1)])
def test_a_light_box_gives_way_and_the_robot_walks_on_pushing_it(wall_x, mass_kg, friction):
    box = ObstacleParams(kind="sliding", x_m=wall_x, mass_kg=mass_kg, friction=friction)
    sim, log = _run(wall_x, duration_s=9.5, obstacle=box)
    c = sim.controller
    modes = [mode for _, mode in log]
    assert Mode.PUSH_THROUGH in modes and modes[-1] is Mode.PUSH_THROUGH
    assert c.status.steps_since_contact >= 3
    assert not any(m.fell or m.collided for m, _ in log)
    pushing = [m for m, mode in log if mode is Mode.PUSH_THROUGH]
    assert max(m.push_force_true_n for m in pushing) <= PushParams().f_max_n
    assert min(m.zmp_margin_m for m, _ in log) > 0.0
    # The box keeps moving ahead of the robot, pushed by the hands.
    assert log[-1][0].obstacle_x_m > wall_x + 0.2
    assert np.mean([m.push_force_true_n for m in pushing[-100:]]) > 0.5 * mass_kg * friction * lipm.G


def test_status_before_the_first_update_is_the_plans_start():
    sim = Simulation(4)
    sim.reset_standing()
    status = sim.controller.status
    assert status.mode is Mode.WALK and status.time_s == 0.0 and not status.contact
    assert status.support == "double" and status.k_arm_n_m == 0.0


def test_the_status_fields_hold_what_they_name_after_contact(wall_x):
    """Each field of the status holds what it names."""
    sim = Simulation(8)
    sim.configure_obstacle(ObstacleParams(kind="wall", x_m=wall_x))
    sim.reset_standing()
    c = sim.controller
    while c.stop_plan is None:
        sim.advance()
    for _ in range(40):
        sim.advance()
    status, pose = c.status, c.plan.pose(c._t)
    assert status.mode is c.mode and status.time_s == c._t and status.stop_plan is c.stop_plan and status.contact
    assert (status.step_index, status.phase, status.support, status.stance_x_m) == (pose.step_index, pose.phase, pose.support, pose.stance_x)
    assert status.contact_time_s == c.contact_time_s and status.steps_since_contact == max(0, pose.step_index - c.contact_step_index)
    assert (status.k_arm_n_m, status.l_stop_m) == (c.analytic_plan.k_arm_n_m, c.analytic_plan.l_stop_m)
    assert (status.k_arm_used_n_m, status.l_stop_used_m) == (c._arm_gain(), c.stop_plan.l_stop_m)
    assert status.push_force_cmd_n == c._force_cmd > 0 and status.spring_anchor_x_m == c._anchor_x
    assert (status.plan_l_stop_m, status.plan_l_stop_used_m) == c._plan_l_stop
    assert status.hand_front_x_m == c._hand_front_x(c._state) and status.contact_hand_x_m == c._obstacle_x


def test_snapshot_restore_continues_identically(wall_x):
    sim = Simulation(8)
    sim.configure_obstacle(ObstacleParams(kind="wall", x_m=wall_x))
    sim.reset_standing()
    sim.run_until(4.0)
    saved = sim.snapshot()
    first = [sim.advance() for _ in range(150)]
    sim.restore(saved)
    second = [sim.advance() for _ in range(150)]
    assert first == second
    assert sim.controller.mode is not Mode.WALK


def test_orbital_energies_follow_eqs_13_24_26_and_predict_the_stop(wall_x):
    sim = Simulation(8)
    sim.configure_obstacle(ObstacleParams(kind="wall", x_m=wall_x))
    sim.reset_standing()
    z_b, m = sim.params["gait"].cog_height_m, sim.biped.robot_mass_kg
    rows = []
    while sim.data.time < 7.5:
        measured, status = sim.advance(), sim.controller.status
        rows.append((measured, status, orbital_energies(status, measured.com_x_m, measured.com_vx_m_s, z_b, m)))
    before = [(mm, s, e) for mm, s, e in rows if not s.contact]
    after = [(mm, s, e) for mm, s, e in rows if s.contact]
    assert before and after
    for mm, s, (energy, equilibrium) in before[::25]:
        assert energy == float(lipm.orbital_energy(mm.com_x_m - s.stance_x_m, mm.com_vx_m_s, z_b))
        assert equilibrium == 0.0
    contact_step = after[0][1].step_index
    for mm, s, (energy, equilibrium) in after[::10]:
        anchor, k = s.spring_anchor_x_m - s.stance_x_m, s.stop_plan.k_n_m
        assert energy == float(lipm.push_orbital_energy(mm.com_x_m - s.stance_x_m, mm.com_vx_m_s, anchor, z_b, k, m))
        assert equilibrium == float(lipm.push_equilibrium_energy(anchor, z_b, k, m))
    # Eq. 26 on the simulated robot: once on the stopping foot the COG stays behind the saddle
    # (E < E_eq in every period) and comes to rest.
    landed = [(mm, e) for mm, s, e in after if s.step_index > contact_step]
    assert len(landed) > 50
    assert all(energy < equilibrium for _, (energy, equilibrium) in landed)
    assert abs(landed[-1][0].com_vx_m_s) < 1e-3


def test_every_controller_attribute_is_either_snapshot_state_or_configuration(wall_x):
    """A new attribute must be declared in one of the two lists, so it is snapshotted (or not) on purpose."""
    box = ObstacleParams(kind="sliding", x_m=wall_x, mass_kg=1.0, friction=0.1)
    sim, log = _run(wall_x, duration_s=7.0, obstacle=box)
    controller = sim.controller
    assert Mode.PUSH_THROUGH in [mode for _, mode in log]  # every branch has run
    declared = set(BipedController.EPISODE_STATE) | set(BipedController.CONFIGURATION)
    assert set(vars(controller)) == declared
    assert not set(BipedController.EPISODE_STATE) & set(BipedController.CONFIGURATION)


def test_controller_snapshot_is_a_copy_that_restores_repeatedly(wall_x):
    sim = Simulation(8)
    sim.configure_obstacle(ObstacleParams(kind="wall", x_m=wall_x))
    sim.reset_standing()
    sim.run_until(4.6)
    saved = sim.controller.snapshot()
    mode, k = sim.controller.mode, sim.controller.status.k_arm_used_n_m
    sim.run_until(6.0)
    for _ in range(2):
        sim.controller.restore(saved)
        assert sim.controller.mode is mode and sim.controller.status.k_arm_used_n_m == k
        assert sim.controller.plan is not saved["plan"]


@pytest.mark.parametrize(
    ("kwargs", "words"),
    [
        ({"com_x_m": math.nan}, "com_x_m and com_vx_m_s must be finite"),
        ({"com_vx_m_s": math.inf}, "com_x_m and com_vx_m_s must be finite"),
        ({"z_b": 0.0}, "z_b and m must be finite and > 0"),
        ({"m": -1.0}, "z_b and m must be finite and > 0"),
        ({"m": math.nan}, "z_b and m must be finite and > 0"),
    ],
)
def test_orbital_energies_refuse_a_bad_state_or_model(kwargs, words):
    sim = Simulation(2)
    sim.configure_obstacle(ObstacleParams(kind="none"))
    sim.reset_standing()
    sim.advance()
    args = {"com_x_m": 0.01, "com_vx_m_s": 0.1, "z_b": 0.6, "m": 35.0} | kwargs
    with pytest.raises(ValueError, match=words):
        orbital_energies(sim.controller.status, **args)


@pytest.mark.parametrize("cls, name", [("PushParams", "persistence_updates"), ("TrackingParams", "com_iterations"), ("SimParams", None)])
def test_every_int_parameter_must_be_a_whole_number(cls, name):
    """Params checks each field declared ``int`` once, for every parameter set (80.0 passes, 2.5 does not)."""
    from lipm_push_env.core import params

    kind = getattr(params, cls)
    if name is None:  # no int field: nothing to check
        assert not params._whole_fields(kind)
        return
    assert getattr(kind(**{name: 3.0}), name) == 3.0
    with pytest.raises(ValueError, match=f"{cls}.{name} must be a whole number, got 2.5"):
        kind(**{name: 2.5})
