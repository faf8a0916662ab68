"""The analytic controller of the biped: walking on the LIPM plan (issue 3's tracking part).

One :meth:`BipedController.step` takes what the robot measures (:class:`RobotState`) and returns
actuator commands (:class:`ActuatorCommand`); it never advances the physics. The loop that owns
the MuJoCo data (``walking.py``, later the environment) writes the commands, steps the physics
for one control period and calls ``step`` again.

Walking (:data:`Mode.WALK`): at each update the plan is sampled one control period ahead; the
whole-body inverse kinematics (:class:`~lipm_push_env.kinematics.PostureSolver`) places the
pelvis, upright, so that the kinematic centre of mass of the whole robot lies on the planned COG
at its constant height z_b above the ankles, with the feet on their planned paths. The leg servos'
set-points are their activations (``assets/biped.xml``): each update sets the set-point to the
posture of this update and its rate to reach the next one, so MuJoCo ramps the set-point linearly
between updates and no Python runs between them. The set-point is led by ``kv/kp`` times that rate,
which turns the servo's ``-kv qdot`` into ``kv (qdot_ref - qdot)``: velocity feed-forward without a
second actuator. The arms hold the contact posture with a PD law on top of their gravity torques.
The next issue adds the contact, stop and push modes to this class.
"""

from __future__ import annotations

import dataclasses
import enum

import mujoco
import numpy as np

from .gait import WalkPlan
from .kinematics import PostureSolver, contact_arm_angles, leg_ankle_position
from .model import SIDES, Biped
from .params import ArmParams, GaitParams, SimParams, TrackingParams


class Mode(enum.Enum):
    """What the controller is doing; the stop and push modes of the next issue extend this."""

    WALK = "walk"
    """Following the walking plan (which ends standing)."""


@dataclasses.dataclass(frozen=True)
class RobotState:
    """What the controller measures at one update: joint state, bias forces and the COM.

    ``qpos``, ``qvel`` and ``qfrc_bias`` are copies of MuJoCo's vectors. The COM is the whole
    robot's (obstacle excluded) as of MuJoCo's last forward pass, i.e. one timestep before
    ``time_s`` after ``mj_step``.
    """

    time_s: float
    qpos: np.ndarray
    qvel: np.ndarray
    qfrc_bias: np.ndarray
    com_x_m: float
    com_z_m: float

    @classmethod
    def read(cls, biped: Biped, data: mujoco.MjData) -> RobotState:
        com_x, com_z = biped.com(data)
        return cls(float(data.time), data.qpos.copy(), data.qvel.copy(), data.qfrc_bias.copy(), com_x, com_z)


@dataclasses.dataclass(frozen=True)
class ActuatorCommand:
    """Commands of one control period, in the order of :class:`~lipm_push_env.model.Biped`'s indices."""

    leg_setpoint: np.ndarray
    """Leg servo set-points at the update [rad] (written to their activations)."""
    leg_setpoint_rate: np.ndarray
    """Rate at which MuJoCo moves the set-points until the next update [rad/s] (their ctrl)."""
    arm_torque: np.ndarray
    """Arm motor torques [N m]; MuJoCo clips them to the motors' limits."""

    def apply(self, biped: Biped, data: mujoco.MjData) -> None:
        """Write the commands into ``data`` (before stepping the physics)."""
        data.act[biped.leg_act] = self.leg_setpoint
        data.ctrl[biped.leg_actuators] = self.leg_setpoint_rate
        data.ctrl[biped.arm_actuators] = self.arm_torque


