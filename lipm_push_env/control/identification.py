"""What the hand pushes against, identified online from the push since contact, and whether to give way.

After contact the robot senses two things: the push ``f`` its joints estimate (tared at contact:
the offset is gone, the white noise of std ``sigma`` is not) and, from its own kinematics, its
hand's travel ``d`` past the point of touch and speed ``v``. Each obstacle of the task
(:class:`~lipm_push_env.core.params.ObstacleParams`) resists a push by one mechanism:

===========  ====================================  =====================================
obstacle     resistance while the hand moves it    what the history shows
===========  ====================================  =====================================
wall         (it does not move)                    ``d ~ 0``, ``v ~ 0``, ``f`` grows
board        ``k d`` (+ a little ``c v``)          ``f`` grows with the travel
viscous box  ``c v``                               ``f`` follows the speed
sliding box  ``F0 = mu m g`` while ``v > 0``       ``f`` stays put while ``d`` grows
===========  ====================================  =====================================

so every one is a case of the linear model ``f = k d + c v + F0``.

**Identification** (:func:`identify` on a whole history, :class:`ObstacleIdentifier` one sample at a
time). Until the hand has travelled ``onset_travel_m`` past the touch the obstacle has
not moved: a wall and a box not yet broken away look alike and no mechanism of motion explains
the force, so those samples feed only the running averages of force and speed. From the first
sample beyond it on, every sample enters four least-squares fits of ``f`` on ``(d, v, 1)``
(:data:`MODELS`):

- ``"spring"``: ``f = k d`` (a board),
- ``"damper"``: ``f = c v`` (a viscous box),
- ``"coulomb"``: ``f = F0`` (a sliding box, moving forward),
- ``"full"``: ``f = k d + c v + F0``.

Each keeps its residual sum of squares and ``(X^T X)^-1``, which times ``sigma^2`` is its
coefficients' covariance. A model whose regressors are (nearly) proportional over the samples,
such as ``v`` and ``1`` while the hand moves at a steady speed, cannot separate its coefficients
and is left out (its column-scaled design has singular values in a ratio below ``rcond``); so are
all four while fewer than ``min_samples`` samples are in.

The fits take ``d`` and ``v`` as exact: their noise must be small against their variation over the
samples. Noise on ``v`` comparable to the speed's variation attenuates ``c`` and lets ``k d``
stand in for the lost part (errors in variables), which the confidence bounds do not cover. A
board's plate also has inertia, ``m a``, which no model holds: it shows as a larger residual,
which the rule turns into wider bounds.

**Decision** (:func:`decide`, :meth:`ObstacleIdentifier.decision`): give way, hold or wait, by a
rule argued in :func:`decide`'s docstring.
"""

from __future__ import annotations

import dataclasses
import math
from typing import NamedTuple

import numpy as np

from lipm_push_env.core.params import Params, bounded

GIVE_WAY = "give_way"
"""The obstacle gives way under a push well below f_max: walk on, pushing it."""
HOLD = "hold"
"""Walking on is not required: stop (the obstacle holds, or walking on would need a push above
the reserve)."""
UNDECIDED = "undecided"
"""Not enough evidence for either yet: wait for more samples."""
ACTIONS = (GIVE_WAY, HOLD, UNDECIDED)

UNKNOWN = "unknown"
WALL = "wall"
BOARD = "board"
VISCOUS = "viscous"
SLIDING = "sliding"
KINDS = (UNKNOWN, WALL, BOARD, VISCOUS, SLIDING)
"""What the history looks like: no evidence yet; no travel under a clear push; or the mechanism
that carries most of the best model's force (:attr:`ModelFit.kind`)."""

MODELS = (("spring", (0,)), ("damper", (1,)), ("coulomb", (2,)), ("full", (0, 1, 2)))
"""Each model's name and the regressors it fits ``f`` with (columns of ``(d, v, 1)``)."""
_TERM_KINDS = (BOARD, VISCOUS, SLIDING)
"""The obstacle whose mechanism each regressor (``d``, ``v``, ``1``) stands for."""


