"""``lipm-push paired``: policies evaluated on the same scenarios, paired against one of them, as a Markdown table.

    lipm-push paired BASE.csv:POLICY LABEL=RUN.csv:POLICY [LABEL=RUN.csv:POLICY ...]

Each argument names an ``episodes.csv`` of ``lipm-push eval`` (or an ``episodes.jsonl`` store, as
``lipm-push study`` keeps its evaluations in) and the policy to read from it.
Per row: task success with its 95% Wilson interval, safety, successes by obstacle kind, and the
scenarios (matched by reset seed) it wins and loses against the base, with the exact two-sided
sign test's p-value of those discordant pairs (ties, both succeeding or both failing, carry no
information on which is better).
"""

from __future__ import annotations

import argparse
import csv
import json
import os

from lipm_push_env.envs.outcomes import is_safe
from lipm_push_env.envs.scenarios import OBSTACLE_KINDS
from lipm_push_env.experiments.stats import sign_test_p, wilson_interval


def load(spec: str) -> dict[int, dict[str, str]]:
    """``PATH:POLICY`` -> {reset seed: the policy's row}; PATH an episodes file (.csv or .jsonl)
    or a folder of one (a ``lipm-push eval`` folder's episodes.csv, else a store's episodes.jsonl,
    as a ``lipm-push study`` evaluation keeps)."""
    path, _, policy = spec.rpartition(":")
    if not path:
        raise SystemExit(f"lipm-push paired: expected PATH:POLICY, got {spec!r}")
    if os.path.isdir(path):
        found = [os.path.join(path, name) for name in ("episodes.csv", "episodes.jsonl") if os.path.isfile(os.path.join(path, name))]
        if not found:
            raise SystemExit(f"lipm-push paired: no episodes file (episodes.csv or episodes.jsonl) in {path}")
        path = found[0]
    if not os.path.isfile(path):
        raise SystemExit(f"lipm-push paired: no episodes file at {path}")
    with open(path, newline="", encoding="utf-8") as handle:
        if path.endswith(".jsonl"):
            # The store's records, their values as the CSV spells them (True, not true).
            records = [{key: str(value) for key, value in json.loads(line).items()} for line in handle if line.strip()]
        else:
            records = list(csv.DictReader(handle))
    rows = {int(r["seed"]): r for r in records if r["policy"] == policy}
    if not rows:
        raise SystemExit(f"lipm-push paired: no episode of policy {policy!r} in {path}")
    return rows


def kinds_of(episodes: dict) -> list[str]:
    """The obstacle kinds the episodes met, in :data:`~lipm_push_env.envs.scenarios.OBSTACLE_KINDS` order."""
    met = {r["obstacle_kind"] for r in episodes.values()}
    return [kind for kind in OBSTACLE_KINDS if kind in met]


def row(label: str, episodes: dict[int, dict[str, str]], base: dict[int, dict[str, str]]) -> str:
    if set(episodes) != set(base):
        raise SystemExit(f"lipm-push paired: {label} ran other scenarios than the base")
    ok = {seed: r["is_success"] == "True" for seed, r in episodes.items()}
    base_ok = {seed: r["is_success"] == "True" for seed, r in base.items()}
    n, successes = len(ok), sum(ok.values())
    safe = sum(is_safe(r["outcome"]) for r in episodes.values())
    low, high = wilson_interval(successes, n)
    kinds = [sum(ok[s] for s, r in episodes.items() if r["obstacle_kind"] == kind) for kind in kinds_of(base)]
    wins = sum(ok[s] and not base_ok[s] for s in ok)
    losses = sum(base_ok[s] and not ok[s] for s in ok)
    return (f"| {label} | {successes / n:.1%} [{low:.1%}, {high:.1%}] | {safe / n:.1%} | " + " | ".join(map(str, kinds))
            + f" | {wins} / {losses} | {sign_test_p(wins, losses):.2f} |")


def table(base_spec: str, runs: list[str]) -> str:
    """The Markdown table: the base's row, then one per ``LABEL=PATH:POLICY`` of ``runs``."""
    base = load(base_spec)
    kinds = kinds_of(base)
    lines = [
        "| policy | task success [95% Wilson] | safe | " + " | ".join(kinds) + " | wins / losses vs base | sign test p |",
        "|" + " --- |" * (5 + len(kinds)),
        row(f"base: {base_spec.rpartition(':')[2]}", base, base),
    ]
    for spec in runs:
        label, _, path = spec.partition("=")
        lines.append(row(label, load(path), base))
    return "\n".join(lines)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("base", help="PATH:POLICY of the base every row is paired with")
    parser.add_argument("runs", nargs="+", help="LABEL=PATH:POLICY")


def run(args: argparse.Namespace) -> int:
    print(table(args.base, args.runs))
    return 0
