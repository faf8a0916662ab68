"""Simulation.advance_checked: the cheap per-period check the environment uses inside a step."""

from __future__ import annotations

from lipm_push_env.params import ObstacleParams, PushParams
from lipm_push_env.reproduce import Experiment, wall_position
from lipm_push_env.simulation import Simulation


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
