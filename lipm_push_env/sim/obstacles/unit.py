"""What every obstacle kind is: one unit that builds its bodies into an ``mujoco.MjSpec``, runs
the scripted part of its physics between physics steps, and states the force it resists with.

A kind is a subclass of :class:`ObstacleUnit` built from its frozen parameter dataclass. Its life
in a simulation has three steps:

1. :meth:`ObstacleUnit.add_to` adds its bodies, joints, springs, dampers, equalities and geoms
   (named with the unit's ``prefix``) to a spec, the face the robot walks into at ``face_x_m``;
2. after the spec is compiled, :meth:`ObstacleUnit.bind` looks its names up once and resets the
   state of its script;
3. :meth:`ObstacleUnit.before_step` runs before every ``mj_step``: a latch that lets go, friction
   that changes from static to kinetic, a person who decides to step back. Where a kind has no
   such part it does nothing: its physics is MuJoCo's alone.

:meth:`ObstacleUnit.resistance_n` is its physics seen from the task: the largest force it resists
with while a robot walks on pushing it at a given speed (``math.inf`` where it never gives way).
What the robot must do about that is judged above this layer
(:mod:`lipm_push_env.envs.obstacle_demands`).

Geoms that touch the robot use the biped's collision bits (``assets/biped.xml``: 2 robot links and
hands, 4 soles, 8 obstacle): contype 8, conaffinity 6, as v0-v2's obstacle. Geoms that only show
what the obstacle is have contype and conaffinity 0 and no mass.
"""

from __future__ import annotations

import abc
import dataclasses
import math
from typing import ClassVar

import mujoco
import numpy as np

from lipm_push_env.core.params import Params, RangeParams

OBSTACLE_CONTYPE = 8
"""Collision bit of the obstacle geoms (``assets/biped.xml``)."""
OBSTACLE_CONAFFINITY = 6
"""The bits obstacle geoms touch: the robot's links and hands (2) and its soles (4)."""
HAND_HEIGHT_M = 0.705
"""Height of the robot's hands above the floor in the contact posture, where v0-v2's obstacle is
centred (``assets/biped.xml``) [m]."""
HAND_RADIUS_M = 0.025
"""Radius of the robot's spherical hand (``assets/biped.xml``) [m]."""
HAND_HALF_SPAN_M = 0.1215
"""Lateral offset of each hand from the robot's midline, the shoulders' (``assets/biped.xml``):
the two hands push at y = +-0.1215 m [m]."""
STIFF_SOLREF = (0.004, 1.0)
"""Time constant and damping ratio of the stiff constraints (joint limits, dry friction): two
physics steps of 2 ms, critically damped, as v0-v2's obstacle joint has for its friction."""
STIFF_SOLIMP = (0.99, 0.999, 0.001, 0.5, 2.0)
"""Impedance of the stiff constraints: nearly hard from the first 1 mm (v0-v2's obstacle joint's)."""


def solid_geom(body: mujoco.MjsBody, name: str, size, mass_kg: float, rgba, pos=(0.0, 0.0, 0.0)) -> mujoco.MjsGeom:
    """A box geom the robot can touch, with the obstacle's collision bits."""
    return body.add_geom(
        name=name, type=mujoco.mjtGeom.mjGEOM_BOX, size=list(size), pos=list(pos), mass=mass_kg,
        contype=OBSTACLE_CONTYPE, conaffinity=OBSTACLE_CONAFFINITY, rgba=list(rgba),
    )


def visual_geom(body: mujoco.MjsBody, name: str, geom_type, size, rgba, pos=(0.0, 0.0, 0.0)) -> mujoco.MjsGeom:
    """A massless geom that only shows what the obstacle is: it touches nothing."""
    return body.add_geom(
        name=name, type=geom_type, size=list(size), pos=list(pos), mass=0.0, contype=0, conaffinity=0,
        rgba=list(rgba),
    )


def spec_angle(spec: mujoco.MjSpec, angle_rad: float) -> float:
    """An angle as ``spec`` reads its joints' ranges and spring references: in degrees unless
    its compiler is set to radians (MJCF's default is degrees; the biped's file uses radians)."""
    return float(np.degrees(angle_rad)) if spec.compiler.degree else angle_rad


def contact_force_on(model: mujoco.MjModel, data: mujoco.MjData, geoms: np.ndarray) -> np.ndarray:
    """World force (x, y, z) that every contact of the current step applies on the given geoms [N].

    ``mj_contactForce`` gives a contact's force in its frame (normal first), as the force geom1
    applies on geom2, so a geom that is a contact's geom1 receives its opposite.
    """
    total = np.zeros(3)
    if data.ncon == 0:
        return total
    pairs = (data.contact.geom[:, :, None] == geoms).any(axis=2)  # (ncon, 2): which side of each contact is the unit's
    touching = np.flatnonzero(pairs[:, 0] != pairs[:, 1])
    local = np.zeros(6)
    for i in touching.tolist():
        mujoco.mj_contactForce(model, data, i, local)
        world = data.contact.frame[i].reshape(3, 3).T @ local[:3]
        total += world if pairs[i, 1] else -world
    return total


