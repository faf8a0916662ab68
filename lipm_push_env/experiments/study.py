"""The study: residual vs from-scratch ("direct") PPO vs the baselines on ``LipmPush-v1``, over seeds.

``lipm-push study`` trains every (method, seed, hyperparameter point) of its grid with
:func:`lipm_push_env.experiments.training.train`, evaluates every checkpoint on a fixed *validation* set (its
learning curve), evaluates each final model and the baselines (``analytic``, ``no_arm``,
``constant``) on the *evaluation* set, and aggregates the per-seed scores with rliable. The three
seed ranges never meet: training draws its own episodes from the seeds of its runs (small
integers), the validation set is reset from :data:`VALIDATION_SEED_BASE` and the evaluation set
from :data:`~lipm_push_env.experiments.evaluation.EVAL_SEED_BASE`, the same set ``lipm-push eval`` uses.

Methods (:data:`METHODS`): ``residual``, PPO on the env id's residual action (v1 unless
``--env-id`` says otherwise; the baselines are :func:`study_baselines`) with the zero-initialised
action head (the untrained policy is the analytic controller); ``direct``, the same PPO on the
same controller with ``action_mode="direct"`` (the action sets k_arm and l_stop over fixed
ranges; the analytic values are not used): the ablation of the residual structure; ``memory``,
the residual PPO on the last :data:`MEMORY_FRAMES` observations at once (rl-zoo3's ``frame_stack``,
stable-baselines3's VecFrameStack), a learner with memory of the push's response; ``sac``, SAC
(off-policy) on the residual action from the package's ``hyperparams/sac.yaml``.

Layout of ``--out-dir`` (default ``results/v1-study``), which every backend fills the same way::

    study.json                   the study's settings (a resumed study must have the same)
    runs/<run>/                  one run (``<method>-s<seed>`` or ``<method>-h<point>-s<seed>``):
        run.json, model.zip, ...   training.train's artefacts (resumable), checkpoints/
        curve/<steps>/             validation episodes of the checkpoint at <steps> env steps
        final/                     evaluation episodes of the final model
        done.json                  written last: the run's scores, steps and wall time
    baselines/validation/        the baselines on the validation set
    baselines/evaluation/        the baselines on the evaluation set
    summary.json                 per method, per seed: final success and safety, steps, wall time; machine
    curves.png, rliable.png, profiles.png, report.md

Each stage keeps what it finished: a study started again skips finished runs, resumes a training
from its last checkpoint and evaluates only the episodes not stored yet.

Backends: ``local`` (a pool of ``--workers`` processes, one run each) or ``ray`` (Ray Tune, one
trial per run with one CPU, ``ray.init()`` on this machine or ``--address`` of a cluster; needs
``pip install "lipm-push-env[ray]"``). Both call :func:`run_one` and write the layout above.
"""

from __future__ import annotations

import argparse
import concurrent.futures
import dataclasses
import functools
import itertools
import json
import multiprocessing
import os
import shlex
import sys
import time
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from lipm_push_env.core.params import Params, bounded
from lipm_push_env.envs.registration import ENV_ID_V1, VERSIONS

from .evaluation import EVAL_SEED_BASE, make_scenario_set, run_evaluation
from .results import EpisodeResult
from .stats import breakdown, safety_rates, success_rates
from .study_stats import interval_over_seeds, rliable_statistics, score_matrices

@dataclasses.dataclass(frozen=True)
class Method:
    """A learned method of a study: the learned policy its models play, the env kwargs it trains
    and is evaluated with, and the settings it changes in the hyperparameter file's entry."""

    policy: str = "residual"
    """The learned policy of :data:`~lipm_push_env.experiments.episodes.LEARNED` its models play."""
    algo: str = "ppo"
    """The algorithm: PPO trains from the study's hyperparameter file, another from the package's file of it."""
    env_kwargs: tuple[tuple[str, Any], ...] = ()
    settings: tuple[tuple[str, Any], ...] = ()
    """(name, value) pairs over the entry (under a hyperparameter point's own)."""


MEMORY_FRAMES = 8
"""Observations the ``memory`` method's policy sees at once: 0.8 s at v1-v3's 10 Hz, the push's
first response (a person's reaction, a box's first travel) and the decision it feeds."""

