"""Evaluation: a fixed, stratified scenario set, episodes run with resume and parallelism, and their statistics.

The episode-function contract
-----------------------------
The runner knows nothing of the environment. It calls an *episode function*::

    episode_fn(policy_name: str, scenario: Scenario, seed: int, record_trajectory: bool) -> EpisodeResult

which runs one episode of the policy named ``policy_name`` ("analytic", "residual", "no_arm", ...:
which callable runs a name is the episode function's business) on ``scenario``, with the
environment reset as ``env.reset(seed=seed, options=scenario.as_options())``, and returns what it
measured, most easily with :meth:`EpisodeResult.for_episode`. With ``record_trajectory`` it also
returns the time series of :data:`TRAJECTORY_SERIES` (and the constants of
:data:`TRAJECTORY_CONSTANTS`) that it has: the report skips a figure panel whose keys are missing.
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

import argparse
import dataclasses
import json
import math
import multiprocessing
import numbers
import os
import pickle
import re
import shutil
import statistics
import time
from collections import Counter
from collections.abc import Callable, Iterable, Mapping, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path
from typing import Any

import numpy as np
from tqdm import tqdm

from lipm_push_env.params import Params, ScenarioRanges, bounded
from lipm_push_env.outcomes import OUTCOMES
from lipm_push_env.scenarios import OBSTACLE_KINDS, SCENARIO_KEYS, Scenario

EVAL_SEED_BASE = 1_000_000
"""First evaluation seed; training seeds stay below it."""

DEFAULT_POLICIES = ("analytic", "residual", "no_arm")
"""The pure analytic controller, the residual RL policy on top of it, and walking with the arm held back."""

RESULTS_FILE = "episodes.jsonl"
TRAJECTORY_DIR = "trajectories"
UNASSIGNED_ID = -1

TRAJECTORY_SERIES = {
    "t_s": "time since the episode's start [s]; every other series is sampled at these times",
    "cog_x_m": "COG x in the stance ankle's frame (the paper's Sigma_s) [m]",
    "cog_v_m_s": "COG x velocity [m/s]",
    "base_x_m": "world x of the base (pelvis) [m]",
    "obstacle_x_m": "world x of the obstacle's rear face [m]",
    "push_force_est_n": "arm push force estimated by the reaction-force observer [N]",
    "push_force_true_n": "arm push force measured by the simulator's contact [N]",
    "hand_x_base_m": "arm tip x in the base frame (the paper's Sigma_b) [m]",
    "hand_z_base_m": "arm tip z in the base frame [m]",
    "zmp_x_m": "world x of the ZMP [m]",
    "support_min_m": "rear end of the soles in contact, world x [m]",
    "support_max_m": "front end of the soles in contact, world x [m]",
    "orbital_energy": "orbital energy per unit mass, E (eq. 13) before contact, E_f (eq. 24) after [J/kg]",
}
"""Time series a trajectory may hold, each a 1-D array as long as ``t_s``."""

TRAJECTORY_CONSTANTS = {
    "contact_time_s": "time of the first contact of the hand with the obstacle [s]",
    "cog_height_m": "z_b of the LIPM (eq. 10) [m]; with it the phase plane shows level sets of eq. 13",
    "arm_stiffness_n_m": "k seen at the COG after contact (eq. 21) [N/m]; with the two below, level sets of eq. 24",
    "robot_mass_kg": "the robot's total mass m [kg]",
    "contact_cog_x_m": "x_c, the COG in the stance ankle's frame at contact [m]",
}
"""Scalars a trajectory may hold (0-d arrays or plain floats)."""

_POLICY_NAME = re.compile(r"[A-Za-z0-9_.-]+")


def _validated_trajectory(trajectory: Mapping[str, Any] | None) -> dict[str, np.ndarray] | None:
    if trajectory is None:
        return None
    if not isinstance(trajectory, Mapping):
        raise ValueError(f"EpisodeResult.trajectory must be a mapping of arrays or None, got {type(trajectory).__name__}")
    unknown = sorted(set(trajectory) - set(TRAJECTORY_SERIES) - set(TRAJECTORY_CONSTANTS))
    if unknown:
        raise ValueError(
            f"EpisodeResult.trajectory has unknown key(s) {unknown}; the series are {list(TRAJECTORY_SERIES)} "
            f"and the constants {list(TRAJECTORY_CONSTANTS)}"
        )
    arrays = {key: np.asarray(value, dtype=float) for key, value in trajectory.items()}
    series = [key for key in arrays if key in TRAJECTORY_SERIES]
    if series and "t_s" not in arrays:
        raise ValueError(f"EpisodeResult.trajectory has series {series} but no t_s to time them")
    for key, value in arrays.items():
        if key in TRAJECTORY_CONSTANTS and value.ndim != 0:
            raise ValueError(f"EpisodeResult.trajectory[{key!r}] must be a scalar, got shape {value.shape}")
        if key in TRAJECTORY_SERIES and (value.ndim != 1 or len(value) != len(arrays["t_s"])):
            raise ValueError(
                f"EpisodeResult.trajectory[{key!r}] must be 1-D with len(t_s) = {len(arrays['t_s'])} samples, "
                f"got shape {value.shape}"
            )
    return arrays


def _measured(doc: str, **bounds: float) -> Any:
    """A field with no default, its bounds checked like :func:`~lipm_push_env.params.bounded`'s."""
    return dataclasses.field(metadata={**bounds, "doc": doc})