@dataclasses.dataclass(frozen=True)
class IdentificationParams(Params):
    """Thresholds of the identification and of the give-way rule (:func:`decide`)."""

    onset_travel_m: float = bounded(0.002, gt=0, doc="hand travel past the touch beyond which the obstacle counts as moving; the fits take the samples from the first one beyond it [m]")
    min_samples: int = bounded(10, ge=4, doc="fewest samples since contact for any decision, and since the onset of travel for a fit (dimensionless)")
    average_samples: float = bounded(5.0, ge=1, doc="horizon of the running averages of force and speed: each new sample weighs 1/average_samples (dimensionless)")
    rcond: float = bounded(1e-3, gt=0, lt=1, doc="smallest ratio of the singular values of a model's column-scaled design for its coefficients to count as identifiable (dimensionless)")
    give_way_fraction: float = bounded(0.8, gt=0, le=1, doc="an obstacle must be walked on where the push it needs is at most this fraction of f_max (outcomes.requirement's) (dimensionless)")
    spring_travel_m: float = bounded(0.05, ge=0, doc="travel ahead over which the push a walk-on needs counts a spring's rise, k times it: a spring of give_way_fraction * f_max / spring_travel_m (240 N/m) or stiffer alone needs the whole reserve [m]")
    min_travel_m: float = bounded(0.01, ge=0, doc="hand travel past the touch before a give way [m]")
    moving_speed_m_s: float = bounded(0.02, gt=0, doc="averaged hand speed above which the obstacle still gives way; below it the hand has settled [m/s]")
    confidence_z: float = bounded(4.0, gt=0, doc="half-width of the confidence bounds on a push, in standard errors (dimensionless)")
    evidence_margin: float = bounded(10.0, ge=0, doc="models whose score (RSS / s^2 + coefficients * ln n) is within this of the best one's stay plausible and must agree (dimensionless)")

    @property
    def average_gain(self) -> float:
        """The weight of a new sample in the running averages (dimensionless)."""
        return 1.0 / self.average_samples

    def average_std(self, noise_std: float) -> float:
        """Standard deviation of the running average of white noise of std ``noise_std``: its
        stationary value, ``noise_std * sqrt(a / (2 - a))`` for the gain ``a``."""
        a = self.average_gain
        return noise_std * math.sqrt(a / (2.0 - a))


class ModelFit(NamedTuple):
    """One least-squares fit of the push on ``(d, v, 1)``; coefficients outside the model are 0."""

    name: str
    """One of the names of :data:`MODELS`."""
    k_n_per_m: float
    c_n_s_per_m: float
    f0_n: float
    rss_n2: float
    """Residual sum of squares [N^2]."""
    samples: int
    columns: tuple[int, ...]
    """The regressors it fits with (0: ``d``, 1: ``v``, 2: ``1``)."""
    inverse: tuple[tuple[float, ...], ...]
    """``(X^T X)^-1`` over its columns, in their order: times ``sigma^2`` the covariance of its
    coefficients [their units squared per N^2]."""
    kind: str
    """The obstacle whose mechanism carries most of the fitted force: the largest of
    ``|k| rms(d)``, ``|c| rms(v)`` and ``|F0|`` over the samples."""

    @property
    def coefficients(self) -> tuple[float, float, float]:
        """``(k [N/m], c [N s/m], F0 [N])``."""
        return (self.k_n_per_m, self.c_n_s_per_m, self.f0_n)

    def push_variance_factor(self, weights: tuple[float, float, float]) -> float:
        """``w^T (X^T X)^-1 w`` over the model's columns, for weights ``w`` on ``(k, c, F0)``:
        times ``sigma^2`` the variance of ``w . (k, c, F0)``."""
        w = [weights[i] for i in self.columns]
        return sum(x * sum(a * y for a, y in zip(row, w)) for x, row in zip(w, self.inverse))

    @property
    def dof(self) -> int:
        """Degrees of freedom of the residual: samples less coefficients."""
        return self.samples - len(self.columns)


