"""The oracle baselines: both grids, the per-kind choices and the evaluation, on tiny settings."""

from __future__ import annotations

import json

import pytest

from lipm_push_env import cli

from lipm_push_env.experiments import constant
from lipm_push_env.experiments.oracle import POLICIES


def test_a_tiny_oracle_run_plays_each_grids_choices_on_the_evaluation_set(tmp_path):
    grid, out = tmp_path / "grid", tmp_path / "oracle"
    args = ["oracle", "--points", "3", "--episodes", "8", "--eval-episodes", "8", "--grid-dir", str(grid),
            "--out-dir", str(out), "--workers", "1", "--no-progress"]
    assert cli.main(args) == 0
    report = json.loads((out / "oracle.json").read_text())
    start = constant.search("LipmPush-v1", 3, 8, grid, progress=False)  # resumed from the stored grid: nothing runs again
    contact = json.loads((out / "grid-from-contact" / "episodes.jsonl").read_text().splitlines()[0])
    assert contact["policy"].startswith("grid-")
    rows = report["policies"]
    assert list(rows) == list(POLICIES)
    assert rows["kind_oracle"]["actions"] == {kind: row["action"] for kind, row in start["by_kind"].items()}
    assert rows["best_constant"]["actions"] == {"all": start["action"]}
    assert rows["analytic"]["actions"] == {"all": [0.0, 0.0]}
    assert [rows[p]["acts_from"] for p in POLICIES] == ["start", "start", "contact", "start", "contact"]
    assert [rows[p]["knows_kind"] for p in POLICIES] == [False, False, False, True, True]
    for row in rows.values():
        assert row["success"]["n"] == 8 and sum(k["n"] for k in row["by_kind"].values()) == 8
        assert 0.0 <= row["success"]["interval"][0] <= row["success"]["rate"] <= row["success"]["interval"][1] <= 1.0
    # The kind oracle on the training grid sums each kind's best point: never below the best single point.
    assert rows["kind_oracle"]["training_grid"]["successes"] >= rows["best_constant"]["training_grid"]["successes"]
    assert rows["kind_oracle_from_contact"]["training_grid"]["successes"] >= rows["best_constant_from_contact"]["training_grid"]["successes"]
    text = (out / "oracle.md").read_text()
    assert all(f"| {policy} |" in text for policy in POLICIES)
    # One constant per scenario in hindsight bounds the kind oracles on the same training grid.
    for grid_name, oracle_name in (("start", "kind_oracle"), ("contact", "kind_oracle_from_contact")):
        ceiling = report["grids"][grid_name]["hindsight"]
        assert ceiling["n"] == 8 and sum(k["n"] for k in ceiling["by_kind"].values()) == 8
        assert ceiling["successes"] >= rows[oracle_name]["training_grid"]["successes"]
        assert f"| {grid_name} | {ceiling['successes']}/8 |" in text
    assert report["grids"]["start"]["by_kind"] == start["by_kind"] and report["grids"]["contact"]["from_contact"] is True


def test_without_noise_the_noisy_analytic_controller_is_the_analytic_one():
    from lipm_push_env.experiments.constant import SET_SEED, TRAIN_SEED_BASE
    from lipm_push_env.experiments.episodes import env_scenario_ranges, run_episode
    from lipm_push_env.experiments.evaluation import make_scenario_set
    from lipm_push_env.experiments.oracle import noisy_analytic_successes

    scenarios = make_scenario_set(env_scenario_ranges("LipmPush-v1"), 4, SET_SEED)
    analytic = [run_episode("analytic", s, TRAIN_SEED_BASE + i, False, env_id="LipmPush-v1") for i, s in enumerate(scenarios)]
    expected = {}
    for s, r in zip(scenarios, analytic):
        won, n = expected.get(s.obstacle_kind, (0, 0))
        expected[s.obstacle_kind] = (won + r.is_success, n + 1)
    assert noisy_analytic_successes(0.0, episodes=4) == expected
    with pytest.raises(ValueError, match="std must be >= 0"):
        noisy_analytic_successes(-0.1, episodes=4)
    with pytest.raises(ValueError, match="entry must be one of"):
        noisy_analytic_successes(0.1, entry="a2", episodes=4)