@dataclasses.dataclass(frozen=True)
class EpisodeResult(Params):
    """What one episode of one policy on one scenario gave; one row of the report's tables.

    The episode function fills every field without a default (:meth:`for_episode` copies the
    scenario's); the runner sets ``scenario_id`` and ``wall_time_s``. ``wall_time_s`` and
    ``trajectory`` take no part in equality: two runs of one episode are equal when everything
    the physics decided is.
    """

    policy: str
    seed: int = _measured("seed of env.reset", ge=0)
    obstacle_kind: str
    obstacle_mass_kg: float
    friction: float
    damping_n_s_m: float
    contact_phase: float
    outcome: str
    """One of :data:`~lipm_push_env.outcomes.OUTCOMES` (``info["outcome"]`` at the episode's end)."""
    is_success: bool
    """``info["is_success"]`` at the episode's end: what the stop-success rate counts."""
    episode_return: float = _measured("sum of the rewards")
    episode_steps: int = _measured("environment steps taken", ge=0)
    sim_time_s: float = _measured("simulated time at the end [s]", ge=0)
    final_gap_m: float = _measured("distance from the robot's front surface to the obstacle at the end, negative inside [m]")
    max_push_force_n: float = _measured("largest true arm push force during the episode [N]", ge=0)
    min_zmp_margin_m: float = _measured("smallest distance of the ZMP inside the support interval, negative outside [m]")
    scenario_id: int = bounded(UNASSIGNED_ID, ge=UNASSIGNED_ID, doc="index of the scenario in its set (set by the runner)")
    wall_time_s: float = dataclasses.field(default=0.0, compare=False, metadata={"ge": 0, "doc": "wall-clock time of the episode, set by the runner [s]"})
    trajectory: dict[str, np.ndarray] | None = dataclasses.field(default=None, compare=False, repr=False)
    """Time series for the example figures (keys: :data:`TRAJECTORY_SERIES`, :data:`TRAJECTORY_CONSTANTS`)."""

    def __post_init__(self) -> None:
        if not isinstance(self.policy, str) or not _POLICY_NAME.fullmatch(self.policy):
            raise ValueError(f"EpisodeResult.policy must be a name of letters, digits, '_', '.', '-', got {self.policy!r}")
        if self.outcome not in OUTCOMES:
            raise ValueError(f"EpisodeResult.outcome must be one of {OUTCOMES}, got {self.outcome!r}")
        if not isinstance(self.is_success, (bool, np.bool_)):
            raise ValueError(f"EpisodeResult.is_success must be a bool, got {self.is_success!r}")
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            # numpy scalars from the episode function become plain numbers, so results compare and serialise alike
            if f.type == "int" and isinstance(value, numbers.Integral) and not isinstance(value, bool):
                object.__setattr__(self, f.name, int(value))
            elif f.type == "float" and isinstance(value, numbers.Real) and not isinstance(value, bool):
                object.__setattr__(self, f.name, float(value))
        object.__setattr__(self, "is_success", bool(self.is_success))
        object.__setattr__(self, "trajectory", _validated_trajectory(self.trajectory))
        super().__post_init__()
        self.scenario  # noqa: B018 -- building it checks the scenario's fields by Scenario's rules

    @classmethod
    def for_episode(cls, policy: str, scenario: Scenario, seed: int, **measured: Any) -> EpisodeResult:
        """A result for ``policy`` on ``scenario`` reset with ``seed``; ``measured`` holds the other fields."""
        if not isinstance(scenario, Scenario):
            raise ValueError(f"scenario must be a Scenario, got {type(scenario).__name__}")
        return cls(policy=policy, seed=seed, **scenario.as_options(), **measured)

    @property
    def scenario(self) -> Scenario:
        """The scenario the episode ran on."""
        return Scenario(**{key: getattr(self, key) for key in SCENARIO_KEYS})

    def to_record(self) -> dict[str, Any]:
        """The scalar fields as a JSON-ready dict (the trajectory is stored apart)."""
        return {f.name: getattr(self, f.name) for f in dataclasses.fields(self) if f.name != "trajectory"}

    @classmethod
    def from_record(cls, record: Mapping[str, Any], trajectory: Mapping[str, Any] | None = None) -> EpisodeResult:
        """The inverse of :meth:`to_record`."""
        return cls(**record, trajectory=trajectory)