class Identification(NamedTuple):
    """What the history since contact shows: its averages and the identifiable fits."""

    samples: int
    """Samples since contact."""
    fit_samples: int
    """Samples since the onset of travel, those of the fits; 0 while the obstacle has not moved."""
    travel_m: float
    """The hand's travel past the touch at the last sample [m]."""
    force_n: float
    """Running average of the push [N] (nan before the first sample)."""
    speed_m_s: float
    """Running average of the hand's speed [m/s] (nan before the first sample)."""
    models: tuple[ModelFit, ...]
    """The identifiable fits, in the order of :data:`MODELS`; none while ``fit_samples`` is below
    ``min_samples``."""


class Decision(NamedTuple):
    """What :func:`decide` concludes, and why."""

    action: str
    """One of :data:`ACTIONS`."""
    kind: str
    """One of :data:`KINDS`."""
    reason: str
    """The rule's step and the numbers it compared, for logs."""
    model: str
    """The best-explaining model's name ("" where no fit is used)."""
    push_n: float
    """The push a walk-on needs by the best model, ``F0 + c v_nom + k (d + spring_travel_m)`` [N];
    where nothing moved, the averaged push (a lower bound on any break-away force); nan where
    neither is known."""
    push_low_n: float
    """Lower confidence bound on that push, the lowest over the plausible models [N]."""
    push_high_n: float
    """Upper confidence bound on that push, the highest over the plausible models [N]."""
    speed_limit_m_s: float
    """The highest walk-on speed at which the best model's push stays within
    ``give_way_fraction * f_max`` (inf where the push does not grow with speed, 0 where no speed
    keeps it; nan without a fit) [m/s]."""


def _model_fit(name: str, columns: tuple[int, ...], theta, rss: float, samples: int, inverse,
               rms_regressors: tuple[float, float, float]) -> ModelFit:
    """A :class:`ModelFit` from a fit's coefficients, residual and ``(X^T X)^-1`` on its columns."""
    coefficients = [0.0, 0.0, 0.0]
    for i, value in zip(columns, theta):
        coefficients[i] = float(value)
    carried = [abs(x) * r for x, r in zip(coefficients, rms_regressors)]
    kind = _TERM_KINDS[carried.index(max(carried))]
    k, c, f0 = coefficients
    inverse = tuple(tuple(float(x) for x in row) for row in inverse)
    return ModelFit(name, k, c, f0, max(float(rss), 0.0), samples, columns, inverse, kind)


def _finite(name: str, value: float) -> float:
    value = float(value)
    if not math.isfinite(value):
        raise ValueError(f"{name} must be finite, got {value!r}")
    return value


