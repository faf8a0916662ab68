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
    assert all(len(rates) == 2 and min(rates) > 0 for rates in result.reference_passes.values())
    assert result.references == {env_id: max(rates) for env_id, rates in result.reference_passes.items()}
    assert result.scaled_real_time_factor > 0


def _result(pass_walls_s, reference_passes):
    return benchmark.BenchResult(
        env_steps=100, sim_time_s=10.0, step_wall_s=min(s for s, _ in pass_walls_s), physics_calls=1000,
        physics_steps=5000, physics_wall_s=min(p for _, p in pass_walls_s), pass_walls_s=pass_walls_s,
        components={}, profile={}, reference_passes=reference_passes,
    )


def test_scaled_real_time_factor_is_the_median_ratio_to_walker2d_times_80():
    # Passes at 100x, 50x, 200x real time; Walker2d at 50x, 50x, 100x right after each: ratios 2, 1, 2.
    r = _result(((0.1, 0.05), (0.2, 0.1), (0.05, 0.02)), {"Walker2d-v5": (50.0, 50.0, 100.0), "Humanoid-v5": (1.0, 1.0, 1.0)})
    assert r.real_time_factor == pytest.approx(200.0)
    assert r.scaled_real_time_factor == pytest.approx(160.0)
    assert r.references == {"Walker2d-v5": 100.0, "Humanoid-v5": 1.0}
    assert "real-time factor  160.0 (target >= 80: met)" in benchmark.report(r)
    # Slower than Walker2d in every pass: below the target whatever the machine's speed.
    slow = _result(((0.2, 0.1), (0.2, 0.1)), {"Walker2d-v5": (60.0, 60.0)})
    assert slow.scaled_real_time_factor == pytest.approx(80.0 * 50.0 / 60.0)
    scaled_line = next(line for line in benchmark.report(slow).splitlines() if "scaled to" in line)
    assert scaled_line.endswith("real-time factor   66.7 (target >= 80: MISSED)")
    assert _result(((0.1, 0.05),), {}).scaled_real_time_factor is None
    assert "scaled to" not in benchmark.report(_result(((0.1, 0.05),), {}))


def test_report_prints_every_figure_and_target(result):
    text = benchmark.report(result)
    for needle in ("real-time factor", "target >= 80", "raw mj_step", "target <= 2x", "Walker2d-v5 in this run", "scaled to Walker2d-v5", "by own time"):
        assert needle in text


@pytest.mark.parametrize("flag, value", [("episodes", 0), ("repeats", 0), ("reference_steps", -1)])
def test_bad_arguments_are_refused(flag, value):
    parser = argparse.ArgumentParser()
    benchmark.add_arguments(parser)
    args = parser.parse_args([])
    setattr(args, flag, value)
    with pytest.raises(SystemExit, match=flag.replace("_", "-")):
        benchmark.run(args)
