"""A person: a compliant body (spring and damper) standing on their feet, who, a reaction time
after the robot's hand touches them, holds their ground, steps back and keeps a distance, or
walks away.

The person is two bodies. Their stance (the feet, where they put their weight) is a mocap body:
where it goes is the person's decision, so it is a behaviour, scripted by
:meth:`Person.before_step`, not a reaction force law. Their body, the part the hand touches, is a
child of it on a slide joint along x with a spring and a damper: it gives under the push,
``F = k x + c x_dot`` relative to the stance, and comes back. The body's own acceleration as the
stance moves is the person's doing too, so it is not a force on the spring (a mocap parent
carries the child's relative state unchanged).

The behaviours (:data:`BEHAVIOURS`), each starting the reaction time after the first touch
(a contact force above :attr:`PersonParams.touch_n`):

- ``"hold"``: the stance stays; the body gives only as its spring does.
- ``"step_back"``: one step back of ``step_length_m`` in ``step_duration_s``, on a minimum-jerk
  path (T. Flash and N. Hogan, "The coordination of arm movements", J. Neurosci. 5, 1985: the
  smooth profile of voluntary point-to-point movements), then they stand and keep that distance;
  touched again, they step back again, a reaction time later.
- ``"walk_away"``: they start walking away (+x), at constant acceleration for
  ``start_time_s``, then at ``walk_speed_m_s``, and do not stop.

Parameter ranges (:class:`PersonRanges`):

=============================  ===============  ===================================================
parameter                      range            argument
=============================  ===============  ===================================================
``stiffness_n_per_m``          1 - 10 kN/m      the body's compliance at a push 0.7 m high (hip,
                                                thigh, an adult's abdomen or a child's trunk).
                                                ISO/TS 15066 (2016, Annex A) gives effective
                                                spring constants of body regions for transient
                                                contact: 10 N/mm the abdomen (its softest), 25 the
                                                pelvis, 50 the thigh. A standing body also sways
                                                at its ankles and hips, in series with the tissue,
                                                so softer; the upper end is the abdomen's
                                                10 N/mm, the lower end a choice (15 N gives 15 mm)
``mass_kg``                    20 - 40 kg       the moving mass: ISO/TS 15066's effective mass
                                                of the trunk regions is 40 kg; 20 kg a child or
                                                a slight person (choice)
damping ratio                  0.3 - 1.0        muscle and soft tissue dissipate; the ratio to
                                                critical damping is a choice
``reaction_time_s``            0.2 - 0.5 s      simple reaction times to touch are ~0.15-0.2 s;
                                                compensatory and voluntary steps after an
                                                unexpected perturbation begin within a few
                                                hundred milliseconds (B. E. Maki and W. E.
                                                McIlroy, "The role of limb movements in
                                                maintaining upright stance: the change-in-support
                                                strategy", Phys. Ther. 77, 1997); a deliberate
                                                step back takes longer than a reflex (the span is
                                                a choice within that literature)
``step_length_m``              0.2 - 0.4 m      a step back is shorter than a forward step of
                                                comfortable gait (~0.6-0.7 m) (choice)
``step_duration_s``            0.4 - 0.8 s      about a swing phase of gait (choice)
``walk_speed_m_s``             0.5 - 1.4 m/s    comfortable gait of adults 20-79 years:
                                                1.27-1.46 m/s (R. W. Bohannon, "Comfortable and
                                                maximum walking speed of adults aged 20-79
                                                years", Age Ageing 26, 1997); 0.5 m/s a slow,
                                                frail walker (choice)
``start_time_s``               0.5 s            gait initiation takes about one step (choice)
behaviour                      1 : 1 : 1        hold, step back, walk away (choice)
=============================  ===============  ===================================================
"""

from __future__ import annotations

import dataclasses
import math

import mujoco
import numpy as np

from lipm_push_env.control.gait import minimum_jerk
from lipm_push_env.core.params import Params, RangeParams, bounded

from .unit import ObstacleUnit, contact_force_on, damping_from_ratio, solid_geom, uniform_draws, visual_geom

HOLD = "hold"
STEP_BACK = "step_back"
WALK_AWAY = "walk_away"
BEHAVIOURS = (HOLD, STEP_BACK, WALK_AWAY)
"""What a person does a reaction time after the robot touches them."""
BODY_HALF_SIZE_M = (0.125, 0.2, 0.6)
"""Half depth, width and height of the body the hand touches: 0.25 m deep, 1.2 m of legs, hips
and trunk from 0.1 m up [m]."""


