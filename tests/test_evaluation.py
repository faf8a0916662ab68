"""The evaluation runner and its statistics, driven by synthetic episode functions."""

from __future__ import annotations

import argparse
import functools
import json
import math
import zlib

import numpy as np
import pytest
from scipy import optimize, stats

from lipm_push_env import evaluation as ev
from lipm_push_env.evaluation import (
    EVAL_SEED_BASE,
    Binning,
    EpisodeResult,
    Rate,
    breakdown,
    heatmap_counts,
    load_results,
    make_scenario_set,
    outcome_counts,
    run_evaluation,
    success_rates,
    verdict,
    wilson_interval,
)
from lipm_push_env.params import ScenarioRanges
from lipm_push_env.scenarios import OBSTACLE_KINDS, Scenario

POLICIES = ["analytic", "residual"]


def synthetic_episode(policy: str, scenario: Scenario, seed: int, record_trajectory: bool) -> EpisodeResult:
    """A deterministic stand-in for the environment: success is a coin whose bias the scenario sets."""
    rng = np.random.default_rng([seed, zlib.crc32(policy.encode())])
    late = scenario.contact_phase > (0.8 if policy == "residual" else 0.6)
    success = bool(rng.uniform() < (0.2 if late else 0.9))
    t = np.linspace(0.0, 2.0, 21)
    return EpisodeResult.for_episode(
        policy,
        scenario,
        seed,
        outcome="stopped" if success else "collided",
        is_success=success,
        episode_return=float(rng.normal()),
        episode_steps=np.int64(400),
        sim_time_s=np.float32(2.0),
        final_gap_m=0.1 if success else -0.01,
        max_push_force_n=15.0 * rng.uniform(),
        min_zmp_margin_m=0.02,
        trajectory={"t_s": t, "base_x_m": 0.1 * t, "contact_time_s": 1.0} if record_trajectory else None,
    )


def failing_episode(policy: str, scenario: Scenario, seed: int, record_trajectory: bool, fail_seed: int) -> EpisodeResult:
    if seed == fail_seed:
        raise RuntimeError("simulated crash")
    return synthetic_episode(policy, scenario, seed, record_trajectory)


class Recorder:
    """An in-process episode function that logs its calls and can crash after a number of them."""

    def __init__(self, crash_after: int | None = None):
        self.calls: list[tuple[str, int]] = []
        self.crash_after = crash_after

    def __call__(self, policy, scenario, seed, record_trajectory):
        if self.crash_after is not None and len(self.calls) == self.crash_after:
            raise KeyboardInterrupt
        self.calls.append((policy, seed - EVAL_SEED_BASE))
        return synthetic_episode(policy, scenario, seed, record_trajectory)


@pytest.fixture(scope="module")
def scenarios():
    return make_scenario_set(ScenarioRanges(), 12, seed=5)


def _result(policy="analytic", success=True, **scenario):
    return EpisodeResult.for_episode(
        policy, Scenario(**scenario), 1, outcome="stopped" if success else "fell", is_success=success,
        episode_return=0.0, episode_steps=1, sim_time_s=0.1, final_gap_m=0.0, max_push_force_n=0.0, min_zmp_margin_m=0.0,
    )


# ---------------------------------------------------------------- scenario set


def test_scenario_set_is_deterministic_for_its_seed():
    ranges = ScenarioRanges()
    assert make_scenario_set(ranges, 30, seed=1) == make_scenario_set(ranges, 30, seed=1)
    assert make_scenario_set(ranges, 30, seed=1) != make_scenario_set(ranges, 30, seed=2)