RECORD_FIELDS = tuple(f.name for f in dataclasses.fields(EpisodeResult) if f.name != "trajectory")
"""The columns of the per-episode tables, in order."""


# ---------------------------------------------------------------- scenario set


def _latin_hypercube(rng: np.random.Generator, n: int, low: float, high: float) -> np.ndarray:
    """n values in [low, high], one in each of n equal strata, in random order."""
    strata = rng.permutation(n)
    return low + (high - low) * (strata + rng.uniform(size=n)) / n


def make_scenario_set(ranges: ScenarioRanges, n: int, seed: int) -> list[Scenario]:
    """A fixed evaluation set of ``n`` scenarios, stratified and deterministic for ``seed``.

    Every kind of positive weight in ``ranges`` gets ``n / kinds`` scenarios (the first kinds one
    more when it does not divide; the weights only choose which kinds, the set covers them
    evenly). Within a kind, mass, friction, damping and contact phase are each a Latin hypercube:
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
        columns = [
            _latin_hypercube(rng, count, *r)
            for r in (ranges.mass_range_kg, ranges.friction_range, ranges.damping_range_n_s_m, ranges.contact_phase_range)
        ]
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

    def load(self) -> list[EpisodeResult]:
        results = []
        for number, line in enumerate(self._complete_lines(), start=1):
            try:
                record = json.loads(line)
            except json.JSONDecodeError as error:
                raise ValueError(f"{self.path}:{number} is not a JSON record ({error}); start again with resume=False") from None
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


def _check_belongs(result: EpisodeResult, scenarios: Sequence[Scenario], seed_base: int, path: Path) -> None:
    sid = result.scenario_id
    if not 0 <= sid < len(scenarios) or result.scenario != scenarios[sid] or result.seed != seed_base + sid:
        raise ValueError(
            f"{path} holds episode {sid} ({result.scenario}, seed {result.seed}) that is not in this scenario set: "
            "use another out_dir or resume=False"
        )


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
) -> list[EpisodeResult]:
    """Every policy on every scenario, each finished episode stored at once; the results in set order.

    ``episode_fn`` follows the module's contract. Scenario ``i`` runs with seed ``seed_base + i``
    for every policy; the first ``n_examples`` scenarios (one per kind for a set from
    :func:`make_scenario_set` and ``n_examples`` = 3) record trajectories. ``workers > 1`` runs
    episodes in that many spawned processes. With ``resume``, episodes already stored in
    ``out_dir`` are kept and not run again; without it the folder's results are deleted first.
    Returns the results of ``policies`` on ``scenarios``, ordered by scenario, then policy.
    """
    policies = list(policies)
    if not policies or len(set(policies)) != len(policies):
        raise ValueError(f"policies must be a non-empty list of distinct names, got {policies!r}")
    for policy in policies:
        if not isinstance(policy, str) or not _POLICY_NAME.fullmatch(policy):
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


# ---------------------------------------------------------------- statistics


def wilson_interval(successes: int, n: int, confidence: float = 0.95) -> tuple[float, float]:
    """Wilson score interval of a binomial proportion ``successes / n``.

    The set of p for which the observed rate lies within z standard errors ``sqrt(p (1-p) / n)``
    of p, z the two-sided normal quantile of ``confidence``; unlike the normal approximation it
    stays inside [0, 1] and is not empty at 0/n or n/n.
    """
    for name, value in (("successes", successes), ("n", n)):
        if isinstance(value, bool) or not isinstance(value, numbers.Integral):
            raise ValueError(f"{name} must be an integer, got {value!r}")
    if n < 1 or not 0 <= successes <= n:
        raise ValueError(f"need n >= 1 and 0 <= successes <= n, got successes={successes!r}, n={n!r}")
    if not 0 < confidence < 1:
        raise ValueError(f"confidence must be in (0, 1), got {confidence!r}")
    z = statistics.NormalDist().inv_cdf(0.5 + confidence / 2)
    p = successes / n
    denominator = 1 + z * z / n
    centre = (p + z * z / (2 * n)) / denominator
    half = z / denominator * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
    # The interval always holds p (its bounds are exactly 0 and 1 at 0/n and n/n), which rounding
    # can break by an ulp: 300/300 gave an upper bound of 1 - 1e-16.
    return max(0.0, min(centre - half, p)), min(1.0, max(centre + half, p))


@dataclasses.dataclass(frozen=True)
class Rate:
    """Successes out of n, with the 95 % Wilson interval."""

    successes: int
    n: int

    @property
    def rate(self) -> float:
        return self.successes / self.n

    @property
    def interval(self) -> tuple[float, float]:
        return wilson_interval(self.successes, self.n)

    def __str__(self) -> str:
        low, high = self.interval
        return f"{self.rate:.1%} [{low:.1%}, {high:.1%}] ({self.successes}/{self.n})"


def _rate(results: Iterable[EpisodeResult]) -> Rate | None:
    flags = [r.is_success for r in results]
    return Rate(sum(flags), len(flags)) if flags else None


def policies_of(results: Iterable[EpisodeResult]) -> list[str]:
    """The policies in ``results``, in order of first appearance."""
    return list(dict.fromkeys(r.policy for r in results))


def success_rates(results: Sequence[EpisodeResult]) -> dict[str, Rate]:
    """Each policy's stop-success rate over all its episodes."""
    return {p: _rate(r for r in results if r.policy == p) for p in policies_of(results)}


