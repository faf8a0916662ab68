"""scripts/v3_sac_actor_freeze.py on lipm-push train's quick SAC settings: the actor does not move
while frozen and learns once released, every training episode is recorded, and the table counts
them per window."""

from __future__ import annotations

import csv

import pytest
import torch
from repo_scripts import load_script

script = load_script("scripts/v3_sac_actor_freeze.py")


def _same(a, b) -> bool:
    return all(torch.equal(x, y) for x, y in zip(a, b, strict=True))


def test_the_frozen_actor_keeps_its_start_and_learns_once_released(tmp_path):
    freeze = script.run(200, 384, 0, tmp_path / "run", quick=True)  # quick: updates from step 64
    assert freeze.at_release is not None and _same(freeze.initial, freeze.at_release)
    final = [p.detach() for p in freeze.model.policy.actor.parameters()]
    assert not _same(freeze.at_release, final)
    assert all(p.requires_grad for p in freeze.model.policy.actor.parameters())
    with (tmp_path / "run" / script.EPISODES_FILE).open(encoding="utf-8") as handle:
        rows = list(csv.DictReader(handle))
    assert len(rows) == len(freeze.episodes) > 0
    assert [int(r["end_step"]) for r in rows] == sorted(int(r["end_step"]) for r in rows)


def test_an_unfrozen_actor_moves_from_the_first_updates(tmp_path):
    freeze = script.run(0, 384, 0, tmp_path / "run", quick=True)
    assert _same(freeze.initial, freeze.at_release)  # released before any update
    assert not _same(freeze.initial, [p.detach() for p in freeze.model.policy.actor.parameters()])


def test_windows_count_the_episodes_that_end_in_them():
    episodes = [(10, True), (20, False), (25, True), (40, True)]
    assert script.windows(episodes, 20, 45) == [(0, 20, 2, 1), (20, 40, 2, 2), (40, 45, 0, 0)]
    with pytest.raises(ValueError, match="steps must be >= 0"):
        script.FreezeActor(-1)


def test_the_table_names_each_setting_and_marks_the_frozen_windows(tmp_path, capsys):
    assert script.main(["--quick", "--freeze-steps", "0", "256", "--window", "128", "--out-dir", str(tmp_path)]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[0] == "| env steps | actor frozen for 0: success (episodes) | actor frozen for 256: success (episodes) |"
    assert out[2].startswith("| 0-128 | ") and out[2].count("(frozen)") == 1 and out[3].count("(frozen)") == 1
    assert "(frozen)" not in out[4]
    assert (tmp_path / "freeze-256" / script.EPISODES_FILE).is_file()