METHODS = {
    "residual": Method(),
    "direct": Method(policy="direct", env_kwargs=(("action_mode", "direct"),)),
    "memory": Method(settings=(("frame_stack", MEMORY_FRAMES),)),
    "sac": Method(algo="sac"),
}
"""Each learned method by name."""
VALIDATION_SEED_BASE = 900_000
"""First reset seed of the validation set: below the evaluation seeds, far above the training runs' own."""
VALIDATION_SET_SEED = 2
"""Seed of the validation scenario set (the evaluation set is ``lipm-push eval``'s default, seed 0)."""
EVAL_SET_SEED = 0
DONE_FILE = "done.json"
STUDY_FILE = "study.json"
BACKENDS = ("local", "ray")


def study_baselines(env_id: str) -> tuple[str, ...]:
    """The baselines every study of ``env_id`` sets its methods against: ``lipm-push eval``'s
    default policies less the learned ones (v1: analytic, no_arm, constant; v2 adds the tuned
    controller, identify and the oracle)."""
    from .episodes import LEARNED, default_policies

    return tuple(policy for policy in default_policies(env_id) if policy not in LEARNED)


@dataclasses.dataclass(frozen=True)
class StudyConfig(Params):
    """What a study trains and how it measures it."""

    env_id: str = ENV_ID_V1
    methods: tuple[str, ...] = ("residual", "direct")
    """Names of :data:`METHODS` (the default: the residual and its ablation, as v1's study)."""
    seeds: tuple[int, ...] = (0, 1, 2)
    timesteps: int = bounded(400_000, ge=1, doc="env steps each run trains for")
    checkpoint_freq: int = bounded(25_000, ge=1, doc="env steps between checkpoints: the learning curve's resolution")
    validation_episodes: int = bounded(100, ge=1, doc="scenarios of the validation set each checkpoint plays")
    eval_episodes: int = bounded(400, ge=1, doc="scenarios of the evaluation set each final model and baseline plays")
    env_kwargs: tuple[tuple[str, Any], ...] = ()
    """(name, value) pairs added to the env's kwargs of every run and every evaluation (on top of
    the config file's ``env_kwargs``; a method's own, such as direct's ``action_mode``, come last)."""
    hyperparameters: tuple[tuple[tuple[str, Any], ...], ...] = ((),)
    """The grid of PPO settings to train each method and seed with: one tuple of (name, value) per
    point, each overriding the config file's entry; ``((),)`` is the file's entry alone."""
    config_file: str = ""
    """The hyperparameter file whose ``env_id`` entry every run trains with (rl-zoo3's syntax, see
    :mod:`lipm_push_env.experiments.train_config`); empty: the package's ``hyperparams/ppo.yaml``. Its
    ``env_kwargs`` shape training only: every evaluation plays the env id as registered, with
    :attr:`env_kwargs` and the method's own."""

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.env_id not in VERSIONS:
            raise ValueError(f"StudyConfig.env_id must be one of {tuple(VERSIONS)}, got {self.env_id!r}")
        unknown = sorted(set(self.methods) - set(METHODS))
        if unknown or not self.methods:
            raise ValueError(f"StudyConfig.methods must be some of {tuple(METHODS)}, got {self.methods!r}")
        if not self.seeds or any(isinstance(s, bool) or not isinstance(s, int) or s < 0 for s in self.seeds):
            raise ValueError(f"StudyConfig.seeds must be non-negative integers, got {self.seeds!r}")
        if len(set(self.seeds)) != len(self.seeds):
            raise ValueError(f"StudyConfig.seeds must be distinct, got {self.seeds!r}")
        if not self.hyperparameters:
            raise ValueError("StudyConfig.hyperparameters must hold at least one point (() for the file's entry)")
        if self.config_file and not Path(self.config_file).is_file():
            raise ValueError(f"StudyConfig.config_file {self.config_file!r} is not a file")

    def as_json(self) -> dict[str, Any]:
        record = dataclasses.asdict(self)
        record["hyperparameters"] = [dict(point) for point in self.hyperparameters]
        record["env_kwargs"] = dict(self.env_kwargs)
        if not self.config_file:
            del record["config_file"]  # as studies recorded their settings before the field existed
        return json.loads(json.dumps(record))

    @property
    def config_path(self) -> Path:
        """:attr:`config_file`, or the package's hyperparameter file where it is empty."""
        from .train_config import DEFAULT_CONFIG_PATH

        return Path(self.config_file) if self.config_file else DEFAULT_CONFIG_PATH