@dataclasses.dataclass(frozen=True)
class Binning:
    """Equal-width bins over mass, friction and contact phase for the breakdowns and heatmaps.

    Values beyond the end edges (a pinned scenario outside the set's ranges) count in the end bins.
    """

    mass_edges_kg: tuple[float, ...]
    friction_edges: tuple[float, ...]
    phase_edges: tuple[float, ...]

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            edges = getattr(self, f.name)
            if len(edges) < 2 or any(not b > a for a, b in zip(edges, edges[1:])):
                raise ValueError(f"Binning.{f.name} must be at least two increasing edges, got {edges!r}")

    @classmethod
    def from_ranges(cls, ranges: ScenarioRanges, bins: int = 3) -> Binning:
        """``bins`` bins over each range of ``ranges``."""
        return cls(*(_edges(*r, bins) for r in (ranges.mass_range_kg, ranges.friction_range, ranges.contact_phase_range)))

    @classmethod
    def from_results(cls, results: Sequence[EpisodeResult], bins: int = 3) -> Binning:
        """``bins`` bins from the smallest to the largest value in ``results`` (phase always over [0, 1])."""
        if not results:
            raise ValueError("results must not be empty")
        spans = [(min(getattr(r, key) for r in results), max(getattr(r, key) for r in results)) for key in ("obstacle_mass_kg", "friction")]
        return cls(*(_edges(*span, bins) for span in spans), _edges(0.0, 1.0, bins))


def _edges(low: float, high: float, bins: int) -> tuple[float, ...]:
    if isinstance(bins, bool) or not isinstance(bins, int) or bins < 1:
        raise ValueError(f"bins must be an integer >= 1, got {bins!r}")
    if high <= low:
        high = low + 1e-9 * max(1.0, abs(low))
    return tuple(float(e) for e in np.linspace(low, high, bins + 1))


