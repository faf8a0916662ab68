"""Walking in MuJoCo on the LIPM plan: the issue's acceptance figures, the loop and the command."""

from __future__ import annotations

import argparse
import json
import math

import mujoco
import numpy as np
import pytest

from lipm_push_env.experiments import walking
from lipm_push_env.control.controller import BipedController, RobotState
from lipm_push_env.control.gait import WalkPlan
from lipm_push_env.robot.model import build_model
from lipm_push_env.sim.simulation import place_standing
from lipm_push_env.core.params import GaitParams, ServoParams, SimParams

PAPER = GaitParams(stride_m=0.1, step_period_s=1.0)


@pytest.fixture(scope="module")
def paper_walk():
    return walking.simulate_walk(20, PAPER)


def test_paper_gait_walks_20_steps_within_the_issue_bounds(paper_walk):
    m = paper_walk.metrics
    assert not m.fell and m.steps_completed == 20
    assert m.cog_tracking_rms_m < 0.01
    assert m.cog_height_rms_m < 0.01
    assert m.min_zmp_margin_m >= 0.02


def test_zmp_is_measured_at_every_control_step_from_start_to_standing(paper_walk):
    log, plan = paper_walk.log, paper_walk.plan
    period = 1.0 / SimParams().control_rate_hz
    assert np.allclose(np.diff(log["time_s"]), period)
    assert log["time_s"][-1] >= plan.end_time_s + walking.STAND_AFTER_S - 2 * period
    assert np.all(np.isfinite(log["zmp_x_m"])) and np.all(log["zmp_margin_m"] >= 0.02)
    # Before lift-off and after the stop both soles carry the robot: the interval spans both.
    standing = log["time_s"] < plan.steps[0].t_start_s
    assert np.allclose(log["support_m"][standing, 1] - log["support_m"][standing, 0], 0.27)


def test_robot_advances_at_the_plan_speed_and_ends_at_rest_over_its_feet(paper_walk):
    log, plan, m = paper_walk.log, paper_walk.plan, paper_walk.metrics
    steps = [s for s in plan.steps if s.kind == "walk"]
    planned = plan.sample(np.array([steps[0].t_start_s, steps[-1].t_end_s]))
    planned_speed = (planned.cog_x[1] - planned.cog_x[0]) / (steps[-1].t_end_s - steps[0].t_start_s)
    assert m.mean_speed_m_s == pytest.approx(planned_speed, rel=0.02)
    assert planned_speed == pytest.approx(PAPER.stride_m / PAPER.step_period_s, rel=0.05)
    final = plan.sample(log["time_s"][-1])
    assert log["com_x_m"][-1] == pytest.approx(final.cog_x, abs=0.005)
    last_half_second = log["time_s"] > log["time_s"][-1] - 0.5
    assert np.ptp(log["com_x_m"][last_half_second]) < 1e-3  # standing still


CORNERS_AND_MIDDLE = [(0.05, 0.6), (0.05, 1.2), (0.15, 0.6), (0.15, 1.2), (0.10, 0.9)]


@pytest.mark.parametrize(("stride_m", "period_s"), CORNERS_AND_MIDDLE)
def test_strides_and_periods_walk_20_steps(stride_m, period_s):
    m = walking.simulate_walk(20, GaitParams(stride_m=stride_m, step_period_s=period_s)).metrics
    assert not m.fell and m.steps_completed == 20
    assert m.cog_tracking_rms_m < 0.02
    assert m.min_zmp_margin_m > 0.0


def test_weak_servos_fall_and_the_walk_says_so():
    m = walking.simulate_walk(20, PAPER, servo=ServoParams(kp_nm_per_rad=300.0, kv_nm_s_per_rad=3.0)).metrics
    assert m.fell
    assert m.steps_completed < 20
    assert m.sim_time_s < 15.0  # the run stops at the fall


def test_servo_set_points_ramp_from_one_update_to_the_next():
    """MuJoCo integrates each set-point at its commanded rate over a period and lands on the
    posture the next update starts from (led by kv/kp times the rate), with no jump between."""
    sim = SimParams()
    model = build_model(sim=sim)
    data = mujoco.MjData(model)
    plan = WalkPlan(PAPER, 2)
    controller = BipedController(model, plan, PAPER, sim=sim)
    place_standing(model, data, controller)
    b = controller.biped
    lead = ServoParams().kv_nm_s_per_rad / ServoParams().kp_nm_per_rad
    period = controller.period_s
    previous = None
    while data.time < plan.steps[0].t_start_s + 0.5 * PAPER.step_period_s:  # to mid-swing
        t = data.time
        command = controller.step(RobotState.read(b, data))
        assert data.time == t  # step() computes commands, the loop advances the physics
        command.apply(b, data)
        mujoco.mj_step(model, data, nstep=sim.steps_per_control)
        np.testing.assert_allclose(data.act[b.leg_act], command.leg_setpoint + period * command.leg_setpoint_rate, atol=1e-12)
        if previous is not None:
            ramp_end = previous.leg_setpoint + (period - lead) * previous.leg_setpoint_rate
            np.testing.assert_allclose(command.leg_setpoint - lead * command.leg_setpoint_rate, ramp_end, atol=1e-12)
        previous = command
    assert np.max(np.abs(previous.leg_setpoint_rate)) > 0.1  # the swing leg is moving


def test_walk_rejects_bad_input():
    with pytest.raises(ValueError, match="n_steps"):
        walking.simulate_walk(-1)
    model = build_model()
    with pytest.raises(ValueError, match="ankle_height_m"):
        BipedController(model, WalkPlan(GaitParams(ankle_height_m=0.06), 1), GaitParams(ankle_height_m=0.06))
    with pytest.raises(ValueError, match="timestep_s"):
        BipedController(model, WalkPlan(PAPER, 1), PAPER, sim=SimParams(timestep_s=0.001))


def test_walk_command_writes_json_and_plots(tmp_path, capsys):
    parser = argparse.ArgumentParser()
    walking.add_arguments(parser)
    status = walking.run(parser.parse_args(["--steps", "2", "--out", str(tmp_path)]))
    assert status == 0
    report = json.loads((tmp_path / "walk.json").read_text())
    for key in (
        "steps_completed",
        "fell",
        "cog_tracking_rms_m",
        "cog_height_rms_m",
        "min_zmp_margin_m",
        "mean_speed_m_s",
        "sim_time_s",
        "wall_time_s",
        "control_rate_hz",
        "physics_timestep_s",
    ):
        assert key in report
    assert report["steps_completed"] == 2 and report["fell"] is False
    assert report["control_rate_hz"] == SimParams().control_rate_hz
    assert report["params"]["gait"]["stride_m"] == GaitParams().stride_m
    assert 0 < report["wall_time_s"] < report["sim_time_s"] and math.isfinite(report["physics_real_time_factor"])
    for name in ("cog.png", "zmp.png", "joints.png"):
        assert (tmp_path / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "2/2 steps" in capsys.readouterr().out
