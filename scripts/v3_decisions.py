"""What a learned v3 policy decides differently from the best fixed rule, and when.

For each scenario of v3's evaluation set (``lipm-push eval --env-id LipmPush-v3``'s 400, the same
reset seeds; ``--episodes`` takes its first N), plays the analytic controller, the identification
exciting the speed (the best fixed rule) and each trained policy given, and records per episode
whether the controller gave way (entered push-through: it decided the obstacle must be walked
on), how long after the touch, the mean of each action entry over the steps after the touch, and
the outcome. Prints per (obstacle kind, demand) and policy: episodes, give-way rate, median time
from the touch to the give-way, the mean action after the touch and the success count.

    python scripts/v3_decisions.py [--episodes N] [--csv FILE] [--teacher LABEL=MODEL_DIR ...] [LABEL=MODEL_DIR ...]

``--teacher`` plays a privileged teacher of :mod:`lipm_push_env.experiments.distill` (its
privileged entries read from the env each step).
"""

from __future__ import annotations

import argparse
import collections
import csv
from collections.abc import Callable

import numpy as np

from lipm_push_env.control.controller import Mode
from lipm_push_env.envs.observations import OBSERVATIONS
from lipm_push_env.envs.registration import ENV_ID_V3, make
from lipm_push_env.experiments import baselines
from lipm_push_env.experiments.distill import teacher_policy
from lipm_push_env.experiments.episodes import trained_policy
from lipm_push_env.experiments.evaluation import EVAL_SEED_BASE
from lipm_push_env.experiments.study import StudyConfig, evaluation_set

_CONTACT = [entry.name for entry in OBSERVATIONS].index("contact")
_SINCE_CONTACT = [entry.name for entry in OBSERVATIONS].index("time_since_contact_s")


def play(env, act: Callable[[np.ndarray], np.ndarray], seed: int, options: dict) -> dict:
    """One episode: whether and when (s after the touch) it gave way, its mean action after the touch, its outcome."""
    obs, _ = env.reset(seed=seed, options=options)
    gave_way_s, after_touch, done = None, [], False
    while not done:
        action = np.asarray(act(obs), dtype=float)
        if obs[_CONTACT] > 0.5:
            after_touch.append(action)
        obs, _, terminated, truncated, info = env.step(action)
        if gave_way_s is None and env.unwrapped.controller.status.mode is Mode.PUSH_THROUGH:
            gave_way_s = float(obs[_SINCE_CONTACT])
        done = terminated or truncated
    mean_action = np.mean(after_touch, axis=0) if after_touch else np.full(env.action_space.shape, np.nan)
    return {"gave_way_s": gave_way_s, "mean_action": mean_action, "outcome": info["outcome"], "success": bool(info["is_success"])}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("policies", nargs="*", help="LABEL=MODEL_DIR of each trained policy (analytic and identify_excite always play)")
    parser.add_argument("--episodes", type=int, default=None, help="the first N scenarios of the set (default: all 400)")
    parser.add_argument("--csv", default=None, help="also write one row per episode here")
    parser.add_argument("--teacher", action="append", default=[], help="LABEL=MODEL_DIR of a privileged teacher (repeatable)")
    args = parser.parse_args(argv)
    env = make(ENV_ID_V3)
    size = env.action_space.shape[0]
    players: dict[str, Callable[[], Callable]] = {
        "analytic": lambda: (lambda obs: np.zeros(size, np.float32)),
        "identify_excite": lambda: baselines.identify_excite_policy(env),
    }
    loaders = [(spec, lambda where: trained_policy(where, env, ENV_ID_V3, {})) for spec in args.policies]
    loaders += [(spec, lambda where: teacher_policy(where, env)) for spec in args.teacher]
    for spec, load in loaders:
        label, sep, where = spec.partition("=")
        if not sep:
            parser.error(f"expected LABEL=MODEL_DIR, got {spec!r}")
        load(where)  # a model of another env or other spaces fails here, before any episode
        players[label] = lambda where=where, load=load: load(where)
    scenarios = evaluation_set(StudyConfig(env_id=ENV_ID_V3))[: args.episodes]
    groups: dict[tuple, list[dict]] = collections.defaultdict(list)
    rows = []
    for index, scenario in enumerate(scenarios):
        options = scenario.as_options()
        for label, new_policy in players.items():
            episode = play(env, new_policy(), EVAL_SEED_BASE + index, options)
            demand = env.unwrapped.demand
            groups[(scenario.obstacle_kind, demand, label)].append(episode)
            rows.append({"scenario_id": index, "kind": scenario.obstacle_kind, "demand": demand, "policy": label,
                         "gave_way_s": episode["gave_way_s"], "outcome": episode["outcome"], "success": episode["success"],
                         **{f"a{i}": round(float(v), 4) for i, v in enumerate(episode["mean_action"])}})
    print("| kind | demand | policy | episodes | gave way | median s after touch | mean action after touch | successes |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- |")
    for (kind, demand, label), episodes in sorted(groups.items(), key=lambda item: (item[0][0], item[0][1], list(players).index(item[0][2]))):
        times = [e["gave_way_s"] for e in episodes if e["gave_way_s"] is not None]
        mean_action = np.nanmean([e["mean_action"] for e in episodes], axis=0)
        print(f"| {kind} | {demand} | {label} | {len(episodes)} | {len(times)} | "
              f"{np.median(times):.2f} | " if times else f"| {kind} | {demand} | {label} | {len(episodes)} | 0 | - | ", end="")
        print("(" + ", ".join(f"{v:+.2f}" for v in mean_action) + f") | {sum(e['success'] for e in episodes)} |")
    if args.csv:
        with open(args.csv, "w", newline="", encoding="utf-8") as handle:
            writer = csv.DictWriter(handle, fieldnames=list(rows[0]))
            writer.writeheader()
            writer.writerows(rows)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
