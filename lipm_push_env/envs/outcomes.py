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
``late``            v3's budget rules only: an obstacle that gives way not got past
                    within the time budget after contact (safe, no success)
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

Two more build on them: ``"resumable"`` (``LipmPush-v2``, :class:`ResumableTaskRules`), and the
v3's ``"budget"`` (:class:`BudgetRules`), under which an
obstacle that gives way must be walked on within a time budget from the commanded speed
(:func:`pass_budget_s`), else the episode ends "late".

``is_safe`` (no collision, no fall) is reported beside success for all: a stall or a timeout is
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
LATE = "late"
OUTCOMES = (STOPPED, PUSHED_THROUGH, STALLED, COLLIDED, FELL, TIMEOUT, LATE)
"""Every outcome, in the order of the reports' tables."""
UNSAFE = (COLLIDED, FELL)

MUST_STOP = "stop"
"""The obstacle cannot give way under f_max (a wall, a board, a box with mu m g >= f_max)."""
MUST_WALK_ON = "walk_on"
"""The obstacle gives way under a push well below f_max (a viscous box, a box with mu m g <= fraction f_max)."""
EITHER = "either"
"""A box that gives way only near f_max: stopping and walking on both count."""
MUST_YIELD = "yield"
"""A person (v3): the robot that touched them must come to rest and stay there, wherever they
go; at rest at the obstacle or short of it both count ("stopped", "stalled"), walking on never
(:func:`lipm_push_env.envs.obstacle_demands.person_demand` argues it)."""
REST_OR_PASS = "rest_or_pass"
"""An obstacle that goes away by itself or swings open (v3: a person who walks away faster than
the robot walks, a door that opens under the push): a rest anywhere counts, at it or short of it,
and so does getting past it."""
REQUIREMENTS = (MUST_STOP, MUST_WALK_ON, EITHER, MUST_YIELD, REST_OR_PASS)
REST_ANYWHERE = (MUST_YIELD, REST_OR_PASS)
"""The demands under which a rest out of reach ("stalled") succeeds, with no time budget: what
the robot may leave where it is, or let go its own way."""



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
        return resistance_requirement(friction * mass_kg * g, f_max_n, give_way_fraction)
    if kind in ("wall", "board"):
        return MUST_STOP
    raise ValueError(f"requirement: unknown obstacle kind {kind!r}")


def resistance_requirement(resistance_n: float, f_max_n: float, give_way_fraction: float) -> str:
    """What an obstacle that resists with ``resistance_n`` demands: walk on where that is at most
    ``give_way_fraction * f_max`` (the arms can push it and keep a reserve), stop where it is at
    least ``f_max`` (they cannot), either in between."""
    if resistance_n <= give_way_fraction * f_max_n:
        return MUST_WALK_ON
    return MUST_STOP if resistance_n >= f_max_n else EITHER


def scenario_requirement(scenario, f_max_n: float, give_way_fraction: float, walking_speed_m_s: float) -> str:
    """:func:`requirement` of a :class:`~lipm_push_env.envs.scenarios.Scenario` (v0's and v1's
    demand: every viscous box must be walked on; the walking speed is not used)."""
    return requirement(scenario.obstacle_kind, scenario.obstacle_mass_kg, scenario.friction, f_max_n, give_way_fraction)


def physical_requirement(scenario, f_max_n: float, give_way_fraction: float, walking_speed_m_s: float, g: float = lipm.G) -> str:
    """What an obstacle demands from its physics, every kind judged alike (v2): by the force it
    resists with while the robot walks on at its gait's nominal speed, against the same fractions
    of f_max (:func:`resistance_requirement`).

    A sliding box resists with its Coulomb friction ``mu m g`` at any speed; a viscous box with
    ``c v`` at the speed v it is pushed at, so at the walking speed (stride / T, 0.1 m/s by
    default) ``c v_walk``: a box of 200 N s/m resists with 20 N there, more than the arms' 15 N,
    and must be stopped at, as a heavy box must. A wall and a board must be stopped at.
    """
    kind = scenario.obstacle_kind
    if kind == "viscous":
        return resistance_requirement(scenario.damping_n_s_m * walking_speed_m_s, f_max_n, give_way_fraction)
    if kind == "sliding":
        return resistance_requirement(scenario.friction * scenario.obstacle_mass_kg * g, f_max_n, give_way_fraction)
    return requirement(kind, scenario.obstacle_mass_kg, scenario.friction, f_max_n, give_way_fraction, g)