@dataclasses.dataclass(frozen=True)
class RunSpec:
    """One training run of a study."""

    method: str
    seed: int
    point: int
    """Index of its hyperparameter point."""

    def name(self, config: StudyConfig) -> str:
        middle = f"-h{self.point}" if len(config.hyperparameters) > 1 else ""
        return f"{self.method}{middle}-s{self.seed}"


def run_specs(config: StudyConfig) -> list[RunSpec]:
    """Every run of the study: methods x hyperparameter points x seeds, in that order."""
    return [RunSpec(m, s, p) for m, p, s in itertools.product(config.methods, range(len(config.hyperparameters)), config.seeds)]


def validation_set(config: StudyConfig):
    from .episodes import env_scenario_ranges

    return make_scenario_set(env_scenario_ranges(config.env_id), config.validation_episodes, VALIDATION_SET_SEED)


def evaluation_set(config: StudyConfig):
    from .episodes import env_scenario_ranges

    return make_scenario_set(env_scenario_ranges(config.env_id), config.eval_episodes, EVAL_SET_SEED)


def _train_config(config: StudyConfig, spec: RunSpec):
    from .train_config import DEFAULT_CONFIG_PATHS, load_config

    method = METHODS[spec.method]
    path = config.config_path if method.algo == "ppo" else DEFAULT_CONFIG_PATHS[method.algo]
    point = {**dict(method.settings), **dict(config.hyperparameters[spec.point])}
    entry = load_config(path, config.env_id, method.algo)
    env_kwargs = {**entry.env_kwargs, **dict(config.env_kwargs), **dict(method.env_kwargs)}
    return load_config(
        path, config.env_id, method.algo, n_timesteps=config.timesteps, checkpoint_freq=config.checkpoint_freq,
        env_kwargs=env_kwargs, **point,
    )


def checkpoints(run_dir: Path) -> list[tuple[int, Path, Path]]:
    """(steps, model, statistics) of every complete checkpoint of a run, by steps."""
    from .training import CHECKPOINT_DIR
    from .training import checkpoints as saved

    return [(c.timesteps, c.model_path, c.vecnormalize_path) for c in saved(run_dir / CHECKPOINT_DIR)]


def _policy_dir(where: Path, model: Path, stats: Path, record: Path | None = None) -> Path:
    """A model directory (model.zip, vecnormalize.pkl and the run's ``record``, its run.json) over a
    checkpoint's files, as links. The record is what tells a model that stacks observations
    (``memory``'s frame_stack) from one that does not."""
    from .training import MODEL_FILE, RUN_FILE, VECNORMALIZE_FILE

    where.mkdir(parents=True, exist_ok=True)
    links = ((where / MODEL_FILE, model), (where / VECNORMALIZE_FILE, stats), *(((where / RUN_FILE, record),) if record else ()))
    for link, target in links:
        if not link.exists():
            link.symlink_to(os.path.relpath(target, where))
    return where


def _evaluate(config: StudyConfig, method: str, model_dir: Path, scenarios, seed_base: int, out: Path) -> list[EpisodeResult]:
    """The model's episodes, played as its method's learned policy (the episodes carry that policy's name)."""
    from .episodes import run_episode

    policy = METHODS[method].policy
    episode_fn = functools.partial(
        run_episode, env_id=config.env_id, env_kwargs=dict(config.env_kwargs), model_dirs={policy: str(model_dir)}
    )
    return run_evaluation(episode_fn, [policy], scenarios, out, workers=1, progress=False, n_examples=0, seed_base=seed_base)


def _rates(results: Sequence[EpisodeResult]) -> dict[str, Any]:
    """Success and safety of one policy's episodes, overall and per obstacle kind (where it met one)."""
    (policy, success), = success_rates(results).items()
    by_kind = breakdown(results, "kind")[policy]
    return {
        "success": success.rate,
        "safe": safety_rates(results)[policy].rate,
        "n": success.n,
        "success_by_kind": {kind: rate.rate for kind, rate in by_kind.items() if rate is not None},
    }