@pytest.mark.parametrize("bins", [2, 3, 4, 6])
def test_scenario_set_covers_every_kind_and_every_bin_of_every_range_evenly(bins):
    ranges = ScenarioRanges(mass_range_kg=(2.0, 40.0), contact_phase_range=(0.2, 0.9))
    scenarios = make_scenario_set(ranges, 72, seed=3)
    for kind in OBSTACLE_KINDS:
        mine = [s for s in scenarios if s.obstacle_kind == kind]
        assert len(mine) == 24
        for key, (low, high) in (
            ("obstacle_mass_kg", ranges.mass_range_kg),
            ("friction", ranges.friction_range),
            ("damping_n_s_m", ranges.damping_range_n_s_m),
            ("contact_phase", ranges.contact_phase_range),
        ):
            counts, _ = np.histogram([getattr(s, key) for s in mine], bins=bins, range=(low, high))
            assert counts.tolist() == [24 // bins] * bins, key


def test_scenario_set_interleaves_kinds_and_skips_kinds_of_zero_weight():
    scenarios = make_scenario_set(ScenarioRanges(), 8, seed=0)
    assert [s.obstacle_kind for s in scenarios] == ["wall", "sliding", "viscous"] * 2 + ["wall", "sliding"]
    only = make_scenario_set(ScenarioRanges(wall_weight=0.0, viscous_weight=0.0), 4, seed=0)
    assert {s.obstacle_kind for s in only} == {"sliding"}


def test_scenario_set_rejects_too_few_scenarios_for_its_kinds():
    with pytest.raises(ValueError, match="n must be an integer >= 3"):
        make_scenario_set(ScenarioRanges(), 2, seed=0)
    with pytest.raises(ValueError, match="ScenarioRanges"):
        make_scenario_set({"mass_range_kg": (1.0, 2.0)}, 6, seed=0)


# ---------------------------------------------------------------- EpisodeResult


def test_episode_result_takes_numpy_scalars_and_round_trips_through_json(scenarios):
    result = synthetic_episode("analytic", scenarios[0], 11, False)
    assert type(result.episode_steps) is int and type(result.sim_time_s) is float
    again = EpisodeResult.from_record(json.loads(json.dumps(result.to_record())))
    assert again == result
    assert again.scenario == scenarios[0]


def test_episode_result_equality_ignores_wall_time_and_trajectory(scenarios):
    result = synthetic_episode("analytic", scenarios[0], 11, True)
    assert result.replace(wall_time_s=3.0, trajectory=None) == result
    assert result.replace(final_gap_m=0.5) != result


@pytest.mark.parametrize(
    ("changes", "message"),
    [
        ({"outcome": "won"}, "outcome must be one of"),
        ({"is_success": 1}, "is_success must be a bool"),
        ({"episode_steps": -1}, "episode_steps must be >= 0"),
        ({"max_push_force_n": float("inf")}, "max_push_force_n must be finite"),
        ({"policy": "../evil"}, "policy must be a name"),
        ({"obstacle_kind": "none"}, "obstacle_kind must be one of"),
        ({"contact_phase": 2.0}, "contact_phase must be <= 1"),
        ({"trajectory": {"t_s": [0.0, 1.0], "cog_x": [0.0, 1.0]}}, "unknown key"),
        ({"trajectory": {"t_s": [0.0, 1.0], "cog_x_m": [0.0]}}, r"cog_x_m.*len\(t_s\) = 2"),
        ({"trajectory": {"cog_x_m": [0.0]}}, "no t_s"),
        ({"trajectory": {"t_s": [0.0], "contact_time_s": [1.0, 2.0]}}, "contact_time_s.*scalar"),
    ],
)
def test_episode_result_rejects_bad_fields_naming_them(changes, message):
    with pytest.raises(ValueError, match=message):
        _result().replace(**changes)


# ---------------------------------------------------------------- running


def test_run_stores_every_episode_with_paired_seeds_and_example_trajectories(tmp_path, scenarios):
    results = run_evaluation(synthetic_episode, POLICIES, scenarios, tmp_path, progress=False, n_examples=2)
    assert [(r.scenario_id, r.policy) for r in results] == [(i, p) for i in range(12) for p in POLICIES]
    assert all(r.seed == EVAL_SEED_BASE + r.scenario_id and r.scenario == scenarios[r.scenario_id] for r in results)
    assert [r.scenario_id for r in results if r.trajectory is not None] == [0, 0, 1, 1]
    assert all(r.wall_time_s > 0 for r in results)
    lines = (tmp_path / "episodes.jsonl").read_text().splitlines()
    assert len(lines) == 24
    assert sorted(p.name for p in (tmp_path / "trajectories").iterdir()) == [
        "analytic-000000.npz", "analytic-000001.npz", "residual-000000.npz", "residual-000001.npz",
    ]
    loaded = load_results(tmp_path)
    assert sorted(loaded, key=lambda r: (r.scenario_id, r.policy)) == results
    np.testing.assert_array_equal(loaded[0].trajectory["base_x_m"], results[0].trajectory["base_x_m"])


def test_an_interrupted_run_resumes_without_losing_or_repeating_an_episode(tmp_path, scenarios):
    crashing = Recorder(crash_after=7)
    with pytest.raises(KeyboardInterrupt):
        run_evaluation(crashing, POLICIES, scenarios, tmp_path, progress=False)
    assert len(load_results(tmp_path)) == 7

    resumed = Recorder()
    results = run_evaluation(resumed, POLICIES, scenarios, tmp_path, progress=False)
    everything = [(p, i) for i in range(12) for p in POLICIES]
    assert resumed.calls == everything[7:]
    assert len(results) == 24 and len((tmp_path / "episodes.jsonl").read_text().splitlines()) == 24
    assert results == run_evaluation(synthetic_episode, POLICIES, scenarios, tmp_path / "fresh", progress=False)

    idle = Recorder()
    run_evaluation(idle, POLICIES, scenarios, tmp_path, progress=False)
    assert idle.calls == []


def test_resume_drops_a_line_cut_short_and_runs_that_episode_again(tmp_path, scenarios):
    run_evaluation(synthetic_episode, POLICIES, scenarios[:2], tmp_path, progress=False)
    path = tmp_path / "episodes.jsonl"
    lines = path.read_text().splitlines(keepends=True)
    path.write_text("".join(lines[:-1]) + lines[-1][:40])
    again = Recorder()
    results = run_evaluation(again, POLICIES, scenarios[:2], tmp_path, progress=False)
    assert again.calls == [("residual", 1)]
    assert len(results) == 4 and len(path.read_text().splitlines()) == 4


def test_more_policies_later_runs_only_the_new_policy(tmp_path, scenarios):
    run_evaluation(synthetic_episode, ["analytic"], scenarios[:3], tmp_path, progress=False)
    later = Recorder()
    results = run_evaluation(later, ["analytic", "no_arm"], scenarios[:3], tmp_path, progress=False)
    assert later.calls == [("no_arm", i) for i in range(3)]
    assert [r.policy for r in results] == ["analytic", "no_arm"] * 3


def test_resume_refuses_results_of_another_scenario_set(tmp_path, scenarios):
    run_evaluation(synthetic_episode, POLICIES, scenarios[:3], tmp_path, progress=False)
    other = make_scenario_set(ScenarioRanges(), 3, seed=99)
    with pytest.raises(ValueError, match="not in this scenario set"):
        run_evaluation(synthetic_episode, POLICIES, other, tmp_path, progress=False)
    fresh = Recorder()
    run_evaluation(fresh, POLICIES, other, tmp_path, progress=False, resume=False)
    assert len(fresh.calls) == 6 and len(load_results(tmp_path)) == 6


def test_parallel_results_equal_serial_ones_and_a_crash_in_a_worker_keeps_the_rest(tmp_path, scenarios):
    serial = run_evaluation(synthetic_episode, POLICIES, scenarios, tmp_path / "serial", progress=False)
    parallel = run_evaluation(synthetic_episode, POLICIES, scenarios, tmp_path / "parallel", workers=2, progress=False)
    assert parallel == serial

    crash = functools.partial(failing_episode, fail_seed=EVAL_SEED_BASE + 5)
    with pytest.raises(RuntimeError, match="simulated crash"):
        run_evaluation(crash, POLICIES, scenarios, tmp_path / "crash", workers=2, progress=False)
    kept = load_results(tmp_path / "crash")
    assert all(r.scenario_id != 5 for r in kept)
    assert len({(r.policy, r.scenario_id) for r in kept}) == len(kept)
    rest = Recorder()
    assert run_evaluation(rest, POLICIES, scenarios, tmp_path / "crash", progress=False) == serial
    assert sorted(rest.calls) == sorted(set((p, i) for i in range(12) for p in POLICIES) - {(r.policy, r.scenario_id) for r in kept})


def test_a_lambda_cannot_run_in_workers_and_a_wrong_result_is_caught(tmp_path, scenarios):
    with pytest.raises(ValueError, match="picklable"):
        run_evaluation(lambda *a: synthetic_episode(*a), POLICIES, scenarios, tmp_path, workers=2, progress=False)
    with pytest.raises(ValueError, match="asked for"):
        run_evaluation(lambda p, s, seed, r: synthetic_episode(p, s, seed + 1, r), POLICIES, scenarios, tmp_path, progress=False)
    with pytest.raises(ValueError, match="must return an EpisodeResult"):
        run_evaluation(lambda *a: None, POLICIES, scenarios, tmp_path, progress=False)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"policies": []}, "policies"),
        ({"policies": ["a", "a"]}, "distinct"),
        ({"policies": ["a b"]}, "policy names"),
        ({"workers": 0}, "workers"),
        ({"n_examples": -1}, "n_examples"),
        ({"scenarios": []}, "scenarios"),
    ],
)
def test_run_rejects_bad_arguments(tmp_path, scenarios, kwargs, message):
    arguments = {"policies": POLICIES, "scenarios": scenarios, **kwargs}
    with pytest.raises(ValueError, match=message):
        run_evaluation(synthetic_episode, out_dir=tmp_path, progress=False, **arguments)


