"""The evaluation runner: a fixed, stratified scenario set, episodes run with resume and parallelism, the results file.

What the results say is :mod:`lipm_push_env.experiments.stats`'s business, the command line
:mod:`lipm_push_env.experiments.evaluation_cli`'s.

The episode-function contract
-----------------------------
The runner knows nothing of the environment. It calls an *episode function*::

    episode_fn(policy_name: str, scenario: Scenario, seed: int, record_trajectory: bool) -> EpisodeResult

which runs one episode of the policy named ``policy_name`` ("analytic", "residual", "no_arm", ...:
which callable runs a name is the episode function's business) on ``scenario``, with the
environment reset as ``env.reset(seed=seed, options=scenario.as_options())``, and returns what it
measured, most easily with :meth:`~lipm_push_env.experiments.results.EpisodeResult.for_episode`. With
``record_trajectory`` it also returns the time series of
:data:`~lipm_push_env.experiments.results.TRAJECTORY_SERIES` (and the constants of
:data:`~lipm_push_env.experiments.results.TRAJECTORY_CONSTANTS`) that it has: the report skips a figure panel whose keys are missing.
Without it, the trajectory is dropped. The function must be deterministic in its arguments
(results then do not depend on the number of workers) and, for ``workers > 1``, picklable: a
module-level function, or a ``functools.partial`` of one, since workers are started with 'spawn'
(MuJoCo and torch do not mix well with fork). The runner fills in ``scenario_id`` and checks that
the policy, seed and scenario the result names are the ones it asked for.

Seeds
-----
Episode ``i`` of a set (its ``scenario_id``) is reset with seed ``EVAL_SEED_BASE + i``; every
policy gets the same seed on the same scenario, so policies are compared on paired episodes.
Training must draw its seeds below :data:`EVAL_SEED_BASE` so the two never share an episode.

Files in ``out_dir``
--------------------
``episodes.jsonl`` holds one JSON object per finished episode, written and flushed as soon as the
episode ends; a trajectory goes to ``trajectories/<policy>-<scenario_id>.npz`` first, so a line
never names a missing file. A run started again with ``resume=True`` reads the file (dropping a
line cut short by an interruption), checks that it belongs to the same scenario set and runs
only the episodes not in it.
"""

from __future__ import annotations

import dataclasses
import json
import multiprocessing
import numbers
import os
import pickle
import shutil
import time
from collections.abc import Callable, Mapping, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path
from typing import Any

import numpy as np
from tqdm import tqdm

from lipm_push_env.envs.scenarios import Scenario, ScenarioRanges
from lipm_push_env.experiments.results import POLICY_NAME, EpisodeResult

EVAL_SEED_BASE = 1_000_000
"""First evaluation seed; training seeds stay below it."""

DEFAULT_POLICIES = ("analytic", "residual", "no_arm")
"""The pure analytic controller, the residual RL policy on top of it, and walking with the arm held back."""

RESULTS_FILE = "episodes.jsonl"
TRAJECTORY_DIR = "trajectories"


class ResumeError(ValueError):
    """A folder's stored episodes that a resumed run cannot continue: ``path`` and ``reason`` say
    which and why; the way out is another folder, or starting again there (``resume=False``)."""

    def __init__(self, path: Path, reason: str):
        super().__init__(f"{path} {reason}: use another out_dir or resume=False")
        self.path = path
        self.reason = reason


# ---------------------------------------------------------------- scenario set


def _latin_hypercube(rng: np.random.Generator, n: int, low: float, high: float) -> np.ndarray:
    """n values in [low, high], one in each of n equal strata, in random order."""
    strata = rng.permutation(n)
    return low + (high - low) * (strata + rng.uniform(size=n)) / n