def run_one(config: StudyConfig, spec: RunSpec, out_dir: str | os.PathLike, command: str | None = None) -> dict[str, Any]:
    """Train one run (or resume it), evaluate its checkpoints on the validation set and its final
    model on the evaluation set; write and return its ``done.json``. A finished run is read back."""
    from .training import CHECKPOINT_DIR, MODEL_FILE, RUN_FILE, latest_checkpoint, train

    run_dir = Path(out_dir) / "runs" / spec.name(config)
    done = run_dir / DONE_FILE
    if done.is_file():
        return json.loads(done.read_text(encoding="utf-8"))
    started = time.perf_counter()
    record_path = run_dir / RUN_FILE
    recorded = json.loads(record_path.read_text(encoding="utf-8")) if record_path.is_file() else None
    if not (recorded and recorded.get("finished") and (run_dir / MODEL_FILE).is_file()):
        resumable = recorded is not None and latest_checkpoint(run_dir / CHECKPOINT_DIR) is not None
        if recorded is not None and not resumable:
            record_path.unlink()  # a record with nothing left to resume from (a fresh clone of a study): train again
        train(_train_config(config, spec), run_dir, spec.seed, resume=resumable, progress=False, command=command)
    validation = validation_set(config)
    curve = []
    for steps, model, stats in checkpoints(run_dir):
        where = run_dir / "curve" / str(steps)
        results = _evaluate(config, spec.method, _policy_dir(where / "policy", model, stats, record_path), validation, VALIDATION_SEED_BASE, where)
        curve.append({"steps": steps, **_rates(results)})
    final = _evaluate(config, spec.method, run_dir, evaluation_set(config), EVAL_SEED_BASE, run_dir / "final")
    record = json.loads(record_path.read_text(encoding="utf-8"))
    summary = {
        "run": spec.name(config),
        "method": spec.method,
        "seed": spec.seed,
        "point": spec.point,
        "hyperparameters": dict(config.hyperparameters[spec.point]),
        "train_timesteps": record["total_timesteps"],
        "train_wall_time_s": record["wall_time_s"],
        "evaluation_wall_time_s": round(time.perf_counter() - started, 1),
        "machine": record["segments"][-1]["machine"],
        "curve": curve,
        "final": _rates(final),
    }
    done.write_text(json.dumps(summary, indent=1) + "\n", encoding="utf-8")
    return summary


def run_baselines(config: StudyConfig, out_dir: Path, workers: int, constant: Sequence[float]) -> dict[str, dict[str, Any]]:
    """The baselines on the validation and the evaluation set: {set: {policy: rates}}; ``constant``
    is the action the constant baseline plays."""
    from .episodes import run_episode

    episode_fn = functools.partial(
        run_episode, env_id=config.env_id, env_kwargs=dict(config.env_kwargs), constants={"constant": tuple(constant)}
    )
    policies = study_baselines(config.env_id)
    measured = {}
    for name, scenarios, seed_base in (
        ("validation", validation_set(config), VALIDATION_SEED_BASE),
        ("evaluation", evaluation_set(config), EVAL_SEED_BASE),
    ):
        results = run_evaluation(
            episode_fn, list(policies), scenarios, out_dir / "baselines" / name, workers=workers, progress=False,
            n_examples=0, seed_base=seed_base,
        )
        measured[name] = {p: _rates([r for r in results if r.policy == p]) for p in policies}
    return measured


def _check_study_file(config: StudyConfig, out: Path) -> None:
    path = out / STUDY_FILE
    if path.is_file():
        saved = json.loads(path.read_text(encoding="utf-8"))
        if saved != config.as_json():
            raise ValueError(
                f"{out} holds a study with other settings ({path}): {saved}; start it in another folder or with the same settings"
            )
    else:
        out.mkdir(parents=True, exist_ok=True)
        path.write_text(json.dumps(config.as_json(), indent=1) + "\n", encoding="utf-8")


def run_local(config: StudyConfig, out: Path, workers: int, log=print) -> list[dict[str, Any]]:
    """Every run in a pool of ``workers`` spawned processes (one run each); a run's failure stops the study."""
    specs = run_specs(config)
    command = shlex.join(sys.orig_argv)
    if workers <= 1:
        return [_logged(run_one(config, spec, out, command), log) for spec in specs]
    context = multiprocessing.get_context("spawn")
    with concurrent.futures.ProcessPoolExecutor(max_workers=workers, mp_context=context) as pool:
        futures = [pool.submit(run_one, config, spec, out, command) for spec in specs]
        for future in concurrent.futures.as_completed(futures):
            _logged(future.result(), log)
    return [run_one(config, spec, out) for spec in specs]  # each reads its done.json back, in order