def test_progress_bar_counts_resumed_episodes_as_done(tmp_path, scenarios, capsys):
    run_evaluation(synthetic_episode, POLICIES, scenarios[:2], tmp_path, progress=False)
    run_evaluation(synthetic_episode, POLICIES, scenarios[:3], tmp_path, progress=True)
    err = capsys.readouterr().err
    assert "4/6" in err and "6/6" in err


# ---------------------------------------------------------------- statistics


def _wilson_by_root_finding(successes, n, z=1.959963984540054):
    """The Wilson interval as its definition: the p with |phat - p| = z sqrt(p (1 - p) / n)."""
    phat = successes / n

    def gap(p):
        return (phat - p) ** 2 - z * z * p * (1 - p) / n

    # at 0/n and n/n one end is the observed rate itself, a root that bracketing must step past
    low = 0.0 if successes == 0 else optimize.brentq(gap, 0.0, min(phat, 1 - 1e-12), xtol=1e-14)
    high = 1.0 if successes == n else optimize.brentq(gap, max(phat, 1e-12), 1.0, xtol=1e-14)
    return low, high


@pytest.mark.parametrize(("successes", "n"), [(0, 10), (10, 10), (5, 10), (1, 3), (37, 120), (119, 120), (0, 1)])
def test_wilson_interval_matches_its_definition(successes, n):
    assert wilson_interval(successes, n) == pytest.approx(_wilson_by_root_finding(successes, n), abs=1e-10)


