"""``lipm-push tune``: the best constant action and the best tuned controller, searched with Optuna
on training seeds, the fixed rules a learned policy must beat.

Two searches (``--baseline``), each trial played on the same stratified set of training scenarios
(:data:`~lipm_push_env.experiments.constant.SET_SEED`, reset seeds from
:data:`~lipm_push_env.experiments.constant.TRAIN_SEED_BASE`, disjoint from the validation and
evaluation ones) and scored by its successes (ties: its safe episodes):

- ``constant``: one action over the env's whole action box, played in every step.
- ``tuned``: the analytic controller's own settings (:data:`TUNED_PUSH`: the contact threshold's
  floor, its noise multiple and persistence, the give-way threshold, the walk-on speed, the tare's
  time constant) with a constant correction of k_arm and l_stop beside them (the action's first
  two entries; the others, which scale the thresholds, stay 0: the thresholds are searched
  themselves). The best fixed rule of the analytic controller.

The search is Optuna's TPE sampler (seeded), its first trial the analytic controller as
registered, stored in ``OUT/study.db`` (SQLite) so that an interrupted search resumes where it
stopped. ``OUT/tune.json`` holds every trial and the best; ``--ship`` writes the best where
``lipm-push eval`` reads the baseline (:mod:`lipm_push_env.experiments.baselines`).
"""

from __future__ import annotations

import argparse
import datetime
import functools
import json
import multiprocessing
import os
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

import gymnasium as gym

from lipm_push_env.envs.actions import ActionParams
from lipm_push_env.envs.registration import NEWEST_ENV_ID, VERSIONS

from . import baselines
from .constant import SET_SEED, TRAIN_SEED_BASE, action_size
from .episodes import add_env_kwarg_argument, checked_env_kwargs, env_scenario_ranges
from .evaluation import make_scenario_set

BASELINES = ("constant", "tuned")
RESULT_FILE = "tune.json"
STUDY_FILE = "study.db"
TRIAL_POLICY = "trial"

TUNED_PUSH = {
    "contact_threshold_n": ("log", 0.2, 4.0),
    "noise_sigmas": ("float", 0.0, 8.0),
    "persistence_updates": ("int", 1, 4),
    "obstacle_motion_threshold_m": ("log", 0.001, 0.1),
    "walk_on_speed_m_s": ("log", 0.001, 0.05),
    "tare_time_constant_s": ("log", 0.1, 1.0),
}
"""The :class:`~lipm_push_env.core.params.PushParams` fields the ``tuned`` search sets, each (kind, low, high)."""


def _suggest(trial, name: str, kind: str, low: float, high: float):
    if kind == "int":
        return trial.suggest_int(name, low, high)
    return trial.suggest_float(name, low, high, log=kind == "log")


def trial_settings(trial, baseline: str, size: int) -> tuple[list[float], dict[str, Any]]:
    """(the constant action, the push fields) a trial plays."""
    if baseline == "constant":
        return [trial.suggest_float(f"a{i}", -1.0, 1.0) for i in range(size)], {}
    push = {name: _suggest(trial, name, *space) for name, space in TUNED_PUSH.items()}
    return [trial.suggest_float("a0", -1.0, 1.0), trial.suggest_float("a1", -1.0, 1.0), *[0.0] * (size - 2)], push


def registered_settings(env_id: str, baseline: str, size: int) -> dict[str, float]:
    """The parameters of the trial that is the analytic controller as registered (zero action)."""
    params = {f"a{i}": 0.0 for i in range(size if baseline == "constant" else 2)}
    if baseline == "tuned":
        from lipm_push_env.core.params import PushParams, params_from

        push = params_from(PushParams, gym.spec(env_id).kwargs.get("push"), "push")
        params.update({name: getattr(push, name) for name in TUNED_PUSH})
    return params