def make_scenario_set(ranges: ScenarioRanges, n: int, seed: int) -> list[Scenario]:
    """A fixed evaluation set of ``n`` scenarios, stratified and deterministic for ``seed``.

    Every kind of positive weight in ``ranges`` gets ``n / kinds`` scenarios (the first kinds one
    more when it does not divide; the weights only choose which kinds, the set covers them
    evenly). Within a kind, mass, friction, damping, contact phase (and, where boards can be drawn,
    a board's stiffness) are each a Latin hypercube:
    each range split into as many equal strata as the kind has scenarios, one scenario per
    stratum, so any split of a range into equal bins holds the same number of scenarios per kind
    to within one. The list interleaves the kinds, so any prefix is balanced too.
    """
    if not isinstance(ranges, ScenarioRanges):
        raise ValueError(f"ranges must be a ScenarioRanges, got {type(ranges).__name__}")
    kinds = [kind for kind, weight in ranges.kind_weights.items() if weight > 0]
    if isinstance(n, bool) or not isinstance(n, numbers.Integral) or n < len(kinds):
        raise ValueError(f"n must be an integer >= {len(kinds)} (one scenario per kind {kinds}), got {n!r}")
    rng = np.random.default_rng(seed)
    per_kind = []
    for i, kind in enumerate(kinds):
        count = n // len(kinds) + (i < n % len(kinds))
        spans = [ranges.mass_range_kg, ranges.friction_range, ranges.damping_range_n_s_m, ranges.contact_phase_range]
        if ranges.board_weight > 0:
            spans.append(ranges.stiffness_range_n_m)  # drawn for every kind, so the others' draws do not depend on it
        columns = [_latin_hypercube(rng, count, *r) for r in spans]
        per_kind.append([Scenario(kind, *map(float, values)) for values in zip(*columns)])
    return [group[j] for j in range(len(per_kind[0])) for group in per_kind if j < len(group)]


# ---------------------------------------------------------------- the run


@dataclasses.dataclass(frozen=True)
class _Task:
    policy: str
    scenario_id: int
    scenario: Scenario
    seed: int
    record_trajectory: bool


def _run_task(episode_fn: Callable[..., EpisodeResult], task: _Task) -> EpisodeResult:
    """One episode through the contract, checked and stamped with its scenario id (runs in a worker)."""
    start = time.perf_counter()
    result = episode_fn(task.policy, task.scenario, task.seed, task.record_trajectory)
    if not isinstance(result, EpisodeResult):
        raise ValueError(f"episode_fn must return an EpisodeResult, got {type(result).__name__}")
    asked = (task.policy, task.seed, task.scenario)
    if (result.policy, result.seed, result.scenario) != asked:
        raise ValueError(
            f"episode_fn returned a result for {(result.policy, result.seed, result.scenario)}, asked for {asked}"
        )
    return result.replace(
        scenario_id=task.scenario_id,
        wall_time_s=time.perf_counter() - start,
        trajectory=result.trajectory if task.record_trajectory else None,
    )


def _trajectory_file(policy: str, scenario_id: int) -> str:
    return f"{TRAJECTORY_DIR}/{policy}-{scenario_id:06d}.npz"


class _ResultStore:
    """episodes.jsonl and the trajectory files of one output folder."""

    def __init__(self, out_dir: Path):
        self.out_dir = out_dir
        self.path = out_dir / RESULTS_FILE

    def clear(self) -> None:
        self.path.unlink(missing_ok=True)
        shutil.rmtree(self.out_dir / TRAJECTORY_DIR, ignore_errors=True)

    def _complete_lines(self) -> list[str]:
        """The file's complete lines, after cutting off a last line that an interruption left unfinished."""
        if not self.path.exists():
            return []
        data = self.path.read_bytes()
        end = data.rfind(b"\n") + 1
        if end < len(data):
            with open(self.path, "r+b") as f:
                f.truncate(end)
        return data[:end].decode().splitlines()

    def policies(self) -> set[str]:
        """The policies with stored episodes (the records only: no trajectory file is read)."""
        return {json.loads(line)["policy"] for line in self._complete_lines()}

    def drop(self, policies: set[str]) -> None:
        """Delete the stored episodes (and trajectory files) of ``policies``, keeping the others."""
        kept = []
        for line in self._complete_lines():
            record = json.loads(line)
            if record["policy"] not in policies:
                kept.append(line)
            elif record.get("trajectory_file"):
                (self.out_dir / record["trajectory_file"]).unlink(missing_ok=True)
        partial = self.path.with_suffix(".partial")
        partial.write_text("".join(line + "\n" for line in kept), encoding="utf-8")
        partial.replace(self.path)

    def load(self) -> list[EpisodeResult]:
        results = []
        for number, line in enumerate(self._complete_lines(), start=1):
            try:
                record = json.loads(line)
            except json.JSONDecodeError as error:
                raise ResumeError(self.path, f"line {number} is not a JSON record ({error})") from None
            name = record.pop("trajectory_file")
            trajectory = None
            if name is not None:
                with np.load(self.out_dir / name) as archive:
                    trajectory = {key: archive[key] for key in archive.files}
            results.append(EpisodeResult.from_record(record, trajectory))
        return results

    def append(self, result: EpisodeResult) -> None:
        record = result.to_record()
        record["trajectory_file"] = None
        if result.trajectory is not None:
            name = _trajectory_file(result.policy, result.scenario_id)
            target = self.out_dir / name
            target.parent.mkdir(parents=True, exist_ok=True)
            partial = target.with_name(target.stem + ".partial.npz")
            np.savez(partial, **result.trajectory)
            os.replace(partial, target)
            record["trajectory_file"] = name
        with open(self.path, "a", encoding="utf-8") as f:
            f.write(json.dumps(record) + "\n")
            f.flush()
            os.fsync(f.fileno())