DIMENSIONS = {
    "kind": ("obstacle kind", None, None),
    "mass": ("obstacle mass", "obstacle_mass_kg", "mass_edges_kg"),
    "friction": ("friction", "friction", "friction_edges"),
    "phase": ("contact phase", "contact_phase", "phase_edges"),
}
"""The breakdowns: dimension -> (title, result field, Binning field); the kind needs no bins."""

_UNITS = {"mass": " kg", "friction": "", "phase": ""}


def strata(dimension: str, binning: Binning | None = None) -> list[str]:
    """The labels of ``dimension``'s strata, in order (the kind needs no ``binning``)."""
    if dimension == "kind":
        return list(OBSTACLE_KINDS)
    if dimension not in DIMENSIONS:
        raise ValueError(f"dimension must be one of {list(DIMENSIONS)}, got {dimension!r}")
    if binning is None:
        raise ValueError(f"the {dimension} breakdown needs a Binning")
    edges = getattr(binning, DIMENSIONS[dimension][2])
    return [f"{a:.3g}-{b:.3g}{_UNITS[dimension]}" for a, b in zip(edges, edges[1:])]


def stratum_index(result: EpisodeResult, dimension: str, binning: Binning | None = None) -> int:
    """Which of :func:`strata` the episode falls in."""
    if dimension == "kind":
        return OBSTACLE_KINDS.index(result.obstacle_kind)
    _, key, edges_name = DIMENSIONS[dimension]
    edges = getattr(binning, edges_name)
    return int(np.clip(np.searchsorted(edges, getattr(result, key), side="right") - 1, 0, len(edges) - 2))


def breakdown(
    results: Sequence[EpisodeResult], dimension: str, binning: Binning | None = None
) -> dict[str, dict[str, Rate | None]]:
    """policy -> stratum label -> success rate there (None where the policy has no episode)."""
    labels = strata(dimension, binning)
    table = {}
    for policy in policies_of(results):
        mine = [r for r in results if r.policy == policy]
        table[policy] = {
            label: _rate(r for r in mine if stratum_index(r, dimension, binning) == i) for i, label in enumerate(labels)
        }
    return table


def heatmap_counts(
    results: Sequence[EpisodeResult], policy: str, rows: str, columns: str, binning: Binning
) -> tuple[np.ndarray, np.ndarray]:
    """(successes, episodes) of ``policy`` per (row stratum, column stratum), as two integer arrays."""
    shape = (len(strata(rows, binning)), len(strata(columns, binning)))
    successes, episodes = np.zeros(shape, dtype=int), np.zeros(shape, dtype=int)
    for r in results:
        if r.policy == policy:
            cell = stratum_index(r, rows, binning), stratum_index(r, columns, binning)
            episodes[cell] += 1
            successes[cell] += r.is_success
    return successes, episodes


def outcome_counts(results: Sequence[EpisodeResult]) -> dict[str, dict[str, int]]:
    """policy -> outcome -> number of episodes, every outcome listed."""
    return {
        policy: {outcome: Counter(r.outcome for r in results if r.policy == policy)[outcome] for outcome in OUTCOMES}
        for policy in policies_of(results)
    }


@dataclasses.dataclass(frozen=True)
class Verdict:
    """The project's target for ``candidate`` against ``baseline``: higher success rate with disjoint
    95 % intervals, and no obstacle kind where the candidate's rate is lower."""

    candidate: str
    baseline: str
    candidate_rate: Rate
    baseline_rate: Rate
    by_kind: dict[str, tuple[Rate, Rate]]
    """kind -> (candidate's rate, baseline's rate), for the kinds both policies met."""

    @property
    def higher(self) -> bool:
        return self.candidate_rate.rate > self.baseline_rate.rate

    @property
    def overlap(self) -> bool:
        """Whether the two 95 % intervals share any value."""
        (c_low, c_high), (b_low, b_high) = self.candidate_rate.interval, self.baseline_rate.interval
        return c_low <= b_high and b_low <= c_high

    @property
    def above(self) -> bool:
        """Whether the candidate's interval lies wholly above the baseline's."""
        return self.candidate_rate.interval[0] > self.baseline_rate.interval[1]

    @property
    def worse_kinds(self) -> list[str]:
        return [kind for kind, (mine, theirs) in self.by_kind.items() if mine.rate < theirs.rate]

    @property
    def met(self) -> bool:
        return self.higher and self.above and not self.worse_kinds


