"""A door: a hinged panel with a closer (a torsion spring with preload and a damper) and, in
some, a latch that holds up to a breakaway force and then lets go: a wall until it opens.

The panel turns on a hinge joint about a vertical axis at the lever arm ``r`` to the side of the
line the robot pushes along (+x at the hands' height), opening away from the robot. Its closer is
the joint's spring, pre-loaded: ``springref = -tau_0 / k``, so the spring's torque at the angle
theta is ``tau_0 + k theta`` and at rest the door is held shut against its frame (the joint's
lower limit, 0) with ``tau_0``. The joint's upper limit is the door stop. A hydraulic closer damps
the closing swing and lets the door open almost freely (its check valve), so the damping of the
joint is switched by :meth:`Door.before_step` with the sign of the door's speed: the closing
damping while it closes, the opening damping while it opens.

The latch is an equality constraint that locks the hinge at 0. A ball or roller catch, a
magnetic catch or a tight seal holds a door up to a force and then lets go at once: an event
MuJoCo has no element for, so it is scripted: before every step :meth:`Door.before_step` reads the
torque the lock held at the last step and releases it (``data.eq_active``) once that torque, on
the side that holds the door shut against a push, exceeds the latch's holding torque; it engages
again when the door swings back shut. A latched door holds the push ``F`` at the lever arm ``r``
while ``F r <= tau_0 + tau_latch``: its breakaway force at the hand is
``(tau_0 + tau_latch) / r``.

A frictionless push along x at the distance ``r`` from the hinge, by a hand of radius rho on a
panel of half thickness t, touches the panel at ``s = (r - (t + rho) sin theta) / cos theta``
from the hinge, so (virtual work) the hand's travel and the force it pushes with are

    dx / dtheta = (r - e sin theta) / cos^2 theta,    F = tau(theta, theta_dot) cos^2 theta / (r - e sin theta),

with ``e = t + rho`` and ``tau = tau_0 + k theta + c theta_dot``: the push needed falls as the door
opens, the hand sliding out along the panel (:meth:`Door.push_force_n`).

Parameter ranges (:class:`DoorRanges`). Opening forces are the standards' figures scaled by body
mass to this robot: a 35.6 kg robot is about half of a 70 kg adult (:data:`FORCE_SCALE`), and the
forces a body can push with, as the forces the standards let a door ask of a person, go with the
body's weight. Lengths (door sizes) are not scaled: the robot walks among real doors.

=============================  ===============  ===================================================
parameter                      range            argument
=============================  ===============  ===================================================
``panel_width_m``              0.80 - 0.95 m    interior leaves; the ADA's 32 in (815 mm) clear
                                                opening (2010 ADA Standards 404.2.3) needs about
                                                0.86 m of leaf (choice around it)
lever arm / width              0.4 - 0.8        where along the panel the robot's midline meets it,
                                                from mid-leaf to where the outer hand (0.12 m
                                                further out) still meets the panel short of its
                                                leading edge (choice; 0.8 keeps both hands on
                                                the narrowest leaf)
edge force                     2 - 15.3 N       ``tau_0 / width``, the opening force at the
                                                leading edge. ADA 404.2.9 (and ICC A117.1): at
                                                most 5 lbf (22.2 N) to open an interior hinged
                                                door, without the latch; the UK's Approved
                                                Document M (vol. 2, 2.13): at most 30 N at the
                                                leading edge from 0 to 30 deg. Scaled by 0.51:
                                                11.3 N and 15.3 N. The low end is a door without
                                                a closer, its hinges and seals only (choice)
closer's rise                  1.2 - 2.0        the closer's moment at 90 deg over ``tau_0``: a
                                                rack-and-pinion closer's spring is compressed
                                                further as the door opens, so its moment rises
                                                with the angle (EN 1154 rates a closer by its
                                                closing moment near closed and bounds its opening
                                                moment); the factor is a choice
closing time                   5 - 10 s         from 90 to 12 deg. ADA 404.2.8.1: a closer takes
                                                at least 5 s; 10 s a slow one (choice). The
                                                closing damping is derived from it (quasi-static:
                                                ``c ln((tau_0 + k 90deg) / (tau_0 + k 12deg)) / k``)
opening / closing damping      0 - 0.1          the check valve lets the fluid by as the door
                                                opens (choice)
latched                        half the doors   choice
latch edge force               3 - 25 N         ``tau_latch / width``: no standard bounds it (the
                                                ADA leaves the force to release a latch out of
                                                404.2.9); catches are sold adjustable. A choice
                                                across f_max = 15 N, so that some latches the
                                                robot can break and some it cannot
``panel_mass_kg``              15 - 40 kg       hollow-core to solid-core leaves (choice)
=============================  ===============  ===================================================
"""

