"""What each of v3's obstacle kinds (:mod:`lipm_push_env.sim.obstacles`) demands of the robot:
stop, walk on, either, or yield to a person (:data:`~lipm_push_env.envs.outcomes.REQUIREMENTS`), from its physics.

The simulation layer states each kind's physics as the force it resists with while the robot
walks on pushing it (:meth:`~lipm_push_env.sim.obstacles.unit.ObstacleUnit.resistance_n`); the
judgement lives here, beside v2's (:mod:`lipm_push_env.envs.outcomes`), so that the simulation
knows nothing of the task and every kind is judged against the same fractions of f_max as v2's
boxes (:func:`~lipm_push_env.envs.outcomes.resistance_requirement`): walk on at most
``give_way_fraction`` f_max, stop from f_max, either in between.

- A door: its latch's breakaway and the closer's push over the swing at the walking speed; one
  that opens under the push may be rested at anywhere or walked through (:func:`door_demand`).
- A sticking box: its static friction ``mu_s m g``, which a robot that walks on must overcome
  first.
- A padded wall: a wall, ``math.inf``: stop.
- A person: yield, never walk on. See :func:`person_demand`.
"""

from __future__ import annotations

from collections.abc import Callable

from lipm_push_env.sim.obstacles import ObstacleUnit, Person
from lipm_push_env.sim.obstacles.person import WALK_AWAY

from .outcomes import MUST_STOP, MUST_YIELD, REST_OR_PASS, resistance_requirement


def by_resistance(unit: ObstacleUnit, f_max_n: float, give_way_fraction: float, walking_speed_m_s: float) -> str:
    """v2's rule on the unit's resisting force at the walking speed."""
    return resistance_requirement(unit.resistance_n(walking_speed_m_s), f_max_n, give_way_fraction)


def door_demand(door: ObstacleUnit, f_max_n: float, give_way_fraction: float, walking_speed_m_s: float) -> str:
    """Stop where the door resists with f_max or more (its latch's breakaway, or the closer over the
    swing at the walking speed, as :func:`by_resistance` judges); a door that opens under the push
    demands :data:`~lipm_push_env.envs.outcomes.REST_OR_PASS`: a rest anywhere (at the door, or
    short of the panel it swung open) or getting through it, not a walk-on: this biped cannot walk
    through a door it pushes open with its hands alone. Its hands push 0.12 m to either side of its midline and reach only
    0.06-0.12 m ahead of a pelvis 0.52 m wide; a panel opened by the angle theta stands
    ``0.14 tan(theta)`` nearer the pelvis's hinge-side edge than at the inner hand, which reaches
    the reach at 30-40 deg, long before the panel clears the body near 90 deg (measured: every door
    walked on ends against the pelvis, whatever the lever arm). Coming to rest is a success
    wherever the swung panel leaves the robot; walking through would be too, for a robot that
    manages it without touching the panel with its body."""
    demand = by_resistance(door, f_max_n, give_way_fraction, walking_speed_m_s)
    return MUST_STOP if demand == MUST_STOP else REST_OR_PASS


def person_demand(person: Person, f_max_n: float, give_way_fraction: float, walking_speed_m_s: float) -> str:
    """Yield (:data:`~lipm_push_env.envs.outcomes.MUST_YIELD`): a robot that has touched a person
    comes to rest and stays at rest, at them or short of them (a person who steps back leaves a
    gap the robot need not close); but for one who walks away faster than the robot walks
    (:data:`~lipm_push_env.envs.outcomes.REST_OR_PASS`), walking on behind them counts too, as
    no second touch can follow.

    Never "walk on", however little a person resists, for three reasons a robot team would sign:
    where a person goes is their decision, and a robot that walks on while pushing one makes it
    for them (herding them out of its way, or following them into a second touch); the person
    pushed may be frail, a child, or off balance, and a push at the hip is a fall risk whatever its
    size; and the push stays a touch (f_max = 15 N is far below ISO/TS 15066's quasi-static
    contact limits) only while the robot stops. Following a person who steps back touches them
    again, a reaction time later, and again. By their physics alone most persons drawn would be stopped at too:
    their spring alone over the reaction time at the walking speed, ``k v t_r``, is 20-500 N at the
    paper's 0.1 m/s over :class:`~lipm_push_env.sim.obstacles.person.PersonRanges`, beyond f_max.
    """
    if person.params.behaviour == WALK_AWAY and person.params.walk_speed_m_s > walking_speed_m_s:
        return REST_OR_PASS
    return MUST_YIELD


DEMANDS: dict[str, Callable[..., str]] = {
    "door": door_demand, "person": person_demand, "sticking_box": by_resistance, "padded_wall": by_resistance,
}
"""Each kind of :data:`~lipm_push_env.sim.obstacles.KINDS` -> its demand rule (a new kind registers
its rule here)."""


def demand(unit: ObstacleUnit, f_max_n: float, give_way_fraction: float, walking_speed_m_s: float) -> str:
    """What the obstacle ``unit`` demands, by its kind's rule of :data:`DEMANDS`."""
    return DEMANDS[unit.kind](unit, f_max_n, give_way_fraction, walking_speed_m_s)

