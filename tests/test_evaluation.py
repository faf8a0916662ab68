"""The evaluation runner: the scenario set, the stored episodes, resume and parallel workers, on synthetic episodes."""

from __future__ import annotations

import functools
import json

import numpy as np
import pytest
from synthetic_episodes import synthetic_episode

from lipm_push_env.experiments.evaluation import EVAL_SEED_BASE, episode_records, load_results, make_scenario_set, run_evaluation
from lipm_push_env.envs.scenarios import ScenarioRanges
from lipm_push_env.experiments.results import EpisodeResult
from lipm_push_env.envs.scenarios import V2_KINDS, Scenario

POLICIES = ["analytic", "residual"]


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


# ---------------------------------------------------------------- scenario set


def test_scenario_set_is_deterministic_for_its_seed():
    ranges = ScenarioRanges()
    assert make_scenario_set(ranges, 30, seed=1) == make_scenario_set(ranges, 30, seed=1)
    assert make_scenario_set(ranges, 30, seed=1) != make_scenario_set(ranges, 30, seed=2)


@pytest.mark.parametrize("bins", [2, 3, 4, 6])
def test_scenario_set_covers_every_kind_and_every_bin_of_every_range_evenly(bins):
    ranges = ScenarioRanges(mass_range_kg=(2.0, 40.0), contact_phase_range=(0.2, 0.9), board_weight=1.0)
    scenarios = make_scenario_set(ranges, 96, seed=3)
    for kind in V2_KINDS:
        mine = [s for s in scenarios if s.obstacle_kind == kind]
        assert len(mine) == 24
        for key, (low, high) in (
            ("obstacle_mass_kg", ranges.mass_range_kg),
            ("friction", ranges.friction_range),
            ("damping_n_s_m", ranges.damping_range_n_s_m),
            ("contact_phase", ranges.contact_phase_range),
            ("stiffness_n_m", ranges.stiffness_range_n_m),
        ):
            counts, _ = np.histogram([getattr(s, key) for s in mine], bins=bins, range=(low, high))
            assert counts.tolist() == [24 // bins] * bins, key


def test_scenario_set_interleaves_kinds_and_skips_kinds_of_zero_weight():
    scenarios = make_scenario_set(ScenarioRanges(), 8, seed=0)
    assert [s.obstacle_kind for s in scenarios] == ["wall", "sliding", "viscous"] * 2 + ["wall", "sliding"]
    only = make_scenario_set(ScenarioRanges(wall_weight=0.0, viscous_weight=0.0), 4, seed=0)
    assert {s.obstacle_kind for s in only} == {"sliding"}


def test_a_scenario_set_without_boards_is_the_one_drawn_before_boards_existed():
    """The v0 evaluation set: three kinds, and the same numbers as without a stiffness column."""
    plain = make_scenario_set(ScenarioRanges(), 9, seed=0)
    assert {s.obstacle_kind for s in plain} == {"wall", "sliding", "viscous"}
    assert all(s.stiffness_n_m == Scenario().stiffness_n_m for s in plain)
    with_boards = make_scenario_set(ScenarioRanges(board_weight=1.0), 12, seed=0)
    assert [s.obstacle_kind for s in with_boards[:4]] == ["wall", "sliding", "viscous", "board"]


def test_scenario_set_rejects_too_few_scenarios_for_its_kinds():
    with pytest.raises(ValueError, match="n must be an integer >= 3"):
        make_scenario_set(ScenarioRanges(), 2, seed=0)
    with pytest.raises(ValueError, match="ScenarioRanges"):
        make_scenario_set({"mass_range_kg": (1.0, 2.0)}, 6, seed=0)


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


def test_episode_records_read_a_store_by_policy_and_scenario_without_touching_it(tmp_path, scenarios):
    results = run_evaluation(synthetic_episode, POLICIES, scenarios, tmp_path, progress=False)
    store = tmp_path / "episodes.jsonl"
    store.write_text(store.read_text() + '{"policy": "analytic", "scen', encoding="utf-8")  # an interrupted write
    before = store.read_bytes()
    records = episode_records(tmp_path)
    assert store.read_bytes() == before  # read only: the unfinished line stays for the resumed run to cut
    assert sorted(records) == sorted(POLICIES) and all(sorted(records[p]) == list(range(12)) for p in POLICIES)
    for result in results:
        record = records[result.policy][result.scenario_id]
        assert (record["outcome"], record["is_success"], record["seed"]) == (result.outcome, result.is_success, result.seed)
    with pytest.raises(FileNotFoundError, match="no episode store"):
        episode_records(tmp_path / "elsewhere")
    store.write_text(before.decode().replace('"policy"', "policy", 1), encoding="utf-8")
    with pytest.raises(ValueError, match="line 1 is not a JSON record"):
        episode_records(tmp_path)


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


def test_a_policy_whose_identity_changed_runs_again_and_the_others_resume(tmp_path, scenarios):
    first = Recorder()
    run_evaluation(first, POLICIES, scenarios[:3], tmp_path, progress=False, n_examples=2,
                   policy_ids={"analytic": "zero", "residual": "model-a"})
    assert len(first.calls) == 6 and len(list((tmp_path / "trajectories").glob("residual*"))) == 2
    same = Recorder()
    run_evaluation(same, POLICIES, scenarios[:3], tmp_path, progress=False, policy_ids={"analytic": "zero", "residual": "model-a"})
    assert same.calls == []
    retrained = Recorder()
    results = run_evaluation(retrained, POLICIES, scenarios[:3], tmp_path, progress=False, n_examples=2,
                             policy_ids={"analytic": "zero", "residual": "model-b"})
    assert retrained.calls == [("residual", i) for i in range(3)]  # the new model's episodes, not the old ones'
    assert len((tmp_path / "episodes.jsonl").read_text().splitlines()) == 6 and len(results) == 6
    assert json.loads((tmp_path / "policies.json").read_text()) == {"analytic": "zero", "residual": "model-b"}
    # Episodes stored without a recorded identity are not taken for the named policy's either.
    unnamed = tmp_path / "unnamed"
    run_evaluation(synthetic_episode, ["analytic"], scenarios[:2], unnamed, progress=False)
    named = Recorder()
    run_evaluation(named, ["analytic"], scenarios[:2], unnamed, progress=False, policy_ids={"analytic": "zero"})
    assert named.calls == [("analytic", 0), ("analytic", 1)]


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
