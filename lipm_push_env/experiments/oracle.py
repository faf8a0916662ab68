"""What knowing the obstacle kind is worth, and when it has to be known: oracle baselines.

The robot senses nothing of the obstacle before its hand touches it, and a learned residual can
only tell a board from a box that gives way from how the obstacle responds after that. Two
*privileged* policies, told the scenario's obstacle kind, bound what kind-dependent corrections
can gain and show when the knowledge has to be there:

``kind_oracle``
    plays the best constant action of its kind's episodes on the training grid from the start
    of the episode: the action already holds at the contact update, where the analytic
    controller plans the stop (eq. 29's l_stop, eq. 20's arm spring).
``kind_oracle_from_contact``
    plays the best constant of its kind's episodes on a second grid, whose actions are played
    from the first observation that shows the contact on (zero before it): what a policy that
    learns the kind from the contact at once could do with constants. Its action takes effect
    one env step (up to 0.1 s) after the contact, where a new residual re-plans the step in
    progress.

Beside them, the same measurement for the policies the robot can have: the analytic controller
and each grid's best single constant (``best_constant``, ``best_constant_from_contact``).
:func:`noisy_analytic_successes` (``python eval/noise_sensitivity.py``) measures the other side of
learning it: what PPO's exploration noise alone does to the analytic controller's outcomes.

``lipm-push oracle`` runs both grids on training seeds through :func:`lipm_push_env.experiments.constant.search`
(resumable; the from-the-start grid is ``lipm-push constant``'s own, read from ``--grid-dir``),
picks each grid's best action overall and per kind, then plays the six policies on the
evaluation's held-out set (``lipm-push eval``'s scenarios and seeds). It writes ``oracle.json``
(the table, and both grids as :func:`~lipm_push_env.experiments.constant.search` returns them: every point,
the best, each kind's best, the scenarios some point solves) and ``oracle.md`` (success and
safety with 95% Wilson intervals, success by kind; each grid's ceiling, the scenarios where some
of its actions succeeds: :func:`lipm_push_env.experiments.constant.hindsight`) to ``--out-dir``.
"""

from __future__ import annotations

import argparse
import functools
import json
import os
from pathlib import Path
from typing import Any

import numpy as np

from lipm_push_env.envs.registration import ENV_ID_V1, VERSIONS, make
from lipm_push_env.envs.scenarios import V2_KINDS

from . import constant
from .evaluation import make_scenario_set, run_evaluation
from .stats import Rate, safety_rates, success_rates

POLICIES = ("analytic", "best_constant", "best_constant_from_contact", "kind_oracle", "kind_oracle_from_contact")
"""The policies played on the evaluation set, in the report's order."""
FROM_CONTACT = ("best_constant_from_contact", "kind_oracle_from_contact")
KINDS = V2_KINDS


def grids(env_id: str, points: int, episodes: int, grid_dir: str | os.PathLike, out_dir: str | os.PathLike,
          workers: int = 1, resume: bool = True, progress: bool = True) -> dict[str, dict[str, Any]]:
    """The two training grids' results (what :func:`lipm_push_env.experiments.constant.search` returns), by
    when their actions start: ``"start"`` (in ``grid_dir``) and ``"contact"`` (in ``out_dir``/grid-from-contact)."""
    return {
        "start": constant.search(env_id, points, episodes, grid_dir, workers, resume, progress),
        "contact": constant.search(env_id, points, episodes, Path(out_dir) / "grid-from-contact", workers, resume, progress,
                                   from_contact=True),
    }