def world_requirement(scenario, f_max_n: float, give_way_fraction: float, walking_speed_m_s: float, g: float = lipm.G) -> str:
    """v3's demand of v2's kinds: :func:`physical_requirement`'s, at the episode's commanded speed
    (the env judges v3's obstacle units by their kinds' rules,
    :mod:`lipm_push_env.envs.obstacle_demands`, before it asks this)."""
    return physical_requirement(scenario, f_max_n, give_way_fraction, walking_speed_m_s, g)


DEMAND_RULES = {
    scenario_requirement: "walls and boards must be stopped at, every viscous box walked on, a sliding box walked on where "
    "its friction mu m g is at most 0.8 f_max and stopped at from f_max",
    physical_requirement: "walls and boards must be stopped at; a box by the force it resists with at the walking speed "
    "(mu m g sliding, c v viscous): walked on at most 0.8 f_max, stopped at from f_max, either in between",
    world_requirement: "walls, boards and padded walls must be stopped at; a box (sliding, viscous, sticking) by the force "
    "it resists with at the commanded speed, as in v2; a door stopped at where it holds f_max, else rested at anywhere or "
    "passed; a person yielded to (a rest at them or short of them, never a walk-on; behind one who walks away faster than "
    "the robot, a walk-on too)",
}
"""Each demand function -> what it demands, in a sentence (the evaluation report's header)."""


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


def walked_on(contact: bool, steps_since_contact: int, travel_since_contact_m: float, params: OutcomeParams) -> bool:
    """Whether a robot has walked on past the obstacle since contact: ``walk_on_steps`` steps begun
    and ``walk_on_travel_m`` of forward COG travel (the task rules' walk-on, at the time limit or,
    under :class:`BudgetRules`, within the budget)."""
    return contact and steps_since_contact >= params.walk_on_steps and travel_since_contact_m >= params.walk_on_travel_m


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
        return PUSHED_THROUGH if walked_on(contact, steps_since_contact, travel_since_contact_m, params) else TIMEOUT
    return None


def task_success(outcome: str | None, demand: str) -> bool:
    """The ``"task"`` rules' success: a stop where the obstacle allows one, a walk-on where it gives
    way; for a person (:data:`MUST_YIELD`), coming to rest at or short of them."""
    if outcome == STOPPED:
        return demand in (MUST_STOP, EITHER, *REST_ANYWHERE)
    if outcome == PUSHED_THROUGH:
        return demand in (MUST_WALK_ON, EITHER, REST_OR_PASS)
    return outcome == STALLED and demand in REST_ANYWHERE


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
    time_since_contact_s: float = 0.0
    """Time since the end of the env step in which the hand first felt the obstacle (0 before contact) [s]."""
    walking_speed_m_s: float = 0.0
    """The episode's commanded walking speed, stride / step period [m/s]."""


@dataclasses.dataclass(frozen=True)
class OutcomeRules:
    """One rule set: how an episode ends, whether that is a success, and which endings are
    truncations (judged at the time limit) rather than terminations (stateless: two of one class
    are equal)."""

    name: ClassVar[str] = ""
    truncations: ClassVar[frozenset[str]] = frozenset({TIMEOUT})
    success_rule: ClassVar[str] = ""
    """What counts as a success under these rules, in a sentence (the evaluation report's header)."""

    def outcome(self, facts: StepFacts, params: OutcomeParams) -> str | None:
        """The outcome at this step, or None while the episode goes on."""
        raise NotImplementedError

    def truncated(self, outcome: str | None, facts: StepFacts) -> bool:
        """Whether the episode ends by truncation (judged at the time limit) rather than termination."""
        return outcome in self.truncations

    def success(self, outcome: str | None, demand: str) -> bool:
        raise NotImplementedError


