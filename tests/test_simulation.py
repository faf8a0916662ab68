"""Simulation.advance_checked, the cheap per-period check the environment uses inside a step, and
PeriodLog, the per-period recorder of the commands and the evaluation."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from lipm_push_env.control.controller import ActuatorCommand, LoopArrays, Mode, RobotState
from lipm_push_env.core.params import ObstacleParams, PushParams
from lipm_push_env.experiments.reproduce import Experiment, wall_position
from lipm_push_env.sim.simulation import Measurement, PeriodLog, Simulation


def test_advance_checked_reports_what_advance_measures_through_a_collision():
    wall_x = wall_position(Experiment(n_steps=8, touch_time_s=4.53))
    sims = []
    for _ in range(2):
        sim = Simulation(8, push=PushParams(use_arm_force=False))  # without arm force it collides
        sim.configure_obstacle(ObstacleParams(kind="wall", x_m=wall_x))
        sim.reset_standing()
        sims.append(sim)
    full, checked = sims
    collided_at = None
    while full.data.time < 7.0:
        m = full.advance()
        margin, collided, fell = checked.advance_checked()
        assert (margin, collided, fell) == (m.zmp_margin_m, m.collided, m.fell)
        assert checked.measure() == m  # the same state: a full measurement can follow the check
        if collided and collided_at is None:
            collided_at = m.time_s
    assert collided_at is not None


def test_period_log_gives_back_each_period_under_the_measurements_own_names():
    sim = Simulation(1)
    sim.configure_obstacle(ObstacleParams(kind="none"))
    sim.reset_standing()
    log = PeriodLog(status_fields=("mode", "stance_x_m"))
    rows = []
    for _ in range(30):
        m = sim.advance()
        status = sim.controller.status
        log.append(m, status, legs_rad=sim.data.qpos[sim.biped.leg_qpos])
        rows.append((m, status, sim.data.qpos[sim.biped.leg_qpos].copy()))
    arrays = log.arrays()
    assert len(log) == 30
    assert list(arrays) == [*Measurement._fields, "mode", "stance_x_m", "legs_rad"]
    for i, (m, status, legs) in enumerate(rows):
        for name in Measurement._fields:
            np.testing.assert_array_equal(arrays[name][i], getattr(m, name))
        assert arrays["mode"][i] is status.mode and arrays["stance_x_m"][i] == status.stance_x_m
        np.testing.assert_array_equal(arrays["legs_rad"][i], legs)  # a copy of each period's joint angles
    assert arrays["support_m"].shape == (30, 2) and arrays["legs_rad"].shape == (30, 6)
    assert arrays["time_s"].dtype == float and arrays["fell"].dtype == bool
    assert np.all(arrays["mode"] == Mode.WALK)


def test_an_empty_period_log_has_empty_columns():
    arrays = PeriodLog().arrays()
    assert list(arrays) == list(Measurement._fields) and all(a.size == 0 for a in arrays.values())


def _measurement() -> Measurement:
    return Measurement(*(0.0 for _ in Measurement._fields))


@pytest.mark.parametrize(
    ("make", "words"),
    [
        (lambda: PeriodLog(status_fields=("stance_x",)), "not ControllerStatus fields"),
        (lambda: PeriodLog(status_fields=("time_s",)), "Measurement fields too"),
        (lambda: PeriodLog().append(_measurement(), com_x_m=1.0), "shadow"),
        (lambda: PeriodLog(status_fields=("mode",)).append(_measurement()), "pass the controller's status"),
    ],
)
def test_period_log_rejects_ambiguous_or_missing_columns(make, words):
    with pytest.raises(ValueError, match=words):
        make()


def test_period_log_needs_the_same_extra_values_in_every_row():
    log = PeriodLog()
    log.append(_measurement(), base_x_m=0.0)
    with pytest.raises(ValueError, match=r"every row needs the extra values \['base_x_m'\]"):
        log.append(_measurement(), front_x_m=0.0)
    assert len(log) == 1 and not math.isnan(log.arrays()["base_x_m"][0])


def test_skipping_the_sensors_inside_a_period_changes_no_bit_of_the_motion_or_the_readings(monkeypatch):
    """The sensors are computed only in a period's last timestep: the state and every sensor
    reading after each period are those of a run that computes them at every timestep."""
    import lipm_push_env.sim.simulation as simulation

    wall_x = wall_position(Experiment(n_steps=6, touch_time_s=3.5))

    def run():
        sim = Simulation(6)
        sim.configure_obstacle(ObstacleParams(kind="wall", x_m=wall_x))
        sim.reset_standing()
        readings = []
        while sim.data.time < 5.0:
            m = sim.advance()
            assert sim.model.opt.disableflags == 0  # restored after the period's first timesteps
            readings.append((m, sim.data.qpos.copy(), sim.data.qvel.copy(), sim.data.sensordata.copy()))
        return readings

    skipping = run()
    monkeypatch.setattr(simulation, "_SENSORS_OFF", 0)
    every_step = run()
    assert any(m.push_force_est_n > 1.0 for m, *_ in skipping)  # the run reaches the wall and pushes
    for (m1, q1, v1, s1), (m2, q2, v2, s2) in zip(skipping, every_step, strict=True):
        assert m1 == m2 and np.array_equal(q1, q2) and np.array_equal(v1, v2) and np.array_equal(s1, s2)


def test_loop_arrays_read_and_write_what_the_data_attributes_do():
    """RobotState.read and ActuatorCommand.apply through the views kept once per MjData (the
    simulation's) are the reads and writes through the data's attributes."""
    sim = Simulation(4)
    sim.configure_obstacle(ObstacleParams(kind="none"))
    sim.reset_standing()
    sim.run_until(2.5)
    b, data = sim.biped, sim.data
    arrays = LoopArrays.of(b, data)
    viewed, direct = RobotState.read(b, data, 0.7, arrays), RobotState.read(b, data, 0.7)
    for field, value in zip(RobotState._fields, viewed):
        np.testing.assert_array_equal(value, getattr(direct, field), err_msg=field)
    assert viewed.com_x_m == b.com(data)[0] and viewed.qpos is not arrays.qpos  # copies, not views
    rng = np.random.default_rng(0)
    command = ActuatorCommand(rng.normal(size=6), rng.normal(size=6), rng.normal(size=4))
    command.apply(b, data, arrays)
    written = (data.act.copy(), data.ctrl.copy())
    data.act[:], data.ctrl[:] = 0.0, 0.0
    command.apply(b, data)
    np.testing.assert_array_equal(data.act, written[0])
    np.testing.assert_array_equal(data.ctrl, written[1])
    ix = b.slices
    np.testing.assert_array_equal(data.act[ix.leg_act], command.leg_setpoint)
    np.testing.assert_array_equal(data.ctrl[ix.arm_actuators], command.arm_torque)


def test_loop_arrays_refuse_indices_without_a_view():
    sim = Simulation(1)
    scattered = dataclasses.replace(sim.biped, arm_actuators=sim.biped.arm_actuators[::-1].copy())
    with pytest.raises(ValueError, match="arm_actuators are not consecutive"):
        LoopArrays.of(scattered, sim.data)