def load_results(out_dir: str | os.PathLike) -> list[EpisodeResult]:
    """Every episode stored in ``out_dir`` by :func:`run_evaluation`, trajectories included."""
    return _ResultStore(Path(out_dir)).load()


def episode_records(out_dir: str | os.PathLike) -> dict[str, dict[int, dict[str, Any]]]:
    """policy -> scenario id -> the JSON record of each episode stored in ``out_dir`` by
    :func:`run_evaluation` (outcome, success and the scenario, no trajectory): the light reading
    of a store for tables and paired tests. Read only: a last line left unfinished by an
    interruption is skipped, not cut off as a resumed run does."""
    path = Path(out_dir) / RESULTS_FILE
    if not path.is_file():
        raise FileNotFoundError(f"{path}: no episode store (lipm-push eval writes one)")
    records: dict[str, dict[int, dict[str, Any]]] = {}
    text = path.read_text(encoding="utf-8")
    complete = text[: text.rfind("\n") + 1]
    for number, line in enumerate(complete.splitlines(), start=1):
        if not line.strip():
            continue
        try:
            record = json.loads(line)
        except json.JSONDecodeError as error:
            raise ValueError(f"{path}: line {number} is not a JSON record ({error})") from None
        records.setdefault(record["policy"], {})[record["scenario_id"]] = record
    return records


def _check_belongs(result: EpisodeResult, scenarios: Sequence[Scenario], seed_base: int, path: Path) -> None:
    sid = result.scenario_id
    if not 0 <= sid < len(scenarios) or result.scenario != scenarios[sid] or result.seed != seed_base + sid:
        raise ResumeError(path, f"holds episode {sid} (seed {result.seed}), which is not in this scenario set (one of another size, seed or ranges)")


POLICY_IDS_FILE = "policies.json"
"""The identity of each policy whose episodes an evaluation folder stores (see :func:`run_evaluation`)."""


def _reconcile_policy_ids(store: _ResultStore, path: Path, given: dict[str, str]) -> None:
    """Drop the stored episodes of every given policy whose recorded identity is not ``given``'s;
    record the identities."""
    if not given:
        return
    recorded = json.loads(path.read_text(encoding="utf-8")) if path.is_file() else {}
    stored_policies = store.policies()
    changed = {p for p, identity in given.items() if p in stored_policies and recorded.get(p) != identity}
    if changed:
        store.drop(changed)
    partial = path.with_suffix(".partial")
    partial.write_text(json.dumps({**recorded, **given}, indent=1, sort_keys=True) + "\n", encoding="utf-8")
    partial.replace(path)


def _run_serial(episode_fn, tasks: Sequence[_Task], on_result: Callable[[EpisodeResult], None]) -> None:
    for task in tasks:
        on_result(_run_task(episode_fn, task))