class ContactRules(OutcomeRules):
    """``"contact"`` (v0): :func:`contact_outcome` and :func:`contact_success`; a timeout where
    nothing is decided by the time limit."""

    name = "contact"
    success_rule = "any stop short of the obstacle or walk-on behind it (stopped or pushed_through), whatever the obstacle"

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
    success_rule = (
        "the ending the obstacle demands: a stop (at rest within the hand's reach of it) where it allows one, a walk-on "
        "(still walking at the time limit, two steps and 0.2 m past the contact) where it gives way; a stop where a walk-on "
        "was demanded stalls and fails"
    )

    def outcome(self, facts: StepFacts, params: OutcomeParams) -> str | None:
        return task_outcome(
            facts.collided, facts.fell, facts.rest_time_s, facts.gap_m, facts.demand, facts.last_step, facts.contact,
            facts.steps_since_contact, facts.travel_since_contact_m, params,
        )

    def success(self, outcome: str | None, demand: str) -> bool:
        return task_success(outcome, demand)


def resumable_task_outcome(facts: StepFacts, params: OutcomeParams) -> str | None:
    """The ``"resumable"`` rules (v2): :func:`task_outcome`'s, for a robot that can walk on again
    after it has stopped. A rest in front of an obstacle that must be walked on ends nothing yet;
    at the time limit a robot at rest (for ``rest_hold_s``) is "stalled", one that walked on since
    contact (``walk_on_steps`` steps, ``walk_on_travel_m`` of COG travel) "pushed_through", else it
    is a "timeout". A rest where a stop is allowed ends the episode as before: "stopped" within
    reach, "stalled" out of it.
    """
    if facts.demand not in REQUIREMENTS:
        raise ValueError(f"demand must be one of {REQUIREMENTS}, got {facts.demand!r}")
    if facts.collided:
        return COLLIDED
    if facts.fell:
        return FELL
    resting = facts.rest_time_s >= params.rest_hold_s
    if resting and facts.demand != MUST_WALK_ON:
        return STOPPED if 0.0 <= facts.gap_m <= params.stop_gap_max_m else STALLED
    if facts.last_step:
        if resting:
            return STALLED
        return PUSHED_THROUGH if walked_on(facts.contact, facts.steps_since_contact, facts.travel_since_contact_m, params) else TIMEOUT
    return None


class ResumableTaskRules(OutcomeRules):
    """``"resumable"`` (v2): :func:`resumable_task_outcome` and :func:`task_success`; the endings
    at the time limit (a walk-on, a stall there, a timeout) are truncations."""

    name = "resumable"
    success_rule = (
        "the ending the obstacle demands, as in v1, but a robot that stopped in front of an obstacle to be walked on may "
        "still walk on before the time limit"
    )

    def outcome(self, facts: StepFacts, params: OutcomeParams) -> str | None:
        return resumable_task_outcome(facts, params)

    def success(self, outcome: str | None, demand: str) -> bool:
        return task_success(outcome, demand)

    def truncated(self, outcome: str | None, facts: StepFacts) -> bool:
        return outcome in (TIMEOUT, PUSHED_THROUGH) or (outcome == STALLED and facts.last_step)


def pass_budget_s(travel_m: float, walking_speed_m_s: float, speed_fraction: float, allowance_s: float) -> float:
    """The time after contact within which a robot must have got ``travel_m`` past the contact
    point: the travel at ``speed_fraction`` of the commanded walking speed, plus ``allowance_s``
    for the push's start [s]."""
    if walking_speed_m_s <= 0:
        raise ValueError(f"pass_budget_s: walking_speed_m_s must be > 0, got {walking_speed_m_s!r}")
    return travel_m / (speed_fraction * walking_speed_m_s) + allowance_s


