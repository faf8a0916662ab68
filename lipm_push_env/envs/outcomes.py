"""How an episode ends and whether that is a success: pure functions of what the episode measured.

An episode's *outcome* (``info["outcome"]``) is one of :data:`OUTCOMES`:

==================  ================================================================================
outcome             what happened
==================  ================================================================================
``stopped``         after the contact the robot stands still, both feet down, within reach of the
                    obstacle
``pushed_through``  the robot walks on while pushing an obstacle that gives way
``stalled``         the robot stands still where that is no success: in front of an obstacle that
                    had to be pushed, or out of reach of the one it stopped for (v1 only)
``collided``        a robot geom other than the hands touches the obstacle
``fell``            the upper body pitches or the COG drops beyond the fall limits
``timeout``         none of these before the time limit
==================  ================================================================================

Two rule sets decide them (:class:`ContactRules` and :class:`TaskRules`, chosen by the task version):

- ``"contact"`` (``LipmPush-v0``): any stop after contact is a success, and so is walking on
  ``push_through_steps`` steps after contact behind an obstacle that gave way (decided then, the
  episode ends there). :func:`contact_outcome`, :func:`contact_success`.
- ``"task"`` (``LipmPush-v1``): success as the paper means it. What the obstacle demands
  (:func:`requirement`) is judged from its physics: an obstacle that gives way under a push well
  below f_max must be walked on (judged at the time limit: no collision or fall up to it, at least
  ``walk_on_steps`` steps and ``walk_on_travel_m`` of forward COG travel since contact); one that
  cannot give way under f_max must be stopped at, the front surface at most ``stop_gap_max_m``
  from it; in between, either counts. :func:`task_outcome`, :func:`task_success`.

``is_safe`` (no collision, no fall) is reported beside success for both: a stall or a timeout is
safe, not a success.
"""

from __future__ import annotations

import dataclasses
from typing import ClassVar, NamedTuple

from lipm_push_env.core import lipm
from lipm_push_env.core.params import Params, bounded

STOPPED = "stopped"
PUSHED_THROUGH = "pushed_through"
STALLED = "stalled"
COLLIDED = "collided"
FELL = "fell"
TIMEOUT = "timeout"
OUTCOMES = (STOPPED, PUSHED_THROUGH, STALLED, COLLIDED, FELL, TIMEOUT)
"""Every outcome, in the order of the reports' tables."""
UNSAFE = (COLLIDED, FELL)

MUST_STOP = "stop"
"""The obstacle cannot give way under f_max (a wall, a board, a box with mu m g >= f_max)."""
MUST_WALK_ON = "walk_on"
"""The obstacle gives way under a push well below f_max (a viscous box, a box with mu m g <= fraction f_max)."""
EITHER = "either"
"""A box that gives way only near f_max: stopping and walking on both count."""
REQUIREMENTS = (MUST_STOP, MUST_WALK_ON, EITHER)



@dataclasses.dataclass(frozen=True)
class OutcomeParams(Params):
    """The thresholds of both rule sets."""

    rest_speed_m_s: float = bounded(0.01, gt=0, doc="COG speed below which a robot on both feet counts as at rest [m/s]")
    rest_hold_s: float = bounded(0.2, ge=0, doc="how long it must stay at rest, after contact, to count as stopped [s]")
    push_through_steps: int = bounded(3, ge=1, doc="v0: steps after contact, pushing a box that gives way, that count as pushed through")
    walk_on_steps: int = bounded(2, ge=1, doc="v1: steps begun since the contact step, at the time limit, for a walk-on to count")
    walk_on_travel_m: float = bounded(0.2, gt=0, doc="v1: forward COG travel since contact, at the time limit, for a walk-on to count [m]")
    stop_gap_max_m: float = bounded(0.10, gt=0, doc="v1: largest front-surface-to-obstacle gap of a stop: the hand's reach beyond the front surface in the contact posture, so the hand still touches [m]")
    give_way_fraction: float = bounded(0.8, gt=0, le=1, doc="v1: a sliding box with mu m g <= this fraction of f_max must be walked on [dimensionless]")

    def __post_init__(self) -> None:
        super().__post_init__()
        for name in ("push_through_steps", "walk_on_steps"):
            value = getattr(self, name)
            if value != int(value):
                raise ValueError(f"OutcomeParams.{name} must be a whole number, got {value!r}")


def requirement(kind: str, mass_kg: float, friction: float, f_max_n: float, give_way_fraction: float = 0.8, g: float = lipm.G) -> str:
    """What an obstacle demands of the robot (:data:`REQUIREMENTS`), from its physics.

    A viscous box moves under any push, at the speed ``f / damping``: walk on. A box sliding
    with Coulomb friction moves once the push exceeds ``mu m g``: walk on where that is at most
    ``give_way_fraction * f_max`` (the arms can then push it and keep a reserve), stop where it is
    at least ``f_max`` (the arms cannot move it), either in between. A wall and a board (which
    deflects against a spring, so its resistance grows without bound) must be stopped at.
    """
    if kind == "viscous":
        return MUST_WALK_ON
    if kind == "sliding":
        resistance = friction * mass_kg * g
        if resistance <= give_way_fraction * f_max_n:
            return MUST_WALK_ON
        return MUST_STOP if resistance >= f_max_n else EITHER
    if kind in ("wall", "board"):
        return MUST_STOP
    raise ValueError(f"requirement: unknown obstacle kind {kind!r}")


def at_rest(contact: bool, double_support: bool, pushing_through: bool, com_vx_m_s: float, params: OutcomeParams) -> bool:
    """Whether the robot stands still after the contact: both feet down, COG slower than
    ``rest_speed_m_s``, and not walking on behind a box that gives way."""
    return contact and double_support and not pushing_through and abs(com_vx_m_s) < params.rest_speed_m_s