def _run_pool(episode_fn, tasks: Sequence[_Task], workers: int, on_result: Callable[[EpisodeResult], None]) -> None:
    """Episodes in ``workers`` spawned processes; on an error or interrupt the running ones still count."""
    with ProcessPoolExecutor(max_workers=workers, mp_context=multiprocessing.get_context("spawn")) as pool:
        pending = {pool.submit(_run_task, episode_fn, task) for task in tasks}
        try:
            for future in as_completed(pending):
                pending.discard(future)
                on_result(future.result())
        except BaseException:
            pool.shutdown(wait=True, cancel_futures=True)
            for future in pending:
                if not future.cancelled() and future.exception() is None:
                    on_result(future.result())
            raise


def run_evaluation(
    episode_fn: Callable[[str, Scenario, int, bool], EpisodeResult],
    policies: Sequence[str],
    scenarios: Sequence[Scenario],
    out_dir: str | os.PathLike,
    workers: int = 1,
    resume: bool = True,
    progress: bool = True,
    n_examples: int = 3,
    seed_base: int = EVAL_SEED_BASE,
    policy_ids: Mapping[str, str] | None = None,
) -> list[EpisodeResult]:
    """Every policy on every scenario, each finished episode stored at once; the results in set order.

    ``episode_fn`` follows the module's contract. Scenario ``i`` runs with seed ``seed_base + i``
    for every policy; the first ``n_examples`` scenarios (one per kind for a set from
    :func:`make_scenario_set` and ``n_examples`` = 3) record trajectories. ``workers > 1`` runs
    episodes in that many spawned processes. With ``resume``, episodes already stored in
    ``out_dir`` are kept and not run again; without it the folder's results are deleted first.
    Returns the results of ``policies`` on ``scenarios``, ordered by scenario, then policy.
    ``policy_ids`` names what each policy is (e.g. a hash of its model files, its constant action),
    recorded in the folder's ``policies.json``: a resumed evaluation runs again, from scratch, every
    policy whose identity differs from the one its stored episodes were made with (or that has
    stored episodes but no recorded identity), rather than reporting the old policy's episodes
    under the new one's name.
    """
    policies = list(policies)
    if not policies or len(set(policies)) != len(policies):
        raise ValueError(f"policies must be a non-empty list of distinct names, got {policies!r}")
    for policy in policies:
        if not isinstance(policy, str) or not POLICY_NAME.fullmatch(policy):
            raise ValueError(f"policy names are letters, digits, '_', '.', '-', got {policy!r}")
    if not scenarios or not all(isinstance(s, Scenario) for s in scenarios):
        raise ValueError("scenarios must be a non-empty sequence of Scenario")
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise ValueError(f"workers must be an integer >= 1, got {workers!r}")
    if isinstance(n_examples, bool) or not isinstance(n_examples, int) or n_examples < 0:
        raise ValueError(f"n_examples must be an integer >= 0, got {n_examples!r}")
    if workers > 1:
        try:
            pickle.dumps(episode_fn)
        except (pickle.PicklingError, AttributeError, TypeError) as error:
            raise ValueError(f"episode_fn must be picklable (a module-level function) for workers > 1: {error}") from None

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    store = _ResultStore(out)
    if not resume:
        store.clear()
    _reconcile_policy_ids(store, out / POLICY_IDS_FILE, dict(policy_ids or {}))
    stored = store.load()
    done: dict[tuple[str, int], EpisodeResult] = {}
    for result in stored:
        _check_belongs(result, scenarios, seed_base, store.path)
        done[result.policy, result.scenario_id] = result

    tasks = [
        _Task(policy, sid, scenario, seed_base + sid, sid < n_examples)
        for sid, scenario in enumerate(scenarios)
        for policy in policies
        if (policy, sid) not in done
    ]
    total = len(scenarios) * len(policies)
    with tqdm(total=total, initial=total - len(tasks), disable=not progress, desc="evaluation", unit="episode") as bar:

        def on_result(result: EpisodeResult) -> None:
            store.append(result)
            done[result.policy, result.scenario_id] = result
            bar.update()

        if workers == 1 or len(tasks) <= 1:
            _run_serial(episode_fn, tasks, on_result)
        else:
            _run_pool(episode_fn, tasks, min(workers, len(tasks)), on_result)
    return [done[policy, sid] for sid in range(len(scenarios)) for policy in policies]
