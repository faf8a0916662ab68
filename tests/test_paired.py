"""lipm-push paired: the sign test's arithmetic and a table from hand-made episode files."""

from __future__ import annotations

import csv
import json
import math
import subprocess
import sys
from pathlib import Path

import pytest
from repo_scripts import ROOT

from lipm_push_env import cli
from lipm_push_env.experiments.stats import sign_test_p


def test_the_sign_test_is_the_exact_binomial_one():
    # 9 wins against 4 losses: 2 P(X <= 4), X ~ Binomial(13, 1/2).
    assert sign_test_p(9, 4) == pytest.approx(2 * sum(math.comb(13, i) for i in range(5)) / 2**13)
    assert sign_test_p(4, 9) == sign_test_p(9, 4)
    assert sign_test_p(0, 0) == 1.0 and sign_test_p(5, 5) == 1.0
    assert sign_test_p(10, 0) == pytest.approx(2 / 2**10)
    with pytest.raises(ValueError, match="wins and losses must be >= 0"):
        sign_test_p(-1, 3)


def _write(path: Path, policy: str, rows: list[tuple[int, str, bool, str]]) -> str:
    with open(path, "w", newline="", encoding="utf-8") as handle:
        writer = csv.writer(handle)
        writer.writerow(["policy", "seed", "obstacle_kind", "outcome", "is_success"])
        for seed, kind, ok, outcome in rows:
            writer.writerow([policy, seed, kind, outcome, ok])
    return f"{path}:{policy}"


def test_rows_pair_the_scenarios_by_seed(tmp_path, monkeypatch, capsys):
    base = _write(tmp_path / "base.csv", "analytic", [(1, "wall", True, "stopped"), (2, "board", False, "collided"),
                                                     (3, "viscous", True, "pushed_through"), (4, "board", False, "stalled")])
    # Wins scenario 2, loses 3 (collides), ties 1 and 4; rows in another order.
    other = _write(tmp_path / "other.csv", "residual", [(4, "board", False, "stalled"), (3, "viscous", False, "collided"),
                                                       (2, "board", True, "stopped"), (1, "wall", True, "stopped")])
    assert cli.main(["paired", base, f"mine={other}"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[2].startswith("| base: analytic | 50.0% ") and lines[2].endswith("| 0 / 0 | 1.00 |")
    assert lines[3].startswith("| mine | 50.0% ") and "| 75.0% | 1 | 0 | 1 | 1 / 1 | 1.00 |" in lines[3]  # the kinds the base met
    # The same episodes from a study's JSON-lines store read the same.
    store = tmp_path / "episodes.jsonl"
    with open(tmp_path / "other.csv", newline="", encoding="utf-8") as handle:
        records = [{**r, "seed": int(r["seed"]), "is_success": r["is_success"] == "True"} for r in csv.DictReader(handle)]
    store.write_text("".join(json.dumps(r) + "\n" for r in records), encoding="utf-8")
    assert cli.main(["paired", base, f"mine={store}:residual"]) == 0
    assert capsys.readouterr().out.splitlines()[3] == lines[3]
    assert cli.main(["paired", base, f"mine={tmp_path}:residual"]) == 0  # a folder with the store alone stands for it
    assert capsys.readouterr().out.splitlines()[3] == lines[3]
    short = _write(tmp_path / "short.csv", "residual", [(1, "wall", True, "stopped")])
    with pytest.raises(SystemExit, match="other scenarios than the base"):
        cli.main(["paired", base, f"short={short}"])
    # eval/paired_table.py is the same command.
    wrapper = subprocess.run([sys.executable, str(ROOT / "eval" / "paired_table.py"), base, f"mine={other}"],
                             capture_output=True, text=True, check=True)
    assert wrapper.stdout.splitlines()[3] == lines[3]


def test_an_eval_folder_stands_for_its_episodes_and_a_missing_file_is_named(tmp_path, capsys):
    folder = tmp_path / "eval"
    folder.mkdir()
    base = _write(folder / "episodes.csv", "analytic", [(1, "wall", True, "stopped"), (2, "board", False, "collided")])
    assert cli.main(["paired", base, f"same={folder}:analytic"]) == 0
    assert capsys.readouterr().out.splitlines()[3].endswith("| 0 / 0 | 1.00 |")
    with pytest.raises(SystemExit, match="no episodes file at"):
        cli.main(["paired", f"{tmp_path / 'none'}:analytic", f"same={folder}:analytic"])
    empty = tmp_path / "empty"
    empty.mkdir()
    with pytest.raises(SystemExit, match=r"no episodes file \(episodes.csv or episodes.jsonl\) in"):
        cli.main(["paired", f"{empty}:analytic", f"same={folder}:analytic"])