from __future__ import annotations

import dataclasses
import math

import mujoco
import numpy as np

from lipm_push_env.core.params import Params, RangeParams, bounded

from .unit import HAND_HALF_SPAN_M, HAND_RADIUS_M, STIFF_SOLIMP, STIFF_SOLREF, ObstacleUnit, solid_geom, spec_angle, uniform_draws, visual_geom

FORCE_SCALE = 35.6 / 70.0
"""Standards' opening forces to this robot's: its mass over a 70 kg adult's (a round figure, a choice)."""
PANEL_HALF_THICKNESS_M = 0.02
"""Half thickness of the panel: interior leaves are 35-45 mm [m]."""
PANEL_HEIGHT_M = 2.0
"""Height of the panel [m]."""
FLOOR_GAP_M = 0.01
"""Gap under the panel [m]."""
OPEN_RANGE_RAD = math.pi / 2
"""The door stop: the panel opens at most 90 degrees [rad]."""
LATCH_ENGAGE_RAD = 1e-3
"""A released latch engages again when the closing door comes within this angle of shut [rad]."""
CLOSING_ANGLES_RAD = (math.pi / 2, math.radians(12.0))
"""The swing over which ADA 404.2.8.1 times a closer: from 90 deg to 12 deg [rad]."""


@dataclasses.dataclass(frozen=True)
class DoorParams(Params):
    """A hinged door with a closer and, if ``latch_nm`` > 0, a latch."""

    panel_width_m: float = bounded(0.85, gt=0, doc="width of the panel, hinge to leading edge [m]")
    lever_arm_m: float = bounded(0.6, gt=0, doc="r: distance from the hinge axis to the line the robot pushes along [m]")
    panel_mass_kg: float = bounded(25.0, gt=0, doc="mass of the panel [kg]")
    closer_preload_nm: float = bounded(5.0, ge=0, doc="tau_0: the closer's moment holding the door shut [N m]")
    closer_stiffness_nm_per_rad: float = bounded(3.0, gt=0, doc="k: the rise of the closer's moment with the opening angle [N m/rad]")
    opening_damping_nm_s_per_rad: float = bounded(0.5, ge=0, doc="the closer's damping while the door opens [N m s/rad]")
    closing_damping_nm_s_per_rad: float = bounded(15.0, ge=0, doc="the closer's damping while the door closes [N m s/rad]")
    latch_nm: float = bounded(0.0, ge=0, doc="tau_latch: torque the latch holds beyond the preload before it lets go; 0: no latch [N m]")

    def __post_init__(self) -> None:
        super().__post_init__()
        reach = HAND_HALF_SPAN_M + HAND_RADIUS_M
        if self.lever_arm_m > self.panel_width_m - reach:
            raise ValueError(
                f"DoorParams.lever_arm_m must be at most panel_width_m - {reach} "
                f"({self.panel_width_m - reach!r}): both hands, {HAND_HALF_SPAN_M} m to either side of it, must meet "
                f"the panel, got {self.lever_arm_m!r}"
            )

    def closer_torque_nm(self, angle_rad: float, angular_speed_rad_s: float = 0.0) -> float:
        """The closer's moment against opening at ``angle_rad`` and ``angular_speed_rad_s``:
        ``tau_0 + k theta`` plus the damping of the swing's direction [N m]."""
        damping = self.opening_damping_nm_s_per_rad if angular_speed_rad_s >= 0 else self.closing_damping_nm_s_per_rad
        return self.closer_preload_nm + self.closer_stiffness_nm_per_rad * angle_rad + damping * angular_speed_rad_s

    @property
    def breakaway_n(self) -> float:
        """The push at the lever arm that opens the shut door: ``(tau_0 + tau_latch) / r`` [N]."""
        return (self.closer_preload_nm + self.latch_nm) / self.lever_arm_m