@dataclasses.dataclass(frozen=True)
class PersonParams(Params):
    """A person's compliance, reaction time and what they do after it."""

    behaviour: str = HOLD
    """One of :data:`BEHAVIOURS`."""
    stiffness_n_per_m: float = bounded(3000.0, gt=0, doc="k: the body's spring at the push relative to the stance [N/m]")
    damping_n_s_per_m: float = bounded(400.0, ge=0, doc="c: the body's damping relative to the stance [N s/m]")
    mass_kg: float = bounded(40.0, gt=0, doc="moving mass of the body the hand touches [kg]")
    reaction_time_s: float = bounded(0.3, ge=0, doc="from the first touch to the start of the person's move [s]")
    step_length_m: float = bounded(0.3, gt=0, doc="step_back: length of one step back [m]")
    step_duration_s: float = bounded(0.6, gt=0, doc="step_back: duration of one step back [s]")
    walk_speed_m_s: float = bounded(1.2, gt=0, doc="walk_away: walking speed once under way [m/s]")
    start_time_s: float = bounded(0.5, gt=0, doc="walk_away: time to reach the walking speed (constant acceleration) [s]")
    touch_n: float = bounded(1.0, gt=0, doc="contact force the person notices as a touch [N]")

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.behaviour not in BEHAVIOURS:
            raise ValueError(f"PersonParams.behaviour must be one of {BEHAVIOURS}, got {self.behaviour!r}")

    def retreat_speed_m_s(self) -> float:
        """How fast the person moves away from a robot that keeps touching them, on average: 0
        holding, a step per reaction time and step, or the walking speed [m/s]."""
        if self.behaviour == STEP_BACK:
            return self.step_length_m / (self.reaction_time_s + self.step_duration_s)
        return self.walk_speed_m_s if self.behaviour == WALK_AWAY else 0.0

    def stance_offset_m(self, since_move_s: float) -> float:
        """How far the stance has moved ``since_move_s`` after the move began (the reaction time
        after the touch); for ``step_back``, within the one step [m]."""
        if since_move_s <= 0 or self.behaviour == HOLD:
            return 0.0
        if self.behaviour == STEP_BACK:
            return self.step_length_m * minimum_jerk(since_move_s / self.step_duration_s)
        accel = self.walk_speed_m_s / self.start_time_s
        if since_move_s <= self.start_time_s:
            return 0.5 * accel * since_move_s**2
        return 0.5 * self.walk_speed_m_s * self.start_time_s + self.walk_speed_m_s * (since_move_s - self.start_time_s)


@dataclasses.dataclass(frozen=True)
class PersonRanges(RangeParams):
    """Where persons are drawn from (the module's table gives the sources)."""

    stiffness_range_n_per_m: tuple[float, float] = bounded((1000.0, 10000.0), gt=0, doc="(low, high) k [N/m]")
    mass_range_kg: tuple[float, float] = bounded((20.0, 40.0), gt=0, doc="(low, high) moving mass [kg]")
    damping_ratio_range: tuple[float, float] = bounded((0.3, 1.0), ge=0, doc="(low, high) c over 2 sqrt(k m) (dimensionless)")
    reaction_time_range_s: tuple[float, float] = bounded((0.2, 0.5), ge=0, doc="(low, high) reaction time [s]")
    step_length_range_m: tuple[float, float] = bounded((0.2, 0.4), gt=0, doc="(low, high) step back [m]")
    step_duration_range_s: tuple[float, float] = bounded((0.4, 0.8), gt=0, doc="(low, high) step duration [s]")
    walk_speed_range_m_s: tuple[float, float] = bounded((0.5, 1.4), gt=0, doc="(low, high) walking speed [m/s]")
    hold_weight: float = bounded(1.0, ge=0, doc="relative probability of holding their ground")
    step_back_weight: float = bounded(1.0, ge=0, doc="relative probability of stepping back")
    walk_away_weight: float = bounded(1.0, ge=0, doc="relative probability of walking away")

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.hold_weight + self.step_back_weight + self.walk_away_weight == 0:
            raise ValueError("PersonRanges: at least one of hold_weight, step_back_weight, walk_away_weight must be > 0")

    def draw(self, rng: np.random.Generator) -> PersonParams:
        """One person: each range drawn uniformly, the behaviour by its weight."""
        d = uniform_draws(self, rng)
        weights = np.array([self.hold_weight, self.step_back_weight, self.walk_away_weight])
        behaviour = BEHAVIOURS[int(rng.choice(len(BEHAVIOURS), p=weights / weights.sum()))]
        k, m = d["stiffness_n_per_m"], d["mass_kg"]
        return PersonParams(
            behaviour=behaviour, stiffness_n_per_m=k, damping_n_s_per_m=damping_from_ratio(d["damping_ratio"], k, m),
            mass_kg=m, reaction_time_s=d["reaction_time_s"], step_length_m=d["step_length_m"],
            step_duration_s=d["step_duration_s"], walk_speed_m_s=d["walk_speed_m_s"],
        )


