"""The loop that runs the biped: physics, the reaction-force observers, the controller, measurements.

One :meth:`Simulation.advance` is one control period: the robot senses (its joint state, COM and
the observers' force estimate), the controller computes commands, MuJoCo integrates the period in
two calls, ``mj_step(..., nstep=n - 1)`` and one more timestep (the only Python in between keeps
the joint velocities the observers differentiate from), and the observers update from the motion.
It then measures what scripts and the environment report: the ZMP and its margin from the foot
contact sensors, whether the robot fell, whether a robot geom other than the hands touches the
obstacle, and the true hand-obstacle contact force (evaluation only: the controller never sees it).
:meth:`Simulation.advance_checked` runs the same period and checks only the ZMP margin, the
collision and the fall, for the periods inside an env step whose full measurement nobody reads.

MuJoCo computes positions, contacts and the COM at the start of each physics step, so after
``mj_step`` they describe the state one timestep before ``data.time``; ``Measurement.time_s``
is stamped so.
"""

from __future__ import annotations

import copy
import math
import time
from collections.abc import Sequence
from typing import Any, NamedTuple

import mujoco
import numpy as np

from lipm_push_env.control.controller import (
    ActuatorCommand,
    BipedController,
    ControllerStatus,
    LoopArrays,
    RobotState,
)
from lipm_push_env.control.gait import WalkPlan
from lipm_push_env.control.observer import ReactionForceObserver
from lipm_push_env.robot.model import biped_spec, build_model, configure_obstacle, obstacle_face_x
from lipm_push_env.robot.names import SIDES

_SENSORS_OFF = int(mujoco.mjtDisableBit.mjDSBL_SENSOR)
from lipm_push_env.core.params import (
    ArmParams,
    GaitParams,
    ObstacleParams,
    Params,
    PushParams,
    ServoParams,
    SimParams,
    TrackingParams,
)

from .obstacles.stage import Stage, has_script
from .randomize import NOMINAL, NominalModel, Perturbation, Sensing, apply_physics

SETTLE_S = 0.1
"""Time the robot stands on its soles before the run's clock starts, so that it starts loaded."""


class Measurement(NamedTuple):
    """What one control period ended with (world frame, SI units)."""

    time_s: float
    com_x_m: float
    com_z_m: float
    com_vx_m_s: float
    zmp_x_m: float
    """ZMP from the foot contact sensors (nan with no foot on the floor)."""
    support_m: tuple[float, float]
    """Rear and front edge of the soles in contact."""
    zmp_margin_m: float
    """Distance from the ZMP to the nearest edge of the support (negative outside, -inf in the air)."""
    fell: bool
    collided: bool
    """A robot geom other than the hands touches the obstacle."""
    push_force_est_n: float
    """Both hands' push as the observers estimate it (+x forward) [N]."""
    push_force_true_n: float
    """Both hands' push from the contact forces with the obstacle [N]."""
    hand_x_base_m: float
    """Left arm tip in the pelvis frame (x forward of the hip axis) [m]."""
    hand_z_base_m: float
    obstacle_x_m: float
    """World x of the obstacle's rear face."""
    pitch_rad: float


def with_sensed_estimates(measurement: Measurement, sensed) -> Measurement:
    """``measurement`` with its COM state and push estimate replaced by those the robot sensed
    (a :class:`~lipm_push_env.control.controller.RobotState`)."""
    return measurement._replace(
        com_x_m=sensed.com_x_m, com_z_m=sensed.com_z_m, com_vx_m_s=sensed.com_vx_m_s,
        push_force_est_n=sensed.push_force_est_n,
    )


