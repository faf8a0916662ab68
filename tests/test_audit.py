"""lipm-push audit: which scenarios some policy solves, from synthetic episodes and a tiny real run."""

from __future__ import annotations

import functools
import json

import pytest

from lipm_push_env import cli
from lipm_push_env.envs.registration import ENV_ID_V2
from lipm_push_env.envs.scenarios import Scenario
from lipm_push_env.experiments.audit import audit_actions, feasibility
from lipm_push_env.experiments.episodes import run_episode
from lipm_push_env.experiments.evaluation import EVAL_SEED_BASE, make_scenario_set, run_evaluation
from lipm_push_env.experiments.episodes import env_scenario_ranges
from lipm_push_env.experiments.results import EpisodeResult


def test_the_grid_spans_the_named_entries_and_leaves_the_others_at_zero():
    actions = audit_actions(4, [0, 2], 3)
    assert len(actions) == 9 and actions["audit-0"] == (-1.0, 0.0, -1.0, 0.0) and actions["audit-4"] == (0.0,) * 4
    with pytest.raises(ValueError, match="entries must be distinct action indices in \\[0, 4\\)"):
        audit_actions(4, [0, 4], 3)
    with pytest.raises(ValueError, match="points must be an integer >= 2"):
        audit_actions(4, [0], 1)


def _result(policy, scenario_id, kind, success, outcome):
    return EpisodeResult.for_episode(
        policy, Scenario(obstacle_kind=kind), EVAL_SEED_BASE + scenario_id, outcome=outcome, is_success=success,
        demand="stop", episode_return=0.0, episode_steps=1, sim_time_s=0.1, final_gap_m=0.05, max_push_force_n=1.0,
        min_zmp_margin_m=0.05,
    ).replace(scenario_id=scenario_id)


def test_a_scenario_is_solvable_when_any_policy_succeeds_and_the_unsolved_ones_are_listed():
    results = [
        _result("a", 0, "wall", True, "stopped"), _result("b", 0, "wall", True, "stopped"),
        _result("a", 1, "board", False, "collided"), _result("b", 1, "board", True, "stopped"),
        _result("a", 2, "board", False, "collided"), _result("b", 2, "board", False, "stalled"),
    ]
    found = feasibility(results, 3)
    assert (found["solvable"], found["n"]) == (2, 3)
    assert found["by_class"] == {"board/stop": {"solvable": 1, "n": 2}, "wall/stop": {"solvable": 1, "n": 1}}
    assert found["solved_alone_by"] == {"b": 1}
    assert [u["scenario_id"] for u in found["unsolved"]] == [2] and found["unsolved"][0]["outcomes"] == {"collided": 1, "stalled": 1}
    with pytest.raises(ValueError, match="no episode of scenarios \\[3\\]"):
        feasibility(results, 4)


def test_a_tiny_audit_counts_an_evaluation_folders_policies_too(tmp_path):
    scenarios = make_scenario_set(env_scenario_ranges(ENV_ID_V2), 4, 0)
    run_evaluation(functools.partial(run_episode, env_id=ENV_ID_V2), ["analytic"], scenarios, tmp_path / "eval",
                   progress=False, n_examples=0)
    assert cli.main(["audit", "--env-id", ENV_ID_V2, "--episodes", "4", "--points", "2", "--entries", "2", "--out-dir",
                     str(tmp_path / "audit"), "--eval-dir", str(tmp_path / "eval"), "--workers", "1", "--no-progress"]) == 0
    found = json.loads((tmp_path / "audit" / "audit.json").read_text())
    assert found["n"] == 4 and found["policies"] == ["analytic"] and found["grid"]["actions"] == 2
    assert found["solvable"] >= found["grid"]["solvable"]


def test_an_audit_under_env_kwargs_plays_them_and_names_its_best_action(tmp_path):
    assert cli.main(["audit", "--env-id", ENV_ID_V2, "--episodes", "4", "--points", "2", "--entries", "2", "--out-dir",
                     str(tmp_path / "audit"), "--workers", "1", "--no-progress", "--env-kwarg", "time_limit_steps=10"]) == 0
    found = json.loads((tmp_path / "audit" / "audit.json").read_text())
    assert found["env_kwargs"] == {"time_limit_steps": 10}
    assert found["grid"]["best"]["name"] in ("audit-0", "audit-1") and found["grid"]["best"]["successes"] <= 4
    episodes = [json.loads(line) for line in (tmp_path / "audit" / "episodes.jsonl").read_text().splitlines() if line]
    assert episodes and max(e["episode_steps"] for e in episodes) <= 10
    with pytest.raises(SystemExit, match=r"unknown argument\(s\) 'bogus'"):
        cli.main(["audit", "--episodes", "4", "--out-dir", str(tmp_path / "bad"), "--env-kwarg", "bogus=1"])