class Person(ObstacleUnit):
    """A compliant body on a scripted stance."""

    kind = "person"
    model_family = "full"  # k d + c v on the body until the stance moves (F0 = 0)
    params_type = PersonParams
    ranges_type = PersonRanges
    touch_geoms = ("body",)

    def add_to(self, spec: mujoco.MjSpec, face_x_m: float) -> None:
        p = self.params
        depth, width, height = BODY_HALF_SIZE_M
        stance = spec.worldbody.add_body(name=self.name("stance"), mocap=True, pos=[face_x_m + depth, 0.0, 0.0])
        body = stance.add_body(name=self.name("torso"))
        body.add_joint(
            name=self.name("x"), type=mujoco.mjtJoint.mjJNT_SLIDE, axis=[1.0, 0.0, 0.0],
            stiffness=p.stiffness_n_per_m, damping=p.damping_n_s_per_m, springref=0.0,
        )
        z = 0.1 + height
        solid_geom(body, self.name("body"), BODY_HALF_SIZE_M, p.mass_kg, (0.55, 0.3, 0.45, 1.0), pos=(0.0, 0.0, z))
        visual_geom(body, self.name("head"), mujoco.mjtGeom.mjGEOM_SPHERE, (0.11, 0, 0), (0.9, 0.75, 0.6, 1.0), pos=(0.0, 0.0, z + height + 0.13))
        for side, y in (("left_foot", 0.1), ("right_foot", -0.1)):
            visual_geom(stance, self.name(side), mujoco.mjtGeom.mjGEOM_BOX, (0.13, 0.05, 0.04), (0.2, 0.2, 0.2, 1.0), pos=(0.0, y, 0.04))

    def bind(self, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        super().bind(model, data)
        self.qpos, _ = self.joint_address(model, "x")
        self.mocap = int(model.body(self.name("stance")).mocapid[0])
        self.home_x_m = float(model.body(self.name("stance")).pos[0])
        self.touched_at_s: float | None = None
        """Time of the touch the person is reacting to now (None: no touch to react to)."""
        self._base_x_m = self.home_x_m
        data.mocap_pos[self.mocap, 0] = self.home_x_m

    def deflection_m(self, data: mujoco.MjData) -> float:
        """How far the body is pushed back from its stance [m]."""
        return float(data.qpos[self.qpos])

    def stance_x_m(self, data: mujoco.MjData) -> float:
        """World x of the stance now [m]."""
        return float(data.mocap_pos[self.mocap, 0])

    def before_step(self, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        p = self.params
        if p.behaviour == HOLD:
            return
        if self.touched_at_s is None:
            if abs(contact_force_on(model, data, self.ids.geoms)[0]) <= p.touch_n:
                return
            self.touched_at_s = float(data.time)
        since = data.time - self.touched_at_s - p.reaction_time_s
        offset = p.stance_offset_m(since)
        data.mocap_pos[self.mocap, 0] = self._base_x_m + offset
        if p.behaviour == STEP_BACK and since >= p.step_duration_s:
            self._base_x_m += offset
            self.touched_at_s = None

    def resistance_n(self, walking_speed_m_s: float) -> float:
        """A person who holds their ground, or moves away no faster than the robot walks, resists
        a robot that walks on without bound (their spring takes the robot's travel): ``math.inf``.
        One who moves away faster resists with their spring and damper over the reaction time,
        before they move: ``k v t_r + c v`` [N]."""
        p = self.params
        if p.retreat_speed_m_s() <= walking_speed_m_s:
            return math.inf
        return (p.stiffness_n_per_m * p.reaction_time_s + p.damping_n_s_per_m) * walking_speed_m_s