class PeriodLog:
    """One row per control period of a run, read back as numpy arrays under the names recorded.

    A row is a :class:`Measurement` (every field, under its own name), the fields of the
    controller's :class:`~lipm_push_env.control.controller.ControllerStatus` named in ``status_fields``
    (under theirs), and any further values the caller names in :meth:`append` (the same names
    in every row). :meth:`arrays` stacks each column: tuple fields such as ``support_m`` become
    (n, 2) arrays, enums object arrays. Values are kept as given until then, so an array that the
    simulation overwrites must be passed as a copy (``data.qpos[index_array]`` is one).
    """

    def __init__(self, status_fields: Sequence[str] = ()):
        status_fields = tuple(status_fields)
        unknown = [name for name in status_fields if name not in ControllerStatus._fields]
        if unknown:
            raise ValueError(f"status_fields {unknown} are not ControllerStatus fields {ControllerStatus._fields}")
        taken = [name for name in status_fields if name in Measurement._fields]
        if taken:
            raise ValueError(f"status_fields {taken} are Measurement fields too: the log would hold two columns of one name")
        self.status_fields = status_fields
        self._extras: tuple[str, ...] | None = None
        self._rows: list[tuple] = []

    def __len__(self) -> int:
        return len(self._rows)

    def append(self, measurement: Measurement, status: ControllerStatus | None = None, **extras: Any) -> None:
        """Record one period: its measurement, the controller's status after it (needed when
        ``status_fields`` names any) and the caller's named values."""
        if self._extras is None:
            taken = [name for name in extras if name in Measurement._fields or name in self.status_fields]
            if taken:
                raise ValueError(f"extra values {taken} would shadow Measurement or status fields of the same name")
            self._extras = tuple(extras)
        elif tuple(extras) != self._extras:
            raise ValueError(f"every row needs the extra values {list(self._extras)}, got {list(extras)}")
        if self.status_fields and status is None:
            raise ValueError(f"the log records status fields {list(self.status_fields)}: pass the controller's status")
        self._rows.append((*measurement, *(getattr(status, name) for name in self.status_fields), *extras.values()))

    def arrays(self) -> dict[str, np.ndarray]:
        """Column name -> its values over the periods recorded, in order."""
        names = (*Measurement._fields, *self.status_fields, *(self._extras or ()))
        columns = list(zip(*self._rows)) or [()] * len(names)
        return {name: np.array(column) for name, column in zip(names, columns)}


def place_standing(model: mujoco.MjModel, data: mujoco.MjData, controller: BipedController) -> None:
    """Reset ``data`` to the plan's standing posture at t = 0, loaded on the soles, clock at 0.

    The posture is placed with the soles just touching the floor, held for :data:`SETTLE_S`
    so that the contacts carry the robot's weight, and the clock is then set back to zero. The
    obstacle stays where it is.
    """
    b = controller.biped
    obstacle = data.qpos[b.obstacle_qpos]
    mujoco.mj_resetData(model, data)
    data.qpos[:] = controller.initial_qpos(0.0)
    data.qpos[b.obstacle_qpos] = obstacle
    mujoco.mj_forward(model, data)
    controller.reset(0.0)
    hold = controller.step(RobotState.read(b, data))
    ActuatorCommand(hold.leg_setpoint, np.zeros_like(hold.leg_setpoint_rate), hold.arm_torque).apply(b, data)
    mujoco.mj_step(model, data, nstep=round(SETTLE_S / model.opt.timestep))
    data.time = 0.0
    controller.reset(0.0)