@dataclasses.dataclass(frozen=True)
class Ids:
    """The compiled model's addresses of a unit's names, looked up once by :meth:`ObstacleUnit.bind`."""

    geoms: np.ndarray
    """Ids of the geoms the robot touches."""
    face_geom: int
    """Id of the geom whose rear face (the side at smaller x) the robot walks into."""


class ObstacleUnit(abc.ABC):
    """One obstacle kind: its MuJoCo realisation, its script and its resisting force.

    Subclasses set :attr:`kind`, :attr:`params_type`, :attr:`ranges_type`, :attr:`model_family`
    and :attr:`touch_geoms` and implement :meth:`add_to` and :meth:`resistance_n`; those with a
    scripted part override :meth:`bind` (calling this class's) and :meth:`before_step`.
    """

    kind: ClassVar[str]
    """The kind's name in :data:`lipm_push_env.sim.obstacles.KINDS`."""
    params_type: ClassVar[type[Params]]
    """Its parameter dataclass."""
    ranges_type: ClassVar[type[RangeParams]]
    """The dataclass of the ranges its parameters are drawn from (with their sources)."""
    model_family: ClassVar[str]
    """The model of :data:`lipm_push_env.control.identification.MODELS` (``f = k d + c v + F0``
    and its one-term cases) that the push takes while the obstacle gives: the family the
    ``identify`` baseline fits it with."""

    def __init__(self, params: Params, prefix: str | None = None) -> None:
        if not isinstance(params, self.params_type):
            raise TypeError(f"{type(self).__name__} takes {self.params_type.__name__}, got {type(params).__name__}")
        self.params = params
        self.prefix = prefix or self.kind
        """What the unit's names start with: its kind's name unless given (two of a kind need two)."""
        self.ids: Ids | None = None

    def name(self, part: str) -> str:
        """The full name of one of the unit's elements (``<prefix>_<part>``)."""
        return f"{self.prefix}_{part}"

    @abc.abstractmethod
    def add_to(self, spec: mujoco.MjSpec, face_x_m: float) -> None:
        """Add the obstacle to ``spec``, the face the robot walks into at world x ``face_x_m``."""

    @property
    @abc.abstractmethod
    def touch_geoms(self) -> tuple[str, ...]:
        """Parts (see :meth:`name`) of the geoms the robot can touch, the face geom first."""

    def bind(self, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        """Look the unit's names up in the compiled model and reset its script's state."""
        geoms = np.array([model.geom(self.name(part)).id for part in self.touch_geoms])
        self.ids = Ids(geoms=geoms, face_geom=int(geoms[0]))

    def joint_address(self, model: mujoco.MjModel, part: str) -> tuple[int, int]:
        """(qpos address, dof address) of one of the unit's one-dof joints."""
        joint = model.joint(self.name(part))
        return int(joint.qposadr[0]), int(joint.dofadr[0])

    def before_step(self, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        """The scripted part of the physics, run before every ``mj_step`` (none by default)."""

    def face_x_m(self, model: mujoco.MjModel, data: mujoco.MjData) -> float:
        """World x now of the face the robot walks into (the face geom's rear face), as of the last forward pass."""
        g = self.ids.face_geom
        half_depth = float(np.abs(data.geom_xmat[g].reshape(3, 3)[0] * model.geom_size[g]).sum())
        return float(data.geom_xpos[g, 0]) - half_depth

    @abc.abstractmethod
    def resistance_n(self, walking_speed_m_s: float) -> float:
        """The largest force the obstacle resists with while a robot walks on pushing it at
        ``walking_speed_m_s`` [N]; ``math.inf`` where no push makes way through it."""


def damping_from_ratio(ratio: float, stiffness_n_per_m: float, mass_kg: float) -> float:
    """The damping that is ``ratio`` times critical for a spring of the given stiffness on the
    given mass: ``ratio 2 sqrt(k m)`` (in N s/m, or N m s/rad for a torsion spring and inertia)."""
    return ratio * 2.0 * math.sqrt(stiffness_n_per_m * mass_kg)


def uniform_draws(ranges: RangeParams, rng: np.random.Generator) -> dict[str, float]:
    """One uniform draw from every (low, high) field of ``ranges``, in field order, keyed by the
    field's name without its ``_range`` (``stiffness_range_n_per_m`` -> ``stiffness_n_per_m``)."""
    draws = {}
    for field in dataclasses.fields(ranges):
        value = getattr(ranges, field.name)
        if isinstance(value, tuple):
            draws[field.name.replace("_range", "")] = float(rng.uniform(*value))
    return draws