def evaluate(env_id: str, found: dict[str, dict[str, Any]], episodes: int, seed: int, out_dir: str | os.PathLike,
             workers: int = 1, resume: bool = True, progress: bool = True) -> dict[str, Any]:
    """The policies of :data:`POLICIES`, from the grids' choices, on the evaluation set; the table."""
    from .episodes import env_scenario_ranges, run_episode

    constants = {"best_constant": found["start"]["action"], "best_constant_from_contact": found["contact"]["action"]}
    kind_constants = {
        "kind_oracle": {kind: row["action"] for kind, row in found["start"]["by_kind"].items()},
        "kind_oracle_from_contact": {kind: row["action"] for kind, row in found["contact"]["by_kind"].items()},
    }
    scenarios = make_scenario_set(env_scenario_ranges(env_id), episodes, seed)
    results = run_evaluation(
        functools.partial(run_episode, env_id=env_id, constants=constants, kind_constants=kind_constants, from_contact=FROM_CONTACT),
        list(POLICIES), scenarios, Path(out_dir) / "eval", workers=workers, resume=resume, progress=progress, n_examples=0,
        policy_ids={
            policy: f"{env_id} {json.dumps(kind_constants.get(policy, constants.get(policy, [0.0, 0.0])), sort_keys=True)}"
            f" from {'contact' if policy in FROM_CONTACT else 'start'}"
            for policy in POLICIES
        },
    )
    success, safety = success_rates(results), safety_rates(results)
    grid_rows = {
        "analytic": _grid_row(found["start"], [0.0, 0.0]),
        "best_constant": found["start"]["best"],
        "best_constant_from_contact": found["contact"]["best"],
        "kind_oracle": _oracle_row(found["start"]),
        "kind_oracle_from_contact": _oracle_row(found["contact"]),
    }
    table = {}
    for policy in POLICIES:
        mine = [r for r in results if r.policy == policy]
        by_kind = {kind: [r.is_success for r in mine if r.obstacle_kind == kind] for kind in KINDS}
        table[policy] = {
            "knows_kind": policy.startswith("kind_oracle"),
            "acts_from": "contact" if policy in FROM_CONTACT else "start",
            "actions": kind_constants.get(policy, {"all": constants.get(policy, [0.0, 0.0])}),
            "training_grid": None if grid_rows[policy] is None else {k: grid_rows[policy][k] for k in ("successes", "safe", "n")},
            "success": _rate_dict(success[policy]),
            "safe": _rate_dict(safety[policy]),
            "by_kind": {kind: _rate_dict(Rate(sum(flags), len(flags))) for kind, flags in by_kind.items() if flags},
        }
    return {"env_id": env_id, "episodes": episodes, "seed": seed, "policies": table}


def _grid_row(found: dict[str, Any], action: list[float]) -> dict[str, Any] | None:
    return next((row for row in found["grid"] if row["action"] == action), None)


def _oracle_row(found: dict[str, Any]) -> dict[str, int]:
    """The kind oracle on the training grid: each kind's best point's counts, summed."""
    rows = found["by_kind"].values()
    return {key: sum(row[key] for row in rows) for key in ("successes", "safe", "n")}


def _rate_dict(rate: Rate) -> dict[str, Any]:
    low, high = rate.interval
    return {"successes": rate.successes, "n": rate.n, "rate": rate.rate, "interval": [low, high]}


def _cell(rate: dict[str, Any]) -> str:
    low, high = rate["interval"]
    return f"{rate['rate']:.1%} [{low:.1%}, {high:.1%}] ({rate['successes']}/{rate['n']})"


def markdown(report: dict[str, Any]) -> str:
    """The report's table: what each policy knows, when it acts, the grid's and the evaluation's figures."""
    lines = [
        "| policy | told the kind | acts from | action(s) | training grid | evaluation success | safe | "
        + " | ".join(KINDS) + " |",
        "|" + "---|" * (7 + len(KINDS)),
    ]
    for policy, row in report["policies"].items():
        actions = ", ".join(f"{kind} ({a[0]:+.2f}, {a[1]:+.2f})" for kind, a in row["actions"].items())
        grid = row["training_grid"]
        lines.append(
            f"| {policy} | {'yes' if row['knows_kind'] else 'no'} | {row['acts_from']} | {actions} | "
            + (f"{grid['successes']}/{grid['n']}" if grid else "-")
            + f" | {_cell(row['success'])} | {_cell(row['safe'])} | "
            + " | ".join(_cell(row["by_kind"][kind]) if kind in row["by_kind"] else "-" for kind in KINDS)
            + " |"
        )
    ceilings = {start: grid["hindsight"] for start, grid in report.get("grids", {}).items() if "hindsight" in grid}
    if ceilings:
        lines += [
            "",
            "The ceiling of one constant per scenario, on the training grids: the scenarios where *some* grid action "
            "succeeds (the best action per scenario, in hindsight; no policy playing one grid action per episode, "
            "whatever it is told, solves more):",
            "",
            "| grid, actions played from | scenarios solved | " + " | ".join(KINDS) + " |",
            "|" + "---|" * (2 + len(KINDS)),
        ]
        for start, ceiling in ceilings.items():
            kinds = ceiling["by_kind"]
            lines.append(
                f"| {start} | {ceiling['successes']}/{ceiling['n']} | "
                + " | ".join(f"{kinds[k]['successes']}/{kinds[k]['n']}" if k in kinds else "-" for k in KINDS)
                + " |"
            )
    return "\n".join(lines)


