"""``lipm-push audit``: which evaluation scenarios some policy solves, the feasibility of the task.

A scenario counts as solvable when any of these succeeds on it, with the evaluation's own reset
seed: a constant action of a grid over the action box played in hindsight (each scenario's best
grid point: privileged, it knows the outcome), or any policy of an evaluation folder given with
``--eval-dir`` (the baselines, the oracle, a trained policy). The grid holds ``points`` values per
entry of the entries named by ``--entries`` (the others stay 0), so a 3-point grid over v2's
k_arm scale, l_stop shift and give-way scale is 27 actions.

Writes to ``--out-dir``: ``episodes.jsonl`` (the grid's episodes, the runner's store: resumable)
and ``audit.json``: the solvable count, by kind and demand, which solver solves how many
scenarios alone, and every unsolved scenario with the outcomes its best attempts ended in.
"""

from __future__ import annotations

import argparse
import collections
import datetime
import functools
import itertools
import json
import os
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from lipm_push_env.envs.registration import NEWEST_ENV_ID, VERSIONS

from .constant import action_size
from .episodes import DEFAULT_EPISODES, add_env_kwarg_argument, checked_env_kwargs, env_scenario_ranges, policy_identities, run_episode
from .evaluation import EVAL_SEED_BASE, load_results, make_scenario_set, run_evaluation
from .results import EpisodeResult

RESULT_FILE = "audit.json"


def audit_actions(size: int, entries: Sequence[int], points: int) -> dict[str, tuple[float, ...]]:
    """The grid of ``points`` values in [-1, 1] over the action ``entries`` (others 0), named ``audit-<i>``."""
    if not entries or len(set(entries)) != len(entries) or not all(0 <= e < size for e in entries):
        raise ValueError(f"entries must be distinct action indices in [0, {size}), got {list(entries)!r}")
    if isinstance(points, bool) or not isinstance(points, int) or points < 2:
        raise ValueError(f"points must be an integer >= 2, got {points!r}")
    values = np.linspace(-1.0, 1.0, points).round(12).tolist()
    actions = {}
    for i, chosen in enumerate(itertools.product(values, repeat=len(entries))):
        action = [0.0] * size
        for entry, value in zip(entries, chosen):
            action[entry] = value
        actions[f"audit-{i}"] = tuple(action)
    return actions


def feasibility(results: Sequence[EpisodeResult], n_scenarios: int) -> dict[str, Any]:
    """The audit of ``results`` (episodes of any policies on one scenario set, by scenario id)."""
    by_scenario: dict[int, list[EpisodeResult]] = collections.defaultdict(list)
    for result in results:
        by_scenario[result.scenario_id].append(result)
    missing = sorted(set(range(n_scenarios)) - set(by_scenario))
    if missing:
        raise ValueError(f"no episode of scenarios {missing[:10]}{' ...' if len(missing) > 10 else ''}")
    solved = {i: any(r.is_success for r in rs) for i, rs in by_scenario.items()}
    classes = collections.Counter()
    solvable = collections.Counter()
    alone = collections.Counter()
    unsolved = []
    for i, rs in sorted(by_scenario.items()):
        first = rs[0]
        key = f"{first.obstacle_kind}/{first.demand}"
        classes[key] += 1
        solvable[key] += solved[i]
        winners = {r.policy for r in rs if r.is_success}
        if len(winners) == 1:
            alone[next(iter(winners))] += 1
        if not solved[i]:
            unsolved.append({
                "scenario_id": i, "seed": first.seed, **first.scenario.as_options(), "demand": first.demand,
                "outcomes": dict(collections.Counter(r.outcome for r in rs)),
            })
    return {
        "solvable": sum(solved.values()),
        "n": len(solved),
        "by_class": {key: {"solvable": solvable[key], "n": classes[key]} for key in sorted(classes)},
        "solved_alone_by": dict(alone.most_common()),
        "unsolved": unsolved,
    }


