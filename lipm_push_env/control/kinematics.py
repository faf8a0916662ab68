"""Inverse kinematics of the planar biped: legs, the arms' contact posture, and the whole-body COM.

The paper's legs are parallel mechanisms (its eqs. 1-4); in the sagittal plane their serial
equivalent is a hip-knee-ankle pitch chain, whose inverse kinematics is that of a planar two-link
arm plus the foot's orientation. Angles follow the MJCF (``assets/biped.xml``): leg joints and the
root pitch turn about -y (a positive hip angle swings the leg forward, a bent knee is negative,
a positive pitch leans back); arm joints turn about +y, so their angles are the paper's eq. 5
angles, measured from the forward horizontal, positive downward.

Scalar functions use :mod:`math`, not numpy: they run at every control update on a handful of
numbers, where numpy's per-call overhead would dominate.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np

from lipm_push_env.core.params import ArmParams
from lipm_push_env.robot.model import Biped


def two_link_ik(x: float, z: float, l1: float, l2: float, bend: int, clamp: bool = False) -> tuple[float, float]:
    """Angles (a1, a2) with ``(x, z) = l1 u(a1) + l2 u(a1 + a2)``, ``u(a) = (cos a, sin a)``.

    a1 is measured counter-clockwise from +x in the x-z plane and a2 relative to the first link;
    ``bend`` (+1 or -1) is the sign of a2, which picks one of the two mirror solutions.
    A target out of reach (farther than l1 + l2 or nearer than ``|l1 - l2|``) raises ValueError, or
    with ``clamp`` gets the stretched (or folded) arm pointing at it.
    """
    if bend not in (1, -1):
        raise ValueError(f"bend must be +1 or -1, got {bend!r}")
    reach2 = x * x + z * z
    cos_a2 = (reach2 - l1 * l1 - l2 * l2) / (2.0 * l1 * l2)
    if clamp:
        cos_a2 = min(1.0, max(-1.0, cos_a2))  # NaN (a NaN target) to -1
    elif not -1.0 <= cos_a2 <= 1.0:
        raise ValueError(
            f"target ({x:.4f}, {z:.4f}) m is {math.sqrt(reach2):.4f} m away, outside the reach "
            f"[{abs(l1 - l2):.4f}, {l1 + l2:.4f}] m of links {l1} and {l2} m"
        )
    a2 = bend * math.acos(cos_a2)
    a1 = math.atan2(z, x) - math.atan2(l2 * math.sin(a2), l1 + l2 * math.cos(a2))
    return a1, a2


def leg_angles(
    hip_x: float,
    hip_z: float,
    ankle_x: float,
    ankle_z: float,
    thigh: float,
    shin: float,
    pelvis_pitch: float = 0.0,
    foot_pitch: float = 0.0,
    clamp: bool = False,
) -> tuple[float, float, float]:
    """Hip, knee and ankle angles that put the ankle axis at (ankle_x, ankle_z), knee forward.

    Positions in the world's x-z plane; ``pelvis_pitch`` is the root's pitch and ``foot_pitch``
    the foot's (0: sole parallel to the floor), both about -y like the joints. ``clamp`` as in
    :func:`two_link_ik`: a stretched leg pointing at an ankle out of reach instead of an error.
    """
    a1, knee = two_link_ik(ankle_x - hip_x, ankle_z - hip_z, thigh, shin, bend=-1, clamp=clamp)
    # A link hanging straight down has a1 = -pi/2 and joint angle 0.
    thigh_angle = a1 + 0.5 * math.pi
    return thigh_angle - pelvis_pitch, knee, foot_pitch - thigh_angle - knee


def leg_ankle_position(hip_x: float, hip_z: float, angles, thigh: float, shin: float, pelvis_pitch: float = 0.0):
    """Forward kinematics of one leg: world (x, z) of the ankle axis from (hip, knee, ankle) angles."""
    hip, knee, _ = angles
    a = pelvis_pitch + hip
    b = a + knee
    return hip_x + thigh * math.sin(a) + shin * math.sin(b), hip_z - thigh * math.cos(a) - shin * math.cos(b)


def arm_angles(tip_x: float, tip_z: float, l1: float, l2: float) -> tuple[float, float]:
    """The paper's arm angles (theta1, theta2) of eq. 5 for a tip at (tip_x, tip_z) from the shoulder.

    The elbow-down solution: the elbow lies below the shoulder-tip line, as a human arm reaching
    forward, so pushing the hand back folds the elbow downward, away from the obstacle.
    """
    a1, a2 = two_link_ik(tip_x, tip_z, l1, l2, bend=1)
    return -a1, -a2


def contact_arm_angles(biped: Biped, arm: ArmParams) -> tuple[float, float]:
    """(theta1, theta2) of the posture held before contact, with the body upright.

    The hand's front (its centre plus its radius) lies ``arm.hand_ahead_of_front_m`` ahead of the
    robot's front surface, and the arm tip (the hand's centre) ``arm.hand_below_shoulder_m``
    below the shoulder axis.
    """
    tip_x = biped.front_surface_x_m + arm.hand_ahead_of_front_m - biped.hand_radius_m - biped.shoulder_m[0]
    return arm_angles(tip_x, -arm.hand_below_shoulder_m, biped.upper_arm_m, biped.lower_arm_m)


class PostureSolver:
    """Whole-body IK: the upright posture whose centre of mass lies at a given point.

    With both feet given, the legs' inverse kinematics fixes every joint once the pelvis is
    placed; the pelvis is moved until the kinematic COM of the whole robot (MuJoCo's, from
    ``mj_kinematics`` and ``mj_comPos`` on scratch data) meets the target. The COM moves almost
    rigidly with the pelvis (the feet stay put, ~12% of the mass), so a few fixed-point steps from
    the previous solution converge.

    Args:
        model: the compiled biped.
        biped: its addresses and geometry.
        arm_angles: (left shoulder, left elbow, right shoulder, right elbow), held during the solve.
        iterations: fixed-point iterations per :meth:`solve`.
    """

    def __init__(self, model: mujoco.MjModel, biped: Biped, arm_angles, iterations: int):
        if iterations < 1:
            raise ValueError(f"iterations must be >= 1, got {iterations!r}")
        self._model = model
        self._biped = biped
        self._data = mujoco.MjData(model)
        self._data.qpos[biped.arm_qpos] = arm_angles
        self._iterations = int(iterations)
        self._qpos = self._data.qpos
        self._root, self._legs = biped.slices.root_qpos, biped.slices.leg_qpos
        self._hip_offset = (float(biped.hip_offset_m[0]), float(biped.hip_offset_m[1]))
        self._pelvis_offset = (float(biped.pelvis_offset_m[0]), float(biped.pelvis_offset_m[1]))
        self._com = self._data.subtree_com[biped.root_body]
        mujoco.mj_kinematics(model, self._data)
        mujoco.mj_comPos(model, self._data)
        # Start from the offset of the model's zero posture (legs straight).
        self._pelvis_from_com = (
            biped.pelvis_offset_m[0] - float(self._com[0]),
            biped.pelvis_offset_m[1] - float(self._com[2]),
        )

    @property
    def warm_start(self) -> tuple[float, float]:
        """The pelvis-from-COM offset the next :meth:`solve` starts from (its only state)."""
        return self._pelvis_from_com

    @warm_start.setter
    def warm_start(self, offset: tuple[float, float]) -> None:
        self._pelvis_from_com = (float(offset[0]), float(offset[1]))

    def leg_angles(self, pelvis_x: float, pelvis_z: float, feet, clamp: bool = False) -> tuple[float, ...]:
        """The six leg angles (left hip, knee, ankle, right hip, knee, ankle) with the pelvis upright
        at (pelvis_x, pelvis_z) and each foot flat, its ankle at ``feet`` = ((x, z) left, (x, z) right).
        ``clamp``: see :func:`leg_angles`."""
        hip_dx, hip_dz = self._hip_offset
        hip_x, hip_z = pelvis_x + hip_dx, pelvis_z + hip_dz
        thigh, shin = self._biped.thigh_m, self._biped.shin_m
        (left_x, left_z), (right_x, right_z) = feet
        left = leg_angles(hip_x, hip_z, left_x, left_z, thigh, shin, clamp=clamp)
        return left + leg_angles(hip_x, hip_z, right_x, right_z, thigh, shin, clamp=clamp)

    def com(self, pelvis_x: float, pelvis_z: float, legs) -> tuple[float, float]:
        """Kinematic COM (x, z) of the upright posture with the pelvis at (pelvis_x, pelvis_z)."""
        offset_x, offset_z = self._pelvis_offset
        q = self._qpos
        q[self._root] = (pelvis_x - offset_x, pelvis_z - offset_z, 0.0)
        q[self._legs] = legs
        mujoco.mj_kinematics(self._model, self._data)
        mujoco.mj_comPos(self._model, self._data)
        return self._com.item(0), self._com.item(2)

    def solve(self, com_x: float, com_z: float, feet, clamp: bool = False) -> tuple[float, float, tuple[float, ...]]:
        """(pelvis_x, pelvis_z, leg angles) of the upright posture with its COM at (com_x, com_z).

        ``feet`` holds the world (x, z) of each ankle axis, left then right (the order of
        :data:`~lipm_push_env.robot.names.SIDES`); the feet are flat. A foot out of the legs' reach
        raises ValueError (from :func:`two_link_ik`), or with ``clamp`` gets a stretched leg: a
        controller tracking a robot that is falling must still return a command.
        """
        dx, dz = self._pelvis_from_com
        for _ in range(self._iterations):
            pelvis_x, pelvis_z = com_x + dx, com_z + dz
            legs = self.leg_angles(pelvis_x, pelvis_z, feet, clamp)
            cx, cz = self.com(pelvis_x, pelvis_z, legs)
            dx, dz = pelvis_x - cx, pelvis_z - cz
        self._pelvis_from_com = (dx, dz)
        pelvis_x, pelvis_z = com_x + dx, com_z + dz
        return pelvis_x, pelvis_z, self.leg_angles(pelvis_x, pelvis_z, feet, clamp)

    def qpos(self, com_x: float, com_z: float, feet, tolerance_m: float = 1e-9) -> np.ndarray:
        """A full qpos vector of the solved posture (obstacle joint at 0), solved to ``tolerance_m``.

        Unlike :meth:`solve` it iterates until the COM is within tolerance, for a cold start.
        """
        for _ in range(100):
            pelvis_x, pelvis_z, legs = self.solve(com_x, com_z, feet)
            cx, cz = self.com(pelvis_x, pelvis_z, legs)
            if math.hypot(cx - com_x, cz - com_z) <= tolerance_m:
                break
        else:
            raise ValueError(f"the posture's COM did not converge to ({com_x}, {com_z}) m within {tolerance_m} m")
        b = self._biped
        q = self._data.qpos.copy()
        q[b.root_qpos] = (pelvis_x - b.pelvis_offset_m[0], pelvis_z - b.pelvis_offset_m[1], 0.0)
        q[b.leg_qpos] = legs
        q[b.obstacle_qpos] = 0.0
        return q


def arm_tip_and_jacobian(theta1: float, theta2: float, l1: float, l2: float) -> tuple[float, float, tuple[float, float, float, float]]:
    """Arm tip (x, z) from the shoulder (eq. 5) and the Jacobian of eq. 6, row-major (J11, J12, J21, J22).

    The scalar counterpart of :func:`lipm_push_env.core.lipm.arm_tip_position` and
    :func:`~lipm_push_env.core.lipm.arm_jacobian` for the control loop (no validation, no numpy).
    """
    s1, c1 = math.sin(theta1), math.cos(theta1)
    s12, c12 = math.sin(theta1 + theta2), math.cos(theta1 + theta2)
    x, z = l1 * c1 + l2 * c12, -l1 * s1 - l2 * s12
    return x, z, (-l1 * s1 - l2 * s12, -l2 * s12, -l1 * c1 - l2 * c12, -l2 * c12)
