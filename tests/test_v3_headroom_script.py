"""scripts/v3_headroom.py on a hand-made evaluation folder: the figures it prints are the counts
a loop counts, and the committed v3 evaluation's best fixed rule and paired counts are those
stated on docs/v3.md."""

from __future__ import annotations

import csv
import json
from pathlib import Path

from repo_scripts import load_script

ROOT = Path(__file__).resolve().parents[1]


def _record(policy: str, scenario_id: int, kind: str, demand: str, success: bool, outcome: str) -> dict:
    return {"policy": policy, "scenario_id": scenario_id, "obstacle_kind": kind, "demand": demand,
            "is_success": success, "outcome": outcome}


def test_the_headroom_tables_count_the_episodes(tmp_path, capsys):
    script = load_script("scripts/v3_headroom.py")
    records = []
    for s in range(4):
        kind, demand = ("person", "yield") if s < 2 else ("viscous", "walk_on")
        records.append(_record("tuned", s, kind, demand, s >= 2, "stopped" if s >= 2 else "pushed_through"))
        records.append(_record("constant", s, kind, demand, s < 3, "stopped" if s < 3 else "late"))
        records.append(_record("oracle", s, kind, demand, True, "stopped"))
    (tmp_path / "episodes.jsonl").write_text("".join(json.dumps(r) + "\n" for r in records), encoding="utf-8")
    (tmp_path / "audit.json").write_text(json.dumps({"solvable": 4, "n": 4}), encoding="utf-8")
    assert script.main([str(tmp_path), "--audit", str(tmp_path / "audit.json")]) == 0
    out = capsys.readouterr().out
    assert "| constant | fixed | 75.0% " in out and "| tuned | fixed | 50.0% " in out and "| oracle | privileged | 100.0% " in out
    assert "best fixed rule: constant; best privileged: oracle; oracle vs constant: 1 wins / 0 losses" in out
    assert "| person / yield | 2 | 2 | 2 | 0 |  |" in out  # constant solves both persons, tuned neither
    assert "| viscous / walk_on | 2 | 1 | 2 | 2 | 1 late |" in out
    assert "(the audit): 100.0%" in out


def test_the_committed_evaluation_gives_the_page_s_figures(capsys):
    script = load_script("scripts/v3_headroom.py")
    folder = ROOT / "results" / "v3-evaluation"
    with open(folder / "episodes.csv", newline="", encoding="utf-8") as handle:
        records = list(csv.DictReader(handle))
    episodes = {}
    for r in records:
        episodes.setdefault(r["policy"], {})[int(r["scenario_id"])] = {**r, "is_success": r["is_success"] == "True"}
    wins = {p: sum(e["is_success"] for e in v.values()) for p, v in episodes.items()}
    assert wins["identify_excite"] == max(wins[p] for p in script.FIXED if p in wins) == 354
    assert (wins["oracle"], wins["privileged"], wins["tuned"], wins["constant"], wins["identify"], wins["analytic"]) == (360, 353, 351, 342, 350, 321)
    page = (ROOT / "docs" / "v3.md").read_text(encoding="utf-8")
    assert "**88.5% [85.0%, 91.3%]**" in page


def test_the_v3_page_s_evaluation_table_is_the_committed_episodes():
    """Each row of docs/v3.md's evaluation table, recomputed from results/v3-evaluation."""
    from lipm_push_env.envs.outcomes import is_safe
    from lipm_push_env.envs.scenarios import OBSTACLE_KINDS
    from lipm_push_env.experiments.stats import wilson_interval

    with open(ROOT / "results" / "v3-evaluation" / "episodes.csv", newline="", encoding="utf-8") as handle:
        rows = list(csv.DictReader(handle))
    page = (ROOT / "docs" / "v3.md").read_text(encoding="utf-8")
    table = page[page.index("## The evaluation set"):page.index("## Feasibility")]
    labels = {"oracle": "oracle (privileged)"}
    for policy in ("identify_excite", "tuned", "identify", "constant", "analytic", "oracle", "privileged", "no_arm"):
        mine = [r for r in rows if r["policy"] == policy]
        n, wins = len(mine), sum(r["is_success"] == "True" for r in mine)
        safe = sum(is_safe(r["outcome"]) for r in mine)
        low, high = wilson_interval(wins, n)
        kinds = [str(sum(r["is_success"] == "True" for r in mine if r["obstacle_kind"] == k)) for k in OBSTACLE_KINDS]
        cells = [labels.get(policy, policy), f"{100 * wins / n:.1f}% [{100 * low:.1f}%, {100 * high:.1f}%]", f"{100 * safe / n:.1f}%", *kinds]
        assert "| " + " | ".join(cells) + " |" in table, (policy, cells)