def identify(force_n, travel_m, speed_m_s, params: IdentificationParams | None = None) -> Identification:
    """Fit the models to a whole history since contact: the batch form of :class:`ObstacleIdentifier`.

    Args:
        force_n: the push estimate at each sample, tared (offset removed) [N].
        travel_m: the hand's travel past the point of touch at each sample [m].
        speed_m_s: the hand's forward speed at each sample [m/s].
        params: the thresholds; None: the defaults.

    Each model is solved by ``numpy.linalg.lstsq`` on the samples from the onset of travel; its
    ``(X^T X)^-1`` and the identifiability test come from the singular values of its design with
    each column scaled to unit norm. Raises ValueError for arrays that are not one-dimensional,
    differ in length or hold a NaN or an infinity.
    """
    params = params or IdentificationParams()
    arrays = [np.asarray(x, dtype=float) for x in (force_n, travel_m, speed_m_s)]
    for name, x in zip(("force_n", "travel_m", "speed_m_s"), arrays):
        if x.ndim != 1 or x.shape != arrays[0].shape:
            raise ValueError(f"{name} must be one-dimensional and as long as force_n {arrays[0].shape}, got shape {x.shape}")
        if not np.all(np.isfinite(x)):
            raise ValueError(f"{name} must be finite, got {x[~np.isfinite(x)][0]!r} at sample {int(np.argmin(np.isfinite(x)))}")
    f, d, v = arrays
    n = f.size
    # The running average e_i = e_(i-1) + a (x_i - e_(i-1)) from e_0 = x_0, in closed form.
    a = params.average_gain
    weights = a * (1.0 - a) ** np.arange(n - 1, -1, -1.0)
    weights[:1] = (1.0 - a) ** (n - 1)
    force_avg, speed_avg = (float(weights @ x) if n else math.nan for x in (f, v))
    moved = np.flatnonzero(d > params.onset_travel_m)
    start = int(moved[0]) if moved.size else n
    design = np.column_stack([d[start:], v[start:], np.ones(n - start)])
    target = f[start:]
    m = n - start
    models = []
    if m >= params.min_samples:
        rms_regressors = tuple(np.sqrt(np.mean(design**2, axis=0)))
        for name, columns in MODELS:
            x = design[:, columns]
            norms = np.linalg.norm(x, axis=0)
            if np.any(norms == 0):
                continue
            _, s, vt = np.linalg.svd(x / norms, full_matrices=False)
            if s[-1] < params.rcond * s[0]:
                continue
            theta = np.linalg.lstsq(x, target, rcond=None)[0]
            residual = target - x @ theta
            inverse = (vt.T / s**2) @ vt / np.outer(norms, norms)
            models.append(_model_fit(name, columns, theta, residual @ residual, m, inverse, rms_regressors))
    return Identification(n, m, float(d[-1]) if n else 0.0, force_avg, speed_avg, tuple(models))