def verdict(results: Sequence[EpisodeResult], candidate: str = "residual", baseline: str = "analytic") -> Verdict | None:
    """The target's verdict, or None when either policy has no episode in ``results``."""
    rates = success_rates(results)
    if candidate not in rates or baseline not in rates:
        return None
    kinds = breakdown(results, "kind")
    by_kind = {
        kind: (kinds[candidate][kind], kinds[baseline][kind])
        for kind in OBSTACLE_KINDS
        if kinds[candidate][kind] is not None and kinds[baseline][kind] is not None
    }
    return Verdict(candidate, baseline, rates[candidate], rates[baseline], by_kind)


# ---------------------------------------------------------------- command line


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of an evaluation command (``lipm-push eval`` once the environment exists)."""
    defaults = ScenarioRanges()
    parser.add_argument("--out-dir", default="runs/eval", help="folder for episodes.jsonl, trajectories and the report")
    parser.add_argument("--episodes", type=int, default=120, help="scenarios in the set; each policy runs every one")
    parser.add_argument("--seed", type=int, default=0, help="seed of the scenario set (episode seeds start at %d)" % EVAL_SEED_BASE)
    parser.add_argument("--policies", nargs="+", default=list(DEFAULT_POLICIES), help="policy names for the episode function")
    parser.add_argument("--workers", type=int, default=os.cpu_count() or 1, help="parallel episode processes")
    parser.add_argument("--examples", type=int, default=3, help="scenarios whose trajectories are recorded and plotted")
    parser.add_argument("--bins", type=int, default=3, help="bins per range in the breakdowns and heatmaps")
    parser.add_argument("--kinds", nargs="+", choices=OBSTACLE_KINDS, default=list(OBSTACLE_KINDS), help="obstacle kinds in the set")
    parser.add_argument("--mass-kg", nargs=2, type=float, default=defaults.mass_range_kg, metavar=("LOW", "HIGH"))
    parser.add_argument("--friction", nargs=2, type=float, default=defaults.friction_range, metavar=("LOW", "HIGH"))
    parser.add_argument("--damping-n-s-m", nargs=2, type=float, default=defaults.damping_range_n_s_m, metavar=("LOW", "HIGH"))
    parser.add_argument("--contact-phase", nargs=2, type=float, default=defaults.contact_phase_range, metavar=("LOW", "HIGH"))
    parser.add_argument("--no-resume", action="store_true", help="delete stored episodes in --out-dir and start again")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")


def ranges_from_args(args: argparse.Namespace) -> ScenarioRanges:
    """The :class:`ScenarioRanges` that :func:`add_arguments`' options describe."""
    return ScenarioRanges(
        **{f"{kind}_weight": float(kind in args.kinds) for kind in OBSTACLE_KINDS},
        mass_range_kg=tuple(args.mass_kg),
        friction_range=tuple(args.friction),
        damping_range_n_s_m=tuple(args.damping_n_s_m),
        contact_phase_range=tuple(args.contact_phase),
    )


def run(args: argparse.Namespace, episode_fn: Callable[[str, Scenario, int, bool], EpisodeResult]) -> int:
    """Run the evaluation :func:`add_arguments` describes with ``episode_fn`` and write its report."""
    # report builds on this module's statistics, so it is imported here rather than at the top
    from lipm_push_env.report import write_report

    ranges = ranges_from_args(args)
    results = run_evaluation(
        episode_fn,
        args.policies,
        make_scenario_set(ranges, args.episodes, args.seed),
        args.out_dir,
        workers=args.workers,
        resume=not args.no_resume,
        progress=not args.no_progress,
        n_examples=args.examples,
    )
    paths = write_report(results, args.out_dir, binning=Binning.from_ranges(ranges, args.bins))
    for policy, rate in success_rates(results).items():
        print(f"{policy:>12}: stop-success {rate}")
    print(f"report: {paths.html}")
    return 0