class BipedController:
    """The analytic controller; see the module docstring.

    Args:
        model: the compiled biped (:func:`lipm_push_env.model.build_model`); the servo gains are
            read from it.
        plan: the walking plan it follows.
        gait: the plan's gait parameters (COG height z_b above the ankles).
        arm: the arms' contact posture and hold gains.
        sim: the timestep the model was built with and the control rate the loop runs at.
        tracking: the tracker's parameters.
    """

    def __init__(
        self,
        model: mujoco.MjModel,
        plan: WalkPlan,
        gait: GaitParams,
        arm: ArmParams = ArmParams(),
        sim: SimParams = SimParams(),
        tracking: TrackingParams = TrackingParams(),
    ):
        self.biped = Biped.from_model(model)
        if abs(gait.ankle_height_m - self.biped.ankle_height_m) > 1e-9:
            raise ValueError(
                f"GaitParams.ankle_height_m ({gait.ankle_height_m!r}) must equal the model's ankle height "
                f"({self.biped.ankle_height_m!r} m)"
            )
        if abs(sim.timestep_s - model.opt.timestep) > 1e-12:
            raise ValueError(
                f"SimParams.timestep_s ({sim.timestep_s!r}) must be the model's timestep ({model.opt.timestep!r} s)"
            )
        self.plan = plan
        self.mode = Mode.WALK
        self.period_s = 1.0 / sim.control_rate_hz
        self.cog_z_m = self.biped.ankle_height_m + gait.cog_height_m
        theta = contact_arm_angles(self.biped, arm)
        self.arm_reference = np.array(theta * len(SIDES))
        self.solver = PostureSolver(model, self.biped, self.arm_reference, tracking.com_iterations)
        legs = self.biped.leg_actuators
        # Servo force kp (act - q) - kv qdot: leading act by kv/kp times the rate adds kv qdot_ref.
        self._lead_s = -model.actuator_biasprm[legs, 2] / model.actuator_gainprm[legs, 0]
        self._arm_kp = arm.hold_kp_nm_per_rad
        self._arm_kv = arm.hold_kv_nm_s_per_rad
        self._legs_now: np.ndarray | None = None
        self._time_now = 0.0

    def posture(self, t_s: float, ankles_x: tuple[float, float] | None = None) -> np.ndarray:
        """Leg angles of the plan at time t_s: the upright posture whose COM is on the planned COG.

        ``ankles_x`` holds the measured world x of the (left, right) ankles: a foot the plan has on
        the floor is taken where it is, not where it was planned, so that foot placement errors
        (the servos yield a little) do not accumulate into the COG over the steps.
        """
        sample = self.plan.sample(t_s)
        feet = tuple(
            (ankles_x[i] if ankles_x is not None and foot.in_contact else foot.x, foot.z)
            for i, foot in enumerate(sample.feet[side] for side in SIDES)
        )
        return np.array(self.solver.solve(sample.cog_x, self.cog_z_m, feet, clamp=True)[2])

    def initial_qpos(self, t_s: float = 0.0) -> np.ndarray:
        """Full qpos of the planned posture at t_s (standing at the start), arms in the contact posture."""
        sample = self.plan.sample(t_s)
        feet = tuple((sample.feet[side].x, sample.feet[side].z) for side in SIDES)
        return self.solver.qpos(sample.cog_x, self.cog_z_m, feet)

    def ankles_x(self, qpos: np.ndarray) -> tuple[float, float]:
        """World x of the (left, right) ankle axes from the measured joint angles (forward kinematics)."""
        b = self.biped
        px, pz, pitch = qpos[b.root_qpos].tolist()
        hip_x = px + b.pelvis_offset_m[0] + b.hip_offset_m[0]
        hip_z = pz + b.pelvis_offset_m[1] + b.hip_offset_m[1]
        legs = qpos[b.leg_qpos].tolist()
        left = leg_ankle_position(hip_x, hip_z, legs[0:3], b.thigh_m, b.shin_m, pitch)
        right = leg_ankle_position(hip_x, hip_z, legs[3:6], b.thigh_m, b.shin_m, pitch)
        return left[0], right[0]

    def reset(self, t_s: float = 0.0) -> None:
        """Start tracking from time t_s (the robot placed at :meth:`initial_qpos`)."""
        self.mode = Mode.WALK
        self._time_now = t_s
        self._legs_now = self.posture(t_s)

    def step(self, state: RobotState) -> ActuatorCommand:
        """Commands for the control period starting at ``state.time_s``.

        An update at another time than the end of the previous period (the first one, or after
        the loop skipped time) restarts the set-point ramp from the plan at ``state.time_s``.
        """
        if self._legs_now is None or abs(state.time_s - self._time_now) > 1e-9:
            self.reset(state.time_s)
        setpoint, rate = self._leg_commands(state)
        return ActuatorCommand(setpoint, rate, self._arm_torques(state))

    def _leg_commands(self, state: RobotState) -> tuple[np.ndarray, np.ndarray]:
        t_next = state.time_s + self.period_s
        legs_next = self.posture(t_next, self.ankles_x(state.qpos))
        rate = (legs_next - self._legs_now) / self.period_s
        setpoint = self._legs_now + self._lead_s * rate
        self._legs_now = legs_next
        self._time_now = t_next
        return setpoint, rate

    def _arm_torques(self, state: RobotState) -> np.ndarray:
        """Hold the contact posture: PD on the arm angles on top of the gravity (bias) torques."""
        b = self.biped
        error = self.arm_reference - state.qpos[b.arm_qpos]
        return state.qfrc_bias[b.arm_dof] + self._arm_kp * error - self._arm_kv * state.qvel[b.arm_dof]