def decide(
    identification: Identification,
    noise_std_n: float,
    f_max_n: float,
    v_nom_m_s: float = 0.1,
    params: IdentificationParams | None = None,
) -> Decision:
    """Give way, hold or wait: a rule on an :class:`Identification`, argued from the obstacles' physics.

    Args:
        identification: from :func:`identify` or :meth:`ObstacleIdentifier.fit`.
        noise_std_n: the measured standard deviation of the push estimate's noise [N], > 0.
        f_max_n: the arm force limit f_max [N], > 0.
        v_nom_m_s: the speed a walk-on would go at: the nominal walking speed [m/s], >= 0.
        params: the thresholds; None: the defaults.

    **What must be walked on.** The task's own definition
    (:func:`lipm_push_env.envs.outcomes.requirement`): walk on where the obstacle gives way under
    a push of at most ``fraction * f_max`` (``give_way_fraction``: the arms keep a reserve); stop
    where it needs ``f_max`` or more; either in between. In the model ``f = k d + c v + F0``,
    walking on at ``v_nom`` from the travel ``d`` reached, over the next ``L``
    (``spring_travel_m``), needs the push

        P = F0 + c v_nom + k (d + L),

    and the rule compares ``P`` with ``fraction * f_max``:

    - a sliding box (``k = c = 0``) needs ``P = mu m g``: exactly the task's rule;
    - a viscous box needs ``c v_nom``. It gives way under any push, and the task asks a walk-on
      of every one; but at ``v_nom`` only where ``c v_nom <= fraction f_max``: beyond, walking on
      at ``v_nom`` saturates the arms and the robot catches up with the box, so the rule holds.
      :attr:`Decision.speed_limit_m_s` (``fraction f_max / c`` for it) is the speed a slower
      walk-on could keep the reserve at (a controller able to walk on that slowly passes its
      speed as ``v_nom_m_s``);
    - a board's spring grows without bound, and the task says stop: ``k L`` alone exceeds the
      reserve for any spring stiffer than ``fraction f_max / L`` (240 N/m by default; the task's
      boards have 300 N/m and more). ``L`` is short because ``k`` is extrapolated over it: its
      standard error times ``L`` widens the bounds of a box too;
    - a wall never moves; neither does a box whose break-away force the push has not reached.

    **The rule**, in order:

    1. Fewer than ``min_samples`` samples since contact: undecided ("unknown").
    2. No travel beyond ``onset_travel_m``: the averaged push is a lower bound on whatever force
       would make the obstacle move. Once its lower confidence bound (``confidence_z`` standard
       deviations of the average) reaches ``fraction f_max``, nothing that must be walked on is
       left: hold ("wall"). Before, a box may still break away: undecided.
    3. Moved but no fit (too few samples since the onset, or none identifiable): undecided.
    4. Which models explain the samples: the score ``RSS / s^2 + p ln n`` (the Bayesian
       information criterion of a Gaussian fit of known noise, ``p`` coefficients, ``n`` samples),
       ``s`` the measured noise, or the best model's residual standard deviation where that is
       larger (a mechanism no model holds, such as a plate's inertia). Every model within
       ``evidence_margin`` of the best stays plausible: the default, 10, is "very strong evidence"
       on the usual scale, as a decision taken once is not taken back. While the hand's speed
       barely varies, a damper and a Coulomb fit explain the samples alike yet need different
       pushes at ``v_nom``; the rule must not pick one by chance.
    5. ``P`` with its confidence bounds (``confidence_z`` standard errors, from ``s``) for every
       plausible model. Every lower bound at or above ``fraction f_max``: hold. Every upper bound
       at or below it: give way, once the hand has travelled ``min_travel_m`` and still moves (its
       averaged speed above ``moving_speed_m_s``: the obstacle gives way now and has not settled
       against a spring). Otherwise: undecided.

    The decision is a pure function of the samples so far; a caller that acts on the first one
    that is not undecided tests it at every update, so the bounds are wide (4 standard errors by
    default): one-sided, 3e-5 per look under the model.

    Raises ValueError where the noise, f_max or v_nom is not a finite number in its range.
    """
    params = params or IdentificationParams()
    for name, value in (("noise_std_n", noise_std_n), ("f_max_n", f_max_n)):
        if not _finite(name, value) > 0.0:
            raise ValueError(f"{name} must be > 0, got {value!r}")
    if not _finite("v_nom_m_s", v_nom_m_s) >= 0.0:
        raise ValueError(f"v_nom_m_s must be >= 0, got {v_nom_m_s!r}")
    limit = params.give_way_fraction * f_max_n
    z = params.confidence_z
    nan = math.nan
    if identification.samples < params.min_samples:
        reason = f"not enough data: {identification.samples} samples since contact, {params.min_samples} needed"
        return Decision(UNDECIDED, UNKNOWN, reason, "", nan, nan, nan, nan)
    if identification.fit_samples == 0:
        force = identification.force_n
        half_width = z * params.average_std(noise_std_n)
        low, high = force - half_width, force + half_width
        if low >= limit:
            reason = f"no travel under a push of {force:.2f} N, more than {limit:.2f} N: a wall, or a box walking on does not require"
            return Decision(HOLD, WALL, reason, "", force, low, high, nan)
        reason = f"no travel yet under a push of {force:.2f} N: it may still break away below {limit:.2f} N"
        return Decision(UNDECIDED, WALL if low > 0.0 else UNKNOWN, reason, "", force, low, high, nan)
    models = identification.models
    if not models:
        reason = (
            f"moving, {identification.fit_samples} samples since the onset of travel, {params.min_samples} needed"
            if identification.fit_samples < params.min_samples
            else "moving, but no model is identifiable from the samples"
        )
        return Decision(UNDECIDED, UNKNOWN, reason, "", nan, nan, nan, nan)
    log_n = math.log(identification.fit_samples)
    s2 = max(noise_std_n**2, min(fit.rss_n2 / fit.dof for fit in models))
    scores = [fit.rss_n2 / s2 + len(fit.columns) * log_n for fit in models]
    best_score = min(scores)
    # The best description is a single mechanism where one is identifiable: each obstacle of the
    # task has one, and the full model, which mixes them, is no kind (it stays plausible).
    singles = [score for fit, score in zip(models, scores) if len(fit.columns) == 1] or scores
    best = models[scores.index(min(singles))]
    ahead = identification.travel_m + params.spring_travel_m
    walk = (ahead, v_nom_m_s, 1.0)
    low, high = math.inf, -math.inf
    plausible = 0
    for fit, score in zip(models, scores):
        if score <= best_score + params.evidence_margin:
            plausible += 1
            push = sum(w * x for w, x in zip(walk, fit.coefficients))
            half_width = z * math.sqrt(s2 * max(fit.push_variance_factor(walk), 0.0))
            low, high = min(low, push - half_width), max(high, push + half_width)
    push = sum(w * x for w, x in zip(walk, best.coefficients))
    spare = limit - best.f0_n - best.k_n_per_m * ahead
    if best.c_n_s_per_m > 0.0:
        speed_limit = max(spare / best.c_n_s_per_m, 0.0)
    else:
        speed_limit = math.inf if spare >= 0.0 else 0.0
    verdict = Decision(UNDECIDED, best.kind, "", best.name, push, low, high, speed_limit)
    evidence = f"{plausible} plausible model(s), best {best.name!r}"
    if low >= limit:
        return verdict._replace(action=HOLD, reason=f"walking on needs {low:.2f} N or more ({evidence}), more than {limit:.2f} N")
    if high > limit:
        return verdict._replace(reason=f"walking on needs {low:.2f} to {high:.2f} N ({evidence}): the bounds straddle {limit:.2f} N")
    if identification.travel_m < params.min_travel_m:
        return verdict._replace(reason=f"gives way under {high:.2f} N, but has travelled {identification.travel_m:.4f} m of {params.min_travel_m} m")
    if identification.speed_m_s < params.moving_speed_m_s:
        return verdict._replace(reason=f"gives way under {high:.2f} N, but the hand has settled ({identification.speed_m_s:.3f} m/s)")
    return verdict._replace(action=GIVE_WAY, reason=f"walking on needs {high:.2f} N at most ({evidence}), within {limit:.2f} N")


