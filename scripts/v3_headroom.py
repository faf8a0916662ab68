"""v3's headroom on its evaluation set: each policy's success with its 95% Wilson interval, the
best rule that is neither learned nor privileged against the ceiling (the best privileged policy
and the hindsight audit), paired on the same scenarios, and where the gap lies: per (kind, demand)
class, and the decision the best fixed rule gets wrong there.

    python scripts/v3_headroom.py runs/v3-evaluation [--audit runs/v3-audit/audit.json] [--markdown]

Reads the evaluation's ``episodes.jsonl`` (``lipm-push eval --env-id LipmPush-v3``) and, where
given, the audit's ``audit.json`` (``lipm-push audit --env-id LipmPush-v3``); prints Markdown tables.
"""

from __future__ import annotations

import argparse
import collections
import json
from pathlib import Path

from lipm_push_env.experiments.evaluation import episode_records
from lipm_push_env.experiments.stats import sign_test_p, wilson_interval

FIXED = ("analytic", "constant", "tuned", "identify", "identify_excite", "no_arm")
"""The rules a robot could run: neither learned nor told anything it cannot sense."""
PRIVILEGED = ("oracle", "privileged")
"""The policies told the obstacle's class or demand."""


def rate(successes: int, n: int) -> str:
    low, high = wilson_interval(successes, n)
    return f"{successes / n:.1%} [{low:.1%}, {high:.1%}] ({successes}/{n})"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("eval_dir", type=Path)
    parser.add_argument("--audit", type=Path, default=None)
    args = parser.parse_args(argv)
    episodes = episode_records(args.eval_dir)
    ids = sorted(next(iter(episodes.values())))
    wins = {p: sum(r["is_success"] for r in episodes[p].values()) for p in episodes}
    print("| policy | kind of rule | success [95% Wilson] | safe |")
    print("| --- | --- | --- | --- |")
    for policy in sorted(episodes, key=lambda p: -wins[p]):
        safe = sum(r["outcome"] not in ("collided", "fell") for r in episodes[policy].values())
        kind = "fixed" if policy in FIXED else "privileged" if policy in PRIVILEGED else "learned"
        print(f"| {policy} | {kind} | {rate(wins[policy], len(ids))} | {safe / len(ids):.1%} |")
    fixed = max((p for p in FIXED if p in episodes and p != "no_arm"), key=lambda p: wins[p])
    ceiling = max((p for p in PRIVILEGED if p in episodes), key=lambda p: wins[p])
    best_ok = {s: episodes[fixed][s]["is_success"] for s in ids}
    ceiling_ok = {s: episodes[ceiling][s]["is_success"] for s in ids}
    if args.audit is not None:
        audit = json.loads(args.audit.read_text(encoding="utf-8"))
        print(f"\nsolvable in hindsight (the audit): {rate(audit['solvable'], audit['n'])}")
    w = sum(ceiling_ok[s] and not best_ok[s] for s in ids)
    l = sum(best_ok[s] and not ceiling_ok[s] for s in ids)
    print(f"\nbest fixed rule: {fixed}; best privileged: {ceiling}; {ceiling} vs {fixed}: {w} wins / {l} losses, "
          f"exact sign test p = {sign_test_p(w, l):.2g}")
    classes = collections.defaultdict(list)
    for s in ids:
        r = episodes[fixed][s]
        classes[(r["obstacle_kind"], r["demand"])].append(s)
    print(f"\n| class | scenarios | {fixed} | {ceiling} | " + " | ".join(p for p in FIXED if p in episodes and p != fixed) + f" | {fixed}'s failures |")
    print("| --- |" + " --- |" * (4 + sum(p in episodes and p != fixed for p in FIXED)))
    for (kind, demand), members in sorted(classes.items()):
        others = " | ".join(
            str(sum(episodes[p][s]["is_success"] for s in members)) for p in FIXED if p in episodes and p != fixed
        )
        failures = collections.Counter(episodes[fixed][s]["outcome"] for s in members if not episodes[fixed][s]["is_success"])
        print(f"| {kind} / {demand} | {len(members)} | {sum(best_ok[s] for s in members)} | "
              f"{sum(ceiling_ok[s] for s in members)} | {others} | " + ", ".join(f"{n} {o}" for o, n in failures.most_common()) + " |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