class Simulation:
    """The biped, its plan, controller and observers, stepped one control period at a time.

    Args:
        n_steps: walking steps of the plan (it starts from standing and ends with a stop).
        gait, servo, arm, sim, tracking, push: the parameter sets.
        residual_scope: where the controller reads its residual
            (:data:`~lipm_push_env.control.controller.RESIDUAL_SCOPES`).
        obstacle_units: the obstacle kinds of :data:`~lipm_push_env.sim.obstacles.KINDS` the model
            hosts beside the biped's own obstacle (a :class:`~lipm_push_env.sim.obstacles.stage.Stage`);
            none by default.
    """

    def __init__(
        self,
        n_steps: int,
        gait: GaitParams = GaitParams(),
        servo: ServoParams = ServoParams(),
        arm: ArmParams = ArmParams(),
        sim: SimParams = SimParams(),
        tracking: TrackingParams = TrackingParams(),
        push: PushParams = PushParams(),
        residual_scope: str = "contact",
        obstacle_units: tuple[str, ...] = (),
    ):
        self.params = {"gait": gait, "servo": servo, "arm": arm, "sim": sim, "tracking": tracking, "push": push}
        self.stage = Stage(biped_spec, tuple(obstacle_units)) if obstacle_units else None
        """The obstacle units the model hosts (None: the biped's own obstacle only)."""
        self.model = build_model(servo, arm, sim, None if self.stage is None else self.stage.add_to)
        self.data = mujoco.MjData(self.model)
        if self.stage is not None:
            self.stage.bind(self.model, self.data)
        self._script = None
        """The active obstacle unit, where it has a scripted part to run before every physics step."""
        self.n_steps = int(n_steps)
        """Walking steps of every plan it walks (:meth:`set_gait` makes another of as many)."""
        self.plan = WalkPlan(gait, self.n_steps)
        self.controller = BipedController(self.model, self.plan, gait, arm, sim, tracking, push, residual_scope)
        self._first_warm_start = self.controller.solver.warm_start
        self.biped = b = self.controller.biped
        self.tracking = tracking
        self.nstep = sim.steps_per_control
        self.period_s = self.controller.period_s
        self.observers = [
            ReactionForceObserver(self.model, b.arm_dof[2 * i: 2 * i + 2], b.hand_sites[side], push.observer_time_constant_s)
            for i, side in enumerate(SIDES)
        ]
        hands = set(b.hand_geoms.values())
        self._obstacle_geoms = frozenset((int(b.obstacle_geom),) + (() if self.stage is None else tuple(self.stage.geoms)))
        """Geoms of every obstacle the model holds (parked ones touch nothing)."""
        self._body_geoms = frozenset(int(g) for g in b.robot_geoms if g not in hands)
        self._hand_geoms = frozenset(int(g) for g in hands)
        self._force6 = np.zeros(6)
        self._push_est = 0.0
        self._pitch_qpos = int(b.root_qpos[2])
        self._feet = tuple((b.foot_contact_adr[side], b.sole_geoms[side]) for side in SIDES)
        self._hand_site = int(b.hand_sites[SIDES[0]])
        # self.data stays the same object for good (restore copies into it): its views are taken once.
        self._arrays = LoopArrays.of(b, self.data)
        self._geom_xpos, self._site_xpos, self._xpos = self.data.geom_xpos, self.data.site_xpos, self.data.xpos
        self._half_sole = 0.5 * b.sole_length_m
        self._other_observers = tuple(self.observers[1:])
        """The observers after the first, which take its M(q) qdd."""
        self._nominal = NominalModel.of(self.model, b)
        self.perturbation = NOMINAL
        """The robot's physics and sensing perturbations (:meth:`perturb`); nominal by default."""
        self._sensing: Sensing | None = None
        self.sensed: RobotState | None = None
        """What the controller received at its last update (the estimates as perturbed)."""
        self.physics_wall_s = 0.0
        """Wall time spent in ``mj_step`` by :meth:`advance` [s]."""
        self.control_wall_s = 0.0
        """Wall time :meth:`advance` spent outside ``mj_step`` [s]."""

    # -- set-up ------------------------------------------------------------------------------

    def configure_obstacle(self, obstacle: ObstacleParams, unit: tuple[str, Params, float] | None = None) -> None:
        """Kind, mass, friction, damping and place of the obstacle for the next run; or, with
        ``unit`` = (kind, params, face x), the hosted obstacle unit of that kind (:attr:`stage`)
        there, the biped's own obstacle then of kind "none"."""
        if unit is not None and self.stage is None:
            raise ValueError(f"obstacle kind {unit[0]!r} needs a simulation that hosts it (obstacle_units)")
        configure_obstacle(self.model, self.data, ObstacleParams(kind="none") if unit is not None else obstacle)
        if self.stage is not None:
            active = self.stage.configure(*(unit or (None,)))
            self._script = active if has_script(active) else None
            mujoco.mj_forward(self.model, self.data)

    @property
    def obstacle_unit(self):
        """The hosted obstacle unit in front of the robot this run (None: the biped's own obstacle)."""
        return None if self.stage is None else self.stage.active

    def perturb(self, perturbation: Perturbation, rng: np.random.Generator) -> None:
        """Apply ``perturbation`` from now on: the physics (:func:`~lipm_push_env.sim.randomize.apply_physics`),
        the observers' model (they keep the nominal one) and the sensing, its noise drawn from ``rng``
        (in blocks: call :meth:`settle_noise` before drawing from ``rng`` elsewhere during the run).
        Call it at a reset, after :meth:`restore` and :meth:`configure_obstacle`."""
        self.settle_noise()
        apply_physics(self.model, self._nominal, perturbation)
        for observer in self.observers:
            observer.dynamics_scale = 1.0 / perturbation.robot_mass_scale
        self.perturbation = perturbation
        self._sensing = None if perturbation.senses_exactly else Sensing(perturbation, self.period_s, rng)
        self.controller.restart_tare()  # the estimate the tare measured is gone with the old sensing
        mujoco.mj_forward(self.model, self.data)

    def settle_noise(self) -> None:
        """Put the sensing's generator where one noise draw per update would have left it
        (:meth:`~lipm_push_env.sim.randomize.Sensing.settle`); nothing to do without sensing noise."""
        if self._sensing is not None:
            self._sensing.settle()

    def set_gait(self, gait: GaitParams) -> None:
        """Walk the next run from standing on ``gait`` (its stride and step period; the COG height
        stays) as a simulation built for it would: a new plan of :attr:`n_steps` steps, which the
        controller follows from :meth:`reset_standing` on, its posture solver starting from where
        it first started. A :meth:`restore` goes back to the snapshot's plan and gait."""
        self.plan = WalkPlan(gait, self.n_steps)
        self.controller.follow(self.plan)
        self.controller.solver.warm_start = self._first_warm_start
        self.params["gait"] = gait

    def reset_standing(self) -> None:
        """The plan's standing posture at t = 0, loaded on the soles, clock at 0, no contact."""
        place_standing(self.model, self.data, self.controller)
        for observer in self.observers:
            observer.reset(self.data)
        self._push_est = 0.0
        self.sensed = None

    def snapshot(self) -> dict:
        """Everything :meth:`restore` needs to continue from now: physics, plan, controller, observers."""
        return {
            "data": copy.deepcopy(self.data),
            "controller": self.controller.snapshot(),
            "observers": [o.snapshot() for o in self.observers],
            "push_est": self._push_est,
            "sensed": self.sensed,
            "stage": None if self.stage is None else self.stage.snapshot(),
        }

    def restore(self, snapshot: dict) -> None:
        """Continue from a :meth:`snapshot` of this simulation exactly as it would have gone on.

        The saved state is copied into ``self.data`` (``mj_copyData``): the MjData object stays
        the same, so references to it (``env.unwrapped.data``, a viewer) remain live.
        """
        mujoco.mj_copyData(self.data, self.model, snapshot["data"])
        self.controller.restore(snapshot["controller"])
        self.plan = self.controller.plan
        self.params["gait"] = self.plan.gait
        for observer, saved in zip(self.observers, snapshot["observers"]):
            observer.restore(saved)
        self._push_est = snapshot["push_est"]
        self.sensed = snapshot["sensed"]
        if self.stage is not None:
            self.stage.restore(snapshot["stage"])
            self._script = self.stage.active if has_script(self.stage.active) else None

    def hand_front_x(self) -> float:
        """World x of the front of the (left) hand now."""
        return self._site_xpos.item(self._hand_site, 0) + self.biped.hand_radius_m

    def front_surface_x(self) -> float:
        """World x of the robot's front surface (its site) now."""
        return self._site_xpos.item(self.biped.front_surface_site, 0)

    def run_until(self, t_s: float) -> Measurement | None:
        """Advance whole control periods until the clock reaches ``t_s``; the last measurement."""
        measurement = None
        while self.data.time < t_s - 1e-9:
            measurement = self.advance()
        return measurement

    # -- the loop ----------------------------------------------------------------------------

    def sense(self) -> RobotState:
        """What the robot measures now (the observers' estimate from the last period included),
        through the perturbation's sensing; kept in :attr:`sensed`. Where the sensing adds an
        impact pulse, the physics' contacts tell it when a hand first touches the obstacle."""
        state = RobotState.read(self.biped, self.data, self._push_est, self._arrays)
        sensing = self._sensing
        if sensing is not None:
            if sensing.awaits_touch and self._hand_touches_obstacle():
                sensing.touch(state.time_s)
            state = sensing.sense(state)
        self.sensed = state
        return state

    def _hand_touches_obstacle(self) -> bool:
        """A hand geom is in contact with an obstacle now."""
        obstacles, hands = self._obstacle_geoms, self._hand_geoms
        return any(
            (g1 in obstacles and g2 in hands) or (g2 in obstacles and g1 in hands) for g1, g2 in self.data.contact.geom.tolist()
        )

    def advance(self) -> Measurement:
        """Run one control period and measure its end.

        Wall time spent in the physics and in the rest (sensing, controller, observers,
        measuring) accumulates in :attr:`physics_wall_s` and :attr:`control_wall_s`.
        """
        tick = self._run_period()
        measurement = self.measure()
        self.control_wall_s += time.perf_counter() - tick
        return measurement

    def advance_checked(self) -> tuple[float, bool, bool]:
        """Run one control period and check only what ends an episode at its end: (ZMP margin,
        a body collision with the obstacle, a fall), as :meth:`measure` would report them.

        For the periods inside one env step, whose full measurements nobody reads; the state is
        the same, so :meth:`measure` can still be called after it.
        """
        tick = self._run_period()
        checked = self._check()
        self.control_wall_s += time.perf_counter() - tick
        return checked

    def _check(self) -> tuple[float, bool, bool]:
        fell = self._fell(self.biped.com(self.data)[1], self._arrays.qpos.item(self._pitch_qpos))
        return self._zmp()[2], self._obstacle_contacts(with_push=False)[0], fell

    def _run_period(self) -> float:
        """Sense, control, step the physics and update the observers for one control period;
        return the time (perf_counter) from which the rest of the update is timed."""
        model, data = self.model, self.data
        tick = time.perf_counter()
        self.controller.step(self.sense()).apply(self.biped, data, self._arrays)
        tock = time.perf_counter()
        first = self.observers[0]
        script = self._script
        if self.nstep > 1:
            self._step_without_sensors(self.nstep - 1, script)
        # The observers differentiate over the last timestep; the others take the first one's M(q) qdd.
        first.sample_velocity(data)
        if script is not None:
            script.before_step(model, data)
        mujoco.mj_step(model, data)
        tack = time.perf_counter()
        period = self.period_s
        # The next period samples the velocities again before its last timestep.
        push = first.update(data, period, resample=False)
        shared = first.inertial_force
        for observer in self._other_observers:
            push += observer.update(data, period, shared)
        self._push_est = push
        self.physics_wall_s += tack - tock
        self.control_wall_s += tock - tick
        return tack

    def _step_without_sensors(self, n: int, script) -> None:
        """``n`` physics steps without computing the sensors, the obstacle's ``script`` (if any)
        before each.

        Sensors are read once a period, after its last timestep: the others skip computing them
        (the contact sensors need MuJoCo's post-constraint pass, ~5% of a timestep; in lockstep,
        computing them at every timestep costs v1's env.step +2.2% to +2.6%). Sensors feed nothing
        back into the dynamics, so the motion is the same bit for bit. An obstacle's scripted part
        (a latch, stick-slip, a person's stance) runs before every physics step, so with one the
        steps are taken one at a time.
        """
        model, data = self.model, self.data
        opt = model.opt
        flags = opt.disableflags
        opt.disableflags = flags | _SENSORS_OFF
        try:
            if script is None:
                mujoco.mj_step(model, data, nstep=n)
            else:
                for _ in range(n):
                    script.before_step(model, data)
                    mujoco.mj_step(model, data)
        finally:
            opt.disableflags = flags

    def _fell(self, com_z: float, pitch: float) -> bool:
        tracking = self.tracking
        return abs(pitch) > tracking.fall_pitch_rad or com_z < self.controller.cog_z_m - tracking.fall_height_drop_m

    def measure(self) -> Measurement:
        """The measurements of the current state (see :class:`Measurement`)."""
        data, b, arrays = self.data, self.biped, self._arrays
        com_x, com_z = b.com(data)
        zmp_x, support, margin = self._zmp()
        pitch = arrays.qpos.item(self._pitch_qpos)
        fell = self._fell(com_z, pitch)
        collided, push_true = self._obstacle_contacts()
        site_xpos, xpos = self._site_xpos, self._xpos
        hand, root = self._hand_site, b.root_body
        c, s = math.cos(pitch), math.sin(pitch)
        dx, dz = site_xpos.item(hand, 0) - xpos.item(root, 0), site_xpos.item(hand, 2) - xpos.item(root, 2)
        return Measurement(
            time_s=data.time - self.model.opt.timestep,
            com_x_m=com_x,
            com_z_m=com_z,
            com_vx_m_s=arrays.sensordata.item(b.com_velocity_adr),
            zmp_x_m=zmp_x,
            support_m=support,
            zmp_margin_m=margin,
            fell=fell,
            collided=collided,
            push_force_est_n=self._push_est,
            push_force_true_n=push_true,
            hand_x_base_m=c * dx + s * dz,
            hand_z_base_m=-s * dx + c * dz,
            obstacle_x_m=obstacle_face_x(b, self.model, data) if self.obstacle_unit is None else self.stage.face_x_m(),
            pitch_rad=pitch,
        )

    def _zmp(self) -> tuple[float, tuple[float, float], float]:
        """ZMP, support interval and margin from the feet's contact sensors (net force, centre of pressure)."""
        half = self._half_sole
        total = moment = 0.0
        lo, hi = math.inf, -math.inf
        sensors, geom_xpos = self._arrays.sensordata, self._geom_xpos
        for adr, sole in self._feet:
            if sensors.item(adr) <= 0.0:
                continue
            fz = sensors.item(adr + 3)
            if fz <= 0.0:
                continue
            total += fz
            moment += fz * sensors.item(adr + 4)
            centre = geom_xpos.item(sole, 0)
            lo, hi = min(lo, centre - half), max(hi, centre + half)
        if total <= 0.0:
            return math.nan, (math.nan, math.nan), -math.inf
        zmp_x = moment / total
        behind, ahead = zmp_x - lo, hi - zmp_x
        return zmp_x, (lo, hi), min(behind, ahead)

    def _obstacle_contacts(self, with_push: bool = True) -> tuple[bool, float]:
        """(a non-hand robot geom touches the obstacle, the hands' push on it along x); without
        ``with_push`` the push is not computed (0)."""
        model, data = self.model, self.data
        obstacles = self._obstacle_geoms
        collided = False
        push = 0.0
        # One read of the contacts' geom pairs (and of their frames, at the first hand contact).
        contacts = data.contact
        frames = None
        for i, (g1, g2) in enumerate(contacts.geom.tolist()):
            if g1 not in obstacles and g2 not in obstacles:
                continue
            other = g2 if g1 in obstacles else g1
            if other in self._hand_geoms:
                if not with_push:
                    continue
                mujoco.mj_contactForce(model, data, i, self._force6)
                if frames is None:
                    frames = contacts.frame
                # The contact frame's first axis is the normal, pointing from geom1 to geom2.
                f = float(self._force6[0] * frames[i, 0])
                push += f if g1 not in obstacles else -f
            elif other in self._body_geoms:
                collided = True
        return collided, push