class ObstacleIdentifier:
    """The identification one sample at a time, for a controller's loop.

    Call :meth:`reset` at contact, :meth:`add` at every update after it, and :meth:`decision` (or
    :meth:`fit`) whenever a verdict is wanted. It keeps the samples since contact and fits them
    with :func:`identify` when asked: an episode's contact lasts a few hundred updates at most,
    so the batch fit costs a few hundred microseconds and no running sums are needed.

    Args:
        params: the thresholds; None: the defaults.
    """

    def __init__(self, params: IdentificationParams | None = None):
        self.params = params or IdentificationParams()
        self.reset()

    def reset(self) -> None:
        """Forget every sample: a new contact."""
        self._samples: list[tuple[float, float, float]] = []

    def add(self, force_n: float, travel_m: float, speed_m_s: float) -> None:
        """One sample: the tared push [N], the hand's travel past the touch [m] and its speed [m/s].

        Raises ValueError, naming the argument, for a NaN or an infinity (the state is then as
        before the call).
        """
        sample = tuple(_finite(name, value) for name, value in (("force_n", force_n), ("travel_m", travel_m), ("speed_m_s", speed_m_s)))
        self._samples.append(sample)

    def fit(self) -> Identification:
        """The identification from the samples so far (see :func:`identify`)."""
        columns = tuple(zip(*self._samples)) or ((), (), ())
        return identify(*columns, params=self.params)

    def decision(self, noise_std_n: float, f_max_n: float, v_nom_m_s: float = 0.1) -> Decision:
        """:func:`decide` on :meth:`fit`, with this identifier's parameters."""
        return decide(self.fit(), noise_std_n, f_max_n, v_nom_m_s, self.params)
