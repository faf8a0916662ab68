"""The evaluation's statistics: Wilson intervals, success rates, breakdowns, heatmap and outcome counts, the verdict.

:func:`wilson_interval` and :class:`Rate` work on counts; the other functions count the
:class:`~lipm_push_env.experiments.results.EpisodeResult` list of an evaluation (what
:func:`lipm_push_env.experiments.evaluation.run_evaluation` returns or
:func:`~lipm_push_env.experiments.evaluation.load_results` reads back).
"""

from __future__ import annotations

import dataclasses
import math
import numbers
import statistics
from collections import Counter
from collections.abc import Iterable, Sequence

import numpy as np

from lipm_push_env.envs.outcomes import OUTCOMES
from lipm_push_env.envs.scenarios import OBSTACLE_KINDS, ScenarioRanges
from lipm_push_env.experiments.results import EpisodeResult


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


def _rate(results: Iterable[EpisodeResult], flag: str = "is_success") -> Rate | None:
    flags = [getattr(r, flag) for r in results]
    return Rate(sum(flags), len(flags)) if flags else None


def policies_of(results: Iterable[EpisodeResult]) -> list[str]:
    """The policies in ``results``, in order of first appearance."""
    return list(dict.fromkeys(r.policy for r in results))


def success_rates(results: Sequence[EpisodeResult]) -> dict[str, Rate]:
    """Each policy's success rate over all its episodes."""
    return {p: _rate(r for r in results if r.policy == p) for p in policies_of(results)}


def safety_rates(results: Sequence[EpisodeResult]) -> dict[str, Rate]:
    """Each policy's rate of safe episodes (no collision, no fall) over all its episodes."""
    return {p: _rate((r for r in results if r.policy == p), "is_safe") for p in policies_of(results)}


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


def kinds_of(results: Sequence[EpisodeResult]) -> list[str]:
    """The obstacle kinds the episodes met, in :data:`~lipm_push_env.envs.scenarios.OBSTACLE_KINDS` order."""
    met = {r.obstacle_kind for r in results}
    return [kind for kind in OBSTACLE_KINDS if kind in met]


def strata(dimension: str, binning: Binning | None = None, results: Sequence[EpisodeResult] | None = None) -> list[str]:
    """The labels of ``dimension``'s strata, in order (the kind needs no ``binning``; given
    ``results``, its strata are the kinds they met, :func:`kinds_of`)."""
    if dimension == "kind":
        return list(OBSTACLE_KINDS) if results is None else kinds_of(results)
    if dimension not in DIMENSIONS:
        raise ValueError(f"dimension must be one of {list(DIMENSIONS)}, got {dimension!r}")
    if binning is None:
        raise ValueError(f"the {dimension} breakdown needs a Binning")
    edges = getattr(binning, DIMENSIONS[dimension][2])
    return [f"{a:.3g}-{b:.3g}{_UNITS[dimension]}" for a, b in zip(edges, edges[1:])]


def stratum_index(result: EpisodeResult, dimension: str, binning: Binning | None = None, labels: Sequence[str] | None = None) -> int:
    """Which of :func:`strata` the episode falls in (of the kind's ``labels`` where given)."""
    if dimension == "kind":
        return (OBSTACLE_KINDS if labels is None else list(labels)).index(result.obstacle_kind)
    _, key, edges_name = DIMENSIONS[dimension]
    edges = getattr(binning, edges_name)
    return int(np.clip(np.searchsorted(edges, getattr(result, key), side="right") - 1, 0, len(edges) - 2))


def breakdown(
    results: Sequence[EpisodeResult], dimension: str, binning: Binning | None = None
) -> dict[str, dict[str, Rate | None]]:
    """policy -> stratum label -> success rate there (None where the policy has no episode); the
    kinds are those the episodes met."""
    labels = strata(dimension, binning, results)
    table = {}
    for policy in policies_of(results):
        mine = [r for r in results if r.policy == policy]
        table[policy] = {
            label: _rate(r for r in mine if stratum_index(r, dimension, binning, labels) == i) for i, label in enumerate(labels)
        }
    return table


def heatmap_counts(
    results: Sequence[EpisodeResult], policy: str, rows: str, columns: str, binning: Binning
) -> tuple[np.ndarray, np.ndarray]:
    """(successes, episodes) of ``policy`` per (row stratum, column stratum), as two integer arrays."""
    row_labels, column_labels = strata(rows, binning, results), strata(columns, binning, results)
    shape = (len(row_labels), len(column_labels))
    successes, episodes = np.zeros(shape, dtype=int), np.zeros(shape, dtype=int)
    for r in results:
        if r.policy == policy:
            cell = stratum_index(r, rows, binning, row_labels), stratum_index(r, columns, binning, column_labels)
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
        for kind in kinds[candidate]
        if kinds[candidate][kind] is not None and kinds[baseline][kind] is not None
    }
    return Verdict(candidate, baseline, rates[candidate], rates[baseline], by_kind)


def sign_test_p(wins: int, losses: int) -> float:
    """Exact two-sided binomial sign test of ``wins`` against ``losses``: the p-value of a paired
    comparison's discordant pairs (scenarios one policy solves and the other does not) under
    "neither is better"; 1 with no discordant pair."""
    if min(wins, losses) < 0:
        raise ValueError(f"wins and losses must be >= 0, got {wins!r} and {losses!r}")
    n = wins + losses
    tail = sum(math.comb(n, i) for i in range(min(wins, losses) + 1)) / 2**n
    return min(1.0, 2.0 * tail)