def contact_outcome(
    collided: bool, fell: bool, rest_time_s: float, pushing_through: bool, steps_since_contact: int, params: OutcomeParams
) -> str | None:
    """The ``"contact"`` rules (v0): how the episode ends at this step, or None while it goes on.

    A collision or fall ends it whatever else holds. "stopped": :func:`at_rest` for the last
    ``rest_time_s`` >= ``rest_hold_s`` (whatever the controller's mode: without arm force it
    never reports standing). "pushed_through": ``push_through_steps`` steps begun since the
    contact step while pushing a box that gives way.
    """
    if collided:
        return COLLIDED
    if fell:
        return FELL
    if rest_time_s >= params.rest_hold_s:
        return STOPPED
    if pushing_through and steps_since_contact >= params.push_through_steps:
        return PUSHED_THROUGH
    return None


def contact_success(outcome: str | None) -> bool:
    """The ``"contact"`` rules' success: any stop or push-through."""
    return outcome in (STOPPED, PUSHED_THROUGH)


def task_outcome(
    collided: bool,
    fell: bool,
    rest_time_s: float,
    gap_m: float,
    demand: str,
    last_step: bool,
    contact: bool,
    steps_since_contact: int,
    travel_since_contact_m: float,
    params: OutcomeParams,
) -> str | None:
    """The ``"task"`` rules (v1): how the episode ends at this step, or None while it goes on.

    A collision or fall ends it. A rest of ``rest_hold_s`` (see :func:`at_rest`) ends it as
    "stopped" where the obstacle allows a stop (``demand`` is not :data:`MUST_WALK_ON`) and the
    gap is within ``[0, stop_gap_max_m]``, else as "stalled" (the controller does not walk on
    from a stop). At the time limit (``last_step``) a robot still walking is "pushed_through"
    when, since contact, it began ``walk_on_steps`` steps and its COG travelled
    ``walk_on_travel_m`` forward; else it is a "timeout".
    """
    if demand not in REQUIREMENTS:
        raise ValueError(f"demand must be one of {REQUIREMENTS}, got {demand!r}")
    if collided:
        return COLLIDED
    if fell:
        return FELL
    if rest_time_s >= params.rest_hold_s:
        stop_allowed = demand != MUST_WALK_ON and 0.0 <= gap_m <= params.stop_gap_max_m
        return STOPPED if stop_allowed else STALLED
    if last_step:
        walked_on = (
            contact and steps_since_contact >= params.walk_on_steps and travel_since_contact_m >= params.walk_on_travel_m
        )
        return PUSHED_THROUGH if walked_on else TIMEOUT
    return None


def task_success(outcome: str | None, demand: str) -> bool:
    """The ``"task"`` rules' success: a stop where the obstacle allows one, a walk-on where it gives way."""
    if outcome == STOPPED:
        return demand in (MUST_STOP, EITHER)
    if outcome == PUSHED_THROUGH:
        return demand in (MUST_WALK_ON, EITHER)
    return False


def is_safe(outcome: str | None) -> bool:
    """No collision and no fall (so far)."""
    return outcome not in UNSAFE


class StepFacts(NamedTuple):
    """What an env step measured that the rules judge by."""

    collided: bool
    fell: bool
    rest_time_s: float
    """How long the robot has been :func:`at_rest`, counted in env steps [s]."""
    pushing_through: bool
    """The controller walks on behind an obstacle that gives way."""
    contact: bool
    steps_since_contact: int
    travel_since_contact_m: float
    gap_m: float
    """Front surface to obstacle now (negative: inside it) [m]."""
    demand: str
    last_step: bool
    """The step reaches the time limit."""


@dataclasses.dataclass(frozen=True)
class OutcomeRules:
    """One rule set: how an episode ends, whether that is a success, and which endings are
    truncations (judged at the time limit) rather than terminations (stateless: two of one class
    are equal)."""

    name: ClassVar[str] = ""
    truncations: ClassVar[frozenset[str]] = frozenset({TIMEOUT})

    def outcome(self, facts: StepFacts, params: OutcomeParams) -> str | None:
        """The outcome at this step, or None while the episode goes on."""
        raise NotImplementedError

    def success(self, outcome: str | None, demand: str) -> bool:
        raise NotImplementedError


class ContactRules(OutcomeRules):
    """``"contact"`` (v0): :func:`contact_outcome` and :func:`contact_success`; a timeout where
    nothing is decided by the time limit."""

    name = "contact"

    def outcome(self, facts: StepFacts, params: OutcomeParams) -> str | None:
        decided = contact_outcome(
            facts.collided, facts.fell, facts.rest_time_s, facts.pushing_through, facts.steps_since_contact, params
        )
        return TIMEOUT if decided is None and facts.last_step else decided

    def success(self, outcome: str | None, demand: str) -> bool:
        return contact_success(outcome)


class TaskRules(OutcomeRules):
    """``"task"`` (v1): :func:`task_outcome` and :func:`task_success`; a walk-on is judged at the
    time limit, so "pushed_through" is a truncation too."""

    name = "task"
    truncations = frozenset({TIMEOUT, PUSHED_THROUGH})

    def outcome(self, facts: StepFacts, params: OutcomeParams) -> str | None:
        return task_outcome(
            facts.collided, facts.fell, facts.rest_time_s, facts.gap_m, facts.demand, facts.last_step, facts.contact,
            facts.steps_since_contact, facts.travel_since_contact_m, params,
        )

    def success(self, outcome: str | None, demand: str) -> bool:
        return task_success(outcome, demand)