def _logged(summary: dict[str, Any], log) -> dict[str, Any]:
    final = summary["final"]
    log(f"{summary['run']}: {summary['train_timesteps']} steps in {summary['train_wall_time_s']:.0f} s; "
        f"evaluation success {final['success']:.1%}, safe {final['safe']:.1%}")
    return summary


def run_ray(config: StudyConfig, out: Path, address: str | None, log=print) -> list[dict[str, Any]]:
    """Every run as a Ray Tune trial of one CPU (``ray.init(address=...)``; None: a local Ray)."""
    try:
        import ray
        from ray import tune
    except ImportError as error:
        raise SystemExit('lipm-push study --backend ray needs Ray Tune: pip install "lipm-push-env[ray]"') from error

    specs = run_specs(config)
    if not ray.is_initialized():
        ray.init(address=address, include_dashboard=False, log_to_driver=False)

    command = shlex.join(sys.orig_argv)

    def trainable(params: Mapping[str, Any]) -> dict[str, Any]:
        summary = run_one(config, RunSpec(params["method"], params["seed"], params["point"]), params["out"], command)
        return {"success": summary["final"]["success"], "safe": summary["final"]["safe"], "run": summary["run"]}

    tuner = tune.Tuner(
        tune.with_resources(trainable, {"cpu": 1}),
        param_space={
            "method": tune.grid_search(list(config.methods)),
            "seed": tune.grid_search(list(config.seeds)),
            "point": tune.grid_search(list(range(len(config.hyperparameters)))),
            "out": str(out.resolve()),
        },
        run_config=tune.RunConfig(name="lipm-push-study", storage_path=str((out / "ray").resolve()), verbose=0),
    )
    grid = tuner.fit()
    errors = [r.error for r in grid if r.error is not None]
    if errors:
        raise RuntimeError(f"{len(errors)} Ray trial(s) failed; the first: {errors[0]}")
    return [_logged(run_one(config, spec, out), log) for spec in specs]


# ---------------------------------------------------------------- aggregation


def summarise(config: StudyConfig, runs: Sequence[Mapping[str, Any]], baselines: Mapping[str, Any], reps: int = 2000) -> dict[str, Any]:
    """What ``summary.json`` holds."""
    from .training import machine_info

    methods = {}
    for method in dict.fromkeys(r["method"] for r in runs):
        mine = [r for r in runs if r["method"] == method]
        methods[method] = {
            "seeds": {str(r["seed"]): {
                "success": r["final"]["success"], "safe": r["final"]["safe"], "train_timesteps": r["train_timesteps"],
                "train_wall_time_s": r["train_wall_time_s"], "validation_success": r["curve"][-1]["success"] if r["curve"] else None,
            } for r in mine},
            "success": dict(zip(("mean", "low", "high"), interval_over_seeds([r["final"]["success"] for r in mine]))),
            "safe": dict(zip(("mean", "low", "high"), interval_over_seeds([r["final"]["safe"] for r in mine]))),
        }
    return {
        "settings": config.as_json(),
        "methods": methods,
        "baselines": baselines["evaluation"],
        "baselines_validation": baselines["validation"],
        "rliable": rliable_statistics(score_matrices(runs, baselines["evaluation"]), reps),
        "machine": machine_info(),
    }