NOISE_ENTRIES = {"both": (1.0, 1.0), "k_arm": (1.0, 0.0), "l_stop": (0.0, 1.0)}
"""Which action entries :func:`noisy_analytic_successes` perturbs: a0 (k_arm's scale), a1 (l_stop's shift) or both."""


def noisy_analytic_successes(std: float, entry: str = "both", episodes: int = 120, env_id: str = ENV_ID_V1,
                             noise_seed: int = 0) -> dict[str, tuple[int, int]]:
    """kind -> (successes, episodes) of the analytic controller with Gaussian noise of ``std`` on
    the ``entry`` of :data:`NOISE_ENTRIES` at every step (clipped to [-1, 1]): what a residual
    policy whose mean is still zero meets in PPO's rollouts, on the constant grid's training
    scenarios and seeds. ``std = 0`` is the analytic controller."""
    from .episodes import env_scenario_ranges

    if not std >= 0:
        raise ValueError(f"std must be >= 0, got {std!r}")
    if entry not in NOISE_ENTRIES:
        raise ValueError(f"entry must be one of {tuple(NOISE_ENTRIES)}, got {entry!r}")
    env = make(env_id)
    scale = np.array(NOISE_ENTRIES[entry]) * std
    rng = np.random.default_rng(noise_seed)
    counts: dict[str, list[int]] = {}
    for i, scenario in enumerate(make_scenario_set(env_scenario_ranges(env_id), episodes, constant.SET_SEED)):
        env.reset(seed=constant.TRAIN_SEED_BASE + i, options=scenario.as_options())
        done, info = False, {}
        while not done:
            action = np.clip(rng.normal(0.0, 1.0, 2) * scale, -1.0, 1.0).astype(np.float32)
            _, _, terminated, truncated, info = env.step(action)
            done = terminated or truncated
        tally = counts.setdefault(scenario.obstacle_kind, [0, 0])
        tally[0] += bool(info["is_success"])
        tally[1] += 1
    env.close()
    return {kind: (won, n) for kind, (won, n) in counts.items()}


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--env-id", default=ENV_ID_V1, choices=tuple(VERSIONS), help="the environment (default %(default)s)")
    parser.add_argument("--points", type=int, default=9, help="grid points per action dimension (default 9)")
    parser.add_argument("--episodes", type=int, default=200, help="training scenarios per grid point (default 200)")
    parser.add_argument("--eval-episodes", type=int, default=400, help="scenarios of the evaluation set (default 400)")
    parser.add_argument("--seed", type=int, default=0, help="seed of the evaluation set (lipm-push eval's default 0)")
    parser.add_argument("--grid-dir", default="runs/constant", help="lipm-push constant's --out-dir: the from-the-start grid")
    parser.add_argument("--out-dir", default="runs/oracle", help="the from-contact grid, the evaluation, oracle.json and oracle.md")
    parser.add_argument("--workers", type=int, default=os.cpu_count() or 1, help="parallel episode processes")
    parser.add_argument("--no-resume", action="store_true", help="delete stored episodes and start again")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")


def run(args: argparse.Namespace) -> int:
    resume, progress = not args.no_resume, not args.no_progress
    found = grids(args.env_id, args.points, args.episodes, args.grid_dir, args.out_dir, args.workers, resume, progress)
    report = evaluate(args.env_id, found, args.eval_episodes, args.seed, args.out_dir, args.workers, resume, progress)
    report["grids"] = {"start": found["start"], "contact": found["contact"]}
    text = write(report, args.out_dir)
    print(text)
    print(f"report: {Path(args.out_dir) / 'oracle.md'}")
    return 0


def write(report: dict[str, Any], out_dir: str | os.PathLike) -> str:
    """Write ``oracle.json`` and ``oracle.md`` of a report (its ``grids`` included) to ``out_dir``;
    return the markdown's tables."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    (out / "oracle.json").write_text(json.dumps(report, indent=1) + "\n", encoding="utf-8")
    text = markdown(report)
    start = report["grids"]["start"]
    (out / "oracle.md").write_text(
        f"# What knowing the obstacle kind is worth on {report['env_id']}\n\n"
        f"Training grids: {start['points']}x{start['points']} constant actions on {start['episodes']} training scenarios "
        f"each; evaluation: {report['episodes']} held-out scenarios (seed {report['seed']}). Intervals: 95% Wilson.\n\n{text}\n",
        encoding="utf-8",
    )
    return text
