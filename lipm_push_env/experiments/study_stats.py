"""The study's statistics: intervals over seeds, rliable's score matrices and estimates, the shipped seed.

Pure functions of the runs' ``done.json`` records (see :mod:`lipm_push_env.experiments.study`), shared by the
study's summary and its report.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from lipm_push_env.envs.scenarios import OBSTACLE_KINDS


def interval_over_seeds(values: Sequence[float], confidence: float = 0.95) -> tuple[float, float, float]:
    """(mean, low, high): the mean of per-seed rates in [0, 1] with its Student-t interval, clipped to [0, 1].

    One seed has no spread to estimate: its interval is the whole range, (value, 0, 1), not the value
    itself, which would read as a certainty.
    """
    from scipy import stats

    x = np.asarray(values, dtype=float)
    mean = float(x.mean())
    if x.size < 2:
        return mean, 0.0, 1.0
    half = float(stats.t.ppf(0.5 + confidence / 2, x.size - 1) * x.std(ddof=1) / math.sqrt(x.size))
    return mean, max(0.0, mean - half), min(1.0, mean + half)


def score_matrices(runs: Sequence[Mapping[str, Any]], baselines: Mapping[str, Mapping[str, Any]]) -> dict[str, np.ndarray]:
    """rliable's score matrices: (runs, tasks) of success rates, the tasks the obstacle kinds.

    A learned method has one row per seed; a baseline, deterministic and untrained, one row.
    """
    kinds = [k for k in OBSTACLE_KINDS if all(k in r["final"]["success_by_kind"] for r in runs)]
    matrices = {}
    for method in dict.fromkeys(r["method"] for r in runs):
        rows = [[r["final"]["success_by_kind"][k] for k in kinds] for r in runs if r["method"] == method]
        matrices[method] = np.array(rows)
    for name, rates in baselines.items():
        matrices[name] = np.array([[rates["success_by_kind"][k] for k in kinds]])
    return matrices


def rliable_statistics(matrices: Mapping[str, np.ndarray], reps: int = 2000, seed: int = 0) -> dict[str, Any]:
    """IQM and mean with stratified-bootstrap 95% intervals per method, and the probability of
    improvement of ``residual`` over every other (with its interval), via rliable."""
    try:
        from rliable import library as rly
        from rliable import metrics
    except ImportError as error:
        raise SystemExit('lipm-push study needs rliable for its statistics: pip install "lipm-push-env[study]"') from error

    np.random.seed(seed)  # rliable's bootstrap draws from numpy's global generator
    aggregate = lambda scores: np.array([metrics.aggregate_iqm(scores), metrics.aggregate_mean(scores)])  # noqa: E731
    points, intervals = rly.get_interval_estimates(dict(matrices), aggregate, reps=reps)
    result = {
        "iqm": {m: {"value": float(points[m][0]), "ci": [float(intervals[m][0, 0]), float(intervals[m][1, 0])]} for m in matrices},
        "mean": {m: {"value": float(points[m][1]), "ci": [float(intervals[m][0, 1]), float(intervals[m][1, 1])]} for m in matrices},
        "probability_of_improvement": {},
        "reps": reps,
        "tasks": "obstacle kinds",
    }
    if "residual" in matrices:
        result["probability_of_improvement"] = probability_of_improvement(matrices, "residual", reps, seed=None)
    return result


def probability_of_improvement(
    matrices: Mapping[str, np.ndarray], method: str, reps: int = 2000, seed: int | None = 0
) -> dict[str, Any]:
    """rliable's probability that ``method`` scores above each other method of ``matrices`` on a
    task drawn at random (ties count half), with its stratified-bootstrap 95% interval: {other: {value, ci}}.
    ``seed`` seeds numpy's global generator, which rliable draws from; None: as it stands."""
    from rliable import library as rly
    from rliable import metrics

    if seed is not None:
        np.random.seed(seed)
    pairs = {f"{method},{other}": (matrices[method], matrices[other]) for other in matrices if other != method}
    points, intervals = rly.get_interval_estimates(pairs, metrics.probability_of_improvement, reps=reps)
    return {
        pair.split(",", 1)[1]: {"value": float(np.ravel(points[pair])[0]), "ci": [float(v) for v in np.ravel(intervals[pair])[:2]]}
        for pair in pairs
    }


def median_seed(runs: Sequence[Mapping[str, Any]], method: str = "residual") -> Mapping[str, Any]:
    """The run of ``method`` whose last validation score is the median of its seeds' (the lower
    middle one for an even count): the policy to ship, not the best."""
    mine = sorted((r for r in runs if r["method"] == method), key=lambda r: (r["curve"][-1]["success"], r["seed"]))
    if not mine:
        raise ValueError(f"no run of {method}")
    return mine[(len(mine) - 1) // 2]
