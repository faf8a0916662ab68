"""scripts/v3_study.py on a hand-made study folder: its per-run rows, paired counts and per-learner
means are the counts a loop counts, its probability of improvement is rliable's on the same
matrices, and its outcome table holds every policy's outcome of every scenario."""

from __future__ import annotations

import csv
import json

import numpy as np
import pytest
from repo_scripts import load_script

KINDS = ("wall", "person")


def _record(policy: str, scenario_id: int, success: bool) -> dict:
    kind = KINDS[scenario_id % 2]
    return {"policy": policy, "scenario_id": scenario_id, "seed": 1_000_000 + scenario_id, "obstacle_kind": kind,
            "demand": "stop" if kind == "wall" else "yield", "is_success": success,
            "outcome": "stopped" if success else "collided"}


def _write(path, records) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text("".join(json.dumps(r) + "\n" for r in records), encoding="utf-8")


def _study(tmp_path, n: int = 8):
    """residual seeds 0 and 1, memory seed 0, over baselines analytic and identify_excite."""
    root = tmp_path / "study"
    fails = {"analytic": {0, 1, 2, 3}, "identify_excite": {1, 3}, ("residual", 0): {3}, ("residual", 1): {1, 3, 5}, ("memory", 0): set()}
    baselines = [_record(p, s, s not in fails[p]) for p in ("analytic", "identify_excite") for s in range(n)]
    for learner, seeds in (("residual", (0, 1)), ("memory", (0,))):
        folder = root / learner
        _write(folder / "baselines" / "evaluation" / "episodes.jsonl", baselines)
        (folder / "study.json").write_text("{}", encoding="utf-8")
        for seed in seeds:
            run = folder / "runs" / f"{learner}-s{seed}"
            _write(run / "final" / "episodes.jsonl", [_record("residual", s, s not in fails[(learner, seed)]) for s in range(n)])
            done = {"seed": seed, "method": learner, "train_timesteps": 400, "train_wall_time_s": 60.0,
                    "curve": [{"steps": 400, "success": 0.5 + 0.1 * seed}]}
            (run / "done.json").write_text(json.dumps(done), encoding="utf-8")
    return root


def test_the_study_tables_count_the_episodes(tmp_path, capsys):
    script = load_script("scripts/v3_study.py")
    root = _study(tmp_path)
    summary, outcomes = tmp_path / "summary.json", tmp_path / "outcomes.csv"
    assert script.main([str(root), "--reps", "50", "--json", str(summary), "--outcomes", str(outcomes)]) == 0
    out = capsys.readouterr().out
    # residual seed 0 fails scenario 3 only: 7/8; identify_excite fails 1 and 3, so 1 win, 0 losses; analytic fails 0-3: 3 wins.
    assert "| residual | 0 | 87.5% " in out and "| 1 / 0, 1 | 3 / 0, 0.25 |" in out
    assert "| residual | 1 | 62.5% " in out and "| 0 / 1, 1 |" in out
    figures = json.loads(summary.read_text(encoding="utf-8"))
    residual = figures["learners"]["residual"]
    assert residual["success"]["mean"] == pytest.approx((7 / 8 + 5 / 8) / 2)
    assert residual["seeds"]["1"]["vs_best_fixed"] == {"wins": 0, "losses": 1, "p": 1.0}
    assert residual["median_seed"] == 0  # the lower middle of two by the validation's last score
    assert figures["learners"]["memory"]["success"]["mean"] == 1.0
    # per kind: memory solves every wall and person; identify_excite every wall and half the persons.
    assert figures["learners"]["memory"]["probability_of_improvement"]["identify_excite"]["value"] == pytest.approx(0.75)
    assert figures["baselines"]["identify_excite"]["success_by_kind"] == {"wall": 1.0, "person": 0.5}
    with outcomes.open(newline="", encoding="utf-8") as handle:
        rows = list(csv.DictReader(handle))
    assert len(rows) == 8 and rows[3]["residual-s0"] == "collided:0" and rows[3]["memory-s0"] == "stopped:1"
    assert [r["analytic"] for r in rows[:5]] == ["collided:0"] * 4 + ["stopped:1"]


def test_the_probability_of_improvement_is_rliable_s(tmp_path):
    from rliable import metrics

    # Two tasks: memory [1, 1] against identify_excite [1, 0.5]: each task's pairwise comparison,
    # ties counting half, averaged: (0.5 + 1) / 2.
    assert metrics.probability_of_improvement(np.array([[1.0, 1.0]]), np.array([[1.0, 0.5]])) == pytest.approx(0.75)


def test_a_run_of_other_scenarios_is_refused(tmp_path):
    script = load_script("scripts/v3_study.py")
    root = _study(tmp_path)
    store = root / "memory" / "runs" / "memory-s0" / "final" / "episodes.jsonl"
    _write(store, [_record("residual", s, True) for s in range(6)])
    with pytest.raises(SystemExit, match="other scenarios"):
        script.main([str(root), "--reps", "20"])


def test_an_empty_folder_says_what_it_needs(tmp_path):
    script = load_script("scripts/v3_study.py")
    with pytest.raises(SystemExit, match="no finished run"):
        script.main([str(tmp_path), "--reps", "20"])


def test_the_committed_study_gives_the_page_s_figures(tmp_path):
    """docs/v3.md's study table, recomputed from results/v3-study's committed episodes."""
    from pathlib import Path

    script = load_script("scripts/v3_study.py")
    root = Path(__file__).resolve().parents[1]
    summary = tmp_path / "summary.json"
    assert script.main([str(root / "results" / "v3-study"), "--reps", "200", "--json", str(summary)]) == 0
    figures = json.loads(summary.read_text(encoding="utf-8"))
    residual = figures["learners"]["residual"]
    page = (root / "docs" / "v3.md").read_text(encoding="utf-8")
    study = " ".join(page[page.index("## Learning on v3"):page.index("## What is left")].split())
    assert len(residual["seeds"]) == 5
    assert f"| {100 * residual['safe']:.1f}% |" in study
    for seed in sorted(residual["seeds"]):
        paired = residual["seeds"][seed]["vs_best_fixed"]
        assert f"{paired['wins']} / {paired['losses']} (" in study, (seed, paired)
    for name, learner in figures["learners"].items():  # every learner's row: seeds, each seed's success, the mean (the residual's in bold)
        seeds = ", ".join(f"{100 * learner['seeds'][s]['success']:.1f}" for s in sorted(learner["seeds"]))
        mean, bold = learner["success"], "**" if name == "residual" else ""
        interval = f"{100 * mean['mean']:.1f}% [{100 * mean['low']:.1f}%, {100 * mean['high']:.1f}%]"
        assert f"| {len(learner['seeds'])} | {seeds}% | {bold}{interval}{bold} |" in study, name
    assert residual["median_seed"] == 0 and "seed 0" in study
    assert figures["baselines"]["identify_excite"]["success"] == 0.885 == max(
        figures["baselines"][p]["success"] for p in ("analytic", "constant", "tuned", "identify", "identify_excite"))
