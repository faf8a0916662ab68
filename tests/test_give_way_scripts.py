"""scripts/give_way.py and scripts/give_way_threshold.py on the first scenarios of v1's evaluation set."""

from __future__ import annotations

import functools

import pytest
from repo_scripts import load_script

from lipm_push_env.envs.registration import ENV_ID_V1
from lipm_push_env.experiments.episodes import run_episode
from lipm_push_env.experiments.evaluation import EVAL_SEED_BASE, run_evaluation
from lipm_push_env.experiments.study import StudyConfig, evaluation_set


def test_give_way_counts_the_boards_and_viscous_boxes_by_decision(capsys):
    script = load_script("scripts/give_way.py")
    scenarios = evaluation_set(StudyConfig())[:8]
    wanted = sum(s.obstacle_kind in script.KINDS for s in scenarios)
    assert wanted > 0
    assert script.main(["--episodes", "8"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0] == "| kind | policy | give-way decided | outcome | episodes |"
    rows = [line.strip("|").split("|") for line in lines[2:]]
    assert sum(int(r[-1]) for r in rows) == wanted and {r[1].strip() for r in rows} == {"analytic"}
    assert all(r[2].strip() in ("push-through", "no push-through") for r in rows)
    with pytest.raises(SystemExit):
        script.main(["--episodes", "8", "no-equals-sign"])


def test_give_way_threshold_pairs_each_threshold_with_the_base(tmp_path, capsys):
    script = load_script("scripts/give_way_threshold.py")
    # The base: the default controller's episodes of the same scenarios and seeds.
    episode_fn = functools.partial(run_episode, env_id=ENV_ID_V1)
    run_evaluation(episode_fn, ["analytic"], evaluation_set(StudyConfig())[:3], tmp_path / "base", progress=False,
                   n_examples=0, seed_base=EVAL_SEED_BASE)
    base = tmp_path / "base" / "episodes.jsonl"
    assert script.main(["--out", str(tmp_path / "runs"), "--base", str(base), "--episodes", "3", "0.005", "0.04"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[2].startswith("| base: analytic |")
    assert lines[3].startswith("| threshold 5 mm |") and lines[3].endswith("| 0 / 0 | 1.00 |")  # the default threshold is the base
    assert lines[4].startswith("| threshold 40 mm |")