def start_settings(env_id: str, baseline: str, action: list[float]) -> dict[str, float]:
    """The trial that plays a constant ``action`` (e.g. the best of a grid), so that the search is
    at least as good as it. For ``tuned``, whose action keeps only k_arm's and l_stop's entries,
    the threshold entries become the controller's own settings: ``give_way_scale_max ** a2``
    times the give-way threshold, ``contact_threshold_scale_max ** a3`` times the contact
    threshold's floor and its noise multiple (the threshold both make), the episodes as under the
    constant."""
    size = action_size(env_id)
    if len(action) != size:
        raise ValueError(f"the start action must have {size} entries for {env_id}, got {len(action)}")
    settings = registered_settings(env_id, baseline, size)
    if baseline == "constant":
        return {**settings, **{f"a{i}": float(a) for i, a in enumerate(action)}}
    settings.update(a0=float(action[0]), a1=float(action[1]))
    if size > 2:
        give_way, contact = ActionParams.give_way_scale_max ** action[2], ActionParams.contact_threshold_scale_max ** action[3]
        settings["obstacle_motion_threshold_m"] *= give_way
        settings["contact_threshold_n"] *= contact
        settings["noise_sigmas"] *= contact
    return settings


def _play(env_id: str, env_kwargs: dict[str, Any], action: list[float], push: dict[str, Any], scenario, seed: int) -> tuple[bool, bool]:
    from .episodes import run_episode

    if push:
        env_kwargs = baselines.with_push(env_id, env_kwargs, push)
    result = run_episode(TRIAL_POLICY, scenario, seed, False, env_id=env_id, env_kwargs=env_kwargs, constants={TRIAL_POLICY: action})
    return result.is_success, result.is_safe