def add_arguments(parser: argparse.ArgumentParser) -> None:
    defaults = StudyConfig()
    parser.add_argument("--env-id", default=defaults.env_id, choices=tuple(VERSIONS), help="the environment (default %(default)s)")
    parser.add_argument("--out-dir", default="results/v1-study", help="the study's folder (resumed where it holds one)")
    parser.add_argument("--methods", nargs="+", choices=tuple(METHODS), default=list(defaults.methods), help="the PPO variants trained")
    parser.add_argument("--seeds", nargs="+", type=int, default=list(defaults.seeds), help="the training seeds of each method")
    parser.add_argument("--timesteps", type=int, default=defaults.timesteps, help="env steps per run (default %(default)s)")
    parser.add_argument("--checkpoint-freq", type=int, default=defaults.checkpoint_freq, help="env steps between checkpoints")
    parser.add_argument("--validation-episodes", type=int, default=defaults.validation_episodes, help="scenarios of the validation set each checkpoint plays")
    parser.add_argument("--eval-episodes", type=int, default=defaults.eval_episodes, help="scenarios of the evaluation set each final model and baseline plays")
    parser.add_argument(
        "--hp", action="append", default=[], metavar="NAME=V1,V2",
        help="a PPO setting to sweep (repeatable; the grid is their product), e.g. --hp learning_rate=3e-4,1e-4",
    )
    parser.add_argument(
        "--env-kwarg", action="append", default=[], metavar="NAME=VALUE",
        help="an env kwarg for every run and evaluation (repeatable), e.g. --env-kwarg stall_penalty=5",
    )
    parser.add_argument(
        "--config", default="", metavar="FILE",
        help="hyperparameter YAML whose env id's entry every run trains with (default: the package's hyperparams/ppo.yaml)",
    )
    parser.add_argument("--backend", choices=BACKENDS, default="local", help="where the runs go: local processes, or Ray Tune trials")
    parser.add_argument("--workers", type=int, default=os.cpu_count() or 1, help="local backend: runs in parallel (default: the CPUs)")
    parser.add_argument("--address", default=None, help="ray backend: the cluster's address (default: a local Ray)")
    parser.add_argument(
        "--constant", default=None, metavar="FILE",
        help="the constant baseline's constant.json (default: the one shipped for the env id, from lipm-push constant)",
    )
    parser.add_argument("--bootstrap-reps", type=int, default=2000, help="rliable's bootstrap repetitions (default %(default)s)")
    parser.add_argument("--no-report", action="store_true", help="train and evaluate only")


def hyperparameter_grid(options: Sequence[str]) -> tuple[tuple[tuple[str, Any], ...], ...]:
    """The product of ``NAME=V1,V2`` options as StudyConfig.hyperparameters (numbers parsed as such)."""
    from .episodes import parse_value

    axes = []
    for option in options:
        name, sep, values = option.partition("=")
        if not sep or not name or not values:
            raise ValueError(f"--hp takes NAME=V1,V2,..., got {option!r}")
        axes.append([(name, parse_value(v)) for v in values.split(",")])
    return tuple(tuple(point) for point in itertools.product(*axes)) if axes else ((),)


def run(args: argparse.Namespace) -> int:
    from .episodes import checked_env_kwargs
    from .study_report import write_study_report

    try:
        config = StudyConfig(
            env_id=args.env_id, methods=tuple(args.methods), seeds=tuple(args.seeds), timesteps=args.timesteps,
            checkpoint_freq=args.checkpoint_freq, validation_episodes=args.validation_episodes,
            eval_episodes=args.eval_episodes, hyperparameters=hyperparameter_grid(args.hp),
            env_kwargs=tuple(checked_env_kwargs(args.env_id, args.env_kwarg).items()), config_file=args.config,
        )
        validation_set(config), evaluation_set(config)  # too few scenarios for the kinds is an error before any training
        out = Path(args.out_dir)
        _check_study_file(config, out)
        if args.constant is None:
            from .episodes import shipped_constant

            constant = shipped_constant(config.env_id)["action"]
        else:
            from .baselines import action_file

            constant = action_file(args.constant, "--constant")
    except ValueError as error:
        raise SystemExit(f"lipm-push study: {error}") from error
    started = time.perf_counter()
    baselines = run_baselines(config, out, args.workers if args.backend == "local" else 1, constant)
    print("baselines on the evaluation set: " + ", ".join(f"{p} {r['success']:.1%}" for p, r in baselines["evaluation"].items()))
    if args.backend == "ray":
        runs = run_ray(config, out, args.address)
    else:
        runs = run_local(config, out, args.workers)
    if not args.no_report:
        summary = summarise(config, runs, baselines, args.bootstrap_reps)
        (out / "summary.json").write_text(json.dumps(summary, indent=1) + "\n", encoding="utf-8")
        report = write_study_report(out, config, runs, summary)
        print(f"report: {report}")
    print(f"study: {len(runs)} runs in {time.perf_counter() - started:.0f} s")
    return 0