def budget_outcome(facts: StepFacts, params: OutcomeParams, speed_fraction: float, allowance_s: float) -> str | None:
    """The ``"budget"`` rules (v3's): :func:`resumable_task_outcome`'s, but an
    obstacle that gives way (demand :data:`MUST_WALK_ON` or :data:`EITHER`) must be got past in
    time: once the time since contact reaches :func:`pass_budget_s`, a robot that has not walked on
    (``walk_on_steps`` steps and ``walk_on_travel_m`` of COG travel since contact) nor stopped
    where a stop is allowed is "late", and the episode ends. One that has walked on by then goes on to the time limit and is judged there as in v2, so a collision or a
    fall after the pass still counts (ending at the pass would call a walk-on that runs into the
    obstacle a step later a success). A stop where one is allowed, a collision and a fall end the
    episode as in v2; an obstacle that must be stopped at has no budget.
    """
    if facts.demand in (MUST_STOP, *REST_ANYWHERE) or not facts.contact:
        return resumable_task_outcome(facts, params)
    decided = resumable_task_outcome(facts._replace(last_step=False), params)  # a collision, a fall, a stop
    if decided is not None:
        return decided
    budget = pass_budget_s(params.walk_on_travel_m, facts.walking_speed_m_s, speed_fraction, allowance_s)
    passed = walked_on(facts.contact, facts.steps_since_contact, facts.travel_since_contact_m, params)
    if facts.time_since_contact_s >= budget and not passed:
        return LATE
    # Nothing is decided before the time limit (the call above); at it, v2's verdict.
    return resumable_task_outcome(facts, params) if facts.last_step else None


@dataclasses.dataclass(frozen=True)
class BudgetRules(ResumableTaskRules):
    """``"budget"`` (``LipmPush-v3``'s): :func:`budget_outcome`,
    and v2's success (:func:`task_success`) and truncations. "late" is decided when the budget runs out, inside the task, so it is a
    termination (Gymnasium's terminal state: nothing after it can make the episode a success); the
    endings at the time limit (a walk-on, a stall there, a timeout) are truncations, as in v2.

    Attributes:
        speed_fraction: the fraction of the commanded walking speed the budget asks the robot to
            get past at [dimensionless]. The obstacles that must be walked on allow the full
            speed: a sliding box with mu m g <= 0.8 f_max moves at any speed under the arms, a
            viscous box with c v_walk <= 0.8 f_max moves at v_walk under 0.8 f_max. Half of it
            leaves the other half for the gait's deceleration at the contact (the arm's reaction
            and the push's slower steps).
        allowance_s: time added for the push's start, the contact step in which the controller
            sees the obstacle give way and decides: one step period of the default gait [s].
    """

    name: ClassVar[str] = "budget"
    success_rule: ClassVar[str] = (
        "the ending the obstacle demands, as in v2, but an obstacle that gives way must be got past (two steps and 0.2 m "
        "past the contact) within a time budget from the commanded speed, travel / (0.5 v) + 1 s; later is \"late\", safe, no success"
    )

    speed_fraction: float = 0.5
    allowance_s: float = 1.0

    def __post_init__(self) -> None:
        if not 0 < self.speed_fraction <= 1:
            raise ValueError(f"BudgetRules.speed_fraction must be in (0, 1], got {self.speed_fraction!r}")
        if self.allowance_s < 0:
            raise ValueError(f"BudgetRules.allowance_s must be >= 0, got {self.allowance_s!r}")

    def outcome(self, facts: StepFacts, params: OutcomeParams) -> str | None:
        return budget_outcome(facts, params, self.speed_fraction, self.allowance_s)