def search(env_id: str, baseline: str, trials: int, episodes: int, out_dir: str | os.PathLike, workers: int = 1,
           seed: int = 0, progress: bool = True, start_from: list[float] | None = None,
           env_kwargs: dict[str, Any] | None = None) -> dict[str, Any]:
    """Run (or resume) the search to ``trials`` finished trials; what ``tune.json`` holds.

    ``start_from``: an action (e.g. the best of a grid) played next (:func:`start_settings`; the
    second trial of a new search, the first of a resumed one), so the search is at least as good
    as it. ``env_kwargs``: for every episode (a search under them is its own study; it cannot be
    shipped as the env id's baseline)."""
    import optuna

    if env_id not in VERSIONS:
        raise ValueError(f"env_id must be one of {tuple(VERSIONS)}, got {env_id!r}")
    if baseline not in BASELINES:
        raise ValueError(f"baseline must be one of {BASELINES}, got {baseline!r}")
    for name, value in (("trials", trials), ("episodes", episodes), ("workers", workers)):
        if isinstance(value, bool) or not isinstance(value, int) or value < 1:
            raise ValueError(f"{name} must be an integer >= 1, got {value!r}")

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    size = action_size(env_id)
    scenarios = make_scenario_set(env_scenario_ranges(env_id), episodes, SET_SEED)
    seeds = [TRAIN_SEED_BASE + i for i in range(len(scenarios))]
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    name = f"{env_id}-{baseline}-{episodes}" + (f"-{json.dumps(env_kwargs, sort_keys=True)}" if env_kwargs else "")
    study = optuna.create_study(
        study_name=name, storage=f"sqlite:///{out / STUDY_FILE}", load_if_exists=True,
        direction="maximize", sampler=optuna.samplers.TPESampler(seed=seed),
    )
    if not study.trials:
        study.enqueue_trial(registered_settings(env_id, baseline, size))
    if start_from is not None:
        study.enqueue_trial(start_settings(env_id, baseline, start_from), skip_if_exists=True)
    started = time.perf_counter()
    with ProcessPoolExecutor(max_workers=workers, mp_context=multiprocessing.get_context("spawn")) as pool:

        def objective(trial) -> float:
            action, push = trial_settings(trial, baseline, size)
            play = functools.partial(_play, env_id, dict(env_kwargs or {}), action, push)
            outcomes = list(pool.map(play, scenarios, seeds, chunksize=max(1, len(scenarios) // (4 * workers))))
            successes, safe = sum(ok for ok, _ in outcomes), sum(s for _, s in outcomes)
            trial.set_user_attr("successes", successes)
            trial.set_user_attr("safe", safe)
            if progress:
                print(f"trial {trial.number}: {successes}/{len(outcomes)} successes, {safe} safe", flush=True)
            return successes + safe / (len(outcomes) + 1)

        done = sum(t.state == optuna.trial.TrialState.COMPLETE for t in study.trials)
        if done < trials:
            study.optimize(objective, n_trials=trials - done)
    complete = [t for t in study.trials if t.state == optuna.trial.TrialState.COMPLETE]
    best = max(complete, key=lambda t: t.value)
    action, push = trial_settings(optuna.trial.FixedTrial(best.params), baseline, size)
    return {
        "env_id": env_id,
        "baseline": baseline,
        "action": action,
        "push": push,
        "best": {"trial": best.number, "successes": best.user_attrs["successes"], "safe": best.user_attrs["safe"], "n": len(scenarios), "params": best.params},
        "registered": next(
            ({"successes": t.user_attrs["successes"], "safe": t.user_attrs["safe"]} for t in complete if t.number == 0), None
        ),
        "trials": [
            {"trial": t.number, "params": t.params, "successes": t.user_attrs["successes"], "safe": t.user_attrs["safe"]}
            for t in complete
        ],
        "env_kwargs": dict(env_kwargs or {}),
        "episodes": len(scenarios),
        "set_seed": SET_SEED,
        "seeds": [seeds[0], seeds[-1]],
        "sampler": f"optuna {optuna.__version__} TPESampler(seed={seed})",
        "wall_time_s": round(time.perf_counter() - started, 1),
        "date": datetime.date.today().isoformat(),
    }


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--env-id", default=NEWEST_ENV_ID, choices=tuple(VERSIONS), help="the environment (default: the newest, %(default)s)")
    parser.add_argument("--baseline", choices=BASELINES, required=True, help="what to search: a constant action, or the controller's settings")
    parser.add_argument("--trials", type=int, default=60, help="trials to finish (a resumed search runs the rest; default 60)")
    parser.add_argument("--episodes", type=int, default=160, help="training scenarios each trial plays (default 160)")
    parser.add_argument("--out-dir", default=None, help="folder for study.db and tune.json (default runs/tune-<baseline>)")
    parser.add_argument("--workers", type=int, default=os.cpu_count() or 1, help="parallel episode processes")
    parser.add_argument("--seed", type=int, default=0, help="the sampler's seed (default 0)")
    parser.add_argument("--no-progress", action="store_true", help="no line per trial")
    parser.add_argument("--start-from", type=Path, default=None, help="a constant.json or tune.json whose action is played next (for tuned: its threshold entries as the controller's settings)")
    parser.add_argument("--ship", action="store_true", help="also write the best where lipm-push eval reads the baseline")
    add_env_kwarg_argument(parser)


def run(args: argparse.Namespace) -> int:
    out = Path(args.out_dir or f"runs/tune-{args.baseline}")
    try:
        env_kwargs = checked_env_kwargs(args.env_id, args.env_kwarg)
        if env_kwargs and args.ship:
            raise ValueError("--ship writes the env id's own baseline: a search under --env-kwarg cannot be shipped")
        start = baselines.action_file(args.start_from, "--start-from") if args.start_from else None
        found = search(args.env_id, args.baseline, args.trials, args.episodes, out, args.workers, args.seed, not args.no_progress,
                       start, env_kwargs)
    except ValueError as error:
        raise SystemExit(f"lipm-push tune: {error}") from error
    text = json.dumps(found, indent=1) + "\n"
    (out / RESULT_FILE).write_text(text, encoding="utf-8")
    best = found["best"]
    print(f"best {args.baseline} on {args.env_id}: action {found['action']}, push {found['push']}: "
          f"{best['successes']}/{best['n']} successes, {best['safe']} safe (trial {best['trial']} of {len(found['trials'])})")
    if found["registered"]:
        print(f"the analytic controller as registered: {found['registered']['successes']}/{best['n']}")
    if args.ship:
        path = baselines.shipped_path(args.baseline, args.env_id)
        path.write_text(text, encoding="utf-8")
        print(f"shipped: {path}")
    print(f"results: {out / RESULT_FILE}")
    return 0
