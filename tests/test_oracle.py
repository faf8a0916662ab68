"""The oracle baselines: both grids, the per-kind choices and the evaluation, on tiny settings."""

from __future__ import annotations

import json

from lipm_push_env import cli, constant
from lipm_push_env.oracle import POLICIES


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
