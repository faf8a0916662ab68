"""The obstacle kinds of ``LipmPush-v3`` beside v0-v2's wall, boxes and board: each one unit with
its MuJoCo realisation, its parameters and their argued ranges, and the force it resists with.

===================  ==========================================  ==================================
kind                 physics in MuJoCo                           scripted part (argued in its module)
===================  ==========================================  ==================================
``door``             a panel on a hinge: pre-loaded torsion      the latch that lets go above its
                     spring, damper, door stop; a latch as an    breakaway torque; the closer's
                     equality lock                               one-way damping
``person``           a body on a spring-damper slide joint on    where the stance goes: hold, step
                     a mocap stance                              back, walk away, after a reaction
                                                                 time
``sticking_box``     a box on a slide joint with dry friction    static friction while it sticks,
                                                                 kinetic while it slides
``padded_wall``      a pad's face on a spring-damper slide       none
                     joint, its range ending at a rigid wall
===================  ==========================================  ==================================

:data:`KINDS` registers them by name; :class:`~lipm_push_env.sim.obstacles.unit.ObstacleUnit` is
what every kind is; :class:`~lipm_push_env.sim.obstacles.rig.Rig` runs one kind alone with a
pusher at the hands' height. What each kind demands of the robot (stop, walk on, either) is
judged from :meth:`~lipm_push_env.sim.obstacles.unit.ObstacleUnit.resistance_n` in
:mod:`lipm_push_env.envs.obstacle_demands`. ``LipmPush-v3`` hosts every kind in its model
(:class:`~lipm_push_env.sim.obstacles.stage.Stage`).
"""

from __future__ import annotations

from .door import Door, DoorParams, DoorRanges
from .padded_wall import PaddedWall, PaddedWallParams, PaddedWallRanges
from .person import Person, PersonParams, PersonRanges
from .sticking_box import StickingBox, StickingBoxParams, StickingBoxRanges
from .unit import ObstacleUnit

KINDS: dict[str, type[ObstacleUnit]] = {unit.kind: unit for unit in (Door, Person, StickingBox, PaddedWall)}
"""Every obstacle kind's unit by its name."""

__all__ = [
    "KINDS", "Door", "DoorParams", "DoorRanges", "ObstacleUnit", "PaddedWall", "PaddedWallParams", "PaddedWallRanges",
    "Person", "PersonParams", "PersonRanges", "StickingBox", "StickingBoxParams", "StickingBoxRanges",
]