@dataclasses.dataclass(frozen=True)
class DoorRanges(RangeParams):
    """Where doors are drawn from (the module's table gives the sources)."""

    panel_width_range_m: tuple[float, float] = bounded((0.80, 0.95), gt=0, doc="(low, high) panel width [m]")
    lever_fraction_range: tuple[float, float] = bounded((0.4, 0.8), gt=0, le=1, doc="(low, high) lever arm over panel width (dimensionless)")
    panel_mass_range_kg: tuple[float, float] = bounded((15.0, 40.0), gt=0, doc="(low, high) panel mass [kg]")
    edge_force_range_n: tuple[float, float] = bounded((2.0, 30.0 * FORCE_SCALE), ge=0, doc="(low, high) tau_0 / panel width: the opening force at the leading edge [N]")
    closer_rise_range: tuple[float, float] = bounded((1.2, 2.0), gt=1, doc="(low, high) closer moment at 90 deg over tau_0 (dimensionless)")
    closing_time_range_s: tuple[float, float] = bounded((5.0, 10.0), gt=0, doc="(low, high) time the closer takes from 90 to 12 deg [s]")
    opening_damping_fraction_range: tuple[float, float] = bounded((0.0, 0.1), ge=0, doc="(low, high) opening over closing damping (dimensionless)")
    latch_edge_force_range_n: tuple[float, float] = bounded((3.0, 25.0), ge=0, doc="(low, high) tau_latch / panel width [N]")
    latched_probability: float = bounded(0.5, ge=0, le=1, doc="probability that a door has a latch")

    def draw(self, rng: np.random.Generator) -> DoorParams:
        """One door: each range drawn uniformly, the damping from the closing time."""
        d = uniform_draws(self, rng)
        width = d["panel_width_m"]
        preload = d["edge_force_n"] * width
        stiffness = (d["closer_rise"] - 1.0) * preload / OPEN_RANGE_RAD
        closing = closing_damping(preload, stiffness, d["closing_time_s"])
        latched = rng.uniform() < self.latched_probability
        return DoorParams(
            panel_width_m=width, lever_arm_m=min(d["lever_fraction"] * width, width - HAND_HALF_SPAN_M - HAND_RADIUS_M),
            panel_mass_kg=d["panel_mass_kg"], closer_preload_nm=preload, closer_stiffness_nm_per_rad=stiffness,
            opening_damping_nm_s_per_rad=d["opening_damping_fraction"] * closing, closing_damping_nm_s_per_rad=closing,
            latch_nm=d["latch_edge_force_n"] * width if latched else 0.0,
        )


def closing_damping(preload_nm: float, stiffness_nm_per_rad: float, closing_time_s: float) -> float:
    """The damping that closes the door from 90 to 12 degrees in ``closing_time_s`` with the
    spring ``tau_0 + k theta`` and no inertia: ``c dtheta/dt = -(tau_0 + k theta)`` integrates
    to ``t = (c / k) ln((tau_0 + k theta_90) / (tau_0 + k theta_12))`` [N m s/rad]."""
    wide, narrow = (preload_nm + stiffness_nm_per_rad * a for a in CLOSING_ANGLES_RAD)
    return closing_time_s * stiffness_nm_per_rad / math.log(wide / narrow)