def test_wilson_interval_holds_the_observed_rate_exactly():
    """Rounding must not put the rate outside its interval (300/300 once gave an upper bound of
    1 - 1e-16, and the report's error bars refused the negative length)."""
    for n in range(1, 601):
        for successes in {0, 1, n // 2, n - 1, n}:
            low, high = wilson_interval(successes, n)
            assert low <= successes / n <= high
        assert wilson_interval(n, n)[1] == 1.0 and wilson_interval(0, n)[0] == 0.0


def test_wilson_interval_known_values():
    z2 = stats.norm.ppf(0.975) ** 2
    assert wilson_interval(0, 10) == pytest.approx((0.0, z2 / (10 + z2)))
    assert wilson_interval(10, 10) == pytest.approx((10 / (10 + z2), 1.0))
    assert wilson_interval(5, 10) == pytest.approx((0.236593, 0.763407), abs=1e-6)
    low, high = wilson_interval(5, 10, confidence=0.99)
    assert low < 0.236593 and high > 0.763407


@pytest.mark.parametrize(("successes", "n", "confidence"), [(1, 0, 0.95), (-1, 5, 0.95), (6, 5, 0.95), (1.5, 5, 0.95), (1, 5, 1.0)])
def test_wilson_interval_rejects_bad_counts(successes, n, confidence):
    with pytest.raises(ValueError):
        wilson_interval(successes, n, confidence)


def test_breakdowns_and_heatmap_count_what_a_loop_counts(scenarios):
    results = [synthetic_episode(p, s, EVAL_SEED_BASE + i, False) for i, s in enumerate(make_scenario_set(ScenarioRanges(), 60, 4)) for p in POLICIES]
    binning = Binning.from_ranges(ScenarioRanges(), bins=3)
    phases = breakdown(results, "phase", binning)
    for policy in POLICIES:
        for b, label in enumerate(ev.strata("phase", binning)):
            mine = [r for r in results if r.policy == policy and b / 3 <= r.contact_phase < (b + 1) / 3]
            assert phases[policy][label] == Rate(sum(r.is_success for r in mine), len(mine))
    successes, episodes = heatmap_counts(results, "analytic", "kind", "phase", binning)
    assert episodes.sum() == 60 and episodes[0].sum() == 20 and successes.sum() == success_rates(results)["analytic"].successes
    kinds = breakdown(results, "kind")
    assert sum(rate.n for rate in kinds["residual"].values()) == 60
    counts = outcome_counts(results)
    assert counts["analytic"]["stopped"] == success_rates(results)["analytic"].successes
    assert sum(counts["analytic"].values()) == 60


def test_binning_puts_values_beyond_the_edges_in_the_end_bins_and_rejects_bad_edges():
    binning = Binning((1.0, 5.0, 10.0), (0.0, 1.0), (0.0, 0.5, 1.0))
    assert ev.stratum_index(_result(obstacle_mass_kg=50.0), "mass", binning) == 1
    assert ev.stratum_index(_result(obstacle_mass_kg=0.5), "mass", binning) == 0
    assert ev.stratum_index(_result(contact_phase=0.5), "phase", binning) == 1
    assert ev.strata("mass", binning) == ["1-5 kg", "5-10 kg"]
    with pytest.raises(ValueError, match="mass_edges_kg"):
        Binning((1.0, 1.0), (0.0, 1.0), (0.0, 1.0))
    with pytest.raises(ValueError, match="needs a Binning"):
        ev.strata("mass")


def test_verdict_states_the_target_from_the_counts():
    def results(policy, wins_by_kind, n=20):
        return [_result(policy, i < wins, obstacle_kind=kind) for kind, wins in wins_by_kind.items() for i in range(n)]

    base = results("analytic", {"wall": 10, "sliding": 8, "viscous": 9})
    good = verdict(base + results("residual", {"wall": 19, "sliding": 18, "viscous": 20}))
    assert good.higher and good.above and not good.overlap and good.worse_kinds == [] and good.met
    assert good.candidate_rate == Rate(57, 60) and good.by_kind["wall"] == (Rate(19, 20), Rate(10, 20))
    close = verdict(base + results("residual", {"wall": 12, "sliding": 10, "viscous": 9}))
    assert close.higher and close.overlap and not close.above and not close.met
    uneven = verdict(base + results("residual", {"wall": 20, "sliding": 20, "viscous": 8}))
    assert uneven.above and uneven.worse_kinds == ["viscous"] and not uneven.met
    lower = verdict(results("analytic", {"wall": 20, "sliding": 20, "viscous": 20}) + results("residual", {"wall": 2, "sliding": 1, "viscous": 0}))
    assert not lower.higher and not lower.overlap and not lower.above and not lower.met
    assert verdict(base) is None


def test_rate_prints_rate_interval_and_counts():
    low, high = wilson_interval(3, 4)
    assert str(Rate(3, 4)) == f"75.0% [{low:.1%}, {high:.1%}] (3/4)"
    assert math.isclose(Rate(3, 4).rate, 0.75)


def test_command_line_options_build_the_ranges():
    parser = argparse.ArgumentParser()
    ev.add_arguments(parser)
    args = parser.parse_args(["--kinds", "wall", "viscous", "--mass-kg", "2", "30", "--contact-phase", "0.5", "1"])
    ranges = ev.ranges_from_args(args)
    assert ranges.kind_weights == {"wall": 1.0, "sliding": 0.0, "viscous": 1.0}
    assert ranges.mass_range_kg == (2.0, 30.0) and ranges.contact_phase_range == (0.5, 1.0)
    assert ranges.friction_range == ScenarioRanges().friction_range
    assert args.policies == ["analytic", "residual", "no_arm"]
