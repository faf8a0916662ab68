"""The benchmark runs and reports its figures (on a tiny setting: the figures themselves are for
``lipm-push bench``, not for a timed test)."""

from __future__ import annotations

import argparse

import pytest

from lipm_push_env import benchmark


@pytest.fixture(scope="module")
def result():
    return benchmark.measure(episodes=1, seed=3, repeats=2, reference_steps=30)


def test_figures_are_consistent(result):
    assert result.env_steps > 0 and result.sim_time_s == pytest.approx(result.env_steps * 0.1)
    # Two mj_step calls per control period (the observers sample velocities before the last timestep).
    assert result.physics_calls == 2 * 5 * result.env_steps
    assert result.physics_steps == round(result.sim_time_s / 0.002)
    assert result.step_wall_s > result.physics_wall_s > 0
    assert len(result.pass_walls_s) == 2
    assert result.step_wall_s == min(step for step, _ in result.pass_walls_s)
    assert result.physics_wall_s == min(physics for _, physics in result.pass_walls_s)
    ratios = sorted(step / physics for step, physics in result.pass_walls_s)
    assert result.step_over_physics == pytest.approx(sum(ratios) / 2)  # the median of two
    assert sum(result.components.values()) == pytest.approx(1.0)
    assert 0 < result.components["physics: mujoco.mj_step"] < 1
    assert set(result.references) == set(benchmark.REFERENCE_ENVS)
    assert all(rtf > 0 for rtf in result.references.values())


def test_report_prints_every_figure_and_target(result):
    text = benchmark.report(result)
    for needle in ("real-time factor", "target >= 80", "raw mj_step", "target <= 2x", "Walker2d-v5 in this run", "by own time"):
        assert needle in text


@pytest.mark.parametrize("flag, value", [("episodes", 0), ("repeats", 0), ("reference_steps", -1)])
def test_bad_arguments_are_refused(flag, value):
    parser = argparse.ArgumentParser()
    benchmark.add_arguments(parser)
    args = parser.parse_args([])
    setattr(args, flag, value)
    with pytest.raises(SystemExit, match=flag.replace("_", "-")):
        benchmark.run(args)
