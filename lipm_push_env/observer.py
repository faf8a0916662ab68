"""Reaction-force observer: the arm-tip force estimated from joint torques and motion.

The paper's experiment estimated the push force with a reaction force observer (its ref. 9):
joint torque minus the modelled dynamics, low-pass filtered. For the arm joints of a floating
base robot the equation of motion reads, row by row for the arm's degrees of freedom,

    (M(q) qdd)_arm + c(q, qd)_arm = tau_arm + tau_passive,arm + J_tip,arm^T f_env,

where ``M`` is the full joint-space inertia (its arm rows couple to the base and legs), ``c``
the Coriolis, centrifugal and gravity forces, ``tau_arm`` the actuator torques, ``J_tip,arm`` the
arm columns of the tip's translational Jacobian in the sagittal plane and ``f_env`` the force the
environment exerts on the tip. The observer differentiates the measured joint velocities over one
control period for ``qdd``, solves the 2x2 system of the arm for ``f_env`` and passes the result
through a first-order low-pass filter. It reports the push force, ``-f_env``: what the tip
exerts on the obstacle (positive x when pushing forward), the ``f_push`` of eqs. 7-9 and 20.

Only what a robot can know enters the estimate: its model (inertia, bias and passive forces),
its joint positions, velocities and torques. Contact forces are never read.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import mujoco
import numpy as np

# Rows of a MuJoCo translational Jacobian that span the sagittal plane (world x and z).
_SAGITTAL_ROWS = (0, 2)


class ReactionForceObserver:
    """Estimates the sagittal force one arm tip exerts on its environment.

    Args:
        model: the MuJoCo model.
        dof_ids: the two degrees of freedom of the arm (shoulder, elbow pitch).
        site_id: the site at the arm tip where the force acts.
        time_constant_s: time constant of the first-order low-pass filter [s].
    """

    def __init__(self, model: mujoco.MjModel, dof_ids: Sequence[int], site_id: int, time_constant_s: float):
        dofs = np.asarray(dof_ids, dtype=int)
        if dofs.shape != (2,):
            raise ValueError(f"dof_ids must name exactly two arm degrees of freedom, got {list(dof_ids)!r}")
        if np.any(dofs < 0) or np.any(dofs >= model.nv):
            raise ValueError(f"dof_ids {list(dof_ids)!r} outside the model's {model.nv} degrees of freedom")
        if not 0 <= site_id < model.nsite:
            raise ValueError(f"site_id {site_id} outside the model's {model.nsite} sites")
        if not (math.isfinite(time_constant_s) and time_constant_s > 0):
            raise ValueError(f"time_constant_s must be > 0, got {time_constant_s!r}")
        self._model = model
        self._dofs = dofs
        self._site = int(site_id)
        self.time_constant_s = float(time_constant_s)
        self._jacp = np.zeros((3, model.nv))
        self._jac_rows = np.array([_SAGITTAL_ROWS[0]] * 2 + [_SAGITTAL_ROWS[1]] * 2)
        self._jac_cols = np.array([dofs[0], dofs[1]] * 2)
        self._m_qdd = np.zeros(model.nv)
        self._qvel_prev = np.zeros(model.nv)
        self._raw = np.zeros(2)
        self._force = np.zeros(2)

    def reset(self, data: mujoco.MjData) -> None:
        """Start a new estimate from the current state, with zero force."""
        self._qvel_prev[:] = data.qvel
        self._raw[:] = 0.0
        self._force[:] = 0.0

    @property
    def force(self) -> np.ndarray:
        """The filtered push force (x, z) in the world frame [N]; a copy."""
        return self._force.copy()

    @property
    def raw_force(self) -> np.ndarray:
        """The unfiltered estimate (x, z) of the last update [N]; a copy."""
        return self._raw.copy()

    @property
    def inertial_force(self) -> np.ndarray:
        """``M(q) qdd`` of the last update, for all degrees of freedom (a view: do not modify)."""
        return self._m_qdd

    def update(self, data: mujoco.MjData, dt: float, inertial_force: np.ndarray | None = None) -> np.ndarray:
        """Advance the estimate over one control period of ``dt`` seconds; return the filtered force.

        Call it once per control update, after the physics has advanced by ``dt``: ``data`` holds
        the inertia, bias and actuator forces MuJoCo computed during the last physics step.
        Observers of one robot updated together may share ``M(q) qdd``: pass another one's
        :attr:`inertial_force` of this same update, and this one skips computing it.
        """
        if not (math.isfinite(dt) and dt > 0):
            raise ValueError(f"dt must be > 0, got {dt!r}")
        model, dofs = self._model, self._dofs
        if inertial_force is None:
            qdd = (data.qvel - self._qvel_prev) / dt
            mujoco.mj_mulM(model, data, self._m_qdd, qdd)
            inertial_force = self._m_qdd
        self._qvel_prev[:] = data.qvel
        r0, r1 = (
            inertial_force[dofs] + data.qfrc_bias[dofs] - data.qfrc_actuator[dofs] - data.qfrc_passive[dofs]
        ).tolist()
        mujoco.mj_jacSite(model, data, self._jacp, None, self._site)
        # J = [[a, b], [c, d]]: rows world x and z, columns the two arm joints. Solve J^T f = r.
        a, b, c, d = self._jacp[self._jac_rows, self._jac_cols].tolist()
        det = a * d - b * c
        if abs(det) < 1e-12:
            # A stretched or folded arm cannot sense a force along its singular direction:
            # keep the last raw estimate rather than dividing by zero.
            f_env = -self._raw
        else:
            f_env = np.array(((d * r0 - c * r1) / det, (a * r1 - b * r0) / det))
        self._raw[:] = -f_env
        alpha = 1.0 - math.exp(-dt / self.time_constant_s)
        self._force += alpha * (self._raw - self._force)
        return self.force