def audit(env_id: str, entries: Sequence[int], points: int, out_dir: str | os.PathLike, eval_dirs: Sequence[str | os.PathLike] = (),
          episodes: int | None = None, workers: int = 1, resume: bool = True, progress: bool = True,
          env_kwargs: dict[str, Any] | None = None) -> dict[str, Any]:
    """Run the grid on the evaluation set and audit it with the policies of ``eval_dirs``;
    ``env_kwargs`` for every grid episode (the eval folders' policies must have played with them)."""
    if env_id not in VERSIONS:
        raise ValueError(f"env_id must be one of {tuple(VERSIONS)}, got {env_id!r}")
    n = episodes or DEFAULT_EPISODES[env_id]
    actions = audit_actions(action_size(env_id), entries, points)
    scenarios = make_scenario_set(env_scenario_ranges(env_id), n, 0)
    started = time.perf_counter()
    results = run_evaluation(
        functools.partial(run_episode, env_id=env_id, constants=actions, env_kwargs=dict(env_kwargs or {})), list(actions),
        scenarios, out_dir, workers=workers, resume=resume,
        policy_ids=policy_identities(list(actions), env_id, constants=actions, env_kwargs=env_kwargs),
        progress=progress, n_examples=0, seed_base=EVAL_SEED_BASE,
    )
    grid_only = feasibility(results, n)
    wins = collections.Counter(r.policy for r in results if r.is_success)
    best = max(actions, key=lambda name: wins[name])  # the first of the grid's order among ties
    for folder in eval_dirs:
        evaluated = [r for r in load_results(folder) if r.scenario_id < n]
        for r in evaluated:
            scenario = scenarios[r.scenario_id]
            if (r.scenario, r.seed) != (scenario, EVAL_SEED_BASE + r.scenario_id):
                raise ValueError(f"{folder}: episode {r.scenario_id} of {r.policy} is not the evaluation set's scenario")
        results = [*results, *evaluated]
    found = feasibility(results, n)
    return {
        "env_id": env_id,
        **found,
        "grid": {
            "entries": list(entries), "points": points, "actions": len(actions), "solvable": grid_only["solvable"],
            "best": {"name": best, "action": list(actions[best]), "successes": wins[best]},
        },
        "env_kwargs": dict(env_kwargs or {}),
        "policies": sorted({r.policy for r in results} - set(actions)),
        "episodes": n,
        "wall_time_s": round(time.perf_counter() - started, 1),
        "date": datetime.date.today().isoformat(),
    }


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--env-id", default=NEWEST_ENV_ID, choices=tuple(VERSIONS), help="the environment (default: the newest, %(default)s)")
    parser.add_argument("--entries", type=int, nargs="+", default=[0, 1, 2], help="action entries the grid spans (default 0 1 2)")
    parser.add_argument("--points", type=int, default=3, help="grid values per entry (default 3: -1, 0, 1)")
    parser.add_argument("--episodes", type=int, default=None, help="scenarios of the evaluation set (default: the env id's, 400 for v2)")
    parser.add_argument("--eval-dir", nargs="*", default=[], help="lipm-push eval folders whose policies also count as solvers")
    parser.add_argument("--out-dir", default="runs/audit", help="folder for the grid's episodes and audit.json")
    parser.add_argument("--workers", type=int, default=os.cpu_count() or 1, help="parallel episode processes")
    parser.add_argument("--no-resume", action="store_true", help="delete stored episodes in --out-dir and start again")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    add_env_kwarg_argument(parser)


def run(args: argparse.Namespace) -> int:
    try:
        env_kwargs = checked_env_kwargs(args.env_id, args.env_kwarg)
        found = audit(args.env_id, args.entries, args.points, args.out_dir, args.eval_dir, args.episodes, args.workers,
                      not args.no_resume, not args.no_progress, env_kwargs)
    except ValueError as error:
        raise SystemExit(f"lipm-push audit: {error}") from error
    out = Path(args.out_dir)
    (out / RESULT_FILE).write_text(json.dumps(found, indent=1) + "\n", encoding="utf-8")
    print(f"{args.env_id}: {found['solvable']}/{found['n']} scenarios solvable "
          f"(the grid of {found['grid']['actions']} actions alone: {found['grid']['solvable']}; policies {found['policies']})")
    best = found["grid"]["best"]
    print(f"  the best grid action on the set, in hindsight: {best['action']}, {best['successes']}/{found['n']}")
    for key, row in found["by_class"].items():
        print(f"  {key}: {row['solvable']}/{row['n']}")
    print(f"results: {out / RESULT_FILE}")
    return 0