class Door(ObstacleUnit):
    """A panel on a pre-loaded, damped hinge with a door stop and, if latched, a breakaway lock."""

    kind = "door"
    model_family = "full"  # near shut the push is (tau_0 + k theta + c theta_dot) / r with theta ~ d / r: F0 + k d + c v
    params_type = DoorParams
    ranges_type = DoorRanges
    touch_geoms = ("panel",)

    def add_to(self, spec: mujoco.MjSpec, face_x_m: float) -> None:
        p = self.params
        t = PANEL_HALF_THICKNESS_M
        z = FLOOR_GAP_M + PANEL_HEIGHT_M / 2
        hinge = spec.worldbody.add_body(name=self.name("body"), pos=[face_x_m + t, -p.lever_arm_m, z])
        hinge.add_joint(
            name=self.name("hinge"), type=mujoco.mjtJoint.mjJNT_HINGE, axis=[0.0, 0.0, -1.0],
            stiffness=p.closer_stiffness_nm_per_rad,
            springref=spec_angle(spec, -p.closer_preload_nm / p.closer_stiffness_nm_per_rad),
            damping=p.opening_damping_nm_s_per_rad,
            limited=mujoco.mjtLimited.mjLIMITED_TRUE, range=[0.0, spec_angle(spec, OPEN_RANGE_RAD)],
            solref_limit=list(STIFF_SOLREF), solimp_limit=list(STIFF_SOLIMP),
        )
        half = (t, p.panel_width_m / 2, PANEL_HEIGHT_M / 2)
        solid_geom(hinge, self.name("panel"), half, p.panel_mass_kg, (0.62, 0.45, 0.3, 1.0), pos=(0.0, p.panel_width_m / 2, 0.0))
        handle = (-t - 0.03, p.panel_width_m - 0.07, 1.0 - z)
        visual_geom(hinge, self.name("handle"), mujoco.mjtGeom.mjGEOM_SPHERE, (0.025, 0, 0), (0.8, 0.8, 0.75, 1.0), pos=handle)
        frame = spec.worldbody.add_body(name=self.name("frame"), pos=[face_x_m + t, -p.lever_arm_m, z])
        for side, y in (("jamb_hinge", -0.03), ("jamb_edge", p.panel_width_m + 0.03)):
            visual_geom(frame, self.name(side), mujoco.mjtGeom.mjGEOM_BOX, (0.06, 0.03, half[2] + 0.03), (0.9, 0.9, 0.88, 1.0), pos=(0.0, y, 0.0))
        lock = spec.add_equality(name=self.name("latch"), type=mujoco.mjtEq.mjEQ_JOINT, name1=self.name("hinge"))
        lock.active = p.latch_nm > 0
        lock.solref = list(STIFF_SOLREF)
        lock.solimp = list(STIFF_SOLIMP)

    def bind(self, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        super().bind(model, data)
        self.qpos, self.dof = self.joint_address(model, "hinge")
        self.latch = int(model.equality(self.name("latch")).id)
        self.body = int(model.body(self.name("body")).id)
        data.eq_active[self.latch] = self.params.latch_nm > 0

    def angle_rad(self, data: mujoco.MjData) -> float:
        """The door's opening angle [rad]."""
        return float(data.qpos[self.qpos])

    def face_x_m(self, model: mujoco.MjModel, data: mujoco.MjData) -> float:
        """World x now of the panel's rear face on the line the robot pushes along (y = 0) [m]."""
        angle = self.angle_rad(data)
        t = PANEL_HALF_THICKNESS_M
        along = (self.params.lever_arm_m - t * math.sin(angle)) / math.cos(angle)
        return float(data.xpos[self.body, 0]) - t * math.cos(angle) + along * math.sin(angle)

    def latched(self, data: mujoco.MjData) -> bool:
        """Whether the latch holds the door now."""
        return bool(data.eq_active[self.latch])

    def latch_torque_nm(self, data: mujoco.MjData) -> float:
        """Torque the latch held the door shut with at the last step (> 0 against a push that
        opens it; 0 while released) [N m]. The lock's one constraint row has the Jacobian +1 on
        the hinge (its residual is the angle), so its force is that torque, of opposite sign.
        MuJoCo puts the ``data.ne`` equality rows first, so only those are searched."""
        ids, forces = data.efc_id, data.efc_force
        return -sum(forces.item(i) for i in range(data.ne) if ids.item(i) == self.latch)

    def before_step(self, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        p = self.params
        speed = data.qvel[self.dof]
        closing = speed < 0
        model.dof_damping[self.dof] = p.closing_damping_nm_s_per_rad if closing else p.opening_damping_nm_s_per_rad
        if p.latch_nm <= 0:
            return
        if data.eq_active[self.latch]:
            if self.latch_torque_nm(data) > p.latch_nm:
                data.eq_active[self.latch] = False
        elif closing and data.qpos[self.qpos] <= LATCH_ENGAGE_RAD:
            data.eq_active[self.latch] = True

    def push_force_n(self, angle_rad: float, hand_speed_m_s: float = 0.0, hand_radius_m: float = HAND_RADIUS_M) -> float:
        """The force a frictionless hand pushing along x at the lever arm must apply to hold the
        door at ``angle_rad`` while the hand moves on at ``hand_speed_m_s`` (the module's
        closed form, inertia left out) [N]."""
        lever = self.params.lever_arm_m - (PANEL_HALF_THICKNESS_M + hand_radius_m) * math.sin(angle_rad)
        ratio = math.cos(angle_rad) ** 2 / lever
        return self.params.closer_torque_nm(angle_rad, hand_speed_m_s * ratio) * ratio

    def resistance_n(self, walking_speed_m_s: float) -> float:
        """The larger of the latch's breakaway (if latched) and the largest push needed to swing the
        door open to its stop at the walking speed (:meth:`push_force_n` over the swing) [N]."""
        swing = max(self.push_force_n(a, walking_speed_m_s) for a in np.linspace(0.0, OPEN_RANGE_RAD, 901))
        return max(swing, self.params.breakaway_n if self.params.latch_nm > 0 else 0.0)
